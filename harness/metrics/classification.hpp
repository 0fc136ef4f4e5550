#pragma once
// Classification scores of a confusion matrix (the Semantic3D metric, as the
// MMM seed and CGAL::Classification::Evaluation compute it; tests check the
// two agree). Declarations: metrics::classification_metrics() in
// harness/metrics/metric_decl.hpp.
#include <vector>

namespace fb::metrics {

struct ClassScores {
  // Per class i; NaN where undefined: precision when nothing is predicted as
  // i, recall when no truth is i, IoU when i is neither present nor predicted.
  std::vector<double> precision, recall, iou;
  // F1 = 2 P R / (P + R) = 2 c_ii / (row_i + col_i), defined (as CGAL's
  // Evaluation::f1_score and the ISPRS benchmarks) for every class with
  // ground truth (row_i > 0): 0 when nothing of it is predicted; NaN otherwise.
  std::vector<double> f1;
  std::vector<double> support;  // truth count of class i (row i)
  // 95% Wilson score intervals (z = 1.96) of recall_i (row_i trials) and of
  // the overall accuracy (total trials); NaN where the rate is undefined.
  std::vector<double> recall_low, recall_high;
  double overall_accuracy;  // trace / total; NaN when the matrix is empty
  double overall_accuracy_low, overall_accuracy_high;
  double mean_iou;  // over the classes whose IoU is defined; NaN when none is
  double mean_f1;   // over the classes with ground truth (CGAL's mean_f1_score); NaN when none has
};

// Wilson score interval of a binomial rate k / n at z (1.96: 95%): the centre
// (k + z^2/2) / (n + z^2) +- z sqrt(k (n - k) / n + z^2 / 4) / (n + z^2);
// {NaN, NaN} when n = 0 (Wilson, JASA 1927; Agresti & Coull, 1998).
struct Interval {
  double low, high;
};
Interval wilson_interval(double k, double n, double z = 1.96);

// c[truth][predicted], square.
ClassScores classification_scores(const std::vector<std::vector<double>>& c);

}  // namespace fb::metrics

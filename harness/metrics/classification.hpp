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
  std::vector<double> support;  // truth count of class i (row i)
  double overall_accuracy;      // trace / total; NaN when the matrix is empty
  double mean_iou;              // over the classes whose IoU is defined; NaN when none is
};

// c[truth][predicted], square.
ClassScores classification_scores(const std::vector<std::vector<double>>& c);

}  // namespace fb::metrics

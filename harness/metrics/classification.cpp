#include "harness/metrics/classification.hpp"

#include <algorithm>
#include <cmath>

#include "harness/core/errors.hpp"

namespace fb::metrics {

Interval wilson_interval(double k, double n, double z) {
  const double nan = std::nan("");
  if (!(n > 0)) return {nan, nan};
  const double z2 = z * z, d = n + z2;
  const double c = (k + z2 / 2) / d, h = z * std::sqrt(k * (n - k) / n + z2 / 4) / d;
  return {std::max(0.0, c - h), std::min(1.0, c + h)};
}

ClassScores classification_scores(const std::vector<std::vector<double>>& c) {
  const size_t n = c.size();
  for (const auto& r : c) expects(r.size() == n, "classification_scores: the confusion matrix is not square");
  std::vector<double> row(n, 0), col(n, 0);
  double total = 0, diag = 0;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j) {
      row[i] += c[i][j];
      col[j] += c[i][j];
      total += c[i][j];
      if (i == j) diag += c[i][j];
    }
  const double nan = std::nan("");
  ClassScores s;
  s.precision.assign(n, nan);
  s.recall.assign(n, nan);
  s.iou.assign(n, nan);
  s.f1.assign(n, nan);
  s.recall_low.assign(n, nan);
  s.recall_high.assign(n, nan);
  s.support = row;
  s.overall_accuracy = s.overall_accuracy_low = s.overall_accuracy_high = s.mean_iou = s.mean_f1 = nan;
  double iou_sum = 0, f1_sum = 0;
  int iou_n = 0, f1_n = 0;
  for (size_t i = 0; i < n; ++i) {
    s.precision[i] = col[i] > 0 ? c[i][i] / col[i] : nan;
    s.recall[i] = row[i] > 0 ? c[i][i] / row[i] : nan;
    const Interval ri = wilson_interval(c[i][i], row[i]);
    s.recall_low[i] = ri.low;
    s.recall_high[i] = ri.high;
    if (row[i] > 0) {
      s.f1[i] = 2 * c[i][i] / (row[i] + col[i]);
      f1_sum += s.f1[i];
      ++f1_n;
    }
    const double u = row[i] + col[i] - c[i][i];
    s.iou[i] = u > 0 ? c[i][i] / u : nan;
    if (u > 0) {
      iou_sum += c[i][i] / u;
      ++iou_n;
    }
  }
  if (total > 0) s.overall_accuracy = diag / total;
  const Interval oa = wilson_interval(diag, total);
  s.overall_accuracy_low = oa.low;
  s.overall_accuracy_high = oa.high;
  if (iou_n > 0) s.mean_iou = iou_sum / iou_n;
  if (f1_n > 0) s.mean_f1 = f1_sum / f1_n;
  return s;
}

}  // namespace fb::metrics

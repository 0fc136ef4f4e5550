#include "harness/metrics/classification.hpp"

#include <cmath>

#include "harness/core/errors.hpp"

namespace fb::metrics {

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
  ClassScores s{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n), row, nan, nan};
  double iou_sum = 0;
  int iou_n = 0;
  for (size_t i = 0; i < n; ++i) {
    s.precision[i] = col[i] > 0 ? c[i][i] / col[i] : nan;
    s.recall[i] = row[i] > 0 ? c[i][i] / row[i] : nan;
    const double u = row[i] + col[i] - c[i][i];
    s.iou[i] = u > 0 ? c[i][i] / u : nan;
    if (u > 0) {
      iou_sum += c[i][i] / u;
      ++iou_n;
    }
  }
  if (total > 0) s.overall_accuracy = diag / total;
  if (iou_n > 0) s.mean_iou = iou_sum / iou_n;
  return s;
}

}  // namespace fb::metrics

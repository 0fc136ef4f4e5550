#include "harness/metrics/places.hpp"

#include <algorithm>
#include <limits>

#include "harness/core/errors.hpp"

namespace fb {

double recognition_rate(const std::vector<int>& truth, const std::vector<int>& label, const std::vector<char>& mask) {
  expects(label.size() == truth.size() && (mask.empty() || mask.size() == truth.size()),
          "recognition_rate: truth, labels and mask differ in length");
  int ok = 0, m = 0;
  for (size_t k = 0; k < truth.size(); ++k) {
    if (!mask.empty() && !mask[k]) continue;
    ++m;
    ok += label[k] == truth[k];
  }
  return m > 0 ? static_cast<double>(ok) / m : std::numeric_limits<double>::quiet_NaN();
}

double error_share(const std::vector<int>& truth, const std::vector<int>& label, const std::vector<char>& mask) {
  expects(label.size() == truth.size() && mask.size() == truth.size(),
          "error_share: truth, labels and mask differ in length");
  int e = 0, b = 0;
  for (size_t k = 0; k < truth.size(); ++k)
    if (label[k] != truth[k]) {
      ++e;
      b += mask[k] != 0;
    }
  return e > 0 ? static_cast<double>(b) / e : std::numeric_limits<double>::quiet_NaN();
}

std::vector<std::vector<int>> place_confusion(int n, const std::vector<int>& truth, const std::vector<int>& label) {
  expects(label.size() == truth.size(), "place_confusion: truth and labels differ in length");
  std::vector<std::vector<int>> m(n, std::vector<int>(n, 0));
  for (size_t t = 0; t < truth.size(); ++t)
    if (truth[t] >= 0 && truth[t] < n && label[t] >= 0 && label[t] < n) ++m[truth[t]][label[t]];
  return m;
}

std::vector<double> recall_at_n(const std::vector<std::vector<double>>& scores,
                                const std::vector<std::vector<char>>& positive, const std::vector<int>& ns) {
  expects(scores.size() == positive.size(), "recall_at_n: scores and positives differ in length");
  std::vector<double> hits(ns.size(), 0);
  double queries = 0;
  for (size_t q = 0; q < scores.size(); ++q) {
    expects(scores[q].size() == positive[q].size(), "recall_at_n: a query's scores and positives differ in length");
    // The rank of the best positive: 1 + entries scoring higher + negatives scoring equal.
    double best = -std::numeric_limits<double>::infinity();
    bool any = false;
    for (size_t i = 0; i < scores[q].size(); ++i)
      if (positive[q][i] && (!any || scores[q][i] > best)) {
        best = scores[q][i];
        any = true;
      }
    if (!any) continue;
    queries += 1;
    size_t rank = 1;
    for (size_t i = 0; i < scores[q].size(); ++i)
      if (scores[q][i] > best || (scores[q][i] == best && !positive[q][i])) ++rank;
    for (size_t k = 0; k < ns.size(); ++k)
      if (rank <= static_cast<size_t>(ns[k])) hits[k] += 1;
  }
  for (double& h : hits) h = queries > 0 ? h / queries : std::numeric_limits<double>::quiet_NaN();
  return hits;
}

PrCurve loop_closure_pr(const std::vector<double>& confidence, const std::vector<char>& correct,
                        const std::vector<char>& has_match) {
  expects(confidence.size() == correct.size() && correct.size() == has_match.size(),
          "loop_closure_pr: confidences, decisions and matches differ in length");
  std::vector<size_t> order(confidence.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return confidence[a] > confidence[b] || (confidence[a] == confidence[b] && a < b);
  });
  double matches = 0;
  for (char m : has_match) matches += m ? 1 : 0;
  PrCurve c;
  if (matches == 0) {
    c.recall_at_full_precision = c.average_precision = std::numeric_limits<double>::quiet_NaN();
    return c;
  }
  double tp = 0, fp = 0, last_recall = 0;
  bool clean = true;
  for (size_t k = 0; k < order.size();) {
    size_t e = k;
    while (e < order.size() && confidence[order[e]] == confidence[order[k]]) {
      (correct[order[e]] ? tp : fp) += 1;
      ++e;
    }
    const double p = tp / (tp + fp), r = tp / matches;
    c.precision.push_back(p);
    c.recall.push_back(r);
    c.threshold.push_back(confidence[order[k]]);
    c.average_precision += p * (r - last_recall);
    last_recall = r;
    if (fp > 0) clean = false;
    if (clean) c.recall_at_full_precision = r;
    k = e;
  }
  return c;
}

}  // namespace fb

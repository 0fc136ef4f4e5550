#include "harness/metrics/ranking.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "harness/core/errors.hpp"
#include "harness/metrics/matching.hpp"

namespace fb {
namespace {

// Entry indices by score, highest first (stable: ties keep index order).
std::vector<size_t> order_by_score(const std::vector<double>& scores, const std::vector<char>& relevant,
                                   const char* who) {
  expects(scores.size() == relevant.size(), who);
  for (double s : scores) expects(!std::isnan(s), who);
  std::vector<size_t> order(scores.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] > scores[b]; });
  return order;
}

}  // namespace

double tie_aware_average_precision(const std::vector<double>& scores, const std::vector<char>& relevant) {
  const auto order = order_by_score(scores, relevant,
                                    "tie_aware_average_precision: scores and relevance differ in length or hold NaN");
  // As candidates of matching's ranking: lower score ranks first, one region
  // per entry so that every relevant entry credits once.
  std::vector<Candidate> ranked;
  ranked.reserve(order.size());
  int n_relevant = 0;
  for (size_t i : order) {
    const int id = static_cast<int>(i);
    ranked.push_back({static_cast<float>(-scores[i]), id, id, relevant[i] != 0});
    n_relevant += relevant[i] ? 1 : 0;
  }
  // count_ranking sees ties by float equality: keep the double ties exact.
  RankingCounts c = count_ranking(ranked, static_cast<int>(order.size()), static_cast<int>(order.size()));
  for (size_t k = 0; k < order.size(); ++k)
    c.group_end[k + 1] = k + 1 == order.size() || scores[order[k + 1]] != scores[order[k]];
  return average_precision(c, n_relevant);
}

double tie_aware_precision_at_k(const std::vector<double>& scores, const std::vector<char>& relevant, int k) {
  const auto order =
      order_by_score(scores, relevant, "tie_aware_precision_at_k: scores and relevance differ in length or hold NaN");
  const size_t n = order.size();
  if (n == 0 || k < 1) return std::numeric_limits<double>::quiet_NaN();
  const size_t kk = std::min(n, static_cast<size_t>(k));
  double hits = 0;
  for (size_t b = 0; b < kk;) {
    size_t e = b, pos = 0;
    while (e < n && scores[order[e]] == scores[order[b]]) pos += relevant[order[e++]] ? 1 : 0;
    const size_t taken = std::min(e, kk) - b;  // slots of the first kk this run fills
    hits += static_cast<double>(pos) * static_cast<double>(taken) / static_cast<double>(e - b);
    b = e;
  }
  return hits / static_cast<double>(kk);
}

double tie_aware_top1(const std::vector<double>& scores, const std::vector<char>& relevant) {
  return tie_aware_precision_at_k(scores, relevant, 1);
}

double mean_of_defined(const std::vector<double>& values) {
  double sum = 0, n = 0;
  for (double v : values)
    if (!std::isnan(v)) {
      sum += v;
      n += 1;
    }
  return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace fb

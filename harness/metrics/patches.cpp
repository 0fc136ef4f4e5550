#include "harness/metrics/patches.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "harness/core/errors.hpp"
#include "harness/metrics/ranking.hpp"

namespace fb {

double tie_aware_roc_auc(const std::vector<double>& scores, const std::vector<char>& positive) {
  expects(scores.size() == positive.size(), "tie_aware_roc_auc: scores and labels differ in length");
  std::vector<size_t> order(scores.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] < scores[b]; });
  // Mid-ranks (1-based) of runs of equal scores.
  double rank_sum = 0;
  long n_pos = 0;
  for (size_t g = 0; g < order.size();) {
    size_t e = g;
    while (e < order.size() && scores[order[e]] == scores[order[g]]) ++e;
    const double mid = 0.5 * (static_cast<double>(g + 1) + static_cast<double>(e));
    for (size_t k = g; k < e; ++k)
      if (positive[order[k]]) {
        rank_sum += mid;
        ++n_pos;
      }
    g = e;
  }
  const long n_neg = static_cast<long>(scores.size()) - n_pos;
  if (n_pos == 0 || n_neg == 0) return std::numeric_limits<double>::quiet_NaN();
  return (rank_sum - 0.5 * static_cast<double>(n_pos) * (n_pos + 1)) / (static_cast<double>(n_pos) * n_neg);
}

double patch_matching_ap(const std::vector<double>& nn_distance, const std::vector<char>& correct) {
  expects(nn_distance.size() == correct.size(), "patch_matching_ap: distances and labels differ in length");
  if (nn_distance.empty()) return std::numeric_limits<double>::quiet_NaN();
  const long n_correct = std::count_if(correct.begin(), correct.end(), [](char c) { return c != 0; });
  if (n_correct == 0) return 0.0;
  std::vector<double> scores(nn_distance.size());
  for (size_t i = 0; i < scores.size(); ++i) scores[i] = -nn_distance[i];
  // AP over the correct ones, rescaled: the same precisions, recall over N.
  return tie_aware_average_precision(scores, correct) * static_cast<double>(n_correct) /
         static_cast<double>(nn_distance.size());
}

namespace {
void append(std::vector<double>& s, std::vector<char>& l, const std::vector<double>& d, size_t n, char label) {
  for (size_t i = 0; i < n; ++i) {
    s.push_back(-d[i]);
    l.push_back(label);
  }
}
}  // namespace

double verification_imbalanced_ap(const std::vector<double>& pos_distance, const std::vector<double>& neg_distance) {
  std::vector<double> s;
  std::vector<char> l;
  append(s, l, neg_distance, neg_distance.size(), 0);
  append(s, l, pos_distance, static_cast<size_t>(0.2 * static_cast<double>(pos_distance.size())), 1);
  return tie_aware_average_precision(s, l);
}

double verification_balanced_auc(const std::vector<double>& pos_distance, const std::vector<double>& neg_distance) {
  std::vector<double> s;
  std::vector<char> l;
  append(s, l, neg_distance, neg_distance.size(), 0);
  append(s, l, pos_distance, pos_distance.size(), 1);
  return tie_aware_roc_auc(s, l);
}

double retrieval_ap(const std::vector<double>& pos_distance, const std::vector<double>& distractor_distance, int k) {
  std::vector<double> s;
  std::vector<char> l;
  const size_t np = std::min(pos_distance.size(), static_cast<size_t>(std::max(k, 0)));
  append(s, l, pos_distance, np, 1);
  append(s, l, distractor_distance, std::min(distractor_distance.size(), static_cast<size_t>(k) - np), 0);
  return tie_aware_average_precision(s, l);
}

const std::vector<int>& retrieval_pool_sizes() {
  static const std::vector<int> v = {100, 500, 1000, 5000, 10000, 15000, 20000};
  return v;
}

namespace metrics {

const MetricTable& patches2d_metrics() {
  constexpr Direction H = Direction::Higher, N = Direction::None;
  static const char* kSrc = "HPatches (Balntas et al., CVPR 2017), hpatches-benchmark python/utils/tasks.py";
  static const std::vector<std::string> pools = [] {
    std::vector<std::string> v;
    for (int k : retrieval_pool_sizes()) v.push_back(std::to_string(k));
    return v;
  }();
  static const MetricTable t = {
      {"sequences", N, Unit::Count, "patch sequences of the case's split", kSrc},
      {"patches", N, Unit::Count, "reference patches of those sequences", kSrc},
      {"described_share", H, Unit::Ratio,
       "share of the patches (all images) the descriptor described; a rejected patch is at infinite distance", kSrc},
      {"verification_pairs", N, Unit::Count, "positive pairs of the verification task (as many negatives of each kind)",
       kSrc},
      {"verification_auc_{}",
       H,
       Unit::Ratio,
       "balanced verification: ROC AUC of -distance over the positives and the {}-sequence negatives, ties one half",
       kSrc,
       {"intra", "inter"}},
      {"verification_ap_{}",
       H,
       Unit::Ratio,
       "imbalanced verification: tie-aware AP over the {}-sequence negatives and 20% as many positives",
       kSrc,
       {"intra", "inter"}},
      {"matching_map", H, Unit::Ratio,
       "mean over sequences x target images 1..5 of the NN matching AP (all reference patches positives)", kSrc},
      {"matching_success", H, Unit::Ratio, "mean share of reference patches whose nearest target patch is their own",
       kSrc},
      {"retrieval_queries", N, Unit::Count, "retrieval queries (reference patches with std > 10)", kSrc},
      {"retrieval_distractors", N, Unit::Count, "distractor pool (reference patches, std > 10, not queries)", kSrc},
      {"retrieval_map_{}", H, Unit::Ratio,
       "mean over queries of the tie-aware AP of the 5 positives among a pool of {} (positives first, then "
       "distractors of other sequences, as many as are left of the pool: tasks.py's D_[0:k]); null when the "
       "distractor pool holds fewer than {} - 5",
       kSrc, pools},
  };
  return t;
}

}  // namespace metrics
}  // namespace fb

#include "harness/metrics/matching.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace fb {

int max_matching(int na, int nb, const RegionPairs& rp) {
  std::vector<std::vector<int>> adj(na);
  for (const auto& q : rp.pairs) adj[q.i].push_back(q.j);
  std::vector<int> match_b(nb, -1), match_a(na, -1);
  for (const auto& [i, j] : one_to_one(rp)) {
    match_a[i] = j;
    match_b[j] = i;
  }
  std::vector<int> seen(nb, -1);
  std::function<bool(int, int)> augment = [&](int i, int stamp) {
    for (int j : adj[i]) {
      if (seen[j] == stamp) continue;
      seen[j] = stamp;
      if (match_b[j] < 0 || augment(match_b[j], stamp)) {
        match_b[j] = i;
        match_a[i] = j;
        return true;
      }
    }
    return false;
  };
  for (int i = 0; i < na; ++i)
    if (match_a[i] < 0 && !adj[i].empty()) augment(i, i);
  int n = 0;
  for (int j = 0; j < nb; ++j) n += match_b[j] >= 0;
  return n;
}

RankingCounts count_ranking(const std::vector<Candidate>& ranked, int na, int nb) {
  const int K = static_cast<int>(ranked.size());
  RankingCounts c{std::vector<int>(K + 1, 0), std::vector<int>(K + 1, 0), std::vector<char>(K + 1, 0)};
  std::vector<char> used_a(na, 0), used_b(nb, 0);
  for (int k = 0; k < K; ++k) {
    const Candidate& m = ranked[k];
    const bool credit = m.correct && !used_a[m.i] && !used_b[m.j];
    if (credit) used_a[m.i] = used_b[m.j] = 1;
    c.correct_at[k + 1] = c.correct_at[k] + (m.correct ? 1 : 0);
    c.credit_at[k + 1] = c.credit_at[k] + (credit ? 1 : 0);
    c.group_end[k + 1] = k + 1 == K || ranked[k + 1].score != m.score;
  }
  return c;
}

double average_precision(const RankingCounts& c, int n_gt) {
  if (n_gt <= 0) return std::numeric_limits<double>::quiet_NaN();
  double ap = 0;
  size_t start = 0;  // credits before the current run of ties
  for (size_t k = 1; k < c.credit_at.size(); ++k) {
    if (!c.group_end[k]) continue;
    ap += static_cast<double>(c.credit_at[k] - c.credit_at[start]) * c.correct_at[k] / static_cast<double>(k);
    start = k;
  }
  return ap / n_gt;
}

double homography_corner_error(const cv::Matx33d& E, const cv::Matx33d& H, cv::Size a) {
  double sum = 0;
  for (const cv::Point2d q : {cv::Point2d(0, 0), cv::Point2d(a.width - 1, 0), cv::Point2d(a.width - 1, a.height - 1),
                              cv::Point2d(0, a.height - 1)}) {
    const cv::Vec3d t = H * cv::Vec3d(q.x, q.y, 1), e = E * cv::Vec3d(q.x, q.y, 1);
    sum += std::hypot(t[0] / t[2] - e[0] / e[2], t[1] / t[2] - e[1] / e[2]);
  }
  return sum / 4;
}

double fpr_at_recall(std::vector<std::pair<float, bool>> scored, double recall) {
  std::sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  double pos = 0, neg = 0;
  for (const auto& s : scored) (s.second ? pos : neg) += 1;
  if (pos == 0 || neg == 0) return std::nan("");
  double tp = 0, fp = 0;
  for (size_t k = 0; k < scored.size();) {
    size_t e = k;
    while (e < scored.size() && scored[e].first == scored[k].first) {
      (scored[e].second ? tp : fp) += 1;
      ++e;
    }
    if (tp >= recall * pos - 1e-9) return fp / neg;
    k = e;
  }
  return fp / neg;
}

SceneAggregate aggregate_scene(const std::vector<ScenePairResult>& pairs) {
  SceneAggregate a;
  double fmr = 0, ratio = 0;
  int with_ratio = 0;
  for (const ScenePairResult& p : pairs) {
    ++a.pairs;
    a.non_consecutive += !p.consecutive;
    if (!p.ok) {
      ++a.failed;
      continue;
    }
    if (!p.consecutive && p.registration_recall == 1.0) ++a.registered;
    if (std::isfinite(p.feature_match_recall)) fmr += p.feature_match_recall;
    if (std::isfinite(p.inlier_ratio)) {
      ratio += p.inlier_ratio;
      ++with_ratio;
    }
  }
  const double nan = std::nan("");
  a.registration_recall = a.non_consecutive > 0 ? static_cast<double>(a.registered) / a.non_consecutive : nan;
  a.feature_match_recall = a.pairs > 0 ? fmr / a.pairs : nan;
  a.mean_inlier_ratio = with_ratio > 0 ? ratio / with_ratio : nan;
  return a;
}

}  // namespace fb

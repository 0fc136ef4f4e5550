// Wilcoxon signed-rank test (see wilcoxon.hpp).
#include "reports/wilcoxon.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace fb {

WilcoxonResult wilcoxon_signed_rank(const std::vector<double>& diffs) {
  WilcoxonResult r;
  std::vector<double> d;
  for (double x : diffs)
    if (x != 0) d.push_back(x);
    else ++r.zeros;
  r.n = static_cast<int>(d.size());
  if (d.empty()) return r;
  std::vector<size_t> idx(d.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return std::fabs(d[a]) < std::fabs(d[b]); });
  std::vector<double> rank(d.size());
  double tie_term = 0;
  bool ties = false;
  for (size_t i = 0; i < idx.size();) {
    size_t j = i;
    while (j + 1 < idx.size() && std::fabs(d[idx[j + 1]]) == std::fabs(d[idx[i]])) ++j;
    const double avg = 0.5 * (i + j) + 1;  // ranks i+1 .. j+1
    for (size_t k = i; k <= j; ++k) rank[idx[k]] = avg;
    const double t = static_cast<double>(j - i + 1);
    if (t > 1) ties = true;
    tie_term += t * t * t - t;
    i = j + 1;
  }
  for (size_t i = 0; i < d.size(); ++i) (d[i] > 0 ? r.w_plus : r.w_minus) += rank[i];
  r.statistic = std::min(r.w_plus, r.w_minus);
  r.rank_biserial = (r.w_plus - r.w_minus) / (r.w_plus + r.w_minus);
  const int n = r.n;
  if (n <= 50 && !ties) {
    // Number of sign patterns per rank sum: subsets of {1..n}.
    const int max_sum = n * (n + 1) / 2;
    std::vector<double> count(max_sum + 1, 0.0);
    count[0] = 1;
    for (int k = 1; k <= n; ++k)
      for (int s = max_sum; s >= k; --s) count[s] += count[s - k];
    double below = 0;
    for (int s = 0; s <= static_cast<int>(std::floor(r.statistic)); ++s) below += count[s];
    r.p_value = std::min(1.0, 2 * below / std::ldexp(1.0, n));
    r.exact = true;
  } else {
    const double mean = n * (n + 1) / 4.0;
    const double var = n * (n + 1) * (2.0 * n + 1) / 24.0 - tie_term / 48.0;
    const double z = var > 0 ? (r.statistic - mean) / std::sqrt(var) : 0;
    r.p_value = std::clamp(std::erfc(-z / std::sqrt(2.0)), 0.0, 1.0);  // 2 Phi(z), z <= 0
  }
  return r;
}

}  // namespace fb

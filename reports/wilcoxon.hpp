#pragma once
// Two-sided Wilcoxon signed-rank test on paired differences (Wilcoxon 1945),
// as scipy.stats.wilcoxon(d) computes it with its defaults
// (zero_method="wilcox", correction=False, method="auto"):
//   - zero differences are dropped; n is the number left;
//   - the statistic is T = min(W+, W-), the smaller sum of the ranks of |d|
//     (average ranks for ties);
//   - exact null distribution (all 2^n sign patterns) when n <= 50 and no
//     |d| is tied: p = 2 P(W <= T), clipped to 1;
//   - otherwise the normal approximation with tie correction and no
//     continuity correction: z = (T - n (n + 1) / 4) / sigma,
//     sigma^2 = n (n + 1) (2n + 1) / 24 - sum(t^3 - t) / 48, p = 2 Phi(z).
// Effect size: the matched-pairs rank-biserial correlation
// r = (W+ - W-) / (W+ + W-) (Kerby 2014), in [-1, 1], positive when the
// differences are mostly positive.
#include <vector>

namespace fb {

struct WilcoxonResult {
  int n = 0;      // non-zero differences
  int zeros = 0;  // dropped zero differences
  double w_plus = 0, w_minus = 0;
  double statistic = 0;  // min(W+, W-): scipy's `statistic`
  double p_value = 1;    // two-sided
  bool exact = false;
  double rank_biserial = 0;
};

// `d`: the paired differences (a - b). With no non-zero difference the
// result has n = 0 and p = 1.
WilcoxonResult wilcoxon_signed_rank(const std::vector<double>& d);

}  // namespace fb

#pragma once
// Two-sided Mann–Whitney U test (Mann & Whitney 1947; Wilcoxon rank-sum),
// as scipy.stats.mannwhitneyu(x, y, alternative="two-sided") computes it with
// its default method="auto" (scipy >= 1.7) — the test Google Benchmark's
// tools/compare.py (gbench/report.py, `utest`) runs on repetitions:
//   - exact null distribution when min(n1, n2) <= 8 and there are no ties;
//   - otherwise the normal approximation with tie correction and continuity
//     correction: z = (max(U1, U2) - n1 n2 / 2 - 0.5) / sigma,
//     sigma^2 = n1 n2 / 12 * ((n + 1) - sum(t^3 - t) / (n (n - 1))),
//     p = 2 * (1 - Phi(z)), clipped to [0, 1].
#include <vector>

namespace fb {

struct MannWhitneyResult {
  double u1 = 0;       // U statistic of the first sample (scipy's `statistic`)
  double p_value = 1;  // two-sided
  bool exact = false;  // exact distribution (true) or normal approximation
};

// Throws std::invalid_argument when either sample is empty.
MannWhitneyResult mann_whitney_u(const std::vector<double>& x, const std::vector<double>& y);

// Google Benchmark's compare.py refuses the test under 2 repetitions and warns
// under 9 (UTEST_MIN_REPETITIONS, UTEST_OPTIMAL_REPETITIONS). featbench's gate
// needs 4 per side: with 3 or fewer, even completely separated samples give an
// exact two-sided p >= 0.1 (3 vs 3: 2 / C(6,3) = 0.1), so alpha 0.05 could
// never be reached and "not significant" would mean nothing.
constexpr int kUTestMinRepetitions = 4;
constexpr int kUTestRecommendedRepetitions = 9;

}  // namespace fb

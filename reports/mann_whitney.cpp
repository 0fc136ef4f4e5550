// Mann–Whitney U (see mann_whitney.hpp). Exact distribution: the number of
// arrangements with U = k is the coefficient of q^k in the Gaussian binomial
// [n1 + n2 choose n1]_q = prod_{i=1..n1} (1 - q^(n2+i)) / (1 - q^i)
// (Andrews, The Theory of Partitions, 1976, ch. 3), computed by exact
// polynomial multiplication and division in long double.
#include "reports/mann_whitney.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace fb {
namespace {

// P(U >= u) under H0 for sample sizes m, n (no ties).
double exact_sf(int m, int n, double u) {
  if (m > n) std::swap(m, n);
  std::vector<long double> p(1, 1.0L);
  for (int i = 1; i <= m; ++i) {
    std::vector<long double> q(p.size() + static_cast<size_t>(n + i), 0.0L);
    for (size_t k = 0; k < p.size(); ++k) {  // multiply by (1 - q^(n+i))
      q[k] += p[k];
      q[k + static_cast<size_t>(n + i)] -= p[k];
    }
    // divide by (1 - q^i): r[k] = q[k] + r[k - i]; the quotient is exact, of degree deg(p) + n
    std::vector<long double> r(p.size() + static_cast<size_t>(n), 0.0L);
    for (size_t k = 0; k < r.size(); ++k) r[k] = q[k] + (k >= static_cast<size_t>(i) ? r[k - i] : 0.0L);
    p.swap(r);
  }
  const long double total = std::accumulate(p.begin(), p.end(), 0.0L);
  long double tail = 0;
  for (size_t k = 0; k < p.size(); ++k)
    if (static_cast<double>(k) >= u - 1e-9) tail += p[k];
  return static_cast<double>(tail / total);
}

}  // namespace

MannWhitneyResult mann_whitney_u(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.empty() || y.empty()) throw std::invalid_argument("mann_whitney_u: empty sample");
  const size_t n1 = x.size(), n2 = y.size(), n = n1 + n2;
  std::vector<std::pair<double, int>> all;
  all.reserve(n);
  for (double v : x) all.emplace_back(v, 0);
  for (double v : y) all.emplace_back(v, 1);
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  // Mid-ranks for ties; tie term sum(t^3 - t).
  double r1 = 0, tie_term = 0;
  for (size_t i = 0; i < n;) {
    size_t j = i;
    while (j < n && all[j].first == all[i].first) ++j;
    const double t = static_cast<double>(j - i), rank = 0.5 * (static_cast<double>(i + 1) + static_cast<double>(j));
    for (size_t k = i; k < j; ++k)
      if (all[k].second == 0) r1 += rank;
    tie_term += t * t * t - t;
    i = j;
  }
  MannWhitneyResult res;
  res.u1 = r1 - static_cast<double>(n1) * (n1 + 1) / 2.0;
  const double u2 = static_cast<double>(n1 * n2) - res.u1;
  const double u = std::max(res.u1, u2);
  const bool ties = tie_term > 0;
  if (!(n1 > 8 && n2 > 8) && !ties) {
    res.exact = true;
    res.p_value = std::min(1.0, 2.0 * exact_sf(static_cast<int>(n1), static_cast<int>(n2), u));
    return res;
  }
  const double mu = static_cast<double>(n1 * n2) / 2.0;
  const double dn = static_cast<double>(n);
  const double var = static_cast<double>(n1 * n2) / 12.0 * ((dn + 1) - tie_term / (dn * (dn - 1)));
  if (var <= 0) {  // every value equal: no evidence of a difference
    res.p_value = 1.0;
    return res;
  }
  const double z = (u - mu - 0.5) / std::sqrt(var);
  res.p_value = std::clamp(std::erfc(z / std::sqrt(2.0)), 0.0, 1.0);  // 2 * (1 - Phi(z))
  return res;
}

}  // namespace fb

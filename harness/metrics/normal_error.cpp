// Normal accuracy: angular error between estimated and reference (analytic)
// normals, ignoring the sign (normal orientation is a convention).
#include <algorithm>
#include <cmath>

#include "harness/metrics/normal_error.hpp"

namespace fb {

NormalError normal_error(const std::vector<Eigen::Vector3f>& est, const std::vector<Eigen::Vector3f>& ref) {
  NormalError e;
  std::vector<double> deg;
  for (size_t i = 0; i < est.size() && i < ref.size(); ++i) {
    if (!est[i].allFinite() || !ref[i].allFinite() || est[i].norm() < 1e-12 || ref[i].norm() < 1e-12) {
      ++e.invalid;
      continue;
    }
    const double c = std::min(1.0, std::fabs(static_cast<double>(est[i].normalized().dot(ref[i].normalized()))));
    deg.push_back(std::acos(c) * 180.0 / 3.14159265358979323846);
  }
  e.compared = static_cast<int>(deg.size());
  if (deg.empty()) return e;
  double s = 0;
  for (double d : deg) s += d;
  e.mean_deg = s / deg.size();
  std::sort(deg.begin(), deg.end());
  e.p95_deg = deg[std::min(deg.size() - 1, static_cast<size_t>(0.95 * deg.size()))];
  return e;
}

}  // namespace fb

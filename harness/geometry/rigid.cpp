#include "harness/geometry/rigid.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace fb {

namespace {

Eigen::Matrix4d fit(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                    const std::vector<int>& idx) {
  Eigen::Matrix3Xd a(3, idx.size()), b(3, idx.size());
  for (size_t k = 0; k < idx.size(); ++k) {
    a.col(static_cast<Eigen::Index>(k)) = src[idx[k]];
    b.col(static_cast<Eigen::Index>(k)) = dst[idx[k]];
  }
  return Eigen::umeyama(a, b, false);
}

std::vector<int> inliers_of(const Eigen::Matrix4d& T, const std::vector<Eigen::Vector3d>& src,
                            const std::vector<Eigen::Vector3d>& dst, double thr) {
  std::vector<int> in;
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  for (size_t i = 0; i < src.size(); ++i)
    if ((R * src[i] + t - dst[i]).squaredNorm() < thr * thr) in.push_back(static_cast<int>(i));
  return in;
}

}  // namespace

RigidEstimate ransac_rigid(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                           const RigidRansacOptions& o) {
  RigidEstimate best;
  const int n = static_cast<int>(std::min(src.size(), dst.size()));
  if (n < 3 || !(o.inlier_threshold > 0)) return best;
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<int> best_in;
  for (int it = 0; it < o.iterations; ++it) {
    std::vector<int> s = {pick(rng), pick(rng), pick(rng)};
    if (s[0] == s[1] || s[0] == s[2] || s[1] == s[2]) continue;
    // A degenerate (collinear) sample has no unique rotation.
    const Eigen::Vector3d u = src[s[1]] - src[s[0]], v = src[s[2]] - src[s[0]];
    if (u.cross(v).norm() < 1e-12 * (u.squaredNorm() + v.squaredNorm())) continue;
    const Eigen::Matrix4d T = fit(src, dst, s);
    std::vector<int> in = inliers_of(T, src, dst, o.inlier_threshold);
    if (in.size() > best_in.size()) {
      best_in = std::move(in);
      best.T = T;
    }
  }
  if (best_in.size() < 3) return best;
  const Eigen::Matrix4d T = fit(src, dst, best_in);
  const std::vector<int> in = inliers_of(T, src, dst, o.inlier_threshold);
  // The refit is kept only when it keeps at least as many inliers.
  if (in.size() >= best_in.size()) {
    best.T = T;
    best_in = in;
  }
  best.inliers = static_cast<int>(best_in.size());
  best.ok = true;
  return best;
}

double transform_rmse(const std::vector<Eigen::Vector3f>& pts, const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  if (pts.empty()) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix4d d = a - b;
  double s = 0;
  for (const auto& p : pts) s += (d.topLeftCorner<3, 3>() * p.cast<double>() + d.topRightCorner<3, 1>()).squaredNorm();
  return std::sqrt(s / static_cast<double>(pts.size()));
}

double information_rmse(const Eigen::Matrix4d& est, const Eigen::Matrix4d& gt, const Matrix6d& info) {
  const Eigen::Matrix4d d = gt.inverse() * est;
  Eigen::Quaterniond q(Eigen::Matrix3d(d.topLeftCorner<3, 3>()));
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  Eigen::Matrix<double, 6, 1> e;
  e << d.topRightCorner<3, 1>(), q.x(), q.y(), q.z();
  if (!(info(0, 0) > 0)) return std::nan("");
  return std::sqrt(std::max(0.0, e.dot(info * e) / info(0, 0)));
}

Matrix6d registration_information(const std::vector<Eigen::Vector3d>& pts) {
  Matrix6d info = Matrix6d::Zero();
  for (const Eigen::Vector3d& p : pts) {
    Eigen::Matrix<double, 3, 6> a;
    Eigen::Matrix3d px;
    px << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
    a << Eigen::Matrix3d::Identity(), -2.0 * px;
    info += a.transpose() * a;
  }
  return info;
}

}  // namespace fb

// Neighbour queries use kd-trees (nanoflann), never all pairs.
#include "harness/metrics/repeatability3d.hpp"

#include <cmath>

#include "harness/geometry/cloud3d.hpp"

namespace fb {

Repeatability3DResult repeatability3d(const std::vector<Eigen::Vector3f>& model_kps,
                                      const std::vector<Eigen::Vector3f>& scene_points,
                                      const std::vector<Eigen::Vector3f>& scene_kps, const Eigen::Matrix4f& T,
                                      double mr, double epsilon, const std::vector<double>& sweep) {
  Repeatability3DResult r;
  r.model_keypoints = static_cast<int>(model_kps.size());
  r.scene_keypoints = static_cast<int>(scene_kps.size());
  const Eigen::Matrix3f R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = T.topRightCorner<3, 1>();
  KdTree3 points(scene_points), kps(scene_kps);
  std::vector<double> nearest;  // distance (mr) to the nearest scene keypoint, per visible model keypoint
  for (const auto& k : model_kps) {
    const Eigen::Vector3f q = R * k + t;
    const auto p = points.knn(q, 1);
    if (p.empty() || std::sqrt(p[0].second) > mr) continue;
    const auto s = kps.knn(q, 1);
    nearest.push_back(s.empty() ? 1e30 : std::sqrt(s[0].second) / mr);
  }
  r.visible = static_cast<int>(nearest.size());
  for (double d : nearest) r.absolute += d < epsilon;
  r.relative = r.visible ? static_cast<double>(r.absolute) / r.visible : std::nan("");
  for (double e : sweep) {
    int n = 0;
    for (double d : nearest) n += d < e;
    r.eps.push_back(e);
    r.relative_at.push_back(r.visible ? static_cast<double>(n) / r.visible : 0.0);
  }
  return r;
}

}  // namespace fb

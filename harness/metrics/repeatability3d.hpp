#pragma once
// Declarations: metrics::repeatability3d_metrics() (harness/metrics/metric_decl.hpp).
#include <Eigen/Core>

#include <vector>

namespace fb {

// 3D keypoint repeatability (F. Tombari, S. Salti, L. Di Stefano, IJCV 102,
// 2013; harness/metrics/repeatability3d.cpp): model
// keypoints moved by T (model -> scene) are visible when a scene point lies
// within 1 mesh resolution; they repeat when a scene keypoint lies within
// epsilon mesh resolutions. relative_at[i] is the relative repeatability at eps[i].
struct Repeatability3DResult {
  int model_keypoints = 0, scene_keypoints = 0, visible = 0, absolute = 0;
  double relative = 0;
  std::vector<double> eps, relative_at;
};
Repeatability3DResult repeatability3d(const std::vector<Eigen::Vector3f>& model_kps,
                                      const std::vector<Eigen::Vector3f>& scene_points,
                                      const std::vector<Eigen::Vector3f>& scene_kps, const Eigen::Matrix4f& T,
                                      double mr, double epsilon, const std::vector<double>& sweep);

}  // namespace fb

#pragma once
// Rigid registration from putative 3D correspondences: RANSAC over minimal
// samples of 3 matches (Fischler & Bolles, CACM 1981), each hypothesis the
// least-squares rotation and translation of its sample (Umeyama, PAMI 1991,
// without scale: Eigen::umeyama), scored by its inliers (matches whose moved
// source lies within inlier_threshold of its target); the best hypothesis
// is refitted on its inliers. This is the estimator the 3DMatch protocol
// runs on descriptor matches (Zeng et al., CVPR 2017), native here.
#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace fb {

struct RigidRansacOptions {
  double inlier_threshold = 0;  // distance, the clouds' unit; > 0
  int iterations = 10000;       // hypotheses drawn (fixed: no early stop, so results do not depend on timing)
  std::uint64_t seed = 1;       // the sample draws (std::mt19937_64)
};

struct RigidEstimate {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();  // maps src onto dst
  int inliers = 0;                                  // of the refitted T
  bool ok = false;                                  // false: fewer than 3 matches, or no hypothesis with 3 inliers
};

// src[i] <-> dst[i]. Deterministic for a fixed seed.
RigidEstimate ransac_rigid(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                           const RigidRansacOptions& o);

// Root mean square distance between T_a x and T_b x over pts (NaN when empty):
// the registration error of 3DMatch (its gt_info form approximates this sum
// over the ground-truth correspondences to second order).
double transform_rmse(const std::vector<Eigen::Vector3f>& pts, const Eigen::Matrix4d& a, const Eigen::Matrix4d& b);

}  // namespace fb

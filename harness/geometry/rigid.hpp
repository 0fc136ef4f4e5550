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

// The PCL peer of ransac_rigid (harness/geometry/rigid_pcl.cpp, a build with
// PCL only): pcl::registration::CorrespondenceRejectorSampleConsensus on the
// same matches (its RANSAC over SampleConsensusModelRegistration, inlier
// threshold and iteration cap from `o`; PCL seeds its own sampler, so o.seed
// is unused, and it stops early at 99% confidence), then PCL's
// TransformationEstimationSVD refitted on the inliers it keeps. inliers:
// matches within o.inlier_threshold of that estimate, as ransac_rigid counts.
RigidEstimate ransac_rigid_pcl(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                               const RigidRansacOptions& o);

// Root mean square distance between T_a x and T_b x over pts (NaN when empty):
// the registration error of 3DMatch (its gt_info form approximates this sum
// over the ground-truth correspondences to second order).
double transform_rmse(const std::vector<Eigen::Vector3f>& pts, const Eigen::Matrix4d& a, const Eigen::Matrix4d& b);

// The 3DMatch / Redwood registration error (Choi et al., CVPR 2015; Zeng et
// al., CVPR 2017), as the public 3DMatch benchmark scripts compute it
// (computeTransformationErr of the PREDATOR / 3DSmoothNet benchmark_utils.py):
// the error motion D = inv(T_gt) * T_est, e = [t_D; q_D.xyz] (the unit
// quaternion of D's rotation with w >= 0, as nibabel's mat2quat returns it)
// and RMSE^2 = e^T info e / info(0,0). T_gt and T_est map fragment j into
// fragment i's frame, so D acts on points in fragment j's frame.
using Matrix6d = Eigen::Matrix<double, 6, 6>;
double information_rmse(const Eigen::Matrix4d& est, const Eigen::Matrix4d& gt, const Matrix6d& info);
// The information matrix of that form over ground-truth correspondences p
// (points of fragment j, in its frame): sum of A^T A with A = [I, -2 [p]x],
// the first-order displacement of p under D being A e (D p - p ~ t + w x p,
// w ~ 2 q.xyz). info(0,0) is the number of points, so the form is the mean
// squared displacement to second order: exact for a pure translation, and for
// a pure rotation about an axis through the origin.
Matrix6d registration_information(const std::vector<Eigen::Vector3d>& pts);

}  // namespace fb

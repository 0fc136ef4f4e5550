// The PCL registration peer of the native RANSAC (harness/geometry/rigid.hpp):
// the one translation unit of this folder with PCL headers.
#include <pcl/correspondence.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/correspondence_rejection_sample_consensus.h>
#include <pcl/registration/transformation_estimation_svd.h>

#include "harness/geometry/rigid.hpp"

namespace fb {

RigidEstimate ransac_rigid_pcl(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                               const RigidRansacOptions& o) {
  RigidEstimate out;
  if (src.size() < 3 || src.size() != dst.size()) return out;
  auto a = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto b = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto all = pcl::make_shared<pcl::Correspondences>();
  for (size_t i = 0; i < src.size(); ++i) {
    a->push_back(
        pcl::PointXYZ(static_cast<float>(src[i].x()), static_cast<float>(src[i].y()), static_cast<float>(src[i].z())));
    b->push_back(
        pcl::PointXYZ(static_cast<float>(dst[i].x()), static_cast<float>(dst[i].y()), static_cast<float>(dst[i].z())));
    all->emplace_back(static_cast<int>(i), static_cast<int>(i), 0.f);
  }
  pcl::registration::CorrespondenceRejectorSampleConsensus<pcl::PointXYZ> rejector;
  rejector.setInputSource(a);
  rejector.setInputTarget(b);
  rejector.setInlierThreshold(o.inlier_threshold);
  rejector.setMaximumIterations(o.iterations);
  rejector.setRefineModel(false);
  rejector.setInputCorrespondences(all);
  pcl::Correspondences kept;
  rejector.getCorrespondences(kept);
  if (kept.size() < 3) return out;
  pcl::registration::TransformationEstimationSVD<pcl::PointXYZ, pcl::PointXYZ, double> svd;
  Eigen::Matrix4d T;
  svd.estimateRigidTransformation(*a, *b, kept, T);
  out.T = T;
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  for (size_t i = 0; i < src.size(); ++i)
    out.inliers += (R * src[i] + t - dst[i]).squaredNorm() < o.inlier_threshold * o.inlier_threshold;
  out.ok = out.inliers >= 3;
  return out;
}

}  // namespace fb

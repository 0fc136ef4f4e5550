#pragma once
// 3D component interfaces: normal estimation, keypoint detection, local
// descriptors computed at keypoints with the whole cloud as search surface
// (as the PCL features tutorial, seed 000, shows), and global descriptors.
// Radii are given in units of the cloud's mesh resolution, so one suite works
// for clouds of any scale. Every interface is const after construction and
// callable concurrently.
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "datasets/cloud3d.hpp"
#include "harness/core/registry.hpp"

namespace fb {

class Normals3D {
 public:
  virtual ~Normals3D() = default;
  // Normals (and the cloud's viewpoint-oriented sign) for every point; NaN
  // where a point has too few neighbours.
  virtual std::vector<Eigen::Vector3f> estimate(const Cloud& c, double mesh_res) const = 0;
};

class Keypoint3D {
 public:
  virtual ~Keypoint3D() = default;
  // Indices of keypoints into c.points (c has normals). Sorted, unique.
  virtual std::vector<int> detect(const Cloud& c, double mesh_res) const = 0;
};

struct Described3D {
  cv::Mat descriptors;      // one CV_32F row per keypoint
  std::vector<char> valid;  // 0: invalid (NaN normal, empty neighbourhood); excluded from matching
};

class Descriptor3D {
 public:
  virtual ~Descriptor3D() = default;
  virtual Described3D compute(const Cloud& surface, const std::vector<int>& keypoints, double mesh_res) const = 0;
};

class Global3D {
 public:
  virtual ~Global3D() = default;
  virtual std::vector<float> compute(const Cloud& c, double mesh_res) const = 0;
};

template <>
struct Kind<Normals3D> {
  static constexpr const char* name = "normals3d";
};
template <>
struct Kind<Keypoint3D> {
  static constexpr const char* name = "detector3d";
};
template <>
struct Kind<Descriptor3D> {
  static constexpr const char* name = "descriptor3d";
};
template <>
struct Kind<Global3D> {
  static constexpr const char* name = "global3d";
};

// Angular error (degrees) between estimated and reference normals, sign-free
// (|cos|), over points where both are finite: mean and 95th percentile.
struct NormalError {
  double mean_deg = 0, p95_deg = 0;
  int compared = 0, invalid = 0;
};
NormalError normal_error(const std::vector<Eigen::Vector3f>& est, const std::vector<Eigen::Vector3f>& ref);

void register_pcl_features(Registry& r);   // descriptors/features3d_pcl.cpp
void register_pcl_keypoints(Registry& r);  // detectors/keypoints3d_pcl.cpp
void register_lsh(Registry& r);            // descriptors/lsh.cpp

}  // namespace fb

#pragma once
// 3D detector interfaces: normal estimation and keypoint detection. Radii are
// given in units of the cloud's mesh resolution, so one suite works for
// clouds of any scale. Every interface is const after construction and
// callable concurrently.
#include <vector>

#include "harness/core/kind.hpp"
#include "harness/core/source.hpp"
#include "harness/geometry/cloud3d.hpp"

namespace fb {

class Normals3D {
 public:
  virtual ~Normals3D() = default;
  // Normals (and the cloud's viewpoint-oriented sign) for every point; NaN
  // where a point has too few neighbours.
  virtual std::vector<Eigen::Vector3f> estimate(const Cloud& c, double mesh_res) const = 0;
};

// Template method, as Detector2D: detect() calls find_from() (by default
// find()) and checks the result.
class Keypoint3D {
 public:
  virtual ~Keypoint3D() = default;
  // Indices of keypoints into c.points (c has normals). Sorted, unique.
  // Throws PreconditionError for an implementation that returns an index out
  // of range. `source`: where the cloud came from (used only by detectors
  // that read keypoints computed elsewhere).
  std::vector<int> detect(const Cloud& c, double mesh_res, const InputSource& source = {}) const;

 protected:
  // Keypoint indices into c.points, in any order, duplicates allowed.
  virtual std::vector<int> find(const Cloud& c, double mesh_res) const = 0;
  virtual std::vector<int> find_from(const Cloud& c, double mesh_res, const InputSource&) const {
    return find(c, mesh_res);
  }
};

template <>
struct Kind<Normals3D> {
  static constexpr const char* name = "normals3d";
  static constexpr const char* what = "normal estimator";
};
template <>
struct Kind<Keypoint3D> {
  static constexpr const char* name = "detector3d";
  static constexpr const char* what = "3D keypoint detector";
};

}  // namespace fb

#pragma once
// 3D transforms with exact ground truth. Each returns the transformed cloud,
// the rigid motion T (4x4) that maps source coordinates to the result, and
// for every result point the index of the source point it came from (-1 for
// added outliers). Levels are in the transform's unit (degrees, mesh
// resolutions, fractions).
#include <Eigen/Core>

#include <cstdint>

#include "datasets/cloud3d.hpp"
#include "harness/core/kind.hpp"
#include "datasets/transforms2d.hpp"

namespace fb {

struct TransformedCloud {
  Cloud cloud;
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  std::vector<int> source;  // per result point: source index or -1
};

class Transform3D {
 public:
  virtual ~Transform3D() = default;
  virtual TransformedCloud apply(const Cloud& c, double level, double mesh_res, std::uint64_t seed) const = 0;
};

template <>
struct Kind<Transform3D> {
  static constexpr const char* name = "transform3d";
  static constexpr const char* what = "3D transform";
};

// A rotation by `degrees` about a random axis (seeded) about the centroid, with
// a translation of degrees/180 tenths of the cloud's extent (none at 0).
Eigen::Matrix4f random_rigid(const Cloud& c, double degrees, std::uint64_t seed);

// The viewpoint the partial-view transform uses: at `distance` cloud extents
// from the centroid, azimuth and elevation in degrees.
Eigen::Vector3f view_point(const Cloud& c, double azimuth_deg, double elevation_deg, double distance);

}  // namespace fb

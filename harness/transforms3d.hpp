#pragma once
// 3D transforms with exact ground truth. Each returns the transformed cloud,
// the rigid motion T (4x4) that maps source coordinates to the result, and
// for every result point the index of the source point it came from (-1 for
// added outliers). Levels are in the transform's unit (degrees, mesh
// resolutions, fractions).
#include <Eigen/Core>

#include <cstdint>

#include "datasets/cloud3d.hpp"
#include "harness/registry.hpp"
#include "harness/transforms2d.hpp"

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
};

// A rotation by `degrees` about a random axis (seeded) with a translation of
// one tenth of the cloud's extent, about the centroid.
Eigen::Matrix4f random_rigid(const Cloud& c, double degrees, std::uint64_t seed);

void register_transforms3d(Registry& r);

}  // namespace fb

#include "descriptors/descriptor3d.hpp"

#include <cmath>
#include <string>

#include "harness/core/errors.hpp"

namespace fb {

Described3D Descriptor3D::compute(const Cloud& surface, const std::vector<int>& keypoints, double mesh_res,
                                  const InputSource& source) const {
  // 0 is allowed: a descriptor with absolute radii does not use it.
  if (!(std::isfinite(mesh_res) && mesh_res >= 0))
    precondition_failed("describe3d: mesh resolution " + std::to_string(mesh_res) + " is negative or not finite");
  for (size_t i = 0; i < keypoints.size(); ++i)
    if (keypoints[i] < 0 || static_cast<size_t>(keypoints[i]) >= surface.size())
      precondition_failed("describe3d: keypoint " + std::to_string(i) + " has index " + std::to_string(keypoints[i]) +
                          " outside a cloud of " + std::to_string(surface.size()) + " points");
  Described3D d = describe_from(surface, keypoints, mesh_res, source);
  if (static_cast<size_t>(d.descriptors.rows) != keypoints.size() || d.valid.size() != keypoints.size())
    precondition_failed("describe3d: " + std::to_string(d.descriptors.rows) + " rows and " +
                        std::to_string(d.valid.size()) + " validity flags for " + std::to_string(keypoints.size()) +
                        " keypoints");
  return d;
}

}  // namespace fb

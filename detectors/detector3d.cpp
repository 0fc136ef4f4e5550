#include "detectors/detector3d.hpp"

#include <algorithm>
#include <string>

#include "harness/core/errors.hpp"

namespace fb {

std::vector<int> Keypoint3D::detect(const Cloud& c, double mesh_res, const InputSource& source) const {
  std::vector<int> kps = find_from(c, mesh_res, source);
  std::sort(kps.begin(), kps.end());
  kps.erase(std::unique(kps.begin(), kps.end()), kps.end());
  if (!kps.empty() && (kps.front() < 0 || static_cast<size_t>(kps.back()) >= c.points.size()))
    precondition_failed("detect: keypoint index " + std::to_string(kps.front() < 0 ? kps.front() : kps.back()) +
                        " outside the cloud of " + std::to_string(c.points.size()) + " points");
  return kps;
}

}  // namespace fb

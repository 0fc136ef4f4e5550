#pragma once
// Normal estimation error against reference normals.
#include <Eigen/Core>

#include <vector>

namespace fb {

// Angular error (degrees) between estimated and reference normals, sign-free
// (|cos|), over points where both are finite: mean and 95th percentile.
struct NormalError {
  double mean_deg = 0, p95_deg = 0;
  int compared = 0, invalid = 0;
};
NormalError normal_error(const std::vector<Eigen::Vector3f>& est, const std::vector<Eigen::Vector3f>& ref);

}  // namespace fb

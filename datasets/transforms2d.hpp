#pragma once
// Synthetic 2D transforms with exact ground truth. A transform takes an image
// and a magnitude level and returns the transformed image and the homography
// H that maps pixel coordinates of the input to the output (the identity for
// photometric transforms). Output pixels whose preimage lies outside the input
// are black; the evaluation's common part excludes them (a region counts only
// if it lies inside its image and its projection inside the other).
#include <opencv2/core.hpp>

#include <cstdint>

#include "harness/core/registry.hpp"

namespace fb {

struct TransformedImage {
  cv::Mat image;  // same type as the input
  cv::Matx33d H = cv::Matx33d::eye();
};

class Transform2D {
 public:
  virtual ~Transform2D() = default;
  // `seed` drives any randomness (noise); the same seed gives the same image.
  virtual TransformedImage apply(const cv::Mat& image, double level, std::uint64_t seed) const = 0;
};

template <>
struct Kind<Transform2D> {
  static constexpr const char* name = "transform2d";
  static constexpr const char* what = "2D transform";
};

// The level range each transform declares (ComponentInfo::extra["level"]).
struct LevelSpec {
  std::string unit;
  double min, max, identity;
};
LevelSpec level_spec(const ComponentInfo& info);

// Homographies used by the geometric transforms (exposed for tests).
cv::Matx33d rotation_homography(cv::Size s, double degrees);
cv::Matx33d scale_homography(cv::Size s, double factor);
// A plane facing the camera at distance f = focal_factor * width, rotated by
// `degrees` about the vertical (or horizontal) axis through the image centre.
cv::Matx33d viewpoint_homography(cv::Size s, double degrees, double focal_factor, bool vertical_axis);

}  // namespace fb

#pragma once
// The 2D keypoint detector interface.
//
// Contract: detect() takes an 8-bit single-channel image and returns keypoints
// in OpenCV's convention: pt in pixel coordinates with pixel centres at
// integers; size = diameter (px) of the region the detector measured (the
// evaluation uses a circle of radius magnification * size / 2); angle in
// degrees, or -1 when the detector gives no orientation; response = the
// detector's own strength. A detector is const after construction and
// detect() may be called concurrently from several threads.
#include <opencv2/core.hpp>
#include <vector>

#include "harness/core/kind.hpp"

namespace fb {

// Template method (as PCL's Feature::compute): detect() checks the input,
// calls the implementation's find() and puts the keypoints in canonical
// order; an implementation writes find() only, and never repeats those steps.
class Detector2D {
 public:
  virtual ~Detector2D() = default;
  // Throws PreconditionError (harness/core/errors.hpp) for an image that is
  // empty or not 8-bit single-channel.
  std::vector<cv::KeyPoint> detect(const cv::Mat& gray8) const;
  // True when size follows the image scale (scale-covariant detectors).
  virtual bool provides_scale() const = 0;
  virtual bool provides_orientation() const = 0;

 protected:
  // The keypoints of a non-empty CV_8UC1 image, in any order.
  virtual std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const = 0;
};

template <>
struct Kind<Detector2D> {
  static constexpr const char* name = "detector2d";
  static constexpr const char* what = "2D detector";
};

// Sorts keypoints into a canonical order (response descending, then position,
// size, angle) so that results never depend on a library's thread scheduling.
void canonical_order(std::vector<cv::KeyPoint>& kps);

}  // namespace fb

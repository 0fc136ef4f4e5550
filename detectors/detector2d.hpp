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
#include "harness/core/source.hpp"

namespace fb {

// An affine region: the ellipse {x : (x - pt)^T [a b; b c] (x - pt) <= 1}, in
// pixels (the Oxford/VGG convention of .aff files and repeatability.m). It is
// the measurement region itself: the evaluation's magnification does not
// apply to it.
struct AffineShape {
  float a = 0, b = 0, c = 0;
};

// Keypoints and, for an affine detector, one shape per keypoint (else empty).
struct Regions2D {
  std::vector<cv::KeyPoint> keypoints;
  std::vector<AffineShape> shapes;
};

// Template method (as PCL's Feature::compute): detect() checks the input,
// calls the implementation's find() and puts the keypoints in canonical
// order; an implementation writes find() only, and never repeats those steps.
class Detector2D {
 public:
  virtual ~Detector2D() = default;
  // Throws PreconditionError (harness/core/errors.hpp) for an image that is
  // empty or not 8-bit single-channel. `source` says where the image came
  // from (harness/core/source.hpp); only detectors that read features
  // computed elsewhere use it.
  std::vector<cv::KeyPoint> detect(const cv::Mat& gray8, const InputSource& source = {}) const;
  // The same with affine shapes (empty unless provides_affine()), kept in the
  // keypoints' canonical order. A keypoint's size is then the diameter of the
  // circle of the ellipse's area.
  Regions2D detect_regions(const cv::Mat& gray8, const InputSource& source = {}) const;
  // True when detect_regions() gives an affine shape per keypoint.
  virtual bool provides_affine() const { return false; }
  // True when size follows the image scale (scale-covariant detectors).
  virtual bool provides_scale() const = 0;
  virtual bool provides_orientation() const = 0;

 protected:
  // The keypoints of a non-empty CV_8UC1 image, in any order.
  virtual std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const = 0;
  // The same, for a detector that needs to know which image it is given (its
  // features were computed elsewhere); the default ignores the source.
  virtual std::vector<cv::KeyPoint> find_from(const cv::Mat& gray8, const InputSource&) const { return find(gray8); }
  // An affine detector overrides this one (and find() to return only the
  // keypoints): shapes empty or one per keypoint. The default: find_from().
  virtual Regions2D find_regions(const cv::Mat& gray8, const InputSource& source) const {
    return {find_from(gray8, source), {}};
  }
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

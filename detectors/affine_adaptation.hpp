#pragma once
// Iterative affine shape adaptation (K. Mikolajczyk and C. Schmid, "Scale &
// affine invariant interest point detectors", IJCV 60(1), 2004, section 4.2),
// shared by `harris-affine` and `hessian-affine` (detectors/affine_detectors.cpp).
//
// A region is x = pt + U q, |q| <= region_scale * sigma_i: q is the normalised
// frame, in which the second-moment matrix mu(sigma_i, sigma_d) is isotropic
// at convergence. Each iteration samples the normalised window, re-selects the
// integration scale (maximum over scales of the normalised Laplacian at the
// centre, t in [0.7, 1.4]) and the derivative scale (sigma_d = s sigma_i,
// s in [0.5, 0.75], maximising the isotropy Q = lambda_min(mu) / lambda_max(mu)),
// re-localises the point at the maximum of the detector's own measure in the
// 3x3 neighbourhood of the normalised window (Harris measure, or the
// determinant of the Hessian), and updates U <- U mu^(-1/2), normalised so that
// its largest singular value is 1 (the window is only ever oversampled). It
// stops when 1 - Q < convergence, and rejects a point that does not converge
// within max_iterations, whose U becomes more elongated than max_elongation,
// whose scale leaves [min_sigma, max_sigma], or which drifts off its window.
#include <opencv2/core.hpp>

#include <cmath>
#include <optional>
#include <vector>

#include "detectors/detector2d.hpp"

namespace fb {

struct AffineAdaptationOptions {
  enum class Measure { Harris, Hessian };
  Measure measure = Measure::Harris;
  int max_iterations = 16;
  double convergence = 0.05;    // epsilon_C: stop when 1 - Q < convergence
  double max_elongation = 6.0;  // reject when sigma_max(U) / sigma_min(U) exceeds it
  double region_scale = 3.0;    // region radius = region_scale * sigma_i in the normalised frame
  double alpha = 0.04;          // Harris measure's alpha
  bool reselect_scales = true;  // false: shape only, sigma_i and sigma_d fixed
  bool relocalise = true;       // false: the centre stays where it started
  double min_sigma = 0.8;       // integration scale limits (px)
  double max_sigma = 64.0;
};

// A Gaussian pyramid of a CV_32F image in [0, 1] (pyrDown: level k has pixel
// centres at x / 2^k), with the smoothing each level already carries, in its
// own pixels. Built once per image; const afterwards.
struct AdaptationPyramid {
  std::vector<cv::Mat> level;
  std::vector<double> pre;
  explicit AdaptationPyramid(const cv::Mat& img01, double max_sigma);
};

struct AdaptedRegion {
  cv::Point2d pt;
  cv::Matx22d U;  // symmetric, largest singular value 1
  double sigma_i = 0, sigma_d = 0;
  int iterations = 0;
  // The ellipse (x - pt)^T M (x - pt) <= 1 with M = (U U^T)^(-1) / (region_scale sigma_i)^2.
  AffineShape shape(double region_scale) const;
};

// The diameter of the circle of the ellipse's area (an affine keypoint's size,
// detectors/detector2d.hpp): 2 / det(M)^(1/4).
inline float equal_area_diameter(const AffineShape& s) {
  return static_cast<float>(2.0 / std::sqrt(std::sqrt(double(s.a) * s.c - double(s.b) * s.b)));
}

// Adapts the point (pt, sigma_i, sigma_d) found by a scale-selecting detector;
// nothing when the adaptation is rejected.
std::optional<AdaptedRegion> adapt_affine(const AdaptationPyramid& pyr, cv::Point2d pt, double sigma_i, double sigma_d,
                                          const AffineAdaptationOptions& o);

}  // namespace fb

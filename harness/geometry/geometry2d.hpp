#pragma once
// Planar geometry for the 2D evaluation: homographies, elliptic regions mapped
// through the homography linearised at their centre, and the exact area of the
// intersection of two ellipses (for the region overlap error).
#include <opencv2/core.hpp>

namespace fb {

// Points x with (x - c)^T M (x - c) <= 1, M symmetric positive definite.
struct Ellipse {
  cv::Point2d c;
  cv::Matx22d M;
};

// Circle of radius magnification * size / 2 around a keypoint (size = diameter,
// OpenCV's convention, as cv::evaluateFeatureDetector reads it).
Ellipse keypoint_region(const cv::KeyPoint& kp, double magnification);
Ellipse circle(cv::Point2d c, double r);

cv::Point2d apply_homography(const cv::Matx33d& H, cv::Point2d p);
// Jacobian of the homography at p (its linearisation, the local affinity).
cv::Matx22d homography_jacobian(const cv::Matx33d& H, cv::Point2d p);
// The region mapped by H linearised at its centre: M' = (A M^-1 A^T)^-1.
Ellipse map_ellipse(const Ellipse& e, const cv::Matx33d& H);

double ellipse_area(const Ellipse& e);
// Half width and half height of the axis-aligned bounding box.
cv::Vec2d ellipse_half_extent(const Ellipse& e);
// sqrt(a b) of the semi-axes a, b: the radius of the circle of equal area.
double ellipse_equivalent_radius(const Ellipse& e);
// Scales the shape about its own centre by factor s (axes times s).
Ellipse scale_shape(const Ellipse& e, double s);

// Exact area of the intersection (boundary crossings found numerically to
// ~1e-9 relative, arcs integrated in closed form by Green's theorem).
double intersection_area(const Ellipse& a, const Ellipse& b);
// 1 - |A n B| / |A u B|.
double overlap_error(const Ellipse& a, const Ellipse& b);

}  // namespace fb

#pragma once
// The 2D edge detector interface (registry kind "edge2d").
//
// Contract: detect() takes an 8-bit BGR image (a gray detector converts it with
// cv::COLOR_BGR2GRAY itself, so every detector sees the same input) and returns
//  - map: CV_8U, the image's size, 255 on edge pixels, 0 elsewhere, thin (one
//    pixel across an edge after non-maximum suppression or zero crossing);
//  - points: one per edge pixel of `map`, in row-major order of the pixels:
//    the subpixel edge position (pixel centres at integers), its strength in
//    gray levels per pixel (sqrt of the largest eigenvalue for colour
//    operators, the gradient magnitude for gray ones) and the orientation of
//    the edge normal in radians (-pi/2, pi/2];
//  - gradient: CV_32F, the strength of every pixel (the "gradient image" the
//    2-D reconstruction refines corners on), when the caller asks for it
//    (EdgeRequest::gradient, the default); otherwise it may be left empty, so
//    that a detector whose edges need no such plane (cv::Canny keeps its own)
//    does not compute one nobody reads. A detector that has the plane anyway
//    may return it either way.
// Thresholds are in gray levels per pixel of gradient, for every detector, so
// that settings compare across operators. A detector is const after
// construction and detect() may be called concurrently.
#include <opencv2/core.hpp>
#include <vector>

#include "harness/core/kind.hpp"

namespace fb {

struct EdgePoint {
  cv::Point pixel;     // the pixel of `map` this point belongs to
  cv::Point2f pt;      // subpixel position
  float strength = 0;  // gray levels per pixel
  float angle = 0;     // edge normal, radians in (-pi/2, pi/2]
};

struct EdgeMap {
  cv::Mat map;       // CV_8U 0/255
  cv::Mat gradient;  // CV_32F strength per pixel
  std::vector<EdgePoint> points;
};

// What the caller needs besides the map and the points.
struct EdgeRequest {
  bool gradient = true;  // EdgeMap::gradient, the strength plane of every pixel
};

// Template method: detect() checks the input (non-empty CV_8UC3), calls the
// implementation's find() and checks its map (CV_8U, the image's size) and,
// when requested, its gradient (CV_32F, the image's size).
class Edge2D {
 public:
  virtual ~Edge2D() = default;
  EdgeMap detect(const cv::Mat& bgr8, const EdgeRequest& want = {}) const;
  // True when the operator uses the three channels (false: it sees BGR2GRAY).
  virtual bool uses_color() const = 0;

 protected:
  virtual EdgeMap find(const cv::Mat& bgr8, const EdgeRequest& want) const = 0;
};

template <>
struct Kind<Edge2D> {
  static constexpr const char* name = "edge2d";
  static constexpr const char* what = "edge detector";
};

// Shared steps of the gradient-based operators (detectors/edge2d.cpp).
// Non-maximum suppression of `mag` along the gradient (gx, gy), quantised to
// four directions, keeping pixels with mag >= low; with high > low, hysteresis
// keeps only the 8-connected components that reach `high`. Points are placed
// at the parabola vertex of the three magnitudes across the edge.
EdgeMap nms_edges(const cv::Mat& mag, const cv::Mat& gx, const cv::Mat& gy, double low, double high);
// Keeps the candidates (map != 0) in 8-connected components containing a pixel
// with strength >= high (in place).
void hysteresis(cv::Mat& map, const cv::Mat& strength, double high);
// Rebuilds `points` in row-major pixel order after `map` was pruned.
void prune_points(EdgeMap& e);
// 1-D Gaussian of width sigma (radius ceil(3 sigma)), and its derivative
// normalised so that it returns exactly 1 on the unit ramp f(x) = x.
cv::Mat gaussian_kernel(double sigma);
cv::Mat gaussian_derivative_kernel(double sigma);
// A plane for a returned EdgeMap: this thread's `keep` when the caller has
// released the one returned last (nobody else holds its buffer), else a new
// one, kept for the next call. In a steady state of calls a detector then
// returns its maps without allocating (and faulting in) fresh pages; a map
// still held by the caller is never reused. The contents are not cleared.
cv::Mat recycled_plane(cv::Mat& keep, cv::Size size, int type);

}  // namespace fb

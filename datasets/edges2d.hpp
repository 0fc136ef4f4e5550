#pragma once
// Synthetic colour images with exact ground-truth edges (registry kind
// "edgeset2d"): polygons and ellipses, one per cell of a grid so that no two
// shapes touch, over a uniform background. Each shape's colour is either an
// ordinary one, whose gray value (cv::COLOR_BGR2GRAY) differs from the
// background's by `contrast`, or an isoluminant one: the same gray value as the
// background to the last bit, a different hue (colour distance at least
// `iso_distance`). Rendered 4x supersampled (antialiased), then blurred and
// noised. The ground truth is the digital (8-connected, one pixel thick) curve
// of every boundary: a pixel is an edge pixel when its centre lies within
// max(|n_x|, |n_y|) / 2 of the boundary (n its normal), which is the "naive"
// digital line a thin detector can match one to one.
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "harness/core/kind.hpp"
#include "harness/core/footprint.hpp"

namespace fb {

struct EdgeShape {
  bool curved = false;               // ellipse (one curved side) or polygon (straight sides)
  std::vector<cv::Point2d> corners;  // polygon vertices, in order (pixel centres at integers)
  cv::Point2d center;
  cv::Size2d semi_axes;  // ellipse
  double angle_deg = 0;  // ellipse
  bool isoluminant = false;
  cv::Vec3b color;
};

struct EdgeSide {
  int shape = 0;
  bool curved = false;
  bool isoluminant = false;
};

struct EdgeItem {
  std::string id;
  cv::Mat image;  // BGR, 8 bit
  cv::Mat truth;  // CV_8U: 0 no edge, 1 ordinary edge pixel, 2 isoluminant edge pixel
  cv::Mat side;   // CV_32S: index into `sides` on edge pixels, -1 elsewhere
  cv::Mat foot;   // CV_32FC4 on edge pixels: nearest boundary point (x, y) and unit normal (nx, ny)
  std::vector<EdgeShape> shapes;
  std::vector<EdgeSide> sides;
  cv::Vec3b background;
};

struct EdgeSynthOptions {
  cv::Size size{256, 192};
  int cell = 64;                      // px; grid of size / cell cells, one shape each
  double contrast = 40;               // gray-level difference of ordinary shapes
  double isoluminant_fraction = 0.5;  // share of isoluminant shapes
  double ellipse_fraction = 0.5;      // share of ellipses (the rest: polygons of 3 to 5 corners)
  double iso_distance = 80;           // minimum BGR distance of an isoluminant pair
  double blur = 1.0;                  // Gaussian sigma (px) after rendering
  double noise = 0;                   // Gaussian noise sigma (gray levels, per channel)
};

// One image; the same seed gives the same image.
EdgeItem synthetic_edge_image(const EdgeSynthOptions& o, std::uint64_t seed);
// Gray value exactly as cv::cvtColor(BGR2GRAY) computes it.
int gray_of(const cv::Vec3b& bgr);

class EdgeDataset {
 public:
  virtual ~EdgeDataset() = default;
  virtual std::vector<EdgeItem> load(std::uint64_t seed) const = 0;
  virtual size_t count() const = 0;
  virtual Footprint footprint() const { return {}; }  // harness/core/footprint.hpp
};

template <>
struct Kind<EdgeDataset> {
  static constexpr const char* name = "edgeset2d";
  static constexpr const char* what = "edge dataset";
};

}  // namespace fb

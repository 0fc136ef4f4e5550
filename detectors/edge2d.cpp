// Shared steps of the edge operators: non-maximum suppression with parabolic
// subpixel placement, hysteresis, Gaussian kernels (see detectors/edge2d.hpp).
#include "detectors/edge2d.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "harness/core/errors.hpp"

namespace fb {

EdgeMap Edge2D::detect(const cv::Mat& bgr8, const EdgeRequest& want) const {
  expects(!bgr8.empty(), "edge detect: empty image");
  if (bgr8.type() != CV_8UC3)
    precondition_failed("edge detect: expected an 8-bit 3-channel (BGR) image, got type " +
                        std::to_string(bgr8.type()));
  EdgeMap e = find(bgr8, want);
  if (e.map.size() != bgr8.size() || e.map.type() != CV_8U)
    precondition_failed("edge detect: the edge map is not CV_8U of the image's size");
  if (want.gradient && (e.gradient.size() != bgr8.size() || e.gradient.type() != CV_32F))
    precondition_failed("edge detect: the requested gradient plane is not CV_32F of the image's size");
  return e;
}

cv::Mat recycled_plane(cv::Mat& keep, cv::Size size, int type) {
  // The count read atomically (CV_XADD of 0, acquire-release as OpenCV's own
  // release): a caller on another thread that dropped its copy is seen done.
  if (keep.empty() || keep.size() != size || keep.type() != type || keep.u == nullptr ||
      CV_XADD(&keep.u->refcount, 0) != 1)
    keep = cv::Mat(size, type);
  return keep;
}

cv::Mat gaussian_kernel(double sigma) {
  const int r = std::max(1, static_cast<int>(std::ceil(3 * sigma)));
  cv::Mat k(2 * r + 1, 1, CV_32F);
  double s = 0;
  for (int i = -r; i <= r; ++i) s += std::exp(-0.5 * i * i / (sigma * sigma));
  for (int i = -r; i <= r; ++i) k.at<float>(i + r) = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)) / s);
  return k;
}

cv::Mat gaussian_derivative_kernel(double sigma) {
  const cv::Mat g = gaussian_kernel(sigma);
  const int r = g.rows / 2;
  // Correlation: out(x) = sum_k d[k] f(x + k); on f = x this is sum_k k d[k] = 1.
  double m = 0;
  for (int i = -r; i <= r; ++i) m += double(i) * i * g.at<float>(i + r);
  cv::Mat d(g.rows, 1, CV_32F);
  for (int i = -r; i <= r; ++i) d.at<float>(i + r) = static_cast<float>(i * g.at<float>(i + r) / m);
  return d;
}

void hysteresis(cv::Mat& map, const cv::Mat& strength, double high) {
  cv::Mat labels;
  const int n = cv::connectedComponents(map, labels, 8, CV_32S);
  std::vector<char> keep(n, 0);
  for (int y = 0; y < map.rows; ++y)
    for (int x = 0; x < map.cols; ++x)
      if (map.at<uchar>(y, x) && strength.at<float>(y, x) >= high) keep[labels.at<int>(y, x)] = 1;
  for (int y = 0; y < map.rows; ++y)
    for (int x = 0; x < map.cols; ++x)
      if (map.at<uchar>(y, x) && !keep[labels.at<int>(y, x)]) map.at<uchar>(y, x) = 0;
}

void prune_points(EdgeMap& e) {
  std::vector<EdgePoint> kept;
  kept.reserve(e.points.size());
  for (const auto& p : e.points)
    if (e.map.at<uchar>(p.pixel)) kept.push_back(p);
  e.points.swap(kept);
}

EdgeMap nms_edges(const cv::Mat& mag, const cv::Mat& gx, const cv::Mat& gy, double low, double high) {
  EdgeMap e;
  e.gradient = mag;
  e.map = cv::Mat::zeros(mag.size(), CV_8U);
  const int W = mag.cols, H = mag.rows;
  for (int y = 1; y + 1 < H; ++y) {
    const float* m = mag.ptr<float>(y);
    for (int x = 1; x + 1 < W; ++x) {
      const float v = m[x];
      if (v < low || v <= 0) continue;
      const float dx = gx.at<float>(y, x), dy = gy.at<float>(y, x);
      // Quantise the gradient direction to 0, 45, 90, 135 degrees.
      double a = std::atan2(dy, dx);
      if (a <= -M_PI / 2) a += M_PI;
      if (a > M_PI / 2) a -= M_PI;
      int sx, sy;
      const double ad = a * 180 / M_PI;
      if (std::fabs(ad) < 22.5) sx = 1, sy = 0;
      else if (std::fabs(ad) > 67.5) sx = 0, sy = 1;
      else if (ad > 0) sx = 1, sy = 1;
      else sx = 1, sy = -1;
      const float m0 = mag.at<float>(y - sy, x - sx), m1 = mag.at<float>(y + sy, x + sx);
      // Ties broken one way so that a plateau two pixels wide yields one pixel.
      if (!(v > m0 && v >= m1)) continue;
      e.map.at<uchar>(y, x) = 255;
      const double den = m0 - 2.0 * v + m1;
      double t = den < 0 ? 0.5 * (m0 - m1) / den : 0.0;
      t = std::max(-0.5, std::min(0.5, t));
      EdgePoint p;
      p.pixel = {x, y};
      p.pt = cv::Point2f(static_cast<float>(x + t * sx), static_cast<float>(y + t * sy));
      p.strength = v;
      p.angle = static_cast<float>(a);
      e.points.push_back(p);
    }
  }
  if (high > low) {
    hysteresis(e.map, mag, high);
    prune_points(e);
  }
  return e;
}

}  // namespace fb

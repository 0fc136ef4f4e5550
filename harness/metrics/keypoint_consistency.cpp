#include "harness/metrics/keypoint_consistency.hpp"

#include <cmath>
#include <limits>

namespace fb {
namespace {

// Whether the keypoints carry a property at all: some differ from the first.
template <class F>
bool varies(const std::vector<cv::KeyPoint>& k, F f) {
  for (const auto& p : k)
    if (f(p) != f(k.front())) return true;
  return false;
}

}  // namespace

KeypointConsistency keypoint_consistency(const std::vector<cv::KeyPoint>& a, const std::vector<cv::KeyPoint>& b,
                                         const cv::Matx33d& H, const std::vector<std::pair<int, int>>& matches,
                                         double max_angle_deg, double min_size_ratio) {
  KeypointConsistency r;
  if (matches.empty()) {
    r.orientation_why = r.scale_why = "no correspondence";
    return r;
  }
  auto angle = [](const cv::KeyPoint& k) { return k.angle; };
  auto size = [](const cv::KeyPoint& k) { return k.size; };
  const bool oriented = (varies(a, angle) || varies(b, angle)) && a.front().angle >= 0;
  const bool scaled = varies(a, size) || varies(b, size);
  int n_angle = 0, ok_angle = 0, ok_size = 0;
  for (const auto& [i, j] : matches) {
    const cv::KeyPoint &ka = a[i], &kb = b[j];
    const cv::Vec3d p(ka.pt.x, ka.pt.y, 1);
    const double w = H(2, 0) * p[0] + H(2, 1) * p[1] + H(2, 2);
    const double u = (H(0, 0) * p[0] + H(0, 1) * p[1] + H(0, 2)) / w;
    const double v = (H(1, 0) * p[0] + H(1, 1) * p[1] + H(1, 2)) / w;
    const cv::Matx22d J((H(0, 0) - u * H(2, 0)) / w, (H(0, 1) - u * H(2, 1)) / w, (H(1, 0) - v * H(2, 0)) / w,
                        (H(1, 1) - v * H(2, 1)) / w);
    if (oriented && ka.angle >= 0 && kb.angle >= 0) {
      const double t = ka.angle * CV_PI / 180;
      const cv::Vec2d d = J * cv::Vec2d(std::cos(t), std::sin(t));
      double e = std::fabs(std::remainder(kb.angle - std::atan2(d[1], d[0]) * 180 / CV_PI, 360.0));
      ++n_angle;
      if (e < max_angle_deg) ++ok_angle;
    }
    const double expected = ka.size * std::sqrt(std::fabs(cv::determinant(J)));
    const double ratio = std::min<double>(expected, kb.size) / std::max<double>(expected, kb.size);
    if (ratio > min_size_ratio) ++ok_size;
  }
  if (!oriented) r.orientation_why = "the detector gives no orientation (one angle for every keypoint)";
  else if (n_angle == 0) r.orientation_why = "no correspondence with an orientation on both sides";
  else r.orientation = static_cast<double>(ok_angle) / n_angle;
  if (!scaled) r.scale_why = "the detector gives no scale (one size for every keypoint)";
  else r.scale = static_cast<double>(ok_size) / matches.size();
  return r;
}

namespace metrics {
const MetricTable& keypoint_consistency_metrics() {
  static const char* kSrc = "OpenCV features2d test_detectors_invariance: angle error < 15 deg, size ratio > 0.8";
  static const MetricTable t = {
      {"orientation_consistency", Direction::Higher, Unit::Ratio,
       "share of the region correspondences whose angle agrees with A's carried by the linearised H within 15 deg; "
       "null for a detector without orientation or without correspondence",
       kSrc},
      {"scale_consistency", Direction::Higher, Unit::Ratio,
       "share of the region correspondences with min/max of size_b and size_a sqrt(|det J|) above 0.8; null for a "
       "detector without scale or without correspondence",
       kSrc},
  };
  return t;
}
}  // namespace metrics

}  // namespace fb

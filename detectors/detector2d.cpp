#include "detectors/detector2d.hpp"

#include <algorithm>
#include <string>

#include "harness/core/errors.hpp"

namespace fb {

void canonical_order(std::vector<cv::KeyPoint>& kps) {
  std::sort(kps.begin(), kps.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
    if (a.response != b.response) return a.response > b.response;
    if (a.pt.y != b.pt.y) return a.pt.y < b.pt.y;
    if (a.pt.x != b.pt.x) return a.pt.x < b.pt.x;
    if (a.size != b.size) return a.size < b.size;
    if (a.angle != b.angle) return a.angle < b.angle;
    return a.octave < b.octave;
  });
}

std::vector<cv::KeyPoint> Detector2D::detect(const cv::Mat& gray8) const {
  expects(!gray8.empty(), "detect: empty image");
  if (gray8.type() != CV_8UC1)
    precondition_failed("detect: expected an 8-bit single-channel image, got type " + std::to_string(gray8.type()) +
                        " with " + std::to_string(gray8.channels()) + " channel(s)");
  std::vector<cv::KeyPoint> kps = find(gray8);
  canonical_order(kps);
  return kps;
}

}  // namespace fb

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

namespace {
void check_image(const cv::Mat& gray8) {
  expects(!gray8.empty(), "detect: empty image");
  if (gray8.type() != CV_8UC1)
    precondition_failed("detect: expected an 8-bit single-channel image, got type " + std::to_string(gray8.type()) +
                        " with " + std::to_string(gray8.channels()) + " channel(s)");
}
}  // namespace

std::vector<cv::KeyPoint> Detector2D::detect(const cv::Mat& gray8, const InputSource& source) const {
  check_image(gray8);
  std::vector<cv::KeyPoint> kps = find_from(gray8, source);
  canonical_order(kps);
  return kps;
}

Regions2D Detector2D::detect_regions(const cv::Mat& gray8, const InputSource& source) const {
  check_image(gray8);
  Regions2D r = find_regions(gray8, source);
  if (r.shapes.empty()) {
    canonical_order(r.keypoints);
    return r;
  }
  if (r.shapes.size() != r.keypoints.size())
    precondition_failed("detect: " + std::to_string(r.shapes.size()) + " affine shapes for " +
                        std::to_string(r.keypoints.size()) + " keypoints");
  for (const AffineShape& s : r.shapes)
    if (!(s.a > 0 && s.c > 0 && double(s.a) * s.c - double(s.b) * s.b > 0))
      precondition_failed("detect: affine shape [" + std::to_string(s.a) + " " + std::to_string(s.b) + "; " +
                          std::to_string(s.b) + " " + std::to_string(s.c) + "] is not positive definite");
  // Canonical order of the keypoints, the shapes carried along.
  std::vector<cv::KeyPoint> sorted = r.keypoints;
  for (size_t i = 0; i < sorted.size(); ++i) sorted[i].class_id = static_cast<int>(i);
  canonical_order(sorted);
  Regions2D out;
  out.keypoints.reserve(sorted.size());
  out.shapes.reserve(sorted.size());
  for (cv::KeyPoint k : sorted) {
    out.shapes.push_back(r.shapes[static_cast<size_t>(k.class_id)]);
    k.class_id = r.keypoints[static_cast<size_t>(k.class_id)].class_id;
    out.keypoints.push_back(k);
  }
  return out;
}

}  // namespace fb

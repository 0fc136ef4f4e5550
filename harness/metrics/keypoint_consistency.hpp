#pragma once
// Orientation and scale consistency of corresponding keypoints, as OpenCV's
// detector invariance tests (modules/features2d/test/
// test_detectors_invariance.impl.hpp): of the region correspondences, the
// share whose orientation agrees within 15 degrees, and the share whose size
// ratio exceeds 0.8, after carrying A's keypoint through the homography
// linearised at its centre (J = dH/dx at x_a): expected angle = angle of
// J (cos a, sin a), expected size = size_a sqrt(|det J|). A detector that gives
// every keypoint the same angle (or none: angle -1) has no orientation, one
// that gives them all the same size has no scale: those shares are then null.
#include <opencv2/core.hpp>

#include <string>
#include <utility>
#include <vector>

#include "harness/metrics/metric_decl.hpp"

namespace fb {

struct KeypointConsistency {
  double orientation = std::numeric_limits<double>::quiet_NaN();  // share with angle error < max_angle_deg
  double scale = std::numeric_limits<double>::quiet_NaN();        // share with size ratio > min_size_ratio
  std::string orientation_why, scale_why;                         // why a share is null
};

KeypointConsistency keypoint_consistency(const std::vector<cv::KeyPoint>& a, const std::vector<cv::KeyPoint>& b,
                                         const cv::Matx33d& H, const std::vector<std::pair<int, int>>& matches,
                                         double max_angle_deg = 15.0, double min_size_ratio = 0.8);

namespace metrics {
const MetricTable& keypoint_consistency_metrics();
}  // namespace metrics

}  // namespace fb

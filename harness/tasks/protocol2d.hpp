#pragma once
// The HPatches-sequence protocol's part of a matching2d record
// (harness/metrics/hpatches_protocol.hpp): MMA@1..10 px, the mutual-NN
// homography's corner error and AUC terms, and the "protocol" object that
// records the matcher, the estimator, its threshold and the keypoint budget.
#include "harness/metrics/hpatches_protocol.hpp"
#include "harness/tasks/task.hpp"

namespace fb {

void score_hpatches_protocol(json& rec, const Described& a, const Described& b, DistanceType dt, const cv::Matx33d& H,
                             cv::Size size_a, const HPatchesProtocolOptions& o);

}  // namespace fb

#include "harness/tasks/protocol2d.hpp"

namespace fb {

void score_hpatches_protocol(json& rec, const Described& a, const Described& b, DistanceType dt, const cv::Matx33d& H,
                             cv::Size size_a, const HPatchesProtocolOptions& o) {
  const HPatchesProtocolResult r = hpatches_protocol(a, b, dt, H, size_a, o);
  set_metric(rec, "protocol_n_a", r.n_a, "");
  set_metric(rec, "protocol_n_b", r.n_b, "");
  set_metric(rec, "mnn_matches", r.matches, "");
  const auto& mt = metrics::mma_thresholds_px();
  for (size_t k = 0; k < mt.size(); ++k)
    set_metric(rec, "mma_" + std::to_string(static_cast<int>(mt[k])) + "px", r.mma[k],
               "no mutual nearest-neighbour match");
  set_metric(rec, "mnn_homography_corner_error_px", r.corner_error_px, r.why);
  const auto& at = metrics::homography_auc_thresholds_px();
  for (size_t k = 0; k < at.size(); ++k)
    set_metric(rec, "homography_auc_" + std::to_string(static_cast<int>(at[k])) + "px", r.auc[k], "");
  rec["protocol"] = {{"name", "hpatches-sequences"},
                     {"matcher", "mutual nearest neighbours"},
                     {"distance", dt == DistanceType::Hamming ? "hamming" : "l2"},
                     {"keypoint_budget", o.keypoint_budget},
                     {"budget_rule", "strongest response per image (0: all keypoints)"},
                     {"estimator", "cv::findHomography RANSAC"},
                     {"ransac_threshold_px", o.ransac_threshold},
                     {"ransac_iterations", o.ransac_iterations},
                     {"ransac_confidence", o.ransac_confidence},
                     {"mma_thresholds_px", mt},
                     {"auc_thresholds_px", at}};
}

}  // namespace fb

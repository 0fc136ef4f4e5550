#include "harness/metrics/metric_decl.hpp"

#include <stdexcept>

#include "datasets/range_scan.hpp"  // scan_class_names()

namespace fb::metrics {
namespace {
constexpr Direction H = Direction::Higher, L = Direction::Lower, N = Direction::None;

const char* kSrcDiag = "featbench diagnostic (not a benchmark metric)";
const char* kSrcVgg = "Mikolajczyk et al., IJCV 65 (2005); VGG repeatability.m; vlbenchmarks RepeatabilityBenchmark.m";
const char* kSrcSchmid = "Schmid, Mohr, Bauckhage, IJCV 37 (2000)";
const char* kSrcDescperf = "Mikolajczyk & Schmid, PAMI 27(10) (2005); VGG descperf.m";
const char* kSrcHPatches = "HPatches homography estimation (mean corner error, accuracy at 1/3/5 px)";
const char* kSrcBsds = "BSDS boundary benchmark: Martin, Fowlkes, Malik, PAMI 26(5) (2004)";
const char* kSrcPratt = "Pratt, Digital Image Processing (1978)";
const char* kSrcBellaire = "Bellaire et al., SSIAI 1998, sec. III (detectors/reconstruction2d.hpp)";
const char* kSrcTombari = "Tombari, Salti, Di Stefano, IJCV 102 (2013)";
const char* kSrcPclMatch = "PCL features tutorial (seed 000): NN distance-ratio sweep, area under precision/recall";
const char* kSrc3DMatch =
    "3DMatch (Zeng et al., CVPR 2017) / PPFNet (Deng et al., CVPR 2018): tau1 = epsilon, tau2 = 5%";
const char* kSrcNormals = "featbench: angle to the dataset's analytic normals carried through the transform";
const char* kSrcVfh = "PCL features tutorial (seed 000); Rusu et al., VFH, IROS 2010: top-1 / top-k retrieval";
const char* kSrcSemantic3D = "Semantic3D metric (DESIGN.md); MMM seed: Agrawal, Nakazawa, Takemura, ICRA 2009";
const char* kSrcMrf = "MMM seed (Agrawal et al., ICRA 2009): alpha-expansion MRF smoothing";
const char* kSrcFpr95 = "Brown, Hua, Winder, PAMI 33(1) (2011): FPR at 95% recall (HPatches verification)";
const char* kSrcRecallAtN = "Torii et al., CVPR 2013; Arandjelovic et al., NetVLAD, CVPR 2016: Recall@N";
const char* kSrcNewPlace =
    "Cummins & Newman, FAB-MAP, IJRR 27(6) (2008): new-place hypothesis (mean-field place model)";
const char* kSrcLoopClosure = "Cummins & Newman, FAB-MAP, IJRR 27(6) (2008); Lowry et al., T-RO 32(1) (2016)";
const char* kSrcWilson = "Wilson score interval, JASA 22 (1927); Agresti & Coull, Am. Stat. 52 (1998)";
const char* kSrcF1 =
    "CGAL Classification::Evaluation::f1_score / mean_f1_score; ISPRS 3D labelling benchmark (Niemeyer et al. 2014)";
const char* kSrcKosecka = "Kosecka et al., CVPR 2003, as the seed (Robertson, Introduction to SLAM II) reports it";

const char* kSrcRetrieval =
    "Philbin et al., CVPR 2007 (mAP, spatial re-ranking); Sivic & Zisserman, ICCV 2003; seed 001 (Schmid)";

const std::vector<std::string> kEdgeClasses = {"", "_iso", "_ord"};
const std::vector<std::string> kNormalPrefixes = {"scene_"};
}  // namespace

const std::vector<double>& homography_success_thresholds_px() {
  static const std::vector<double> v = {1.0, 3.0, 5.0};
  return v;
}

// The names' part of each threshold: "1", "3", "5" (homography_success_1px, ...).
std::vector<std::string> homography_px_names() {
  std::vector<std::string> out;
  for (double px : homography_success_thresholds_px()) out.push_back(std::to_string(static_cast<int>(px)));
  return out;
}

const MetricTable& repeatability2d_metrics() {
  static const MetricTable t = {
      {"n_a", N, Unit::Count, "keypoints detected in image A (the item)", kSrcDiag},
      {"n_b", N, Unit::Count, "keypoints detected in image B (the transformed or paired image)", kSrcDiag},
      {"n_a_common", N, Unit::Count, "regions of A in the common part (bbox inside A, projection's bbox inside B)",
       kSrcVgg},
      {"n_b_common", N, Unit::Count, "regions of B in the common part", kSrcVgg},
      {"correspondences", H, Unit::Count,
       "one-to-one region pairs with overlap error < overlap_threshold (0.4), 30 px normalisation, greedy by error",
       kSrcVgg},
      {"repeatability", H, Unit::Ratio, "correspondences / min(n_a_common, n_b_common); null when that is 0", kSrcVgg},
      {"mean_overlap_error", L, Unit::Ratio,
       "mean overlap error 1 - |Ra n Rb| / |Ra u Rb| of the correspondences; null when none", kSrcVgg},
      {"localisation_error_px", L, Unit::Px, "mean |H xa - xb| over the correspondences (image-B px); null when none",
       kSrcVgg},
      {"point_n_a", N, Unit::Count, "points of A in the common part (= n_a_common)", kSrcSchmid},
      {"point_n_b", N, Unit::Count, "points of B in the common part (= n_b_common)", kSrcSchmid},
      {"point_correspondences", H, Unit::Count,
       "one-to-one pairs with |H xa - xb| < point_tolerance (1.5 px), greedy by distance", kSrcSchmid},
      {"point_repeatability", H, Unit::Ratio, "point_correspondences / min(point_n_a, point_n_b); null when that is 0",
       kSrcSchmid},
      {"point_localisation_error_px", L, Unit::Px, "mean |H xa - xb| over the point correspondences; null when none",
       kSrcSchmid},
  };
  return t;
}

const MetricTable& matching2d_metrics() {
  static const MetricTable t = {
      {"n_a", N, Unit::Count, "keypoints of A the descriptor kept", kSrcDiag},
      {"n_b", N, Unit::Count, "keypoints of B the descriptor kept", kSrcDiag},
      {"rejected_a", N, Unit::Count, "keypoints of A the descriptor removed (region leaves the image, or flat patch)",
       kSrcDiag},
      {"rejected_flat_a", N, Unit::Count, "of rejected_a, those removed for a zero-variance (ZNCC) patch", kSrcDiag},
      {"n_a_common", N, Unit::Count, "described keypoints of A in the common part", kSrcDescperf},
      {"n_b_common", N, Unit::Count, "described keypoints of B in the common part", kSrcDescperf},
      {"correspondences", N, Unit::Count,
       "maximum one-to-one matching of region pairs with overlap error < overlap_threshold (0.5): the recall "
       "denominator",
       kSrcDescperf},
      {"matching_score", H, Unit::Ratio,
       "correct NN matches (each B region credited once) / min(n_a_common, n_b_common); null when that is 0",
       kSrcDescperf},
      {"average_precision", H, Unit::Ratio,
       "non-interpolated AP over the strategy's ranking (precision at each credited correct match) / correspondences; "
       "null when none",
       kSrcDescperf},
      {"matches", N, Unit::Count,
       "matches at the operating point (ratio < 0.8, distance < threshold; every NN for nn/mutual)", kSrcDescperf},
      {"correct_matches", H, Unit::Count, "operating-point matches whose region pair has overlap error < 0.5",
       kSrcDescperf},
      {"precision", H, Unit::Ratio, "correct_matches / matches at the operating point; null when no match",
       kSrcDescperf},
      {"recall", H, Unit::Ratio, "credited correct operating-point matches / correspondences; null when none",
       kSrcDescperf},
      {"homography_inlier_ratio", H, Unit::Ratio,
       "cv::findHomography RANSAC inliers / operating-point matches; null with < 4 matches or no model", kSrcHPatches},
      {"homography_corner_error_px", L, Unit::Px,
       "mean distance of A's four corners mapped by the estimate and by the true H; null as the inlier ratio",
       kSrcHPatches},
      {"homography_success_{}px", H, Unit::Indicator,
       "1 when homography_corner_error_px <= {} px, else 0 (mean over cases: accuracy)", kSrcHPatches,
       homography_px_names()},
  };
  return t;
}

const MetricTable& matching3d_metrics() {
  static const MetricTable t = {
      {"model_keypoints", N, Unit::Count, "keypoints detected on the model", kSrcDiag},
      {"scene_keypoints", N, Unit::Count, "keypoints detected on the scene", kSrcDiag},
      {"invalid_descriptors", N, Unit::Count,
       "model + scene keypoints with an invalid descriptor (NaN normal, empty neighbourhood), excluded", kSrcDiag},
      {"possible_matches", N, Unit::Count,
       "valid scene keypoints with a moved model keypoint within epsilon (2) mesh resolutions", kSrcPclMatch},
      {"matches", N, Unit::Count, "valid scene descriptors with a nearest valid model descriptor (L2)", kSrcPclMatch},
      {"correct_matches", H, Unit::Count,
       "NN matches whose keypoints the true motion puts within epsilon mesh resolutions", kSrcPclMatch},
      {"inlier_ratio", H, Unit::Ratio, "correct_matches / matches; null when no valid scene descriptor", kSrc3DMatch},
      {"precision_recall_auc", H, Unit::Ratio,
       "AP over the NN distance-ratio ranking / possible_matches, capped at 1; null when possible_matches is 0",
       kSrcPclMatch},
      {"feature_match_recall", H, Unit::Indicator, "1 when inlier_ratio > tau2 (0.05), else 0; mean over cases: FMR",
       kSrc3DMatch},
      {"fpr_at_95_recall", L, Unit::Ratio,
       "share of wrong NN matches accepted at the smallest distance-ratio threshold that accepts 95% of the correct "
       "ones; null without correct or wrong matches",
       kSrcFpr95},
      {"registration_inliers", N, Unit::Count, "NN matches within ransac_threshold of the RANSAC estimate",
       kSrc3DMatch},
      {"registration_rmse", L, Unit::Length,
       "RMSE (mesh resolutions) between the model moved by the estimate and by the true motion, over every model "
       "point; on a dataset's own pairs (fragments-3dmatch) in metres, 3DMatch's gt_info form when gt.info exists "
       "(record.registration.rmse_form); null when RANSAC found no motion",
       kSrc3DMatch},
      {"registration_recall", H, Unit::Indicator,
       "1 when registration_rmse < registration_rmse threshold (8 mesh resolutions), else 0; on fragments-3dmatch "
       "pairs 1 when registration_rmse <= 0.2 m, null on consecutive pairs (j = i + 1); mean over cases: "
       "registration recall",
       kSrc3DMatch},
      // The per-scene aggregate record of a fragments-3dmatch scene (one per
      // component set; case id <label>/<components>/scene/aggregate).
      {"scene_pairs", N, Unit::Count, "scene aggregate: the gt.log pairs of the scene", kSrc3DMatch},
      {"scene_non_consecutive_pairs", N, Unit::Count,
       "scene aggregate: pairs with j > i + 1 (those registration recall counts)", kSrc3DMatch},
      {"scene_registered_pairs", H, Unit::Count, "scene aggregate: non-consecutive pairs with registration_recall 1",
       kSrc3DMatch},
      {"scene_failed_pairs", L, Unit::Count,
       "scene aggregate: pair records that failed (counted as not registered, feature_match_recall 0)", kSrcDiag},
      {"scene_registration_recall", H, Unit::Ratio,
       "scene aggregate: scene_registered_pairs / scene_non_consecutive_pairs (3DMatch's recall of one scene; its "
       "mean over the aggregate records is the mean over scenes); null without non-consecutive pairs or without "
       "registration",
       kSrc3DMatch},
      {"scene_feature_match_recall", H, Unit::Ratio,
       "scene aggregate: mean feature_match_recall over every pair of the scene (3DMatch's per-scene FMR)",
       kSrc3DMatch},
      {"scene_mean_inlier_ratio", H, Unit::Ratio,
       "scene aggregate: mean inlier_ratio over the scene's pairs that have one", kSrc3DMatch},
  };
  return t;
}

const MetricTable& normals3d_metrics() {
  static const MetricTable t = {
      {"{}normal_error_mean_deg", L, Unit::Degrees,
       "mean angle between estimated and reference normals (sign ignored); null without reference normals", kSrcNormals,
       kNormalPrefixes},
      {"{}normal_error_p95_deg", L, Unit::Degrees, "95th percentile of that angle; null without reference normals",
       kSrcNormals, kNormalPrefixes},
  };
  return t;
}

const MetricTable& repeatability3d_metrics() {
  static const MetricTable t = {
      {"model_points", N, Unit::Count, "points of the model cloud", kSrcDiag},
      {"scene_points", N, Unit::Count, "points of the scene cloud", kSrcDiag},
      {"mesh_resolution", N, Unit::Length, "model's mesh resolution: mean nearest-neighbour distance", kSrcTombari},
      {"scene_mesh_resolution", N, Unit::Length, "scene's mean nearest-neighbour distance", kSrcDiag},
      {"model_keypoints", N, Unit::Count, "keypoints detected on the model", kSrcDiag},
      {"scene_keypoints", N, Unit::Count, "keypoints detected on the scene", kSrcDiag},
      {"visible", N, Unit::Count, "moved model keypoints with a scene point within 1 mesh resolution", kSrcTombari},
      {"absolute_repeatability", H, Unit::Count,
       "visible model keypoints with a scene keypoint within epsilon (1.5) mesh resolutions", kSrcTombari},
      {"relative_repeatability", H, Unit::Ratio, "absolute_repeatability / visible; null when none is visible",
       kSrcTombari},
  };
  return t;
}

const MetricTable& edges_metrics() {
  static const MetricTable t = {
      {"n_true{}", N, Unit::Count, "true edge pixels of the class", kSrcBsds, kEdgeClasses},
      {"n_detected{}", N, Unit::Count, "detected pixels (after thinning) whose nearest true pixel is of the class",
       kSrcBsds, kEdgeClasses},
      {"matched{}", H, Unit::Count, "true pixels of the class matched one to one within tolerance_px (2)", kSrcBsds,
       kEdgeClasses},
      {"precision{}", H, Unit::Ratio, "matched detections / detections of the class; null when none detected", kSrcBsds,
       kEdgeClasses},
      {"recall{}", H, Unit::Ratio, "matched true pixels / true pixels of the class; null when none true", kSrcBsds,
       kEdgeClasses},
      {"f{}", H, Unit::Ratio, "2PR / (P + R), 0 when P + R = 0; null when P or R is null", kSrcBsds, kEdgeClasses},
      {"fom{}", H, Unit::Ratio,
       "Pratt: sum over detections of 1 / (1 + alpha d^2) / max(n_true, n_detected), alpha = fom_alpha (1/9)",
       kSrcPratt, kEdgeClasses},
      {"localisation_error{}_px", L, Unit::Px,
       "mean distance of matched detections' subpixel points from the true boundary tangent; null when none matched",
       kSrcBsds, kEdgeClasses},
      {"straight_curved_accuracy", H, Unit::Ratio,
       "share of segment points near a true side whose straight/curved label is the side's; null when none",
       kSrcBellaire},
      {"corner_recall", H, Unit::Ratio,
       "true corners with a refined corner within corner_radius_px (4), one to one nearest first; null when no true "
       "corner",
       kSrcBellaire},
      {"corner_error_px", L, Unit::Px,
       "mean distance of the matched refined corners to the true corners; null when none found", kSrcBellaire},
      {"corner_error_unrefined_px", L, Unit::Px,
       "the same distance for the corners before refinement; null when none found", kSrcBellaire},
      {"n_corners_true", N, Unit::Count, "true polygon corners in the image", kSrcDiag},
      {"n_corners", N, Unit::Count, "corners the reconstruction found", kSrcDiag},
      {"n_segments", N, Unit::Count, "segments the reconstruction found", kSrcDiag},
  };
  return t;
}

const MetricTable& recognition3d_metrics() {
  static const MetricTable t = {
      {"objects", N, Unit::Count, "objects in the dataset", kSrcDiag},
      {"database_views", N, Unit::Count, "described even-numbered views (the database)", kSrcDiag},
      {"query_views", N, Unit::Count, "described odd-numbered views (the queries)", kSrcDiag},
      {"failed_views", L, Unit::Count, "views whose descriptor threw or came back empty", kSrcDiag},
      {"top1_accuracy", H, Unit::Ratio, "queries whose nearest database view (L2) is of the true object / query_views",
       kSrcVfh},
      {"top5_accuracy", H, Unit::Ratio, "queries with the true object among the 5 nearest database views / query_views",
       kSrcVfh},
  };
  return t;
}

const MetricTable& places_metrics() {
  static const MetricTable t = {
      {"frames", N, Unit::Count, "frames of the test route", kSrcDiag},
      {"recall_at_{}",
       H,
       Unit::Ratio,
       "share of route frames whose {} best-scored places (single view) hold a place within positive_hops of the "
       "true one; ties ranked against the frame; mapped frames only when places are withheld",
       kSrcRecallAtN,
       {"1", "5", "10"}},
      {"recall_at_100_precision", H, Unit::Ratio,
       "largest share of frames correctly closed by single-view decisions (confidence C(best)/sum C) at a threshold "
       "with no wrong decision; frames of withheld places are queries without a true match",
       kSrcLoopClosure},
      {"loop_closure_ap", H, Unit::Ratio, "area under that precision-recall curve (sum of precision x recall step)",
       kSrcLoopClosure},
      {"places", N, Unit::Count, "places in the world's graph", kSrcDiag},
      {"boundary_frames", N, Unit::Count, "route frames showing a neighbouring place (transitions)", kSrcDiag},
      {"degraded_frames", N, Unit::Count, "route frames heavily degraded", kSrcDiag},
      {"occluded_frames", N, Unit::Count, "route frames mostly occluded by another place's texture", kSrcDiag},
      {"database_views", N, Unit::Count, "representative views in the recognizer's database", kSrcDiag},
      {"database_features", N, Unit::Count, "descriptors in the recognizer's database", kSrcDiag},
      {"baum_welch_iterations", N, Unit::Count,
       "Baum-Welch iterations when the filter learned its transitions (else 0)", kSrcDiag},
      {"single_view_accuracy", H, Unit::Ratio,
       "frames whose argmax_i C(i) is the true place; mapped frames only when places are withheld (as every rate, "
       "gain, hard-frame rate and boundary share below); null without such a frame",
       kSrcKosecka},
      {"forward_accuracy", H, Unit::Ratio,
       "frames whose filtered argmax P(L_t | o_1..t) is the true place (a frame decided new is wrong)", kSrcKosecka},
      {"viterbi_accuracy", H, Unit::Ratio, "frames on which the most likely route (Viterbi) is right", kSrcKosecka},
      {"forward_gain", H, Unit::RatioDifference, "forward_accuracy - single_view_accuracy", kSrcKosecka},
      {"viterbi_gain", H, Unit::RatioDifference, "viterbi_accuracy - single_view_accuracy", kSrcKosecka},
      {"single_view_accuracy_hard", H, Unit::Ratio,
       "single-view rate over boundary, degraded or occluded frames; null when none", kSrcKosecka},
      {"forward_accuracy_hard", H, Unit::Ratio, "forward rate over the hard frames; null when none", kSrcKosecka},
      {"viterbi_accuracy_hard", H, Unit::Ratio, "Viterbi rate over the hard frames; null when none", kSrcKosecka},
      {"single_view_boundary_error_share", N, Unit::Ratio,
       "share of single-view wrong frames that are boundary frames; null without error", kSrcDiag},
      {"forward_boundary_error_share", N, Unit::Ratio,
       "share of forward wrong frames that are boundary frames; null without error", kSrcDiag},
      // Unexplored places (options withhold / withhold_places; a filter with the new-place state).
      {"mapped_places", N, Unit::Count, "places in the map (database and filter graph): places minus withheld ones",
       kSrcDiag},
      {"new_place_frames", N, Unit::Count, "route frames of withheld places (truth: new place)", kSrcDiag},
      {"new_place_visits", N, Unit::Count, "runs of consecutive frames of withheld places (entries into them)",
       kSrcDiag},
      {"new_place_precision", H, Unit::Ratio,
       "frames decided new (forward filter) that are of withheld places / frames decided new; null when none decided",
       kSrcNewPlace},
      {"new_place_recall", H, Unit::Ratio,
       "frames of withheld places decided new / frames of withheld places; null without such a frame", kSrcNewPlace},
      {"new_place_f1", H, Unit::Ratio,
       "2PR/(P+R) of the new-place decision (0 when nothing right was decided); null without a new frame",
       kSrcNewPlace},
      {"new_place_detection_delay", L, Unit::Count,
       "frames from entering a withheld place to the first frame decided new, mean over the detected visits; null "
       "when none detected",
       kSrcNewPlace},
      {"new_place_missed_visits", L, Unit::Count, "visits of withheld places with no frame decided new", kSrcNewPlace},
      {"new_place_false_rate", L, Unit::Ratio,
       "frames of mapped places decided new / frames of mapped places; null without such a frame", kSrcNewPlace},
      {"new_place_ap", H, Unit::Ratio,
       "AP of the ranking of frames by P(new | o_1..t) (sum of precision x recall step); null without the new-place "
       "state or without a new frame",
       kSrcNewPlace},
      {"new_place_recall_at_100_precision", H, Unit::Ratio,
       "largest new-place recall at a P(new) threshold with no mapped frame above it; null as new_place_ap",
       kSrcNewPlace},
      {"forward_accuracy_with_new", H, Unit::Ratio,
       "all route frames whose forward label is right, \"new\" being right on withheld places", kSrcNewPlace},
  };
  return t;
}

const MetricTable& classification_metrics() {
  // Every class name a scanset3d dataset may use (datasets/range_scan.hpp).
  static const std::vector<std::string> classes = labelled_class_vocabulary();
  static const MetricTable t = {
      {"precision.{}", H, Unit::Ratio,
       "c_ii / column i of confusion c[truth][predicted]; null when nothing predicted as {}", kSrcSemantic3D, classes},
      {"recall.{}", H, Unit::Ratio, "c_ii / row i; null when no test item of class {}", kSrcSemantic3D, classes},
      {"recall_ci95_low.{}", N, Unit::Ratio,
       "lower end of the 95% Wilson score interval of recall.{} (row i trials); null when no test item of class {}",
       kSrcWilson, classes},
      {"recall_ci95_high.{}", N, Unit::Ratio, "upper end of that interval of recall.{}", kSrcWilson, classes},
      {"iou.{}", H, Unit::Ratio, "c_ii / (row i + column i - c_ii); null when {} is neither present nor predicted",
       kSrcSemantic3D, classes},
      {"f1.{}", H, Unit::Ratio,
       "2 c_ii / (row i + column i) (= 2PR/(P+R); 0 when none predicted); null when no test item of class {}", kSrcF1,
       classes},
      {"polygons.{}", N, Unit::Count, "scored test items (polygons, or labelled points) of class {} (row i: support)",
       kSrcDiag, classes},
      {"overall_accuracy", H, Unit::Ratio, "trace(c) / sum(c); null without scored test item", kSrcSemantic3D},
      {"overall_accuracy_ci95_low", N, Unit::Ratio,
       "lower end of the 95% Wilson score interval of overall_accuracy (sum(c) trials)", kSrcWilson},
      {"overall_accuracy_ci95_high", N, Unit::Ratio, "upper end of that interval", kSrcWilson},
      {"mean_iou", H, Unit::Ratio,
       "mean of iou.<class> over classes present in truth or predictions (DESIGN.md: all classes)", kSrcSemantic3D},
      {"mean_f1", H, Unit::Ratio, "mean of f1.<class> over classes with test items (CGAL's mean_f1_score)", kSrcF1},
      {"unlabelled_test_items", N, Unit::Count,
       "test items without ground truth (label -1): in the graph and the features, never scored", kSrcDiag},
      {"train_scenes", N, Unit::Count, "training scenes", kSrcDiag},
      {"test_scenes", N, Unit::Count, "test scenes", kSrcDiag},
      {"train_polygons", N, Unit::Count, "polygons of the training scenes", kSrcDiag},
      {"test_polygons", N, Unit::Count, "polygons of the test scenes", kSrcDiag},
      {"codebook_entries", N, Unit::Count, "entries of the polygon classifier's codebook (not on peer records)",
       kSrcDiag},
      {"features", N, Unit::Count, "features per polygon a peer scene classifier trained on (peer records only)",
       kSrcDiag},
      {"energy_initial", L, Unit::Energy,
       "MRF energy of the argmax labelling, summed over test scenes (smoother variants)", kSrcMrf},
      {"energy_final", L, Unit::Energy,
       "MRF energy of the smoothed labelling, summed over test scenes (smoother variants)", kSrcMrf},
      {"expansion_cycles", N, Unit::Count, "most expansion cycles any test scene took (smoother variants)", kSrcDiag},
      {"unconverged_scenes", L, Unit::Count,
       "test scenes where the solver stopped at max_cycles unconverged (smoother variants)", kSrcDiag},
      {"object_entries", N, Unit::Count, "training objects of the object classifier (object variants)", kSrcDiag},
      {"test_segments", N, Unit::Count, "connected groups found in the test scenes (object variants)", kSrcDiag},
  };
  return t;
}

const char* direction_name(Direction d) {
  return d == Direction::Higher ? "higher" : d == Direction::Lower ? "lower" : "none";
}

const char* unit_name(Unit u) {
  switch (u) {
    case Unit::Ratio: return "ratio";
    case Unit::RatioDifference: return "ratio difference";
    case Unit::Count: return "count";
    case Unit::Indicator: return "indicator";
    case Unit::Px: return "px";
    case Unit::Degrees: return "degrees";
    case Unit::Length: return "length";
    case Unit::Energy: return "energy";
  }
  return "?";
}

std::vector<std::string> expand(const MetricDecl& d) {
  if (d.fill.empty()) return {d.name};
  const size_t at = d.name.find("{}");
  std::vector<std::string> out;
  for (const auto& f : d.fill) out.push_back(d.name.substr(0, at) + f + d.name.substr(at + 2));
  return out;
}

TaskMetrics::TaskMetrics(std::initializer_list<const MetricTable*> families) {
  for (const MetricTable* t : families)
    for (const MetricDecl& d : *t)
      for (const std::string& n : expand(d))
        if (!by_name_.emplace(n, &d).second) throw std::logic_error("metric declared twice: " + n);
}
const MetricDecl* TaskMetrics::find(const std::string& m) const {
  const auto it = by_name_.find(m);
  return it == by_name_.end() ? nullptr : it->second;
}
json TaskMetrics::directions() const {
  json j = json::object();
  for (const auto& [n, d] : by_name_) j[n] = direction_name(d->direction);
  return j;
}
}  // namespace fb::metrics

namespace fb::metrics {

const MetricTable& retrieval2d_metrics() {
  static const MetricTable t = {
      {"queries", N, Unit::Count, "queries of the group (transformed views or real pairs of database images)",
       kSrcDiag},
      {"database_images", N, Unit::Count, "images in the database (dataset images + distractors)", kSrcDiag},
      {"distractor_images", N, Unit::Count, "database images that are never the answer", kSrcDiag},
      {"database_descriptors", N, Unit::Count, "descriptors of the database images (what the index is built from)",
       kSrcDiag},
      {"vocabulary_words", N, Unit::Count, "visual words of the index's vocabulary (0: no vocabulary)", kSrcDiag},
      {"index_bytes", L, Unit::Count,
       "bytes the index keeps to answer queries (postings, idf, norms, centres; voting: every descriptor)",
       kSrcRetrieval},
      {"map", H, Unit::Ratio,
       "mean over queries of the tie-aware average precision of the ranked database (one relevant image: the "
       "query's source); null without queries",
       kSrcRetrieval},
      {"precision_at_k", H, Unit::Ratio, "mean tie-aware precision among the first k (option precision_k) entries",
       kSrcRetrieval},
      {"top1", H, Unit::Ratio, "share of queries whose source image ranks first (a tie at the top shares the credit)",
       kSrcRetrieval},
      {"map_verified", H, Unit::Ratio,
       "map after spatial verification: the verify_top best entries re-ranked by RANSAC homography inliers, above "
       "the rest",
       kSrcRetrieval},
      {"precision_at_k_verified", H, Unit::Ratio, "precision_at_k after spatial verification", kSrcRetrieval},
      {"top1_verified", H, Unit::Ratio, "top1 after spatial verification", kSrcRetrieval},
      {"map_gain", H, Unit::RatioDifference, "map_verified - map", kSrcRetrieval},
      {"true_image_inliers", N, Unit::Count,
       "mean RANSAC inliers of the source image when it was among the verified entries (0 otherwise)", kSrcDiag},
  };
  return t;
}

}  // namespace fb::metrics

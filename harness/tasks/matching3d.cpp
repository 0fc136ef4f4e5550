// The matching3d task: local 3D descriptors at keypoints, computed with the
// whole cloud as search surface (PCL features tutorial, seed 000). For every
// valid scene keypoint, the nearest valid model descriptor is its match; the
// match is correct when the ground-truth motion puts the two keypoints within
// epsilon mesh resolutions. Sweeping the nearest-neighbour distance ratio gives
// precision and recall (recall over the scene keypoints that have a model
// keypoint within epsilon) and the area under that curve; the feature-match
// recall of 3DMatch (A. Zeng et al., CVPR 2017; Deng et al., PPFNet, CVPR 2018)
// counts a pair as registered when the inlier ratio of all nearest-neighbour
// matches exceeds tau2 = 5% (tau1 = epsilon); its mean over cases is the FMR.
// Invalid descriptors (NaN normals, empty neighbourhoods) are excluded and
// counted. FPR at 95% recall over the NN matches ranked by distance ratio
// (correct ones positive, wrong ones negative). Registration (issue 13): a
// rigid motion estimated by RANSAC on the NN matches (native,
// harness/geometry/rigid.hpp; inlier threshold `ransac_threshold` mesh
// resolutions, `ransac_iterations` hypotheses), its RMSE against the true
// motion over every model point, and success when that RMSE is below
// `registration_rmse` mesh resolutions (3DMatch's registration recall: RMSE
// under 0.2 m; its mean over cases is the recall).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "harness/geometry/rigid.hpp"
#include "harness/metrics/matching.hpp"
#include "harness/metrics/metric_decl.hpp"
#include "descriptors/matching.hpp"
#include "harness/core/build_options.hpp"
#include "harness/core/options.hpp"
#include "harness/core/parallel.hpp"
#include "harness/tasks/pairs3d.hpp"
#include "harness/tasks/input_guard.hpp"
#include "harness/core/timed.hpp"
#include "harness/core/util.hpp"

namespace fb {
namespace {

enum class Estimator { Native, Pcl };
const char* estimator_name(Estimator e) { return e == Estimator::Pcl ? "ransac.pcl" : "ransac.native"; }

struct Matching3DOptions {
  double epsilon = 2.0;
  double tau2 = 0.05;
  int curve_points = 25;
  int ransac_iterations = 10000;
  double ransac_threshold = 2.0;
  double registration_rmse = 8.0;
  double tau1_m = 0.10;
  double ransac_threshold_m = 0.05;
  double registration_rmse_m = 0.2;
  Estimator estimator = Estimator::Native;
};

// The defaults above; ranges (inclusive) and docs here, once.
const ParamBinding<Matching3DOptions>& matching3d_params() {
  using O = Matching3DOptions;
  static const auto b =
      ParamBinding<O>()
          .number("epsilon", &O::epsilon, 0.1, 50.0,
                  "a match is correct within this distance (mesh resolutions); tau1 of 3DMatch")
          .number("tau2", &O::tau2, 0.0, 1.0, "feature-match recall: inlier ratio needed")
          .integer("curve_points", &O::curve_points, 2, 1000, "points stored per curve")
          .integer("ransac_iterations", &O::ransac_iterations, 0, 10000000,
                   "RANSAC hypotheses of the registration (0: no registration)")
          .number("ransac_threshold", &O::ransac_threshold, 0.01, 100.0, "RANSAC inlier distance (mesh resolutions)")
          .number("registration_rmse", &O::registration_rmse, 0.01, 1000.0,
                  "a registration succeeds below this RMSE (mesh resolutions; 3DMatch: 0.2 m, 8 "
                  "voxels of 2.5 cm)")
          .choice("estimator", &O::estimator,
                  EnumTable<Estimator>{{"ransac.native", Estimator::Native}, {"ransac.pcl", Estimator::Pcl}},
                  "the registration estimator on the NN matches: featbench's RANSAC (harness/geometry/rigid.hpp) or "
                  "PCL's CorrespondenceRejectorSampleConsensus + TransformationEstimationSVD (a build with PCL)")
          .number("tau1_m", &O::tau1_m, 0.001, 100.0,
                  "on a dataset's own pairs (fragments-3dmatch, metres): a match is correct within this distance "
                  "(3DMatch's tau1 = 10 cm)")
          .number("ransac_threshold_m", &O::ransac_threshold_m, 0.001, 100.0,
                  "on a dataset's own pairs: RANSAC inlier distance (metres; the 3DMatch benchmark scripts: 5 cm)")
          .number("registration_rmse_m", &O::registration_rmse_m, 0.001, 100.0,
                  "on a dataset's own pairs: a registration succeeds when its RMSE is at most this (metres; "
                  "3DMatch: 0.2 m)");
  return b;
}

struct Described {
  std::vector<int> kps;  // keypoint indices (into the cloud) with a valid descriptor
  cv::Mat desc;          // their descriptors
  int invalid = 0, detected = 0;
  std::vector<double> det_wall, det_cpu, wall, cpu;
  ChildTiming det_child, child;  // what the components' processes cost (external commands)
  std::string error;
};

struct Pair3 {
  int detector;
  ComponentRef descriptor;
};

class Plan final : public TaskPlan {
 public:
  std::string label;
  CloudSource src;
  std::vector<ComponentRef> detectors;
  std::vector<Pair3> pairs;
  double epsilon = 2.0, tau2 = 0.05;
  int curve_points = 25;
  int ransac_iterations = 10000;
  double ransac_threshold = 2.0, registration_rmse = 8.0;
  double tau1_m = 0.10, ransac_threshold_m = 0.05, registration_rmse_m = 0.2;
  Estimator estimator = Estimator::Native;
  const Registry* reg = nullptr;

  // A dataset's own pairs (one fragments-3dmatch scene) add one aggregate
  // case per component set, after every pair case (their positions unchanged).
  size_t aggregate_count() const { return src.item_pairs ? pairs.size() : 0; }
  size_t case_count() const override { return pairs.size() * src.pair_count() + aggregate_count(); }
  void check_data() const override { src.dataset->check(); }
  // The models and every scene (each a transformed copy of its model).
  Footprint footprint() const override {
    Footprint f = src.dataset->footprint();
    f.bytes *= 1.0 + (src.item_pairs ? static_cast<double>(src.pair_count()) /
                                           std::max<double>(1.0, static_cast<double>(src.dataset->count()))
                                     : static_cast<double>(src.pairs_per_item()));
    f.cases = static_cast<double>(case_count());
    return f;
  }

  std::vector<json> run(const RunSettings& s, Progress& progress) override {
    const CloudSet set = build_cloud_pairs(src, s, progress);
    const size_t nm = set.models.size(), n_img = nm + set.pairs.size();
    std::vector<std::unique_ptr<Keypoint3D>> dets;
    for (const auto& d : detectors) dets.push_back(reg->create<Keypoint3D>(d));
    std::vector<std::unique_ptr<Descriptor3D>> descs;
    for (const auto& p : pairs) descs.push_back(reg->create<Descriptor3D>(p.descriptor));
    const size_t n_pair_cases = pairs.size() * set.pairs.size();
    auto skeleton = [&](size_t k) {
      const size_t c = k / set.pairs.size(), pi = k % set.pairs.size();
      json rec = new_record("matching3d", CaseId{label, case_components(c), set.models[set.pairs[pi].item].item.id,
                                                 set.pairs[pi].id});
      rec["components"] = components_json(c);
      return rec;
    };
    // The scene aggregates (fragments-3dmatch): one per component set. A
    // selected aggregate (run --filter / --shard) needs every pair of its
    // scene: they are computed then, and left out of the report unless
    // selected themselves (keep_selected).
    std::vector<json> aggregates(aggregate_count());
    std::vector<char> aggregate_selected(aggregates.size(), 0);
    for (size_t c = 0; c < aggregates.size(); ++c) {
      aggregates[c] = new_record("matching3d", CaseId{label, case_components(c), "scene", "aggregate"});
      aggregate_selected[c] = s.runs(n_pair_cases + c, aggregates[c]);
    }
    // A selection (run --filter / --shard / --resume): detect and describe
    // only the clouds that the selected cases (and the pairs of a selected
    // aggregate) use; the values of those cases are the full run's.
    std::vector<char> selected(n_pair_cases, 1), computed(n_pair_cases, 1), need_desc, need_det;
    if (s.select) {
      need_desc.assign(pairs.size() * n_img, 0);
      need_det.assign(detectors.size() * n_img, 0);
      for (size_t k = 0; k < n_pair_cases; ++k) {
        const size_t c = k / set.pairs.size(), pi = k % set.pairs.size();
        selected[k] = s.runs(k, skeleton(k));
        computed[k] = selected[k] || (c < aggregates.size() && aggregate_selected[c]);
        if (!computed[k]) continue;
        for (const size_t im : {static_cast<size_t>(set.pairs[pi].item), nm + pi}) {
          need_desc[c * n_img + im] = 1;
          need_det[pairs[c].detector * n_img + im] = 1;
        }
      }
    }
    // Detection once per (detector, cloud); description per (pair, cloud).
    const std::vector<Detection3D> det =
        detect_all_3d(dets, set, s.repetitions, progress, s.select ? &need_det : nullptr);
    progress.add_total(static_cast<long>(pairs.size() * n_img));
    std::vector<Described> described(pairs.size() * n_img);
    fb::parallel_for(size_t(0), described.size(), [&](size_t k) {
      const size_t c = k / n_img, im = k % n_img;
      Described& out = described[k];
      const Detection3D& dk = det[pairs[c].detector * n_img + im];
      const Cloud* cl = set.cloud(im);
      if (s.select && !need_desc[k]) {
        out.error = "not run: no selected case uses this cloud";
      } else if (!dk.error.empty()) {
        out.error = "detector: " + dk.error;
      } else if (cl) {
        try {
          const InputGuard guard("3D descriptor " + pairs[c].descriptor.name, *cl);
          Described3D d = timed_repetitions(s.repetitions, out.wall, out.cpu, &out.child, [&] {
            return descs[c]->compute(*cl, dk.kps, set.mesh_resolution(im), set.source(im));
          });
          guard.check();
          out.detected = static_cast<int>(dk.kps.size());
          std::vector<int> rows;
          for (size_t i = 0; i < dk.kps.size(); ++i) {
            if (d.valid[i]) {
              out.kps.push_back(dk.kps[i]);
              rows.push_back(static_cast<int>(i));
            } else {
              ++out.invalid;
            }
          }
          out.desc.create(static_cast<int>(rows.size()), d.descriptors.cols, CV_32F);
          for (size_t i = 0; i < rows.size(); ++i) d.descriptors.row(rows[i]).copyTo(out.desc.row(static_cast<int>(i)));
          out.det_wall = dk.wall;
          out.det_cpu = dk.cpu;
          out.det_child = dk.child;
        } catch (const std::exception& e) {
          out.error = std::string("descriptor: ") + e.what();
        }
      }
      progress.tick();
    });

    std::vector<json> records(n_pair_cases);
    progress.add_total(static_cast<long>(records.size() + aggregates.size()));
    fb::parallel_for(size_t(0), records.size(), [&](size_t k) {
      if (!computed[k]) return progress.tick();
      const size_t c = k / set.pairs.size(), pi = k % set.pairs.size();
      const CloudPair& p = set.pairs[pi];
      const ModelCloud& m = set.models[p.item];
      const std::string cl = case_components(c);
      json rec = skeleton(k);
      describe_cloud_pair(rec, src, set, p);
      const Described& da = described[c * n_img + p.item];
      const Described& db = described[c * n_img + nm + pi];
      const std::string err = !m.error.empty()    ? m.error
                              : !p.error.empty()  ? p.error
                              : !da.error.empty() ? "on the model: " + da.error
                              : !db.error.empty() ? "on the scene: " + db.error
                                                  : "";
      if (!err.empty()) {
        fail_record(rec, err);
      } else {
        evaluate(rec, set, m, p, da, db, s.repetitions,
                 mix_seed(s.seed, "ransac:" + cl + ":" + m.item.id + ":" + p.id));
      }
      if (selected[k]) s.record_done(k, rec);
      records[k] = std::move(rec);
      progress.tick();
    });
    for (size_t c = 0; c < aggregates.size(); ++c) {
      if (!aggregate_selected[c]) {
        aggregates[c] = json();
      } else {
        write_scene_aggregate(aggregates[c], c, set, records);
        s.record_done(n_pair_cases + c, aggregates[c]);
      }
      progress.tick();
    }
    for (auto& a : aggregates) records.push_back(std::move(a));
    keep_selected(s, records, progress);
    return records;
  }

  std::string case_components(size_t c) const {
    return component_label(detectors[pairs[c].detector]) + "+" + component_label(pairs[c].descriptor);
  }
  json components_json(size_t c) const {
    return {{"detector", detectors[pairs[c].detector].to_json()},
            {"descriptor", pairs[c].descriptor.to_json()},
            {"normals", src.normals_ref.to_json()}};
  }

  // The scene aggregate of component set c over its pair records (3DMatch:
  // registration recall per scene over its non-consecutive pairs, FMR per
  // scene over all its pairs; the mean over scenes is the mean of these). A
  // failed pair counts as not registered and not feature-matched.
  void write_scene_aggregate(json& rec, size_t c, const CloudSet& set, const std::vector<json>& records) const {
    rec["components"] = components_json(c);
    rec["dataset"] = {{"name", src.dataset_ref.name}, {"params", src.dataset_ref.params.values()}, {"item", "scene"}};
    rec["transform"] = {{"name", "scene-aggregate"},
                        {"params", json::object()},
                        {"level", nullptr},
                        {"unit", ""},
                        {"target", ""}};
    const size_t np = set.pairs.size();
    std::string scene;
    json ids = json::array();
    std::vector<ScenePairResult> results;
    auto number = [](const json& m, const char* k) {
      return m.contains(k) && m[k].is_number() ? m[k].get<double>() : std::nan("");
    };
    for (size_t pi = 0; pi < np; ++pi) {
      const json& r = records[c * np + pi];
      const CloudItemPair& q = set.item_pairs[static_cast<size_t>(set.pairs[pi].item_pair)];
      scene = q.scene;
      ids.push_back(r.value("case_id", std::string()));
      ScenePairResult x;
      x.consecutive = q.source_index == q.target_index + 1;
      x.ok = r.value("status", std::string()) == "ok";
      if (x.ok) {
        x.registration_recall = number(r["metrics"], "registration_recall");
        x.feature_match_recall = number(r["metrics"], "feature_match_recall");
        x.inlier_ratio = number(r["metrics"], "inlier_ratio");
      }
      results.push_back(x);
    }
    const SceneAggregate a = fb::aggregate_scene(results);
    const double nan = std::nan("");
    const bool reg = ransac_iterations > 0;
    set_metric(rec, "scene_pairs", a.pairs, "");
    set_metric(rec, "scene_non_consecutive_pairs", a.non_consecutive, "");
    set_metric(rec, "scene_registered_pairs", reg ? a.registered : nan, "no registration (ransac_iterations 0)");
    set_metric(rec, "scene_failed_pairs", a.failed, "");
    set_metric(rec, "scene_registration_recall", reg ? a.registration_recall : nan,
               reg ? "no non-consecutive pair (j > i + 1) in the scene" : "no registration (ransac_iterations 0)");
    set_metric(rec, "scene_feature_match_recall", a.feature_match_recall, "no pair");
    set_metric(rec, "scene_mean_inlier_ratio", a.mean_inlier_ratio, "no pair with an inlier ratio");
    rec["scene_aggregate"] =
        {{"scene", scene},
         {"pairs", ids},
         {"registration_recall",
          "registered / non-consecutive pairs (j > i + 1); a failed pair counts as not registered"},
         {"feature_match_recall", "mean over every pair of the scene; a failed pair counts 0"},
         {"mean_over_scenes",
          "a task block reads one scene: the mean over scenes is over the blocks' aggregate records"}};
  }

  void evaluate(json& rec, const CloudSet& set, const ModelCloud& m, const CloudPair& p, const Described& da,
                const Described& db, int reps, std::uint64_t ransac_seed) const {
    const double mr = m.item.mesh_resolution;
    // A dataset's own pairs are in metres (3DMatch): tau1 absolute.
    const CloudItemPair* fragment = p.item_pair >= 0 ? &set.item_pairs[static_cast<size_t>(p.item_pair)] : nullptr;
    const double tol = fragment ? tau1_m : epsilon * mr;
    const Eigen::Matrix3f R = p.scene.T.topLeftCorner<3, 3>();
    const Eigen::Vector3f t = p.scene.T.topRightCorner<3, 1>();
    std::vector<Eigen::Vector3f> model_in_scene;
    for (int i : da.kps) model_in_scene.push_back(R * m.item.cloud.points[i] + t);
    // Scene keypoints that could be matched: a model keypoint within epsilon.
    int possible = 0;
    if (!model_in_scene.empty()) {
      KdTree3 tree(model_in_scene);
      for (int j : db.kps) {
        const auto nn = tree.knn(p.scene.cloud.points[j], 1);
        if (!nn.empty() && std::sqrt(nn[0].second) < tol) ++possible;
      }
    }
    Knn2 knn;
    std::vector<double> mw, mc;
    ChildTiming match_res;
    timed_repetitions(reps, mw, mc, &match_res, [&] { knn = knn2(db.desc, da.desc, DistanceType::L2); });
    struct M {
      float ratio;
      int j;
      bool correct;
    };
    std::vector<M> ms;
    std::vector<Eigen::Vector3d> match_src, match_dst;  // model keypoint -> scene keypoint of every NN match
    int nn_correct = 0;
    for (int j = 0; j < db.desc.rows; ++j) {
      const int i = knn.nn1[j];
      if (i < 0) continue;
      const bool ok = (model_in_scene[i] - p.scene.cloud.points[db.kps[j]]).norm() < tol;
      nn_correct += ok;
      const float ratio = std::isinf(knn.d2[j]) ? 0.f : (knn.d2[j] > 0 ? knn.d1[j] / knn.d2[j] : 1.f);
      ms.push_back({ratio, j, ok});
      match_src.push_back(m.item.cloud.points[da.kps[i]].cast<double>());
      match_dst.push_back(p.scene.cloud.points[db.kps[j]].cast<double>());
    }
    std::vector<std::pair<float, bool>> scored;
    for (const M& x : ms) scored.emplace_back(x.ratio, x.correct);
    set_metric(rec, "fpr_at_95_recall", fpr_at_recall(scored, 0.95), "no correct or no wrong NN match");
    if (ransac_iterations > 0) register_pair(rec, fragment, m, p, match_src, match_dst, reps, ransac_seed);
    std::sort(ms.begin(), ms.end(),
              [](const M& a, const M& b) { return std::tie(a.ratio, a.j) < std::tie(b.ratio, b.j); });
    double ap = 0;
    int cum = 0;
    std::vector<double> xs, ys, th;
    const int K = static_cast<int>(ms.size());
    std::vector<int> cum_at(K + 1, 0);
    for (int k = 0; k < K; ++k) {
      if (ms[k].correct) {
        ++cum;
        ap += static_cast<double>(cum) / (k + 1);
      }
      cum_at[k + 1] = cum;
    }
    if (K > 0 && possible > 0)
      for (int s = 1; s <= curve_points; ++s) {
        const int k = std::max(1, static_cast<int>(std::lround(static_cast<double>(K) * s / curve_points)));
        xs.push_back(1.0 - static_cast<double>(cum_at[k]) / k);
        ys.push_back(std::min(1.0, static_cast<double>(cum_at[k]) / possible));
        th.push_back(ms[k - 1].ratio);
      }
    const double inlier_ratio = K > 0 ? static_cast<double>(nn_correct) / K : std::nan("");
    set_metric(rec, "model_keypoints", da.detected, "");
    set_metric(rec, "scene_keypoints", db.detected, "");
    set_metric(rec, "invalid_descriptors", da.invalid + db.invalid, "");
    set_metric(rec, "possible_matches", possible, "");
    set_metric(rec, "matches", K, "");
    set_metric(rec, "correct_matches", nn_correct, "");
    set_metric(rec, "inlier_ratio", inlier_ratio, "no valid scene descriptor");
    set_metric(rec, "precision_recall_auc", possible > 0 ? std::min(1.0, ap / possible) : std::nan(""),
               "no scene keypoint has a model keypoint within epsilon");
    set_metric(rec, "feature_match_recall", std::isfinite(inlier_ratio) && inlier_ratio > tau2 ? 1.0 : 0.0, "");
    rec["feature_match"] = {{"tau1", fragment ? tau1_m : epsilon},
                            {"tau2", tau2},
                            {"unit", fragment ? "m" : "mesh resolutions"},
                            {"matches", "nearest neighbour (L2) of every valid scene descriptor"}};
    set_normal_metrics(rec, "scene_", p.normal_error, p.normal_error.compared > 0);
    rec["curves"] = {{"recall_vs_1-precision",
                      {{"x", xs}, {"y", ys}, {"threshold", th}, {"x_label", "1 - precision"}, {"y_label", "recall"}}}};
    json timing = rec.contains("timing") ? rec["timing"] : json::object();
    timing["detect_scene"] = timing_json(db.det_wall, db.det_cpu, &db.det_child);
    timing["describe_model"] = timing_json(da.wall, da.cpu, &da.child);
    timing["describe_scene"] = timing_json(db.wall, db.cpu, &db.child);
    if (db.detected > 0) timing["describe_scene"]["us_per_keypoint"] = 1e3 * median(db.wall) / db.detected;
    timing["describe_scene"]["input_size"] = db.detected;
    timing["describe_scene"]["input_unit"] = "keypoints";
    timing["match"] = timing_json(mw, mc, &match_res);
    rec["timing"] = timing;
  }

  // RANSAC on the NN matches; RMSE of the estimate against the true motion
  // over every model point, in mesh resolutions. On a dataset's own pairs
  // (3DMatch fragments, metres): RMSE in metres, the gt_info form when the
  // pair has an information matrix, else the exact RMSE over every point of
  // the source fragment; recall only over non-consecutive pairs (j > i + 1,
  // as 3DMatch's evaluation), null on consecutive ones.
  void register_pair(json& rec, const CloudItemPair* fragment, const ModelCloud& m, const CloudPair& p,
                     const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst, int reps,
                     std::uint64_t seed) const {
    const double mr = fragment ? 1.0 : m.item.mesh_resolution;  // the unit of the thresholds
    RigidRansacOptions o;
    o.inlier_threshold = (fragment ? ransac_threshold_m : ransac_threshold) * mr;
    o.iterations = ransac_iterations;
    o.seed = seed;
    RigidEstimate est;
    std::vector<double> w, c;
    ChildTiming res;
    timed_repetitions(reps, w, c, &res, [&] {
#if FB_BUILT(PCL)
      if (estimator == Estimator::Pcl) {
        est = ransac_rigid_pcl(src, dst, o);
        return;
      }
#endif
      est = ransac_rigid(src, dst, o);
    });
    const Eigen::Matrix4d gt = fragment ? fragment->T : Eigen::Matrix4d(p.scene.T.cast<double>());
    const bool info_form = fragment && fragment->has_info;
    const double rmse = !est.ok     ? std::numeric_limits<double>::infinity()
                        : info_form ? information_rmse(est.T, gt, fragment->info)
                                    : transform_rmse(m.item.cloud.points, est.T, gt) / mr;
    const double threshold = fragment ? registration_rmse_m : registration_rmse;
    set_metric(rec, "registration_inliers", est.inliers, "");
    set_metric(rec, "registration_rmse", std::isfinite(rmse) ? rmse : std::nan(""),
               "fewer than 3 matches or no RANSAC hypothesis with 3 inliers");
    const bool consecutive = fragment && fragment->source_index == fragment->target_index + 1;
    // 3DMatch: success when the RMSE is at most 0.2 m (p <= err2 in its scripts); featbench's own pairs: below.
    const bool success = fragment ? rmse <= threshold : rmse < threshold;
    set_metric(rec, "registration_recall", consecutive ? std::nan("") : (success ? 1.0 : 0.0),
               "consecutive fragments (j = i + 1): 3DMatch's registration recall counts non-consecutive pairs only");
    rec["registration"] = {{"estimator", estimator_name(estimator)},
                           {"inlier_threshold", fragment ? ransac_threshold_m : ransac_threshold},
                           {"iterations", ransac_iterations},
                           {"rmse_threshold", threshold},
                           {"rmse_form", info_form  ? "gt_info"
                                         : fragment ? "exact over the source fragment's points"
                                                    : "exact over the model's points"},
                           {"pairs", fragment ? "non-consecutive (j > i + 1) count for recall" : "every pair"},
                           {"unit", fragment ? "m" : "mesh resolutions"},
                           {"matches", "nearest neighbour (L2) of every valid scene descriptor"}};
    rec["timing"]["register"] = timing_json(w, c, &res);
  }
};

class Matching3D final : public Task {
 public:
  std::unique_ptr<TaskPlan> plan(const json& spec, const std::string& path, const ParamSet& o,
                                 const Registry& reg) const override {
    check_task_keys(spec, path, "matching3d",
                    {"task", "label", "detectors", "descriptors", "pairs", "dataset", "transforms", "normals",
                     "options"});
    auto plan = std::make_unique<Plan>();
    plan->reg = &reg;
    plan->label = spec.value("label", std::string("matching3d"));
    const Matching3DOptions opt = matching3d_params().decode(o);
    plan->epsilon = opt.epsilon;
    plan->tau2 = opt.tau2;
    plan->curve_points = opt.curve_points;
    plan->ransac_iterations = opt.ransac_iterations;
    plan->ransac_threshold = opt.ransac_threshold;
    plan->registration_rmse = opt.registration_rmse;
    plan->tau1_m = opt.tau1_m;
    plan->estimator = opt.estimator;
    if (opt.estimator == Estimator::Pcl && !FB_BUILT(PCL))
      throw InputError(path + ".options.estimator", "ransac.pcl needs featbench built with FEATBENCH_WITH_PCL=ON");
    plan->ransac_threshold_m = opt.ransac_threshold_m;
    plan->registration_rmse_m = opt.registration_rmse_m;
    DetectorDescriptorPairs dp =
        parse_detector_descriptor_pairs(spec, path, Kind<Keypoint3D>::name, Kind<Descriptor3D>::name, reg);
    plan->detectors = std::move(dp.detectors);
    for (auto& q : dp.pairs) plan->pairs.push_back({q.detector, std::move(q.descriptor)});
    plan->src = parse_cloud_source(spec, path, reg, true, /*allow_item_pairs=*/true);
    return plan;
  }
};

}  // namespace

void register_matching3d(Registry& r) {
  static const metrics::TaskMetrics decls({&metrics::matching3d_metrics(), &metrics::normals3d_metrics()});
  ComponentInfo i;
  i.name = "matching3d";
  i.doc = "3D descriptor matching at keypoints: precision/recall by NN distance ratio, AUC, feature-match recall";
  i.origin = "native";
  i.params = matching3d_params().schema();
  i.extra["metrics"] = decls.directions();
  i.extra["summary"] = {{"metrics", json::array({json::array({"precision_recall_auc", "AUC"}),
                                                 json::array({"inlier_ratio", "inliers"}),
                                                 json::array({"feature_match_recall", "FMR"})})},
                        {"timing", "describe_scene"}};
  i.extra["headline_metrics"] = {"precision_recall_auc", "feature_match_recall"};
  r.add<Task>(i, [](const ParamSet&) { return std::make_unique<Matching3D>(); });
}

}  // namespace fb

// The matching2d task: every (detector, descriptor) pair on every image pair,
// scored as in K. Mikolajczyk and C. Schmid, "A performance evaluation of
// local descriptors", PAMI 27(10), 2005 (VGG descperf.m):
//  - ground truth from the homography: region pairs (common part, as in
//    repeatability2d) with overlap error < 0.5 are correct matches; the
//    largest one-to-one set of them (a maximum bipartite matching, which the
//    greedy assignment of repeatability2d approaches from below) is the
//    number of correspondences, the recall denominator;
//  - a matching strategy (nearest neighbour, NN distance ratio, distance
//    threshold, mutual NN) ranks candidate matches; sweeping its threshold
//    gives recall = #correct / #correspondences against 1 - precision =
//    #false / #matches, stored as sampled curve points, and its area
//    (average precision, non-interpolated: the mean precision at each correct
//    match, over #correspondences);
//  - matching score = #correct nearest-neighbour matches / min(nA, nB);
//  - at the strategy's operating point (ratio 0.8, ...) the matches feed
//    cv::findHomography (RANSAC); the estimate is scored by the mean distance
//    of the image-A corners mapped by it and by the true homography, and by
//    success at 1, 3 and 5 px (as HPatches' homography estimation).
// Recall credits each region of A and of B once (the first correct match in
// the ranking), so duplicates and the many-to-many distance-threshold strategy
// cannot count one correspondence twice; precision counts every correct match.
// The threshold strategy's curve spans distances up to twice its operating
// threshold (the pairs beyond are never collected).
#include <opencv2/calib3d.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <tuple>
#include <unordered_set>

#include "harness/metrics/metric_decl.hpp"
#include "descriptors/descriptor2d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/parallel.hpp"
#include "descriptors/matching.hpp"
#include "harness/tasks/overlay_case.hpp"
#include "harness/tasks/pairs2d.hpp"
#include "harness/tasks/protocol2d.hpp"
#include "harness/tasks/stereo2d.hpp"
#include "harness/metrics/stereo_pose.hpp"
#include "harness/metrics/matching.hpp"
#include "harness/metrics/repeatability2d.hpp"
#include "harness/tasks/input_guard.hpp"
#include "harness/core/timed.hpp"
#include "harness/core/util.hpp"

namespace fb {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kRansacIterations = 2000;
constexpr double kRansacConfidence = 0.995;
constexpr double kStereoConfidence = 0.999;  // cv::findEssentialMat's default

enum class Strategy { NN, Ratio, Threshold, Mutual };

struct MatchOptions {
  Strategy strategy = Strategy::Ratio;
  double ratio = 0.8;
  double distance_threshold = 0.0;  // 0: the descriptor's default
  double overlap_threshold = 0.5;   // ground truth (gt())
  double magnification = 1.0;       // ground truth (gt())
  double ransac_threshold = 2.0;
  int curve_points = 25;
  int keypoint_budget = 0;  // the HPatches-sequence protocol's top-k per image (0: all)
  // The ground-truth region pairs' options: RepeatabilityOptions' defaults but these two.
  RepeatabilityOptions gt() const {
    RepeatabilityOptions g;
    g.overlap_threshold = overlap_threshold;
    g.magnification = magnification;
    return g;
  }
};

// The defaults above; ranges (inclusive) and docs here, once.
const ParamBinding<MatchOptions>& matching2d_params() {
  using O = MatchOptions;
  using S = Strategy;
  static const auto b =
      ParamBinding<O>()
          .choice("strategy", &O::strategy,
                  EnumTable<S>{{"nn", S::NN}, {"ratio", S::Ratio}, {"threshold", S::Threshold}, {"mutual", S::Mutual}},
                  "nn: nearest neighbour; ratio: NN distance ratio; threshold: every pair below a distance; "
                  "mutual: mutual nearest neighbours")
          .number("ratio", &O::ratio, 0.05, 1.0, "operating point of the ratio strategy (d1/d2 below this)")
          .number("distance_threshold", &O::distance_threshold, 0.0, std::nullopt,
                  "operating point of the threshold strategy (0: the descriptor's declared default)")
          .number("overlap_threshold", &O::overlap_threshold, 0.01, 1.0,
                  "ground truth: region pairs with overlap error below this")
          .number("magnification", &O::magnification, 0.05, 20.0,
                  "ground-truth region radius = magnification * size / 2")
          .number("ransac_threshold", &O::ransac_threshold, 0.1, 50.0,
                  "cv::findHomography RANSAC reprojection threshold (px)")
          .integer("curve_points", &O::curve_points, 2, 1000, "points stored per recall / 1-precision curve")
          .integer("keypoint_budget", &O::keypoint_budget, 0, 1000000,
                   "HPatches-sequence protocol (MMA, homography AUC): the strongest k keypoints per image by "
                   "response, e.g. 1000 / 2000 / 8000 (0: all)");
  return b;
}

struct ComponentPair {
  int detector;  // index into Plan::detectors
  ComponentRef descriptor;
};

struct Description {
  Described d;
  std::vector<AffineShape> shapes;  // the detector's affine regions of the kept keypoints; else empty
  std::vector<double> wall, cpu;
  ChildTiming child;
  std::string error;
};

// The affine shapes of the keypoints a descriptor kept: each kept keypoint is
// found among the detected ones by position and size. Empty (circles) when the
// detector gave no shapes or the descriptor changed a keypoint's position or size.
std::vector<AffineShape> kept_shapes(const std::vector<cv::KeyPoint>& detected, const std::vector<AffineShape>& shapes,
                                     const std::vector<cv::KeyPoint>& kept) {
  if (shapes.empty()) return {};
  std::map<std::tuple<float, float, float>, size_t> at;
  for (size_t i = 0; i < detected.size(); ++i)
    at.emplace(std::make_tuple(detected[i].pt.x, detected[i].pt.y, detected[i].size), i);
  std::vector<AffineShape> out;
  out.reserve(kept.size());
  for (const cv::KeyPoint& k : kept) {
    const auto f = at.find(std::make_tuple(k.pt.x, k.pt.y, k.size));
    if (f == at.end()) return {};
    out.push_back(shapes[f->second]);
  }
  return out;
}

cv::Mat rows_of(const cv::Mat& m, const std::vector<int>& idx) {
  cv::Mat out(static_cast<int>(idx.size()), m.cols, m.type());
  for (size_t k = 0; k < idx.size(); ++k) m.row(idx[k]).copyTo(out.row(static_cast<int>(k)));
  return out;
}

class Plan final : public TaskPlan, public OverlaySource {
 public:
  std::string label;
  PairSource src;
  std::vector<ComponentRef> detectors;
  std::vector<ComponentPair> pairs;
  MatchOptions opt;
  std::vector<int> size_sweep;  // "size_sweep": image sides on which each pair is timed
  const Registry* reg = nullptr;

  size_t case_count() const override {
    return pairs.size() * (src.pair_count() + src.item_count() * size_sweep.size());
  }
  void check_data() const override { src.dataset->check(); }
  // The items in colour, their gray images and every pair's second image.
  Footprint footprint() const override {
    Footprint f = src.dataset->footprint();
    f.bytes *= (4.0 + static_cast<double>(src.pairs_per_item())) / 3.0;
    f.cases = static_cast<double>(case_count());
    return f;
  }

  std::vector<json> run(const RunSettings& s, Progress& progress) override {
    const PairSet set = build_pairs(src, s, progress);
    const size_t n_img = set.n_images(), n_items = set.items.size();
    auto skeleton = [&](size_t k) {
      const size_t c = k / set.pairs.size(), pi = k % set.pairs.size();
      const ComponentRef& dref = detectors[pairs[c].detector];
      const std::string cl = component_label(dref) + "+" + component_label(pairs[c].descriptor);
      json rec = new_record("matching2d", CaseId{label, cl, set.items[set.pairs[pi].item].id, set.pairs[pi].id});
      rec["components"] = {{"detector", dref.to_json()}, {"descriptor", pairs[c].descriptor.to_json()}};
      return rec;
    };
    // A selection (run --filter/--shard/--resume): detect and describe only on the images its cases use.
    std::vector<char> want(pairs.size() * set.pairs.size(), 1), need_det, need_desc;
    if (s.select) {
      need_det.assign(detectors.size() * n_img, 0);
      need_desc.assign(pairs.size() * n_img, 0);
      for (size_t k = 0; k < want.size(); ++k) {
        want[k] = s.runs(k, skeleton(k));
        if (!want[k]) continue;
        const size_t c = k / set.pairs.size(), pi = k % set.pairs.size();
        for (const size_t im : {static_cast<size_t>(set.pairs[pi].item), n_items + pi}) {
          need_det[pairs[c].detector * n_img + im] = 1;
          need_desc[c * n_img + im] = 1;
        }
      }
    }
    const std::vector<Detection> det =
        detect_all(detectors, *reg, set, s.repetitions, progress, s.select ? &need_det : nullptr);

    // Descriptions: one per (component pair, image).
    std::vector<std::unique_ptr<Descriptor2D>> descs(pairs.size());
    std::vector<std::string> desc_error(pairs.size());
    for (size_t c = 0; c < pairs.size(); ++c) {
      try {
        descs[c] = reg->create<Descriptor2D>(pairs[c].descriptor);
      } catch (const std::exception& e) {
        desc_error[c] = std::string("cannot create descriptor: ") + e.what();
      }
    }
    std::vector<Description> described(pairs.size() * n_img);
    progress.add_total(static_cast<long>(described.size()));
    fb::parallel_for(size_t(0), described.size(), [&](size_t k) {
      const size_t c = k / n_img, im = k % n_img;
      Description& out = described[k];
      const Detection& dk = det[pairs[c].detector * n_img + im];
      if (s.select && !need_desc[k]) {
        out.error = "not run: no selected case uses this image";
      } else if (!descs[c]) {
        out.error = desc_error[c];
      } else if (!dk.error.empty()) {
        out.error = "detector: " + dk.error;
      } else if (set.image_ok(im)) {
        try {
          const InputGuard guard("descriptor " + pairs[c].descriptor.name, set.image(im));
          // With the detector's affine shapes: ssd / zncc sample the rectified patch (descriptor2d.hpp).
          const Regions2D regions{dk.kps, dk.shapes};
          out.d = timed_repetitions(s.repetitions, out.wall, out.cpu, &out.child,
                                    [&] { return descs[c]->compute(set.image(im), regions, set.source(im)); });
          out.shapes = kept_shapes(dk.kps, dk.shapes, out.d.keypoints);
          guard.check();
        } catch (const std::exception& e) {
          out.error = std::string("descriptor: ") + e.what();
        }
      }
      progress.tick();
    });

    std::vector<json> records(pairs.size() * set.pairs.size());
    progress.add_total(static_cast<long>(records.size()));
    fb::parallel_for(size_t(0), records.size(), [&](size_t k) {
      if (!want[k]) return progress.tick();
      const size_t c = k / set.pairs.size(), pi = k % set.pairs.size();
      const ImagePair& p = set.pairs[pi];
      const ImageItem& it = set.items[p.item];
      const std::string cl = component_label(detectors[pairs[c].detector]) + "+" + component_label(pairs[c].descriptor);
      json rec = skeleton(k);
      describe_pair(rec, src, set, p);
      const Description& da = described[c * n_img + p.item];
      const Description& db = described[c * n_img + n_items + pi];
      if (!p.error.empty()) {
        fail_record(rec, p.error);
      } else if (!da.error.empty() || !db.error.empty()) {
        fail_record(rec, cl + " on " + it.id + (da.error.empty() ? "/" + p.id + ": " + db.error : ": " + da.error));
      } else {
        try {
          const StereoGT* stereo = p.transform < 0 ? it.pairs[p.real].stereo.get() : nullptr;
          if (stereo) evaluate_stereo(rec, *descs[c], da, db, *stereo, s.repetitions);
          else evaluate(rec, *descs[c], da, db, set.gray_a[p.item].size(), p.gray_b.size(), p.H, s.repetitions);
          // The detections the descriptions started from: once per (detector, image), timed there.
          const Detection& ka = det[pairs[c].detector * n_img + p.item];
          const Detection& kb = det[pairs[c].detector * n_img + n_items + pi];
          json& timing = rec["timing"];
          timing["detect_a"] = timing_json(ka.wall, ka.cpu, &ka.child);
          timing["detect_b"] = timing_json(kb.wall, kb.cpu, &kb.child);
          timing["detect_a"]["input_size"] = set.gray_a[p.item].total();
          timing["detect_b"]["input_size"] = p.gray_b.total();
          timing["detect_a"]["input_unit"] = timing["detect_b"]["input_unit"] = "px";
        } catch (const std::exception& e) {
          fail_record(rec, std::string("evaluation failed: ") + e.what());
        }
      }
      s.record_done(k, rec);
      records[k] = std::move(rec);
      progress.tick();
    });
    if (!size_sweep.empty()) run_size_sweep(set, s, progress, records);
    keep_selected(s, records, progress);
    return records;
  }

  void overlay(const std::string& case_id, const RunSettings& s, OverlayCase& out) const override {
    Progress quiet(false);
    const PairSet set = build_pairs(src, s, quiet);
    std::vector<std::string> ids;
    for (const auto& c : pairs)
      for (size_t pi = 0; pi < set.pairs.size(); ++pi) {
        const ImagePair& p = set.pairs[pi];
        const ComponentRef& dref = detectors[c.detector];
        const std::string cl = component_label(dref) + "+" + component_label(c.descriptor);
        ids.push_back(CaseId{label, cl, set.items[p.item].id, p.id}.str());
        if (ids.back() != case_id) continue;
        if (!p.error.empty()) throw InputError("--case " + case_id, p.error);
        const auto det = reg->create<Detector2D>(dref);
        const auto desc = reg->create<Descriptor2D>(c.descriptor);
        // As run(): detect, describe (keeping the affine shapes of the kept keypoints), evaluate.
        auto described = [&](size_t im) {
          const Detection k = run_detector(*det, set.image(im), 1, dref.name, set.source(im));
          if (!k.error.empty()) throw InputError("--case " + case_id, "detector " + dref.name + ": " + k.error);
          Description d;
          d.d = desc->compute(set.image(im), k.kps, set.source(im));
          d.shapes = kept_shapes(k.kps, k.shapes, d.d.keypoints);
          return d;
        };
        const Description da = described(p.item), db = described(set.items.size() + pi);
        json scratch = new_record("matching2d", CaseId{label, cl, set.items[p.item].id, p.id});
        std::vector<std::pair<int, int>> op;
        evaluate(scratch, *desc, da, db, set.gray_a[p.item].size(), p.gray_b.size(), p.H, 1, &op);
        out.case_id = case_id;
        out.task = "matching2d";
        out.label = label;
        out.components = cl;
        out.correspondences = "operating-point descriptor matches";
        out.gray_a = set.gray_a[p.item];
        out.gray_b = p.gray_b;
        out.H = p.H;
        out.kps_a = da.d.keypoints;
        out.kps_b = db.d.keypoints;
        out.shapes_a = da.shapes;
        out.shapes_b = db.shapes;
        out.pairs = std::move(op);
        return;
      }
    throw InputError("--case " + case_id, unknown_case(label, ids));
  }

  // Each (detector, descriptor) timed on every item resized to each side of
  // "size_sweep" (README: Timing versus image size): one record per (pair,
  // item, side) with the detection's and the description's time.
  void run_size_sweep(const PairSet& set, const RunSettings& s, Progress& progress, std::vector<json>& records) const {
    const std::vector<SweepImage> ims = sweep_images(set, size_sweep);
    std::vector<json> out(pairs.size() * ims.size());
    progress.add_total(static_cast<long>(out.size()));
    fb::parallel_for(size_t(0), out.size(), [&](size_t k) {
      const size_t c = k / ims.size(), i = k % ims.size();
      const ComponentRef& dref = detectors[pairs[c].detector];
      const std::string cl = component_label(dref) + "+" + component_label(pairs[c].descriptor);
      json rec = sweep_record("matching2d", label, cl, src, set, ims[i]);
      rec["components"] = {{"detector", dref.to_json()}, {"descriptor", pairs[c].descriptor.to_json()}};
      try {
        const auto det = reg->create<Detector2D>(dref);
        const auto desc = reg->create<Descriptor2D>(pairs[c].descriptor);
        const Detection r = run_detector(*det, ims[i].gray, s.repetitions, dref.name, ims[i].source);
        if (!r.error.empty()) throw std::runtime_error("detector: " + r.error);
        Description d;
        const InputGuard guard("descriptor " + pairs[c].descriptor.name, ims[i].gray);
        d.d = timed_repetitions(s.repetitions, d.wall, d.cpu, &d.child,
                                [&] { return desc->compute(ims[i].gray, r.kps, ims[i].source); });
        guard.check();
        set_metric(rec, "n_a", static_cast<double>(d.d.keypoints.size()), "");  // the resized item is image A
        rec["timing"] = {{"detect", timing_json(r.wall, r.cpu, &r.child)},
                         {"describe", timing_json(d.wall, d.cpu, &d.child)}};
      } catch (const std::exception& e) {
        fail_record(rec, cl + " on " + ims[i].source.describe() + ": " + e.what());
      }
      out[k] = std::move(rec);
      progress.tick();
    });
    for (auto& r : out) records.push_back(std::move(r));
  }

  // `op_pairs`: when given, the operating-point matches (indices in da.d.keypoints, db.d.keypoints).
  void evaluate(json& rec, const Descriptor2D& desc, const Description& da, const Description& db, cv::Size sa,
                cv::Size sb, const cv::Matx33d& H, int reps,
                std::vector<std::pair<int, int>>* op_pairs = nullptr) const {
    const DistanceType dt = desc.distance();
    const RegionPairs rp = region_pairs(da.d.keypoints, db.d.keypoints, H, sa, sb, opt.gt(), da.shapes, db.shapes);
    const int na = static_cast<int>(rp.ia.size()), nb = static_cast<int>(rp.ib.size());
    const int n_gt = max_matching(na, nb, rp);
    std::unordered_set<long long> correct;
    for (const auto& q : rp.pairs) correct.insert(static_cast<long long>(q.i) * nb + q.j);
    auto is_correct = [&](int i, int j) { return correct.count(static_cast<long long>(i) * nb + j) != 0; };
    const cv::Mat qa = rows_of(da.d.descriptors, rp.ia), tb = rows_of(db.d.descriptors, rp.ib);

    // Nearest neighbours, timed over the repetitions.
    Knn2 ab, ba;
    std::vector<double> mw, mc;
    ChildTiming mr;
    timed_repetitions(reps, mw, mc, &mr, [&] {
      ab = knn2(qa, tb, dt);
      if (opt.strategy == Strategy::Mutual) ba = knn2(tb, qa, dt);
    });
    // Correct nearest-neighbour matches, each B region credited once.
    int nn_correct = 0;
    {
      std::vector<char> used(nb, 0);
      for (int i = 0; i < na; ++i) {
        const int j = ab.nn1[i];
        if (j >= 0 && !used[j] && is_correct(i, j)) {
          used[j] = 1;
          ++nn_correct;
        }
      }
    }

    // Candidates ranked by the strategy's swept value; the operating point.
    std::vector<Candidate> cand;
    double op = 0;  // operating threshold on score (accept score < op, or all for nn/mutual)
    const double thr = opt.distance_threshold > 0 ? opt.distance_threshold : desc.default_threshold();
    switch (opt.strategy) {
      case Strategy::NN:
      case Strategy::Mutual:
        for (int i = 0; i < na; ++i) {
          const int j = ab.nn1[i];
          if (j < 0) continue;
          if (opt.strategy == Strategy::Mutual && ba.nn1[j] != i) continue;
          cand.push_back({ab.d1[i], i, j, is_correct(i, j)});
        }
        op = std::numeric_limits<double>::infinity();
        break;
      case Strategy::Ratio:
        for (int i = 0; i < na; ++i) {
          const int j = ab.nn1[i];
          if (j < 0) continue;
          const float r = std::isinf(ab.d2[i]) ? 0.f : (ab.d2[i] > 0 ? ab.d1[i] / ab.d2[i] : 1.f);
          cand.push_back({r, i, j, is_correct(i, j)});
        }
        op = opt.ratio;
        break;
      case Strategy::Threshold:
        for_pairs_below(qa, tb, dt, static_cast<float>(2 * thr), [&](int i, int j, float d) {
          cand.push_back({d, i, j, is_correct(i, j)});
        });
        op = thr;
        break;
    }
    std::sort(cand.begin(), cand.end(), [](const Candidate& x, const Candidate& y) {
      return std::tie(x.score, x.i, x.j) < std::tie(y.score, y.i, y.j);
    });

    // Curve and average precision over the ranking. Precision counts every
    // correct match; recall credits each region (of A and of B) once, so
    // duplicate keypoints (SIFT's several orientations at one point) cannot
    // push it past the one-to-one correspondences.
    const int K = static_cast<int>(cand.size());
    const RankingCounts counts = count_ranking(cand, na, nb);
    const std::vector<int>& correct_at = counts.correct_at;
    const std::vector<int>& credit_at = counts.credit_at;
    std::vector<double> rec_v, fp_v, thr_v;
    if (K > 0 && n_gt > 0) {
      const int P = std::max(2, opt.curve_points);
      for (int s = 1; s <= P; ++s) {
        const int k = std::max(1, static_cast<int>(std::lround(static_cast<double>(K) * s / P)));
        rec_v.push_back(static_cast<double>(credit_at[k]) / n_gt);
        fp_v.push_back(1.0 - static_cast<double>(correct_at[k]) / k);
        thr_v.push_back(cand[k - 1].score);
      }
    }
    // Operating point.
    std::vector<cv::Point2f> pa, pb;
    int op_matches = 0;
    for (const auto& m : cand) {
      if (!(m.score < op)) break;
      ++op_matches;
      if (op_pairs) op_pairs->emplace_back(rp.ia[m.i], rp.ib[m.j]);
      pa.push_back(da.d.keypoints[rp.ia[m.i]].pt);
      pb.push_back(db.d.keypoints[rp.ib[m.j]].pt);
    }
    const int op_correct = correct_at[op_matches], op_credit = credit_at[op_matches];

    const char* no_gt = "no ground-truth correspondence";
    set_metric(rec, "n_a", static_cast<double>(da.d.keypoints.size()), "");
    set_metric(rec, "n_b", static_cast<double>(db.d.keypoints.size()), "");
    set_metric(rec, "rejected_a", da.d.rejected_border + da.d.rejected_flat, "");
    set_metric(rec, "rejected_flat_a", da.d.rejected_flat, "");
    set_metric(rec, "n_a_common", na, "");
    set_metric(rec, "n_b_common", nb, "");
    set_metric(rec, "correspondences", n_gt, "");
    set_metric(rec, "matching_score", std::min(na, nb) > 0 ? static_cast<double>(nn_correct) / std::min(na, nb) : kNaN,
               "no region in the common part of one image");
    set_metric(rec, "average_precision", average_precision(counts, n_gt), no_gt);
    set_metric(rec, "matches", op_matches, "");
    set_metric(rec, "correct_matches", op_correct, "");
    set_metric(rec, "precision", op_matches > 0 ? static_cast<double>(op_correct) / op_matches : kNaN, "no match");
    set_metric(rec, "recall", n_gt > 0 ? static_cast<double>(op_credit) / n_gt : kNaN, no_gt);

    // Homography from the operating-point matches.
    double inlier_ratio = kNaN, corner_err = kNaN;
    std::string why = "fewer than 4 matches";
    if (pa.size() >= 4) {
      cv::Mat mask;
      const cv::Mat He =
          cv::findHomography(pa, pb, cv::RANSAC, opt.ransac_threshold, mask, kRansacIterations, kRansacConfidence);
      if (He.empty()) {
        why = "findHomography found no model";
      } else {
        inlier_ratio = static_cast<double>(cv::countNonZero(mask)) / pa.size();
        cv::Matx33d E;
        He.convertTo(cv::Mat(3, 3, CV_64F, E.val), CV_64F);
        corner_err = homography_corner_error(E, H, sa);
        if (!std::isfinite(corner_err)) why = "estimated homography maps a corner to infinity";
      }
    }
    set_metric(rec, "homography_inlier_ratio", inlier_ratio, why);
    set_metric(rec, "homography_corner_error_px", corner_err, why);
    for (double px : metrics::homography_success_thresholds_px())
      set_metric(rec, "homography_success_" + std::to_string(static_cast<int>(px)) + "px",
                 std::isfinite(corner_err) && corner_err <= px ? 1.0 : 0.0, "");

    score_hpatches_protocol(rec, da.d, db.d, dt, H, sa,
                            {opt.keypoint_budget, opt.ransac_threshold, kRansacIterations, kRansacConfidence});

    rec["curves"] = {
        {"recall_vs_1-precision",
         {{"x", fp_v}, {"y", rec_v}, {"threshold", thr_v}, {"x_label", "1 - precision"}, {"y_label", "recall"}}}};
    json timing = description_timing(da, db);
    timing["match"] = timing_json(mw, mc, &mr);
    timing["match"]["input_size"] = static_cast<double>(na) * nb;
    timing["match"]["input_unit"] = "descriptor pairs";
    rec["timing"] = timing;
  }

  // A stereo pair (stereo-pairs dataset): disparity correctness and relative
  // pose (harness/tasks/stereo2d.hpp) instead of the homography metrics.
  void evaluate_stereo(json& rec, const Descriptor2D& desc, const Description& da, const Description& db,
                       const StereoGT& gt, int reps) const {
    std::vector<double> mw, mc;
    ChildTiming mr;
    const StereoProtocolOptions so{opt.keypoint_budget, opt.ransac_threshold, kStereoConfidence};
    timed_repetitions(reps, mw, mc, &mr, [&] {
      json r = rec;
      score_stereo_pair(r, da.d, db.d, desc.distance(), gt, so);
      rec = std::move(r);
      return 0;
    });
    set_metric(rec, "n_a", static_cast<double>(da.d.keypoints.size()), "");
    set_metric(rec, "n_b", static_cast<double>(db.d.keypoints.size()), "");
    json timing = description_timing(da, db);
    timing["match"] = timing_json(mw, mc, &mr);
    timing["match"]["input_size"] = static_cast<double>(da.d.keypoints.size()) * db.d.keypoints.size();
    timing["match"]["input_unit"] = "descriptor pairs";
    rec["timing"] = timing;
  }

  static json description_timing(const Description& da, const Description& db) {
    json timing = json::object();
    timing["describe_a"] = timing_json(da.wall, da.cpu, &da.child);
    if (!da.d.keypoints.empty())
      timing["describe_a"]["us_per_keypoint"] = 1e3 * median(da.wall) / da.d.keypoints.size();
    timing["describe_b"] = timing_json(db.wall, db.cpu, &db.child);
    if (!db.d.keypoints.empty())
      timing["describe_b"]["us_per_keypoint"] = 1e3 * median(db.wall) / db.d.keypoints.size();
    // Input sizes for timing-versus-size plots (REPORT_FORMAT.md: timing).
    timing["describe_a"]["input_size"] = da.d.keypoints.size();
    timing["describe_b"]["input_size"] = db.d.keypoints.size();
    timing["describe_a"]["input_unit"] = timing["describe_b"]["input_unit"] = "keypoints";
    return timing;
  }
};

class Matching2D final : public Task {
 public:
  std::unique_ptr<TaskPlan> plan(const json& spec, const std::string& path, const ParamSet& o,
                                 const Registry& reg) const override {
    check_task_keys(spec, path, "matching2d",
                    {"task", "label", "detectors", "descriptors", "pairs", "dataset", "transforms", "options",
                     "size_sweep"});
    auto plan = std::make_unique<Plan>();
    plan->reg = &reg;
    plan->label = spec.value("label", std::string("matching2d"));
    plan->opt = matching2d_params().decode(o);

    DetectorDescriptorPairs dp =
        parse_detector_descriptor_pairs(spec, path, Kind<Detector2D>::name, Kind<Descriptor2D>::name, reg);
    plan->detectors = std::move(dp.detectors);
    for (auto& q : dp.pairs) plan->pairs.push_back({q.detector, std::move(q.descriptor)});
    plan->src = parse_pair_source(spec, path, reg);
    plan->size_sweep = parse_size_sweep(spec, path);
    return plan;
  }
};

}  // namespace

void register_matching2d(Registry& r) {
  static const metrics::TaskMetrics decls(
      {&metrics::matching2d_metrics(), &metrics::hpatches_protocol_metrics(), &metrics::stereo_metrics()});
  ComponentInfo i;
  i.name = "matching2d";
  i.doc = "descriptor matching under homographies: recall vs 1-precision, AP, matching score, RANSAC homography";
  i.origin = "native";
  i.params = matching2d_params().schema();
  i.check = [](const ParamSet& p, const std::string& path) {
    const Strategy s = matching2d_params().decode(p).strategy;
    if (s != Strategy::Ratio && p.given("ratio"))
      throw InputError(path + ".ratio", "'ratio' only applies with strategy \"ratio\"");
    if (s != Strategy::Threshold && p.given("distance_threshold"))
      throw InputError(path + ".distance_threshold", "'distance_threshold' only applies with strategy \"threshold\"");
  };
  i.extra["metrics"] = decls.directions();
  // Summary columns (metric, header), in order; an array of arrays, not an object.
  i.extra["summary"] = {{"metrics",
                         json::array({json::array({"matching_score", "m.score"}),
                                      json::array({"average_precision", "AP"}), json::array({"recall", "recall"}),
                                      json::array({"precision", "precision"}),
                                      json::array({"homography_success_3px", "H@3px"})})},
                        {"timing", "describe_b"}};
  i.extra["headline_metrics"] = {"matching_score", "average_precision"};
  r.add<Task>(i, [](const ParamSet&) { return std::make_unique<Matching2D>(); });
}

}  // namespace fb

// The edges2d task: every edge detector (kind edge2d) on every image of an
// edge dataset (kind edgeset2d, exact ground truth), clean and under the
// photometric transforms given (blur, noise, jpeg, illumination; geometry
// would move the ground truth), scored by harness/edges_eval (BSDS one-to-one
// matching within `tolerance_px`, Pratt's FOM, localisation error) for all
// edges and apart for isoluminant and ordinary ones, and by the 2-D
// reconstruction of detectors/reconstruction2d (straight/curved accuracy per
// edge pixel, corner recall and error before and after refinement).
// Detection runs once per (detector, image), timed `repetitions` times, in
// parallel; records are keyed by case, so the report does not depend on the
// thread count. Noise is seeded from (suite seed, item, transform, level).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "harness/metrics/metric_decl.hpp"
#include "datasets/edges2d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/parallel.hpp"
#include "detectors/edge2d.hpp"
#include "detectors/reconstruction2d.hpp"
#include "harness/metrics/edges_eval.hpp"
#include "harness/tasks/pairs2d.hpp"
#include "harness/tasks/input_guard.hpp"
#include "harness/core/timed.hpp"
#include "harness/core/util.hpp"

namespace fb {
namespace {

struct Edges2DOptions {
  double tolerance_px = 2.0;
  double fom_alpha = 1.0 / 9;
  bool thin = true;
  bool reconstruction = true;
  double corner_radius_px = 4.0;
  double polygon_epsilon_px = 1.0;
  double circle_kappa = 0.05;
  int min_chain_px = 10;
};

// The defaults above; ranges (inclusive) and docs here, once.
const ParamBinding<Edges2DOptions>& edges2d_params() {
  using O = Edges2DOptions;
  static const auto b =
      ParamBinding<O>()
          .number("tolerance_px", &O::tolerance_px, 0.0, 20.0,
                  "a detected and a true edge pixel match within this distance (px)")
          .number("fom_alpha", &O::fom_alpha, 0.0, 10.0, "alpha of Pratt's figure of merit")
          .flag("thin", &O::thin, "thin the detector's map first (Guo-Hall), as BSDS does with bwmorph 'thin'")
          .flag("reconstruction", &O::reconstruction, "also run the 2-D reconstruction and score segments and corners")
          .number("corner_radius_px", &O::corner_radius_px, 0.5, 50.0,
                  "a reconstructed corner matches a true one within this (px)")
          .number("polygon_epsilon_px", &O::polygon_epsilon_px, 0.1, 20.0,
                  "Douglas-Peucker tolerance of the polygonal approximation (px)")
          .number("circle_kappa", &O::circle_kappa, 0.001, 1.0,
                  "dynamic circle threshold: |d - r| <= min(1 px, kappa r)")
          .integer("min_chain_px", &O::min_chain_px, 2, 10000, "edge chains shorter than this are dropped (px)");
  return b;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::vector<std::string> kPhotometric = {"blur", "noise", "jpeg", "illumination", "illumination-gradient"};

struct Image {
  int item = 0, transform = -1;  // -1: the clean image
  double level = 0;
  cv::Mat bgr;
  std::string id, error;
};

struct Detected {
  EdgeMap e;
  std::vector<double> wall, cpu;
  std::string error;
};

class Plan final : public TaskPlan {
 public:
  std::string label;
  ComponentRef dataset_ref;
  std::shared_ptr<EdgeDataset> dataset;
  std::vector<TransformSpec> transforms;
  std::vector<ComponentRef> detectors;
  double tolerance = 2, alpha = 1.0 / 9, corner_radius = 4;
  bool with_reconstruction = true, thin = true;
  ReconstructionOptions ropt;
  const Registry* reg = nullptr;

  size_t per_item() const {
    size_t n = 1;
    for (const auto& t : transforms) n += t.levels.size();
    return n;
  }
  size_t case_count() const override { return detectors.size() * dataset->count() * per_item(); }
  void check_data() const override {}
  // The items and every transformed copy.
  Footprint footprint() const override {
    Footprint f = dataset->footprint();
    f.bytes *= static_cast<double>(per_item());
    f.cases = static_cast<double>(case_count());
    return f;
  }

  std::vector<json> run(const RunSettings& s, Progress& progress) override {
    const std::vector<EdgeItem> items = dataset->load(mix_seed(s.seed, "edgeset:" + dataset_ref.key()));
    std::vector<Image> images;
    for (size_t i = 0; i < items.size(); ++i) {
      images.push_back({static_cast<int>(i), -1, 0, {}, "clean", ""});
      for (size_t t = 0; t < transforms.size(); ++t)
        for (double l : transforms[t].levels)
          images.push_back(
              {static_cast<int>(i), static_cast<int>(t), l, {}, transforms[t].ref.name + "@" + level_text(l), ""});
    }
    progress.add_total(static_cast<long>(images.size()));
    fb::parallel_for(size_t(0), images.size(), [&](size_t k) {
      Image& im = images[k];
      const EdgeItem& it = items[im.item];
      if (im.transform < 0) {
        im.bgr = it.image;
      } else {
        const TransformSpec& t = transforms[im.transform];
        try {
          const auto seed = mix_seed(s.seed, "transform:" + it.id + "/" + t.ref.key() + "@" + level_text(im.level));
          TransformedImage ti =
              guarded("transform " + t.ref.name, it.image, [&] { return t.impl->apply(it.image, im.level, seed); });
          if (cv::norm(cv::Mat(ti.H), cv::Mat(cv::Matx33d::eye())) > 1e-12)
            throw std::runtime_error("transform " + t.ref.name + " is not photometric");
          im.bgr = ti.image;
        } catch (const std::exception& e) {
          im.error = std::string("transform failed: ") + e.what();
        }
      }
      progress.tick();
    });
    std::vector<std::unique_ptr<Edge2D>> dets(detectors.size());
    std::vector<std::string> det_error(detectors.size());
    for (size_t d = 0; d < detectors.size(); ++d) {
      try {
        dets[d] = reg->create<Edge2D>(detectors[d]);
      } catch (const std::exception& e) {
        det_error[d] = std::string("cannot create edge detector: ") + e.what();
      }
    }
    const size_t n = images.size();
    std::vector<json> records(detectors.size() * n);
    progress.add_total(static_cast<long>(records.size()));
    fb::parallel_for(size_t(0), records.size(), [&](size_t k) {
      const size_t d = k / n, ii = k % n;
      const Image& im = images[ii];
      const EdgeItem& it = items[im.item];
      const std::string dl = component_label(detectors[d]);
      json rec = new_record("edges2d", CaseId{label, dl, it.id, im.id});
      rec["components"] = {{"detector", detectors[d].to_json()}};
      if (!s.runs(k, rec)) return progress.tick();
      rec["dataset"] = {{"name", dataset_ref.name}, {"params", dataset_ref.params.values()}, {"item", it.id}};
      if (im.transform < 0) {
        rec["transform"] = {{"name", "none"}, {"params", json::object()}, {"level", nullptr}};
      } else {
        const TransformSpec& t = transforms[im.transform];
        rec["transform"] = {{"name", t.ref.name},
                            {"params", t.ref.params.values()},
                            {"level", im.level},
                            {"unit", t.level.unit}};
      }
      if (!im.error.empty()) {
        fail_record(rec, im.error);
      } else if (!dets[d]) {
        fail_record(rec, det_error[d]);
      } else {
        try {
          evaluate(rec, *dets[d], im, it, s.repetitions);
        } catch (const std::exception& e) {
          fail_record(rec, "detector " + dl + " on " + it.id + "/" + im.id + ": " + e.what());
        }
      }
      s.record_done(k, rec);
      records[k] = std::move(rec);
      progress.tick();
    });
    keep_selected(s, records, progress);
    return records;
  }

  void evaluate(json& rec, const Edge2D& det, const Image& im, const EdgeItem& it, int reps) const {
    std::vector<double> wall, cpu;
    ChildTiming res;
    const InputGuard guard("edge detector " + rec["components"]["detector"]["name"].get<std::string>(), im.bgr);
    // The gradient plane is asked for only when the reconstruction reads it
    // (a detector may then skip it: canny.opencv does).
    EdgeRequest want;
    want.gradient = with_reconstruction;
    EdgeMap e = timed_repetitions(reps, wall, cpu, &res, [&] { return det.detect(im.bgr, want); });
    guard.check();
    if (e.map.size() != it.truth.size() || e.map.type() != CV_8U)
      throw std::runtime_error("edge map of the wrong size or type");
    Meter sw;
    if (thin) e = thinned(e);
    const EdgeScore sc = evaluate_edges(e, it.truth, it.foot, tolerance, alpha, false);
    const Meter::Reading eval = sw.stop();
    const char* nodet = "no detected edge pixel of this class";
    const char* notrue = "no true edge pixel of this class";
    const char* nomatch = "no matched edge pixel";
    auto put = [&](const EdgeClassScore& c, const std::string& suf) {
      set_metric(rec, "n_true" + suf, c.n_true, "");
      set_metric(rec, "n_detected" + suf, c.n_detected, "");
      set_metric(rec, "matched" + suf, c.matched_true, "");
      set_metric(rec, "precision" + suf, c.precision, nodet);
      set_metric(rec, "recall" + suf, c.recall, notrue);
      set_metric(rec, "f" + suf, c.f, c.n_true ? nodet : notrue);
      set_metric(rec, "fom" + suf, c.fom, "no true and no detected edge pixel of this class");
      set_metric(rec, "localisation_error" + suf + "_px", c.localisation_error, nomatch);
    };
    put(sc.all, "");
    put(sc.iso, "_iso");
    put(sc.ord, "_ord");
    json timing = json::object();
    timing["detect"] = timing_json(wall, cpu, &res);
    timing["detect"]["input_size"] = im.bgr.total();
    timing["detect"]["input_unit"] = "px";
    timing["detect"]["gradient_plane"] = want.gradient;  // whether the call returned the whole strength plane
    timing["evaluate"] = timing_json(eval);
    if (with_reconstruction) {
      Meter rw;
      const Reconstruction r = reconstruct(e, ropt);
      timing["reconstruct"] = timing_json(rw.stop());
      reconstruction_metrics(rec, r, it);
    }
    rec["timing"] = timing;
  }

  void reconstruction_metrics(json& rec, const Reconstruction& r, const EdgeItem& it) const {
    // Straight/curved: every chain point of a segment near a true side.
    long total = 0, correct = 0;
    for (const auto& sg : r.segments) {
      const auto& pts = r.chains[sg.chain];
      for (int i = sg.first; i < sg.last; ++i) {
        const cv::Point p(static_cast<int>(std::lround(pts[i].x)), static_cast<int>(std::lround(pts[i].y)));
        int side = -1;
        double bd = 1e9;
        const int R = static_cast<int>(std::ceil(tolerance));
        for (int dy = -R; dy <= R; ++dy)
          for (int dx = -R; dx <= R; ++dx) {
            const cv::Point q(p.x + dx, p.y + dy);
            if (q.x < 0 || q.y < 0 || q.x >= it.side.cols || q.y >= it.side.rows) continue;
            const int sd = it.side.at<int>(q);
            const double dd = dx * dx + dy * dy;
            if (sd >= 0 && dd <= tolerance * tolerance && dd < bd) bd = dd, side = sd;
          }
        if (side < 0) continue;
        ++total;
        correct += it.sides[side].curved == sg.curved;
      }
    }
    set_metric(rec, "straight_curved_accuracy", total ? double(correct) / total : kNaN, "no segment near a true edge");
    // Corners: true polygon corners against refined corners, one to one, nearest first.
    struct C {
      double d;
      int t, c;
    };
    std::vector<cv::Point2d> truth;
    for (const auto& sh : it.shapes)
      for (const auto& c : sh.corners) truth.push_back(c);
    std::vector<C> cand;
    for (size_t t = 0; t < truth.size(); ++t)
      for (size_t c = 0; c < r.corners.size(); ++c) {
        const double d = cv::norm(r.corners[c].refined - truth[t]);
        if (d <= corner_radius) cand.push_back({d, static_cast<int>(t), static_cast<int>(c)});
      }
    std::stable_sort(cand.begin(), cand.end(), [](const C& a, const C& b) { return a.d < b.d; });
    std::vector<char> ut(truth.size(), 0), uc(r.corners.size(), 0);
    double err = 0, err0 = 0;
    long found = 0;
    for (const auto& c : cand) {
      if (ut[c.t] || uc[c.c]) continue;
      ut[c.t] = uc[c.c] = 1;
      ++found;
      err += c.d;
      err0 += cv::norm(r.corners[c.c].initial - truth[c.t]);
    }
    set_metric(rec, "n_corners_true", static_cast<double>(truth.size()), "");
    set_metric(rec, "n_corners", static_cast<double>(r.corners.size()), "");
    set_metric(rec, "corner_recall", truth.empty() ? kNaN : double(found) / truth.size(), "no true corner");
    set_metric(rec, "corner_error_px", found ? err / found : kNaN, "no corner found");
    set_metric(rec, "corner_error_unrefined_px", found ? err0 / found : kNaN, "no corner found");
    set_metric(rec, "n_segments", static_cast<double>(r.segments.size()), "");
  }
};

class Edges2D final : public Task {
 public:
  std::unique_ptr<TaskPlan> plan(const json& spec, const std::string& path, const ParamSet& o,
                                 const Registry& reg) const override {
    check_task_keys(spec, path, "edges2d", {"task", "label", "detectors", "dataset", "transforms", "options"});
    auto plan = std::make_unique<Plan>();
    plan->reg = &reg;
    plan->label = spec.value("label", std::string("edges2d"));
    const Edges2DOptions opt = edges2d_params().decode(o);
    plan->tolerance = opt.tolerance_px;
    plan->alpha = opt.fom_alpha;
    plan->corner_radius = opt.corner_radius_px;
    plan->with_reconstruction = opt.reconstruction;
    plan->thin = opt.thin;
    plan->ropt.epsilon = opt.polygon_epsilon_px;
    plan->ropt.kappa = opt.circle_kappa;
    plan->ropt.min_chain = opt.min_chain_px;
    plan->detectors = parse_component_list(spec, "detectors", Kind<Edge2D>::name, path, reg, true);
    if (!spec.contains("dataset")) throw InputError(path, "missing \"dataset\"");
    plan->dataset_ref = reg.resolve(spec["dataset"], Kind<EdgeDataset>::name, path + ".dataset");
    plan->dataset = reg.create<EdgeDataset>(plan->dataset_ref);
    if (spec.contains("transforms")) {
      const json& ts = spec["transforms"];
      if (!ts.is_array() || ts.empty())
        throw InputError(path + ".transforms",
                         "expected a non-empty array of photometric transforms (or leave it out)");
      for (size_t i = 0; i < ts.size(); ++i)
        if (ts[i].is_object() && ts[i].contains("name") && ts[i]["name"].is_string() &&
            std::find(kPhotometric.begin(), kPhotometric.end(), ts[i]["name"].get<std::string>()) ==
                kPhotometric.end() &&
            reg.find(ts[i]["name"].get<std::string>(), "transform2d"))
          throw InputError(path + ".transforms[" + std::to_string(i) + "].name",
                           "edges2d takes photometric transforms only (blur, noise, jpeg, illumination, "
                           "illumination-gradient): '" +
                               ts[i]["name"].get<std::string>() + "' moves the ground truth");
      // The shared parser checks names, params and levels with the same messages as the other 2D tasks.
      json shim = {{"dataset", "synthetic2d"}, {"transforms", ts}};
      plan->transforms = parse_pair_source(shim, path, reg).transforms;
    }
    return plan;
  }
};

}  // namespace

void register_edges2d(Registry& r) {
  static const metrics::TaskMetrics decls({&metrics::edges_metrics()});
  ComponentInfo i;
  i.name = "edges2d";
  i.doc = "edge detectors against exact edges: BSDS precision/recall/F, Pratt's FOM, localisation, isoluminant apart";
  i.origin = "native";
  i.params = edges2d_params().schema();
  i.extra["metrics"] = decls.directions();
  i.extra["summary"] = {{"metrics", json::array({json::array({"f", "F"}), json::array({"recall", "recall"}),
                                                 json::array({"recall_iso", "recall-iso"}), json::array({"fom", "FOM"}),
                                                 json::array({"corner_error_px", "corner-px"})})},
                        {"timing", "detect"}};
  i.extra["headline_metrics"] = {"f", "recall_iso", "fom"};
  r.add<Task>(i, [](const ParamSet&) { return std::make_unique<Edges2D>(); });
}

}  // namespace fb

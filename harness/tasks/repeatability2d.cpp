// The repeatability2d task: every detector on every (image, transform, level)
// pair and on the real pairs a dataset ships, scored by harness/repeatability2d
// (VGG region overlap and Schmid's point distance). Each image is generated
// once and each detector runs once per image (timed `repetitions` times);
// stages run in parallel with TBB and every result is keyed by case, so the
// report does not depend on the thread count.
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <sstream>

#include "harness/metrics/keypoint_consistency.hpp"
#include "harness/metrics/metric_decl.hpp"
#include "harness/tasks/overlay_case.hpp"
#include "harness/tasks/pairs2d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/parallel.hpp"
#include "harness/metrics/repeatability2d.hpp"
#include "harness/core/timed.hpp"
#include "harness/core/util.hpp"

namespace fb {
namespace {

// The task's options are RepeatabilityOptions (its defaults); ranges and docs here, once.
const ParamBinding<RepeatabilityOptions>& repeatability2d_params() {
  using O = RepeatabilityOptions;
  using C = O::CommonPart;
  static const auto b =
      ParamBinding<O>()
          .number("overlap_threshold", &O::overlap_threshold, 0.01, 1.0,
                  "a correspondence needs overlap error below this")
          .number("normalised_radius", &O::normalised_radius, 0.0, 1000.0,
                  "scale region shapes so region A has this radius (px) before the overlap (0: off)")
          .number("magnification", &O::magnification, 0.05, 20.0, "region radius = magnification * keypoint size / 2")
          .number("point_tolerance", &O::point_tolerance, 0.01, 50.0, "point version: |H xa - xb| below this (px)")
          .number("candidate_radius", &O::candidate_radius, 0.5, 100.0,
                  "candidate pairs: centre distance below this times sqrt(a b) of region A (px)")
          .choice("common_part", &O::common_part, EnumTable<C>{{"vgg", C::Vgg}, {"opencv", C::OpenCv}},
                  "vgg: region inside its image and its projection inside the other; opencv: as "
                  "cv::evaluateFeatureDetector");
  return b;
}

class Plan final : public TaskPlan, public OverlaySource {
 public:
  std::string label;
  PairSource src;
  std::vector<ComponentRef> detectors;
  RepeatabilityOptions opt;
  std::vector<int> size_sweep;  // "size_sweep": image sides on which each detector is timed
  const Registry* reg = nullptr;

  size_t case_count() const override {
    return detectors.size() * (src.pair_count() + src.item_count() * size_sweep.size());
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
      const size_t d = k / set.pairs.size(), pi = k % set.pairs.size();
      json rec = new_record("repeatability2d", CaseId{label, component_label(detectors[d]),
                                                      set.items[set.pairs[pi].item].id, set.pairs[pi].id});
      rec["components"] = {{"detector", detectors[d].to_json()}};
      return rec;
    };
    // A selection (run --filter/--shard/--resume): detect only on the images its cases use.
    std::vector<char> want(detectors.size() * set.pairs.size(), 1), need;
    if (s.select) {
      need.assign(detectors.size() * n_img, 0);
      for (size_t k = 0; k < want.size(); ++k) {
        want[k] = s.runs(k, skeleton(k));
        const size_t d = k / set.pairs.size(), pi = k % set.pairs.size();
        if (want[k]) need[d * n_img + set.pairs[pi].item] = need[d * n_img + n_items + pi] = 1;
      }
    }
    const std::vector<Detection> det =
        detect_all(detectors, *reg, set, s.repetitions, progress, s.select ? &need : nullptr);
    std::vector<json> records(detectors.size() * set.pairs.size());
    progress.add_total(static_cast<long>(records.size()));
    fb::parallel_for(size_t(0), records.size(), [&](size_t k) {
      if (!want[k]) return progress.tick();
      const size_t d = k / set.pairs.size(), pi = k % set.pairs.size();
      const ImagePair& p = set.pairs[pi];
      const ImageItem& it = set.items[p.item];
      const std::string dl = component_label(detectors[d]);
      json rec = skeleton(k);
      describe_pair(rec, src, set, p);
      const Detection& da = det[d * n_img + p.item];
      const Detection& db = det[d * n_img + n_items + pi];
      if (!p.error.empty()) {
        fail_record(rec, p.error);
      } else if (!da.error.empty()) {
        fail_record(rec, "detector " + dl + " on " + it.id + ": " + da.error);
      } else if (!db.error.empty()) {
        fail_record(rec, "detector " + dl + " on " + it.id + "/" + p.id + ": " + db.error);
      } else {
        try {
          std::vector<double> eval_wall, eval_cpu;  // one call (the evaluation is not a component)
          ChildTiming eval_res;
          const RepeatabilityResult r = timed_repetitions(1, eval_wall, eval_cpu, &eval_res, [&] {
            return evaluate_repeatability(da.kps, db.kps, p.H, set.gray_a[p.item].size(), p.gray_b.size(), opt,
                                          da.shapes, db.shapes);
          });
          const char* none = "no region in the common part of one image";
          const char* nocorr = "no correspondence";
          set_metric(rec, "n_a", r.n_a, "");
          set_metric(rec, "n_b", r.n_b, "");
          set_metric(rec, "n_a_common", r.n_a_common, "");
          set_metric(rec, "n_b_common", r.n_b_common, "");
          set_metric(rec, "correspondences", r.correspondences, "");
          set_metric(rec, "repeatability", r.repeatability, none);
          set_metric(rec, "mean_overlap_error", r.mean_overlap_error, nocorr);
          set_metric(rec, "localisation_error_px", r.localisation_error, nocorr);
          set_metric(rec, "point_n_a", r.point_n_a, "");
          set_metric(rec, "point_n_b", r.point_n_b, "");
          set_metric(rec, "point_correspondences", r.point_correspondences, "");
          set_metric(rec, "point_repeatability", r.point_repeatability, none);
          set_metric(rec, "point_localisation_error_px", r.point_localisation_error, nocorr);
          const KeypointConsistency kc = keypoint_consistency(da.kps, db.kps, p.H, r.matches);
          set_metric(rec, "orientation_consistency", kc.orientation, kc.orientation_why);
          set_metric(rec, "scale_consistency", kc.scale, kc.scale_why);
          json timing = json::object();
          timing["detect_a"] = timing_json(da.wall, da.cpu, &da.child);
          timing["detect_b"] = timing_json(db.wall, db.cpu, &db.child);
          if (!db.kps.empty()) timing["detect_b"]["us_per_keypoint"] = 1e3 * median(db.wall) / db.kps.size();
          timing["evaluate"] = timing_json(eval_wall, eval_cpu, &eval_res);
          // Input sizes for timing-versus-size plots (REPORT_FORMAT.md: timing).
          timing["detect_a"]["input_size"] = set.gray_a[p.item].total();
          timing["detect_b"]["input_size"] = p.gray_b.total();
          timing["detect_a"]["input_unit"] = timing["detect_b"]["input_unit"] = "px";
          rec["timing"] = timing;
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
    for (const auto& d : detectors)
      for (const auto& p : set.pairs) {
        ids.push_back(CaseId{label, component_label(d), set.items[p.item].id, p.id}.str());
        if (ids.back() != case_id) continue;
        if (!p.error.empty()) throw InputError("--case " + case_id, p.error);
        const auto det = reg->create<Detector2D>(d);
        const Detection da = run_detector(*det, set.gray_a[p.item], 1, d.name, set.source(p.item));
        const Detection db =
            run_detector(*det, p.gray_b, 1, d.name, set.source(set.items.size() + (&p - set.pairs.data())));
        if (!da.error.empty() || !db.error.empty())
          throw InputError("--case " + case_id, "detector " + d.name + ": " + (da.error.empty() ? db.error : da.error));
        const RepeatabilityResult r = evaluate_repeatability(da.kps, db.kps, p.H, set.gray_a[p.item].size(),
                                                             p.gray_b.size(), opt, da.shapes, db.shapes);
        out.case_id = case_id;
        out.task = "repeatability2d";
        out.label = label;
        out.components = component_label(d);
        out.correspondences = "region correspondences (overlap error < " + level_text(opt.overlap_threshold) + ")";
        out.gray_a = set.gray_a[p.item];
        out.gray_b = p.gray_b;
        out.H = p.H;
        out.kps_a = da.kps;
        out.kps_b = db.kps;
        out.shapes_a = da.shapes;
        out.shapes_b = db.shapes;
        out.pairs = r.matches;
        return;
      }
    throw InputError("--case " + case_id, unknown_case(label, ids));
  }

  // Each detector timed on every item resized to each side of "size_sweep"
  // (README: Timing versus image size): one record per (detector, item, side).
  void run_size_sweep(const PairSet& set, const RunSettings& s, Progress& progress, std::vector<json>& records) const {
    const std::vector<SweepImage> ims = sweep_images(set, size_sweep);
    std::vector<json> out(detectors.size() * ims.size());
    progress.add_total(static_cast<long>(out.size()));
    fb::parallel_for(size_t(0), out.size(), [&](size_t k) {
      const size_t d = k / ims.size(), i = k % ims.size();
      const std::string dl = component_label(detectors[d]);
      json rec = sweep_record("repeatability2d", label, dl, src, set, ims[i]);
      rec["components"] = {{"detector", detectors[d].to_json()}};
      try {
        const auto det = reg->create<Detector2D>(detectors[d]);
        const Detection r = run_detector(*det, ims[i].gray, s.repetitions, detectors[d].name, ims[i].source);
        if (!r.error.empty()) throw std::runtime_error(r.error);
        set_metric(rec, "n_a", static_cast<double>(r.kps.size()), "");  // the resized item is image A
        rec["timing"] = {{"detect", timing_json(r.wall, r.cpu, &r.child)}};
      } catch (const std::exception& e) {
        fail_record(rec, "detector " + dl + " on " + ims[i].source.describe() + ": " + e.what());
      }
      out[k] = std::move(rec);
      progress.tick();
    });
    for (auto& r : out) records.push_back(std::move(r));
  }
};

class Repeatability2D final : public Task {
 public:
  std::unique_ptr<TaskPlan> plan(const json& spec, const std::string& path, const ParamSet& o,
                                 const Registry& reg) const override {
    check_task_keys(spec, path, "repeatability2d",
                    {"task", "label", "detectors", "dataset", "transforms", "options", "size_sweep"});
    auto plan = std::make_unique<Plan>();
    plan->reg = &reg;
    plan->label = spec.value("label", std::string("repeatability2d"));
    plan->opt = repeatability2d_params().decode(o);
    plan->detectors = parse_component_list(spec, "detectors", Kind<Detector2D>::name, path, reg, true);
    plan->src = parse_pair_source(spec, path, reg);
    if (plan->src.dataset->disparity_truth())
      throw InputError(path + ".dataset", "dataset " + plan->src.dataset_ref.name +
                                              " has disparity ground truth, not homographies: matching2d scores its "
                                              "pairs, repeatability2d cannot");
    plan->size_sweep = parse_size_sweep(spec, path);
    return plan;
  }
};

}  // namespace

void register_repeatability2d(Registry& r) {
  static const metrics::TaskMetrics decls(
      {&metrics::repeatability2d_metrics(), &metrics::keypoint_consistency_metrics()});
  ComponentInfo i;
  i.name = "repeatability2d";
  i.doc = "detector repeatability under homographies: VGG region overlap and 1.5 px point distance";
  i.origin = "native";
  i.params = repeatability2d_params().schema();
  i.extra["metrics"] = decls.directions();
  // Summary columns (metric, header), in order; an array of arrays, not an object.
  i.extra["summary"] = {{"metrics", json::array({json::array({"repeatability", "repeat."}),
                                                 json::array({"point_repeatability", "point-rep."}),
                                                 json::array({"n_b", "n_b"})})},
                        {"timing", "detect_b"}};
  i.extra["headline_metrics"] = {"repeatability", "point_repeatability"};
  r.add<Task>(i, [](const ParamSet&) { return std::make_unique<Repeatability2D>(); });
}

}  // namespace fb

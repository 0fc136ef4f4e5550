// The repeatability2d task: every detector on every (image, transform, level)
// pair and on the real pairs a dataset ships, scored by harness/repeatability2d
// (VGG region overlap and Schmid's point distance). Each image is generated
// once and each detector runs once per image (timed `repetitions` times);
// stages run in parallel with TBB and every result is keyed by case, so the
// report does not depend on the thread count.
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <sstream>

#include "datasets/images2d.hpp"
#include "detectors/detector2d.hpp"
#include "harness/repeatability2d.hpp"
#include "harness/task.hpp"
#include "harness/transforms2d.hpp"
#include "harness/util.hpp"

namespace fb {
namespace {

struct TransformSpec {
  ComponentRef ref;
  std::shared_ptr<Transform2D> impl;
  LevelSpec level;
  std::vector<double> levels;
};

struct PairCase {
  int item = 0;
  int transform = -1;  // -1: the dataset's real pair
  double level = 0;
  cv::Mat gray_b;
  cv::Matx33d H;
  std::string id;  // "<transform>@<level>" or "pair:<id>"
  std::string error;
};

struct Detection {
  std::vector<cv::KeyPoint> kps;
  std::vector<double> wall, cpu;
  std::string error;
};

std::string level_text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

Detection run_detector(const Detector2D& d, const cv::Mat& gray, int reps) {
  Detection out;
  try {
    for (int r = 0; r < reps; ++r) {
      Stopwatch sw;
      auto k = d.detect(gray);
      out.cpu.push_back(sw.cpu_ms());
      out.wall.push_back(sw.wall_ms());
      if (r == 0) out.kps = std::move(k);
    }
    canonical_order(out.kps);
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  return out;
}

cv::Mat to_gray(const cv::Mat& img) {
  if (img.channels() == 1) return img;
  cv::Mat g;
  cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  return g;
}

class Plan final : public TaskPlan {
 public:
  std::string label;
  ComponentRef dataset_ref;
  std::unique_ptr<ImageDataset> dataset;
  std::vector<ComponentRef> detectors;
  std::vector<TransformSpec> transforms;
  RepeatabilityOptions opt;
  size_t n_items = 0, n_pairs_per_item = 0;
  const Registry* reg = nullptr;

  size_t case_count() const override { return detectors.size() * n_items * n_pairs_per_item; }
  void check_data() const override { dataset->check(); }

  std::vector<json> run(const RunSettings& s, Progress& progress) override {
    const std::vector<ImageItem> items = dataset->load(mix_seed(s.seed, "dataset:" + dataset_ref.key()));
    std::vector<cv::Mat> gray_a(items.size());
    std::vector<PairCase> pairs;
    for (size_t i = 0; i < items.size(); ++i) {
      if (items[i].pair) {
        PairCase p;
        p.item = static_cast<int>(i);
        p.id = "pair:" + items[i].pair->id;
        pairs.push_back(p);
      }
      for (size_t t = 0; t < transforms.size(); ++t)
        for (double l : transforms[t].levels) {
          PairCase p;
          p.item = static_cast<int>(i);
          p.transform = static_cast<int>(t);
          p.level = l;
          p.id = transforms[t].ref.name + "@" + level_text(l);
          pairs.push_back(p);
        }
    }
    const long n_cases = static_cast<long>(detectors.size() * pairs.size());
    const long n_images = static_cast<long>(items.size() + pairs.size());
    progress.add_total(n_images + static_cast<long>(detectors.size()) * n_images + n_cases);

    // Stage 1: images.
    tbb::parallel_for(size_t(0), items.size() + pairs.size(), [&](size_t k) {
      if (k < items.size()) {
        gray_a[k] = to_gray(items[k].image);
      } else {
        PairCase& p = pairs[k - items.size()];
        const ImageItem& it = items[p.item];
        try {
          if (p.transform < 0) {
            p.gray_b = to_gray(it.pair->image);
            p.H = it.pair->H;
          } else {
            const TransformSpec& t = transforms[p.transform];
            const auto seed = mix_seed(s.seed, "transform:" + it.id + "/" + t.ref.key() + "@" + level_text(p.level));
            TransformedImage ti = t.impl->apply(it.image, p.level, seed);
            p.gray_b = to_gray(ti.image);
            p.H = ti.H;
          }
        } catch (const std::exception& e) {
          p.error = std::string("transform failed: ") + e.what();
        }
      }
      progress.tick();
    });

    // Stage 2: detections, one per (detector, image).
    std::vector<std::unique_ptr<Detector2D>> dets(detectors.size());
    std::vector<std::string> det_error(detectors.size());
    for (size_t d = 0; d < detectors.size(); ++d) {
      try {
        dets[d] = reg->create<Detector2D>(detectors[d]);
      } catch (const std::exception& e) {
        det_error[d] = std::string("cannot create detector: ") + e.what();
      }
    }
    const size_t n_img = items.size() + pairs.size();
    std::vector<Detection> det(detectors.size() * n_img);
    tbb::parallel_for(size_t(0), det.size(), [&](size_t k) {
      const size_t d = k / n_img, im = k % n_img;
      if (!dets[d]) {
        det[k].error = det_error[d];
      } else if (im < items.size()) {
        det[k] = run_detector(*dets[d], gray_a[im], s.repetitions);
      } else if (pairs[im - items.size()].error.empty()) {
        det[k] = run_detector(*dets[d], pairs[im - items.size()].gray_b, s.repetitions);
      }
      progress.tick();
    });

    // Stage 3: evaluation, one record per (detector, pair).
    std::vector<json> records(static_cast<size_t>(n_cases));
    tbb::parallel_for(size_t(0), records.size(), [&](size_t k) {
      const size_t d = k / pairs.size(), pi = k % pairs.size();
      const PairCase& p = pairs[pi];
      const ImageItem& it = items[p.item];
      const std::string dl = component_label(detectors[d]);
      json rec = new_record("repeatability2d", label, label + "/" + dl + "/" + it.id + "/" + p.id);
      rec["components"] = {{"detector", detectors[d].to_json()}};
      rec["dataset"] = {{"name", dataset_ref.name}, {"params", dataset_ref.params.values()}, {"item", it.id}};
      if (p.transform < 0) {
        rec["transform"] = {{"name", "real-pair"}, {"params", json::object()}, {"level", nullptr},
                            {"target", it.pair->id}};
      } else {
        const TransformSpec& t = transforms[p.transform];
        rec["transform"] = {{"name", t.ref.name}, {"params", t.ref.params.values()}, {"level", p.level},
                            {"unit", t.level.unit}};
      }
      const Detection& da = det[d * n_img + p.item];
      const Detection& db = det[d * n_img + items.size() + pi];
      if (!p.error.empty()) {
        fail_record(rec, p.error);
      } else if (!da.error.empty()) {
        fail_record(rec, "detector " + dl + " on " + it.id + ": " + da.error);
      } else if (!db.error.empty()) {
        fail_record(rec, "detector " + dl + " on " + it.id + "/" + p.id + ": " + db.error);
      } else {
        try {
          Stopwatch sw;
          const RepeatabilityResult r =
              evaluate_repeatability(da.kps, db.kps, p.H, gray_a[p.item].size(), p.gray_b.size(), opt);
          const double eval_wall = sw.wall_ms(), eval_cpu = sw.cpu_ms();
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
          set_metric(rec, "point_repeatability", r.point_repeatability, "no keypoint in the common part of one image");
          set_metric(rec, "point_localisation_error_px", r.point_localisation_error, nocorr);
          json timing = json::object();
          timing["detect_a"] = timing_json(da.wall, da.cpu);
          timing["detect_b"] = timing_json(db.wall, db.cpu);
          if (!db.kps.empty()) timing["detect_b"]["us_per_keypoint"] = 1e3 * median(db.wall) / db.kps.size();
          timing["evaluate"] = timing_json({eval_wall}, {eval_cpu});
          // Input sizes for timing-versus-size plots (REPORT_FORMAT.md: timing).
          timing["detect_a"]["input_size"] = gray_a[p.item].total();
          timing["detect_b"]["input_size"] = p.gray_b.total();
          timing["detect_a"]["input_unit"] = timing["detect_b"]["input_unit"] = "px";
          rec["timing"] = timing;
        } catch (const std::exception& e) {
          fail_record(rec, std::string("evaluation failed: ") + e.what());
        }
      }
      records[k] = std::move(rec);
      progress.tick();
    });
    return records;
  }
};

class Repeatability2D final : public Task {
 public:
  std::unique_ptr<TaskPlan> plan(const json& spec, const std::string& path, const ParamSet& o,
                                 const Registry& reg) const override {
    static const std::vector<std::string> keys = {"task", "label", "detectors", "dataset", "transforms", "options"};
    for (auto it = spec.begin(); it != spec.end(); ++it)
      if (std::find(keys.begin(), keys.end(), it.key()) == keys.end()) {
        std::string msg = "unknown key '" + it.key() + "' in a repeatability2d task";
        auto near = closest_names(it.key(), keys);
        if (!near.empty()) msg += " (closest: " + near[0] + ")";
        throw InputError(path + "." + it.key(), msg);
      }
    auto plan = std::make_unique<Plan>();
    plan->reg = &reg;
    plan->label = spec.value("label", std::string("repeatability2d"));
    plan->opt.overlap_threshold = o.get_double("overlap_threshold");
    plan->opt.normalised_radius = o.get_double("normalised_radius");
    plan->opt.magnification = o.get_double("magnification");
    plan->opt.point_tolerance = o.get_double("point_tolerance");
    plan->opt.candidate_radius = o.get_double("candidate_radius");
    plan->opt.common_part = o.get_string("common_part") == "opencv" ? RepeatabilityOptions::CommonPart::OpenCv
                                                                     : RepeatabilityOptions::CommonPart::Vgg;
    // Detectors.
    if (!spec.contains("detectors")) throw InputError(path, "missing \"detectors\"");
    const json& ds = spec["detectors"];
    if (!ds.is_array() || ds.empty()) throw InputError(path + ".detectors", "expected a non-empty array of detectors");
    std::set<std::string> seen;
    for (size_t i = 0; i < ds.size(); ++i) {
      const std::string p = path + ".detectors[" + std::to_string(i) + "]";
      ComponentRef ref = reg.resolve(ds[i], Kind<Detector2D>::name, p);
      if (!seen.insert(ref.key()).second)
        throw InputError(p, "detector " + component_label(ref) + " is listed twice");
      plan->detectors.push_back(std::move(ref));
    }
    // Dataset.
    if (!spec.contains("dataset")) throw InputError(path, "missing \"dataset\"");
    plan->dataset_ref = reg.resolve(spec["dataset"], Kind<ImageDataset>::name, path + ".dataset");
    plan->dataset = reg.create<ImageDataset>(plan->dataset_ref);
    // Transforms.
    const json ts = spec.value("transforms", json::array());
    if (!ts.is_array()) throw InputError(path + ".transforms", "expected an array of transforms");
    for (size_t i = 0; i < ts.size(); ++i) {
      const std::string p = path + ".transforms[" + std::to_string(i) + "]";
      const json& t = ts[i];
      if (!t.is_object()) throw InputError(p, "expected {\"name\": ..., \"levels\": [...], \"params\": {...}}");
      json ref_json = json::object();
      for (auto it = t.begin(); it != t.end(); ++it) {
        if (it.key() == "name" || it.key() == "params") ref_json[it.key()] = it.value();
        else if (it.key() != "levels")
          throw InputError(p + "." + it.key(), "unknown key '" + it.key() + "' (a transform takes name, params, levels)");
      }
      TransformSpec tspec;
      tspec.ref = reg.resolve(ref_json, Kind<Transform2D>::name, p);
      tspec.level = level_spec(*reg.find(tspec.ref.name));
      if (!t.contains("levels")) throw InputError(p, "missing \"levels\"");
      const json& lv = t["levels"];
      if (!lv.is_array() || lv.empty()) throw InputError(p + ".levels", "expected a non-empty array of numbers");
      for (size_t k = 0; k < lv.size(); ++k) {
        const std::string lp = p + ".levels[" + std::to_string(k) + "]";
        if (!lv[k].is_number()) throw InputError(lp, "expected a number, got " + lv[k].dump());
        const double v = lv[k].get<double>();
        if (v < tspec.level.min || v > tspec.level.max)
          throw InputError(lp, "level " + lv[k].dump() + " out of range [" + level_text(tspec.level.min) + ", " +
                                   level_text(tspec.level.max) + "] " + tspec.level.unit + " of " + tspec.ref.name);
        if (std::find(tspec.levels.begin(), tspec.levels.end(), v) != tspec.levels.end())
          throw InputError(lp, "level " + lv[k].dump() + " is listed twice");
        tspec.levels.push_back(v);
      }
      for (const auto& other : plan->transforms)
        if (other.ref.key() == tspec.ref.key())
          throw InputError(p, "transform " + component_label(tspec.ref) + " is listed twice (merge the levels)");
      tspec.impl = reg.create<Transform2D>(tspec.ref);
      plan->transforms.push_back(std::move(tspec));
    }
    plan->n_items = plan->dataset->count();
    size_t per_item = 0;
    for (const auto& t : plan->transforms) per_item += t.levels.size();
    plan->n_pairs_per_item = per_item + (plan->dataset->has_pairs() ? 1 : 0);
    if (plan->n_pairs_per_item == 0)
      throw InputError(path + ".transforms", "no transform given and dataset " + plan->dataset_ref.name +
                                                 " has no real pairs: the task would have no case");
    return plan;
  }
};

}  // namespace

void register_repeatability2d(Registry& r) {
  ComponentInfo i;
  i.name = "repeatability2d";
  i.doc = "detector repeatability under homographies: VGG region overlap and 1.5 px point distance";
  i.origin = "native";
  i.params.add_double("overlap_threshold", 0.4, 0.01, 1.0, "a correspondence needs overlap error below this")
      .add_double("normalised_radius", 30.0, 0.0, 1000.0,
                  "scale region shapes so region A has this radius (px) before the overlap (0: off)")
      .add_double("magnification", 1.0, 0.05, 20.0, "region radius = magnification * keypoint size / 2")
      .add_double("point_tolerance", 1.5, 0.01, 50.0, "point version: |H xa - xb| below this (px)")
      .add_double("candidate_radius", 4.0, 0.5, 100.0,
                  "candidate pairs: centre distance below this times sqrt(a b) of region A (px)")
      .add_enum("common_part", "vgg", {"vgg", "opencv"},
                "vgg: region inside its image and its projection inside the other; opencv: as "
                "cv::evaluateFeatureDetector");
  i.extra["metrics"] = {
      {"repeatability", "higher"}, {"point_repeatability", "higher"}, {"correspondences", "higher"},
      {"point_correspondences", "higher"}, {"mean_overlap_error", "lower"}, {"localisation_error_px", "lower"},
      {"point_localisation_error_px", "lower"}, {"n_a", "none"}, {"n_b", "none"}, {"n_a_common", "none"},
      {"n_b_common", "none"}, {"point_n_a", "none"}, {"point_n_b", "none"}};
  i.extra["headline_metrics"] = {"repeatability", "point_repeatability"};
  r.add<Task>(i, [](const ParamSet&) { return std::make_unique<Repeatability2D>(); });
}

}  // namespace fb

// The repeatability3d task: 3D keypoint repeatability as in F. Tombari, S.
// Salti, L. Di Stefano, "Performance evaluation of 3D keypoint detectors",
// IJCV 102, 2013 (and Salti et al.): model keypoints are moved by the ground-
// truth motion; one is visible when a scene point lies within 1 mesh
// resolution of it; absolute repeatability = visible model keypoints with a
// scene keypoint within epsilon (default 1.5 mesh resolutions), relative =
// absolute / visible. Epsilon is swept (curve "repeatability_vs_epsilon").
// Neighbour queries use kd-trees (nanoflann), never all pairs.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "harness/metrics/metric_decl.hpp"
#include "harness/tasks/pairs3d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/parallel.hpp"
#include "harness/core/util.hpp"

namespace fb {

namespace {

struct Repeatability3DOptions {
  double epsilon = 1.5;
};

// The default above; range (inclusive) and doc here, once.
const ParamBinding<Repeatability3DOptions>& repeatability3d_params() {
  using O = Repeatability3DOptions;
  static const auto b = ParamBinding<O>().number("epsilon", &O::epsilon, 0.1, 20.0,
                                                 "a model keypoint repeats within this distance (mesh resolutions)");
  return b;
}

std::vector<Eigen::Vector3f> at(const Cloud& c, const std::vector<int>& idx) {
  std::vector<Eigen::Vector3f> out;
  for (int i : idx) out.push_back(c.points[i]);
  return out;
}

class Plan final : public TaskPlan {
 public:
  std::string label;
  CloudSource src;
  std::vector<ComponentRef> detectors;
  double epsilon = 1.5;
  std::vector<double> sweep{0.5, 1.0, 1.5, 2.0, 3.0, 4.0};
  const Registry* reg = nullptr;

  size_t case_count() const override { return detectors.size() * src.dataset->count() * src.pairs_per_item(); }
  void check_data() const override { src.dataset->check(); }
  // The models and every scene (each a transformed copy of its model).
  Footprint footprint() const override {
    Footprint f = src.dataset->footprint();
    f.bytes *= 1.0 + static_cast<double>(src.pairs_per_item());
    f.cases = static_cast<double>(case_count());
    return f;
  }

  std::vector<json> run(const RunSettings& s, Progress& progress) override {
    const CloudSet set = build_cloud_pairs(src, s, progress);
    const size_t nm = set.models.size(), n_img = nm + set.pairs.size();
    std::vector<std::unique_ptr<Keypoint3D>> dets;
    for (const auto& d : detectors) dets.push_back(reg->create<Keypoint3D>(d));
    auto skeleton = [&](size_t k) {
      const size_t d = k / set.pairs.size(), pi = k % set.pairs.size();
      json rec = new_record("repeatability3d", CaseId{label, component_label(detectors[d]),
                                                      set.models[set.pairs[pi].item].item.id, set.pairs[pi].id});
      rec["components"] = {{"detector", detectors[d].to_json()}, {"normals", src.normals_ref.to_json()}};
      return rec;
    };
    // A selection (run --filter/--shard/--resume): detect only on the clouds its cases use.
    std::vector<char> want(detectors.size() * set.pairs.size(), 1), need;
    if (s.select) {
      need.assign(detectors.size() * n_img, 0);
      for (size_t k = 0; k < want.size(); ++k) {
        want[k] = s.runs(k, skeleton(k));
        const size_t d = k / set.pairs.size(), pi = k % set.pairs.size();
        if (want[k]) need[d * n_img + set.pairs[pi].item] = need[d * n_img + nm + pi] = 1;
      }
    }
    const std::vector<Detection3D> det = detect_all_3d(dets, set, s.repetitions, progress, s.select ? &need : nullptr);
    std::vector<json> records(detectors.size() * set.pairs.size());
    progress.add_total(static_cast<long>(records.size()));
    fb::parallel_for(size_t(0), records.size(), [&](size_t k) {
      if (!want[k]) return progress.tick();
      const size_t d = k / set.pairs.size(), pi = k % set.pairs.size();
      const CloudPair& p = set.pairs[pi];
      const ModelCloud& m = set.models[p.item];
      json rec = skeleton(k);
      describe_cloud_pair(rec, src, set, p);
      const Detection3D& da = det[d * n_img + p.item];
      const Detection3D& db = det[d * n_img + nm + pi];
      const std::string err = !m.error.empty()    ? m.error
                              : !p.error.empty()  ? p.error
                              : !da.error.empty() ? "detector on the model: " + da.error
                              : !db.error.empty() ? "detector on the scene: " + db.error
                                                  : "";
      if (!err.empty()) {
        fail_record(rec, err);
      } else {
        Meter sw;
        const auto r = repeatability3d(at(m.item.cloud, da.kps), p.scene.cloud.points, at(p.scene.cloud, db.kps),
                                       p.scene.T, m.item.mesh_resolution, epsilon, sweep);
        const Meter::Reading eval = sw.stop();
        set_metric(rec, "model_points", static_cast<double>(m.item.cloud.size()), "");
        set_metric(rec, "scene_points", static_cast<double>(p.scene.cloud.size()), "");
        set_metric(rec, "mesh_resolution", m.item.mesh_resolution, "");
        set_metric(rec, "scene_mesh_resolution", p.scene_mr, "");
        set_metric(rec, "model_keypoints", r.model_keypoints, "");
        set_metric(rec, "scene_keypoints", r.scene_keypoints, "");
        set_metric(rec, "visible", r.visible, "");
        set_metric(rec, "absolute_repeatability", r.absolute, "");
        set_metric(rec, "relative_repeatability", r.relative, "no model keypoint is visible in the scene");
        set_normal_metrics(rec, "scene_", p.normal_error, p.normal_error.compared > 0);
        rec["curves"] = {{"repeatability_vs_epsilon",
                          {{"x", r.eps},
                           {"y", r.relative_at},
                           {"x_label", "epsilon (mesh resolutions)"},
                           {"y_label", "relative repeatability"}}}};
        json timing = json::object();
        timing["detect_model"] = timing_json(da.wall, da.cpu, &da.child);
        timing["detect_scene"] = timing_json(db.wall, db.cpu, &db.child);
        timing["detect_scene"]["us_per_point"] = 1e3 * median(db.wall) / std::max<size_t>(1, p.scene.cloud.size());
        timing["detect_scene"]["input_size"] = p.scene.cloud.size();
        timing["detect_scene"]["input_unit"] = "points";
        timing["normals_scene"] = timing_json(p.normals_wall, p.normals_cpu, &p.normals_res);
        timing["normals_scene"]["us_per_point"] =
            1e3 * median(p.normals_wall) / std::max<size_t>(1, p.scene.cloud.size());
        timing["evaluate"] = timing_json(eval);
        rec["timing"] = timing;
      }
      s.record_done(k, rec);
      records[k] = std::move(rec);
      progress.tick();
    });
    keep_selected(s, records, progress);
    return records;
  }
};

class Repeatability3D final : public Task {
 public:
  std::unique_ptr<TaskPlan> plan(const json& spec, const std::string& path, const ParamSet& o,
                                 const Registry& reg) const override {
    check_task_keys(spec, path, "repeatability3d",
                    {"task", "label", "detectors", "dataset", "transforms", "normals", "options"});
    auto plan = std::make_unique<Plan>();
    plan->reg = &reg;
    plan->label = spec.value("label", std::string("repeatability3d"));
    plan->epsilon = repeatability3d_params().decode(o).epsilon;
    plan->detectors = parse_component_list(spec, "detectors", Kind<Keypoint3D>::name, path, reg, true);
    plan->src = parse_cloud_source(spec, path, reg, true);
    return plan;
  }
};

}  // namespace

void register_repeatability3d(Registry& r) {
  static const metrics::TaskMetrics decls({&metrics::repeatability3d_metrics(), &metrics::normals3d_metrics()});
  ComponentInfo i;
  i.name = "repeatability3d";
  i.doc = "3D keypoint repeatability under rigid motion, noise, resampling, outliers and partial views";
  i.origin = "native";
  i.params = repeatability3d_params().schema();
  i.extra["metrics"] = decls.directions();
  i.extra["summary"] = {{"metrics", json::array({json::array({"relative_repeatability", "rel.rep."}),
                                                 json::array({"absolute_repeatability", "abs.rep."}),
                                                 json::array({"scene_keypoints", "n_kps"})})},
                        {"timing", "detect_scene"}};
  i.extra["headline_metrics"] = {"relative_repeatability"};
  r.add<Task>(i, [](const ParamSet&) { return std::make_unique<Repeatability3D>(); });
}

}  // namespace fb

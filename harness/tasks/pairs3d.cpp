#include "harness/tasks/pairs3d.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include "datasets/fragments3dmatch.hpp"
#include "harness/core/parallel.hpp"
#include "harness/tasks/input_guard.hpp"
#include "harness/core/timed.hpp"
#include "harness/core/util.hpp"

namespace fb {

size_t CloudSource::pairs_per_item() const {
  size_t n = 0;
  for (const auto& t : transforms) n += t.levels.size();
  return n;
}

size_t CloudSource::pair_count() const {
  return item_pairs ? dataset->item_pair_count() : dataset->count() * pairs_per_item();
}

CloudSource parse_cloud_source(const json& spec, const std::string& path, const Registry& reg, bool need_transforms,
                               bool allow_item_pairs) {
  CloudSource src;
  if (!spec.contains("dataset")) throw InputError(path, "missing \"dataset\"");
  src.dataset_ref = reg.resolve(spec["dataset"], Kind<CloudDataset>::name, path + ".dataset");
  src.dataset = reg.create<CloudDataset>(src.dataset_ref);
  src.normals_ref = reg.resolve(spec.value("normals", json("normals.pcl")), Kind<Normals3D>::name, path + ".normals");
  src.normals = reg.create<Normals3D>(src.normals_ref);
  for (auto& t : parse_transform_list(spec, path, Kind<Transform3D>::name, reg)) {
    Transform3DSpec ts;
    ts.ref = std::move(t.ref);
    ts.level = t.level;
    ts.levels = std::move(t.levels);
    ts.impl = reg.create<Transform3D>(ts.ref);
    src.transforms.push_back(std::move(ts));
  }
  src.item_pairs = src.dataset->has_item_pairs();
  if (src.item_pairs) {
    if (!allow_item_pairs)
      throw InputError(path + ".dataset", "dataset " + src.dataset_ref.name +
                                              " defines its own pairs (gt.log); only matching3d reads them");
    if (!src.transforms.empty())
      throw InputError(path + ".transforms", "dataset " + src.dataset_ref.name +
                                                 " defines its pairs and their motions (gt.log): give no transforms");
    return src;
  }
  if (need_transforms && src.transforms.empty())
    throw InputError(path + ".transforms", "expected at least one transform (the identity is \"rigid\" at level 0)");
  return src;
}

void estimate_normals(const Normals3D& n, Cloud& c, double mr, int reps, std::vector<double>& wall,
                      std::vector<double>& cpu, ChildTiming& res) {
  const InputGuard guard("normal estimator", c);
  std::vector<Eigen::Vector3f> out = timed_repetitions(reps, wall, cpu, &res, [&] { return n.estimate(c, mr); });
  guard.check();
  c.normals = std::move(out);
}

CloudSet build_cloud_pairs(const CloudSource& src, const RunSettings& s, Progress& progress) {
  CloudSet set;
  const std::uint64_t data_seed = mix_seed(s.seed, "dataset3d:" + src.dataset_ref.key());
  std::vector<CloudItem> items = src.dataset->load(data_seed);
  set.models.resize(items.size());
  if (src.item_pairs) {
    set.item_pairs = src.dataset->item_pairs(data_seed);
    for (size_t k = 0; k < set.item_pairs.size(); ++k) {
      const CloudItemPair& q = set.item_pairs[k];
      CloudPair p;
      p.item = q.source;
      p.transform = -1;
      p.item_pair = static_cast<int>(k);
      p.id = items[static_cast<size_t>(q.target)].id;
      set.pairs.push_back(std::move(p));
    }
  }
  for (size_t i = 0; i < items.size(); ++i) {
    set.models[i].item = std::move(items[i]);
    for (size_t t = 0; t < src.transforms.size(); ++t)
      for (double l : src.transforms[t].levels) {
        CloudPair p;
        p.item = static_cast<int>(i);
        p.transform = static_cast<int>(t);
        p.level = l;
        p.id = src.transforms[t].ref.name + "@" + level_text(l);
        set.pairs.push_back(std::move(p));
      }
  }
  progress.add_total(static_cast<long>(set.models.size() + set.pairs.size()));
  // Stage 1: the scenes from the dataset's clouds (with their reference
  // normals carried through the transform), then normals on every cloud.
  fb::parallel_for(size_t(0), set.pairs.size(), [&](size_t k) {
    CloudPair& p = set.pairs[k];
    const CloudItem& it = set.models[p.item].item;
    try {
      if (p.item_pair >= 0) {  // the target fragment as it is, the dataset's motion
        const CloudItemPair& q = set.item_pairs[static_cast<size_t>(p.item_pair)];
        p.scene.cloud = set.models[static_cast<size_t>(q.target)].item.cloud;
        p.scene.T = q.T.cast<float>();
        p.scene_mr = set.models[static_cast<size_t>(q.target)].item.mesh_resolution;
        estimate_normals(*src.normals, p.scene.cloud, p.scene_mr, s.repetitions, p.normals_wall, p.normals_cpu,
                         p.normals_res);
        progress.tick();
        return;
      }
      const Transform3DSpec& t = src.transforms[p.transform];
      p.scene = guarded("transform " + t.ref.name, it.cloud, [&] {
        return t.impl->apply(it.cloud, p.level, it.mesh_resolution,
                             mix_seed(s.seed, "transform3d:" + it.id + "/" + t.ref.key() + "@" + level_text(p.level)));
      });
      p.scene_mr = mesh_resolution(p.scene.cloud);
      const std::vector<Eigen::Vector3f> ref = p.scene.cloud.normals;
      estimate_normals(*src.normals, p.scene.cloud, it.mesh_resolution, s.repetitions, p.normals_wall, p.normals_cpu,
                       p.normals_res);
      if (ref.size() == p.scene.cloud.size()) p.normal_error = normal_error(p.scene.cloud.normals, ref);
    } catch (const std::exception& e) {
      p.error = std::string("transform or normals failed: ") + e.what();
    }
    progress.tick();
  });
  fb::parallel_for(size_t(0), set.models.size(), [&](size_t k) {
    ModelCloud& m = set.models[k];
    try {
      if (m.item.cloud.has_normals()) m.reference = m.item.cloud.normals;
      estimate_normals(*src.normals, m.item.cloud, m.item.mesh_resolution, s.repetitions, m.normals_wall, m.normals_cpu,
                       m.normals_res);
      if (!m.reference.empty()) m.normal_error = normal_error(m.item.cloud.normals, m.reference);
    } catch (const std::exception& e) {
      m.error = std::string("normals failed: ") + e.what();
    }
    progress.tick();
  });
  return set;
}

const Cloud* CloudSet::cloud(size_t k) const {
  if (k < models.size()) return models[k].error.empty() ? &models[k].item.cloud : nullptr;
  const CloudPair& p = pairs[k - models.size()];
  return p.error.empty() ? &p.scene.cloud : nullptr;
}

InputSource CloudSet::source(size_t k) const {
  InputSource s;
  if (k < models.size()) {
    s.sequence = s.name = models[k].item.id;
    s.path = models[k].item.path;
    return s;
  }
  const CloudPair& p = pairs[k - models.size()];
  s.sequence = models[p.item].item.id;
  s.name = p.id;
  return s;
}

double CloudSet::mesh_resolution(size_t k) const {
  return models[k < models.size() ? k : pairs[k - models.size()].item].item.mesh_resolution;
}

std::vector<Detection3D> detect_all_3d(const std::vector<std::unique_ptr<Keypoint3D>>& detectors, const CloudSet& set,
                                       int reps, Progress& progress, const std::vector<char>* needed) {
  const size_t n = set.n_clouds();
  std::vector<Detection3D> out(detectors.size() * n);
  progress.add_total(static_cast<long>(out.size()));
  fb::parallel_for(size_t(0), out.size(), [&](size_t k) {
    const size_t d = k / n, im = k % n;
    if (needed && !(*needed)[k]) {
      out[k].error = "not run: no selected case uses this cloud";
    } else if (const Cloud* c = set.cloud(im)) {
      Detection3D& o = out[k];
      try {
        const InputGuard guard("3D detector", *c);
        o.kps = timed_repetitions(reps, o.wall, o.cpu, &o.child,
                                  [&] { return detectors[d]->detect(*c, set.mesh_resolution(im), set.source(im)); });
        guard.check();
      } catch (const std::exception& e) {
        o.error = e.what();
      }
    }
    progress.tick();
  });
  return out;
}

void describe_cloud_pair(json& rec, const CloudSource& src, const CloudSet& set, const CloudPair& p) {
  const CloudItem& it = set.models[p.item].item;
  rec["dataset"] = {{"name", src.dataset_ref.name}, {"params", src.dataset_ref.params.values()}, {"item", it.id}};
  if (p.item_pair >= 0) {
    const CloudItemPair& q = set.item_pairs[static_cast<size_t>(p.item_pair)];
    rec["transform"] = {{"name", "gt.log"}, {"params", json::object()}, {"level", 0}, {"unit", ""}, {"target", p.id}};
    rec["fragment_pair"] = {{"scene", q.scene},
                            {"i", q.target_index},
                            {"j", q.source_index},
                            {"n", q.fragments},
                            {"consecutive", q.source_index == q.target_index + 1},
                            {"gt_info", q.has_info},
                            {"unit", "m"}};
    const std::string origin =
        src.dataset_ref.name == "fragments-3dmatch" ? fragments_scene_origin(src.dataset_ref.params) : "";
    if (!origin.empty()) rec["fragment_pair"]["generated_from"] = origin;
    return;
  }
  const Transform3DSpec& t = src.transforms[p.transform];
  rec["transform"] = {{"name", t.ref.name},
                      {"params", t.ref.params.values()},
                      {"level", p.level},
                      {"unit", t.level.unit}};
}

void set_normal_metrics(json& rec, const std::string& prefix, const NormalError& e, bool has_reference) {
  const char* why = "the dataset has no reference normals";
  set_metric(rec, prefix + "normal_error_mean_deg", has_reference && e.compared ? e.mean_deg : std::nan(""), why);
  set_metric(rec, prefix + "normal_error_p95_deg", has_reference && e.compared ? e.p95_deg : std::nan(""), why);
}

}  // namespace fb

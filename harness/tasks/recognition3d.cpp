// The recognition3d task: object recognition by global descriptors, as the
// PCL features tutorial (seed 000) and Rusu et al. (VFH, IROS 2010) do it.
// Every object of the dataset is seen from `views` viewpoints around it
// (partial views: points facing the viewpoint and not hidden), expressed in
// the camera frame (viewpoint at the origin, looking along +z, as VFH's
// viewpoint component expects). Even-numbered views form the database,
// odd-numbered views the queries, so every query is a pose the database has
// not seen. A query is recognised by its nearest database descriptor (L2);
// top-1 and top-5 accuracy (the true object among the objects of the 5
// nearest views), and the confusion between objects.
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "harness/metrics/metric_decl.hpp"
#include "harness/tasks/pairs3d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/parallel.hpp"
#include "harness/tasks/input_guard.hpp"
#include "harness/core/timed.hpp"
#include "harness/core/util.hpp"

namespace fb {
namespace {

struct Recognition3DOptions {
  int views = 12;
  double elevation = 30.0;
};

// The defaults above; ranges (inclusive) and docs here, once.
const ParamBinding<Recognition3DOptions>& recognition3d_params() {
  using O = Recognition3DOptions;
  static const auto b = ParamBinding<O>()
                            .integer("views", &O::views, 4, 360,
                                     "viewpoints per object, evenly in azimuth (even: database, odd: queries)")
                            .number("elevation", &O::elevation, -80.0, 80.0, "viewpoint elevation (degrees)");
  return b;
}

struct View {
  int object = 0, index = 0;
  std::vector<float> desc;
  size_t points = 0;
  std::vector<double> wall, cpu, nwall, ncpu;
  ChildTiming res, nres;  // the calls' page faults and peak-memory growth
  std::string error;
};

class Plan final : public TaskPlan {
 public:
  std::string label;
  ComponentRef dataset_ref, normals_ref;
  std::shared_ptr<CloudDataset> dataset;
  std::shared_ptr<Normals3D> normals;
  std::vector<ComponentRef> descriptors;
  int views = 12;
  double elevation = 30;
  const Registry* reg = nullptr;

  size_t case_count() const override { return descriptors.size(); }
  void check_data() const override { dataset->check(); }
  Footprint footprint() const override {
    Footprint f = dataset->footprint();
    f.cases = static_cast<double>(case_count());
    return f;
  }

  std::vector<json> run(const RunSettings& s, Progress& progress) override {
    const std::vector<CloudItem> items = dataset->load(mix_seed(s.seed, "dataset3d:" + dataset_ref.key()));
    const auto partial =
        reg->create<Transform3D>(reg->resolve(json{{"name", "partial-view"}, {"params", {{"elevation", elevation}}}},
                                              Kind<Transform3D>::name, "$"));
    // Views in the camera frame, with normals, once for every descriptor.
    std::vector<Cloud> clouds(items.size() * views);
    std::vector<double> mrs(clouds.size());
    std::vector<View> base(clouds.size());
    progress.add_total(static_cast<long>(clouds.size() * (1 + descriptors.size())));
    fb::parallel_for(size_t(0), clouds.size(), [&](size_t k) {
      const size_t o = k / views;
      const int v = static_cast<int>(k % views);
      const CloudItem& it = items[o];
      View& vw = base[k];
      vw.object = static_cast<int>(o);
      vw.index = v;
      try {
        const double az = 360.0 * v / views;
        TransformedCloud tc = guarded("transform partial-view", it.cloud,
                                      [&] { return partial->apply(it.cloud, az, it.mesh_resolution, 0); });
        const Eigen::Vector3f vp = view_point(it.cloud, az, elevation, 3.0);
        Eigen::Vector3f centre = Eigen::Vector3f::Zero();
        for (const auto& p : it.cloud.points) centre += p;
        centre /= static_cast<float>(it.cloud.size());
        const Eigen::Vector3f z = (centre - vp).normalized();
        const Eigen::Vector3f x = z.unitOrthogonal(), y = z.cross(x);
        Eigen::Matrix3f Rc;
        Rc.row(0) = x;
        Rc.row(1) = y;
        Rc.row(2) = z;
        Cloud c;
        for (const auto& p : tc.cloud.points) c.points.push_back(Rc * (p - vp));
        mrs[k] = it.mesh_resolution;
        estimate_normals(*normals, c, it.mesh_resolution, s.repetitions, vw.nwall, vw.ncpu, vw.nres);
        // Orient normals towards the camera (VFH's convention): the camera is the origin.
        for (size_t i = 0; i < c.size(); ++i)
          if (c.normals[i].allFinite() && c.normals[i].dot(-c.points[i]) < 0) c.normals[i] = -c.normals[i];
        vw.points = c.size();
        clouds[k] = std::move(c);
      } catch (const std::exception& e) {
        vw.error = e.what();
      }
      progress.tick();
    });
    std::vector<json> records;
    for (const auto& dref : descriptors) {
      const auto g = reg->create<Global3D>(dref);
      std::vector<View> vs = base;
      fb::parallel_for(size_t(0), vs.size(), [&](size_t k) {
        if (vs[k].error.empty()) {
          try {
            const InputGuard guard("global descriptor " + dref.name, clouds[k]);
            vs[k].desc = timed_repetitions(s.repetitions, vs[k].wall, vs[k].cpu, &vs[k].res,
                                           [&] { return g->compute(clouds[k], mrs[k]); });
            guard.check();
          } catch (const std::exception& e) {
            vs[k].error = e.what();
          }
        }
        progress.tick();
      });
      records.push_back(score(dref, items, vs));
    }
    // Runs whole; a selection keeps only its records (README: Partial runs).
    keep_selected(s, records, progress);
    return records;
  }

  json score(const ComponentRef& dref, const std::vector<CloudItem>& items, const std::vector<View>& vs) const {
    json rec = new_record("recognition3d", CaseId{label, component_label(dref), dataset_ref.name, ""});
    rec["components"] = {{"descriptor", dref.to_json()}, {"normals", normals_ref.to_json()}};
    rec["dataset"] = {{"name", dataset_ref.name}, {"params", dataset_ref.params.values()}, {"item", "all"}};
    rec["transform"] = {{"name", "views"},
                        {"params", {{"views", views}, {"elevation", elevation}}},
                        {"level", nullptr}};
    std::vector<const View*> db, q;
    int failed = 0;
    for (const auto& v : vs) {
      if (!v.error.empty() || v.desc.empty()) {
        ++failed;
        continue;
      }
      (v.index % 2 == 0 ? db : q).push_back(&v);
    }
    if (db.empty() || q.empty()) {
      fail_record(rec,
                  "no database or query view could be described" + (vs.empty() ? std::string() : ": " + vs[0].error));
      return rec;
    }
    const size_t n_obj = items.size();
    std::vector<std::vector<double>> confusion(n_obj, std::vector<double>(n_obj, 0));
    int top1 = 0, top5 = 0;
    for (const View* qv : q) {
      std::vector<std::pair<double, int>> d;  // (distance, database index)
      for (size_t j = 0; j < db.size(); ++j) {
        double s = 0;
        for (size_t k = 0; k < qv->desc.size(); ++k) {
          const double t = qv->desc[k] - db[j]->desc[k];
          s += t * t;
        }
        d.emplace_back(s, static_cast<int>(j));
      }
      std::sort(d.begin(), d.end());
      const int best = db[d[0].second]->object;
      confusion[qv->object][best] += 1;
      top1 += best == qv->object;
      bool in5 = false;
      for (size_t k = 0; k < d.size() && k < 5; ++k) in5 = in5 || db[d[k].second]->object == qv->object;
      top5 += in5;
    }
    set_metric(rec, "objects", static_cast<double>(n_obj), "");
    set_metric(rec, "database_views", static_cast<double>(db.size()), "");
    set_metric(rec, "query_views", static_cast<double>(q.size()), "");
    set_metric(rec, "failed_views", failed, "");
    set_metric(rec, "top1_accuracy", static_cast<double>(top1) / q.size(), "");
    set_metric(rec, "top5_accuracy", static_cast<double>(top5) / q.size(), "");
    json classes = json::array();
    for (const auto& it : items) classes.push_back(it.id);
    rec["confusion"] = {{"classes", classes}, {"matrix", confusion}};
    // Samples: one per view, the medians of its calls.
    Samples described, normals;
    double pts = 0;
    auto median_of = [](const std::vector<double>& w, const std::vector<double>& c, const ChildTiming& r) {
      return Meter::Reading{median(w), median(c), median(r.minor_faults), median(r.rss_growth_kb)};
    };
    for (const auto& v : vs) {
      if (!v.wall.empty()) described.add(median_of(v.wall, v.cpu, v.res));
      if (!v.nwall.empty()) normals.add(median_of(v.nwall, v.ncpu, v.nres));
      pts += v.points;
    }
    json timing = json::object();
    timing["describe_view"] = timing_json(described);
    if (pts > 0 && !described.wall.empty())
      timing["describe_view"]["us_per_point"] = 1e3 * median(described.wall) / (pts / vs.size());
    timing["normals_view"] = timing_json(normals);
    rec["timing"] = timing;
    return rec;
  }
};

class Recognition3D final : public Task {
 public:
  std::unique_ptr<TaskPlan> plan(const json& spec, const std::string& path, const ParamSet& o,
                                 const Registry& reg) const override {
    check_task_keys(spec, path, "recognition3d", {"task", "label", "descriptors", "dataset", "normals", "options"});
    auto plan = std::make_unique<Plan>();
    plan->reg = &reg;
    plan->label = spec.value("label", std::string("recognition3d"));
    const Recognition3DOptions opt = recognition3d_params().decode(o);
    plan->views = opt.views;
    plan->elevation = opt.elevation;
    plan->descriptors = parse_component_list(spec, "descriptors", Kind<Global3D>::name, path, reg, true);
    if (!spec.contains("dataset")) throw InputError(path, "missing \"dataset\"");
    plan->dataset_ref = reg.resolve(spec["dataset"], Kind<CloudDataset>::name, path + ".dataset");
    plan->dataset = reg.create<CloudDataset>(plan->dataset_ref);
    plan->normals_ref =
        reg.resolve(spec.value("normals", json("normals.pcl")), Kind<Normals3D>::name, path + ".normals");
    plan->normals = reg.create<Normals3D>(plan->normals_ref);
    if (plan->dataset->count() < 2) throw InputError(path + ".dataset", "recognition needs at least two objects");
    return plan;
  }
};

}  // namespace

void register_recognition3d(Registry& r) {
  static const metrics::TaskMetrics decls({&metrics::recognition3d_metrics()});
  ComponentInfo i;
  i.name = "recognition3d";
  i.doc = "object recognition from partial views by nearest global descriptor: top-1 / top-5 accuracy, confusion";
  i.origin = "native";
  i.params = recognition3d_params().schema();
  i.extra["metrics"] = decls.directions();
  i.extra["summary"] = {{"metrics", json::array({json::array({"top1_accuracy", "top-1"}),
                                                 json::array({"top5_accuracy", "top-5"})})},
                        {"timing", "describe_view"}};
  i.extra["headline_metrics"] = {"top1_accuracy"};
  r.add<Task>(i, [](const ParamSet&) { return std::make_unique<Recognition3D>(); });
}

}  // namespace fb

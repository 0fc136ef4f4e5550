// The classification3d task: label every polygon of simulated range scans as
// ground, tree, building, step, car or person, after the MMM seed (Agrawal,
// Nakazawa, Takemura, ICRA 2009, seed 004). Training scenes and test scenes
// come from a scanset3d dataset (split by scene seed). Every polygon is
// described by a Descriptor3D (default: lsh, 0.8 m cube as the paper) over
// the surface of polygon centroids with their sensor-facing normals. The
// polygon classifier is trained once; one record for the classifier alone
// (labels: argmax of P^s) and one per label smoother (e.g. + MRF). Peers
// ("peers": scene classifiers with features of their own, e.g.
// cgal.random-forest) are trained and tested on the same scenes, one record
// each (variant: the peer's label); a peer that throws fails its own record.
//
// Metrics (DESIGN.md, Semantic3D's definitions): the confusion matrix c
// indexed [truth][predicted] over all test polygons; per class
// precision = c_ii / col_i, recall = c_ii / row_i, IoU = c_ii / (row_i +
// col_i - c_ii) (null where the denominator is 0); overall accuracy =
// trace / total; mean IoU over the classes present in the truth or the
// predictions.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <optional>

#include "harness/metrics/classification.hpp"
#include "harness/metrics/metric_decl.hpp"
#include "classifiers/scan_classifier.hpp"
#include "classifiers/scene_classifier.hpp"
#include "descriptors/descriptor3d.hpp"
#include "harness/tasks/pairs2d.hpp"
#include "harness/tasks/task.hpp"
#include "harness/core/util.hpp"

namespace fb {

namespace {

// A stage's figures: wall, and the CPU time and page faults of every thread
// that worked for it (Meter: harness/core/timed.hpp; the stages run parallel
// loops, and other tasks may run beside this one).
using Ms = Meter::Reading;
json timing_of(const Ms& m) { return timing_json(m); }

class Plan final : public TaskPlan {
 public:
  std::string label;
  ComponentRef dataset_ref, descriptor_ref, classifier_ref;
  std::vector<ComponentRef> smoothers;
  std::vector<ComponentRef> peers;  // scene classifiers run side by side
  std::optional<ComponentRef> objects_ref;
  std::shared_ptr<ScanDataset> dataset;
  struct Variant {
    std::string name;
    int smoother = -1;  // index into smoothers, -1: argmax of P^s
    bool objects = false;
  };
  std::vector<Variant> variants() const {
    const std::string base = component_label(descriptor_ref) + "+" + component_label(classifier_ref);
    std::vector<Variant> v{{base, -1, false}};
    for (size_t k = 0; k < smoothers.size(); ++k)
      v.push_back({base + "+" + component_label(smoothers[k]), int(k), false});
    if (objects_ref)
      for (size_t k = 0; k < smoothers.size(); ++k)
        v.push_back({base + "+" + component_label(*objects_ref) + "+" + component_label(smoothers[k]), int(k), true});
    return v;
  }
  const Registry* reg = nullptr;

  size_t case_count() const override { return variants().size() + peers.size(); }
  void check_data() const override { dataset->check(); }
  Footprint footprint() const override {
    Footprint f = dataset->footprint();
    f.cases = static_cast<double>(case_count());
    return f;
  }

  static ScanFeatures describe(const Descriptor3D& d, const ScanPolygons& p, Ms* ms) {
    Meter clk;
    ScanFeatures f = describe_polygons(d, p);
    *ms += clk.stop();
    return f;
  }

  json record_for(const std::string& variant, json components) const {
    json rec = new_record("classification3d", CaseId{label, variant, dataset_ref.name, ""});
    rec["components"] = std::move(components);
    rec["dataset"] = {{"name", dataset_ref.name}, {"params", dataset_ref.params.values()}, {"item", "test"}};
    rec["transform"] = {{"name", "none"}, {"params", json::object()}, {"level", nullptr}};
    rec["variant"] = variant;
    return rec;
  }
  json base_record(const Variant& v) const {
    json rec = record_for(v.name, {{"descriptor", descriptor_ref.to_json()}, {"classifier", classifier_ref.to_json()}});
    if (v.smoother >= 0) rec["components"]["smoother"] = smoothers[v.smoother].to_json();
    if (v.objects) rec["components"]["objects"] = objects_ref->to_json();
    return rec;
  }
  json peer_record(size_t k) const {
    return record_for(component_label(peers[k]), {{"classifier", peers[k].to_json()}});
  }

  // Confusion, per-class and overall metrics of labels[k] (one per item of
  // split.test[k]; items whose truth is -1, unlabelled, are not scored), the
  // scene/item counts, and the files the dataset read (path, bytes, SHA-256).
  static void score(json& rec, const ScanSplit& split, const std::vector<std::vector<int>>& labels) {
    const size_t nc = split.classes.size();
    std::vector<std::vector<double>> conf(nc, std::vector<double>(nc, 0));
    double train_polys = 0, test_polys = 0, unlabelled = 0;
    for (const auto& sc : split.train) train_polys += static_cast<double>(sc.polygons.size());
    for (size_t k = 0; k < split.test.size(); ++k) {
      test_polys += static_cast<double>(split.test[k].polygons.size());
      for (size_t i = 0; i < labels[k].size(); ++i) {
        const int t = split.test[k].polygons.label[i];
        if (t < 0) {
          unlabelled += 1;
          continue;
        }
        conf[static_cast<size_t>(t)][static_cast<size_t>(labels[k][i])] += 1;
      }
    }
    classification_metrics(rec, conf, split.classes);
    set_metric(rec, "train_scenes", static_cast<double>(split.train.size()), "");
    set_metric(rec, "test_scenes", static_cast<double>(split.test.size()), "");
    set_metric(rec, "train_polygons", train_polys, "");
    set_metric(rec, "test_polygons", test_polys, "");
    set_metric(rec, "unlabelled_test_items", unlabelled, "");
    rec["dataset"]["unit"] = split.unit;
    if (!split.files.empty()) {
      json files = json::array();
      for (const auto& f : split.files) files.push_back({{"path", f.path}, {"bytes", f.bytes}, {"sha256", f.sha256}});
      rec["dataset"]["files"] = files;
    }
  }

  // Peer k trained on the training scenes and run on every test scene.
  json run_peer(size_t k, const ScanSplit& split, const Ms& data_ms, std::uint64_t seed) const {
    json rec = peer_record(k);
    try {
      const auto peer = reg->create<SceneClassifier>(peers[k]);
      std::vector<const ScanPolygons*> train;
      for (const auto& sc : split.train) train.push_back(&sc.polygons);
      Meter clk_train;
      const int nc = static_cast<int>(split.classes.size());
      const auto model = peer->train(train, nc, mix_seed(seed, "classifier3d:" + peers[k].key()));
      const Ms train_ms = clk_train.stop();
      std::vector<std::vector<int>> labels;
      Meter clk_pred;
      for (const auto& sc : split.test) {
        labels.push_back(model->predict(sc.polygons));
        if (labels.back().size() != sc.polygons.size())
          throw std::logic_error(peers[k].name + ": " + std::to_string(labels.back().size()) + " labels for " +
                                 std::to_string(sc.polygons.size()) + " polygons");
        for (int l : labels.back())
          if (l < 0 || l >= nc)
            throw std::logic_error(peers[k].name + ": label " + std::to_string(l) + " out of range");
      }
      const Ms predict_ms = clk_pred.stop();
      score(rec, split, labels);
      set_metric(rec, "features", static_cast<double>(model->features()), "");
      rec["timing"] = {{"scenes", timing_of(data_ms)},
                       {"train", timing_of(train_ms)},
                       {"predict", timing_of(predict_ms)},
                       {"inference", timing_of(predict_ms)}};
    } catch (const std::exception& e) {
      fail_record(rec, e.what());
    }
    return rec;
  }

  std::vector<json> run(const RunSettings& s, Progress& progress) override {
    const std::vector<Variant> vars = variants();
    progress.add_total(static_cast<long>(3 + vars.size() + peers.size()));
    std::vector<json> out, peer_out;
    // A selection (run --filter / --shard / --resume): the variants share the
    // descriptor, the classifier and (with objects) the object stage, run
    // only when a selected variant uses them; a peer runs only when selected;
    // nothing at all (not even the scenes) when no case is selected.
    const size_t V = vars.size();
    std::vector<char> sel(V + peers.size(), 1);
    if (s.select)
      for (size_t k = 0; k < sel.size(); ++k) sel[k] = s.runs(k, k < V ? base_record(vars[k]) : peer_record(k - V));
    const bool any_variant = std::find(sel.begin(), sel.begin() + V, 1) != sel.begin() + V;
    bool objects_needed = false;
    for (size_t k = 0; k < V; ++k) objects_needed = objects_needed || (sel[k] && vars[k].objects);
    if (std::find(sel.begin(), sel.end(), 1) == sel.end()) {
      out.assign(sel.size(), json());
      keep_selected(s, out, progress);
      return out;
    }
    try {
      Meter clk_data;
      const ScanSplit split = dataset->load(mix_seed(s.seed, "scanset3d:" + dataset_ref.key()));
      const Ms data_ms = clk_data.stop();
      progress.tick();
      // Peers first, on their own: a failure of the MMM pipeline below does not fail them.
      for (size_t k = 0; k < peers.size(); ++k) {
        peer_out.push_back(sel[V + k] ? run_peer(k, split, data_ms, s.seed) : json());
        progress.tick();
      }
      if (!any_variant) out.assign(V, json());  // no variant selected: their shared stages do not run
      else {
        const auto desc = reg->create<Descriptor3D>(descriptor_ref);
        Ms describe_train_ms, describe_test_ms;
        std::vector<ScanFeatures> train, test;
        for (const auto& sc : split.train) train.push_back(describe(*desc, sc.polygons, &describe_train_ms));
        for (const auto& sc : split.test) test.push_back(describe(*desc, sc.polygons, &describe_test_ms));
        progress.tick();
        const auto clf = reg->create<PolygonClassifier>(classifier_ref);
        Meter clk_train;
        const int nc = static_cast<int>(split.classes.size());
        const auto model = clf->train(train, nc, mix_seed(s.seed, "classifier3d:" + classifier_ref.key()));
        const Ms train_ms = clk_train.stop();
        std::vector<cv::Mat> P;
        Meter clk_pred;
        for (const auto& f : test) P.push_back(model->predict(f));
        const Ms predict_ms = clk_pred.stop();
        // Object features (MMM's macro stage), when the task names them.
        std::unique_ptr<ObjectModel> objects;
        std::vector<cv::Mat> PO;
        Ms objects_train, objects_predict;
        size_t segments = 0;
        if (objects_ref && objects_needed) {
          Meter ct;
          objects = reg->create<ObjectClassifier>(*objects_ref)->train(train, nc);
          objects_train = ct.stop();
          Meter cp;
          for (size_t t = 0; t < test.size(); ++t) PO.push_back(objects->predict(test[t], P[t]));
          objects_predict = cp.stop();
          for (size_t t = 0; t < test.size(); ++t) segments += objects->segments(test[t], P[t]);
        }
        progress.tick();
        // Returns the inference figures it wrote.
        auto finish = [&](json& rec, const std::vector<std::vector<int>>& labels, Ms extra_ms, const char* extra_key) {
          score(rec, split, labels);
          set_metric(rec, "codebook_entries", static_cast<double>(model->entries()), "");
          json t = json::object();
          t["scenes"] = timing_of(data_ms);
          t["describe_train"] = timing_of(describe_train_ms);
          t["describe_test"] = timing_of(describe_test_ms);
          t["train"] = timing_of(train_ms);
          t["predict"] = timing_of(predict_ms);
          Ms inference = describe_test_ms;
          inference += predict_ms;
          if (extra_key) {
            t[extra_key] = timing_of(extra_ms);
            inference += extra_ms;
          }
          t["inference"] = timing_of(inference);
          rec["timing"] = t;
          return inference;
        };
        for (size_t i = 0; i < V; ++i) {
          const Variant& v = vars[i];
          if (!sel[i]) {
            out.push_back(json());
            progress.tick();
            continue;
          }
          json rec = base_record(v);
          if (v.smoother < 0) {
            std::vector<std::vector<int>> labels;
            for (const auto& p : P) labels.push_back(argmax_rows(p));
            finish(rec, labels, Ms{}, nullptr);
            out.push_back(rec);
            progress.tick();
            continue;
          }
          try {
            const auto sm = reg->create<LabelSmoother>(smoothers[v.smoother]);
            std::vector<std::vector<int>> labels;
            double e0 = 0, e1 = 0;
            size_t unconverged = 0, max_cycles = 0;
            json energies = json::array();
            Meter clk;
            for (size_t t = 0; t < test.size(); ++t) {
              SmoothResult r = sm->smooth(*test[t].polygons, P[t], v.objects ? &PO[t] : nullptr);
              e0 += r.energy_initial;
              e1 += r.energy_final;
              unconverged += r.converged ? 0 : 1;
              if (!r.cycle_energies.empty()) max_cycles = std::max(max_cycles, r.cycle_energies.size() - 1);
              energies.push_back(
                  {{"scene", split.test[t].id}, {"cycles", r.cycle_energies}, {"converged", r.converged}});
              labels.push_back(std::move(r.labels));
            }
            Ms inference = finish(rec, labels, clk.stop(), "smooth");
            set_metric(rec, "energy_initial", e0, "");
            set_metric(rec, "energy_final", e1, "");
            set_metric(rec, "expansion_cycles", static_cast<double>(max_cycles), "");
            set_metric(rec, "unconverged_scenes", static_cast<double>(unconverged), "");
            rec["energies"] = energies;
            if (v.objects) {
              rec["timing"]["objects_train"] = timing_of(objects_train);
              rec["timing"]["objects_predict"] = timing_of(objects_predict);
              inference += objects_predict;
              rec["timing"]["inference"] = timing_of(inference);
              set_metric(rec, "object_entries", static_cast<double>(objects->entries()), "");
              set_metric(rec, "test_segments", static_cast<double>(segments), "");
            }
          } catch (const std::exception& e) {
            fail_record(rec, e.what());
          }
          out.push_back(rec);
          progress.tick();
        }
      }
    } catch (const std::exception& e) {
      out.clear();
      for (const Variant& v : vars) {
        json rec = base_record(v);
        fail_record(rec, e.what());
        out.push_back(rec);
      }
      for (size_t k = peer_out.size(); k < peers.size(); ++k) {
        json rec = peer_record(k);
        fail_record(rec, e.what());
        peer_out.push_back(rec);
      }
    }
    out.insert(out.end(), peer_out.begin(), peer_out.end());
    // A selection keeps only its records (README: Partial runs).
    keep_selected(s, out, progress);
    return out;
  }
};

class Classification3D final : public Task {
 public:
  std::unique_ptr<TaskPlan> plan(const json& spec, const std::string& path, const ParamSet&,
                                 const Registry& reg) const override {
    check_task_keys(spec, path, "classification3d",
                    {"task", "label", "dataset", "descriptor", "classifier", "smoothers", "objects", "peers",
                     "options"});
    auto plan = std::make_unique<Plan>();
    plan->reg = &reg;
    plan->label = spec.value("label", std::string("classification3d"));
    if (!spec.contains("dataset")) throw InputError(path, "missing \"dataset\"");
    plan->dataset_ref = reg.resolve(spec["dataset"], Kind<ScanDataset>::name, path + ".dataset");
    plan->dataset = reg.create<ScanDataset>(plan->dataset_ref);
    plan->descriptor_ref =
        reg.resolve(spec.value("descriptor",
                               json{{"name", "lsh"}, {"params", {{"side", 0.8}, {"side_unit", "absolute"}}}}),
                    Kind<Descriptor3D>::name, path + ".descriptor");
    plan->classifier_ref =
        reg.resolve_as<PolygonClassifier>(spec.value("classifier", json("knn-codebook")), path + ".classifier");
    if (spec.contains("smoothers")) {
      plan->smoothers = parse_component_list(spec, "smoothers", Kind<LabelSmoother>::name, path, reg, false);
      for (size_t k = 0; k < plan->smoothers.size(); ++k)
        reg.require<LabelSmoother>(plan->smoothers[k].name, path + ".smoothers[" + std::to_string(k) + "]");
    }
    if (spec.contains("peers")) {
      plan->peers = parse_component_list(spec, "peers", Kind<SceneClassifier>::name, path, reg, false);
      for (size_t k = 0; k < plan->peers.size(); ++k)
        reg.require<SceneClassifier>(plan->peers[k].name, path + ".peers[" + std::to_string(k) + "]");
    }
    if (spec.contains("objects")) {
      plan->objects_ref = reg.resolve_as<ObjectClassifier>(spec["objects"], path + ".objects");
      if (plan->smoothers.empty())
        throw InputError(path + ".objects", "object features need a smoother (\"smoothers\")");
    }
    return plan;
  }
};

}  // namespace

json classification_metrics(json& rec, const std::vector<std::vector<double>>& c,
                            const std::vector<std::string>& classes) {
  expects(classes.size() == c.size(), "classification_metrics: one class name per confusion row");
  const metrics::ClassScores s = metrics::classification_scores(c);
  for (size_t i = 0; i < c.size(); ++i) {
    const std::string& name = classes[i];
    set_metric(rec, "precision." + name, s.precision[i], "no item predicted as " + name);
    set_metric(rec, "recall." + name, s.recall[i], "no test item of class " + name);
    set_metric(rec, "recall_ci95_low." + name, s.recall_low[i], "no test item of class " + name);
    set_metric(rec, "recall_ci95_high." + name, s.recall_high[i], "no test item of class " + name);
    set_metric(rec, "iou." + name, s.iou[i], "class " + name + " neither present nor predicted");
    set_metric(rec, "f1." + name, s.f1[i], "no test item of class " + name);
    set_metric(rec, "polygons." + name, s.support[i], "");
  }
  set_metric(rec, "overall_accuracy", s.overall_accuracy, "no test item");
  set_metric(rec, "overall_accuracy_ci95_low", s.overall_accuracy_low, "no test item");
  set_metric(rec, "overall_accuracy_ci95_high", s.overall_accuracy_high, "no test item");
  set_metric(rec, "mean_iou", s.mean_iou, "no test item");
  set_metric(rec, "mean_f1", s.mean_f1, "no test item");
  rec["confusion"] = {{"classes", classes}, {"matrix", c}};
  return rec;
}
json classification_metrics(json& rec, const std::vector<std::vector<double>>& c) {
  return classification_metrics(rec, c, scan_class_names());
}

void register_classification3d(Registry& r) {
  static const metrics::TaskMetrics decls({&metrics::classification_metrics()});
  ComponentInfo i;
  i.name = "classification3d";
  i.doc = "range-scan polygon classification (MMM seed): confusion, per-class precision/recall/IoU, overall accuracy, "
          "mean IoU; classifier alone vs with each label smoother, and peer scene classifiers on the same scenes";
  i.origin = "native";
  i.extra["metrics"] = decls.directions();
  i.extra["summary"] = {{"metrics",
                         json::array({json::array({"overall_accuracy", "OA"}), json::array({"mean_iou", "mIoU"}),
                                      json::array({"recall.car", "car rec."})})},
                        {"timing", "inference"}};
  i.extra["headline_metrics"] = {"overall_accuracy", "mean_iou"};
  r.add<Task>(i, [](const ParamSet&) { return std::make_unique<Classification3D>(); });
}

}  // namespace fb

#include "harness/tasks/export_inputs.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <map>

#include "datasets/cloud3d.hpp"
#include "harness/core/build_info.hpp"
#include "harness/core/parallel.hpp"
#include "descriptors/descriptor2d.hpp"
#include "harness/core/sha256.hpp"
#include "harness/tasks/pairs2d.hpp"
#include "harness/tasks/pairs3d.hpp"

namespace fb {
namespace {

// The tasks whose inputs are exported, and how each names its cases'
// components (as the task's own CaseId does: harness/tasks/<task>.cpp).
enum class Shape { Detectors, Pairs };
struct Exportable {
  const char* task;
  bool three_d;
  Shape components;
};
const Exportable kExportable[] = {{"repeatability2d", false, Shape::Detectors},
                                  {"matching2d", false, Shape::Pairs},
                                  {"repeatability3d", true, Shape::Detectors},
                                  {"matching3d", true, Shape::Pairs}};

std::vector<std::string> component_labels(const json& block, const std::string& path, const Exportable& e,
                                          const Registry& reg) {
  const std::string det = e.three_d ? Kind<Keypoint3D>::name : Kind<Detector2D>::name;
  const std::string desc = e.three_d ? Kind<Descriptor3D>::name : Kind<Descriptor2D>::name;
  std::vector<std::string> out;
  if (e.components == Shape::Detectors) {
    for (const auto& d : parse_component_list(block, "detectors", det, path, reg, true))
      out.push_back(component_label(d));
  } else {
    const DetectorDescriptorPairs p = parse_detector_descriptor_pairs(block, path, det, desc, reg);
    for (const auto& pr : p.pairs)
      out.push_back(component_label(p.detectors[pr.detector]) + "+" + component_label(pr.descriptor));
  }
  return out;
}

void check_file_name(const std::string& part, const InputSource& s) {
  if (part.empty() || part == "." || part == ".." || part.find('/') != std::string::npos ||
      part.find('\0') != std::string::npos)
    throw InputError(s.describe(), "'" + part + "' cannot name a file or directory of the export");
}

std::string rel_path(const InputSource& s, const std::string& file) {
  check_file_name(s.sequence, s);
  check_file_name(file, s);
  return s.sequence + "/" + file;
}

std::string matrix_text(const double* m, int rows, int cols) {
  std::string out;
  char buf[40];
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      std::snprintf(buf, sizeof buf, "%.17g", m[r * cols + c]);
      out += (c ? " " : "") + std::string(buf);
    }
    out += "\n";
  }
  return out;
}

// Every file, merged across tasks: the same name with the same content is
// one file (its case ids joined), with other content an error.
class Collector {
 public:
  // `entry`: the manifest entry (without file/sha256/bytes); `origin` names the task and input for a conflict.
  void add(const std::string& group, const std::string& rel, std::string bytes, json entry,
           const std::vector<std::string>& cases, const std::string& origin) {
    const std::string sha = sha256_hex(bytes);
    auto it = index_.find(rel);
    if (it != index_.end()) {
      Slot& s = slots_[it->second];
      if (s.sha != sha)
        throw InputError(rel, "two different inputs would be written under this name: " + s.origin + " and " + origin +
                                  " (export these tasks separately, or give their datasets distinct items)");
      for (const auto& c : cases) s.entry["cases"].push_back(c);
      return;
    }
    entry["file"] = rel;
    entry["bytes"] = bytes.size();
    entry["sha256"] = sha;
    entry["cases"] = cases;
    index_[rel] = slots_.size();
    slots_.push_back({group, rel, std::move(bytes), sha, std::move(entry), origin});
  }
  struct Slot {
    std::string group, rel, bytes, sha;
    json entry;
    std::string origin;
  };
  std::vector<Slot>& slots() { return slots_; }

 private:
  std::map<std::string, size_t> index_;
  std::vector<Slot> slots_;
};

void export_2d(const json& block, const std::string& path, const std::string& label, const Exportable& e,
               const Registry& reg, const RunSettings& s, Progress& progress, Collector& out,
               std::vector<std::string>& failed) {
  const std::vector<std::string> comps = component_labels(block, path, e, reg);
  const PairSource src = parse_pair_source(block, path, reg);
  const PairSet set = build_pairs(src, s, progress);
  const size_t n_items = set.items.size();
  std::vector<std::string> png(set.n_images());
  fb::parallel_for(size_t(0), set.n_images(), [&](size_t k) {
    if (!set.image_ok(k)) return;
    std::vector<uchar> buf;
    if (!cv::imencode(".png", set.image(k), buf)) throw std::runtime_error("cannot encode a PNG");
    png[k].assign(buf.begin(), buf.end());
  });
  auto case_ids = [&](size_t pair) {
    std::vector<std::string> ids;
    const ImagePair& p = set.pairs[pair];
    for (const auto& c : comps) ids.push_back(CaseId{label, c, set.items[p.item].id, p.id}.str());
    return ids;
  };
  for (size_t k = 0; k < set.n_images(); ++k) {
    const InputSource is = set.source(k);
    const std::string rel = rel_path(is, is.name + ".png");
    const std::string origin = "task '" + label + "' (" + is.describe() + ")";
    if (!set.image_ok(k)) {
      failed.push_back(label + ": " + rel + ": " + set.pairs[k - n_items].error);
      continue;
    }
    std::vector<std::string> cases;
    if (k < n_items) {
      for (size_t p = 0; p < set.pairs.size(); ++p)
        if (set.pairs[p].item == static_cast<int>(k))
          for (auto& c : case_ids(p)) cases.push_back(std::move(c));
    } else {
      cases = case_ids(k - n_items);
    }
    json entry = {{"sequence", is.sequence},
                  {"name", is.name},
                  {"source", is.path.empty() ? json(nullptr) : json(is.path)},
                  {"width", set.image(k).cols},
                  {"height", set.image(k).rows}};
    out.add("images", rel, std::move(png[k]), std::move(entry), cases, origin);
    if (k >= n_items) {
      const ImagePair& p = set.pairs[k - n_items];
      const InputSource item = set.source(static_cast<size_t>(p.item));
      const std::string hrel = rel_path(is, "H_" + item.name + "_to_" + is.name + ".txt");
      json h = {{"from", rel_path(item, item.name + ".png")},
                {"to", rel},
                {"convention", "x_to ~ H x_from, pixel centres at integers"}};
      out.add("homographies", hrel, matrix_text(p.H.val, 3, 3), std::move(h), cases, origin);
    }
  }
}

void export_3d(const json& block, const std::string& path, const std::string& label, const Exportable& e,
               const Registry& reg, const RunSettings& s, Progress& progress, Collector& out,
               std::vector<std::string>& failed) {
  const std::vector<std::string> comps = component_labels(block, path, e, reg);
  const CloudSource src = parse_cloud_source(block, path, reg, true);
  const CloudSet set = build_cloud_pairs(src, s, progress);
  const size_t n_models = set.models.size();
  auto case_ids = [&](size_t pair) {
    std::vector<std::string> ids;
    const CloudPair& p = set.pairs[pair];
    for (const auto& c : comps) ids.push_back(CaseId{label, c, set.models[p.item].item.id, p.id}.str());
    return ids;
  };
  for (size_t k = 0; k < set.n_clouds(); ++k) {
    const InputSource is = set.source(k);
    const std::string rel = rel_path(is, is.name + ".ply");
    const std::string origin = "task '" + label + "' (" + is.describe() + ")";
    const Cloud* c = set.cloud(k);
    if (!c) {
      failed.push_back(label + ": " + rel + ": " +
                       (k < n_models ? set.models[k].error : set.pairs[k - n_models].error));
      continue;
    }
    std::vector<std::string> cases;
    if (k < n_models) {
      for (size_t p = 0; p < set.pairs.size(); ++p)
        if (set.pairs[p].item == static_cast<int>(k))
          for (auto& id : case_ids(p)) cases.push_back(std::move(id));
    } else {
      cases = case_ids(k - n_models);
    }
    json entry = {{"sequence", is.sequence},
                  {"name", is.name},
                  {"source", is.path.empty() ? json(nullptr) : json(is.path)},
                  {"points", c->size()},
                  {"mesh_resolution", set.mesh_resolution(k)}};
    out.add("clouds", rel, encode_ply(*c, false, "featbench export-images: " + is.sequence + "/" + is.name),
            std::move(entry), cases, origin);
    if (k >= n_models) {
      const CloudPair& p = set.pairs[k - n_models];
      const InputSource model = set.source(static_cast<size_t>(p.item));
      double T[16];
      for (int r = 0; r < 4; ++r)
        for (int col = 0; col < 4; ++col) T[r * 4 + col] = p.scene.T(r, col);
      json t = {{"from", rel_path(model, model.name + ".ply")},
                {"to", rel},
                {"convention", "x_to = T x_from (homogeneous, model coordinates to scene coordinates)"}};
      out.add("transforms", rel_path(is, "T_" + model.name + "_to_" + is.name + ".txt"), matrix_text(T, 4, 4),
              std::move(t), cases, origin);
    }
  }
}

}  // namespace

InputExport export_inputs(const json& suite, const std::string& source, const Registry& reg, const RunSettings& s,
                          Progress& progress) {
  InputExport result;
  Collector files;
  const json& tasks = suite.at("tasks");
  for (size_t i = 0; i < tasks.size(); ++i) {
    const json& block = tasks[i];
    const std::string task = block.at("task").get<std::string>();
    const std::string label = block.value("label", task);
    const std::string path = "$.tasks[" + std::to_string(i) + "]";
    const Exportable* e = nullptr;
    for (const auto& x : kExportable)
      if (task == x.task) e = &x;
    if (!e) {
      result.skipped.push_back(label + " (" + task + "): its components take no features files");
      continue;
    }
    progress.begin(label);
    if (e->three_d) export_3d(block, path, label, *e, reg, s, progress, files, result.failed);
    else export_2d(block, path, label, *e, reg, s, progress, files, result.failed);
  }
  progress.finish();
  json m = {{"featbench", featbench_version()},
            {"suite", source},
            {"seed", s.seed},
            {"images", json::array()},
            {"homographies", json::array()},
            {"clouds", json::array()},
            {"transforms", json::array()},
            {"failed", result.failed},
            {"skipped_tasks", result.skipped}};
  for (auto& slot : files.slots()) {
    m[slot.group].push_back(slot.entry);
    if (slot.group == "images") ++result.images;
    if (slot.group == "clouds") ++result.clouds;
    result.files.push_back({slot.rel, std::move(slot.bytes)});
  }
  result.manifest = m;
  result.files.push_back({"manifest.json", m.dump(1) + "\n"});
  return result;
}

}  // namespace fb

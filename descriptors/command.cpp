// `command` descriptors (origin "command"): a descriptor that is a program the
// user already has, run once per image or cloud (README: "External
// commands"). Each call makes a private temporary folder and writes the
// input there: the image as an 8-bit gray PNG and the keypoints it is handed
// (detectors/feature_io.hpp, `keypoints_format`), or the cloud as a binary
// PLY with normals and the keypoint indices. The command (harness/core/
// command.hpp: no shell, a per-call timeout) writes descriptors to {out}.
//
// 2D: the command writes the keypoints it described, in its order, with one
// descriptor row each (npz, opencv or aff); each is mapped back to the handed
// keypoint at the same position (within `match_tolerance_px`, then the
// nearest size), which is what compute() returns, so the keypoints keep
// every field the detector gave them. Keypoints the command left out count
// as rejected (rejected_border).
// 3D: the command writes one row per handed keypoint, in order, or rows with
// the keypoints' indices; a keypoint without a row is an invalid descriptor
// (excluded from matching, as a descriptor at a NaN normal).
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <vector>

#include "datasets/cloud3d.hpp"
#include "descriptors/descriptor2d.hpp"
#include "descriptors/descriptor3d.hpp"
#include "detectors/command_component.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

// ---- descriptor2d ----

const EnumTable<FeatureFormat>& descriptor_output_formats() {
  // .npy holds one array (keypoints), so it cannot carry descriptors too.
  static const EnumTable<FeatureFormat> t = {{"npz", FeatureFormat::Npz},
                                             {"opencv", FeatureFormat::OpenCV},
                                             {"aff", FeatureFormat::Oxford}};
  return t;
}

struct CommandDesc2DOptions {
  ExternalCommand::Spec spec;
  FeatureFormat format = FeatureFormat::Npz;
  FeatureFormat keypoints_format = FeatureFormat::Npz;
  std::string ext;
  DistanceType distance = DistanceType::L2;
  double threshold = 0;
  double match_tolerance_px = 0.01;
};

const std::vector<std::string> kPlaceholders2D = {"image", "keypoints", "out", "dir", "name", "sequence"};

const ParamBinding<CommandDesc2DOptions>& command_desc2d_params() {
  using O = CommandDesc2DOptions;
  static const auto b =
      ParamBinding<O>()
          .nest(&O::spec,
                command_spec_params("the command run per image, e.g. \"python3 mydesc.py {image} {keypoints} {out}\", "
                                    "split into words without a shell; {image}: the image (8-bit gray PNG), "
                                    "{keypoints}: the keypoints to describe, {out}: the file to write (the "
                                    "keypoints it described, in its order, and one descriptor row each), {dir}: "
                                    "the call's folder, {name}, {sequence}: the input's name and dataset item"))
          .choice("format", &O::format, descriptor_output_formats(),
                  "what the command writes to {out}: npz (keypoints and descriptors arrays), opencv "
                  "(cv::FileStorage), aff (Oxford regions with descriptors)")
          .choice("keypoints_format", &O::keypoints_format, command_formats_2d(),
                  "how featbench writes {keypoints}: npz, npy (N x 4: x, y, size, angle), opencv, aff")
          .text("ext", &O::ext, "the extension of {out} (empty: npz, yml or aff, by format)")
          .choice("distance", &O::distance,
                  EnumTable<DistanceType>{{"l2", DistanceType::L2}, {"hamming", DistanceType::Hamming}},
                  "l2: float rows (uint8 rows are converted); hamming: uint8 rows of packed bits")
          .number("threshold", &O::threshold, 0.0, 1e12,
                  "the default distance of the `threshold` matching strategy (0: 1.0 for l2, as for unit-norm "
                  "descriptors; 64 for hamming, a quarter of 256 bits)")
          .number("match_tolerance_px", &O::match_tolerance_px, 1e-6, 10.0,
                  "a keypoint the command writes back is the handed keypoint within this distance (px)");
  return b;
}

void check_command_desc2d(const ParamSet& p, const std::string& where) {
  const CommandDesc2DOptions o = command_desc2d_params().decode(p);
  check_command_ext(o.ext, param_field(where, "ext"));
  ExternalCommand::check(o.spec, kPlaceholders2D, where);
}

class CommandDescriptor2D final : public Descriptor2D {
 public:
  explicit CommandDescriptor2D(const CommandDesc2DOptions& o)
      : o_(o), out_name_(command_file_name("out", o.ext, o.format)),
        kp_name_(command_file_name("keypoints", "", o.keypoints_format)),
        cmd_("descriptor2d", o.spec, kPlaceholders2D, example(out_name_, kp_name_)) {}

  DistanceType distance() const override { return o_.distance; }
  double default_threshold() const override {
    return o_.threshold > 0 ? o_.threshold : o_.distance == DistanceType::L2 ? 1.0 : 64.0;
  }

 protected:
  Described describe(const cv::Mat& gray8, const std::vector<cv::KeyPoint>& kps) const override {
    return describe_from(gray8, kps, {});
  }
  Described describe_from(const cv::Mat& gray8, const std::vector<cv::KeyPoint>& kps,
                          const InputSource& s) const override {
    TempDir dir("featbench-cmd-");
    auto v = command_values(dir.path(), s);
    v["image"] = dir.path() + "/image.png";
    v["keypoints"] = dir.path() + "/" + kp_name_;
    v["out"] = dir.path() + "/" + out_name_;
    write_command_image(v["image"], gray8);
    Features2D handed;
    handed.regions.keypoints = kps;
    write_features2d(v["keypoints"], handed, o_.keypoints_format);
    cmd_.run(v, dir.path());
    require_command_output(cmd_, v["out"], dir.path());
    Features2D f;
    try {
      f = read_features2d(v["out"], o_.format);
    } catch (const std::exception& e) {
      throw bad_command_output(cmd_, e);
    }
    return map_back(kps, f);
  }

 private:
  static std::map<std::string, std::string> example(const std::string& out_name, const std::string& kp_name) {
    auto v = command_example_values("graf1");
    v["image"] = v["dir"] + "/image.png";
    v["keypoints"] = v["dir"] + "/" + kp_name;
    v["out"] = v["dir"] + "/" + out_name;
    return v;
  }

  std::runtime_error bad(const std::string& what) const {
    return std::runtime_error("command " + cmd_.short_name() + ": " + what);
  }

  Described map_back(const std::vector<cv::KeyPoint>& kps, const Features2D& f) const {
    const auto& back = f.regions.keypoints;
    const cv::Mat& d = f.descriptors;
    if (static_cast<size_t>(d.rows) != back.size())
      throw bad("wrote " + std::to_string(d.rows) + " descriptor rows for " + std::to_string(back.size()) +
                " keypoints (one row per keypoint it described)");
    Described out;
    if (back.empty()) {
      out.descriptors = cv::Mat(0, 0, o_.distance == DistanceType::L2 ? CV_32F : CV_8U);
      out.rejected_border = static_cast<int>(kps.size());
      return out;
    }
    // The handed keypoints by x, to find each written one among them.
    std::vector<int> by_x(kps.size());
    std::iota(by_x.begin(), by_x.end(), 0);
    std::sort(by_x.begin(), by_x.end(), [&](int a, int b) { return kps[a].pt.x < kps[b].pt.x; });
    std::vector<char> used(kps.size(), 0);
    const double tol = o_.match_tolerance_px;
    for (size_t i = 0; i < back.size(); ++i) {
      const cv::KeyPoint& k = back[i];
      auto lo =
          std::lower_bound(by_x.begin(), by_x.end(), k.pt.x - tol, [&](int a, double x) { return kps[a].pt.x < x; });
      int best = -1, best_used = -1;
      double best_key = INFINITY, best_used_key = INFINITY;
      for (auto it = lo; it != by_x.end() && kps[*it].pt.x <= k.pt.x + tol; ++it) {
        const cv::KeyPoint& h = kps[*it];
        const double dist = std::hypot(h.pt.x - k.pt.x, h.pt.y - k.pt.y);
        if (dist > tol) continue;
        // Nearest position, then nearest size; the earlier keypoint on a tie.
        const double key = dist * 1e6 + std::abs(h.size - k.size) + *it * 1e-9;
        if (used[*it]) {
          if (key < best_used_key) best_used_key = key, best_used = *it;
        } else if (key < best_key) {
          best_key = key, best = *it;
        }
      }
      if (best < 0)
        throw bad("keypoint " + std::to_string(i + 1) + " of its output, (" + number_text(k.pt.x) + ", " +
                  number_text(k.pt.y) + "), " +
                  (best_used >= 0
                       ? "was written twice (each handed keypoint is described at most once)"
                       : "is not one of the " + std::to_string(kps.size()) +
                             " keypoints it was handed (within match_tolerance_px " + number_text(tol) + ")"));
      used[best] = 1;
      out.keypoints.push_back(kps[best]);
    }
    if (o_.distance == DistanceType::L2) {
      if (d.depth() != CV_32F) d.convertTo(out.descriptors, CV_32F);
      else out.descriptors = d;
    } else {
      if (d.depth() != CV_8U)
        throw bad("the hamming distance needs uint8 descriptor rows (packed bits), got float rows; set distance l2");
      out.descriptors = d;
    }
    out.rejected_border = static_cast<int>(kps.size() - back.size());
    return out;
  }

  CommandDesc2DOptions o_;
  std::string out_name_, kp_name_;
  ExternalCommand cmd_;
};

// ---- descriptor3d ----

struct CommandDesc3DOptions {
  ExternalCommand::Spec spec;
  FeatureFormat format = FeatureFormat::Text;
  FeatureFormat keypoints_format = FeatureFormat::Text;
  std::string ext;
};

const std::vector<std::string> kPlaceholders3D = {"cloud",    "keypoints",      "out", "dir", "name",
                                                  "sequence", "mesh_resolution"};

const ParamBinding<CommandDesc3DOptions>& command_desc3d_params() {
  using O = CommandDesc3DOptions;
  static const auto b =
      ParamBinding<O>()
          .nest(&O::spec,
                command_spec_params("the command run per cloud, e.g. \"python3 mydesc.py {cloud} {keypoints} {out}\", "
                                    "split into words without a shell; {cloud}: the cloud (binary PLY, with "
                                    "normals), {keypoints}: the keypoint indices, {out}: the file to write (one "
                                    "descriptor row per keypoint), {mesh_resolution}: the cloud's, in its units, "
                                    "{dir}, {name}, {sequence}"))
          .choice("format", &O::format, command_formats_3d(),
                  "what the command writes to {out}: descriptor rows (with or without the keypoints' indices) as "
                  "text, npy or npz")
          .choice("keypoints_format", &O::keypoints_format, command_formats_3d(),
                  "how featbench writes {keypoints} (indices into the cloud): text, npy or npz")
          .text("ext", &O::ext, "the extension of {out} (empty: txt, npy or npz, by format)");
  return b;
}

void check_command_desc3d(const ParamSet& p, const std::string& where) {
  const CommandDesc3DOptions o = command_desc3d_params().decode(p);
  check_command_ext(o.ext, param_field(where, "ext"));
  ExternalCommand::check(o.spec, kPlaceholders3D, where);
}

class CommandDescriptor3D final : public Descriptor3D {
 public:
  explicit CommandDescriptor3D(const CommandDesc3DOptions& o)
      : o_(o), out_name_(command_file_name("out", o.ext, o.format)),
        kp_name_(command_file_name("keypoints", "", o.keypoints_format)),
        cmd_("descriptor3d", o.spec, kPlaceholders3D, example(out_name_, kp_name_)) {}

 protected:
  Described3D describe(const Cloud& c, const std::vector<int>& kps, double mr) const override {
    return describe_from(c, kps, mr, {});
  }
  Described3D describe_from(const Cloud& c, const std::vector<int>& kps, double mr,
                            const InputSource& s) const override {
    TempDir dir("featbench-cmd-");
    auto v = command_values(dir.path(), s);
    v["cloud"] = dir.path() + "/cloud.ply";
    v["keypoints"] = dir.path() + "/" + kp_name_;
    v["out"] = dir.path() + "/" + out_name_;
    v["mesh_resolution"] = number_text(mr);
    write_ply(v["cloud"], c);
    Features3D handed;
    handed.indices = kps;
    write_features3d(v["keypoints"], handed, o_.keypoints_format);
    cmd_.run(v, dir.path());
    require_command_output(cmd_, v["out"], dir.path());
    Features3D f;
    try {
      f = read_features3d(v["out"], o_.format);
    } catch (const std::exception& e) {
      throw bad_command_output(cmd_, e);
    }
    return map_back(kps, f);
  }

 private:
  static std::map<std::string, std::string> example(const std::string& out_name, const std::string& kp_name) {
    auto v = command_example_values("bunny");
    v["cloud"] = v["dir"] + "/cloud.ply";
    v["keypoints"] = v["dir"] + "/" + kp_name;
    v["out"] = v["dir"] + "/" + out_name;
    v["mesh_resolution"] = "0.00153";
    return v;
  }

  std::runtime_error bad(const std::string& what) const {
    return std::runtime_error("command " + cmd_.short_name() + ": " + what);
  }

  Described3D map_back(const std::vector<int>& kps, const Features3D& f) const {
    cv::Mat d;
    if (f.descriptors.empty()) {
      if (!kps.empty()) throw bad("wrote no descriptor rows for " + std::to_string(kps.size()) + " keypoints");
      d = cv::Mat(0, 0, CV_32F);
    } else {
      f.descriptors.convertTo(d, CV_32F);
    }
    if (!f.points.empty())
      throw bad("wrote keypoint points; a 3D descriptor command writes its rows in the order of {keypoints}, or "
                "with their indices");
    const int dim = d.cols;
    Described3D out;
    out.descriptors = cv::Mat::zeros(static_cast<int>(kps.size()), dim, CV_32F);
    out.valid.assign(kps.size(), 0);
    // Row of each handed keypoint: in order, or by index.
    std::vector<int> row(kps.size(), -1);
    if (f.indices.empty()) {
      if (static_cast<size_t>(d.rows) != kps.size())
        throw bad("wrote " + std::to_string(d.rows) + " descriptor rows for " + std::to_string(kps.size()) +
                  " keypoints and no indices (one row per keypoint, in order, or rows with indices)");
      std::iota(row.begin(), row.end(), 0);
    } else {
      if (f.indices.size() != static_cast<size_t>(d.rows))
        throw bad("wrote " + std::to_string(f.indices.size()) + " indices for " + std::to_string(d.rows) +
                  " descriptor rows");
      std::map<int, int> at;  // keypoint index -> handed position
      for (size_t k = 0; k < kps.size(); ++k) at.emplace(kps[k], static_cast<int>(k));
      for (int r = 0; r < d.rows; ++r) {
        const auto it = at.find(f.indices[r]);
        if (it == at.end())
          throw bad("row " + std::to_string(r + 1) + " is for point " + std::to_string(f.indices[r]) +
                    ", not one of the keypoints it was handed");
        if (row[it->second] >= 0)
          throw bad("point " + std::to_string(f.indices[r]) + " has two rows (" + std::to_string(row[it->second] + 1) +
                    " and " + std::to_string(r + 1) + ")");
        row[it->second] = r;
      }
    }
    for (size_t k = 0; k < kps.size(); ++k) {
      if (row[k] < 0) continue;
      const float* src = d.ptr<float>(row[k]);
      bool finite = true;
      for (int j = 0; j < dim; ++j) finite &= std::isfinite(src[j]);
      if (!finite) continue;  // (the readers refuse non-finite values; kept for any reader that passes them)
      std::copy(src, src + dim, out.descriptors.ptr<float>(static_cast<int>(k)));
      out.valid[k] = 1;
    }
    return out;
  }

  CommandDesc3DOptions o_;
  std::string out_name_, kp_name_;
  ExternalCommand cmd_;
};

}  // namespace

void register_command_descriptors(Registry& r) {
  {
    ComponentInfo info;
    info.name = "command";
    info.doc = "an external program run per image (a command template) that describes the keypoints it is handed";
    info.origin = "command";
    info.params = command_desc2d_params().schema();
    info.extra["required_params"] = json::array({"command"});
    info.check = check_command_desc2d;
    r.add<Descriptor2D>(info, [](const ParamSet& p) {
      const CommandDesc2DOptions o = command_desc2d_params().decode(p);
      check_command_ext(o.ext, "ext");
      return std::make_unique<CommandDescriptor2D>(o);
    });
  }
  {
    ComponentInfo info;
    info.name = "command";
    info.doc = "an external program run per cloud (a command template) that describes the keypoints it is handed";
    info.origin = "command";
    info.params = command_desc3d_params().schema();
    info.extra["required_params"] = json::array({"command"});
    info.check = check_command_desc3d;
    r.add<Descriptor3D>(info, [](const ParamSet& p) {
      const CommandDesc3DOptions o = command_desc3d_params().decode(p);
      check_command_ext(o.ext, "ext");
      return std::make_unique<CommandDescriptor3D>(o);
    });
  }
}

}  // namespace fb

// `command` detectors (origin "command"): a detector that is a program the
// user already has (a Python script, a binary of another project), run once
// per image (README: "External commands"). Each call makes a private
// temporary folder, writes the input there (the image as an 8-bit gray PNG,
// the cloud as a binary PLY with its normals), runs the command template
// with the placeholders replaced (harness/core/command.hpp: no shell; a
// timeout kills the command's process group) and reads the features the
// command wrote to {out} with the readers of detectors/feature_io.hpp.
//
// Placeholders (2D): {image} the PNG, {out} the file to write, {dir} the
// folder, {name} and {sequence} the input's name and dataset item
// (harness/core/source.hpp). 3D: {cloud} the PLY instead of {image}, and
// {mesh_resolution} (the cloud's, in its units, for radii).
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <vector>

#include "datasets/cloud3d.hpp"
#include "detectors/command_component.hpp"
#include "detectors/detector2d.hpp"
#include "detectors/detector3d.hpp"
#include "detectors/feature_io.hpp"
#include "harness/core/command.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {

// ---- shared by the command components (detectors/command_component.hpp) ----

ParamBinding<ExternalCommand::Spec> command_spec_params(const std::string& command_doc) {
  using S = ExternalCommand::Spec;
  return ParamBinding<S>()
      .text("command", &S::command, command_doc)
      .number("timeout_s", &S::timeout_s, 0.0, 86400.0,
              "per call (s): past it the command's process group is killed and the case fails (0: none)")
      .text("startup_command", &S::startup,
            "the empty command whose start-up time is measured (beside /bin/true) and recorded: auto (python3 "
            "-c pass for python, sh -c : for sh, ...), none, or a command such as \"python3 -c 'import cv2'\"");
}

const EnumTable<FeatureFormat>& command_formats_2d() {
  static const EnumTable<FeatureFormat> t = {{"npz", FeatureFormat::Npz},
                                             {"npy", FeatureFormat::Npy},
                                             {"opencv", FeatureFormat::OpenCV},
                                             {"aff", FeatureFormat::Oxford}};
  return t;
}

const EnumTable<FeatureFormat>& command_formats_3d() {
  static const EnumTable<FeatureFormat> t = {{"text", FeatureFormat::Text},
                                             {"npy", FeatureFormat::Npy},
                                             {"npz", FeatureFormat::Npz}};
  return t;
}

std::string command_file_name(const std::string& stem, const std::string& ext, FeatureFormat f) {
  if (!ext.empty()) return stem + "." + ext;
  switch (f) {
    case FeatureFormat::Npz: return stem + ".npz";
    case FeatureFormat::Npy: return stem + ".npy";
    case FeatureFormat::OpenCV: return stem + ".yml";
    case FeatureFormat::Oxford: return stem + ".aff";
    default: return stem + ".txt";
  }
}

std::string param_field(const std::string& where, const std::string& name) {
  return where.empty() ? name : where + "." + name;
}

void check_command_ext(const std::string& ext, const std::string& where) {
  if (ext.empty()) return;
  if (ext.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-") != std::string::npos ||
      ext[0] == '.')
    throw InputError(where, "expected a file extension of letters, digits, '.', '_' or '-' (no leading dot), got '" +
                                ext + "'");
}

std::map<std::string, std::string> command_values(const std::string& dir, const InputSource& src) {
  return {{"dir", dir}, {"name", src.name}, {"sequence", src.sequence}};
}

std::map<std::string, std::string> command_example_values(const std::string& item) {
  InputSource s;
  s.sequence = s.name = item;
  return command_values(TempDir::base() + "/featbench-cmd-XXXXXX", s);
}

void write_command_image(const std::string& path, const cv::Mat& gray8) {
  // Compression level 1: the fastest zlib level; the file is read once.
  if (!cv::imwrite(path, gray8, {cv::IMWRITE_PNG_COMPRESSION, 1}))
    throw std::runtime_error("cannot write the command's input image " + path);
}

void require_command_output(const ExternalCommand& cmd, const std::string& out, const std::string& dir) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(out, ec)) return;
  const std::string tail = ExternalCommand::stderr_tail(dir);
  throw std::runtime_error("command " + cmd.short_name() + " exited with status 0 but wrote no " +
                           std::filesystem::path(out).filename().string() +
                           (tail.empty() ? std::string(" (nothing on stderr)") : "; stderr: " + tail));
}

std::runtime_error bad_command_output(const ExternalCommand& cmd, const std::exception& e) {
  return std::runtime_error(one_line_utf8("command " + cmd.short_name() + " wrote a bad output file: " + e.what()));
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

namespace {

// ---- detector2d ----

struct Command2DOptions {
  ExternalCommand::Spec spec;
  FeatureFormat format = FeatureFormat::Npz;
  std::string ext;
};

const std::vector<std::string> kPlaceholders2D = {"image", "out", "dir", "name", "sequence"};

const ParamBinding<Command2DOptions>& command2d_params() {
  using O = Command2DOptions;
  static const auto b =
      ParamBinding<O>()
          .nest(&O::spec, command_spec_params(
                              "the command run per image, e.g. \"python3 mydet.py {image} {out}\", split into words "
                              "without a shell; {image}: the image (8-bit gray PNG), {out}: the file to write, {dir}: "
                              "the call's folder, {name}, {sequence}: the input's name and dataset item"))
          .choice("format", &O::format, command_formats_2d(),
                  "what the command writes to {out}: npz, npy (keypoints), opencv (cv::FileStorage), aff (Oxford "
                  "affine regions)")
          .text("ext", &O::ext, "the extension of {out} (empty: npz, npy, yml or aff, by format)");
  return b;
}

void check_command2d(const ParamSet& p, const std::string& where) {
  const Command2DOptions o = command2d_params().decode(p);
  check_command_ext(o.ext, param_field(where, "ext"));
  ExternalCommand::check(o.spec, kPlaceholders2D, where);
}

class CommandDetector2D final : public Detector2D {
 public:
  explicit CommandDetector2D(const Command2DOptions& o)
      : format_(o.format), out_name_(command_file_name("out", o.ext, o.format)),
        affine_(o.format == FeatureFormat::Oxford), cmd_("detector2d", o.spec, kPlaceholders2D, example(out_name_)) {}

  bool provides_affine() const override { return affine_; }
  bool provides_scale() const override { return true; }  // whatever sizes the command writes
  bool provides_orientation() const override { return !affine_; }

 protected:
  std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const override { return run(gray8, {}).keypoints; }
  std::vector<cv::KeyPoint> find_from(const cv::Mat& gray8, const InputSource& s) const override {
    return run(gray8, s).keypoints;
  }
  Regions2D find_regions(const cv::Mat& gray8, const InputSource& s) const override { return run(gray8, s); }

 private:
  static std::map<std::string, std::string> example(const std::string& out_name) {
    auto v = command_example_values("graf1");
    v["image"] = v["dir"] + "/image.png";
    v["out"] = v["dir"] + "/" + out_name;
    return v;
  }

  Regions2D run(const cv::Mat& gray8, const InputSource& s) const {
    TempDir dir("featbench-cmd-");
    auto v = command_values(dir.path(), s);
    v["image"] = dir.path() + "/image.png";
    v["out"] = dir.path() + "/" + out_name_;
    write_command_image(v["image"], gray8);
    cmd_.run(v, dir.path());
    require_command_output(cmd_, v["out"], dir.path());
    Features2D f;
    try {
      f = read_features2d(v["out"], format_);
    } catch (const std::exception& e) {
      throw bad_command_output(cmd_, e);
    }
    if (!affine_ || f.regions.shapes.size() != f.regions.keypoints.size()) f.regions.shapes.clear();
    return std::move(f.regions);
  }

  FeatureFormat format_;
  std::string out_name_;
  bool affine_;
  ExternalCommand cmd_;
};

// ---- detector3d ----

struct Command3DOptions {
  ExternalCommand::Spec spec;
  FeatureFormat format = FeatureFormat::Text;
  std::string ext;
  double snap_radius = 1.0;
};

const std::vector<std::string> kPlaceholders3D = {"cloud", "out", "dir", "name", "sequence", "mesh_resolution"};

const ParamBinding<Command3DOptions>& command3d_params() {
  using O = Command3DOptions;
  static const auto b =
      ParamBinding<O>()
          .nest(&O::spec, command_spec_params(
                              "the command run per cloud, e.g. \"python3 mykp.py {cloud} {out}\", split into words "
                              "without a shell; {cloud}: the cloud (binary PLY, with normals), {out}: the file to "
                              "write, {mesh_resolution}: the cloud's, in its units, {dir}, {name}, {sequence}"))
          .choice("format", &O::format, command_formats_3d(),
                  "what the command writes to {out}: keypoint indices or points as text, npy or npz")
          .text("ext", &O::ext, "the extension of {out} (empty: txt, npy or npz, by format)")
          .number("snap_radius", &O::snap_radius, 0.0, 1e6,
                  "keypoints given as points snap to the nearest cloud point within this many mesh resolutions "
                  "(0: at any distance); a farther one fails the call");
  return b;
}

void check_command3d(const ParamSet& p, const std::string& where) {
  const Command3DOptions o = command3d_params().decode(p);
  check_command_ext(o.ext, param_field(where, "ext"));
  ExternalCommand::check(o.spec, kPlaceholders3D, where);
}

class CommandDetector3D final : public Keypoint3D {
 public:
  explicit CommandDetector3D(const Command3DOptions& o)
      : format_(o.format), out_name_(command_file_name("out", o.ext, o.format)), snap_(o.snap_radius),
        cmd_("detector3d", o.spec, kPlaceholders3D, example(out_name_)) {}

 protected:
  std::vector<int> find(const Cloud& c, double mr) const override { return find_from(c, mr, {}); }
  std::vector<int> find_from(const Cloud& c, double mr, const InputSource& s) const override {
    TempDir dir("featbench-cmd-");
    auto v = command_values(dir.path(), s);
    v["cloud"] = dir.path() + "/cloud.ply";
    v["out"] = dir.path() + "/" + out_name_;
    v["mesh_resolution"] = number_text(mr);
    write_ply(v["cloud"], c);
    cmd_.run(v, dir.path());
    require_command_output(cmd_, v["out"], dir.path());
    Features3D f;
    try {
      f = read_features3d(v["out"], format_);
    } catch (const std::exception& e) {
      throw bad_command_output(cmd_, e);
    }
    if (f.points.empty()) {
      for (size_t i = 0; i < f.indices.size(); ++i)
        if (f.indices[i] < 0 || static_cast<size_t>(f.indices[i]) >= c.size())
          throw std::runtime_error("command " + cmd_.short_name() + " wrote keypoint index " +
                                   std::to_string(f.indices[i]) + " (row " + std::to_string(i + 1) +
                                   ") for a cloud of " + std::to_string(c.size()) + " points");
      return f.indices;
    }
    // Points: the nearest cloud point of each.
    const KdTree3 tree(c.points);
    std::vector<int> out;
    out.reserve(f.points.size());
    for (size_t i = 0; i < f.points.size(); ++i) {
      const auto nn = tree.knn(f.points[i], 1);
      const double d = nn.empty() ? INFINITY : std::sqrt(nn[0].second);
      if (nn.empty() || (snap_ > 0 && d > snap_ * mr))
        throw std::runtime_error("command " + cmd_.short_name() + ": keypoint " + std::to_string(i + 1) + " is " +
                                 number_text(d / mr) + " mesh resolutions from the nearest cloud point (snap_radius " +
                                 number_text(snap_) + ")");
      out.push_back(nn[0].first);
    }
    return out;
  }

 private:
  static std::map<std::string, std::string> example(const std::string& out_name) {
    auto v = command_example_values("bunny");
    v["cloud"] = v["dir"] + "/cloud.ply";
    v["out"] = v["dir"] + "/" + out_name;
    v["mesh_resolution"] = "0.00153";
    return v;
  }

  FeatureFormat format_;
  std::string out_name_;
  double snap_;
  ExternalCommand cmd_;
};

}  // namespace

void register_command_detectors(Registry& r) {
  {
    ComponentInfo info;
    info.name = "command";
    info.doc = "an external program run per image (a command template); it writes keypoints or affine regions to "
               "{out} in a feature file format";
    info.origin = "command";
    info.params = command2d_params().schema();
    info.extra["required_params"] = json::array({"command"});
    info.check = check_command2d;
    r.add<Detector2D>(info, [](const ParamSet& p) {
      const Command2DOptions o = command2d_params().decode(p);
      check_command_ext(o.ext, "ext");
      return std::make_unique<CommandDetector2D>(o);
    });
  }
  {
    ComponentInfo info;
    info.name = "command";
    info.doc = "an external program run per cloud (a command template); it writes keypoint indices or points to {out}";
    info.origin = "command";
    info.params = command3d_params().schema();
    info.extra["required_params"] = json::array({"command"});
    info.check = check_command3d;
    r.add<Keypoint3D>(info, [](const ParamSet& p) {
      const Command3DOptions o = command3d_params().decode(p);
      check_command_ext(o.ext, "ext");
      return std::make_unique<CommandDetector3D>(o);
    });
  }
}

}  // namespace fb

// `features.file`: keypoints computed elsewhere, read per input from a file
// that a path template names (README: Features from files). The detector2d
// returns the file's keypoints and, for Oxford affine regions, their
// ellipses; the detector3d returns the file's keypoint indices, or its
// coordinates mapped to the nearest cloud point. The formats are those of
// detectors/feature_io.hpp; the descriptors of the same files are read by
// descriptors/features_file.cpp.
#include "detectors/features_file.hpp"

#include <cmath>
#include <cstdio>

#include "datasets/images2d.hpp"
#include "detectors/detector2d.hpp"
#include "detectors/detector3d.hpp"
#include "harness/core/registry.hpp"

namespace fb {

namespace {

ParamBinding<KeypointColumns> keypoint_columns_params() {
  using K = KeypointColumns;
  return ParamBinding<K>()
      .number("scale_to_size", &K::scale_to_size, 1e-6, 1e6,
              "NumPy/matrix keypoints: size = scale_to_size * the third column (1: the column is OpenCV's size, the "
              "diameter; 2: it is a radius or sigma, as VLFeat frames)")
      .number("default_size", &K::default_size, 1e-3, 1e4,
              "NumPy/matrix keypoints without a scale column (N x 2): their size (px)")
      .choice("angle_unit", &K::radians, EnumTable<bool>{{"degrees", false}, {"radians", true}},
              "NumPy/matrix keypoints: unit of the fourth column (degrees: -1 is no orientation)");
}

}  // namespace

const ParamBinding<FeatureFileOptions>& feature_file_params_2d(bool with_npy) {
  using O = FeatureFileOptions;
  auto make = [](bool npy) {
    EnumTable<FeatureFormat> formats{{"auto", FeatureFormat::Auto},
                                     {"aff", FeatureFormat::Oxford},
                                     {"opencv", FeatureFormat::OpenCV}};
    if (npy) formats.emplace_back("npy", FeatureFormat::Npy);
    formats.emplace_back("npz", FeatureFormat::Npz);
    return ParamBinding<O>()
        .text("path", &O::path,
              "features file of each image: a template of {root} {sequence} {name} (the input's) and {path} {dir} "
              "{stem} (of its image file)")
        .text("root", &O::root, "the directory {root} stands for (relative: to the working directory)")
        .choice("format", &O::format, formats,
                npy ? "auto: by extension (.aff/.haraff/.hesaff/.mser/...: aff; .yml/.yaml/.json/.xml: opencv; .npy; "
                      ".npz)"
                    : "auto: by extension (.aff/.haraff/.hesaff/.mser/...: aff; .yml/.yaml/.json/.xml: opencv; .npz)")
        .nest(&O::columns, keypoint_columns_params());
  };
  static const auto with = make(true), without = make(false);
  return with_npy ? with : without;
}

const ParamBinding<FeatureFile3DOptions>& feature_file_params_3d() {
  using O = FeatureFile3DOptions;
  static const auto b =
      ParamBinding<O>()
          .text("path", &O::path,
                "keypoints file of each cloud: a template of {root} {sequence} {name} (the input's) and {path} {dir} "
                "{stem} (of its cloud file)")
          .text("root", &O::root, "the directory {root} stands for (relative: to the working directory)")
          .choice("format", static_cast<FeatureFormat O::*>(&O::format),
                  EnumTable<FeatureFormat>{{"auto", FeatureFormat::Auto},
                                           {"text", FeatureFormat::Text},
                                           {"npy", FeatureFormat::Npy},
                                           {"npz", FeatureFormat::Npz}},
                  "auto: by extension (.txt: text; .npy; .npz)")
          .number("tolerance", &O::tolerance, 0.0, 100.0,
                  "keypoints given as coordinates: at most this far from the nearest cloud point (mesh resolutions)");
  return b;
}

void check_feature_file_params(const ParamSet& p, const std::string& path) {
  check_feature_template(p.get_string("path"), path + ".path");
}

std::vector<int> cloud_indices(const Features3D& f, const Cloud& cloud, double mesh_res, double tolerance,
                               const std::string& file) {
  std::vector<int> out;
  out.reserve(f.size());
  if (f.points.empty()) {
    for (size_t i = 0; i < f.indices.size(); ++i) {
      if (f.indices[i] < 0 || static_cast<size_t>(f.indices[i]) >= cloud.size())
        throw InputError(file, "keypoint " + std::to_string(i) + ": index " + std::to_string(f.indices[i]) +
                                   " outside the cloud of " + std::to_string(cloud.size()) + " points");
      out.push_back(f.indices[i]);
    }
    return out;
  }
  const KdTree3 tree(cloud.points);
  const double limit = tolerance * mesh_res;
  for (size_t i = 0; i < f.points.size(); ++i) {
    const auto nn = tree.knn(f.points[i], 1);
    const double d = nn.empty() ? INFINITY : std::sqrt(static_cast<double>(nn[0].second));
    if (!(d <= limit)) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "keypoint %zu at (%.6g, %.6g, %.6g) is %.3g mesh resolutions from the cloud (tolerance %.3g)", i,
                    f.points[i].x(), f.points[i].y(), f.points[i].z(), mesh_res > 0 ? d / mesh_res : INFINITY,
                    tolerance);
      throw InputError(file, std::string(buf) + ": its coordinates are not of this cloud");
    }
    out.push_back(nn[0].first);
  }
  return out;
}

namespace {

struct FileDetector2DOptions {
  FeatureFileOptions file;
  bool affine = true;
};

const ParamBinding<FileDetector2DOptions>& file_detector2d_params() {
  using O = FileDetector2DOptions;
  static const auto b = ParamBinding<O>()
                            .nest(&O::file, feature_file_params_2d(true))
                            .flag("affine", &O::affine,
                                  "aff files: score the regions as their ellipses (false: as circles of the same "
                                  "area); other formats have no shapes");
  return b;
}

class FileDetector2D final : public Detector2D {
 public:
  explicit FileDetector2D(FileDetector2DOptions o) : o_(std::move(o)) {
    const FeatureFormat f = o_.file.format == FeatureFormat::Auto ? format_of_extension(o_.file.path) : o_.file.format;
    affine_ = o_.affine && f == FeatureFormat::Oxford;
  }
  bool provides_affine() const override { return affine_; }
  bool provides_scale() const override { return true; }
  bool provides_orientation() const override { return true; }

 protected:
  std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const override { return read(gray8, InputSource{}).keypoints; }
  std::vector<cv::KeyPoint> find_from(const cv::Mat& gray8, const InputSource& s) const override {
    return read(gray8, s).keypoints;
  }
  Regions2D find_regions(const cv::Mat& gray8, const InputSource& s) const override {
    Regions2D r = read(gray8, s);
    if (!affine_) r.shapes.clear();
    return r;
  }

 private:
  Regions2D read(const cv::Mat& gray8, const InputSource& s) const {
    const std::string file = o_.file.file_for(s);
    // Features named after the image file are in that file's pixels: refuse
    // them when the dataset scaled the image (max_side), rather than score
    // them at the wrong scale.
    if (template_needs_file(o_.file.path)) {
      const ImageHeader h = check_image_file(s.path);
      if (h.width != gray8.cols || h.height != gray8.rows)
        throw InputError(file, "features of " + s.path + " (" + std::to_string(h.width) + "x" +
                                   std::to_string(h.height) + ") for an image featbench evaluates at " +
                                   std::to_string(gray8.cols) + "x" + std::to_string(gray8.rows) +
                                   " (the dataset's max_side scaled it): set max_side 0, or compute the features on "
                                   "what featbench export-images writes");
    }
    return read_features2d(file, o_.file.format, o_.file.columns).regions;
  }
  FileDetector2DOptions o_;
  bool affine_ = false;
};

class FileKeypoints3D final : public Keypoint3D {
 public:
  explicit FileKeypoints3D(FeatureFile3DOptions o) : o_(std::move(o)) {}

 protected:
  std::vector<int> find(const Cloud& c, double mesh_res) const override { return find_from(c, mesh_res, {}); }
  std::vector<int> find_from(const Cloud& c, double mesh_res, const InputSource& s) const override {
    const std::string file = o_.file_for(s);
    return cloud_indices(read_features3d(file, o_.format), c, mesh_res, o_.tolerance, file);
  }

 private:
  FeatureFile3DOptions o_;
};

}  // namespace

void register_features_file_detectors(Registry& r) {
  {
    ComponentInfo info;
    info.name = "features.file";
    info.doc = "keypoints (and Oxford affine regions) computed elsewhere, read from a file per image";
    info.origin = "file";
    info.params = file_detector2d_params().schema();
    info.check = check_feature_file_params;
    r.add<Detector2D>(info, [](const ParamSet& p) {
      return std::make_unique<FileDetector2D>(file_detector2d_params().decode(p));
    });
  }
  {
    ComponentInfo info;
    info.name = "features.file";
    info.doc = "3D keypoints computed elsewhere (indices or coordinates), read from a file per cloud";
    info.origin = "file";
    info.params = feature_file_params_3d().schema();
    info.check = check_feature_file_params;
    r.add<Keypoint3D>(info, [](const ParamSet& p) {
      return std::make_unique<FileKeypoints3D>(feature_file_params_3d().decode(p));
    });
  }
}

}  // namespace fb

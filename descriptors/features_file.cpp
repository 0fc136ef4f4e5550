// `features.file` descriptors: the descriptors of features computed
// elsewhere, read per input from the same files the `features.file`
// detectors read (README: Features from files). They describe the keypoints
// they are handed only when those are the file's own: a handed keypoint is
// paired with the file keypoint at the same position (within 1e-3 px, or for
// 3D the same cloud index), and one that the file does not hold fails the
// call, never silently dropped, so the descriptor must run after the
// `features.file` detector on the same files.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "descriptors/descriptor2d.hpp"
#include "descriptors/descriptor3d.hpp"
#include "detectors/features_file.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

constexpr float kPositionTolerance = 1e-3f;  // px

struct FileDescriptor2DOptions {
  FeatureFileOptions file;
  DistanceType distance = DistanceType::L2;
  int dimension = 0;
  double threshold = 0;
};

const ParamBinding<FileDescriptor2DOptions>& file_descriptor2d_params() {
  using O = FileDescriptor2DOptions;
  static const auto b =
      ParamBinding<O>()
          .nest(&O::file, feature_file_params_2d(false))
          .choice("distance", &O::distance,
                  EnumTable<DistanceType>{{"l2", DistanceType::L2}, {"hamming", DistanceType::Hamming}},
                  "l2: float rows (uint8 rows are converted); hamming: uint8 rows of packed bits")
          .integer("dimension", &O::dimension, 0, 1 << 20,
                   "every file's descriptors must have this many columns (0: any; the matcher still needs both "
                   "images' to agree)")
          .number("threshold", &O::threshold, 0.0, 1e12,
                  "distance for the threshold matching strategy (0: 1 for l2, suited to unit-norm descriptors; 64 "
                  "bits for hamming)");
  return b;
}

std::string point_text(const cv::KeyPoint& k) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.6g, %.6g)", k.pt.x, k.pt.y);
  return buf;
}

class FileDescriptor2D final : public Descriptor2D {
 public:
  explicit FileDescriptor2D(FileDescriptor2DOptions o) : o_(std::move(o)) {}
  DistanceType distance() const override { return o_.distance; }
  double default_threshold() const override {
    if (o_.threshold > 0) return o_.threshold;
    return o_.distance == DistanceType::L2 ? 1.0 : 64.0;
  }

 protected:
  Described describe(const cv::Mat& gray8, const std::vector<cv::KeyPoint>& kps) const override {
    return describe_from(gray8, kps, InputSource{});
  }
  Described describe_from(const cv::Mat&, const std::vector<cv::KeyPoint>& kps, const InputSource& s) const override {
    const std::string file = o_.file.file_for(s);
    Features2D f = read_features2d(file, o_.file.format, o_.file.columns);
    const auto& fk = f.regions.keypoints;
    if (f.descriptors.empty() && !fk.empty()) throw InputError(file, "the file holds no descriptors");
    if (o_.dimension > 0 && !fk.empty() && f.descriptors.cols != o_.dimension)
      throw InputError(file, "descriptors of dimension " + std::to_string(f.descriptors.cols) +
                                 ", the component's dimension is " + std::to_string(o_.dimension));
    const cv::Mat rows = converted(f.descriptors, file);
    // File keypoints by x, to find a handed keypoint's candidates.
    std::vector<int> by_x(fk.size());
    for (size_t i = 0; i < fk.size(); ++i) by_x[i] = static_cast<int>(i);
    std::sort(by_x.begin(), by_x.end(),
              [&](int a, int b) { return fk[a].pt.x != fk[b].pt.x ? fk[a].pt.x < fk[b].pt.x : a < b; });
    std::vector<char> used(fk.size(), 0);
    Described out;
    out.keypoints = kps;
    out.descriptors.create(static_cast<int>(kps.size()), rows.empty() ? 0 : rows.cols,
                           rows.empty() ? CV_32F : rows.type());
    for (size_t h = 0; h < kps.size(); ++h) {
      const cv::KeyPoint& k = kps[h];
      auto lo = std::lower_bound(by_x.begin(), by_x.end(), k.pt.x - kPositionTolerance,
                                 [&](int i, float x) { return fk[i].pt.x < x; });
      int exact = -1, position = -1;
      for (auto it = lo; it != by_x.end() && fk[*it].pt.x <= k.pt.x + kPositionTolerance; ++it) {
        const cv::KeyPoint& c = fk[*it];
        if (used[*it] || std::abs(c.pt.y - k.pt.y) > kPositionTolerance) continue;
        // Prefer the same size and orientation (detectors such as SIFT give several keypoints at one position).
        const bool same =
            std::abs(c.size - k.size) <= 1e-3f * std::max(1.f, k.size) && std::abs(c.angle - k.angle) <= 1e-3f;
        if (same && (exact < 0 || *it < exact)) exact = *it;
        if (position < 0 || *it < position) position = *it;
      }
      const int j = exact >= 0 ? exact : position;
      if (j < 0)
        throw InputError(file, "keypoint " + std::to_string(h) + " at " + point_text(k) + " is not among the file's " +
                                   std::to_string(fk.size()) +
                                   " keypoints (within 1e-3 px): the features.file descriptor describes the keypoints "
                                   "of its files, so pair it with the features.file detector on the same files");
      used[j] = 1;
      rows.row(j).copyTo(out.descriptors.row(static_cast<int>(h)));
    }
    return out;
  }

 private:
  cv::Mat converted(const cv::Mat& d, const std::string& file) const {
    if (d.empty()) return d;
    if (o_.distance == DistanceType::L2) {
      if (d.depth() == CV_32F) return d;
      cv::Mat f;
      d.convertTo(f, CV_32F);
      return f;
    }
    if (d.depth() == CV_8U) return d;
    // Hamming on a text format's float rows: bytes written as numbers 0..255.
    for (int r = 0; r < d.rows; ++r)
      for (int c = 0; c < d.cols; ++c) {
        const float v = d.at<float>(r, c);
        if (!(v >= 0 && v <= 255 && v == std::floor(v)))
          throw InputError(file, "descriptor row " + std::to_string(r) +
                                     ": the hamming distance needs bytes of packed bits (uint8, or integers 0..255), "
                                     "got " +
                                     std::to_string(v));
      }
    cv::Mat b;
    d.convertTo(b, CV_8U);
    return b;
  }
  FileDescriptor2DOptions o_;
};

class FileDescriptor3D final : public Descriptor3D {
 public:
  explicit FileDescriptor3D(FeatureFile3DOptions o) : o_(std::move(o)) {}

 protected:
  Described3D describe(const Cloud& c, const std::vector<int>& kps, double mr) const override {
    return describe_from(c, kps, mr, InputSource{});
  }
  Described3D describe_from(const Cloud& c, const std::vector<int>& kps, double mr,
                            const InputSource& s) const override {
    const std::string file = o_.file_for(s);
    const Features3D f = read_features3d(file, o_.format);
    if (f.descriptors.empty() && f.size() > 0) throw InputError(file, "the file holds no descriptors");
    const std::vector<int> idx = cloud_indices(f, c, mr, o_.tolerance, file);
    std::map<int, int> row_of;  // cloud index -> the first file row at it
    for (size_t i = 0; i < idx.size(); ++i) row_of.emplace(idx[i], static_cast<int>(i));
    Described3D out;
    out.descriptors.create(static_cast<int>(kps.size()), f.descriptors.empty() ? 0 : f.descriptors.cols, CV_32F);
    out.valid.assign(kps.size(), 1);
    for (size_t h = 0; h < kps.size(); ++h) {
      const auto it = row_of.find(kps[h]);
      if (it == row_of.end())
        throw InputError(file, "keypoint " + std::to_string(h) + " (cloud point " + std::to_string(kps[h]) +
                                   ") is not among the file's " + std::to_string(f.size()) +
                                   " keypoints: the features.file descriptor describes the keypoints of its files, so "
                                   "pair it with the features.file detector on the same files");
      f.descriptors.row(it->second).copyTo(out.descriptors.row(static_cast<int>(h)));
    }
    return out;
  }

 private:
  FeatureFile3DOptions o_;
};

}  // namespace

void register_features_file_descriptors(Registry& r) {
  {
    ComponentInfo info;
    info.name = "features.file";
    info.doc = "descriptors computed elsewhere, read from a file per image (the features.file detector's files)";
    info.origin = "file";
    info.params = file_descriptor2d_params().schema();
    info.check = check_feature_file_params;
    r.add<Descriptor2D>(info, [](const ParamSet& p) {
      return std::make_unique<FileDescriptor2D>(file_descriptor2d_params().decode(p));
    });
  }
  {
    ComponentInfo info;
    info.name = "features.file";
    info.doc = "3D descriptors computed elsewhere, read from a file per cloud (the features.file detector's files)";
    info.origin = "file";
    info.params = feature_file_params_3d().schema();
    info.check = check_feature_file_params;
    r.add<Descriptor3D>(info, [](const ParamSet& p) {
      return std::make_unique<FileDescriptor3D>(feature_file_params_3d().decode(p));
    });
  }
}

}  // namespace fb

// Wrappers of OpenCV descriptors, computed on any detector's keypoints.
//   sift.opencv   D. Lowe, IJCV 2004: 4x4 histograms of 8 gradient orientations (128 floats, L2)
//   orb.opencv    E. Rublee et al., ICCV 2011: rotated BRIEF, 256 bits (Hamming)
//   brisk.opencv  S. Leutenegger et al., ICCV 2011: 512 bits, own orientation (Hamming)
// OpenCV reads KeyPoint::octave as its own pyramid index (SIFT packs octave,
// layer and offset into it; ORB uses the pyramid level). Keypoints from
// another detector carry another meaning there, so each wrapper keeps the
// octave only when it is consistent with the keypoint's size for this
// descriptor's pyramid and otherwise derives it from the size. Keypoints
// without orientation (angle -1) are described upright (angle 0).
// Each component instance keeps its cv::Feature2D objects from call to call
// (ObjectPool: one per thread calling at the same time, built on that
// thread's first call and timed apart as setup): a timed call costs the
// description, not the constructor (BRISK's builds a 47 MB pattern table).
// AKAZE's descriptor needs AKAZE's own evolution index (class_id) and is not
// offered on foreign keypoints.
#include <opencv2/features2d.hpp>

#include <cmath>

#include "descriptors/descriptor2d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/pool.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

// SIFT: size = 2 sigma 2^(octave + layer / n_layers) (octave >= -1, first octave upsampled).
int sift_octave_for(const cv::KeyPoint& k, int n_layers, double sigma) {
  const int packed = k.octave;
  int octave = packed & 255;
  const int layer = (packed >> 8) & 255;
  octave = octave < 128 ? octave : (-128 | octave);
  if (octave >= -1 && octave < 12 && layer >= 1 && layer <= n_layers) {
    const double expected = 2 * sigma * std::pow(2.0, octave + static_cast<double>(layer) / n_layers);
    const double ratio = k.size / expected;
    if (ratio > std::pow(2.0, -1.0 / n_layers) && ratio < std::pow(2.0, 1.0 / n_layers)) return packed;
  }
  const double t = std::log2(std::max(1e-3, static_cast<double>(k.size)) / (2 * sigma));
  int o = static_cast<int>(std::floor(t));
  int l = static_cast<int>(std::lround((t - o) * n_layers));
  if (l == 0) {
    --o;
    l = n_layers;
  }
  if (o < -1) {
    o = -1;
    l = 1;
  }
  return (o & 255) | (l << 8) | (128 << 16);  // xi = 0 (offset byte 128)
}

class SiftDescriptor final : public Descriptor2D {
 public:
  SiftDescriptor(int layers, double sigma)
      : layers_(layers), sigma_(sigma),
        pool_([layers, sigma] { return cv::SIFT::create(0, layers, 0.04, 10, sigma); }) {}
  Described describe(const cv::Mat& gray8, const std::vector<cv::KeyPoint>& kps) const override {
    Described out;
    out.keypoints = kps;
    for (auto& k : out.keypoints) {
      k.octave = sift_octave_for(k, layers_, sigma_);
      if (k.angle < 0) k.angle = 0;
    }
    if (out.keypoints.empty()) {
      out.descriptors.create(0, 128, CV_32F);
      return out;
    }
    (*pool_.acquire())->compute(gray8, out.keypoints, out.descriptors);
    out.rejected_border = static_cast<int>(kps.size() - out.keypoints.size());
    return out;
  }
  DistanceType distance() const override { return DistanceType::L2; }
  double default_threshold() const override { return 250.0; }  // OpenCV SIFT rows have norm ~512

 private:
  int layers_;
  double sigma_;
  ObjectPool<cv::Ptr<cv::SIFT>> pool_;
};

class OrbDescriptor final : public Descriptor2D {
 public:
  OrbDescriptor(double scale, int levels)
      : scale_(scale), levels_(levels),
        pool_([scale, levels] { return cv::ORB::create(1, static_cast<float>(scale), levels); }) {}
  Described describe(const cv::Mat& gray8, const std::vector<cv::KeyPoint>& kps) const override {
    Described out;
    out.keypoints = kps;
    for (auto& k : out.keypoints) {
      // ORB's patch is 31 px at level 0 and scale^level larger per level.
      const bool consistent = k.octave >= 0 && k.octave < levels_ &&
                              std::fabs(std::log(k.size / (31.0 * std::pow(scale_, k.octave)))) < 0.05;
      if (!consistent) {
        const int l = static_cast<int>(std::lround(std::log(std::max(1.0f, k.size) / 31.0) / std::log(scale_)));
        k.octave = std::min(levels_ - 1, std::max(0, l));
      }
      if (k.angle < 0) k.angle = 0;
    }
    {
      auto orb = pool_.acquire();
      (*orb)->setMaxFeatures(std::max<int>(1, static_cast<int>(kps.size())));  // as a fresh ORB of that size
      (*orb)->compute(gray8, out.keypoints, out.descriptors);
    }
    if (out.descriptors.empty()) out.descriptors.create(0, 32, CV_8U);
    out.rejected_border = static_cast<int>(kps.size() - out.keypoints.size());
    return out;
  }
  DistanceType distance() const override { return DistanceType::Hamming; }
  double default_threshold() const override { return 64.0; }  // bits of 256

 private:
  double scale_;
  int levels_;
  ObjectPool<cv::Ptr<cv::ORB>> pool_;
};

class BriskDescriptor final : public Descriptor2D {
 public:
  BriskDescriptor() : pool_([] { return cv::BRISK::create(); }) {}
  Described describe(const cv::Mat& gray8, const std::vector<cv::KeyPoint>& kps) const override {
    Described out;
    out.keypoints = kps;
    (*pool_.acquire())->compute(gray8, out.keypoints, out.descriptors);
    if (out.descriptors.empty()) out.descriptors.create(0, 64, CV_8U);
    out.rejected_border = static_cast<int>(kps.size() - out.keypoints.size());
    return out;
  }
  DistanceType distance() const override { return DistanceType::Hamming; }
  double default_threshold() const override { return 128.0; }  // bits of 512

 private:
  ObjectPool<cv::Ptr<cv::BRISK>> pool_;
};

struct SiftOptions {
  int n_octave_layers = 3;
  double sigma = 1.6;
};

const ParamBinding<SiftOptions>& sift_params() {
  using O = SiftOptions;
  static const auto b =
      ParamBinding<O>()
          .integer("n_octave_layers", &O::n_octave_layers, 1, 10, "layers per octave of the Gaussian pyramid")
          .number("sigma", &O::sigma, 0.5, 5.0, "Gaussian sigma of the first octave");
  return b;
}

struct OrbOptions {
  double scale_factor = 1.2;
  int nlevels = 8;
};

const ParamBinding<OrbOptions>& orb_params() {
  using O = OrbOptions;
  static const auto b =
      ParamBinding<O>()
          .number("scale_factor", &O::scale_factor, 1.01, 2.0, "pyramid ratio used to place foreign keypoints")
          .integer("nlevels", &O::nlevels, 1, 20, "pyramid levels");
  return b;
}

}  // namespace

void register_opencv_descriptors(Registry& r) {
  {
    ComponentInfo i;
    i.name = "sift.opencv";
    i.doc = "SIFT descriptor, 128 floats (cv::SIFT::compute) on any keypoints";
    i.origin = "opencv";
    i.extra["distance"] = "L2";
    i.params = sift_params().schema();
    r.add<Descriptor2D>(i, [](const ParamSet& p) {
      const SiftOptions o = sift_params().decode(p);
      return std::make_unique<SiftDescriptor>(o.n_octave_layers, o.sigma);
    });
  }
  {
    ComponentInfo i;
    i.name = "orb.opencv";
    i.doc = "ORB rotated-BRIEF descriptor, 256 bits (cv::ORB::compute) on any keypoints";
    i.origin = "opencv";
    i.extra["distance"] = "Hamming";
    i.params = orb_params().schema();
    r.add<Descriptor2D>(i, [](const ParamSet& p) {
      const OrbOptions o = orb_params().decode(p);
      return std::make_unique<OrbDescriptor>(o.scale_factor, o.nlevels);
    });
  }
  {
    ComponentInfo i;
    i.name = "brisk.opencv";
    i.doc = "BRISK descriptor, 512 bits with its own orientation (cv::BRISK::compute) on any keypoints";
    i.origin = "opencv";
    i.extra["distance"] = "Hamming";
    r.add<Descriptor2D>(i, [](const ParamSet&) { return std::make_unique<BriskDescriptor>(); });
  }
}

}  // namespace fb

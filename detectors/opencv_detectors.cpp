// Wrappers of OpenCV's features2d detectors. Each component instance keeps its
// cv::Feature2D objects from call to call (ObjectPool: one per thread calling
// at the same time, built on that thread's first call and timed apart as
// setup), so a timed call costs the detection, not the constructor (BRISK's
// builds a 47 MB pattern table).
//   sift.opencv   D. Lowe, "Distinctive image features from scale-invariant keypoints", IJCV 2004 (DoG extrema)
//   orb.opencv    E. Rublee et al., "ORB: an efficient alternative to SIFT or SURF", ICCV 2011
//   fast.opencv   E. Rosten, T. Drummond, "Machine learning for high-speed corner detection", ECCV 2006
//   akaze.opencv  P. Alcantarilla et al., "Fast explicit diffusion for accelerated features in nonlinear scale spaces", BMVC 2013
//   brisk.opencv  S. Leutenegger et al., "BRISK: Binary robust invariant scalable keypoints", ICCV 2011
#include <opencv2/features2d.hpp>

#include <algorithm>
#include <functional>

#include "detectors/detector2d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/pool.hpp"
#include "harness/core/registry.hpp"

namespace fb {

namespace {

class OpenCvDetector final : public Detector2D {
 public:
  OpenCvDetector(std::function<cv::Ptr<cv::Feature2D>()> make, bool scale, bool orientation)
      : pool_(std::move(make)), scale_(scale), orientation_(orientation) {}
  std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const override {
    std::vector<cv::KeyPoint> kps;
    (*pool_.acquire())->detect(gray8, kps);
    if (!orientation_)
      for (auto& k : kps) k.angle = -1.f;
    return kps;
  }
  bool provides_scale() const override { return scale_; }
  bool provides_orientation() const override { return orientation_; }

 private:
  ObjectPool<cv::Ptr<cv::Feature2D>> pool_;
  bool scale_, orientation_;
};

// Registers a wrapper whose parameters are the fields of O, bound by `b`;
// `make` builds the cv::Feature2D from the decoded options.
template <class O>
void add(Registry& r, ComponentInfo info, const ParamBinding<O>& b, bool scale, bool orientation,
         std::function<cv::Ptr<cv::Feature2D>(const O&)> make) {
  info.origin = "opencv";
  info.extra["provides_scale"] = scale;
  info.extra["provides_orientation"] = orientation;
  info.params = b.schema();
  r.add<Detector2D>(info, [b, make, scale, orientation](const ParamSet& p) {
    const O o = b.decode(p);
    return std::make_unique<OpenCvDetector>([make, o] { return make(o); }, scale, orientation);
  });
}

struct SiftOptions {
  int nfeatures = 0;
  int n_octave_layers = 3;
  double contrast_threshold = 0.04;
  double edge_threshold = 10.0;
  double sigma = 1.6;
};

const ParamBinding<SiftOptions>& sift_params() {
  using O = SiftOptions;
  static const auto b =
      ParamBinding<O>()
          .integer("nfeatures", &O::nfeatures, 0, 1000000, "keep the n best keypoints (0: all)")
          .integer("n_octave_layers", &O::n_octave_layers, 1, 10, "layers per octave")
          .number("contrast_threshold", &O::contrast_threshold, 0.0, 1.0,
                  "DoG contrast threshold (divided by n_octave_layers)")
          .number("edge_threshold", &O::edge_threshold, 1.0, 100.0, "principal-curvature ratio threshold")
          .number("sigma", &O::sigma, 0.5, 5.0, "Gaussian sigma of the first octave");
  return b;
}

struct OrbOptions {
  int nfeatures = 1000;
  double scale_factor = 1.2;
  int nlevels = 8;
  int edge_threshold = 31;
  int fast_threshold = 20;
};

const ParamBinding<OrbOptions>& orb_params() {
  using O = OrbOptions;
  static const auto b =
      ParamBinding<O>()
          .integer("nfeatures", &O::nfeatures, 1, 1000000, "maximum number of keypoints")
          .number("scale_factor", &O::scale_factor, 1.01, 2.0, "pyramid decimation ratio")
          .integer("nlevels", &O::nlevels, 1, 20, "pyramid levels")
          .integer("edge_threshold", &O::edge_threshold, 1, 200, "border where no keypoint is detected (px)")
          .integer("fast_threshold", &O::fast_threshold, 1, 255, "FAST intensity threshold");
  return b;
}

struct FastOptions {
  int threshold = 20;
  bool nonmax = true;
  cv::FastFeatureDetector::DetectorType type = cv::FastFeatureDetector::TYPE_9_16;
};

const ParamBinding<FastOptions>& fast_params() {
  using O = FastOptions;
  using T = cv::FastFeatureDetector::DetectorType;
  static const auto b = ParamBinding<O>()
                            .integer("threshold", &O::threshold, 1, 255, "intensity difference threshold")
                            .flag("nonmax", &O::nonmax, "non-maximum suppression")
                            .choice("type", &O::type,
                                    EnumTable<T>{{"5_8", cv::FastFeatureDetector::TYPE_5_8},
                                                 {"7_12", cv::FastFeatureDetector::TYPE_7_12},
                                                 {"9_16", cv::FastFeatureDetector::TYPE_9_16}},
                                    "segment test: contiguous pixels _ circle size");
  return b;
}

struct AkazeOptions {
  double threshold = 0.001;  // double, as declared (a float default would print 0.0010000000474974513)
  int n_octaves = 4;
  int n_octave_layers = 4;
};

const ParamBinding<AkazeOptions>& akaze_params() {
  using O = AkazeOptions;
  static const auto b = ParamBinding<O>()
                            .number("threshold", &O::threshold, 1e-6, 1.0, "detector response threshold")
                            .integer("n_octaves", &O::n_octaves, 1, 10, "octaves")
                            .integer("n_octave_layers", &O::n_octave_layers, 1, 10, "sublevels per octave");
  return b;
}

struct BriskOptions {
  int threshold = 30;
  int octaves = 3;
};

const ParamBinding<BriskOptions>& brisk_params() {
  using O = BriskOptions;
  static const auto b = ParamBinding<O>()
                            .integer("threshold", &O::threshold, 1, 255, "AGAST detection threshold")
                            .integer("octaves", &O::octaves, 0, 8, "detection octaves (0: single scale)");
  return b;
}

}  // namespace

void register_opencv_detectors(Registry& r) {
  {
    ComponentInfo i;
    i.name = "sift.opencv";
    i.doc = "SIFT difference-of-Gaussians detector (cv::SIFT)";
    add<SiftOptions>(r, i, sift_params(), true, true, [](const SiftOptions& o) {
      return cv::SIFT::create(o.nfeatures, o.n_octave_layers, o.contrast_threshold, o.edge_threshold, o.sigma);
    });
  }
  {
    ComponentInfo i;
    i.name = "orb.opencv";
    i.doc = "ORB: oriented FAST in a scale pyramid, Harris-ranked (cv::ORB)";
    add<OrbOptions>(r, i, orb_params(), true, true, [](const OrbOptions& o) {
      return cv::ORB::create(o.nfeatures, static_cast<float>(o.scale_factor), o.nlevels, o.edge_threshold, 0, 2,
                             cv::ORB::HARRIS_SCORE, 31, o.fast_threshold);
    });
  }
  {
    ComponentInfo i;
    i.name = "fast.opencv";
    i.doc = "FAST segment-test corners, fixed scale (cv::FastFeatureDetector)";
    add<FastOptions>(r, i, fast_params(), false, false, [](const FastOptions& o) {
      return cv::FastFeatureDetector::create(o.threshold, o.nonmax, o.type);
    });
  }
  {
    ComponentInfo i;
    i.name = "akaze.opencv";
    i.doc = "AKAZE: Hessian extrema in a nonlinear (FED) scale space (cv::AKAZE)";
    add<AkazeOptions>(r, i, akaze_params(), true, true, [](const AkazeOptions& o) {
      return cv::AKAZE::create(cv::AKAZE::DESCRIPTOR_MLDB, 0, 3, static_cast<float>(o.threshold), o.n_octaves,
                               o.n_octave_layers);
    });
  }
  {
    ComponentInfo i;
    i.name = "brisk.opencv";
    i.doc = "BRISK: AGAST corners in scale space (cv::BRISK)";
    add<BriskOptions>(r, i, brisk_params(), true, true,
                      [](const BriskOptions& o) { return cv::BRISK::create(o.threshold, o.octaves, 1.0f); });
  }
}

}  // namespace fb

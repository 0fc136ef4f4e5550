// Wrappers of OpenCV's features2d detectors. Each detect() call builds its own
// cv::Feature2D so that concurrent calls share no state.
//   sift.opencv   D. Lowe, "Distinctive image features from scale-invariant keypoints", IJCV 2004 (DoG extrema)
//   orb.opencv    E. Rublee et al., "ORB: an efficient alternative to SIFT or SURF", ICCV 2011
//   fast.opencv   E. Rosten, T. Drummond, "Machine learning for high-speed corner detection", ECCV 2006
//   akaze.opencv  P. Alcantarilla et al., "Fast explicit diffusion for accelerated features in nonlinear scale spaces", BMVC 2013
//   brisk.opencv  S. Leutenegger et al., "BRISK: Binary robust invariant scalable keypoints", ICCV 2011
#include <opencv2/features2d.hpp>

#include <algorithm>
#include <functional>

#include "detectors/detector2d.hpp"

namespace fb {

namespace {

class OpenCvDetector final : public Detector2D {
 public:
  OpenCvDetector(std::function<cv::Ptr<cv::Feature2D>()> make, bool scale, bool orientation)
      : make_(std::move(make)), scale_(scale), orientation_(orientation) {}
  std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const override {
    std::vector<cv::KeyPoint> kps;
    make_()->detect(gray8, kps);
    if (!orientation_)
      for (auto& k : kps) k.angle = -1.f;
    return kps;
  }
  bool provides_scale() const override { return scale_; }
  bool provides_orientation() const override { return orientation_; }

 private:
  std::function<cv::Ptr<cv::Feature2D>()> make_;
  bool scale_, orientation_;
};

void add(Registry& r, ComponentInfo info, bool scale, bool orientation,
         std::function<cv::Ptr<cv::Feature2D>(const ParamSet&)> make) {
  info.origin = "opencv";
  info.extra["provides_scale"] = scale;
  info.extra["provides_orientation"] = orientation;
  r.add<Detector2D>(info, [make, scale, orientation](const ParamSet& p) {
    return std::make_unique<OpenCvDetector>([make, p] { return make(p); }, scale, orientation);
  });
}

}  // namespace

void register_opencv_detectors(Registry& r) {
  {
    ComponentInfo i;
    i.name = "sift.opencv";
    i.doc = "SIFT difference-of-Gaussians detector (cv::SIFT)";
    i.params.add_int("nfeatures", 0, 0, 1000000, "keep the n best keypoints (0: all)")
        .add_int("n_octave_layers", 3, 1, 10, "layers per octave")
        .add_double("contrast_threshold", 0.04, 0.0, 1.0, "DoG contrast threshold (divided by n_octave_layers)")
        .add_double("edge_threshold", 10.0, 1.0, 100.0, "principal-curvature ratio threshold")
        .add_double("sigma", 1.6, 0.5, 5.0, "Gaussian sigma of the first octave");
    add(r, i, true, true, [](const ParamSet& p) {
      return cv::SIFT::create(p.get_int("nfeatures"), p.get_int("n_octave_layers"), p.get_double("contrast_threshold"),
                              p.get_double("edge_threshold"), p.get_double("sigma"));
    });
  }
  {
    ComponentInfo i;
    i.name = "orb.opencv";
    i.doc = "ORB: oriented FAST in a scale pyramid, Harris-ranked (cv::ORB)";
    i.params.add_int("nfeatures", 1000, 1, 1000000, "maximum number of keypoints")
        .add_double("scale_factor", 1.2, 1.01, 2.0, "pyramid decimation ratio")
        .add_int("nlevels", 8, 1, 20, "pyramid levels")
        .add_int("edge_threshold", 31, 1, 200, "border where no keypoint is detected (px)")
        .add_int("fast_threshold", 20, 1, 255, "FAST intensity threshold");
    add(r, i, true, true, [](const ParamSet& p) {
      return cv::ORB::create(p.get_int("nfeatures"), static_cast<float>(p.get_double("scale_factor")),
                             p.get_int("nlevels"), p.get_int("edge_threshold"), 0, 2, cv::ORB::HARRIS_SCORE, 31,
                             p.get_int("fast_threshold"));
    });
  }
  {
    ComponentInfo i;
    i.name = "fast.opencv";
    i.doc = "FAST segment-test corners, fixed scale (cv::FastFeatureDetector)";
    i.params.add_int("threshold", 20, 1, 255, "intensity difference threshold")
        .add_bool("nonmax", true, "non-maximum suppression")
        .add_enum("type", "9_16", {"5_8", "7_12", "9_16"}, "segment test: contiguous pixels _ circle size");
    add(r, i, false, false, [](const ParamSet& p) {
      const std::string t = p.get_string("type");
      const auto type = t == "5_8" ? cv::FastFeatureDetector::TYPE_5_8
                        : t == "7_12" ? cv::FastFeatureDetector::TYPE_7_12
                                      : cv::FastFeatureDetector::TYPE_9_16;
      return cv::FastFeatureDetector::create(p.get_int("threshold"), p.get_bool("nonmax"), type);
    });
  }
  {
    ComponentInfo i;
    i.name = "akaze.opencv";
    i.doc = "AKAZE: Hessian extrema in a nonlinear (FED) scale space (cv::AKAZE)";
    i.params.add_double("threshold", 0.001, 1e-6, 1.0, "detector response threshold")
        .add_int("n_octaves", 4, 1, 10, "octaves")
        .add_int("n_octave_layers", 4, 1, 10, "sublevels per octave");
    add(r, i, true, true, [](const ParamSet& p) {
      return cv::AKAZE::create(cv::AKAZE::DESCRIPTOR_MLDB, 0, 3, static_cast<float>(p.get_double("threshold")),
                               p.get_int("n_octaves"), p.get_int("n_octave_layers"));
    });
  }
  {
    ComponentInfo i;
    i.name = "brisk.opencv";
    i.doc = "BRISK: AGAST corners in scale space (cv::BRISK)";
    i.params.add_int("threshold", 30, 1, 255, "AGAST detection threshold")
        .add_int("octaves", 3, 0, 8, "detection octaves (0: single scale)");
    add(r, i, true, true, [](const ParamSet& p) {
      return cv::BRISK::create(p.get_int("threshold"), p.get_int("octaves"), 1.0f);
    });
  }
}

}  // namespace fb

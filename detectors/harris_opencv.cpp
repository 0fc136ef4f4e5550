// `harris.opencv`: cv::cornerHarris (Sobel derivatives of aperture ksize, box
// window of block_size, R = det - k trace^2) followed by the same corner
// selection as the native `harris`, so the two differ only in the response.
// OpenCV scales the Sobel derivatives by 1 / (2^(ksize-1) * block_size * 255),
// so absolute thresholds are not comparable with `harris`; relative ones are.
#include <opencv2/imgproc.hpp>

#include "detectors/corner_selection.hpp"
#include "detectors/detector2d.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

struct HarrisOpenCvOptions {
  int block_size = 3;
  int ksize = 3;
  double alpha = 0.04;
  double keypoint_size = 12.0;
  CornerSelection selection;
};

const ParamBinding<HarrisOpenCvOptions>& harris_opencv_params() {
  using O = HarrisOpenCvOptions;
  static const auto b =
      ParamBinding<O>()
          .integer("block_size", &O::block_size, 2, 31,
                   "side of the box window (px); even sizes shift corners by 0.5 px")
          .integer("ksize", &O::ksize, 1, 7, "Sobel aperture: 1, 3, 5 or 7")
          .number("alpha", &O::alpha, 0.04, 0.06, "k in R = det(M) - k trace(M)^2")
          .number("keypoint_size", &O::keypoint_size, 1.0, 256.0, "fixed keypoint diameter reported (px)")
          .nest(&O::selection, corner_selection_params());
  return b;
}

class HarrisOpenCv final : public Detector2D {
 public:
  explicit HarrisOpenCv(HarrisOpenCvOptions o) : o_(o) {}
  std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const override {
    cv::Mat R;
    cv::cornerHarris(gray8, R, o_.block_size, o_.ksize, o_.alpha, cv::BORDER_REFLECT_101);
    return select_corners(R, o_.selection);
  }
  bool provides_scale() const override { return false; }
  bool provides_orientation() const override { return false; }

 private:
  HarrisOpenCvOptions o_;
};

}  // namespace

void register_harris_opencv(Registry& r) {
  ComponentInfo info;
  info.name = "harris.opencv";
  info.doc = "cv::cornerHarris response with harris's corner selection (OpenCV)";
  info.origin = "opencv";
  info.params = harris_opencv_params().schema();
  info.check = [](const ParamSet& p, const std::string& path) {
    const int k = p.get_int("ksize");
    if (k % 2 == 0) throw InputError(path + ".ksize", "value " + std::to_string(k) + " must be odd (1, 3, 5 or 7)");
    check_corner_selection_params(p, path);
  };
  r.add<Detector2D>(info, [](const ParamSet& p) {
    HarrisOpenCvOptions o = harris_opencv_params().decode(p);
    o.selection.border = o.block_size / 2 + o.ksize / 2 + 1;
    o.selection.size = static_cast<float>(o.keypoint_size);
    return std::make_unique<HarrisOpenCv>(o);
  });
}

}  // namespace fb

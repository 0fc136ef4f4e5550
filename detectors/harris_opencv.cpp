// `harris.opencv`: cv::cornerHarris (Sobel derivatives of aperture ksize, box
// window of block_size, R = det - k trace^2) followed by the same corner
// selection as the native `harris`, so the two differ only in the response.
// OpenCV scales the Sobel derivatives by 1 / (2^(ksize-1) * block_size * 255),
// so absolute thresholds are not comparable with `harris`; relative ones are.
#include <opencv2/imgproc.hpp>

#include "detectors/corner_selection.hpp"
#include "detectors/detector2d.hpp"

namespace fb {
namespace {

class HarrisOpenCv final : public Detector2D {
 public:
  HarrisOpenCv(int block, int ksize, double k, CornerSelection sel) : block_(block), ksize_(ksize), k_(k), sel_(sel) {}
  std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const override {
    cv::Mat R;
    cv::cornerHarris(gray8, R, block_, ksize_, k_, cv::BORDER_REFLECT_101);
    return select_corners(R, sel_);
  }
  bool provides_scale() const override { return false; }
  bool provides_orientation() const override { return false; }

 private:
  int block_, ksize_;
  double k_;
  CornerSelection sel_;
};

}  // namespace

void register_harris_opencv(Registry& r) {
  ComponentInfo info;
  info.name = "harris.opencv";
  info.doc = "cv::cornerHarris response with harris's corner selection (OpenCV)";
  info.origin = "opencv";
  info.params.add_int("block_size", 3, 2, 31, "side of the box window (px); even sizes shift corners by 0.5 px")
      .add_int("ksize", 3, 1, 7, "Sobel aperture: 1, 3, 5 or 7")
      .add_double("alpha", 0.04, 0.04, 0.06, "k in R = det(M) - k trace(M)^2")
      .add_double("keypoint_size", 12.0, 1.0, 256.0, "fixed keypoint diameter reported (px)");
  add_corner_selection_params(info.params);
  info.check = [](const ParamSet& p, const std::string& path) {
    const int k = p.get_int("ksize");
    if (k % 2 == 0) throw InputError(path + ".ksize", "value " + std::to_string(k) + " must be odd (1, 3, 5 or 7)");
    check_corner_selection_params(p, path);
  };
  r.add<Detector2D>(info, [](const ParamSet& p) {
    const int block = p.get_int("block_size"), ksize = p.get_int("ksize");
    const int border = block / 2 + ksize / 2 + 1;
    return std::make_unique<HarrisOpenCv>(
        block, ksize, p.get_double("alpha"),
        corner_selection_from(p, border, static_cast<float>(p.get_double("keypoint_size"))));
  });
}

}  // namespace fb

// sobel-color: the per-channel colour Sobel operator of Koschan's comparison
// (A. Koschan, "A comparative study on color edge detection", ACCV 1995,
// cited by Bellaire et al. 1998): the 3x3 Sobel gradient of each of B, G, R;
// at every pixel the channel with the largest magnitude gives magnitude and
// direction (maximum over channels), then non-maximum suppression along that
// direction and a threshold (optional hysteresis). Magnitudes are in gray
// levels per pixel (Sobel's 8x factor divided out).
#include <opencv2/imgproc.hpp>

#include "detectors/edge2d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

struct SobelColorOptions {
  double threshold = 4.0;
  double high_threshold = 0.0;
};

const ParamBinding<SobelColorOptions>& sobel_color_params() {
  using O = SobelColorOptions;
  static const auto b =
      ParamBinding<O>()
          .number("threshold", &O::threshold, 0.0, 1000.0, "minimum gradient magnitude (gray levels per px)")
          .number("high_threshold", &O::high_threshold, 0.0, 1000.0,
                  "hysteresis high threshold (0: off; else > threshold)");
  return b;
}

class SobelColor final : public Edge2D {
 public:
  SobelColor(double low, double high) : low_(low), high_(high) {}
  bool uses_color() const override { return true; }
  EdgeMap find(const cv::Mat& bgr8, const EdgeRequest&) const override {
    cv::Mat dx, dy;
    cv::Sobel(bgr8, dx, CV_32F, 1, 0, 3, 1.0 / 8, 0, cv::BORDER_REFLECT_101);
    cv::Sobel(bgr8, dy, CV_32F, 0, 1, 3, 1.0 / 8, 0, cv::BORDER_REFLECT_101);
    cv::Mat gx(bgr8.size(), CV_32F), gy(bgr8.size(), CV_32F), mag(bgr8.size(), CV_32F);
    for (int y = 0; y < bgr8.rows; ++y) {
      const float *a = dx.ptr<float>(y), *b = dy.ptr<float>(y);
      for (int x = 0; x < bgr8.cols; ++x) {
        int best = 0;
        float bm = -1;
        for (int c = 0; c < 3; ++c) {
          const float m = a[3 * x + c] * a[3 * x + c] + b[3 * x + c] * b[3 * x + c];
          if (m > bm) bm = m, best = c;
        }
        gx.at<float>(y, x) = a[3 * x + best];
        gy.at<float>(y, x) = b[3 * x + best];
        mag.at<float>(y, x) = std::sqrt(bm);
      }
    }
    return nms_edges(mag, gx, gy, low_, high_);
  }

 private:
  double low_, high_;
};

}  // namespace

void register_sobel_color(Registry& r) {
  ComponentInfo i;
  i.name = "sobel-color";
  i.doc = "per-channel 3x3 Sobel, maximum magnitude over B, G, R, non-maximum suppression and threshold";
  i.origin = "native";
  i.params = sobel_color_params().schema();
  i.check = [](const ParamSet& p, const std::string& path) {
    const double hi = p.get_double("high_threshold");
    if (hi != 0 && hi <= p.get_double("threshold"))
      throw InputError(path + ".high_threshold",
                       "high_threshold must exceed threshold (or be 0 to disable hysteresis)");
  };
  r.add<Edge2D>(i, [](const ParamSet& p) {
    const SobelColorOptions o = sobel_color_params().decode(p);
    return std::make_unique<SobelColor>(o.threshold, o.high_threshold);
  });
}

}  // namespace fb

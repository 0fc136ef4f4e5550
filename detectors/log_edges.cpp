// log: Laplacian-of-Gaussian ("Mexican hat") zero crossings, the gray-level
// peer of Koschan's comparison (D. Marr, E. Hildreth, "Theory of edge
// detection", Proc. R. Soc. Lond. B 207, 1980). The gray image (BGR2GRAY) is
// smoothed with a Gaussian of width `sigma`, L = its 5-point Laplacian; a
// pixel is an edge pixel when L changes sign towards one of its 4-neighbours,
// its |L| is the smaller of the two (so one pixel claims each crossing) and
// the gradient magnitude of the smoothed image (central differences, gray
// levels per px) is at least `threshold`. Position: linear interpolation of L.
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "detectors/edge2d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

struct LogOptions {
  double sigma = 1.5;
  double threshold = 4.0;
};

const ParamBinding<LogOptions>& log_params() {
  using O = LogOptions;
  static const auto b = ParamBinding<O>()
                            .number("sigma", &O::sigma, 0.5, 8.0, "width of the Gaussian (px)")
                            .number("threshold", &O::threshold, 0.0, 1000.0,
                                    "minimum gradient magnitude at the crossing (gray levels per px)");
  return b;
}

class LoG final : public Edge2D {
 public:
  LoG(double sigma, double threshold) : sigma_(sigma), threshold_(threshold) {}
  bool uses_color() const override { return false; }
  EdgeMap find(const cv::Mat& bgr8, const EdgeRequest&) const override {
    cv::Mat g, s, L, gx, gy;
    cv::cvtColor(bgr8, g, cv::COLOR_BGR2GRAY);
    g.convertTo(s, CV_32F);
    cv::GaussianBlur(s, s, cv::Size(0, 0), sigma_, sigma_, cv::BORDER_REFLECT_101);
    cv::Laplacian(s, L, CV_32F, 1, 1, 0, cv::BORDER_REFLECT_101);
    const cv::Mat c = (cv::Mat_<float>(1, 3) << -0.5f, 0.f, 0.5f);
    cv::filter2D(s, gx, CV_32F, c, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    cv::filter2D(s, gy, CV_32F, c.t(), cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    EdgeMap e;
    cv::magnitude(gx, gy, e.gradient);
    e.map = cv::Mat::zeros(g.size(), CV_8U);
    static const int kDx[4] = {1, -1, 0, 0}, kDy[4] = {0, 0, 1, -1};
    for (int y = 1; y + 1 < g.rows; ++y)
      for (int x = 1; x + 1 < g.cols; ++x) {
        const float m = e.gradient.at<float>(y, x);
        if (m < threshold_ || m <= 0) continue;
        const float lp = L.at<float>(y, x);
        for (int k = 0; k < 4; ++k) {
          const float lq = L.at<float>(y + kDy[k], x + kDx[k]);
          if (!((lp > 0 && lq < 0) || (lp < 0 && lq > 0) || (lp == 0 && lq != 0))) continue;
          if (std::fabs(lp) > std::fabs(lq)) continue;
          const float t = std::fabs(lp) / (std::fabs(lp) + std::fabs(lq));
          EdgePoint p;
          p.pixel = {x, y};
          p.pt = cv::Point2f(x + t * kDx[k], y + t * kDy[k]);
          p.strength = m;
          float a = std::atan2(gy.at<float>(y, x), gx.at<float>(y, x));
          if (a <= -float(M_PI) / 2) a += float(M_PI);
          if (a > float(M_PI) / 2) a -= float(M_PI);
          p.angle = a;
          e.map.at<uchar>(y, x) = 255;
          e.points.push_back(p);
          break;
        }
      }
    return e;
  }

 private:
  double sigma_, threshold_;
};

}  // namespace

void register_log_edges(Registry& r) {
  ComponentInfo i;
  i.name = "log";
  i.doc = "Laplacian-of-Gaussian (Mexican hat) zero crossings on the gray image, gradient threshold";
  i.origin = "native";
  i.params = log_params().schema();
  r.add<Edge2D>(i, [](const ParamSet& p) {
    const LogOptions o = log_params().decode(p);
    return std::make_unique<LoG>(o.sigma, o.threshold);
  });
}

}  // namespace fb

// `hessian-laplace`: blob-like points at spatial maxima of the scale-normalised
// determinant of the Hessian, scale chosen by the Laplacian-of-Gaussian.
//
// K. Mikolajczyk and C. Schmid, "Scale & affine invariant interest point
// detectors", IJCV 60(1), 2004, and Mikolajczyk et al., "A comparison of
// affine region detectors", IJCV 65, 2005, section 2.1 (the Hessian
// counterpart of harris-laplace): on scales sigma_n = sigma_0 * xi^n, keep the
// 8-neighbourhood maxima of sigma_n^4 det(H) (H the Hessian of the image
// smoothed at sigma_n); a maximum at level n is kept when |sigma_n^2 LoG| is
// larger there than at levels n-1 and n+1 and above log_threshold. The scale
// levels are computed on a pyrDown pyramid as harris-laplace does
// (sigma_n / 2^k >= 2.5 px in octave k). It is the scale-only counterpart of
// `hessian-affine` (detectors/affine_detectors.cpp); keypoint size =
// 2 * region_scale * sigma_n as for harris-laplace.
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "detectors/affine_adaptation.hpp"
#include "detectors/corner_selection.hpp"
#include "detectors/detector2d.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

struct HessianLaplaceOptions {
  double sigma_0 = 1.5;
  double scale_step = 1.4;
  int levels = 8;
  double region_scale = 3.0;
  double log_threshold = 0.03;
  CornerSelection selection;
};

const ParamBinding<HessianLaplaceOptions>& hessian_laplace_params() {
  using O = HessianLaplaceOptions;
  static const auto b =
      ParamBinding<O>()
          .number("sigma_0", &O::sigma_0, 0.5, 10.0, "first scale (px)")
          .number("scale_step", &O::scale_step, 1.05, 2.0, "ratio xi of successive scales")
          .integer("levels", &O::levels, 3, 30, "number of scales (the first and last only as LoG neighbours)")
          .number("region_scale", &O::region_scale, 0.5, 10.0, "keypoint diameter = 2 * region_scale * sigma_n (px)")
          .number("log_threshold", &O::log_threshold, 0.0, 10.0,
                  "minimum |sigma^2 LoG| at the selected scale ([0, 1] intensities)")
          .nest(&O::selection, corner_selection_params());
  return b;
}

class HessianLaplace final : public Detector2D {
 public:
  explicit HessianLaplace(HessianLaplaceOptions o) : o_(o) {}

  std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const override {
    cv::Mat img;
    gray8.convertTo(img, CV_32F, 1.0 / 255.0);
    const int L = o_.levels;
    const AdaptationPyramid pyr(img, o_.sigma_0 * std::pow(o_.scale_step, L - 1));
    std::vector<double> sigma(L), f(L);
    std::vector<cv::Mat> D(L), log(L);
    double dmax = 0;
    for (int n = 0; n < L; ++n) {
      sigma[n] = o_.sigma_0 * std::pow(o_.scale_step, n);
      size_t k = 0;
      while (k + 1 < pyr.level.size() && sigma[n] / std::pow(2.0, double(k + 1)) >= 2.5) ++k;
      f[n] = std::pow(2.0, double(k));
      const double s = sigma[n] / f[n], se = std::sqrt(std::max(0.25, s * s - pyr.pre[k] * pyr.pre[k]));
      cv::Mat g, lxx, lyy, lxy;
      cv::GaussianBlur(pyr.level[k], g, cv::Size(0, 0), se, se, cv::BORDER_REFLECT_101);
      cv::Sobel(g, lxx, CV_32F, 2, 0, 1, 1.0, 0.0, cv::BORDER_REFLECT_101);
      cv::Sobel(g, lyy, CV_32F, 0, 2, 1, 1.0, 0.0, cv::BORDER_REFLECT_101);
      cv::Sobel(g, lxy, CV_32F, 1, 1, 1, 0.25, 0.0, cv::BORDER_REFLECT_101);
      D[n] = (lxx.mul(lyy) - lxy.mul(lxy)) * (s * s * s * s);
      log[n] = cv::abs(lxx + lyy) * (s * s);
      const int b = border(s);
      if (D[n].rows > 2 * b && D[n].cols > 2 * b) {
        double mx = 0;
        cv::minMaxLoc(D[n](cv::Rect(b, b, D[n].cols - 2 * b, D[n].rows - 2 * b)), nullptr, &mx);
        dmax = std::max(dmax, mx);
      }
    }
    auto log_at = [&](int n, cv::Point2f p) {
      const cv::Mat& m = log[n];
      const int x = std::min(m.cols - 1, std::max(0, static_cast<int>(std::lround(p.x / f[n]))));
      const int y = std::min(m.rows - 1, std::max(0, static_cast<int>(std::lround(p.y / f[n]))));
      return m.at<float>(y, x);
    };
    CornerSelection level_sel = o_.selection;
    level_sel.mode = CornerSelection::Mode::Absolute;
    if (o_.selection.mode == CornerSelection::Mode::Relative) level_sel.threshold = o_.selection.threshold * dmax;
    if (o_.selection.mode == CornerSelection::Mode::TopN) level_sel.threshold = 0.0;
    std::vector<cv::KeyPoint> out;
    for (int n = 1; n + 1 < L; ++n) {
      level_sel.border = border(sigma[n] / f[n]);
      level_sel.size = static_cast<float>(2.0 * o_.region_scale * sigma[n]);
      for (cv::KeyPoint k : select_corners(D[n], level_sel)) {
        k.pt *= static_cast<float>(f[n]);
        const float v = log_at(n, k.pt);
        if (v > o_.log_threshold && v > log_at(n - 1, k.pt) && v > log_at(n + 1, k.pt)) {
          k.octave = n;
          out.push_back(k);
        }
      }
    }
    if (o_.selection.mode == CornerSelection::Mode::TopN && static_cast<int>(out.size()) > o_.selection.top_n) {
      canonical_order(out);
      out.resize(static_cast<size_t>(o_.selection.top_n));
    }
    return out;
  }
  bool provides_scale() const override { return true; }
  bool provides_orientation() const override { return false; }

 private:
  static int border(double s) { return static_cast<int>(std::ceil(3.0 * s)) + 1; }
  HessianLaplaceOptions o_;
};

}  // namespace

void register_hessian_laplace(Registry& r) {
  ComponentInfo info;
  info.name = "hessian-laplace";
  info.doc = "maxima of the scale-normalised Hessian determinant, scale chosen by the Laplacian-of-Gaussian (native)";
  info.origin = "native";
  info.extra["provides_scale"] = true;
  info.extra["provides_orientation"] = false;
  info.params = hessian_laplace_params().schema();
  info.check = check_corner_selection_params;
  r.add<Detector2D>(info, [](const ParamSet& p) {
    return std::make_unique<HessianLaplace>(hessian_laplace_params().decode(p));
  });
}

}  // namespace fb

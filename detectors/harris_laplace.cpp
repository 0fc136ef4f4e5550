// `harris-laplace`: scale-adapted Harris corners with Laplacian scale selection.
//
// K. Mikolajczyk and C. Schmid, "Scale & affine invariant interest point
// detectors", IJCV 60(1), 2004, section 3.2 (and "Indexing based on scale
// invariant interest points", ICCV 2001): on integration scales
// sigma_n = sigma_0 * xi^n, with derivative scale sigma_d = s * sigma_n, compute
// the scale-normalised Harris measure (harris_response) and keep its
// 8-neighbourhood spatial maxima; a maximum at level n is kept when the
// scale-normalised Laplacian-of-Gaussian |sigma_n^2 (Lxx + Lyy)| at that point is
// larger than at levels n-1 and n+1 and above log_threshold (so the first and
// last levels only serve as neighbours). This is the paper's non-iterative
// variant (no iterative refinement of location and scale).
//
// Keypoint size = 2 * region_scale * sigma_n, like `harris` (2 * 3 * sigma_i),
// so both detectors describe the same region at the same scale. Corner
// thresholds apply to R over all levels (relative: to the maximum over levels;
// top-n: the n strongest over levels).
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "detectors/corner_selection.hpp"
#include "detectors/detector2d.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

struct HarrisLaplaceOptions {
  double sigma_0 = 1.5;
  double scale_step = 1.4;
  int levels = 8;
  double derivative_ratio = 0.7;
  double alpha = 0.04;
  double region_scale = 3.0;
  double log_threshold = 0.01;
  CornerSelection selection;
};

const ParamBinding<HarrisLaplaceOptions>& harris_laplace_params() {
  using O = HarrisLaplaceOptions;
  static const auto b =
      ParamBinding<O>()
          .number("sigma_0", &O::sigma_0, 0.5, 10.0, "first integration scale (px)")
          .number("scale_step", &O::scale_step, 1.05, 2.0, "ratio xi of successive integration scales")
          .integer("levels", &O::levels, 3, 30,
                   "number of integration scales (the first and last only as LoG neighbours)")
          .number("derivative_ratio", &O::derivative_ratio, 0.3, 1.0, "s = sigma_d / sigma_i")
          .number("alpha", &O::alpha, 0.04, 0.06, "alpha in R = det(A) - alpha trace(A)^2")
          .number("region_scale", &O::region_scale, 0.5, 10.0, "keypoint diameter = 2 * region_scale * sigma_n (px)")
          .number("log_threshold", &O::log_threshold, 0.0, 10.0,
                  "minimum |sigma^2 LoG| at the selected scale ([0, 1] intensities)")
          .nest(&O::selection, corner_selection_params());
  return b;
}

class HarrisLaplace final : public Detector2D {
 public:
  explicit HarrisLaplace(HarrisLaplaceOptions o) : o_(o) {}

  std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const override {
    thread_local cv::Mat img;  // this thread's, reused (as the planes below)
    gray8.convertTo(img, CV_32F, 1.0 / 255.0);
    // Coarse scales are computed on a pyrDown pyramid: level n uses octave k
    // with sigma_n / 2^k >= 2.5 px (measured: 1.6 px loses 0.05 of repeatability
    // under scale changes against full resolution, 2.5 px about 0.03), from which the pyramid's own smoothing
    // (sigma 1 px per pyrDown, in the finer grid) is subtracted in quadrature.
    // Scale-normalised R and LoG are dimensionless, so levels stay comparable.
    std::vector<cv::Mat> pyr{img};
    std::vector<double> pre{0.0};  // smoothing already in octave k, in its pixels
    const int L = o_.levels;
    std::vector<double> sigma(L);
    std::vector<int> oct(L);
    // This thread's per-level planes, kept from call to call (reallocated
    // only when a level's size changes): steady-state calls allocate no
    // response or Laplacian plane.
    thread_local std::vector<cv::Mat> R, log;
    thread_local cv::Mat g, lap;
    if (static_cast<int>(R.size()) < L) {
      R.resize(L);
      log.resize(L);
    }
    double rmax = 0;
    for (int n = 0; n < L; ++n) {
      sigma[n] = o_.sigma_0 * std::pow(o_.scale_step, n);
      int k = 0;
      while (sigma[n] / std::pow(2.0, k + 1) >= 2.5 && std::min(pyr.back().rows, pyr.back().cols) >= 64) {
        ++k;
        if (static_cast<int>(pyr.size()) <= k) {
          cv::Mat d;
          cv::pyrDown(pyr.back(), d);
          pyr.push_back(d);
          pre.push_back(std::sqrt(pre.back() * pre.back() / 4.0 + 0.25));
        }
      }
      oct[n] = k;
      const double f = std::pow(2.0, k);
      auto eff = [&](double s) { return std::sqrt(std::max(0.25, s * s - pre[k] * pre[k])); };
      const double si = sigma[n] / f, sd = o_.derivative_ratio * sigma[n] / f;
      harris_response(pyr[k], eff(sd), si, o_.alpha, R[n]);
      // The response must be normalised with the nominal derivative scale.
      R[n] *= static_cast<float>(std::pow(sd / eff(sd), 4));
      cv::GaussianBlur(pyr[k], g, cv::Size(0, 0), eff(si), eff(si), cv::BORDER_REFLECT_101);
      cv::Laplacian(g, lap, CV_32F, 1, 1.0, 0.0, cv::BORDER_REFLECT_101);
      log[n] = cv::abs(lap) * (si * si);
      const int b = border(si);
      if (R[n].rows > 2 * b && R[n].cols > 2 * b) {
        double mx = 0;
        cv::minMaxLoc(R[n](cv::Rect(b, b, R[n].cols - 2 * b, R[n].rows - 2 * b)), nullptr, &mx);
        rmax = std::max(rmax, mx);
      }
    }
    auto log_at = [&](int n, double x, double y) {
      const double f = std::pow(2.0, oct[n]);
      const cv::Mat& m = log[n];
      const int xi = std::min(m.cols - 1, std::max(0, static_cast<int>(std::lround(x / f))));
      const int yi = std::min(m.rows - 1, std::max(0, static_cast<int>(std::lround(y / f))));
      return m.at<float>(yi, xi);
    };
    CornerSelection per_level = o_.selection;
    per_level.mode = CornerSelection::Mode::Absolute;
    per_level.threshold = o_.selection.mode == CornerSelection::Mode::Absolute   ? o_.selection.threshold
                          : o_.selection.mode == CornerSelection::Mode::Relative ? o_.selection.threshold * rmax
                                                                                 : 0.0;
    std::vector<cv::KeyPoint> out;
    for (int n = 1; n + 1 < L; ++n) {
      const double f = std::pow(2.0, oct[n]);
      per_level.border = border(sigma[n] / f);
      per_level.size = static_cast<float>(2.0 * o_.region_scale * sigma[n]);
      for (auto k : select_corners(R[n], per_level)) {
        k.pt *= static_cast<float>(f);
        const float v = log_at(n, k.pt.x, k.pt.y);
        if (v > o_.log_threshold && v > log_at(n - 1, k.pt.x, k.pt.y) && v > log_at(n + 1, k.pt.x, k.pt.y)) {
          k.octave = n;
          out.push_back(k);
        }
      }
    }
    if (o_.selection.mode == CornerSelection::Mode::TopN && static_cast<int>(out.size()) > o_.selection.top_n) {
      canonical_order(out);  // response descending, deterministic ties
      out.resize(static_cast<size_t>(o_.selection.top_n));
    }
    return out;
  }
  bool provides_scale() const override { return true; }
  bool provides_orientation() const override { return false; }

 private:
  static int border(double sigma) { return static_cast<int>(std::ceil(3.0 * sigma)) + 1; }
  HarrisLaplaceOptions o_;
};

}  // namespace

void register_harris_laplace(Registry& r) {
  ComponentInfo info;
  info.name = "harris-laplace";
  info.doc = "scale-adapted Harris corners, scale chosen by the Laplacian-of-Gaussian maximum (native)";
  info.origin = "native";
  info.extra["provides_scale"] = true;
  info.extra["provides_orientation"] = false;
  info.params = harris_laplace_params().schema();
  info.check = check_corner_selection_params;
  r.add<Detector2D>(info, [](const ParamSet& p) {
    HarrisLaplaceOptions o = harris_laplace_params().decode(p);
    o.selection.border = 1;
    o.selection.size = 1.f;
    return std::make_unique<HarrisLaplace>(o);
  });
}

}  // namespace fb

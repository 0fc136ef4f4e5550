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
    thread_local std::vector<cv::Mat> coarse;  // this thread's pyrDown planes, reused
    std::vector<double> pre{0.0};              // smoothing already in octave k, in its pixels
    const int L = o_.levels;
    std::vector<double> sigma(L);
    std::vector<int> oct(L);
    // This thread's per-level planes, kept from call to call (reallocated
    // only when a level's size changes): steady-state calls allocate no
    // response or Laplacian plane.
    thread_local std::vector<cv::Mat> R, log;
    thread_local std::vector<std::vector<cv::KeyPoint>> cand;  // per level, in level-0 pixels
    thread_local std::vector<std::vector<unsigned char>> need;
    if (static_cast<int>(R.size()) < L) {
      R.resize(L);
      log.resize(L);
      need.resize(L);
    }
    cand.resize(L);
    std::vector<double> si_of(L), eff_si(L);
    double rmax = 0;
    for (int n = 0; n < L; ++n) {
      sigma[n] = o_.sigma_0 * std::pow(o_.scale_step, n);
      int k = 0;
      while (sigma[n] / std::pow(2.0, k + 1) >= 2.5 && std::min(pyr.back().rows, pyr.back().cols) >= 64) {
        ++k;
        if (static_cast<int>(pyr.size()) <= k) {
          if (coarse.size() < pyr.size()) coarse.resize(pyr.size());
          cv::pyrDown(pyr.back(), coarse[pyr.size() - 1]);
          pyr.push_back(coarse[pyr.size() - 1]);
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
      si_of[n] = si;
      eff_si[n] = eff(si);
      const int b = border(si);
      if (R[n].rows > 2 * b && R[n].cols > 2 * b) {
        double mx = 0;
        cv::minMaxLoc(R[n](cv::Rect(b, b, R[n].cols - 2 * b, R[n].rows - 2 * b)), nullptr, &mx);
        rmax = std::max(rmax, mx);
      }
    }
    // The pixel of level n's grid where the Laplacian of a point is read.
    auto grid_at = [&](int n, const cv::Point2f& p) {
      const double f = std::pow(2.0, oct[n]);
      const cv::Size sz = pyr[oct[n]].size();
      return cv::Point(std::min(sz.width - 1, std::max(0, static_cast<int>(std::lround(p.x / f)))),
                       std::min(sz.height - 1, std::max(0, static_cast<int>(std::lround(p.y / f)))));
    };
    auto log_at = [&](int n, const cv::Point2f& p) {
      const cv::Point q = grid_at(n, p);
      return log[n].at<float>(q.y, q.x);
    };
    CornerSelection per_level = o_.selection;
    per_level.mode = CornerSelection::Mode::Absolute;
    per_level.threshold = o_.selection.mode == CornerSelection::Mode::Absolute   ? o_.selection.threshold
                          : o_.selection.mode == CornerSelection::Mode::Relative ? o_.selection.threshold * rmax
                                                                                 : 0.0;
    for (int n = 1; n + 1 < L; ++n) {
      const double f = std::pow(2.0, oct[n]);
      per_level.border = border(sigma[n] / f);
      per_level.size = static_cast<float>(2.0 * o_.region_scale * sigma[n]);
      cand[n] = select_corners(R[n], per_level);
      for (auto& k : cand[n]) k.pt *= static_cast<float>(f);
    }
    // The scale-normalised Laplacian |si^2 (Lxx + Lyy)| of G(si) * I is read
    // only at the candidates of a level and of its two neighbours, so it is
    // computed only in the kCell x kCell cells of each level's grid that hold
    // such a point (with the same values as over the whole plane).
    constexpr int kCell = 32;
    for (int n = 0; n < L; ++n) {
      const cv::Mat& img_k = pyr[oct[n]];
      const int gx = (img_k.cols + kCell - 1) / kCell, gy = (img_k.rows + kCell - 1) / kCell;
      need[n].assign(static_cast<size_t>(gx) * gy, 0);
      for (int m = std::max(1, n - 1); m <= std::min(L - 2, n + 1); ++m)
        for (const auto& k : cand[m]) {
          const cv::Point q = grid_at(n, k.pt);
          need[n][static_cast<size_t>(q.y / kCell) * gx + q.x / kCell] = 1;
        }
      laplacian_in_cells(img_k, eff_si[n], si_of[n] * si_of[n], need[n], kCell, log[n]);
    }
    std::vector<cv::KeyPoint> out;
    for (int n = 1; n + 1 < L; ++n)
      for (const auto& k : cand[n]) {
        const float v = log_at(n, k.pt);
        if (v > o_.log_threshold && v > log_at(n - 1, k.pt) && v > log_at(n + 1, k.pt)) {
          out.push_back(k);
          out.back().octave = n;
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

void laplacian_in_cells(const cv::Mat& img01, double blur, double scale, const std::vector<unsigned char>& need,
                        int cell, cv::Mat& log) {
  // A cell's GaussianBlur filters an ROI of the image (the cell and a one-
  // pixel ring for the Laplacian's 3x3 stencil) and so reads the image beyond
  // it, extrapolating only at the true image border; OpenCV's separable and
  // 3x3 filters compute each pixel by the same sums wherever it lies in the
  // plane, so a cell's values are those of filtering the whole plane
  // (HarrisLaplace.LaplacianInCellsIsThatOfTheWholePlane checks it bit for bit).
  thread_local cv::Mat g, lap, val;
  log.create(img01.size(), CV_32F);
  const int gx = (img01.cols + cell - 1) / cell, gy = (img01.rows + cell - 1) / cell;
  const cv::Rect whole(0, 0, img01.cols, img01.rows);
  for (int cy = 0; cy < gy; ++cy)
    for (int cx = 0; cx < gx; ++cx) {
      if (!need[static_cast<size_t>(cy) * gx + cx]) continue;
      const cv::Rect c = cv::Rect(cx * cell, cy * cell, cell, cell) & whole;
      const cv::Rect e = cv::Rect(c.x - 1, c.y - 1, c.width + 2, c.height + 2) & whole;
      cv::GaussianBlur(img01(e), g, cv::Size(0, 0), blur, blur, cv::BORDER_REFLECT_101);
      cv::Laplacian(g, lap, CV_32F, 1, 1.0, 0.0, cv::BORDER_REFLECT_101);
      val = cv::abs(lap(cv::Rect(c.x - e.x, c.y - e.y, c.width, c.height))) * scale;
      val.copyTo(log(c));
    }
}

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

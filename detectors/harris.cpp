// `harris`: native Harris & Stephens corner detector with Gaussian windows.
//
// C. Harris and M. Stephens, "A combined corner and edge detector", Alvey
// Vision Conference, 1988; as presented in C. Schmid's "Instance-level
// recognition" slides (seed 001): gradients by Gaussian derivatives of scale
// sigma_d, the second-moment matrix
//   A = G(sigma_i) * [Ix^2  IxIy; IxIy  Iy^2],
// and the cornerness R = det(A) - alpha * trace(A)^2, alpha in [0.04, 0.06].
// Corners are 8-neighbourhood maxima of R above a threshold (absolute,
// relative to the maximum, or the top N), optionally refined to subpixel.
//
// Conventions: intensities are scaled to [0, 1] and derivatives are
// scale-normalised (multiplied by sigma_d), so absolute thresholds do not
// depend on the bit depth or on sigma_d. Harris has no scale: every keypoint
// gets the fixed diameter 2 * region_scale * sigma_i (the extent of the
// integration window), which the region-overlap repeatability uses.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "detectors/corner_selection.hpp"
#include "detectors/detector2d.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

struct HarrisOptions {
  double sigma_d = 1.0;
  double sigma_i = 2.0;
  double alpha = 0.04;
  double region_scale = 3.0;
  CornerSelection selection;
};

// The defaults above; ranges (inclusive) and docs here, once.
const ParamBinding<HarrisOptions>& harris_params() {
  static const auto b =
      ParamBinding<HarrisOptions>()
          .number("sigma_d", &HarrisOptions::sigma_d, 0.3, 10.0, "derivative scale sigma_d (px)")
          .number("sigma_i", &HarrisOptions::sigma_i, 0.5, 20.0,
                  "integration scale sigma_i of the Gaussian window (px)")
          .number("alpha", &HarrisOptions::alpha, 0.04, 0.06, "alpha in R = det(A) - alpha trace(A)^2")
          .number("region_scale", &HarrisOptions::region_scale, 0.5, 10.0,
                  "keypoint diameter = 2 * region_scale * sigma_i (px)")
          .nest(&HarrisOptions::selection, corner_selection_params());
  return b;
}

// Correlation kernel of the first Gaussian derivative, normalised so that it
// returns exactly 1 on the ramp I(x) = x.
cv::Mat derivative_kernel(double sigma, int r) {
  cv::Mat k(2 * r + 1, 1, CV_32F);
  double moment = 0;
  for (int i = -r; i <= r; ++i) {
    const double v = i * std::exp(-0.5 * i * i / (sigma * sigma));
    k.at<float>(i + r) = static_cast<float>(v);
    moment += v * i;
  }
  k /= moment;
  return k;
}

cv::Mat smoothing_kernel(double sigma, int r) {
  cv::Mat k(2 * r + 1, 1, CV_32F);
  double sum = 0;
  for (int i = -r; i <= r; ++i) {
    const double v = std::exp(-0.5 * i * i / (sigma * sigma));
    k.at<float>(i + r) = static_cast<float>(v);
    sum += v;
  }
  k /= sum;
  return k;
}

}  // namespace

cv::Mat harris_response(const cv::Mat& img, double sigma_d, double sigma_i, double alpha) {
  cv::Mat R;
  harris_response(img, sigma_d, sigma_i, alpha, R);
  return R;
}

void harris_response(const cv::Mat& img, double sigma_d, double sigma_i, double alpha, cv::Mat& R) {
  expects(img.type() == CV_32F, "harris_response: the image is not CV_32F");
  const int rd = std::max(1, static_cast<int>(std::ceil(3.0 * sigma_d)));
  cv::Mat kd = derivative_kernel(sigma_d, rd), kg = smoothing_kernel(sigma_d, rd);
  kd *= static_cast<float>(sigma_d);  // scale normalisation
  const cv::Mat ki = smoothing_kernel(sigma_i, std::max(1, static_cast<int>(std::ceil(3.0 * sigma_i))));
  R.create(img.size(), CV_32F);
  // Horizontal strips with a halo of the integration radius keep the working
  // set in cache. Filtering an ROI reads the parent image beyond it (OpenCV
  // extrapolates only at the true image border), so the derivatives of the
  // strip and its halo rows are those of the whole image, and the integration
  // smooths only the strip's own rows (an ROI of the product planes, reading
  // their halo rows from the parent): the result is the same as filtering the
  // whole image at once, with no smoothing spent on halo rows.
  // The strips' three planes (the products, the derivatives' planes reused
  // for two of them) are kept within ~768 KiB, so that they stay in a core's
  // L2 cache at every width (at 1280 px, five planes of 60 rows did not:
  // 1.2x cornerHarris's time there); at least 48 rows, so that the halo is a
  // small part of each strip.
  const int ri = ki.rows / 2;
  const int strip = std::max({48, 4 * ri, (768 << 10) / (12 * std::max(1, img.cols)) - 2 * ri});
  // The strips' planes: this thread's scratch, kept from call to call and
  // allocated once at the tallest strip's height; each strip uses headers of
  // its own height on that memory (not ROIs: a ROI would let the filters read
  // the rows below it instead of extrapolating at the strip's end). Strips of
  // different heights no longer reallocate the planes (they did twice per
  // call, and each new plane was faulted in again).
  thread_local cv::Mat pxx, pxy, pyy;
  const int hmax = std::min(img.rows, strip + 2 * ri);
  for (cv::Mat* m : {&pxx, &pxy, &pyy}) m->create(hmax, img.cols, CV_32F);
  const float a32 = static_cast<float>(alpha);
  for (int y0 = 0; y0 < img.rows; y0 += strip) {
    const int y1 = std::min(img.rows, y0 + strip);
    const int h0 = std::max(0, y0 - ri), h1 = std::min(img.rows, y1 + ri);
    const cv::Mat src = img.rowRange(h0, h1);
    auto plane = [&](cv::Mat& m) { return cv::Mat(h1 - h0, img.cols, CV_32F, m.data, m.step); };
    cv::Mat xx = plane(pxx), xy = plane(pxy), yy = plane(pyy);
    // Ix into xx, Iy into yy, then the products in place: Ix^2, IxIy, Iy^2.
    cv::sepFilter2D(src, xx, CV_32F, kd, kg, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    cv::sepFilter2D(src, yy, CV_32F, kg, kd, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    for (int y = 0; y < xx.rows; ++y) {
      float* a = xx.ptr<float>(y);
      float* b = xy.ptr<float>(y);
      float* c = yy.ptr<float>(y);
      for (int x = 0; x < xx.cols; ++x) {
        const float px = a[x], py = c[x];
        a[x] = px * px;
        b[x] = px * py;
        c[x] = py * py;
      }
    }
    const cv::Range own(y0 - h0, y1 - h0);  // the strip's rows in its planes
    cv::sepFilter2D(xx.rowRange(own), xx.rowRange(own), CV_32F, ki, ki, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    cv::sepFilter2D(xy.rowRange(own), xy.rowRange(own), CV_32F, ki, ki, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    cv::sepFilter2D(yy.rowRange(own), yy.rowRange(own), CV_32F, ki, ki, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    for (int y = y0; y < y1; ++y) {
      const float* a = xx.ptr<float>(y - h0);
      const float* b = xy.ptr<float>(y - h0);
      const float* c = yy.ptr<float>(y - h0);
      float* r = R.ptr<float>(y);
      for (int x = 0; x < img.cols; ++x) {
        const float tr = a[x] + c[x];
        r[x] = a[x] * c[x] - b[x] * b[x] - a32 * tr * tr;
      }
    }
  }
}

namespace {

class Harris final : public Detector2D {
 public:
  explicit Harris(HarrisOptions o) : o_(o) {}
  std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const override {
    // This thread's image and response planes, reused by its next call.
    thread_local cv::Mat img, R;
    gray8.convertTo(img, CV_32F, 1.0 / 255.0);
    harris_response(img, o_.sigma_d, o_.sigma_i, o_.alpha, R);
    return select_corners(R, o_.selection);
  }
  bool provides_scale() const override { return false; }
  bool provides_orientation() const override { return false; }

 private:
  HarrisOptions o_;
};

}  // namespace

void register_harris(Registry& r) {
  ComponentInfo info;
  info.name = "harris";
  info.doc = "Harris & Stephens corners with Gaussian derivative and integration windows (native)";
  info.origin = "native";
  info.params = harris_params().schema();
  info.check = check_corner_selection_params;
  r.add<Detector2D>(info, [](const ParamSet& p) {
    HarrisOptions o = harris_params().decode(p);
    o.selection.border = static_cast<int>(std::ceil(3.0 * std::max(o.sigma_d, o.sigma_i))) + 1;
    o.selection.size = static_cast<float>(2.0 * o.region_scale * o.sigma_i);
    return std::make_unique<Harris>(o);
  });
}

}  // namespace fb

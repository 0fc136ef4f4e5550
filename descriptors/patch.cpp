// `ssd` and `zncc`: patch descriptors, after C. Schmid's "Instance-level
// recognition" slides (seed 001): compare the N x N neighbourhoods of two
// interest points by the sum of squared differences,
//   SSD = sum (I1 - I2)^2,
// or by the zero-mean normalised cross-correlation,
//   ZNCC = sum (I1 - m1)(I2 - m2) / (N^2 s1 s2)  in [-1, 1],
// which is invariant to affine intensity changes a I + b (a > 0).
//
// The patch is sampled (bilinearly) in the keypoint's frame: its side is
// support * size (size = the keypoint's diameter), rotated by the keypoint's
// orientation when the detector gives one (angle >= 0) and `orientation` is
// on, axis-aligned otherwise; detectors without scale report a fixed size, so
// their patches have a fixed size. Samples come from the image smoothed to
// about half the sample spacing (a Gaussian octave pyramid), so large patches
// do not alias.
//
// Descriptors: SSD keeps raw intensities (the matcher's squared L2 distance is
// the SSD); ZNCC stores (I - m) / ||I - m||, so that ||a - b||^2 = 2 - 2 ZNCC
// and a Euclidean matcher ranks by ZNCC. A patch with zero variance has no
// ZNCC: it is removed and counted in rejected_flat, never divided by zero.
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "descriptors/descriptor2d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

struct PatchOptions {
  int n = 11;
  double support = 2.0;
  bool orientation = true;
  bool zncc = false;  // not a parameter: ssd or zncc
};

const ParamBinding<PatchOptions>& patch_params() {
  using O = PatchOptions;
  static const auto b =
      ParamBinding<O>()
          .integer("patch_size", &O::n, 3, 64, "samples per patch side (N of the N x N patch)")
          .number("support", &O::support, 0.25, 8.0, "patch side / keypoint diameter")
          .flag("orientation", &O::orientation, "rotate the patch by the keypoint's orientation when it has one");
  return b;
}

class PatchDescriptor final : public Descriptor2D {
 public:
  explicit PatchDescriptor(PatchOptions o) : o_(o) {}

  Described describe(const cv::Mat& gray8, const std::vector<cv::KeyPoint>& kps) const override {
    // Pyramid of smoothings: level k has sigma 2^(k-1) (level 0: the image).
    // The planes are this thread's, kept from call to call (reallocated only
    // when the image size changes): steady-state calls allocate none.
    thread_local std::vector<cv::Mat> levels;
    size_t n_levels = 1;
    if (levels.empty()) levels.resize(1);
    gray8.convertTo(levels[0], CV_32F);
    const cv::Mat f = levels[0];  // a header: levels may grow below
    double max_spacing = 0;
    for (const auto& k : kps) max_spacing = std::max(max_spacing, o_.support * k.size / o_.n);
    for (double sigma = 1.0; sigma <= 0.5 * max_spacing + 1e-9; sigma *= 2) {
      if (levels.size() <= n_levels) levels.resize(n_levels + 1);
      cv::GaussianBlur(f, levels[n_levels], cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT_101);
      ++n_levels;
    }
    Described out;
    out.descriptors.create(0, o_.n * o_.n, CV_32F);
    std::vector<float> buf(static_cast<size_t>(o_.n) * o_.n);
    cv::Mat rows(static_cast<int>(kps.size()), o_.n * o_.n, CV_32F);
    int kept = 0;
    for (const auto& k : kps) {
      const double spacing = o_.support * k.size / o_.n;
      // Smoothing wanted: sigma ~ spacing / 2; take the largest level not above it.
      int level = 0;
      for (double s = 1.0; level + 1 < static_cast<int>(n_levels) && s <= 0.5 * spacing; s *= 2) ++level;
      const cv::Mat& img = levels[level];
      const double a = (o_.orientation && k.angle >= 0) ? k.angle * CV_PI / 180.0 : 0.0;
      const double ca = std::cos(a) * spacing, sa = std::sin(a) * spacing;
      const double half = 0.5 * (o_.n - 1);
      bool inside = true;
      for (int v = 0; v < o_.n && inside; ++v)
        for (int u = 0; u < o_.n; ++u) {
          const double du = u - half, dv = v - half;
          const double x = k.pt.x + ca * du - sa * dv, y = k.pt.y + sa * du + ca * dv;
          if (x < 0 || y < 0 || x > img.cols - 1.001 || y > img.rows - 1.001) {
            inside = false;
            break;
          }
          const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
          const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
          const float* r0 = img.ptr<float>(y0) + x0;
          const float* r1 = img.ptr<float>(y0 + 1) + x0;
          buf[v * o_.n + u] = (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
        }
      if (!inside) {
        ++out.rejected_border;
        continue;
      }
      float* row = rows.ptr<float>(kept);
      if (o_.zncc) {
        double mean = 0;
        for (float x : buf) mean += x;
        mean /= buf.size();
        double ss = 0;
        for (float x : buf) ss += (x - mean) * (x - mean);
        // Flat: standard deviation below 1e-3 gray levels (bilinear rounding of a constant patch).
        if (ss <= 1e-6 * buf.size()) {
          ++out.rejected_flat;
          continue;
        }
        const double inv = 1.0 / std::sqrt(ss);
        for (size_t i = 0; i < buf.size(); ++i) row[i] = static_cast<float>((buf[i] - mean) * inv);
      } else {
        std::copy(buf.begin(), buf.end(), row);
      }
      out.keypoints.push_back(k);
      ++kept;
    }
    out.descriptors = rows.rowRange(0, kept).clone();
    return out;
  }
  DistanceType distance() const override { return DistanceType::L2; }
  // SSD: an RMS difference of 20 gray levels per sample; ZNCC: ZNCC = 0.5
  // (||a - b||^2 = 2 - 2 ZNCC = 1), the practical threshold of the seed's slides.
  double default_threshold() const override { return o_.zncc ? 1.0 : 20.0 * o_.n; }

 private:
  PatchOptions o_;
};

void add(Registry& r, const std::string& name, const std::string& doc, bool zncc) {
  ComponentInfo i;
  i.name = name;
  i.doc = doc;
  i.origin = "native";
  i.params = patch_params().schema();
  i.extra["distance"] = "L2";
  r.add<Descriptor2D>(i, [zncc](const ParamSet& p) {
    PatchOptions o = patch_params().decode(p);
    o.zncc = zncc;
    return std::make_unique<PatchDescriptor>(o);
  });
}

}  // namespace

void register_patch_descriptors(Registry& r) {
  add(r, "ssd", "raw N x N intensity patch in the keypoint frame; squared L2 distance = SSD (native)", false);
  add(r, "zncc", "zero-mean, unit-norm N x N patch; ||a-b||^2 = 2 - 2 ZNCC (native)", true);
}

}  // namespace fb

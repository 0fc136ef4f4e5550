// Gray-level edge peers from OpenCV, on cv::COLOR_BGR2GRAY of the input:
//  - canny.opencv: cv::Canny (J. Canny, "A computational approach to edge
//    detection", PAMI 8(6), 1986) on the 3x3 Sobel gradient with the L2 norm,
//    after an optional Gaussian pre-smoothing of width `sigma`;
//  - sobel.opencv: the 3x3 cv::Sobel gradient magnitude, non-maximum
//    suppression along the gradient and a threshold (optional hysteresis).
// Thresholds are in gray levels per pixel: cv::Sobel's 3x3 masks return 8x
// the slope of a ramp, so they are scaled by 8 (Canny) or the gradient by 1/8.
// Canny's points lie at pixel centres (no subpixel step in OpenCV).
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "detectors/edge2d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

cv::Mat gray_of(const cv::Mat& bgr8) {
  cv::Mat g;
  cv::cvtColor(bgr8, g, cv::COLOR_BGR2GRAY);
  return g;
}

void sobel8(const cv::Mat& g, cv::Mat& gx, cv::Mat& gy, cv::Mat& mag) {
  cv::Sobel(g, gx, CV_32F, 1, 0, 3, 1.0 / 8, 0, cv::BORDER_REFLECT_101);
  cv::Sobel(g, gy, CV_32F, 0, 1, 3, 1.0 / 8, 0, cv::BORDER_REFLECT_101);
  cv::magnitude(gx, gy, mag);
}

// The 3x3 Sobel sums (8x sobel8's gradient; integers below 2^11) on the
// one-pixel frame of the image with BORDER_REFLECT_101, written into dx, dy,
// computed directly: the frame is 2 (W + H) pixels, and the eight cv::Sobel
// calls on its strips this replaced cost ~10 % of a 512^2 call in filter set-up.
// The same integers as cv::Sobel (CV_16S, ksize 3): the masks' sums are exact.
void sobel16_frame(const cv::Mat& g, cv::Mat& dx, cv::Mat& dy) {
  const int W = g.cols, H = g.rows;
  if (W < 3 || H < 3) {
    cv::Sobel(g, dx, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REFLECT_101);
    cv::Sobel(g, dy, CV_16S, 0, 1, 3, 1, 0, cv::BORDER_REFLECT_101);
    return;
  }
  // BORDER_REFLECT_101 of an index one outside: -1 -> 1, n -> n - 2.
  const auto rx = [W](int i) { return i < 0 ? -i : (i >= W ? 2 * W - 2 - i : i); };
  const auto ry = [H](int i) { return i < 0 ? -i : (i >= H ? 2 * H - 2 - i : i); };
  const auto put = [&](int x, int y) {
    const uchar* u = g.ptr<uchar>(ry(y - 1));
    const uchar* c = g.ptr<uchar>(y);
    const uchar* d = g.ptr<uchar>(ry(y + 1));
    const int l = rx(x - 1), r = rx(x + 1);
    dx.at<short>(y, x) = static_cast<short>((u[r] - u[l]) + 2 * (c[r] - c[l]) + (d[r] - d[l]));
    dy.at<short>(y, x) = static_cast<short>((d[l] - u[l]) + 2 * (d[x] - u[x]) + (d[r] - u[r]));
  };
  for (int x = 0; x < W; ++x) put(x, 0), put(x, H - 1);
  for (int y = 1; y + 1 < H; ++y) put(0, y), put(W - 1, y);
}

// The orientation of the edge normal (a, b) folded into (-pi/2, pi/2]: the
// atan2 of the direction modulo pi is atan(b / a) (pi/2 where a = 0), here by
// Cephes' atanf (S. L. Moshier, Cephes Math Library: the argument reduced to
// |t| <= tan(pi/8) around 0, pi/4 or pi/2, then a degree-9 odd polynomial;
// peak relative error 1.9e-7, within 3e-7 rad of std::atan2 after the fold,
// test CannyOpenCv.SameAsCannyOnTheImageWithItsOwnGradient). About 5x
// cheaper than glibc's atan2f, which was ~10 % of a 512^2 call.
float normal_angle(int a, int b) {
  if (a == 0) return b == 0 ? 0.f : float(M_PI) / 2;
  const float t = static_cast<float>(b) / static_cast<float>(a);
  const float u = std::fabs(t);
  float base = 0, r = u;
  if (u > 2.414213562373095f) {  // tan(3 pi / 8)
    base = float(M_PI) / 2;
    r = -1.f / u;
  } else if (u > 0.4142135623730950f) {  // tan(pi / 8)
    base = float(M_PI) / 4;
    r = (u - 1.f) / (u + 1.f);
  }
  const float z = r * r;
  const float at =
      base + (((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z - 3.33329491539e-1f) * z * r +
      r;
  // atan(u) = pi/2 only for u = inf (a = 0, handled above); b / a < 0 folds to -at.
  return t < 0 ? -at : at;
}

class Canny final : public Edge2D {
 public:
  Canny(double sigma, double low, double high) : sigma_(sigma), low_(low), high_(high) {}
  bool uses_color() const override { return false; }
  EdgeMap find(const cv::Mat& bgr8, const EdgeRequest& want) const override {
    thread_local cv::Mat g, dx, dy, keep_map, keep_gradient;  // this thread's planes, reused
    cv::cvtColor(bgr8, g, cv::COLOR_BGR2GRAY);
    if (sigma_ > 0) cv::GaussianBlur(g, g, cv::Size(0, 0), sigma_, sigma_, cv::BORDER_REFLECT_101);
    EdgeMap e;
    // One 3x3 Sobel for both: cv::Canny on the derivatives it would compute
    // itself (CV_16S, BORDER_REPLICATE: the same edges as cv::Canny on the
    // image), and the reported gradient from the same integers, exactly: the
    // sums are integers below 2^11, so dx / 8 is what cv::Sobel in CV_32F with
    // scale 1/8 returns, and sqrt(dx^2 + dy^2) / 8 (the squares' sum is exact
    // in float) is cv::magnitude of those. On the one-pixel frame the gradient's
    // BORDER_REFLECT_101 differs: those sums are recomputed after cv::Canny
    // has used dx, dy. The orientation is computed at edge points only, and so
    // is the strength when the caller has not asked for the whole plane.
    // cv::spatialGradient: both 3x3 Sobel sums in one pass over g (the same
    // integers as two cv::Sobel calls in CV_16S).
    cv::spatialGradient(g, dx, dy, 3, cv::BORDER_REPLICATE);
    e.map = recycled_plane(keep_map, g.size(), CV_8U);
    cv::Canny(dx, dy, e.map, 8 * low_, 8 * high_, true);
    sobel16_frame(g, dx, dy);
    if (want.gradient) e.gradient = recycled_plane(keep_gradient, g.size(), CV_32F);
    // The points, sized once (the map's count) and written by index.
    e.points.resize(static_cast<size_t>(cv::countNonZero(e.map)));
    EdgePoint* out = e.points.data();
    const int W = g.cols, H = g.rows;  // locals: g is thread_local, read through TLS and reloaded after every store
    for (int y = 0; y < H; ++y) {
      const short* a = dx.ptr<short>(y);
      const short* b = dy.ptr<short>(y);
      float* s = nullptr;
      if (want.gradient) {
        // The plane's row while the row's dx, dy are in cache: (dx^2 + dy^2) /
        // 64, exact in float, and its square root, correctly rounded (sqrtps:
        // this file is compiled without errno, so the loop vectorises), the
        // same value as a point's strength below.
        s = e.gradient.ptr<float>(y);
        for (int x = 0; x < W; ++x) s[x] = std::sqrt(static_cast<float>(a[x] * a[x] + b[x] * b[x]) * (1.f / 64));
      }
      // The map eight bytes at a time (most are 0), its edge pixels (255) found
      // by the lowest set bit of the word.
      const uchar* m = e.map.ptr<uchar>(y);
      for (int x0 = 0; x0 < W; x0 += 8) {
        uint64_t word = 0;
        if (x0 + 8 <= W) std::memcpy(&word, m + x0, 8);  // one load
        else std::memcpy(&word, m + x0, static_cast<size_t>(W - x0));
        while (word != 0) {
          const int k = __builtin_ctzll(word) >> 3;
          word &= ~(uint64_t{0xff} << (8 * k));
          const int x = x0 + k;
          EdgePoint& p = *out++;
          p.pixel = {x, y};
          p.pt = cv::Point2f(static_cast<float>(x), static_cast<float>(y));
          p.strength = s ? s[x] : std::sqrt(static_cast<float>(a[x] * a[x] + b[x] * b[x]) * (1.f / 64));
          p.angle = normal_angle(a[x], b[x]);
        }
      }
    }
    return e;
  }

 private:
  double sigma_, low_, high_;
};

class Sobel final : public Edge2D {
 public:
  Sobel(double low, double high) : low_(low), high_(high) {}
  bool uses_color() const override { return false; }
  EdgeMap find(const cv::Mat& bgr8, const EdgeRequest&) const override {
    cv::Mat gx, gy, mag;
    sobel8(gray_of(bgr8), gx, gy, mag);
    return nms_edges(mag, gx, gy, low_, high_);
  }

 private:
  double low_, high_;
};

void check_high(const ParamSet& p, const std::string& path, const char* low, const char* high, bool zero_ok) {
  const double hi = p.get_double(high);
  if ((zero_ok && hi == 0)) return;
  if (hi <= p.get_double(low))
    throw InputError(path + "." + high, std::string(high) + " " + std::to_string(hi) + " must exceed " + low +
                                            (zero_ok ? " (or be 0 to disable hysteresis)" : ""));
}

struct CannyOptions {
  double sigma = 1.0;
  double low_threshold = 4.0;
  double high_threshold = 8.0;
};

const ParamBinding<CannyOptions>& canny_params() {
  using O = CannyOptions;
  static const auto b =
      ParamBinding<O>()
          .number("sigma", &O::sigma, 0.0, 8.0, "Gaussian pre-smoothing of the gray image (px; 0: none)")
          .number("low_threshold", &O::low_threshold, 0.0, 1000.0, "hysteresis low threshold (gray levels per px)")
          .number("high_threshold", &O::high_threshold, 0.0, 1000.0, "hysteresis high threshold (gray levels per px)");
  return b;
}

struct SobelOptions {
  double threshold = 4.0;
  double high_threshold = 0.0;
};

const ParamBinding<SobelOptions>& sobel_params() {
  using O = SobelOptions;
  static const auto b =
      ParamBinding<O>()
          .number("threshold", &O::threshold, 0.0, 1000.0, "minimum gradient magnitude (gray levels per px)")
          .number("high_threshold", &O::high_threshold, 0.0, 1000.0,
                  "hysteresis high threshold (0: off; else > threshold)");
  return b;
}

}  // namespace

void register_edges_opencv(Registry& r) {
  {
    ComponentInfo i;
    i.name = "canny.opencv";
    i.doc = "cv::Canny on the gray image (3x3 Sobel, L2 gradient), thresholds in gray levels per px";
    i.origin = "opencv";
    i.params = canny_params().schema();
    i.check = [](const ParamSet& p, const std::string& path) {
      check_high(p, path, "low_threshold", "high_threshold", false);
    };
    r.add<Edge2D>(i, [](const ParamSet& p) {
      const CannyOptions o = canny_params().decode(p);
      return std::make_unique<Canny>(o.sigma, o.low_threshold, o.high_threshold);
    });
  }
  {
    ComponentInfo i;
    i.name = "sobel.opencv";
    i.doc = "3x3 cv::Sobel gradient of the gray image, non-maximum suppression and threshold";
    i.origin = "opencv";
    i.params = sobel_params().schema();
    i.check = [](const ParamSet& p, const std::string& path) {
      check_high(p, path, "threshold", "high_threshold", true);
    };
    r.add<Edge2D>(i, [](const ParamSet& p) {
      const SobelOptions o = sobel_params().decode(p);
      return std::make_unique<Sobel>(o.threshold, o.high_threshold);
    });
  }
}

}  // namespace fb

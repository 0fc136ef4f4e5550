// cumani: colour edges as zero crossings of the directional derivative of the
// maximal squared local contrast.
//
// A. Cumani, "Edge detection in multispectral images", CVGIP: Graphical
// Models and Image Processing 53(1), 1991; as used by G. Bellaire, K. Talmi,
// E. Oezguer, A. Koschan, "Object recognition: obtaining 2-D reconstructions
// from color edges", IEEE SSIAI 1998 (section II).
//
// The image is a vector field f(x, y) = (B, G, R). With f_x, f_y the Gaussian
// derivatives of width `sigma` of every channel,
//   E = sum_c f_x f_x,   F = sum_c f_x f_y,   H = sum_c f_y f_y,
//   S(P; n) = E n1^2 + 2 F n1 n2 + H n2^2   (squared local contrast along n),
//   lambda  = (E + H)/2 + sqrt(((E - H)/2)^2 + F^2), n its eigenvector,
//   D_S     = E_x n1^3 + (E_y + 2 F_x) n1^2 n2 + (H_x + 2 F_y) n1 n2^2 + H_y n2^3,
// the derivative of S along n. An edge pixel is where D_S changes sign
// between a pixel and its 8-neighbour along n, with sqrt(lambda) at least
// `threshold` (optional hysteresis up to `high_threshold`).
//
// n is defined only up to sign: D_S is odd in n, so the neighbour's D_S is
// compared after turning its eigenvector to the side of the centre pixel's
// (n_p . n_q >= 0). Without that, a horizontal edge, where atan2 wraps and
// neighbouring eigenvectors point up and down at random, loses its crossings
// and gains spurious ones on its flanks (`orientation_consistency: false`
// keeps the naive handling, for the test that shows it).
//
// Deviations: E_x ... H_y are central differences of the E, F, H images (not
// the analytic second Gaussian derivatives); the crossing is claimed by the
// pixel with the smaller |D_S| and placed by linear interpolation of D_S
// along the step to the neighbour; the step is n quantised to 8 neighbours.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "detectors/edge2d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

struct CumaniOptions {
  double sigma = 1.0;
  double threshold = 4.0;
  double high_threshold = 0.0;
  bool orientation_consistency = true;
};

const ParamBinding<CumaniOptions>& cumani_params() {
  using O = CumaniOptions;
  static const auto b =
      ParamBinding<O>()
          .number("sigma", &O::sigma, 0.5, 8.0, "width of the Gaussian derivative masks (px)")
          .number("threshold", &O::threshold, 0.0, 1000.0,
                  "minimum sqrt(lambda), the colour contrast (gray levels per px)")
          .number("high_threshold", &O::high_threshold, 0.0, 1000.0,
                  "hysteresis: keep components reaching this sqrt(lambda) (0: off; else > threshold)")
          .flag("orientation_consistency", &O::orientation_consistency,
                "turn neighbouring eigenvectors to one side before testing the zero crossing (false: naive, "
                "for diagnosis)");
  return b;
}

class Cumani final : public Edge2D {
 public:
  Cumani(double sigma, double low, double high, bool consistent)
      : sigma_(sigma), low_(low), high_(high), consistent_(consistent) {}
  bool uses_color() const override { return true; }

  EdgeMap find(const cv::Mat& bgr8, const EdgeRequest&) const override {
    // The Gaussian derivatives and E, F, H, lambda are computed in horizontal
    // strips: the strip's rows of the float image (with a halo of the mask
    // radius above and below) and its two 3-channel derivative planes stay in
    // L2 (~768 KiB), instead of three full 3-channel float planes (150 MB at
    // 2048^2) written and read back. The filters run on the strip's rows as a
    // region of the halo buffer (cv::sepFilter2D reads the halo from it, and
    // extrapolates only where the buffer ends at the image's border), so every
    // value is the one the whole-image filter gives.
    // This thread's scratch, kept from call to call: no big allocation in a
    // steady state of calls. The returned maps are recycled once the caller
    // has released them (recycled_plane, detectors/edge2d.hpp).
    thread_local std::vector<float> fbuf, fxbuf, fybuf;
    thread_local cv::Mat E, F, H, n1m, n2m, Dm, cand, need, keep_strength, keep_map;
    const cv::Mat g = gaussian_kernel(sigma_), d = gaussian_derivative_kernel(sigma_);
    const int W = bgr8.cols, Hh = bgr8.rows, r = g.rows / 2;
    // Rows per strip: the halo buffer and the two derivative strips (12 bytes
    // per pixel each) within ~768 KiB (a core's L2 here is 1.25 MiB), at least
    // 16 rows so that the halo's repeated conversion and row filtering stays
    // below 40 % of the strip's at sigma 1.
    const int strip = std::max(16, ((768 << 10) / (12 * W) - 2 * r) / 3);
    fbuf.resize(static_cast<size_t>(strip + 2 * r) * 3 * W);
    fxbuf.resize(static_cast<size_t>(strip) * 3 * W);
    fybuf.resize(static_cast<size_t>(strip) * 3 * W);
    E.create(bgr8.size(), CV_32F);
    F.create(bgr8.size(), CV_32F);
    H.create(bgr8.size(), CV_32F);
    cv::Mat strength = recycled_plane(keep_strength, bgr8.size(), CV_32F);
    cand.create(bgr8.size(), CV_8U);
    // lambda on the pixels one in from the border, candidates (sqrt(lambda) >=
    // threshold) two in; zero elsewhere.
    strength.row(0).setTo(0);
    strength.row(Hh - 1).setTo(0);
    cand.rowRange(0, std::min(2, Hh)).setTo(0);
    cand.rowRange(std::max(0, Hh - 2), Hh).setTo(0);
    // s < low_ (a double) is s < low for a float s, low the smallest float >= low_.
    float low = static_cast<float>(low_);
    if (low < low_) low = std::nextafter(low, std::numeric_limits<float>::infinity());
    for (int y0 = 0; y0 < Hh; y0 += strip) {
      const int y1 = std::min(Hh, y0 + strip), a0 = std::max(0, y0 - r), a1 = std::min(Hh, y1 + r);
      // Headers over the scratch of exactly the rows held, so that the
      // buffer's own ends are where the filter extrapolates.
      cv::Mat fs(a1 - a0, W, CV_32FC3, fbuf.data());
      cv::Mat fx(y1 - y0, W, CV_32FC3, fxbuf.data()), fy(y1 - y0, W, CV_32FC3, fybuf.data());
      bgr8.rowRange(a0, a1).convertTo(fs, CV_32FC3);
      const cv::Mat rows = fs.rowRange(y0 - a0, y1 - a0);
      cv::sepFilter2D(rows, fx, CV_32F, d, g, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
      cv::sepFilter2D(rows, fy, CV_32F, g, d, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
      for (int y = y0; y < y1; ++y) {
        const float* pa = fx.ptr<float>(y - y0);
        const float* pb = fy.ptr<float>(y - y0);
        float *e = E.ptr<float>(y), *ff = F.ptr<float>(y), *h = H.ptr<float>(y);
        for (int x = 0; x < W; ++x) {
          const float* ax = pa + 3 * x;
          const float* bx = pb + 3 * x;
          e[x] = ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2];
          ff[x] = ax[0] * bx[0] + ax[1] * bx[1] + ax[2] * bx[2];
          h[x] = bx[0] * bx[0] + bx[1] * bx[1] + bx[2] * bx[2];
        }
        if (y < 1 || y + 1 >= Hh) continue;
        float* s = strength.ptr<float>(y);
        s[0] = s[W - 1] = 0;
        for (int x = 1; x + 1 < W; ++x) {
          const float half = 0.5f * (e[x] - h[x]);
          const float root = std::sqrt(half * half + ff[x] * ff[x]);
          const float lam = 0.5f * (e[x] + h[x]) + root;
          s[x] = std::sqrt(std::max(lam, 0.f));
        }
        if (y < 2 || y + 2 >= Hh) continue;
        uchar* c = cand.ptr<uchar>(y);
        std::fill(c, c + std::min(W, 2), uchar(0));
        std::fill(c + std::max(0, W - 2), c + W, uchar(0));
        for (int x = 2; x + 2 < W; ++x) c[x] = (s[x] < low || s[x] <= 0) ? 0 : 255;
      }
    }
    // n and D_S only where the zero-crossing test reads them: at the
    // candidates and their 8-neighbours (the steps along n). Elsewhere the
    // planes keep stale values nobody reads; the atan2/cos/sin of n are most
    // of the per-pixel cost, and most pixels are far from any edge.
    cv::dilate(cand, need, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    n1m.create(bgr8.size(), CV_32F);
    n2m.create(bgr8.size(), CV_32F);
    Dm.create(bgr8.size(), CV_32F);
    for (int y = 1; y + 1 < Hh; ++y) {
      const float *e = E.ptr<float>(y), *ff = F.ptr<float>(y), *h = H.ptr<float>(y);
      const float *eu = E.ptr<float>(y - 1), *ed = E.ptr<float>(y + 1), *fu = F.ptr<float>(y - 1),
                  *fd = F.ptr<float>(y + 1), *hu = H.ptr<float>(y - 1), *hd = H.ptr<float>(y + 1);
      const uchar* nd = need.ptr<uchar>(y);
      float *n1p = n1m.ptr<float>(y), *n2p = n2m.ptr<float>(y), *dp = Dm.ptr<float>(y);
      for (int x = 1; x + 1 < W; ++x) {
        if (!nd[x]) continue;
        // Eigenvector of the larger eigenvalue: angle 0.5 atan2(2F, E - H).
        const float th = 0.5f * std::atan2(2 * ff[x], e[x] - h[x]);
        const float n1 = std::cos(th), n2 = std::sin(th);
        n1p[x] = n1;
        n2p[x] = n2;
        const float Ex = 0.5f * (e[x + 1] - e[x - 1]), Ey = 0.5f * (ed[x] - eu[x]);
        const float Fx = 0.5f * (ff[x + 1] - ff[x - 1]), Fy = 0.5f * (fd[x] - fu[x]);
        const float Hx = 0.5f * (h[x + 1] - h[x - 1]), Hy = 0.5f * (hd[x] - hu[x]);
        dp[x] = Ex * n1 * n1 * n1 + (Ey + 2 * Fx) * n1 * n1 * n2 + (Hx + 2 * Fy) * n1 * n2 * n2 + Hy * n2 * n2 * n2;
      }
    }
    EdgeMap out;
    out.gradient = strength;
    out.map = recycled_plane(keep_map, bgr8.size(), CV_8U);
    out.map.setTo(0);
    for (int y = 2; y + 2 < Hh; ++y) {
      const float* s = strength.ptr<float>(y);
      for (int x = 2; x + 2 < W; ++x) {
        if (s[x] < low || s[x] <= 0) continue;
        const float n1 = n1m.at<float>(y, x), n2 = n2m.at<float>(y, x), dp = Dm.at<float>(y, x);
        // n quantised to an 8-neighbour step.
        const int sx = std::fabs(n1) > 0.3827f ? (n1 > 0 ? 1 : -1) : 0;
        const int sy = std::fabs(n2) > 0.3827f ? (n2 > 0 ? 1 : -1) : 0;
        for (int dir = 1; dir >= -1; dir -= 2) {
          const int qx = x + dir * sx, qy = y + dir * sy;
          float dq = Dm.at<float>(qy, qx);
          if (consistent_ && n1 * n1m.at<float>(qy, qx) + n2 * n2m.at<float>(qy, qx) < 0) dq = -dq;
          // Along +n lambda rises at p and falls at q (or the mirror for -n).
          const float a = dir * dp, b = dir * dq;
          if (!(a > 0 && b < 0) && !(a == 0 && b < 0)) continue;
          if (std::fabs(dp) > std::fabs(dq)) continue;  // the neighbour is closer to the crossing
          const float t = a / (a - b);                  // in [0, 0.5]
          EdgePoint ep;
          ep.pixel = {x, y};
          ep.pt = cv::Point2f(x + t * dir * sx, y + t * dir * sy);
          ep.strength = s[x];
          float ang = std::atan2(n2, n1);
          if (ang <= -float(M_PI) / 2) ang += float(M_PI);
          if (ang > float(M_PI) / 2) ang -= float(M_PI);
          ep.angle = ang;
          out.map.at<uchar>(y, x) = 255;
          out.points.push_back(ep);
          break;
        }
      }
    }
    if (high_ > low_) {
      hysteresis(out.map, strength, high_);
      prune_points(out);
    }
    return out;
  }

 private:
  double sigma_, low_, high_;
  bool consistent_;
};

}  // namespace

void register_cumani(Registry& r) {
  ComponentInfo i;
  i.name = "cumani";
  i.doc = "Cumani colour edges: zero crossings of the derivative of the largest eigenvalue of the colour structure";
  i.origin = "native";
  i.params = cumani_params().schema();
  i.check = [](const ParamSet& p, const std::string& path) {
    const double hi = p.get_double("high_threshold");
    if (hi != 0 && hi <= p.get_double("threshold"))
      throw InputError(path + ".high_threshold", "high_threshold " + std::to_string(hi) +
                                                     " must exceed threshold (or be 0 to disable hysteresis)");
  };
  r.add<Edge2D>(i, [](const ParamSet& p) {
    const CumaniOptions o = cumani_params().decode(p);
    return std::make_unique<Cumani>(o.sigma, o.threshold, o.high_threshold, o.orientation_consistency);
  });
}

}  // namespace fb

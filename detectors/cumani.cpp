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
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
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

// One row of the pipeline in Cumani::find each. The loops are written with
// OpenCV's universal intrinsics (4 floats: SSE2 in this build's baseline,
// NEON on ARM), as GCC leaves the de-interleaving and the selects scalar;
// the vector code does the scalar code's operations in its order, without
// fused multiply-adds, so each lane is bit for bit the scalar result, and
// the scalar loop finishes the row.
using cv::v_float32x4;

// E, F, H of a row from its interleaved 3-channel derivatives a = f_x, b = f_y.
void structure_row(const float* a, const float* b, int W, float* e, float* f, float* h) {
  int x = 0;
#if CV_SIMD128
  for (; x + 4 <= W; x += 4) {
    v_float32x4 a0, a1, a2, b0, b1, b2;
    cv::v_load_deinterleave(a + 3 * x, a0, a1, a2);
    cv::v_load_deinterleave(b + 3 * x, b0, b1, b2);
    cv::v_store(e + x, a0 * a0 + a1 * a1 + a2 * a2);
    cv::v_store(f + x, a0 * b0 + a1 * b1 + a2 * b2);
    cv::v_store(h + x, b0 * b0 + b1 * b1 + b2 * b2);
  }
#endif
  for (; x < W; ++x) {
    const float *ax = a + 3 * x, *bx = b + 3 * x;
    e[x] = ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2];
    f[x] = ax[0] * bx[0] + ax[1] * bx[1] + ax[2] * bx[2];
    h[x] = bx[0] * bx[0] + bx[1] * bx[1] + bx[2] * bx[2];
  }
}

// sqrt(lambda) from x = 1 to W - 2, zero at both ends, and the root
// sqrt(((E - H)/2)^2 + F^2) it takes into rt (for normal_row).
void strength_row(const float* e, const float* f, const float* h, int W, float* s, float* rt) {
  s[0] = s[W - 1] = 0;
  int x = 1;
#if CV_SIMD128
  const v_float32x4 vh = cv::v_setall_f32(0.5f), z = cv::v_setzero_f32();
  for (; x + 5 <= W; x += 4) {
    const v_float32x4 E = cv::v_load(e + x), F = cv::v_load(f + x), H = cv::v_load(h + x);
    const v_float32x4 half = vh * (E - H), root = cv::v_sqrt(half * half + F * F);
    cv::v_store(rt + x, root);
    cv::v_store(s + x, cv::v_sqrt(cv::v_max(vh * (E + H) + root, z)));
  }
#endif
  for (; x + 1 < W; ++x) {
    const float half = 0.5f * (e[x] - h[x]);
    const float root = std::sqrt(half * half + f[x] * f[x]);
    const float lam = 0.5f * (e[x] + h[x]) + root;
    rt[x] = root;
    s[x] = std::sqrt(std::max(lam, 0.f));
  }
}

// n = (n1, n2) and D_S of the middle row of three (E, F, H of each at u, c,
// dn as laid out by structure_row, the root of the middle one at rt) from
// x = 1 to W - 2, into o, o + W, o + 2W.
// n is the eigenvector (cos th, sin th), th = 0.5 atan2(2F, E - H), without
// trigonometry: with r = sqrt(((E - H)/2)^2 + F^2) (cos 2th = (E - H)/(2r),
// sin 2th = F/r), t = r + |E - H|/2 and q = sqrt(2 r t), the component of
// the larger magnitude (>= 1/sqrt(2)) is sqrt((1 + |cos 2th|)/2) = t / q and
// the other sin 2th / (2 * that) = F / q: for E >= H, n = (t / q, F / q), else
// n = (|F| / q, t / q with the sign of F); r = 0 (q = 0) gives n = (1, F). One square
// root and one division, no cancellation (the half-angle formula for the
// smaller component would lose its digits to 1 - |cos 2th|: 1.7e-4 at th ~ 0).
// That is atan2's convention at the wrap too (F = +0, E < H: th = pi/2,
// n = (0, 1); F = -0: n = (0, -1)). Not bit for bit the libm cos/sin of th
// (test Cumani.HalfAngleEigenvectorAgreesWithTrig).
void normal_row(const float* u, const float* c, const float* dn, const float* rt, int W, float* o) {
  const float *e = c, *f = c + W, *h = c + 2 * W;
  const float *eu = u, *fu = u + W, *hu = u + 2 * W, *ed = dn, *fd = dn + W, *hd = dn + 2 * W;
  float *n1p = o, *n2p = o + W, *dp = o + 2 * W;
  int x = 1;
#if CV_SIMD128
  const v_float32x4 vh = cv::v_setall_f32(0.5f), one = cv::v_setall_f32(1.f), two = cv::v_setall_f32(2.f);
  const v_float32x4 z = cv::v_setzero_f32(), sign = cv::v_setall_f32(-0.f);
  for (; x + 5 <= W; x += 4) {
    const v_float32x4 E = cv::v_load(e + x), F = cv::v_load(f + x), H = cv::v_load(h + x), root = cv::v_load(rt + x);
    const v_float32x4 half = vh * (E - H), t = root + cv::v_abs(half), q = cv::v_sqrt(two * root * t);
    const v_float32x4 nz = q > z, inv = one / cv::v_select(nz, q, one);
    const v_float32x4 big = t * inv, other = F * inv, pos = half >= z;
    const v_float32x4 n1 = cv::v_select(nz, cv::v_select(pos, big, cv::v_abs(other)), one);
    const v_float32x4 n2 = cv::v_select(nz, cv::v_select(pos, other, big | (F & sign)), F);
    cv::v_store(n1p + x, n1);
    cv::v_store(n2p + x, n2);
    const v_float32x4 Ex = vh * (cv::v_load(e + x + 1) - cv::v_load(e + x - 1)),
                      Ey = vh * (cv::v_load(ed + x) - cv::v_load(eu + x));
    const v_float32x4 Fx = vh * (cv::v_load(f + x + 1) - cv::v_load(f + x - 1)),
                      Fy = vh * (cv::v_load(fd + x) - cv::v_load(fu + x));
    const v_float32x4 Hx = vh * (cv::v_load(h + x + 1) - cv::v_load(h + x - 1)),
                      Hy = vh * (cv::v_load(hd + x) - cv::v_load(hu + x));
    cv::v_store(dp + x, Ex * n1 * n1 * n1 + (Ey + two * Fx) * n1 * n1 * n2 + (Hx + two * Fy) * n1 * n2 * n2 +
                            Hy * n2 * n2 * n2);
  }
#endif
  for (; x + 1 < W; ++x) {
    const float half = 0.5f * (e[x] - h[x]), root = rt[x];
    const float t = root + std::fabs(half), q = std::sqrt(2 * root * t);
    const float inv = 1.f / (q > 0 ? q : 1.f);
    const float big = t * inv, other = f[x] * inv;
    const float n1 = q > 0 ? (half >= 0 ? big : std::fabs(other)) : 1.f;
    const float n2 = q > 0 ? (half >= 0 ? other : std::copysign(big, f[x])) : f[x];
    n1p[x] = n1;
    n2p[x] = n2;
    const float Ex = 0.5f * (e[x + 1] - e[x - 1]), Ey = 0.5f * (ed[x] - eu[x]);
    const float Fx = 0.5f * (f[x + 1] - f[x - 1]), Fy = 0.5f * (fd[x] - fu[x]);
    const float Hx = 0.5f * (h[x + 1] - h[x - 1]), Hy = 0.5f * (hd[x] - hu[x]);
    dp[x] = Ex * n1 * n1 * n1 + (Ey + 2 * Fx) * n1 * n1 * n2 + (Hx + 2 * Fy) * n1 * n2 * n2 + Hy * n2 * n2 * n2;
  }
}

class Cumani final : public Edge2D {
 public:
  Cumani(double sigma, double low, double high, bool consistent)
      : sigma_(sigma), low_(low), high_(high), consistent_(consistent) {}
  bool uses_color() const override { return true; }

  EdgeMap find(const cv::Mat& bgr8, const EdgeRequest&) const override {
    // The Gaussian derivatives are computed in horizontal strips, straight
    // from the 8-bit rows (OpenCV's 8u->32f row filter gives the values of
    // convertTo + its float filter: test
    // Cumani.StripsGiveTheWholeImageResultBitForBit), into two 3-channel float
    // strip buffers that stay in L2, instead of three full 3-channel float
    // planes (150 MB at 2048^2) written and read back. The filters run
    // on the strip's rows as a region of the image, so they read the halo of
    // the mask radius from the image and extrapolate only at its border:
    // every value is the one the whole-image filter gives. Everything after
    // the filters is a pipeline over rows: E, F, H and lambda of row y, n and
    // D_S of row y - 1 (it needs E, F, H of y - 2 .. y), the zero-crossing
    // scan of row y - 2 (it needs n, D_S of y - 3 .. y - 1), in rings of
    // three rows; only the strength and the map are whole planes.
    // This thread's scratch, kept from call to call: no big allocation in a
    // steady state of calls. The returned maps are recycled once the caller
    // has released them (recycled_plane, detectors/edge2d.hpp).
    thread_local std::vector<float> fbuf, fxbuf, fybuf, ring;
    thread_local std::vector<uchar> candrow;
    thread_local cv::Mat keep_strength, keep_map;
    const cv::Mat g = gaussian_kernel(sigma_), d = gaussian_derivative_kernel(sigma_);
    const int W = bgr8.cols, Hh = bgr8.rows;
    // An image that is a region of a bigger one is copied: the filters would
    // read its surroundings instead of extrapolating at its border.
    cv::Mat img = bgr8;
    cv::Size whole;
    cv::Point ofs;
    bgr8.locateROI(whole, ofs);
    if (whole != bgr8.size()) img = bgr8.clone();
    // Rows per strip: the two derivative strips (12 bytes per pixel each)
    // within ~768 KiB (a core's L2 here is 1.25 MiB), at least 16 rows so
    // that the halo's repeated row filtering stays below 40 % at sigma 1.
    const int strip = std::max(16, (768 << 10) / (24 * W));
    // OpenCV's float row filter has a special case for masks of up to 5 taps
    // (sigma < 2/3) that its 8u->32f one lacks, and the two sum differently:
    // there the strips are converted to float first (with their halo).
    const int r = g.rows / 2;
    const bool small_mask = g.rows <= 5;
    if (small_mask) fbuf.resize(static_cast<size_t>(std::min(strip, Hh) + 2 * r) * 3 * W);
    fxbuf.resize(static_cast<size_t>(std::min(strip, Hh)) * 3 * W);
    fybuf.resize(static_cast<size_t>(std::min(strip, Hh)) * 3 * W);
    ring.resize(static_cast<size_t>(21) * W);
    // Ring slot of row y: E, F, H, the root at efh(y) + 0, W, 2W, 3W; n1, n2, D_S at nd(y) + 0, W, 2W.
    auto efh = [&](int y) { return ring.data() + static_cast<size_t>(y % 3) * 4 * W; };
    auto nd = [&](int y) { return ring.data() + static_cast<size_t>(12 + (y % 3) * 3) * W; };
    cv::Mat strength = recycled_plane(keep_strength, bgr8.size(), CV_32F);
    EdgeMap out;
    out.gradient = strength;
    out.map = recycled_plane(keep_map, bgr8.size(), CV_8U);
    out.map.setTo(0);
    // lambda on the pixels one in from the border, candidates (sqrt(lambda) >=
    // threshold) two in; zero elsewhere.
    strength.row(0).setTo(0);
    strength.row(Hh - 1).setTo(0);
    // s < low_ (a double) is s < low for a float s, low the smallest float >= low_.
    float low = static_cast<float>(low_);
    if (low < low_) low = std::nextafter(low, std::numeric_limits<float>::infinity());
    // Candidates: !(s < low || s <= 0), that is s >= lowp (s is never NaN).
    const float lowp = std::max(low, std::numeric_limits<float>::denorm_min());
    candrow.resize(W);
    // The zero-crossing test at row y (2 <= y < Hh - 2) on the candidates.
    auto scan = [&](int y) {
      const float* s = strength.ptr<float>(y);
      const float *ndu = nd(y - 1), *ndc = nd(y), *ndd = nd(y + 1);
      uchar* m = out.map.ptr<uchar>(y);
      // The candidates of the row as bytes (a vectorised compare), then
      // skipped 8 at a time where there is none (most of the image).
      uchar* cr = candrow.data();
      for (int x = 0; x < W; ++x) cr[x] = s[x] >= lowp;
      for (int x = 2; x + 2 < W; ++x) {
        if (x + 10 <= W) {
          uint64_t w;
          std::memcpy(&w, cr + x, 8);
          if (!w) {
            x += 7;
            continue;
          }
        }
        if (!cr[x]) continue;
        const float n1 = ndc[x], n2 = ndc[W + x], dp = ndc[2 * W + x];
        // n quantised to an 8-neighbour step.
        const int sx = std::fabs(n1) > 0.3827f ? (n1 > 0 ? 1 : -1) : 0;
        const int sy = std::fabs(n2) > 0.3827f ? (n2 > 0 ? 1 : -1) : 0;
        for (int dir = 1; dir >= -1; dir -= 2) {
          const int qx = x + dir * sx, qy = dir * sy;
          const float* q = qy < 0 ? ndu : qy > 0 ? ndd : ndc;
          float dq = q[2 * W + qx];
          if (consistent_ && n1 * q[qx] + n2 * q[W + qx] < 0) dq = -dq;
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
          m[x] = 255;
          out.points.push_back(ep);
          break;
        }
      }
    };
    for (int y0 = 0; y0 < Hh; y0 += strip) {
      const int y1 = std::min(Hh, y0 + strip);
      cv::Mat fx(y1 - y0, W, CV_32FC3, fxbuf.data()), fy(y1 - y0, W, CV_32FC3, fybuf.data());
      cv::Mat rows = img.rowRange(y0, y1);
      if (small_mask) {
        // The strip and its halo converted to float, the filters on the strip's rows as a region of it.
        const int a0 = std::max(0, y0 - r), a1 = std::min(Hh, y1 + r);
        cv::Mat fs(a1 - a0, W, CV_32FC3, fbuf.data());
        img.rowRange(a0, a1).convertTo(fs, CV_32FC3);
        rows = fs.rowRange(y0 - a0, y1 - a0);
      }
      cv::sepFilter2D(rows, fx, CV_32F, d, g, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
      cv::sepFilter2D(rows, fy, CV_32F, g, d, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
      for (int y = y0; y < y1; ++y) {
        float* e = efh(y);
        structure_row(fx.ptr<float>(y - y0), fy.ptr<float>(y - y0), W, e, e + W, e + 2 * W);
        if (y >= 1 && y + 1 < Hh) strength_row(e, e + W, e + 2 * W, W, strength.ptr<float>(y), e + 3 * W);
        if (y >= 2) normal_row(efh(y - 2), efh(y - 1), e, efh(y - 1) + 3 * W, W, nd(y - 1));
        if (y >= 4) scan(y - 2);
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

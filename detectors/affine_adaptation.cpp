#include "detectors/affine_adaptation.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace fb {
namespace {

// Eigen-decomposition of a symmetric 2x2 matrix: eigenvalues (l1 >= l2) and the angle of l1's eigenvector.
struct SymEig {
  double l1, l2, theta;
};
SymEig sym_eig(const cv::Matx22d& S) {
  const double a = S(0, 0), b = 0.5 * (S(0, 1) + S(1, 0)), c = S(1, 1);
  const double m = 0.5 * (a + c), d = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
  return {m + d, m - d, 0.5 * std::atan2(2 * b, a - c)};
}
// S^p for a symmetric positive definite S.
cv::Matx22d sym_pow(const cv::Matx22d& S, double p) {
  const SymEig e = sym_eig(S);
  const double c = std::cos(e.theta), s = std::sin(e.theta);
  const double p1 = std::pow(e.l1, p), p2 = std::pow(e.l2, p);
  return {c * c * p1 + s * s * p2, c * s * (p1 - p2), c * s * (p1 - p2), s * s * p1 + c * c * p2};
}

// A window is sampled from the coarsest octave in which the integration scale
// stays >= kMinWindowSigma pixels, so that the derivative scale (>= 0.5 of it)
// stays well above the octave's own smoothing (~1.1 px); the pyramid is built
// with levels down to kMinOctaveSigma (also used by hessian-laplace).
constexpr double kMinOctaveSigma = 2.5;
constexpr double kMinWindowSigma = 4.0;
constexpr double kScaleRange = 1.4;  // integration scale search t in [1/1.4, 1.4]
constexpr int kScaleSteps = 4;       // t = 1.4^(j / 4), j = -4..4
constexpr std::array<double, 3> kDerivativeRatios = {0.5, 0.625, 0.75};

// Gaussian smoothing of a window region (pixels outside the ROI are used
// where the window has them). A separable filter with its own kernel:
// cv::GaussianBlur builds its kernel bit-exactly (soft floats), which costs
// more than the filtering on windows this small.
void smooth(const cv::Mat& src, cv::Mat& dst, double s) {
  const int r = std::max(1, static_cast<int>(std::ceil(3.0 * s)));
  cv::Mat k(2 * r + 1, 1, CV_32F);
  double sum = 0;
  for (int i = -r; i <= r; ++i) sum += k.at<float>(i + r) = static_cast<float>(std::exp(-0.5 * i * i / (s * s)));
  k *= 1.0 / sum;
  cv::sepFilter2D(src, dst, CV_32F, k, k, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
}

// One iteration's normalised window, sampled from octave k of the pyramid.
struct Window {
  cv::Mat patch;  // CV_32F, (2h+1)^2, centre (h, h)
  int h = 0;
  double f = 1;    // 2^k: image pixels per window pixel along U's major axis
  double pre = 0;  // smoothing the octave already carries (window pixels)
  double eff(double s) const { return std::sqrt(std::max(0.25, s * s - pre * pre)); }
};

Window sample_window(const AdaptationPyramid& pyr, cv::Point2d x0, const cv::Matx22d& U, double sigma_i) {
  Window w;
  size_t k = 0;
  while (k + 1 < pyr.level.size() && sigma_i / std::pow(2.0, double(k + 1)) >= kMinWindowSigma) ++k;
  w.f = std::pow(2.0, double(k));
  w.pre = pyr.pre[k];
  const double s = sigma_i / w.f;
  w.h = static_cast<int>(std::ceil(4.0 * kScaleRange * s)) + 3;
  const double cx = x0.x / w.f, cy = x0.y / w.f, h = w.h;
  const cv::Matx23d M(U(0, 0), U(0, 1), cx - (U(0, 0) + U(0, 1)) * h, U(1, 0), U(1, 1), cy - (U(1, 0) + U(1, 1)) * h);
  cv::warpAffine(pyr.level[k], w.patch, M, cv::Size(2 * w.h + 1, 2 * w.h + 1), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REFLECT_101);
  return w;
}

// |s^2 LoG| at the window centre, for a scale s in window pixels. The kernel
// (q - 2) exp(-q / 2), q = (x^2 + y^2) / s^2, is summed separably.
double normalised_log(const Window& w, double s) {
  const double se = w.eff(s);
  const int r = std::min(w.h, static_cast<int>(std::ceil(4.0 * se)));
  std::vector<double> e(2 * r + 1), q(2 * r + 1);
  for (int x = -r; x <= r; ++x) {
    q[x + r] = x * x / (se * se);
    e[x + r] = std::exp(-0.5 * q[x + r]);
  }
  double acc = 0;
  for (int y = -r; y <= r; ++y) {
    const float* row = w.patch.ptr<float>(w.h + y) + w.h - r;
    double s0 = 0, s2 = 0;
    for (int i = 0; i <= 2 * r; ++i) {
      const double v = row[i] * e[i];
      s0 += v;
      s2 += v * q[i];
    }
    acc += e[y + r] * (s2 + (q[y + r] - 2.0) * s0);
  }
  return std::abs(acc / (2 * CV_PI * se * se) * (s * s) / (se * se));
}

// The integration scale (window pixels) at the maximum of |s^2 LoG| over
// s * 1.4^(j/4), j = -4..4, refined by a parabola in log scale.
double select_integration_scale(const Window& w, double s) {
  std::array<double, 2 * kScaleSteps + 1> v{};
  for (int j = -kScaleSteps; j <= kScaleSteps; ++j)
    v[j + kScaleSteps] = normalised_log(w, s * std::pow(kScaleRange, double(j) / kScaleSteps));
  const int best = static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin());
  double jj = best - kScaleSteps;
  if (best > 0 && best + 1 < static_cast<int>(v.size())) {
    const double den = v[best - 1] - 2 * v[best] + v[best + 1];
    if (den < 0) jj += 0.5 * (v[best - 1] - v[best + 1]) / den;
  }
  return s * std::pow(kScaleRange, jj / kScaleSteps);
}

// Gaussian derivatives (times s_d) of the window around its centre, within
// `half` pixels, and the second-moment matrix they give at an offset.
struct Gradients {
  cv::Mat gx, gy;  // CV_32F, (2 half + 1)^2, centre (half, half)
  int half = 0;
};
Gradients gradients(const Window& w, double sd, int half) {
  Gradients g;
  g.half = half;
  const cv::Rect roi(w.h - half - 1, w.h - half - 1, 2 * half + 3, 2 * half + 3);
  cv::Mat b;
  smooth(w.patch(roi), b, w.eff(sd));
  g.gx.create(2 * half + 1, 2 * half + 1, CV_32F);
  g.gy.create(2 * half + 1, 2 * half + 1, CV_32F);
  const float k = static_cast<float>(0.5 * sd);
  for (int y = 0; y <= 2 * half; ++y)
    for (int x = 0; x <= 2 * half; ++x) {
      g.gx.at<float>(y, x) = k * (b.at<float>(y + 1, x + 2) - b.at<float>(y + 1, x));
      g.gy.at<float>(y, x) = k * (b.at<float>(y + 2, x + 1) - b.at<float>(y, x + 1));
    }
  return g;
}
// The Gaussian window of scale si, radius ceil(3 si), as a separable 1D table.
std::vector<double> window_weights(double si) {
  const int r = static_cast<int>(std::ceil(3.0 * si));
  std::vector<double> w(2 * r + 1);
  for (int x = -r; x <= r; ++x) w[x + r] = std::exp(-0.5 * x * x / (si * si));
  return w;
}
cv::Matx22d second_moment(const Gradients& g, const std::vector<double>& wt, int ox, int oy) {
  const int r = static_cast<int>(wt.size() / 2);
  double xx = 0, xy = 0, yy = 0, ws = 0;
  for (int y = -r; y <= r; ++y) {
    const float* gx = g.gx.ptr<float>(g.half + oy + y) + g.half + ox - r;
    const float* gy = g.gy.ptr<float>(g.half + oy + y) + g.half + ox - r;
    double rxx = 0, rxy = 0, ryy = 0, rw = 0;
    for (int i = 0; i <= 2 * r; ++i) {
      rxx += wt[i] * gx[i] * gx[i];
      rxy += wt[i] * gx[i] * gy[i];
      ryy += wt[i] * gy[i] * gy[i];
      rw += wt[i];
    }
    const double wy = wt[y + r];
    xx += wy * rxx;
    xy += wy * rxy;
    yy += wy * ryy;
    ws += wy * rw;
  }
  return cv::Matx22d(xx, xy, xy, yy) * (1.0 / ws);
}
double isotropy(const cv::Matx22d& mu) {
  const SymEig e = sym_eig(mu);
  return e.l1 > 0 ? std::max(0.0, e.l2) / e.l1 : 0.0;
}

// s^4 det(Hessian) at offsets -1..1 of the window centre, the window smoothed at scale s.
std::array<double, 9> hessian_measure(const Window& w, double s) {
  const int m = std::min(w.h, static_cast<int>(std::ceil(3.0 * w.eff(s))) + 2);
  cv::Mat big;
  smooth(w.patch(cv::Rect(w.h - m, w.h - m, 2 * m + 1, 2 * m + 1)), big, w.eff(s));
  const int c = m;
  std::array<double, 9> out{};
  auto L = [&](int y, int x) { return double(big.at<float>(c + y, c + x)); };
  for (int oy = -1; oy <= 1; ++oy)
    for (int ox = -1; ox <= 1; ++ox) {
      const double lxx = L(oy, ox + 1) - 2 * L(oy, ox) + L(oy, ox - 1);
      const double lyy = L(oy + 1, ox) - 2 * L(oy, ox) + L(oy - 1, ox);
      const double lxy = 0.25 * (L(oy + 1, ox + 1) - L(oy + 1, ox - 1) - L(oy - 1, ox + 1) + L(oy - 1, ox - 1));
      out[(oy + 1) * 3 + ox + 1] = s * s * s * s * (lxx * lyy - lxy * lxy);
    }
  return out;
}

}  // namespace

AdaptationPyramid::AdaptationPyramid(const cv::Mat& img01, double max_sigma) : level{img01}, pre{0.0} {
  while (std::pow(2.0, double(level.size())) * kMinOctaveSigma <= max_sigma &&
         std::min(level.back().rows, level.back().cols) >= 64) {
    cv::Mat d;
    cv::pyrDown(level.back(), d);
    level.push_back(d);
    pre.push_back(std::sqrt(pre.back() * pre.back() / 4.0 + 0.25));
  }
}

AffineShape AdaptedRegion::shape(double region_scale) const {
  const double r = region_scale * sigma_i;
  const cv::Matx22d M = (U * U.t()).inv() * (1.0 / (r * r));
  return {static_cast<float>(M(0, 0)), static_cast<float>(0.5 * (M(0, 1) + M(1, 0))), static_cast<float>(M(1, 1))};
}

std::optional<AdaptedRegion> adapt_affine(const AdaptationPyramid& pyr, cv::Point2d pt, double sigma_i, double sigma_d,
                                          const AffineAdaptationOptions& o) {
  AdaptedRegion a;
  a.pt = pt;
  a.U = cv::Matx22d::eye();
  a.sigma_i = sigma_i;
  a.sigma_d = sigma_d;
  const cv::Size size = pyr.level[0].size();
  const double max_drift = 3.0 * sigma_i;
  for (int it = 1; it <= o.max_iterations; ++it) {
    const Window w = sample_window(pyr, a.pt, a.U, a.sigma_i);
    double si = a.sigma_i / w.f;  // window pixels
    double sd = a.sigma_d / w.f;
    if (o.reselect_scales) {
      si = select_integration_scale(w, si);
      if (si * w.f < o.min_sigma || si * w.f > o.max_sigma) return std::nullopt;
    }
    const int half = static_cast<int>(std::ceil(3.0 * si)) + 1;
    if (half + 2 > w.h) return std::nullopt;
    const std::vector<double> wt = window_weights(si);
    Gradients g;
    if (o.reselect_scales) {
      double best_q = -1;
      for (double ratio : kDerivativeRatios) {
        Gradients c = gradients(w, ratio * si, half);
        const double q = isotropy(second_moment(c, wt, 0, 0));
        if (q > best_q) {
          best_q = q;
          g = std::move(c);
          sd = ratio * si;
        }
      }
    } else {
      g = gradients(w, sd, half);
    }
    int bx = 0, by = 0;
    cv::Matx22d mu = second_moment(g, wt, 0, 0);
    if (o.relocalise) {
      std::array<double, 9> m{};
      std::array<cv::Matx22d, 9> mus;
      const std::array<double, 9> hess =
          o.measure == AffineAdaptationOptions::Measure::Hessian ? hessian_measure(w, si) : std::array<double, 9>{};
      for (int oy = -1; oy <= 1; ++oy)
        for (int ox = -1; ox <= 1; ++ox) {
          const int i = (oy + 1) * 3 + ox + 1;
          mus[i] = second_moment(g, wt, ox, oy);
          const double tr = mus[i](0, 0) + mus[i](1, 1);
          m[i] = o.measure == AffineAdaptationOptions::Measure::Hessian ? hess[i]
                                                                        : cv::determinant(mus[i]) - o.alpha * tr * tr;
        }
      const int best = static_cast<int>(std::max_element(m.begin(), m.end()) - m.begin());
      bx = best % 3 - 1;
      by = best / 3 - 1;
      mu = mus[best];
      // A maximum off the centre: move there (a whole window pixel). At the
      // centre: the vertex of a parabola through each axis' three values.
      double dx = bx, dy = by;
      if (bx == 0 && by == 0) {
        auto vertex = [](double lo, double c, double hi) {
          const double den = lo - 2 * c + hi;
          return den < 0 ? std::max(-0.5, std::min(0.5, 0.5 * (lo - hi) / den)) : 0.0;
        };
        dx = vertex(m[3], m[4], m[5]);
        dy = vertex(m[1], m[4], m[7]);
      }
      a.pt += cv::Point2d(w.f * (a.U(0, 0) * dx + a.U(0, 1) * dy), w.f * (a.U(1, 0) * dx + a.U(1, 1) * dy));
      if (std::hypot(a.pt.x - pt.x, a.pt.y - pt.y) > max_drift || a.pt.x < 0 || a.pt.y < 0 || a.pt.x > size.width - 1 ||
          a.pt.y > size.height - 1)
        return std::nullopt;
    }
    a.sigma_i = si * w.f;
    a.sigma_d = sd * w.f;
    a.iterations = it;
    const double q = isotropy(mu);
    if (q <= 0) return std::nullopt;
    if (1.0 - q < o.convergence && bx == 0 && by == 0) return a;
    // x = pt + U q with mu measured in q: the new frame q' = mu^(1/2) q.
    const cv::Matx22d V = a.U * sym_pow(mu, -0.5);
    cv::Matx22d U = sym_pow(V * V.t(), 0.5);
    const SymEig e = sym_eig(U);
    U *= 1.0 / e.l1;
    if (e.l1 / e.l2 > o.max_elongation) return std::nullopt;
    a.U = U;
  }
  return std::nullopt;
}

}  // namespace fb

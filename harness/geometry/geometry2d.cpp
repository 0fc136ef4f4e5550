#include "harness/geometry/geometry2d.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace fb {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

double wrap(double t) {
  t = std::fmod(t, kTwoPi);
  return t < 0 ? t + kTwoPi : t;
}
}  // namespace

Ellipse circle(cv::Point2d c, double r) {
  const double f = 1.0 / (r * r);
  return {c, cv::Matx22d(f, 0, 0, f)};
}

Ellipse keypoint_region(const cv::KeyPoint& kp, double magnification) {
  return circle(cv::Point2d(kp.pt.x, kp.pt.y), magnification * kp.size / 2.0);
}

cv::Point2d apply_homography(const cv::Matx33d& H, cv::Point2d p) {
  const double w = H(2, 0) * p.x + H(2, 1) * p.y + H(2, 2);
  return {(H(0, 0) * p.x + H(0, 1) * p.y + H(0, 2)) / w, (H(1, 0) * p.x + H(1, 1) * p.y + H(1, 2)) / w};
}

cv::Matx22d homography_jacobian(const cv::Matx33d& H, cv::Point2d p) {
  const double w = H(2, 0) * p.x + H(2, 1) * p.y + H(2, 2);
  const cv::Point2d q = apply_homography(H, p);
  return cv::Matx22d((H(0, 0) - q.x * H(2, 0)) / w, (H(0, 1) - q.x * H(2, 1)) / w, (H(1, 0) - q.y * H(2, 0)) / w,
                     (H(1, 1) - q.y * H(2, 1)) / w);
}

Ellipse map_ellipse(const Ellipse& e, const cv::Matx33d& H) {
  const cv::Matx22d A = homography_jacobian(H, e.c);
  const cv::Matx22d S = A * e.M.inv() * A.t();
  cv::Matx22d M = S.inv();
  M(0, 1) = M(1, 0) = 0.5 * (M(0, 1) + M(1, 0));
  return {apply_homography(H, e.c), M};
}

double ellipse_area(const Ellipse& e) { return kPi / std::sqrt(cv::determinant(e.M)); }

cv::Vec2d ellipse_half_extent(const Ellipse& e) {
  const cv::Matx22d S = e.M.inv();
  return {std::sqrt(S(0, 0)), std::sqrt(S(1, 1))};
}

double ellipse_equivalent_radius(const Ellipse& e) { return std::pow(cv::determinant(e.M), -0.25); }

Ellipse scale_shape(const Ellipse& e, double s) { return {e.c, e.M * (1.0 / (s * s))}; }

namespace {

// Ellipse (q - c)^T N (q - c) <= 1 in a frame where the other region is the
// unit circle at the origin; parametrised as c + a cos t e1 + b sin t e2 with
// (e1, e2) a right-handed orthonormal basis.
struct Param {
  cv::Point2d c, e1, e2;
  double a, b;
  cv::Matx22d N;
  cv::Point2d at(double t) const { return c + a * std::cos(t) * e1 + b * std::sin(t) * e2; }
  double f(cv::Point2d q) const {  // < 0 inside
    const cv::Point2d d = q - c;
    return N(0, 0) * d.x * d.x + 2 * N(0, 1) * d.x * d.y + N(1, 1) * d.y * d.y - 1.0;
  }
  double param_of(cv::Point2d q) const {
    const cv::Point2d d = q - c;
    return wrap(std::atan2(d.dot(e2) / b, d.dot(e1) / a));
  }
};

Param make_param(cv::Point2d c, const cv::Matx22d& N) {
  // Eigen-decomposition of the symmetric 2x2 matrix.
  const double p = N(0, 0), q = N(0, 1), r = N(1, 1);
  const double mean = 0.5 * (p + r), diff = 0.5 * (p - r);
  const double rad = std::sqrt(diff * diff + q * q);
  const double l1 = mean - rad, l2 = mean + rad;                // l1 <= l2 -> a >= b
  const double phi = 0.5 * std::atan2(2 * q, p - r) + kPi / 2;  // direction of the smaller eigenvalue
  Param e;
  e.c = c;
  e.N = N;
  e.e1 = {std::cos(phi), std::sin(phi)};
  e.e2 = {-std::sin(phi), std::cos(phi)};
  e.a = 1.0 / std::sqrt(l1);
  e.b = 1.0 / std::sqrt(l2);
  return e;
}

// A point is inside (or on) a curve when its implicit value is below this:
// coincident boundaries (the identity transform's region pairs) then count as
// containment instead of producing crossings from rounding noise.
constexpr double kOnCurve = 1e-9;
inline bool in(double g) { return g <= kOnCurve; }

// Root of g - kOnCurve in [lo, hi], where the sign differs at the ends (glo,
// ghi: g at lo and hi, as g computes them): the
// Illinois variant of regula falsi (superlinear, ~6 evaluations to 1e-13),
// falling back to bisection steps when it stalls.
template <class F>
double bracketed_root(F g, double lo, double hi, double glo, double ghi) {
  ghi -= kOnCurve;
  glo -= kOnCurve;
  int side = 0;
  for (int i = 0; i < 60 && hi - lo > 1e-13; ++i) {
    double t = (lo * ghi - hi * glo) / (ghi - glo);
    if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
    const double gt = g(t) - kOnCurve;
    if (gt == 0) return t;
    if ((gt < 0) == (glo < 0)) {
      lo = t;
      glo = gt;
      if (side == -1) ghi *= 0.5;
      side = -1;
    } else {
      hi = t;
      ghi = gt;
      if (side == 1) glo *= 0.5;
      side = 1;
    }
  }
  return 0.5 * (lo + hi);
}

// Unit-circle samples shared by both curves (no trigonometry per pair).
constexpr int kSamples = 64;
const std::array<cv::Point2d, kSamples + 1>& unit_samples() {
  static const auto table = [] {
    std::array<cv::Point2d, kSamples + 1> t{};
    for (int k = 0; k <= kSamples; ++k) t[k] = {std::cos(kTwoPi * k / kSamples), std::sin(kTwoPi * k / kSamples)};
    t[kSamples] = t[0];
    return t;
  }();
  return table;
}

// Crossings of the unit circle and the ellipse, sampled on one of the curves:
// at most two per sample interval, kept on the stack (no allocation per pair).
constexpr int kMaxCrossings = 2 * kSamples;
struct Crossings {
  double x[kMaxCrossings], y[kMaxCrossings];  // uninitialised beyond n
  int n = 0;
  void add(cv::Point2d q) {
    x[n] = q.x;
    y[n++] = q.y;
  }
};

// On the unit circle the ellipse's implicit function is a trigonometric
// polynomial of degree 2, g(t) = g0 + b1 cos t + c1 sin t + b2 cos 2t + c2 sin 2t,
// so |g''| <= K = |(b1, c1)| + 4 |(b2, c2)|. Between two samples h apart whose
// values have the same sign, g can change sign only where min(|g(lo)|,
// |g(hi)|) <= K h^2 / 8 (g lies within K t (h - t) / 2 of the chord).
struct Trig2 {
  double g0, b1, c1, b2, c2;
};
Trig2 trig2(const Param& e) {
  const double n00 = e.N(0, 0), n01 = e.N(0, 1), n11 = e.N(1, 1), cx = e.c.x, cy = e.c.y;
  return {0.5 * (n00 + n11) + n00 * cx * cx + 2 * n01 * cx * cy + n11 * cy * cy - 1.0, -2 * (n00 * cx + n01 * cy),
          -2 * (n01 * cx + n11 * cy), 0.5 * (n00 - n11), n01};
}

// The crossing in [lo, hi] (g - kOnCurve changes sign: glo, ghi), as a point of
// the circle: Newton's method on the trigonometric polynomial (g and g' from
// one cos, sin), kept inside the shrinking bracket (bisection where a step
// leaves it), from the secant guess; quadratic convergence: ~3-4 evaluations
// to full precision where regula falsi took ~8.
cv::Point2d newton_root_on_circle(const Trig2& p, double lo, double hi, double glo, double ghi) {
  glo -= kOnCurve;
  ghi -= kOnCurve;
  double t = (lo * ghi - hi * glo) / (ghi - glo);
  if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
  double c = std::cos(t), s = std::sin(t);
  for (int i = 0; i < 40; ++i) {
    const double c2t = c * c - s * s, s2t = 2 * c * s;
    const double gt = p.g0 + p.b1 * c + p.c1 * s + p.b2 * c2t + p.c2 * s2t - kOnCurve;
    const double dg = -p.b1 * s + p.c1 * c - 2 * p.b2 * s2t + 2 * p.c2 * c2t;
    const double step = gt / dg;
    if (std::fabs(step) < 1e-13) {
      // Converged (the step is below the old bracketing's 1e-13): the last
      // step rotates (c, s) to first order, exact to step^2 < 1e-26.
      const double c0 = c;
      c += s * step;
      s -= c0 * step;
      break;
    }
    if ((gt < 0) == (glo < 0)) {
      lo = t;
    } else {
      hi = t;
    }
    t -= step;
    if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
    c = std::cos(t);
    s = std::sin(t);
    if (hi - lo < 1e-13) break;
  }
  return {c, s};
}

// A point of (lo, hi) where g is on the other side of kOnCurve than at both
// ends (a pair of crossings between two samples: the circle poking out of the
// ellipse, or into it, near tangency), found by bisection where the bound above
// allows a sign change; false when the bound rules one out or the interval
// falls below ~1e-7 rad (a sliver of relative area < 1e-20).
template <class F>
bool hidden_sign_change(F g, double lo, double hi, double glo, double ghi, double K, int depth, double& tm,
                        double& gm) {
  const double h = hi - lo;
  if (std::min(std::fabs(glo - kOnCurve), std::fabs(ghi - kOnCurve)) > K * h * h * 0.125 || depth == 0) return false;
  const double m = 0.5 * (lo + hi), g_m = g(m);
  if (in(g_m) != in(glo)) {
    tm = m;
    gm = g_m;
    return true;
  }
  return hidden_sign_change(g, lo, m, glo, g_m, K, depth - 1, tm, gm) ||
         hidden_sign_change(g, m, hi, g_m, ghi, K, depth - 1, tm, gm);
}

Crossings crossings_on_circle(const Param& e) {
  Crossings out;
  const auto& u = unit_samples();
  auto g = [&](double t) { return e.f({std::cos(t), std::sin(t)}); };
  const Trig2 tp = trig2(e);
  const double K = std::hypot(tp.b1, tp.c1) + 4 * std::hypot(tp.b2, tp.c2);
  const double h = kTwoPi / kSamples, near = K * h * h * 0.125;
  double g0 = e.f(u[0]);
  for (int k = 1; k <= kSamples; ++k) {
    const double g1 = e.f(u[k]);
    const double lo = kTwoPi * (k - 1) / kSamples, hi = kTwoPi * k / kSamples;
    // g at the interval's end as g(hi) computes it: the table's sample is
    // that same cos, sin but for the last one (u[kSamples] is u[0] exactly).
    if (in(g0) != in(g1)) {
      out.add(newton_root_on_circle(tp, lo, hi, g0, k < kSamples ? g1 : g(hi)));
    } else if (std::min(std::fabs(g0 - kOnCurve), std::fabs(g1 - kOnCurve)) <= near) {
      const double ghi = k < kSamples ? g1 : g(hi);
      double tm, gm;
      if (hidden_sign_change(g, lo, hi, g0, ghi, K, 24, tm, gm)) {
        out.add(newton_root_on_circle(tp, lo, tm, g0, gm));
        out.add(newton_root_on_circle(tp, tm, hi, gm, ghi));
      }
    }
    g0 = g1;
  }
  return out;
}

// The number of crossings crossings_on_ellipse finds (its sign changes).
int crossing_count_on_ellipse(const Param& e) {
  const auto& u = unit_samples();
  auto at = [&](const cv::Point2d& cs) { return e.c + e.a * cs.x * e.e1 + e.b * cs.y * e.e2; };
  cv::Point2d p0 = at(u[0]);
  bool in0 = in(p0.dot(p0) - 1.0);
  int n = 0;
  for (int k = 1; k <= kSamples; ++k) {
    const cv::Point2d p1 = at(u[k]);
    const bool in1 = in(p1.dot(p1) - 1.0);
    n += in0 != in1;
    in0 = in1;
  }
  return n;
}

Crossings crossings_on_ellipse(const Param& e) {
  Crossings out;
  const auto& u = unit_samples();
  auto at = [&](const cv::Point2d& cs) { return e.c + e.a * cs.x * e.e1 + e.b * cs.y * e.e2; };
  auto g = [&](double t) {
    const cv::Point2d p = e.at(t);
    return p.dot(p) - 1.0;
  };
  cv::Point2d p0 = at(u[0]);
  double g0 = p0.dot(p0) - 1.0;
  for (int k = 1; k <= kSamples; ++k) {
    const cv::Point2d p1 = at(u[k]);
    const double g1 = p1.dot(p1) - 1.0;
    if (in(g0) != in(g1)) {
      const double hi = kTwoPi * k / kSamples;
      out.add(e.at(bracketed_root(g, kTwoPi * (k - 1) / kSamples, hi, g0, k < kSamples ? g1 : g(hi))));
    }
    g0 = g1;
  }
  return out;
}

// Intersection area of convex polygons (Sutherland-Hodgman); fallback for
// tangencies, where the crossing count is odd.
double polygon_area(const std::vector<cv::Point2d>& p) {
  double s = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const auto& u = p[i];
    const auto& v = p[(i + 1) % p.size()];
    s += u.x * v.y - u.y * v.x;
  }
  return 0.5 * std::fabs(s);
}

double polygon_intersection_fallback(const Param& e) {
  const int n = 1024;
  std::vector<cv::Point2d> subject, clip;
  for (int k = 0; k < n; ++k) {
    const double t = kTwoPi * k / n;
    subject.push_back(e.at(t));
    clip.emplace_back(std::cos(t), std::sin(t));
  }
  for (int k = 0; k < n && !subject.empty(); ++k) {
    const cv::Point2d a = clip[k], b = clip[(k + 1) % n];
    auto side = [&](cv::Point2d p) { return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x); };
    std::vector<cv::Point2d> next;
    for (size_t i = 0; i < subject.size(); ++i) {
      const cv::Point2d p = subject[i], q = subject[(i + 1) % subject.size()];
      const double sp = side(p), sq = side(q);
      if (sp >= 0) next.push_back(p);
      if ((sp >= 0) != (sq >= 0)) next.push_back(p + (q - p) * (sp / (sp - sq)));
    }
    subject.swap(next);
  }
  return subject.size() < 3 ? 0.0 : polygon_area(subject);
}

}  // namespace

double intersection_area(const Ellipse& A, const Ellipse& B) {
  // Map A to the unit circle: M_A = U^T U (Cholesky), q = U (x - c_A).
  const double m00 = A.M(0, 0), m01 = A.M(0, 1), m11 = A.M(1, 1);
  const double u00 = std::sqrt(m00), u01 = m01 / u00, u11 = std::sqrt(m11 - u01 * u01);
  const cv::Matx22d U(u00, u01, 0, u11);
  const cv::Matx22d Ui = U.inv();
  const double jac = u00 * u11;  // area scale of the map
  const cv::Vec2d d = U * cv::Vec2d(B.c.x - A.c.x, B.c.y - A.c.y);
  const cv::Matx22d N = Ui.t() * B.M * Ui;
  const Param e = make_param({d[0], d[1]}, N);

  const double dist = std::hypot(e.c.x, e.c.y);
  double area_q;
  if (dist >= 1.0 + e.a) {
    area_q = 0;
  } else {
    // Sample the curve that shows the crossings best and keep the larger set:
    // a missed crossing pair only ever lowers the count.
    Crossings pts = crossings_on_circle(e);
    // An ellipse can cross the circle twice between two circle samples (a
    // thin one, or a tip poking out); sampled along the ellipse, those
    // crossings are far apart. The ellipse's samples are therefore counted
    // too (no trigonometry: the table's cos, sin), and its crossings found
    // when it shows more. (A pair of crossings missed by both bounds a sliver
    // of relative area < 1e-4.) Missed pairs once read as containment: near
    // tangency, the ellipse's first sample in the sliver as the ellipse inside
    // the circle (error 0.29 for a pair that barely touches); and a second,
    // small tip of an ellipse crossing the circle left out of the arcs (error
    // -0.66 for an ellipse almost inside the circle,
    // Overlap.EllipseTipBetweenCircleSamples).
    if (crossing_count_on_ellipse(e) > pts.n) pts = crossings_on_ellipse(e);
    if (pts.n == 0) {
      if (in(e.f({1.0, 0.0}))) {
        area_q = kPi;  // circle inside the ellipse
      } else if (in(e.at(0).dot(e.at(0)) - 1.0)) {
        area_q = kPi * e.a * e.b;  // ellipse inside the circle
      } else {
        area_q = 0;
      }
    } else if (pts.n % 2 == 1) {
      area_q = polygon_intersection_fallback(e);
    } else {
      double twice = 0;
      const size_t n = static_cast<size_t>(pts.n);
      double th[kMaxCrossings], tt[kMaxCrossings];
      for (size_t i = 0; i < n; ++i) {
        th[i] = wrap(std::atan2(pts.y[i], pts.x[i]));
        tt[i] = e.param_of({pts.x[i], pts.y[i]});
      }
      std::sort(th, th + n);
      std::sort(tt, tt + n);
      for (size_t i = 0; i < n; ++i) {
        double t0 = th[i], t1 = th[(i + 1) % n];
        if (t1 <= t0) t1 += kTwoPi;
        const double tm = 0.5 * (t0 + t1);
        if (in(e.f({std::cos(tm), std::sin(tm)}))) twice += t1 - t0;  // circle arc inside the ellipse
      }
      for (size_t i = 0; i < n; ++i) {
        double t0 = tt[i], t1 = tt[(i + 1) % n];
        if (t1 <= t0) t1 += kTwoPi;
        const cv::Point2d pm = e.at(0.5 * (t0 + t1));
        if (in(pm.dot(pm) - 1.0)) {  // ellipse arc inside the circle
          const cv::Point2d p0 = e.at(t0), p1 = e.at(t1);
          twice += e.a * e.b * (t1 - t0) + e.c.x * (p1.y - p0.y) - e.c.y * (p1.x - p0.x);
        }
      }
      area_q = 0.5 * twice;
    }
  }
  return area_q / jac;
}

double overlap_error(const Ellipse& a, const Ellipse& b) {
  const double inter = intersection_area(a, b);
  const double uni = ellipse_area(a) + ellipse_area(b) - inter;
  return uni > 0 ? 1.0 - inter / uni : 1.0;
}

}  // namespace fb

// Homography projection, ellipse mapping and the exact overlap error, checked
// against hand-computed values and closed forms (circle lens area) and against
// an independent polar integration of the intersection.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "harness/geometry/geometry2d.hpp"

using namespace fb;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Lens area of two circles of radius r whose centres are d apart.
double lens_area(double r, double d) {
  if (d >= 2 * r) return 0;
  return 2 * r * r * std::acos(d / (2 * r)) - 0.5 * d * std::sqrt(4 * r * r - d * d);
}

// Distance from p0 (inside e) to e's boundary along direction u.
double ray_exit(const Ellipse& e, cv::Point2d p0, cv::Point2d u) {
  const cv::Vec2d d(p0.x - e.c.x, p0.y - e.c.y), v(u.x, u.y);
  const double a = (v.t() * e.M * v)[0], b = 2 * (d.t() * e.M * v)[0], c = (d.t() * e.M * d)[0] - 1;
  return (-b + std::sqrt(b * b - 4 * a * c)) / (2 * a);
}

// Intersection area by polar integration around p0, a point inside both.
double polar_intersection(const Ellipse& a, const Ellipse& b, cv::Point2d p0, int n = 200000) {
  double s = 0;
  for (int k = 0; k < n; ++k) {
    const double t = 2 * kPi * (k + 0.5) / n;
    const cv::Point2d u(std::cos(t), std::sin(t));
    const double r = std::min(ray_exit(a, p0, u), ray_exit(b, p0, u));
    s += 0.5 * r * r;
  }
  return s * 2 * kPi / n;
}

Ellipse ellipse(cv::Point2d c, double a, double b, double phi) {
  const cv::Matx22d R(std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi));
  const cv::Matx22d D(1 / (a * a), 0, 0, 1 / (b * b));
  return {c, R * D * R.t()};
}
}  // namespace

TEST(Homography, ProjectsHandComputedPoints) {
  const cv::Matx33d A(2, 0, 1, 0, 3, -2, 0, 0, 1);
  const cv::Point2d p = apply_homography(A, {1, 1});
  EXPECT_DOUBLE_EQ(p.x, 3);
  EXPECT_DOUBLE_EQ(p.y, 1);
  // Projective: w = 0.001 * 100 + 1 = 1.1.
  const cv::Matx33d P(1, 0, 0, 0, 1, 0, 0.001, 0, 1);
  const cv::Point2d q = apply_homography(P, {100, 50});
  EXPECT_NEAR(q.x, 100 / 1.1, 1e-12);
  EXPECT_NEAR(q.y, 50 / 1.1, 1e-12);
}

TEST(Homography, JacobianMatchesFiniteDifferences) {
  const cv::Matx33d H(0.76, -0.30, 225.7, 0.33, 1.01, -77.0, 3.5e-4, -1.4e-5, 1);  // graffiti-like
  const cv::Point2d p(321.5, 210.25);
  const cv::Matx22d J = homography_jacobian(H, p);
  const double h = 1e-4;
  const cv::Point2d dx =
      (apply_homography(H, p + cv::Point2d(h, 0)) - apply_homography(H, p - cv::Point2d(h, 0))) / (2 * h);
  const cv::Point2d dy =
      (apply_homography(H, p + cv::Point2d(0, h)) - apply_homography(H, p - cv::Point2d(0, h))) / (2 * h);
  EXPECT_NEAR(J(0, 0), dx.x, 1e-7);
  EXPECT_NEAR(J(1, 0), dx.y, 1e-7);
  EXPECT_NEAR(J(0, 1), dy.x, 1e-7);
  EXPECT_NEAR(J(1, 1), dy.y, 1e-7);
}

TEST(Ellipse, AffineMapOfCircleIsHandComputedEllipse) {
  // Circle of radius 2 under x' = 2x + 5, y' = y / 2: semi-axes 4 and 1.
  const Ellipse c = circle({10, 20}, 2);
  const cv::Matx33d H(2, 0, 5, 0, 0.5, 0, 0, 0, 1);
  const Ellipse e = map_ellipse(c, H);
  EXPECT_NEAR(e.c.x, 25, 1e-12);
  EXPECT_NEAR(e.c.y, 10, 1e-12);
  EXPECT_NEAR(e.M(0, 0), 1.0 / 16, 1e-12);
  EXPECT_NEAR(e.M(1, 1), 1.0, 1e-12);
  EXPECT_NEAR(e.M(0, 1), 0.0, 1e-12);
  EXPECT_NEAR(ellipse_area(e), 4 * kPi, 1e-9);
  EXPECT_NEAR(ellipse_half_extent(e)[0], 4, 1e-12);
  EXPECT_NEAR(ellipse_half_extent(e)[1], 1, 1e-12);
  EXPECT_NEAR(ellipse_equivalent_radius(e), 2, 1e-12);
}

TEST(Ellipse, RotationKeepsCirclesAndShearMatchesFormula) {
  const double t = 0.7;
  const cv::Matx33d R(std::cos(t), -std::sin(t), 3, std::sin(t), std::cos(t), 4, 0, 0, 1);
  const Ellipse e = map_ellipse(circle({0, 0}, 3), R);
  EXPECT_NEAR(e.M(0, 0), 1.0 / 9, 1e-12);
  EXPECT_NEAR(e.M(1, 1), 1.0 / 9, 1e-12);
  EXPECT_NEAR(e.M(0, 1), 0, 1e-12);
  // Shear x' = x + y: M' = (A A^T)^-1 = [[1, -1], [-1, 2]] for the unit circle.
  const Ellipse s = map_ellipse(circle({0, 0}, 1), cv::Matx33d(1, 1, 0, 0, 1, 0, 0, 0, 1));
  EXPECT_NEAR(s.M(0, 0), 1, 1e-12);
  EXPECT_NEAR(s.M(0, 1), -1, 1e-12);
  EXPECT_NEAR(s.M(1, 1), 2, 1e-12);
}

TEST(Overlap, CirclePairsMatchTheLensFormula) {
  for (double d : {0.0, 0.1, 0.5, 1.0, 1.5, 1.99}) {
    const Ellipse a = circle({0, 0}, 1), b = circle({d, 0}, 1);
    const double inter = lens_area(1, d);
    EXPECT_NEAR(intersection_area(a, b), inter, 1e-7) << "d = " << d;
    EXPECT_NEAR(overlap_error(a, b), 1 - inter / (2 * kPi - inter), 1e-7) << "d = " << d;
  }
}

TEST(Overlap, ContainedDisjointAndIdentical) {
  EXPECT_NEAR(overlap_error(circle({5, 5}, 1), circle({5, 5}, 0.5)), 0.75, 1e-9);  // IoU = 1/4
  EXPECT_NEAR(overlap_error(circle({5, 5}, 0.5), circle({5.1, 5}, 2)), 1 - 0.25 / 4, 1e-9);
  EXPECT_DOUBLE_EQ(overlap_error(circle({0, 0}, 1), circle({3, 0}, 1)), 1.0);
  EXPECT_NEAR(overlap_error(circle({0, 0}, 1), circle({0, 0}, 1)), 0.0, 1e-9);
  const Ellipse e = ellipse({1, 2}, 3, 1, 0.4);
  EXPECT_NEAR(overlap_error(e, e), 0.0, 1e-9);
}

TEST(Overlap, ConcentricEllipseAndCircle) {
  // Unit circle and the ellipse a = 2, b = 1/2: the curves cross at x^2 = 0.8,
  // y^2 = 0.2 (polar angle atan(1/2)); per quadrant the intersection is the
  // circle sector up to atan(1/2) plus the ellipse sector (ab/2)(pi/2 -
  // atan((a/b) tan t0)) = (1/2) atan(1/2), so the area is 4 atan(1/2).
  const Ellipse c = circle({0, 0}, 1), e = ellipse({0, 0}, 2, 0.5, 0);
  EXPECT_NEAR(intersection_area(c, e), 4 * std::atan(0.5), 1e-8);
  EXPECT_NEAR(polar_intersection(c, e, {0, 0}), 4 * std::atan(0.5), 1e-6);  // the oracle itself
  // Rotating both together changes nothing.
  EXPECT_NEAR(intersection_area(c, ellipse({0, 0}, 2, 0.5, 1.0)), 4 * std::atan(0.5), 1e-8);
}

TEST(Overlap, RandomPairsAgreeWithPolarIntegration) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  int checked = 0;
  for (int k = 0; k < 60; ++k) {
    const Ellipse a = ellipse({U(rng) * 4, U(rng) * 4}, 0.5 + 3 * U(rng), 0.5 + 3 * U(rng), kPi * U(rng));
    // B's centre inside A so that A's centre... use a point inside both: B centred inside A.
    const cv::Point2d off(U(rng) - 0.5, U(rng) - 0.5);
    const Ellipse b = ellipse(a.c + off * 0.8, 0.5 + 3 * U(rng), 0.5 + 3 * U(rng), kPi * U(rng));
    const cv::Point2d p0 = a.c + off * 0.4;  // on the segment between the centres
    const cv::Vec2d da(p0.x - a.c.x, p0.y - a.c.y), db(p0.x - b.c.x, p0.y - b.c.y);
    if ((da.t() * a.M * da)[0] >= 1 || (db.t() * b.M * db)[0] >= 1) continue;
    const double ref = polar_intersection(a, b, p0, 40000);
    EXPECT_NEAR(intersection_area(a, b), ref, 1e-5 * std::max(1.0, ref)) << "pair " << k;
    ++checked;
  }
  EXPECT_GT(checked, 40);
}

// An ellipse (semi-axes ~31.6 and ~17.1 px) almost inside a circle of radius
// 30, its centre 1.54 px away: it pokes out at both ends of its major axis,
// the second tip (0.3% of the radius) between two of the circle's samples.
// intersection_area once missed that tip's crossings and returned the
// circle's area (overlap error -0.66); a pair from the default suite
// (orb.opencv, leuvenA viewpoint@50, in the normalised frame). Reference:
// polar integration about B's centre (inside both); the error lies above the
// 0.4 threshold (a grid count at 0.05 px gives 1661.5 px^2, error 0.420).
TEST(Overlap, EllipseTipBetweenCircleSamples) {
  const Ellipse a{{474.85446166992188, 209.43362426757812},
                  cv::Matx22d(0.0011111111111111111, 0, 0, 0.0011111111111111111)};
  const Ellipse b{{473.31986807878889, 209.30509717630025},
                  cv::Matx22d(0.0010072552983923979, 0.00010400035847550036, 0.00010400035847550036,
                              0.0034073807321622069)};
  const double ref = polar_intersection(a, b, b.c);
  EXPECT_NEAR(intersection_area(a, b), ref, 1e-5 * ref);
  EXPECT_NEAR(intersection_area(b, a), ref, 1e-5 * ref);
  EXPECT_NEAR(overlap_error(a, b), 0.4199, 1e-3);
}

// Intersection area by counting the points of a square grid of spacing h that
// lie in both (a second oracle, independent of the polar one: no ray geometry).
double grid_intersection(const Ellipse& a, const Ellipse& b, double h) {
  const cv::Vec2d ea = ellipse_half_extent(a);
  auto inside = [](const Ellipse& e, double x, double y) {
    const cv::Vec2d d(x - e.c.x, y - e.c.y);
    return (d.t() * e.M * d)[0] <= 1;
  };
  long count = 0;
  for (double y = a.c.y - ea[1] + 0.5 * h; y < a.c.y + ea[1]; y += h)
    for (double x = a.c.x - ea[0] + 0.5 * h; x < a.c.x + ea[0]; x += h) count += inside(a, x, y) && inside(b, x, y);
  return count * h * h;
}

// A circle of radius 30 and an ellipse of semi-axes ~52/27 px whose centre is
// ~3.5 px away: the ellipse crosses the circle at two far-apart points and the
// circle pokes out of it between two of the circle's samples (a sliver ~0.05
// rad wide, |g| ~1e-3 at both samples), where the ellipse's own samples miss it
// too. The midpoint of the circle's long inside arc fell into that sliver, so
// the arc read as outside: 520.6 instead of 2622.1 px^2 (5x off). The 2 such
// pairs of 200,000 random ones (closing-kernels.md's stress test); now found by
// the curvature bound on the circle's samples. References: polar integration
// about B's centre (inside both) and a 0.05 px grid count (agrees to ~1e-4).
TEST(Overlap, CircleSliverOutsideTheEllipseBetweenSamples) {
  const Ellipse a = circle({0, 0}, 30);
  const Ellipse bs[] = {{{2.4915403414626827, 2.4390101378389661},
                         cv::Matx22d(0.0011271463355648297, 0.00046497028394756451, 0.00046497028394756451,
                                     0.00065864785145158204)},
                        {{2.633320454814041, -1.7184835474310889},
                         cv::Matx22d(0.0008438718578568325, -0.00049592393032404035, -0.00049592393032404035,
                                     0.00091737603097332007)}};
  const double expected[] = {2622.06, 2650.03};  // the stress test's polar reference (4,000 rays)
  for (int i = 0; i < 2; ++i) {
    const Ellipse& b = bs[i];
    const double ref = polar_intersection(a, b, b.c);
    EXPECT_NEAR(ref, expected[i], 0.01);
    EXPECT_NEAR(grid_intersection(a, b, 0.05), ref, 5e-4 * ref) << "pair " << i;  // the two oracles agree
    EXPECT_NEAR(intersection_area(a, b), ref, 1e-5 * ref) << "pair " << i;
    EXPECT_NEAR(intersection_area(b, a), ref, 1e-5 * ref) << "pair " << i;
  }
}

// The stress test of closing-kernels.md in test size: random pairs of a radius
// 30 circle and an ellipse of area x e^+-0.25, aspect e^+-0.5 and centre within
// +-3 px (the near-tangent, four-crossing shapes of detector regions on a
// viewpoint change) against polar integration about B's centre (4,000 rays:
// ~1e-7 relative on these smooth boundaries; tolerance 1e-4 relative). The
// full 200,000-pair run (a one-off) found 2 pairs off by > 0.1 % before the
// fix (the test above) and none after.
TEST(Overlap, NearlyEqualCircleEllipsePairsAgreeWithPolarIntegration) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0, 1);
  const Ellipse a = circle({0, 0}, 30);
  for (int k = 0; k < 3000; ++k) {
    const double s = 30 * std::exp(0.5 * (U(rng) - 0.5)), asp = std::exp(U(rng) - 0.5), th = kPi * U(rng);
    const cv::Point2d c(6 * (U(rng) - 0.5), 6 * (U(rng) - 0.5));
    const Ellipse b = ellipse(c, s * asp, s / asp, th);
    const double ref = polar_intersection(a, b, c, 4000);
    ASSERT_NEAR(intersection_area(a, b), ref, 1e-4 * ref) << "pair " << k;
  }
}

// Three candidate pairs of the default suite (dumped with %a from
// region_pairs: natural-transforms harris.opencv leuvenA viewpoint@30 (103,123),
// fast.opencv leuvenA viewpoint@50 (519,346), synthetic-transforms
// harris-laplace shapes-1 viewpoint@60 (57,54)) whose overlap error main's code
// (260e42e) got wrong by 6.0e-8, 8.3e-6 and 2.5e-6: near-tangent crossings
// hidden between samples. Reference: polar integration about a centre inside
// both (200,000 rays; agrees with a 400,000-ray long double run to < 2e-13);
// tolerance 1e-9 on the overlap error. The first one moved a greedy match and
// the case's localisation error by 6 % (closing-overlap.md, "Settled").
TEST(Overlap, DefaultSuitePairsMainGotWrongAgreeWithPolarIntegration) {
  struct Raw {
    double ax, ay, a00, a01, a11, bx, by, b00, b01, b11;
  };
  const Raw raw[] = {{0x1.d7c9b2p+8, 0x1.a22b62p+7, 0x1.23456789abcdfp-10, 0x0p+0, 0x1.23456789abcdfp-10,
                      0x1.df28765eedd7ep+8, 0x1.a6e1788c8341p+7, 0x1.11315e6acb16fp-11, 0x1.1f36084f16e3bp-16,
                      0x1.cc7fbb268d3a5p-11},
                     {0x1.47p+8, 0x1.11p+8, 0x1.23456789abcdfp-10, 0x0p+0, 0x1.23456789abcdfp-10, 0x1.4825200aa92b5p+8,
                      0x1.1158bdb84ca33p+8, 0x1.cfccd53b8d961p-12, -0x1.6e1ef5234aa66p-15, 0x1.1d55e1fc621b6p-10},
                     {0x1.762504p+4, 0x1.912dbp+7, 0x1.23456789abcep-10, 0x0p+0, 0x1.23456789abcep-10,
                      0x1.82c776ff96ae7p+4, 0x1.9213bb7594d67p+7, 0x1.210c88bdcb73fp-10, 0x1.1deacb631b5e2p-13,
                      0x1.9c48aa6f67c4dp-10}};
  const double main_value[] = {0.391329175626, 0.376760396158, 0.165521000903};  // main's (wrong) overlap errors
  auto inside = [](const Ellipse& e, cv::Point2d p) {
    const cv::Vec2d d(p.x - e.c.x, p.y - e.c.y);
    return (d.t() * e.M * d)[0] < 1;
  };
  for (int i = 0; i < 3; ++i) {
    const Raw& r = raw[i];
    const Ellipse a{{r.ax, r.ay}, cv::Matx22d(r.a00, r.a01, r.a01, r.a11)};
    const Ellipse b{{r.bx, r.by}, cv::Matx22d(r.b00, r.b01, r.b01, r.b11)};
    const cv::Point2d p0 = inside(a, b.c) ? b.c : a.c;
    ASSERT_TRUE(inside(a, p0) && inside(b, p0)) << "pair " << i;
    const double inter = polar_intersection(a, b, p0);
    const double ref = 1 - inter / (ellipse_area(a) + ellipse_area(b) - inter);
    EXPECT_GT(std::fabs(ref - main_value[i]), 5e-8) << "pair " << i;  // main's value is off
    EXPECT_NEAR(overlap_error(a, b), ref, 1e-9) << "pair " << i;
    EXPECT_NEAR(overlap_error(b, a), ref, 1e-9) << "pair " << i;
  }
}

TEST(Overlap, InvariantToCommonSimilarity) {
  const Ellipse a = ellipse({3, 4}, 2, 1, 0.3), b = ellipse({3.5, 4.2}, 1.5, 1.2, 1.1);
  const double e0 = overlap_error(a, b);
  // Scale both shapes and centres by 7 about the origin.
  const Ellipse a7{a.c * 7, a.M * (1.0 / 49)}, b7{b.c * 7, b.M * (1.0 / 49)};
  EXPECT_NEAR(overlap_error(a7, b7), e0, 1e-9);
  EXPECT_NEAR(overlap_error(b, a), e0, 1e-9);
}

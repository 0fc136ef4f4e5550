// Repeatability: hand-made keypoint sets with known answers, the identity and
// integer translations for every detector, and the spatial index against a
// brute-force reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "harness/app/builtin.hpp"
#include "datasets/images2d.hpp"
#include "detectors/detector2d.hpp"
#include "harness/core/errors.hpp"
#include "harness/geometry/geometry2d.hpp"
#include "harness/metrics/repeatability2d.hpp"
#include "datasets/transforms2d.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

cv::KeyPoint kp(float x, float y, float size) { return cv::KeyPoint(cv::Point2f(x, y), size); }

std::vector<cv::KeyPoint> project(const std::vector<cv::KeyPoint>& a, const cv::Matx33d& H) {
  std::vector<cv::KeyPoint> b;
  for (const auto& k : a) {
    const cv::Point2d p = apply_homography(H, {k.pt.x, k.pt.y});
    // Scale the size by the local area change, so the projected circle has the same area.
    const double s = std::sqrt(std::fabs(cv::determinant(homography_jacobian(H, {k.pt.x, k.pt.y}))));
    b.push_back(kp(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(k.size * s)));
  }
  return b;
}

TEST(Repeatability, HandMadeSetsGiveKnownCounts) {
  const cv::Size sz(200, 200);
  std::vector<cv::KeyPoint> a = {kp(50, 50, 10), kp(100, 100, 10), kp(150, 60, 10)};
  std::vector<cv::KeyPoint> b = a;
  b[2].pt.y += 50;  // far beyond the 4 sqrt(ab) = 20 px candidate radius
  const auto r = evaluate_repeatability(a, b, cv::Matx33d::eye(), sz, sz);
  EXPECT_EQ(r.n_a_common, 3);
  EXPECT_EQ(r.n_b_common, 3);
  EXPECT_EQ(r.correspondences, 2);
  EXPECT_NEAR(r.repeatability, 2.0 / 3.0, 1e-12);
  EXPECT_EQ(r.point_correspondences, 2);
  EXPECT_NEAR(r.localisation_error, 0.0, 1e-9);
}

TEST(Repeatability, MatchingIsOneToOne) {
  const cv::Size sz(200, 200);
  // Two A regions on the same spot, one B region: one correspondence.
  const std::vector<cv::KeyPoint> a = {kp(80, 80, 12), kp(80.5f, 80, 12)};
  const std::vector<cv::KeyPoint> b = {kp(80.2f, 80, 12)};
  const auto r = evaluate_repeatability(a, b, cv::Matx33d::eye(), sz, sz);
  EXPECT_EQ(r.correspondences, 1);
  EXPECT_DOUBLE_EQ(r.repeatability, 1.0);  // min(2, 1) = 1
  EXPECT_EQ(r.point_correspondences, 1);
}

TEST(Repeatability, ScaleNormalisationFollowsVgg) {
  // Circles of radius 2 and 2 with centres 1.5 px apart: plain overlap error is
  // large (0.46), but VGG scales shapes to radius 30 and keeps the offset, so
  // the normalised error is small and the pair matches.
  const cv::Size sz(200, 200);
  const std::vector<cv::KeyPoint> a = {kp(100, 100, 4)}, b = {kp(101.5f, 100, 4)};
  RepeatabilityOptions plain;
  plain.normalised_radius = 0;
  EXPECT_EQ(evaluate_repeatability(a, b, cv::Matx33d::eye(), sz, sz, plain).correspondences, 0);
  EXPECT_EQ(evaluate_repeatability(a, b, cv::Matx33d::eye(), sz, sz).correspondences, 1);
  // The point version: 1.5 px is not < 1.5 px.
  EXPECT_EQ(evaluate_repeatability(a, b, cv::Matx33d::eye(), sz, sz).point_correspondences, 0);
}

TEST(Repeatability, CommonPartExcludesRegionsLeavingEitherImage) {
  const cv::Size sz(200, 200);
  const cv::Matx33d shift(1, 0, 50, 0, 1, 0, 0, 0, 1);  // B = A shifted right by 50
  // A keypoint at x = 170 projects to 220, outside B: not in the common part (VGG).
  const std::vector<cv::KeyPoint> a = {kp(60, 100, 10), kp(170, 100, 10)};
  const std::vector<cv::KeyPoint> b = project(a, shift);
  const auto vgg = evaluate_repeatability(a, b, shift, sz, sz);
  EXPECT_EQ(vgg.n_a_common, 1);
  EXPECT_EQ(vgg.n_b_common, 1);
  EXPECT_DOUBLE_EQ(vgg.repeatability, 1.0);
  // OpenCV's filter keeps the A region (inside image A) even though its projection is not in B.
  RepeatabilityOptions cvopt;
  cvopt.common_part = RepeatabilityOptions::CommonPart::OpenCv;
  const auto cvr = evaluate_repeatability(a, b, shift, sz, sz, cvopt);
  EXPECT_EQ(cvr.n_a_common, 2);
  // b[1] lies outside image B (no detector would report it), yet OpenCV's
  // filter keeps it because its projection lies inside image A.
  EXPECT_EQ(cvr.n_b_common, 2);
  // A region whose bounding box crosses the border is dropped.
  const std::vector<cv::KeyPoint> edge = {kp(3, 100, 10)};
  EXPECT_EQ(evaluate_repeatability(edge, edge, cv::Matx33d::eye(), sz, sz).n_a_common, 0);
  EXPECT_TRUE(std::isnan(evaluate_repeatability(edge, edge, cv::Matx33d::eye(), sz, sz).repeatability));
}

TEST(Repeatability, ExactUnderAKnownHomography) {
  // Projecting keypoints through the graffiti homography (with sizes following
  // the local area change) gives repeatability 1 over the common part.
  const cv::Matx33d H(7.6285898e-01, -2.9922929e-01, 2.2567123e+02, 3.3443473e-01, 1.0143901e+00, -7.6999973e+01,
                      3.4663091e-04, -1.4364524e-05, 1.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> ux(0, 800), uy(0, 640), us(4, 30);
  std::vector<cv::KeyPoint> a;
  for (int i = 0; i < 400; ++i) a.push_back(kp(ux(rng), uy(rng), us(rng)));
  const auto r = evaluate_repeatability(a, project(a, H), H, {800, 640}, {800, 640});
  ASSERT_GT(r.n_a_common, 50);
  // Projected circles are ellipses mapped back through a second linearisation,
  // so a region on the border of the common part may fall either side.
  EXPECT_NEAR(r.n_a_common, r.n_b_common, 2);
  EXPECT_DOUBLE_EQ(r.repeatability, 1.0);
  EXPECT_DOUBLE_EQ(r.point_repeatability, 1.0);
  EXPECT_LT(r.localisation_error, 1e-3);
}

// Brute-force reference: every pair, same rules, no spatial index.
int brute_force_correspondences(const std::vector<cv::KeyPoint>& a, const std::vector<cv::KeyPoint>& b,
                                const cv::Matx33d& H, cv::Size sa, cv::Size sb) {
  auto inside = [](const Ellipse& e, cv::Size s) {
    const cv::Vec2d h = ellipse_half_extent(e);
    return e.c.x - h[0] > 0 && e.c.x + h[0] < s.width && e.c.y - h[1] > 0 && e.c.y + h[1] < s.height;
  };
  std::vector<Ellipse> ra, rb;
  for (const auto& k : a) {
    const Ellipse e = keypoint_region(k, 1);
    if (inside(e, sa) && inside(map_ellipse(e, H), sb)) ra.push_back(e);
  }
  for (const auto& k : b) {
    const Ellipse e = keypoint_region(k, 1);
    const Ellipse p = map_ellipse(e, H.inv());
    if (inside(e, sb) && inside(p, sa)) rb.push_back(p);
  }
  struct P {
    double e;
    int i, j;
  };
  std::vector<P> ps;
  for (size_t i = 0; i < ra.size(); ++i)
    for (size_t j = 0; j < rb.size(); ++j) {
      const double r = ellipse_equivalent_radius(ra[i]);
      if (cv::norm(ra[i].c - rb[j].c) >= 4 * r) continue;
      const double err = overlap_error(scale_shape(ra[i], 30 / r), scale_shape(rb[j], 30 / r));
      if (err < 0.4) ps.push_back({err, static_cast<int>(i), static_cast<int>(j)});
    }
  std::sort(ps.begin(), ps.end(),
            [](const P& x, const P& y) { return std::tie(x.e, x.i, x.j) < std::tie(y.e, y.i, y.j); });
  std::vector<char> ua(ra.size()), ub(rb.size());
  int n = 0;
  for (const auto& p : ps)
    if (!ua[p.i] && !ub[p.j]) {
      ua[p.i] = ub[p.j] = 1;
      ++n;
    }
  return n;
}

TEST(Repeatability, SpatialIndexMatchesBruteForce) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> ux(0, 640), uy(0, 480), us(3, 40), un(-2, 2);
  const cv::Matx33d H = rotation_homography({640, 480}, 20) * scale_homography({640, 480}, 1.1);
  std::vector<cv::KeyPoint> a, b;
  for (int i = 0; i < 600; ++i) a.push_back(kp(ux(rng), uy(rng), us(rng)));
  b = project(a, H);
  for (auto& k : b) {  // perturb positions and sizes; add clutter
    k.pt.x += un(rng);
    k.pt.y += un(rng);
    k.size *= 1 + 0.1f * un(rng);
  }
  for (int i = 0; i < 300; ++i) b.push_back(kp(ux(rng), uy(rng), us(rng)));
  const auto r = evaluate_repeatability(a, b, H, {640, 480}, {640, 480});
  const int ref = brute_force_correspondences(a, b, H, {640, 480}, {640, 480});
  EXPECT_GT(ref, 100);
  EXPECT_EQ(r.correspondences, ref);
}

// The overlap bound (RepeatabilityOptions::overlap_bound) must not change any
// result: the same region pairs with bit-identical overlap errors, the same
// correspondences, as the path that computes every candidate exactly. Dense
// circles (many overlapping neighbours) and sheared ellipses (whose extent
// differs along the centres' direction) under a homography with perspective;
// with and without the scale normalisation. (This test found a near-tangent pair that
// intersection_area read as contained, error 0.29 for two ellipses that
// barely touch, which the bound rightly rejected: fixed in geometry2d.cpp.)
TEST(Repeatability, OverlapBoundGivesBitIdenticalPairs) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> ux(0, 640), uy(0, 480), us(3, 40), un(-2, 2), ua(-0.02f, 0.02f);
  cv::Matx33d H = rotation_homography({640, 480}, 15) * scale_homography({640, 480}, 1.2);
  H(2, 0) = 1e-4;
  std::vector<cv::KeyPoint> a, b;
  for (int i = 0; i < 3000; ++i) a.push_back(kp(ux(rng), uy(rng), us(rng)));
  b = project(a, H);
  for (auto& k : b) {
    k.pt.x += un(rng);
    k.pt.y += un(rng);
    k.size *= 1 + 0.1f * un(rng);
  }
  std::vector<AffineShape> sa, sb;
  for (const auto& k : a) {
    const double r = k.size / 2, e = ua(rng) * 30;  // eccentric ellipses around the circle's area
    sa.push_back({static_cast<float>((1 + e) / (r * r)), static_cast<float>(ua(rng) / (r * r)),
                  static_cast<float>(1 / ((1 + e) * r * r))});
  }
  for (const auto& k : b) {
    const double r = k.size / 2;
    sb.push_back(
        {static_cast<float>(1 / (r * r)), static_cast<float>(ua(rng) / (r * r)), static_cast<float>(1 / (r * r))});
  }
  for (const bool shapes : {false, true})
    for (const double norm : {30.0, 0.0}) {
      RepeatabilityOptions on, off;
      on.normalised_radius = off.normalised_radius = norm;
      off.overlap_bound = false;
      const std::vector<AffineShape> none;
      const RegionPairs p1 = region_pairs(a, b, H, {640, 480}, {640, 480}, on, shapes ? sa : none, shapes ? sb : none);
      const RegionPairs p0 = region_pairs(a, b, H, {640, 480}, {640, 480}, off, shapes ? sa : none, shapes ? sb : none);
      // The bound must reject most candidates here (issue #15: "most candidate pairs").
      EXPECT_GT(p1.bounded_pairs, p1.candidate_pairs) << "shapes " << shapes << " norm " << norm;
      EXPECT_EQ(p1.candidate_pairs + p1.bounded_pairs, p0.candidate_pairs);
      ASSERT_EQ(p1.pairs.size(), p0.pairs.size());
      EXPECT_GT(p0.pairs.size(), 1000u);
      for (size_t k = 0; k < p0.pairs.size(); ++k) {
        EXPECT_EQ(p1.pairs[k].i, p0.pairs[k].i);
        EXPECT_EQ(p1.pairs[k].j, p0.pairs[k].j);
        EXPECT_EQ(p1.pairs[k].error, p0.pairs[k].error);  // bit-identical
      }
      const RepeatabilityResult r1 =
          evaluate_repeatability(a, b, H, {640, 480}, {640, 480}, on, shapes ? sa : none, shapes ? sb : none);
      const RepeatabilityResult r0 =
          evaluate_repeatability(a, b, H, {640, 480}, {640, 480}, off, shapes ? sa : none, shapes ? sb : none);
      EXPECT_EQ(r1.matches, r0.matches);
      EXPECT_EQ(r1.mean_overlap_error, r0.mean_overlap_error);
    }
}

// ---- properties of every registered detector ----

class DetectorProperty : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Detector2D> det() const {
    const Registry& r = builtin_registry();
    return r.create<Detector2D>(r.resolve(GetParam(), "detector2d", "$"));
  }
};

TEST_P(DetectorProperty, IdentityGivesRepeatabilityOne) {
  const cv::Mat img = fbtest::to_gray_for_test(synthetic_image(SyntheticKind::Shapes, {480, 360}, 21));
  const auto d = det();
  auto a = d->detect(img), b = d->detect(img);
  ASSERT_GT(a.size(), 10u) << GetParam();
  const auto r = evaluate_repeatability(a, b, cv::Matx33d::eye(), img.size(), img.size());
  EXPECT_DOUBLE_EQ(r.repeatability, 1.0) << GetParam();
  EXPECT_DOUBLE_EQ(r.point_repeatability, 1.0) << GetParam();
}

// Every detector that builds from its defaults and computes from the pixels
// it is given: an external command needs its template (extra
// "required_params"), features.file (origin "file") reads features computed
// elsewhere (tests/test_feature_files.cpp checks it).
std::vector<std::string> detectors_with_defaults() {
  std::vector<std::string> out;
  for (const auto* c : builtin_registry().list("detector2d"))
    if (!c->extra.contains("required_params") && c->origin != "file") out.push_back(c->name);
  return out;
}

INSTANTIATE_TEST_SUITE_P(AllDetectors, DetectorProperty, ::testing::ValuesIn(detectors_with_defaults()),
                         [](const auto& info) { return fbtest::param_name(info.param); });

// Translation covariance: single-scale detectors on pixel grids are exactly
// covariant under integer shifts (content kept 40 px from every border so that
// no detection depends on the border rule).
class IntegerTranslation : public ::testing::TestWithParam<std::string> {};

TEST_P(IntegerTranslation, GivesRepeatabilityOne) {
  cv::Mat canvas(360, 480, CV_8UC3, cv::Scalar(120, 120, 120));
  synthetic_image(SyntheticKind::Shapes, {400, 280}, 8).copyTo(canvas(cv::Rect(40, 40, 400, 280)));
  const Registry& reg = builtin_registry();
  const auto d = reg.create<Detector2D>(reg.resolve(GetParam(), "detector2d", "$"));
  const auto t = reg.create<Transform2D>(reg.resolve("translation", "transform2d", "$"));
  for (double shift : {1.0, 7.0, -13.0}) {
    const TransformedImage ti = t->apply(canvas, shift, 0);
    const auto a = d->detect(fbtest::to_gray_for_test(canvas));
    const auto b = d->detect(fbtest::to_gray_for_test(ti.image));
    const auto r = evaluate_repeatability(a, b, ti.H, canvas.size(), canvas.size());
    EXPECT_DOUBLE_EQ(r.repeatability, 1.0) << GetParam() << " shift " << shift;
    EXPECT_DOUBLE_EQ(r.point_repeatability, 1.0) << GetParam() << " shift " << shift;
    EXPECT_LT(r.point_localisation_error, 1e-3) << GetParam();
  }
}

INSTANTIATE_TEST_SUITE_P(SingleScale, IntegerTranslation, ::testing::Values("harris", "harris.opencv", "fast.opencv"),
                         [](const auto& info) { return fbtest::param_name(info.param); });

}  // namespace

// Affine regions (AffineShape, the .aff convention) are scored as their
// ellipses. Expectations from geometry, not from featbench: a circle of radius
// r against the concentric ellipse of semi-axes r and r/2 inside it has
// IoU = (pi r^2 / 2) / (pi r^2) = 0.5, an overlap error of exactly 0.5 (the
// scale normalisation scales both alike and keeps it); an ellipse and its
// exact image under an affine map overlap perfectly.
TEST(Repeatability, AffineShapesAreScoredAsTheirEllipses) {
  const cv::Size sz(400, 400);
  const float r = 10;
  const std::vector<cv::KeyPoint> a = {kp(200, 200, 2 * r)};
  const std::vector<AffineShape> circle = {{1 / (r * r), 0, 1 / (r * r)}};
  const std::vector<AffineShape> half = {{1 / (r * r), 0, 4 / (r * r)}};  // semi-axes r (x) and r/2 (y)
  RepeatabilityOptions opt;
  opt.overlap_threshold = 0.6;
  const auto m = evaluate_repeatability(a, a, cv::Matx33d::eye(), sz, sz, opt, circle, half);
  ASSERT_EQ(m.correspondences, 1);
  EXPECT_NEAR(m.mean_overlap_error, 0.5, 1e-4);  // the intersection is computed to ~2e-5 (geometry2d)
  opt.overlap_threshold = 0.4;                   // the standard threshold: 0.5 is over it
  EXPECT_EQ(evaluate_repeatability(a, a, cv::Matx33d::eye(), sz, sz, opt, circle, half).correspondences, 0);
  // The same keypoints without shapes are two equal circles: a perfect match.
  EXPECT_NEAR(evaluate_repeatability(a, a, cv::Matx33d::eye(), sz, sz, opt).mean_overlap_error, 0.0, 1e-9);

  // An anisotropic affinity maps a rotated ellipse onto another ellipse exactly:
  // with the mapped shapes the error is 0; reduced to equal-area circles
  // (what a circular detector reports) it is far from 0.
  const cv::Matx33d H(1.6, 0.3, -60, -0.2, 0.7, 40, 0, 0, 1);
  std::vector<cv::KeyPoint> ka, kb;
  std::vector<AffineShape> sa, sb;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(120, 260), ang(0, CV_PI), ax(4, 9);
  for (int i = 0; i < 20; ++i) {
    const double t = ang(rng), l1 = ax(rng), l2 = ax(rng) * 0.5;
    const cv::Matx22d R(std::cos(t), -std::sin(t), std::sin(t), std::cos(t));
    const cv::Matx22d M = R * cv::Matx22d(1 / (l1 * l1), 0, 0, 1 / (l2 * l2)) * R.t();
    const cv::Point2d c(pos(rng), pos(rng));
    ka.push_back(kp(static_cast<float>(c.x), static_cast<float>(c.y), static_cast<float>(2 * std::sqrt(l1 * l2))));
    sa.push_back({static_cast<float>(M(0, 0)), static_cast<float>(M(0, 1)), static_cast<float>(M(1, 1))});
    // x' = A x + t: the ellipse x^T M x <= 1 maps to x'^T (A^-T M A^-1) x' <= 1.
    const cv::Matx22d A(H(0, 0), H(0, 1), H(1, 0), H(1, 1)), Ai = A.inv();
    const cv::Matx22d Mb = Ai.t() * M * Ai;
    const cv::Point2d cb = apply_homography(H, c);
    const double area_scale = std::sqrt(std::fabs(cv::determinant(A)));
    kb.push_back(
        kp(static_cast<float>(cb.x), static_cast<float>(cb.y), ka.back().size * static_cast<float>(area_scale)));
    sb.push_back({static_cast<float>(Mb(0, 0)), static_cast<float>(Mb(0, 1)), static_cast<float>(Mb(1, 1))});
  }
  RepeatabilityOptions std_opt;
  std_opt.overlap_threshold = 0.99;  // every candidate pair counts, to read its error
  const auto affine = evaluate_repeatability(ka, kb, H, sz, {500, 500}, std_opt, sa, sb);
  ASSERT_GT(affine.correspondences, 10);
  EXPECT_LT(affine.mean_overlap_error, 1e-4);  // float rounding of the shapes only
  const auto circles = evaluate_repeatability(ka, kb, H, sz, {500, 500}, std_opt);
  EXPECT_GT(circles.mean_overlap_error, 0.1);
}

namespace {
// An affine detector returning fixed regions in a scrambled order.
class FixedRegions final : public Detector2D {
 public:
  explicit FixedRegions(Regions2D r) : r_(std::move(r)) {}
  bool provides_scale() const override { return true; }
  bool provides_orientation() const override { return false; }
  bool provides_affine() const override { return true; }

 protected:
  std::vector<cv::KeyPoint> find(const cv::Mat&) const override { return r_.keypoints; }
  Regions2D find_regions(const cv::Mat&, const InputSource&) const override { return r_; }

 private:
  Regions2D r_;
};
}  // namespace

// detect_regions() puts keypoints in canonical order and carries each shape
// with its keypoint; a shape that is not an ellipse breaks the contract.
TEST(Repeatability, DetectRegionsKeepsEachShapeWithItsKeypoint) {
  Regions2D r;
  for (int i = 0; i < 5; ++i) {
    cv::KeyPoint k(cv::Point2f(10.f + i, 20.f), 4.f);
    k.response = static_cast<float>((i * 3) % 5);  // scrambled strengths
    r.keypoints.push_back(k);
    r.shapes.push_back({1.f + i, 0.f, 1.f});  // a tells which keypoint it belongs to
  }
  const cv::Mat img(32, 32, CV_8UC1, cv::Scalar(0));
  const Regions2D out = FixedRegions(r).detect_regions(img);
  ASSERT_EQ(out.keypoints.size(), 5u);
  for (size_t i = 0; i < out.keypoints.size(); ++i) {
    if (i > 0) EXPECT_GE(out.keypoints[i - 1].response, out.keypoints[i].response);
    EXPECT_FLOAT_EQ(out.shapes[i].a, 1.f + (out.keypoints[i].pt.x - 10.f));
  }
  r.shapes[2] = {1.f, 2.f, 1.f};  // det < 0
  EXPECT_THROW(FixedRegions(r).detect_regions(img), PreconditionError);
  r.shapes.pop_back();
  EXPECT_THROW(FixedRegions(r).detect_regions(img), PreconditionError);
}

// Affine-covariant regions (seed 001; Mikolajczyk & Schmid, IJCV 2004):
// the iterative shape adaptation recovers a known shape (an anisotropic
// Gaussian blob, whose affine-normalised frame is known in closed form), is
// covariant on an affinely warped corner, and the affine detectors give
// repeatability 1 under the identity when scored as their ellipses.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <map>

#include "datasets/images2d.hpp"
#include "detectors/affine_adaptation.hpp"
#include "detectors/detector2d.hpp"
#include "harness/app/builtin.hpp"
#include "harness/app/runner.hpp"
#include "harness/metrics/repeatability2d.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

cv::Matx22d as_matrix(const AffineShape& s) { return {s.a, s.b, s.b, s.c}; }

// Relative Frobenius distance of two shape matrices.
double shape_error(const cv::Matx22d& m, const cv::Matx22d& ref) { return cv::norm(m - ref) / cv::norm(ref); }

// A bright anisotropic Gaussian blob exp(-x^T S^-1 x / 2) on a dark ground,
// S = R(theta) diag(s1^2, s2^2) R(theta)^T, centred at c.
cv::Mat blob(cv::Size size, cv::Point2d c, double s1, double s2, double theta_deg, cv::Matx22d* S_out) {
  const double t = theta_deg * CV_PI / 180, co = std::cos(t), si = std::sin(t);
  const cv::Matx22d R(co, -si, si, co);
  const cv::Matx22d S = R * cv::Matx22d(s1 * s1, 0, 0, s2 * s2) * R.t();
  const cv::Matx22d Si = S.inv();
  cv::Mat img(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const cv::Vec2d d(x - c.x, y - c.y);
      img.at<float>(y, x) = static_cast<float>(0.1 + 0.8 * std::exp(-0.5 * (d.t() * Si * d)(0)));
    }
  if (S_out) *S_out = S;
  return img;
}

TEST(AffineAdaptation, RecoversTheShapeOfAnAnisotropicBlob) {
  // Closed form: in the frame x = c + U q with U U^T proportional to S the
  // blob is isotropic, of scale s1 when U's largest singular value is 1, and
  // the normalised Laplacian peaks at sigma = s1 (its response at the centre
  // is proportional to sigma^2 / (s1^2 + sigma^2)^2). The region
  // (region_scale 3) is therefore the ellipse x^T S^-1 x <= 9.
  cv::Matx22d S;
  const cv::Mat img = blob({241, 241}, {120, 120}, 10.0, 5.0, 30.0, &S);
  const AdaptationPyramid pyr(img, 64);
  for (auto measure : {AffineAdaptationOptions::Measure::Harris, AffineAdaptationOptions::Measure::Hessian}) {
    AffineAdaptationOptions o;
    o.measure = measure;
    // Start where a scale-only detector would: an isotropic guess between the axes, 1 px off.
    const auto a = adapt_affine(pyr, {121.0, 119.0}, 7.0, 0.7 * 7.0, o);
    ASSERT_TRUE(a.has_value());
    EXPECT_LT(std::hypot(a->pt.x - 120, a->pt.y - 120), 0.75);  // one window pixel of re-localisation
    const cv::Matx22d M = as_matrix(a->shape(3.0));
    // Measured relative error: Harris measure 0.052, Hessian 0.031; tolerance
    // 0.10 (the convergence threshold 0.05 leaves the isotropy within 5 %).
    EXPECT_LT(shape_error(M, S.inv() * (1.0 / 9.0)), 0.10) << int(measure) << " " << M;
    EXPECT_LE(a->iterations, o.max_iterations);
  }
}

TEST(AffineAdaptation, IsCovariantOnAnAffinelyWarpedCorner) {
  // The corner of a large bright square, blurred (sigma 3 px), and the same
  // image under x' = A x + t. The region adapted in the warped image must be
  // the image of the original one: centre A c + t, shape A^-T M A^-1.
  // An unblurred corner is self-similar under the affine maps that fix its two
  // edges, so only the blur fixes its affine shape: the isotropy is then
  // insensitive to the shape, and with the default epsilon_C = 0.05 the two
  // regions stop 0.17 apart (measured); epsilon_C = 0.01 (13 iterations)
  // brings them to 0.089 (measured): tolerance 0.12.
  cv::Mat img(240, 240, CV_32F, cv::Scalar(0.15f));
  cv::rectangle(img, cv::Rect(90, 90, 70, 70), cv::Scalar(0.85f), cv::FILLED);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 3.0);
  const cv::Matx22d A(1.3, 0.35, 0.0, 0.75);  // shear + anisotropic scaling: axis ratio ~1.9
  const cv::Point2d c0(120, 120);
  const cv::Vec2d t = cv::Vec2d(c0.x, c0.y) - A * cv::Vec2d(c0.x, c0.y);
  const cv::Matx23d W(A(0, 0), A(0, 1), t[0], A(1, 0), A(1, 1), t[1]);
  cv::Mat warped;
  cv::warpAffine(img, warped, W, img.size(), cv::INTER_CUBIC, cv::BORDER_REPLICATE);
  AffineAdaptationOptions o;
  o.convergence = 0.01;
  o.max_iterations = 30;
  const AdaptationPyramid p0(img, 64), p1(warped, 64);
  const cv::Point2d start(92, 92);  // near the top-left corner (90, 90)
  const auto a0 = adapt_affine(p0, start, 3.0, 2.1, o);
  ASSERT_TRUE(a0.has_value());
  // A corner point (on the bisector), not the square's centre.
  EXPECT_LT(std::hypot(a0->pt.x - 90, a0->pt.y - 90), 6.0);
  const cv::Vec2d s1 = A * cv::Vec2d(start.x, start.y) + t;
  const auto a1 = adapt_affine(p1, {s1[0], s1[1]}, 3.0, 2.1, o);
  ASSERT_TRUE(a1.has_value());
  const cv::Vec2d c_expect = A * cv::Vec2d(a0->pt.x, a0->pt.y) + t;
  EXPECT_LT(std::hypot(a1->pt.x - c_expect[0], a1->pt.y - c_expect[1]), 0.75);  // measured 0.21 px
  const cv::Matx22d Ai = A.inv();
  const cv::Matx22d M0 = as_matrix(a0->shape(3.0)), M1 = as_matrix(a1->shape(3.0));
  EXPECT_LT(shape_error(M1, Ai.t() * M0 * Ai), 0.12) << M0 << " " << M1;
  // The region is not the original one: the adaptation followed the warp (measured 0.47 apart).
  EXPECT_GT(shape_error(M1, M0), 0.3);
}

std::unique_ptr<Detector2D> detector(const std::string& name) {
  const Registry& r = builtin_registry();
  return r.create<Detector2D>(r.resolve(name, "detector2d", "$"));
}

TEST(AffineDetectors, IdentityGivesRegionRepeatabilityOne) {
  const cv::Mat img = fbtest::to_gray_for_test(synthetic_image(SyntheticKind::Shapes, {480, 360}, 21));
  for (const char* name : {"harris-affine", "hessian-affine"}) {
    const auto d = detector(name);
    EXPECT_TRUE(d->provides_affine());
    const Regions2D a = d->detect_regions(img), b = d->detect_regions(img);
    ASSERT_GT(a.keypoints.size(), 10u) << name;
    ASSERT_EQ(a.shapes.size(), a.keypoints.size());
    const auto r = evaluate_repeatability(a.keypoints, b.keypoints, cv::Matx33d::eye(), img.size(), img.size(), {},
                                          a.shapes, b.shapes);
    EXPECT_DOUBLE_EQ(r.repeatability, 1.0) << name;
    // Adapted regions are ellipses, not all circles.
    int elongated = 0;
    for (const AffineShape& s : a.shapes) {
      const double tr = s.a + s.c, det = double(s.a) * s.c - double(s.b) * s.b;
      const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
      if ((tr / 2 + disc) / (tr / 2 - disc) > 1.2 * 1.2) ++elongated;
    }
    EXPECT_GT(elongated, 0) << name;
  }
}

TEST(AffineDetectors, FindTheBlobWithItsShape) {
  // hessian-affine end to end on the blob of the first test (8-bit): one
  // region at the centre with the closed-form shape S^-1 / 9.
  cv::Matx22d S;
  const cv::Mat img = blob({241, 241}, {120, 120}, 10.0, 5.0, 30.0, &S);
  cv::Mat gray;
  img.convertTo(gray, CV_8U, 255.0);
  const Regions2D r = detector("hessian-affine")->detect_regions(gray);
  double best = 1e9;
  for (size_t i = 0; i < r.keypoints.size(); ++i)
    if (std::hypot(r.keypoints[i].pt.x - 120, r.keypoints[i].pt.y - 120) < 1.5)
      best = std::min(best, shape_error(as_matrix(r.shapes[i]), S.inv() * (1.0 / 9.0)));
  // Measured 0.135 (8-bit quantisation, and the start is hessian-laplace's
  // point, not the hand-placed one of the first test); tolerance 0.15.
  EXPECT_LT(best, 0.15);
}

}  // namespace

namespace {

TEST(MserOpenCv, FitsARegionByTheEllipseOfItsSecondMoments) {
  // A uniform filled ellipse (semi-axes 40 and 15 px, 25 degrees) is one
  // extremal region; a uniform ellipse of semi-axes a, b has covariance
  // R diag(a^2, b^2) R^T / 4, so the fitted ellipse is the drawn one. cv::ellipse
  // fills the pixels whose centres lie within about half a pixel outside the
  // curve, so the reference has semi-axes a + 0.5, b + 0.5. Measured relative
  // error 0.0014; tolerance 0.01 (0.063 against the unpadded 40 x 15 ellipse).
  cv::Mat img(200, 240, CV_8U, cv::Scalar(40));
  cv::ellipse(img, cv::Point(120, 100), cv::Size(40, 15), 25, 0, 360, cv::Scalar(200), cv::FILLED);
  const Regions2D r = detector("mser.opencv")->detect_regions(img);
  ASSERT_FALSE(r.keypoints.empty());
  const double t = 25 * CV_PI / 180, c = std::cos(t), s = std::sin(t);
  const cv::Matx22d R(c, -s, s, c);
  const cv::Matx22d ref = R * cv::Matx22d(1 / (40.5 * 40.5), 0, 0, 1 / (15.5 * 15.5)) * R.t();
  double best = 1e9;
  for (size_t i = 0; i < r.keypoints.size(); ++i)
    if (std::hypot(r.keypoints[i].pt.x - 120, r.keypoints[i].pt.y - 100) < 1.0)
      best = std::min(best, shape_error(as_matrix(r.shapes[i]), ref));
  EXPECT_LT(best, 0.01);
}

}  // namespace

namespace {

TEST(AffineDetectors, KeepRepeatabilityAtALargeTilt) {
  // Mikolajczyk et al. 2005 (graffiti figure): affine-adapted regions stay
  // repeatable under large viewpoint changes where scale-only ones fail. The
  // default suite's viewpoint-affine section (leuvenA.jpg at 640 px, the 100
  // strongest hessian-laplace points, 60 degrees): measured hessian-laplace
  // 0.377, hessian-affine 0.628; require a lead of 0.1. (At 30 degrees the
  // scale-only regions lead; README: Affine-covariant regions.)
  const std::string text = R"({"repetitions": 1, "tasks": [{"task": "repeatability2d",
    "detectors": [{"name": "hessian-laplace", "params": {"threshold_mode": "top-n", "top_n": 100}},
                  {"name": "hessian-affine", "params": {"threshold_mode": "top-n", "top_n": 100}}],
    "dataset": {"name": "opencv-doc", "params": {"images": "leuvenA.jpg", "max_side": 640}},
    "transforms": [{"name": "viewpoint", "levels": [60]}]}]})";
  Suite s = parse_suite(text, "t.json", builtin_registry());
  const json r = run_suite(s, RunSettings{}, false).report;
  std::map<std::string, double> rep;
  for (const auto& rec : r["records"]) rep[rec["components"]["detector"]["name"]] = rec["metrics"]["repeatability"];
  ASSERT_EQ(rep.size(), 2u);
  EXPECT_GT(rep["hessian-affine"], rep["hessian-laplace"] + 0.1);
}

}  // namespace

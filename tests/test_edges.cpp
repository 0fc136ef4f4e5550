// Edge detectors (kind edge2d), the edges2d evaluation and the 2-D
// reconstruction: hand-computed precision/recall/FOM cases, the matching
// against brute force, the seed's isoluminant claim (Bellaire et al. 1998:
// gray detectors miss edges between regions of equal intensity, Cumani's
// colour operator finds them), larger sigma helping under noise, the
// eigenvector sign handling, straight/curved distinction and corner
// refinement, and the task's bad-input paths.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "harness/app/builtin.hpp"
#include "datasets/edges2d.hpp"
#include "datasets/images2d.hpp"
#include "detectors/edge2d.hpp"
#include "detectors/reconstruction2d.hpp"
#include "harness/core/util.hpp"
#include "harness/metrics/edges_eval.hpp"
#include "harness/app/suite.hpp"

using namespace fb;

namespace {

std::unique_ptr<Edge2D> make(const std::string& name, json params = json::object()) {
  const Registry& r = builtin_registry();
  return r.create<Edge2D>(r.resolve(json{{"name", name}, {"params", params}}, "edge2d", "$"));
}

EdgeMap from_pixels(cv::Size size, const std::vector<cv::Point>& px) {
  EdgeMap e;
  e.map = cv::Mat::zeros(size, CV_8U);
  e.gradient = cv::Mat::zeros(size, CV_32F);
  for (const auto& p : px) e.map.at<uchar>(p) = 255;
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      if (e.map.at<uchar>(y, x)) e.points.push_back({{x, y}, cv::Point2f(float(x), float(y)), 1.f, 0.f});
  return e;
}

TEST(EdgeEval, HandComputedPrecisionRecallFom) {
  // Truth: a vertical line x = 5, y = 0..9 (10 px). Detected: x = 6 for
  // y = 0..4 (5 px at distance 1), and 2 px far away (distance 10).
  cv::Mat truth = cv::Mat::zeros(20, 20, CV_8U);
  for (int y = 0; y < 10; ++y) truth.at<uchar>(y, 5) = 1;
  std::vector<cv::Point> det;
  for (int y = 0; y < 5; ++y) det.emplace_back(6, y);
  det.emplace_back(15, 2);
  det.emplace_back(15, 3);
  const EdgeScore s = evaluate_edges(from_pixels(truth.size(), det), truth, cv::Mat(), 2.0, 1.0 / 9, false);
  EXPECT_EQ(s.all.matched_true, 5);
  EXPECT_DOUBLE_EQ(s.all.precision, 5.0 / 7);
  EXPECT_DOUBLE_EQ(s.all.recall, 0.5);
  EXPECT_NEAR(s.all.f, 2 * (5.0 / 7) * 0.5 / (5.0 / 7 + 0.5), 1e-12);
  // FOM = (5 / (1 + 1/9) + 2 / (1 + 100/9)) / max(10, 7).
  EXPECT_NEAR(s.all.fom, (5 / (1 + 1.0 / 9) + 2 / (1 + 100.0 / 9)) / 10, 1e-6);
  EXPECT_NEAR(s.all.localisation_error, 1.0, 1e-6);
  EXPECT_TRUE(std::isnan(s.iso.recall));  // no isoluminant truth
}

TEST(EdgeEval, OneToOneMatchingIsMaximum) {
  // Greedy nearest-first would pair a0-b0 (distance 1) and leave a1, whose
  // only candidate is b0; the maximum matching pairs a0-b1 and a1-b0.
  const std::vector<cv::Point> a = {{5, 5}, {3, 5}}, b = {{4, 5}, {6, 6}};
  EXPECT_EQ(match_within(a, b, 1.5).size(), 2u);
  // Two detections on one true pixel: only one matches (precision 1/2).
  cv::Mat truth = cv::Mat::zeros(10, 10, CV_8U);
  truth.at<uchar>(5, 5) = 1;
  const EdgeScore s =
      evaluate_edges(from_pixels(truth.size(), {{5, 5}, {5, 6}}), truth, cv::Mat(), 2.0, 1.0 / 9, false);
  EXPECT_DOUBLE_EQ(s.all.precision, 0.5);
  EXPECT_DOUBLE_EQ(s.all.recall, 1.0);
}

TEST(EdgeEval, MatchingAgreesWithBruteForceCardinality) {
  cv::RNG rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<cv::Point> a, b;
    for (int i = 0; i < 8; ++i) a.emplace_back(rng.uniform(0, 6), rng.uniform(0, 6));
    for (int i = 0; i < 8; ++i) b.emplace_back(rng.uniform(0, 6), rng.uniform(0, 6));
    std::sort(b.begin(), b.end(), [](cv::Point p, cv::Point q) { return p.y != q.y ? p.y < q.y : p.x < q.x; });
    b.erase(std::unique(b.begin(), b.end()), b.end());
    // Brute force over subsets of b assigned to a (augmenting by recursion).
    std::function<int(size_t, std::vector<char>&)> best = [&](size_t i, std::vector<char>& used) -> int {
      if (i == a.size()) return 0;
      int r = best(i + 1, used);
      for (size_t j = 0; j < b.size(); ++j)
        if (!used[j] && cv::norm(a[i] - b[j]) <= 1.5) {
          used[j] = 1;
          r = std::max(r, 1 + best(i + 1, used));
          used[j] = 0;
        }
      return r;
    };
    std::vector<char> used(b.size(), 0);
    EXPECT_EQ(static_cast<int>(match_within(a, b, 1.5).size()), best(0, used)) << trial;
  }
}

EdgeSynthOptions iso_options() {
  EdgeSynthOptions o;
  o.isoluminant_fraction = 0.5;
  return o;
}

TEST(EdgeDataset, IsoluminantColoursHaveTheBackgroundsGrayValue) {
  const EdgeItem it = synthetic_edge_image(iso_options(), 11);
  int iso = 0;
  for (const auto& s : it.shapes) {
    if (s.isoluminant) {
      ++iso;
      EXPECT_EQ(gray_of(s.color), gray_of(it.background));
      EXPECT_GE(cv::norm(cv::Vec3d(s.color[0], s.color[1], s.color[2]) -
                         cv::Vec3d(it.background[0], it.background[1], it.background[2])),
                80.0);
    } else {
      EXPECT_EQ(std::abs(gray_of(s.color) - gray_of(it.background)), 40);
    }
  }
  EXPECT_EQ(iso, 6);
  EXPECT_GT(cv::countNonZero(it.truth == 2), 300);
  EXPECT_GT(cv::countNonZero(it.truth == 1), 300);
}

// The seed's claim (section II): edges between regions of different hue and
// equal intensity do not exist in the gray image. Measured on 3 images with
// defaults (contrast 40, blur 1): gray detectors' isoluminant recall 0.000,
// cumani 0.98 (sobel-color 0.99), while all find > 0.98 of the ordinary edges.
TEST(EdgeClaims, IsoluminantEdgesExistOnlyInColour) {
  for (const char* name : {"cumani", "sobel-color", "canny.opencv", "sobel.opencv", "log"}) {
    const auto det = make(name);
    double iso = 0, ord = 0;
    for (int k = 0; k < 3; ++k) {
      const EdgeItem it = synthetic_edge_image(iso_options(), 100 + k);
      const EdgeScore s = evaluate_edges(det->detect(it.image), it.truth, it.foot, 2.0, 1.0 / 9);
      iso += s.iso.recall / 3;
      ord += s.ord.recall / 3;
    }
    std::cout << "[ measured ] " << name << " recall isoluminant " << iso << ", ordinary " << ord << "\n";
    EXPECT_GT(ord, 0.9) << name;
    if (det->uses_color()) EXPECT_GT(iso, 0.9) << name;
    else EXPECT_LT(iso, 0.02) << name;
  }
}

// canny.opencv computes one Sobel for cv::Canny and its own gradient and the
// orientation only at edge points; its map, gradient and strengths must be
// bit-identical to the direct computation: cv::Canny on the image, the 3x3
// cv::Sobel (CV_32F, scale 1/8, BORDER_REFLECT_101) magnitude (the wrapper as
// it was before issue 15), and its angles within 3e-7 rad of std::atan2 per
// edge point. Several sizes, odd ones included.
TEST(CannyOpenCv, SameAsCannyOnTheImageWithItsOwnGradient) {
  for (const cv::Size size : {cv::Size(128, 96), cv::Size(131, 77), cv::Size(320, 240)})
    for (const double sigma : {0.0, 1.0}) {
      EdgeSynthOptions eo;
      eo.isoluminant_fraction = 0;  // gray edges everywhere
      eo.noise = 4;
      eo.size = size;
      const EdgeItem it = synthetic_edge_image(eo, 7);
      const auto det = make("canny.opencv", {{"sigma", sigma}});
      const EdgeMap got = det->detect(it.image);
      cv::Mat g;
      cv::cvtColor(it.image, g, cv::COLOR_BGR2GRAY);
      if (sigma > 0) cv::GaussianBlur(g, g, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT_101);
      cv::Mat map, gx, gy, mag;
      cv::Canny(g, map, 8 * 4.0, 8 * 8.0, 3, true);  // the defaults: low 4, high 8
      cv::Sobel(g, gx, CV_32F, 1, 0, 3, 1.0 / 8, 0, cv::BORDER_REFLECT_101);
      cv::Sobel(g, gy, CV_32F, 0, 1, 3, 1.0 / 8, 0, cv::BORDER_REFLECT_101);
      cv::magnitude(gx, gy, mag);
      EXPECT_EQ(cv::norm(got.map, map, cv::NORM_INF), 0.0) << size << " sigma " << sigma;
      EXPECT_EQ(cv::norm(got.gradient, mag, cv::NORM_INF), 0.0) << size << " sigma " << sigma;
      ASSERT_EQ(got.points.size(), static_cast<size_t>(cv::countNonZero(map)));
      EXPECT_GT(got.points.size(), 20u);
      for (const EdgePoint& p : got.points) {
        float a = std::atan2(gy.at<float>(p.pixel), gx.at<float>(p.pixel));
        if (a <= -float(M_PI) / 2) a += float(M_PI);
        if (a > float(M_PI) / 2) a -= float(M_PI);
        // Cephes' atanf, not std::atan2: within 3e-7 rad (its peak relative
        // error is 1.9e-7; pi/2 where the two fold the same direction apart).
        const float d = std::fabs(p.angle - a);
        EXPECT_LE(std::min(d, float(M_PI) - d), 3e-7f) << p.pixel;
        EXPECT_GT(p.angle, -float(M_PI) / 2);
        EXPECT_LE(p.angle, float(M_PI) / 2);
        EXPECT_EQ(p.strength, mag.at<float>(p.pixel));
      }
      // Without the gradient plane (EdgeRequest::gradient false): no plane,
      // and the same map and points, each strength computed at its point
      // equal to the plane's value there.
      EdgeRequest lean;
      lean.gradient = false;
      const EdgeMap bare = det->detect(it.image, lean);
      EXPECT_TRUE(bare.gradient.empty());
      EXPECT_EQ(cv::norm(bare.map, map, cv::NORM_INF), 0.0) << size << " sigma " << sigma;
      ASSERT_EQ(bare.points.size(), got.points.size());
      for (size_t i = 0; i < got.points.size(); ++i) {
        EXPECT_EQ(bare.points[i].pixel, got.points[i].pixel);
        EXPECT_EQ(bare.points[i].strength, got.points[i].strength);
        EXPECT_EQ(bare.points[i].angle, got.points[i].angle);
      }
    }
}

// Larger Gaussian masks beat small ones under noise (seed, section II).
// Measured at noise sigma 16, threshold 8 (3 images): sigma 1 F 0.36, sigma 2
// F 0.98. Recall alone does not separate them at one fixed threshold (0.985 vs
// 0.968: sigma 1 also matches noise crossings beside the edge, which its
// precision pays for; a higher threshold drops sigma 2's weaker, smoothed
// response first), so the test asserts F and precision.
TEST(EdgeClaims, LargerSigmaHelpsUnderNoise) {
  EdgeSynthOptions o;
  o.noise = 16;
  double f1 = 0, f2 = 0, r1 = 0, r2 = 0, p1 = 0, p2 = 0;
  const auto d1 = make("cumani", {{"sigma", 1.0}, {"threshold", 8.0}});
  const auto d2 = make("cumani", {{"sigma", 2.0}, {"threshold", 8.0}});
  for (int k = 0; k < 3; ++k) {
    const EdgeItem it = synthetic_edge_image(o, 200 + k);
    const EdgeScore s1 = evaluate_edges(d1->detect(it.image), it.truth, it.foot, 2.0, 1.0 / 9);
    const EdgeScore s2 = evaluate_edges(d2->detect(it.image), it.truth, it.foot, 2.0, 1.0 / 9);
    f1 += s1.all.f / 3, f2 += s2.all.f / 3, r1 += s1.all.recall / 3, r2 += s2.all.recall / 3;
    p1 += s1.all.precision / 3, p2 += s2.all.precision / 3;
  }
  std::cout << "[ measured ] cumani at noise 16: sigma 1 F " << f1 << " recall " << r1 << ", sigma 2 F " << f2
            << " recall " << r2 << "\n";
  EXPECT_GT(f2, f1 + 0.3);
  EXPECT_GT(p2, p1 + 0.3);
  EXPECT_GT(r2, 0.9);
}

// The recall form of the same claim, at a fair operating point: for each
// sigma, the best recall any threshold reaches while precision stays >= 0.9
// (a recall-at-precision comparison, as on BSDS precision-recall curves).
// Measured at noise sigma 32 (3 images): sigma 1 0.63, sigma 2 0.97 (at noise
// 16 both still reach 0.97-0.98; at 48: 0.21 vs 0.95).
TEST(EdgeClaims, LargerSigmaGivesMoreRecallAtEqualPrecisionUnderNoise) {
  EdgeSynthOptions o;
  o.noise = 32;
  std::vector<EdgeItem> items;
  for (int k = 0; k < 3; ++k) items.push_back(synthetic_edge_image(o, 200 + k));
  auto best_recall = [&](double sigma) {
    double best = 0;
    for (double t : {4.0, 6.0, 8.0, 12.0, 16.0, 24.0, 32.0, 48.0, 64.0}) {
      const auto d = make("cumani", {{"sigma", sigma}, {"threshold", t}});
      double p = 0, r = 0;
      for (const auto& it : items) {
        const EdgeScore sc = evaluate_edges(d->detect(it.image), it.truth, it.foot, 2.0, 1.0 / 9);
        p += sc.all.precision / items.size();
        r += sc.all.recall / items.size();
      }
      if (p >= 0.9) best = std::max(best, r);
    }
    return best;
  };
  const double r1 = best_recall(1.0), r2 = best_recall(2.0);
  std::cout << "[ measured ] cumani at noise 32, recall at precision >= 0.9: sigma 1 " << r1 << ", sigma 2 " << r2
            << "\n";
  EXPECT_GT(r2, r1 + 0.2);
  EXPECT_GT(r2, 0.9);
}

// A horizontal edge with a little noise: F = sum f_x f_y has a random sign,
// so 0.5 atan2(2F, E - H) jumps between +90 and -90 degrees and neighbouring
// eigenvectors point up and down. The sign-consistent operator keeps the
// edge; the naive one loses much of it and adds spurious crossings.
TEST(Cumani, EigenvectorSignConsistencyMatters) {
  cv::Mat img(64, 64, CV_8UC3, cv::Scalar(60, 140, 100));
  img(cv::Rect(0, 32, 64, 32)).setTo(cv::Scalar(150, 90, 120));
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  cv::Mat n(img.size(), CV_32FC3), f;
  cv::RNG(5).fill(n, cv::RNG::NORMAL, 0, 2);
  img.convertTo(f, CV_32FC3);
  cv::Mat(f + n).convertTo(img, CV_8UC3);
  cv::Mat truth = cv::Mat::zeros(img.size(), CV_8U);
  for (int x = 4; x < 60; ++x) truth.at<uchar>(31, x) = 1;  // boundary at y = 31.5, the upper row claims it
  auto score = [&](bool consistent) {
    const auto d = make("cumani", {{"orientation_consistency", consistent}});
    EdgeMap e = d->detect(img);
    cv::Mat band = cv::Mat::zeros(img.size(), CV_8U);
    band(cv::Rect(4, 0, 56, 64)).setTo(255);
    e.map &= band;
    prune_points(e);
    return evaluate_edges(e, truth, cv::Mat(), 1.0, 1.0 / 9);
  };
  const EdgeScore good = score(true), naive = score(false);
  std::cout << "[ measured ] consistent F " << good.all.f << ", naive F " << naive.all.f << "\n";
  EXPECT_GT(good.all.f, 0.95);
  EXPECT_LT(naive.all.f, good.all.f - 0.2);
}

TEST(Cumani, SubpixelPositionOfAStraightEdge) {
  // A vertical step at x = 20.3 (antialiased by area): crossings within 0.15 px.
  cv::Mat big(40 * 8, 40 * 8, CV_8UC3, cv::Scalar(40, 200, 90));
  big(cv::Rect(static_cast<int>((20.3 + 0.5) * 8), 0, 40 * 8 - static_cast<int>((20.3 + 0.5) * 8), 40 * 8))
      .setTo(cv::Scalar(200, 60, 160));
  cv::Mat img;
  cv::resize(big, img, cv::Size(40, 40), 0, 0, cv::INTER_AREA);
  const EdgeMap e = make("cumani")->detect(img);
  int n = 0;
  for (const auto& p : e.points)
    if (p.pt.y > 5 && p.pt.y < 35) {
      EXPECT_NEAR(p.pt.x, 20.3, 0.15);
      EXPECT_NEAR(std::fabs(p.angle), 0.0, 0.05);
      ++n;
    }
  EXPECT_GE(n, 28);
}

// The formulas of detectors/cumani.cpp written out over whole planes: the
// Gaussian derivatives of the image converted to float, E, F, H, lambda, n
// and D_S at every pixel, then the zero-crossing test. n by the half-angle
// formulas cumani uses, or (trig) as (cos th, sin th), th = 0.5 atan2(2F, E - H),
// the libm route it took before.
struct CumaniReference {
  cv::Mat strength, map, n1, n2;
  std::vector<cv::Point2f> pts;
};
CumaniReference cumani_reference(const cv::Mat& img, double sigma, double low, bool trig) {
  const cv::Size size = img.size();
  cv::Mat f, fx, fy;
  img.convertTo(f, CV_32FC3);
  const cv::Mat g = gaussian_kernel(sigma), d = gaussian_derivative_kernel(sigma);
  cv::sepFilter2D(f, fx, CV_32F, d, g, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
  cv::sepFilter2D(f, fy, CV_32F, g, d, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
  const int W = size.width, Hh = size.height;
  cv::Mat E(size, CV_32F), F(size, CV_32F), H(size, CV_32F), s = cv::Mat::zeros(size, CV_32F);
  cv::Mat n1(size, CV_32F, 0.f), n2(size, CV_32F, 0.f), D(size, CV_32F, 0.f);
  for (int y = 0; y < Hh; ++y)
    for (int x = 0; x < W; ++x) {
      const cv::Vec3f a = fx.at<cv::Vec3f>(y, x), b = fy.at<cv::Vec3f>(y, x);
      E.at<float>(y, x) = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
      F.at<float>(y, x) = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
      H.at<float>(y, x) = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
    }
  auto at = [](const cv::Mat& m, int y, int x) { return m.at<float>(y, x); };
  for (int y = 1; y + 1 < Hh; ++y)
    for (int x = 1; x + 1 < W; ++x) {
      const float e = at(E, y, x), ff = at(F, y, x), h = at(H, y, x);
      const float half = 0.5f * (e - h), root = std::sqrt(half * half + ff * ff), lam = 0.5f * (e + h) + root;
      s.at<float>(y, x) = std::sqrt(std::max(lam, 0.f));
      float c, sn;
      if (trig) {
        const float th = 0.5f * std::atan2(2 * ff, e - h);
        c = std::cos(th);
        sn = std::sin(th);
      } else {
        // cumani's formulas (detectors/cumani.cpp, normal_row).
        const float t = root + std::fabs(half), q = std::sqrt(2 * root * t);
        const float inv = 1.f / (q > 0 ? q : 1.f), big = t * inv, other = ff * inv;
        c = q > 0 ? (half >= 0 ? big : std::fabs(other)) : 1.f;
        sn = q > 0 ? (half >= 0 ? other : std::copysign(big, ff)) : ff;
      }
      n1.at<float>(y, x) = c;
      n2.at<float>(y, x) = sn;
      const float Ex = 0.5f * (at(E, y, x + 1) - at(E, y, x - 1)), Ey = 0.5f * (at(E, y + 1, x) - at(E, y - 1, x));
      const float Fx = 0.5f * (at(F, y, x + 1) - at(F, y, x - 1)), Fy = 0.5f * (at(F, y + 1, x) - at(F, y - 1, x));
      const float Hx = 0.5f * (at(H, y, x + 1) - at(H, y, x - 1)), Hy = 0.5f * (at(H, y + 1, x) - at(H, y - 1, x));
      D.at<float>(y, x) = Ex * c * c * c + (Ey + 2 * Fx) * c * c * sn + (Hx + 2 * Fy) * c * sn * sn + Hy * sn * sn * sn;
    }
  CumaniReference r{s, cv::Mat::zeros(size, CV_8U), n1, n2, {}};
  for (int y = 2; y + 2 < Hh; ++y)
    for (int x = 2; x + 2 < W; ++x) {
      const float sv = at(s, y, x), c = at(n1, y, x), sn = at(n2, y, x), dp = at(D, y, x);
      if (sv < low || sv <= 0) continue;
      const int sx = std::fabs(c) > 0.3827f ? (c > 0 ? 1 : -1) : 0;
      const int sy = std::fabs(sn) > 0.3827f ? (sn > 0 ? 1 : -1) : 0;
      for (int dir = 1; dir >= -1; dir -= 2) {
        const int qx = x + dir * sx, qy = y + dir * sy;
        const float dq = c * at(n1, qy, qx) + sn * at(n2, qy, qx) < 0 ? -at(D, qy, qx) : at(D, qy, qx);
        const float a = dir * dp, b = dir * dq;
        if ((!(a > 0 && b < 0) && !(a == 0 && b < 0)) || std::fabs(dp) > std::fabs(dq)) continue;
        const float t = a / (a - b);
        r.map.at<uchar>(y, x) = 255;
        r.pts.emplace_back(x + t * dir * sx, y + t * dir * sy);
        break;
      }
    }
  return r;
}

// cumani computes its derivatives straight from the 8-bit rows in
// horizontal strips with a halo, and the rest in a pipeline of rows; the
// result must be bit-identical to the whole-image computation of its
// formulas (cumani_reference, from the float image): the strength plane, the
// map and every point. Sizes: one strip, several with a short last one,
// strips of the minimum height on a wide image, fewer rows than the halo,
// fewer than the pipeline's depth; widths that leave SIMD tails; sigma 0.6
// (a 5-tap mask), 1 and 2.5; an image that is a region of a bigger one.
TEST(Cumani, StripsGiveTheWholeImageResultBitForBit) {
  for (const cv::Size size : {cv::Size(160, 120), cv::Size(700, 300), cv::Size(2100, 40), cv::Size(300, 9),
                              cv::Size(333, 5), cv::Size(37, 70)})
    for (const double sigma : {0.6, 1.0, 2.5}) {
      EdgeSynthOptions eo;
      eo.noise = 4;
      eo.size = cv::Size(size.width + 6, std::max(size.height + 6, 64));
      eo.cell = 32;
      const cv::Mat big = synthetic_edge_image(eo, 11).image;
      for (const bool region : {false, true}) {
        const cv::Rect roi(region ? 3 : 0, region ? 3 : 0, size.width, size.height);
        const cv::Mat img = region ? big(roi) : big(roi).clone();
        const CumaniReference ref = cumani_reference(img.clone(), sigma, 4.0, false);
        const auto det = make("cumani", {{"sigma", sigma}});
        for (int call = 0; call < 2; ++call) {  // the second call on this thread's kept scratch
          const EdgeMap got = det->detect(img);
          EXPECT_EQ(cv::norm(got.gradient, ref.strength, cv::NORM_INF), 0.0) << size << " sigma " << sigma;
          EXPECT_EQ(cv::norm(got.map, ref.map, cv::NORM_INF), 0.0) << size << " sigma " << sigma;
          ASSERT_EQ(got.points.size(), ref.pts.size()) << size << " sigma " << sigma;
          for (size_t k = 0; k < ref.pts.size(); ++k) {
            EXPECT_EQ(got.points[k].pt, ref.pts[k]);
            EXPECT_EQ(got.points[k].strength, ref.strength.at<float>(got.points[k].pixel));
          }
        }
        if (size.height > 40) EXPECT_GT(ref.pts.size(), 100u) << size;
      }
    }
}

// Images narrower or lower than the masks and the row pipeline (1 to 9 px
// each way, random colours): no read outside the image, and the same
// result as the whole-image formulas (bit for bit, as above).
TEST(Cumani, TinyImagesMatchTheWholeImageFormulas) {
  cv::RNG rng(3);
  for (const int w : {1, 2, 3, 4, 5, 6, 9})
    for (const int h : {1, 2, 3, 4, 5, 6, 9}) {
      cv::Mat img(h, w, CV_8UC3);
      rng.fill(img, cv::RNG::UNIFORM, 0, 256);
      for (const double sigma : {0.6, 1.0, 3.0}) {
        const CumaniReference ref = cumani_reference(img, sigma, 4.0, false);
        const EdgeMap e = make("cumani", {{"sigma", sigma}})->detect(img);
        EXPECT_EQ(cv::norm(e.gradient, ref.strength, cv::NORM_INF), 0.0) << w << "x" << h << " sigma " << sigma;
        EXPECT_EQ(cv::norm(e.map, ref.map, cv::NORM_INF), 0.0) << w << "x" << h << " sigma " << sigma;
        EXPECT_EQ(e.points.size(), ref.pts.size()) << w << "x" << h << " sigma " << sigma;
      }
    }
}

// The half-angle eigenvector against the libm one, cos and sin of 0.5
// atan2(2F, E - H), on the edges suite's images and two real photos
// (opencv-doc graf1.png, leuvenA.jpg), sigma 1 and 2. Expected: the vectors
// within a few float ulps (measured max 1.8e-7, 3 ulps of 1; margin 1e-6),
// hence the same edges but where the crossing test sits at a tie within that
// rounding: on the clean synthetic images two pixels of a symmetric edge
// have |D_S| equal but for rounding, and which one claims the crossing
// flips. Measured: 4 of 321,807 edge pixels differ over the 28 cases (all
// on clean images), at most 0.19 % of one case's (3 of 1,613, the suite's
// clean edges-1); margin 0.5 % per case, 0.05 % overall. The points of the common pixels move only
// by the rounding of D_S in the interpolation (measured 9.2e-5 px; margin 1e-3).
TEST(Cumani, HalfAngleEigenvectorAgreesWithTrig) {
  // The suite's three synthetic images (its dataset and seed derivation,
  // harness/tasks/edges2d.cpp), clean, with noise 8 and 16 (seeded here)
  // and blurred by 2.
  std::vector<cv::Mat> images;
  const Registry& reg = builtin_registry();
  const ComponentRef set = reg.resolve(json{{"name", "synthetic-edges"}, {"params", {{"count", 3}}}}, "edgeset2d", "$");
  for (const EdgeItem& item : reg.create<EdgeDataset>(set)->load(mix_seed(1, "edgeset:" + set.key()))) {
    const cv::Mat& clean = item.image;
    images.push_back(clean);
    for (const double noise : {8.0, 16.0}) {
      cv::Mat n(clean.size(), CV_32FC3), f, out;
      cv::RNG(7).fill(n, cv::RNG::NORMAL, 0, noise);
      clean.convertTo(f, CV_32FC3);
      cv::Mat(f + n).convertTo(out, CV_8UC3);
      images.push_back(out);
    }
    cv::Mat blurred;
    cv::GaussianBlur(clean, blurred, cv::Size(0, 0), 2.0);
    images.push_back(blurred);
  }
  for (const char* file : {"graf1.png", "leuvenA.jpg"}) {
    const cv::Mat im = cv::imread(opencv_doc_dir() + "/data/" + file, cv::IMREAD_COLOR);
    ASSERT_FALSE(im.empty()) << file;
    images.push_back(im);
  }
  double worst_n = 0, worst_frac = 0, worst_pt = 0;
  int all_edges = 0, all_differ = 0;
  for (const cv::Mat& img : images)
    for (const double sigma : {1.0, 2.0}) {
      const CumaniReference half = cumani_reference(img, sigma, 4.0, false);
      const CumaniReference trig = cumani_reference(img, sigma, 4.0, true);
      worst_n = std::max({worst_n, cv::norm(half.n1, trig.n1, cv::NORM_INF), cv::norm(half.n2, trig.n2, cv::NORM_INF)});
      const int edges = cv::countNonZero(trig.map), differ = cv::countNonZero(half.map != trig.map);
      ASSERT_GT(edges, 1000) << img.size() << " sigma " << sigma;
      worst_frac = std::max(worst_frac, double(differ) / edges);
      all_edges += edges;
      all_differ += differ;
      // Points of the pixels both keep, matched in row-major order.
      size_t i = 0, j = 0;
      std::vector<cv::Point> ph, pt;
      for (int y = 2; y + 2 < img.rows; ++y)
        for (int x = 2; x + 2 < img.cols; ++x) {
          if (half.map.at<uchar>(y, x)) ph.emplace_back(x, y);
          if (trig.map.at<uchar>(y, x)) pt.emplace_back(x, y);
        }
      while (i < ph.size() && j < pt.size()) {
        const bool lt = ph[i].y < pt[j].y || (ph[i].y == pt[j].y && ph[i].x < pt[j].x);
        const bool gt = pt[j].y < ph[i].y || (pt[j].y == ph[i].y && pt[j].x < ph[i].x);
        if (lt) {
          ++i;
        } else if (gt) {
          ++j;
        } else {
          worst_pt = std::max(worst_pt, double(cv::norm(half.pts[i] - trig.pts[j])));
          ++i;
          ++j;
        }
      }
    }
  std::cout << "[ measured ] " << images.size() * 2 << " cases: max |n_half - n_trig| " << worst_n
            << ", edge pixels differing " << all_differ << " of " << all_edges << " (at most " << 100 * worst_frac
            << " % of a case's), common points moved " << worst_pt << " px\n";
  EXPECT_LT(worst_n, 1e-6);
  EXPECT_LT(worst_frac, 0.005);
  EXPECT_LT(all_differ, 0.0005 * all_edges);
  EXPECT_LT(worst_pt, 1e-3);
}

// Section III: straight/curved distinction and corner refinement on shapes
// with known sides and corners. Measured (defaults, 3 images): cumani
// accuracy 0.97, corner error 0.3 px refined vs 1.5 px before refinement.
TEST(Reconstruction, StraightCurvedAndCorners) {
  const auto det = make("cumani");
  long total = 0, correct = 0;
  double err = 0, err0 = 0;
  int found = 0;
  for (int k = 0; k < 3; ++k) {
    const EdgeItem it = synthetic_edge_image(EdgeSynthOptions{}, 300 + k);
    const Reconstruction r = reconstruct(thinned(det->detect(it.image)));
    for (const auto& sg : r.segments)
      for (int i = sg.first; i < sg.last; ++i) {
        const cv::Point p(cvRound(r.chains[sg.chain][i].x), cvRound(r.chains[sg.chain][i].y));
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int s = it.side.at<int>(p.y + dy, p.x + dx);
            if (s >= 0 && dx == 0 && dy == 0) ++total, correct += it.sides[s].curved == sg.curved;
          }
      }
    for (const auto& sh : it.shapes)
      for (const auto& c : sh.corners) {
        double best = 4;
        const ReconCorner* bc = nullptr;
        for (const auto& rc : r.corners)
          if (cv::norm(rc.refined - c) < best) best = cv::norm(rc.refined - c), bc = &rc;
        if (bc) ++found, err += best, err0 += cv::norm(bc->initial - c);
      }
  }
  ASSERT_GT(total, 500);
  ASSERT_GT(found, 10);
  std::cout << "[ measured ] straight/curved accuracy " << double(correct) / total << ", corners " << found
            << ", error refined " << err / found << " px, unrefined " << err0 / found << " px\n";
  EXPECT_GT(double(correct) / total, 0.9);
  EXPECT_LT(err / found, 0.6);
  EXPECT_LT(err / found, err0 / found);
}

TEST(Reconstruction, CircleFit) {
  std::vector<cv::Point2f> pts;
  for (int i = 0; i < 20; ++i) pts.emplace_back(3 + 7 * std::cos(i * 0.2), -2 + 7 * std::sin(i * 0.2));
  cv::Point2d c;
  double r = 0;
  ASSERT_TRUE(fit_circle(pts, c, r));
  EXPECT_NEAR(c.x, 3, 1e-4);
  EXPECT_NEAR(c.y, -2, 1e-4);
  EXPECT_NEAR(r, 7, 1e-4);
}

std::string suite_error(const std::string& tasks) {
  try {
    parse_suite(R"({"name": "t", "tasks": [)" + tasks + "]}", "s.json", builtin_registry());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Edges2DTask, BadInputNamesThePath) {
  const std::string ds = R"("dataset": {"name": "synthetic-edges", "params": {"count": 1}})";
  EXPECT_NE(suite_error(R"({"task": "edges2d", "detectors": ["cumani"], )" + ds + "}"), "x");
  EXPECT_EQ(suite_error(R"({"task": "edges2d", "detectors": ["cumani"], )" + ds + "}"), "");
  const std::vector<std::pair<std::string, std::string>> bad = {
      {R"({"task": "edges2d", )" + ds + "}", "$.tasks[0]: missing \"detectors\""},
      {R"({"task": "edges2d", "detectors": ["harris"], )" + ds + "}", "$.tasks[0].detectors[0]"},
      {R"({"task": "edges2d", "detectors": ["cumani"]})", "missing \"dataset\""},
      {R"({"task": "edges2d", "detectors": ["cumani"], "dataset": "synthetic2d"})", "$.tasks[0].dataset"},
      {R"({"task": "edges2d", "detectors": [{"name": "cumani", "params": {"sigma": 0.1}}], )" + ds + "}",
       "$.tasks[0].detectors[0].params.sigma"},
      {R"({"task": "edges2d", "detectors": [{"name": "cumani", "params": {"threshold": 5, "high_threshold": 3}}], )" +
           ds + "}",
       "$.tasks[0].detectors[0].params.high_threshold"},
      {R"({"task": "edges2d", "detectors": [{"name": "canny.opencv", "params": {"low_threshold": 9}}], )" + ds + "}",
       "high_threshold"},
      {R"({"task": "edges2d", "detectors": ["cumani"], )" + ds +
           R"(, "transforms": [{"name": "rotation", "levels": [10]}]})",
       "$.tasks[0].transforms[0].name: edges2d takes photometric transforms only"},
      {R"({"task": "edges2d", "detectors": ["cumani"], )" + ds +
           R"(, "transforms": [{"name": "noise", "levels": [500]}]})",
       "$.tasks[0].transforms[0].levels[0]"},
      {R"({"task": "edges2d", "detectors": ["cumani"], )" + ds + R"(, "transforms": []})", "$.tasks[0].transforms"},
      {R"({"task": "edges2d", "detectors": ["cumani"], )" + ds + R"(, "options": {"tolerance": 2}})",
       "$.tasks[0].options.tolerance"},
      {R"({"task": "edges2d", "detectors": ["cumani"], )" + ds + R"(, "transfroms": []})", "closest: transforms"},
      {R"({"task": "edges2d", "detectors": ["cumani"], "dataset": {"name": "synthetic-edges", "params": {"cell": 500}}})",
       "$.tasks[0].dataset.params.cell"},
  };
  for (const auto& [text, expect] : bad) {
    const std::string e = suite_error(text);
    EXPECT_NE(e.find(expect), std::string::npos) << text << "\n -> " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

}  // namespace

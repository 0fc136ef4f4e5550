// Registration metrics of matching3d (issue 13): the native RANSAC rigid
// estimator, the RMSE against the true motion, FPR at 95% recall by hand,
// and registration recall of the task on rigid pairs.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "harness/app/builtin.hpp"
#include "harness/app/runner.hpp"
#include "harness/app/suite.hpp"
#include "harness/geometry/rigid.hpp"
#include "harness/metrics/matching.hpp"
#include "test_parts.hpp"
#include "test_run.hpp"

using namespace fb;

namespace {

Eigen::Matrix4d motion(double angle_deg, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle_deg * M_PI / 180, axis.normalized()).toRotationMatrix();
  T.topRightCorner<3, 1>() = t;
  return T;
}

}  // namespace

// 200 matches under a known motion, 60% of them replaced by random outliers:
// RANSAC recovers the motion (RMSE over the points ~ the 1e-3 noise) and
// counts the 80 inliers.
TEST(Registration3D, RansacRecoversTheMotionAmongOutliers) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0, 1e-3);
  const Eigen::Matrix4d T = motion(40, {1, 2, 3}, {0.5, -0.2, 1.0});
  std::vector<Eigen::Vector3d> src, dst;
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    src.push_back(p);
    pts.push_back(p.cast<float>());
    if (i % 5 < 2)
      dst.push_back(T.topLeftCorner<3, 3>() * p + T.topRightCorner<3, 1>() +
                    Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    else dst.emplace_back(3 * u(rng), 3 * u(rng), 3 * u(rng));
  }
  RigidRansacOptions o;
  o.inlier_threshold = 0.01;
  o.iterations = 2000;
  o.seed = 7;
  const RigidEstimate e = ransac_rigid(src, dst, o);
  ASSERT_TRUE(e.ok);
  EXPECT_EQ(e.inliers, 80);  // every true match (noise 1e-3 << 0.01); a random outlier within 0.01: p ~ 1e-6
  EXPECT_LT(transform_rmse(pts, e.T, T), 2e-3);
  // Deterministic for a fixed seed.
  EXPECT_EQ(ransac_rigid(src, dst, o).T, e.T);
  // Too few matches: no estimate.
  EXPECT_FALSE(ransac_rigid({src[0], src[1]}, {dst[0], dst[1]}, o).ok);
}

// RMSE by hand: a translation by (0.3, 0.4, 0) moves every point by 0.5.
TEST(Registration3D, RmseOfATranslationIsItsLength) {
  const std::vector<Eigen::Vector3f> pts = {{0, 0, 0}, {1, 2, 3}, {-4, 5, 1}};
  const Eigen::Matrix4d a = motion(10, {0, 0, 1}, {0, 0, 0});
  Eigen::Matrix4d b = a;
  b.topRightCorner<3, 1>() += Eigen::Vector3d(0.3, 0.4, 0);
  EXPECT_NEAR(transform_rmse(pts, a, b), 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(transform_rmse({}, a, b)));
}

// FPR95 by hand. Scores (lower first) with truth: 0.1 +, 0.2 +, 0.3 -, 0.4 +,
// 0.5 -, 0.6 +, 0.7 -, 0.8 -: 4 positives, 4 negatives. 95% of 4 = 3.8, so
// all 4 positives: accepted up to 0.6, 2 negatives among them: FPR 2/4.
// At 50% recall (2 positives): up to 0.2, FPR 0. A tie group is taken whole:
// with 0.6 and 0.7 tied, reaching the 4th positive accepts 3 negatives.
TEST(Registration3D, FprAt95RecallByHand) {
  std::vector<std::pair<float, bool>> s = {{0.5f, false}, {0.1f, true}, {0.7f, false}, {0.2f, true},
                                           {0.3f, false}, {0.4f, true}, {0.6f, true},  {0.8f, false}};
  EXPECT_DOUBLE_EQ(fpr_at_recall(s, 0.95), 0.5);
  EXPECT_DOUBLE_EQ(fpr_at_recall(s, 0.5), 0.0);
  s[2].first = 0.6f;  // 0.7 (negative) tied with the positive at 0.6
  EXPECT_DOUBLE_EQ(fpr_at_recall(s, 0.95), 0.75);
  EXPECT_TRUE(std::isnan(fpr_at_recall({{0.1f, true}}, 0.95)));
  EXPECT_TRUE(std::isnan(fpr_at_recall({{0.1f, false}}, 0.95)));
}

// The task on rigid pairs: a small rotation registers (RMSE well below the
// threshold), and the record states the estimator and its thresholds.
TEST(Registration3D, Matching3DRegistersRigidPairs) {
  FBTEST_REQUIRE(PCL);
  const json rep = fbtest::run_suite_text(R"({"tasks": [
    {"task": "matching3d", "pairs": [{"detector": "iss3d.pcl", "descriptor": "fpfh.pcl"}],
     "dataset": {"name": "shapes3d", "params": {"shapes": "scene", "points": 4000}},
     "transforms": [{"name": "rigid", "levels": [0, 20]}],
     "options": {"ransac_iterations": 3000}}]})");
  ASSERT_EQ(rep["records"].size(), 2u);
  for (const auto& r : rep["records"]) {
    ASSERT_EQ(r["status"], "ok") << r.dump();
    const auto& m = r["metrics"];
    EXPECT_EQ(r["registration"]["estimator"], "ransac.native");
    EXPECT_EQ(r["registration"]["iterations"], 3000);
    EXPECT_EQ(r["registration"]["inlier_threshold"], 2.0);
    EXPECT_EQ(r["registration"]["rmse_threshold"], 8.0);
    // Identity and a 20 degree rotation of the same points: most NN matches
    // are exact, so RANSAC lands on the true motion (RMSE << 1 resolution).
    EXPECT_LT(m["registration_rmse"].get<double>(), 1.0) << r["transform"];
    EXPECT_EQ(m["registration_recall"], 1.0);
    EXPECT_GT(m["registration_inliers"].get<double>(), 0.5 * m["correct_matches"].get<double>());
    ASSERT_TRUE(r["timing"].contains("register"));
  }
}

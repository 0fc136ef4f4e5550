// 3D: clouds, loaders, transforms, normals, LSH's invariances, and the three
// 3D tasks end to end (identity gives repeatability 1 and perfect matching).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cstdio>
#include <fstream>
#include <map>
#include <set>

#include "harness/app/builtin.hpp"
#include "datasets/cloud3d.hpp"
#include "datasets/images2d.hpp"
#include "descriptors/descriptor3d.hpp"
#include "harness/tasks/pairs3d.hpp"
#include "harness/app/runner.hpp"
#include "datasets/transforms3d.hpp"
#include "test_parts.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

template <class I>
std::unique_ptr<I> make(const std::string& name, const json& params = json::object()) {
  const Registry& r = builtin_registry();
  return r.create<I>(r.resolve(json{{"name", name}, {"params", params}}, Kind<I>::name, "$"));
}

TEST(Clouds, SyntheticShapesHaveAnalyticNormalsAndAResolution) {
  const Cloud s = synthetic_shape(Shape3D::Sphere, 4000, 1);
  ASSERT_EQ(s.size(), 4000u);
  ASSERT_TRUE(s.has_normals());
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_NEAR(s.points[i].norm(), 0.5f, 1e-5f);
    EXPECT_NEAR(s.normals[i].dot(s.points[i].normalized()), 1.0f, 1e-5f);
  }
  // Uniform density on a sphere of area pi: mean NN distance ~ 0.5 / sqrt(density) ~ 0.014.
  const double mr = mesh_resolution(s);
  EXPECT_GT(mr, 0.005);
  EXPECT_LT(mr, 0.03);
  const Cloud box = synthetic_shape(Shape3D::Box, 3000, 2), torus = synthetic_shape(Shape3D::Torus, 3000, 3);
  EXPECT_NEAR(static_cast<double>(box.size()), 3000, 6);
  EXPECT_EQ(torus.size(), 3000u);
}

TEST(Clouds, EstimatedNormalsAreAccurateOnSmoothShapes) {
  FBTEST_REQUIRE(PCL);
  const Cloud s = synthetic_shape(Shape3D::Sphere, 5000, 4);
  const double mr = mesh_resolution(s);
  const auto n = make<Normals3D>("normals.pcl")->estimate(s, mr);
  const NormalError e = normal_error(n, s.normals);
  // PCA over 5 mesh resolutions of a sphere of radius 35 mr: curvature bias and
  // sampling noise, measured 1.2 deg mean; require < 3 deg.
  EXPECT_LT(e.mean_deg, 3.0);
  EXPECT_EQ(e.invalid, 0);
  // Orientation: away from the centroid.
  int outward = 0;
  for (size_t i = 0; i < s.size(); ++i) outward += n[i].dot(s.points[i]) > 0;
  EXPECT_EQ(outward, static_cast<int>(s.size()));
}

TEST(Clouds, NormalsTakeRadiusOrKnnNeverBoth) {
  FBTEST_REQUIRE(PCL);
  const Registry& r = builtin_registry();
  EXPECT_THROW(r.resolve(json{{"name", "normals.pcl"}, {"params", {{"k", 10}}}}, "normals3d", "$"), InputError);
  EXPECT_THROW(r.resolve(json{{"name", "normals.pcl"}, {"params", {{"neighbourhood", "knn"}, {"radius", 3}}}},
                         "normals3d", "$"),
               InputError);
  EXPECT_NO_THROW(
      r.resolve(json{{"name", "normals.pcl"}, {"params", {{"neighbourhood", "knn"}, {"k", 10}}}}, "normals3d", "$"));
}

std::string temp(const std::string& name, const std::string& text) {
  const std::string p = ::testing::TempDir() + name;
  std::ofstream(p) << text;
  return p;
}

TEST(Loaders, ReadRealScansAndRejectBadFiles) {
  size_t dropped = 99;
  const Cloud bunny = load_cloud_file(opencv_doc_dir() + "/viz/data/bunny.ply", &dropped);
  EXPECT_EQ(bunny.size(), 1889u);  // the file's vertex count
  EXPECT_EQ(dropped, 0u);
  const Cloud rs = load_cloud_file(opencv_doc_dir() + "/surface_matching/data/rs1_normals.ply", &dropped);
  EXPECT_TRUE(rs.has_normals());
  EXPECT_GT(rs.size(), 10000u);
  auto message = [](const std::string& path) {
    try {
      size_t d;
      load_cloud_file(path, &d);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("/nonexistent/x.ply").find("/nonexistent/x.ply"), std::string::npos);
  EXPECT_NE(message(temp("garbage.ply", "this is not a ply file\n")).find("garbage.ply"), std::string::npos);
  EXPECT_NE(message(temp("x.xyz", "1 2 3\n")).find("unknown point cloud format"), std::string::npos);
  const std::string truncated = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty "
                                "float z\nend_header\n0 0 0\n1 1 1\n";
  EXPECT_FALSE(message(temp("truncated.ply", truncated)).empty());
  // Non-finite coordinates are dropped and counted, never passed on.
  const std::string with_nan =
      "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
      "0 0 0\nnan 1 1\n1 inf 0\n2 2 2\n0 1 3\n";
  const Cloud c = load_cloud_file(temp("nan.ply", with_nan), &dropped);
  EXPECT_EQ(c.size(), 3u);
  EXPECT_EQ(dropped, 2u);
}

TEST(Transforms3D, GroundTruthIsExact) {
  const Cloud c = synthetic_shape(Shape3D::Scene, 3000, 5);
  const double mr = mesh_resolution(c);
  const auto rigid = make<Transform3D>("rigid");
  const TransformedCloud id = rigid->apply(c, 0, mr, 1);
  EXPECT_TRUE(id.T.isIdentity(0));
  const TransformedCloud t = rigid->apply(c, 50, mr, 2);
  ASSERT_EQ(t.cloud.size(), c.size());
  const Eigen::Matrix3f R = t.T.topLeftCorner<3, 3>();
  EXPECT_NEAR(Eigen::AngleAxisf(R).angle() * 180 / 3.14159265f, 50.0f, 1e-3f);
  for (size_t i = 0; i < c.size(); i += 97) {
    EXPECT_LT((R * c.points[i] + t.T.topRightCorner<3, 1>() - t.cloud.points[t.source.empty() ? i : i]).norm(), 1e-5f);
    EXPECT_LT((R * c.normals[i] - t.cloud.normals[i]).norm(), 1e-5f);
  }
  const TransformedCloud v = make<Transform3D>("voxel")->apply(c, 3, mr, 0);
  EXPECT_LT(v.cloud.size(), c.size() / 2);  // leaf 3 mr on surfaces: measured 0.37 of the points
  for (size_t i = 0; i < v.cloud.size(); ++i) EXPECT_EQ(v.cloud.points[i], c.points[v.source[i]]);
  const TransformedCloud d = make<Transform3D>("decimate")->apply(c, 0.5, mr, 3);
  EXPECT_NEAR(static_cast<double>(d.cloud.size()) / c.size(), 0.5, 0.05);
  const TransformedCloud o = make<Transform3D>("outliers")->apply(c, 0.1, mr, 4);
  EXPECT_EQ(o.cloud.size(), c.size() + 300);
  EXPECT_EQ(o.source.back(), -1);
  const TransformedCloud pv = make<Transform3D>("partial-view")->apply(c, 30, mr, 0);
  EXPECT_GT(pv.cloud.size(), c.size() / 5);
  EXPECT_LT(pv.cloud.size(), c.size());
}

// LSH (the MMM seed): invariant to rotation about the vertical, not to tilt.
TEST(Lsh, InvariantToYawNotToTilt) {
  Cloud c = synthetic_shape(Shape3D::Scene, 6000, 6);
  const double mr = mesh_resolution(c);
  std::vector<int> kps;
  for (int i = 0; i < static_cast<int>(c.size()); i += 37)
    if (std::fabs(c.normals[i].z()) < 0.99f) kps.push_back(i);  // non-degenerate frames (not horizontal)
  ASSERT_GT(kps.size(), 50u);
  const auto lsh = make<Descriptor3D>("lsh");
  const Described3D a = lsh->compute(c, kps, mr);
  auto rotated = [&](const Eigen::Matrix3f& R) {
    Cloud r = c;
    for (size_t i = 0; i < c.size(); ++i) {
      r.points[i] = R * c.points[i];
      r.normals[i] = R * c.normals[i];
    }
    return lsh->compute(r, kps, mr);
  };
  const Described3D yaw = rotated(Eigen::AngleAxisf(0.65f, Eigen::Vector3f::UnitZ()).toRotationMatrix());
  const Described3D tilt = rotated(Eigen::AngleAxisf(0.5f, Eigen::Vector3f::UnitX()).toRotationMatrix());
  double worst_yaw = 0, mean_tilt = 0;
  for (size_t k = 0; k < kps.size(); ++k) {
    ASSERT_TRUE(a.valid[k]);
    worst_yaw = std::max(worst_yaw, cv::norm(a.descriptors.row(static_cast<int>(k)),
                                             yaw.descriptors.row(static_cast<int>(k)), cv::NORM_INF));
    mean_tilt +=
        cv::norm(a.descriptors.row(static_cast<int>(k)), tilt.descriptors.row(static_cast<int>(k)), cv::NORM_L1);
  }
  mean_tilt /= kps.size();
  EXPECT_LT(worst_yaw, 1e-6);
  // Tilting by 29 deg moves about half of each histogram's mass (measured L1 ~0.9).
  EXPECT_GT(mean_tilt, 0.3);
}

TEST(Lsh, HorizontalSurfacesGetADeterministicFrame) {
  const Cloud plane = synthetic_shape(Shape3D::Plane, 3000, 7);  // normals along z = up
  const double mr = mesh_resolution(plane);
  const auto lsh = make<Descriptor3D>("lsh");
  const Described3D a = lsh->compute(plane, {10, 20, 30}, mr), b = lsh->compute(plane, {10, 20, 30}, mr);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(a.valid[k]);
    EXPECT_EQ(cv::norm(a.descriptors.row(k), b.descriptors.row(k), cv::NORM_INF), 0);
    EXPECT_NEAR(cv::sum(a.descriptors.row(k))[0], 1.0, 1e-5);  // normalised counts
  }
}

json run(const std::string& text) {
  Suite s = parse_suite(text, "t.json", builtin_registry());
  RunSettings rs;
  rs.repetitions = 1;
  return run_suite(s, rs, false).report;
}

TEST(Tasks3D, IdentityGivesRepeatabilityOneAndPerfectMatching) {
  FBTEST_REQUIRE(PCL);
  const json r = run(R"({"tasks": [
    {"task": "repeatability3d", "label": "r", "detectors": ["sift3d.pcl", "iss3d.pcl", "harris3d.pcl"],
     "dataset": {"name": "shapes3d", "params": {"shapes": "box,scene", "points": 4000}},
     "transforms": [{"name": "rigid", "levels": [0]}]},
    {"task": "matching3d", "label": "m", "detectors": ["iss3d.pcl"], "descriptors": ["fpfh.pcl", "pfh.pcl", "shot.pcl", "lsh"],
     "dataset": {"name": "shapes3d", "params": {"shapes": "scene", "points": 4000}},
     "transforms": [{"name": "rigid", "levels": [0]}]}]})");
  for (const auto& rec : r["records"]) {
    ASSERT_EQ(rec["status"], "ok") << rec["error"];
    if (rec["task"] == "repeatability3d") {
      if (rec["metrics"]["visible"].get<double>() == 0) continue;
      EXPECT_DOUBLE_EQ(rec["metrics"]["relative_repeatability"].get<double>(), 1.0) << rec["case_id"];
    } else {
      EXPECT_DOUBLE_EQ(rec["metrics"]["precision_recall_auc"].get<double>(), 1.0) << rec["case_id"];
      EXPECT_DOUBLE_EQ(rec["metrics"]["inlier_ratio"].get<double>(), 1.0) << rec["case_id"];
      EXPECT_EQ(rec["metrics"]["feature_match_recall"], 1.0);
    }
  }
}

TEST(Tasks3D, RecognitionAndDegradationBehaveAsExpected) {
  FBTEST_REQUIRE(PCL);
  const json r = run(R"({"tasks": [
    {"task": "recognition3d", "descriptors": ["vfh.pcl"],
     "dataset": {"name": "shapes3d", "params": {"shapes": "sphere,cylinder,torus,scene", "points": 3000}},
     "options": {"views": 8}},
    {"task": "matching3d", "label": "noise", "pairs": [{"detector": "iss3d.pcl", "descriptor": "shot.pcl"}],
     "dataset": {"name": "shapes3d", "params": {"shapes": "scene", "points": 5000}},
     "transforms": [{"name": "noise3d", "levels": [0.1, 1.0]}]}]})");
  std::map<double, double> auc;
  for (const auto& rec : r["records"]) {
    ASSERT_EQ(rec["status"], "ok") << rec["error"];
    if (rec["task"] == "recognition3d") {
      // Four distinct shapes from unseen azimuths: measured top-1 1.00; require 0.75.
      EXPECT_GE(rec["metrics"]["top1_accuracy"].get<double>(), 0.75);
      EXPECT_EQ(rec["confusion"]["classes"].size(), 4u);
    } else {
      auc[rec["transform"]["level"].get<double>()] = rec["metrics"]["precision_recall_auc"].get<double>();
    }
  }
  EXPECT_GT(auc[0.1], auc[1.0]);  // more noise, worse matching
}

// A selection (run --filter / --shard) detects and describes only the clouds
// its cases use (issue 15: a shard paid for the whole section); the cases it
// runs must have exactly the full run's values.
TEST(Tasks3D, SelectionComputesOnlyItsCasesWithTheFullRunsValues) {
  FBTEST_REQUIRE(PCL);
  const std::string text = R"({"tasks": [
    {"task": "repeatability3d", "label": "r", "detectors": ["iss3d.pcl", "harris3d.pcl"],
     "dataset": {"name": "shapes3d", "params": {"shapes": "box,scene", "points": 3000}},
     "transforms": [{"name": "noise3d", "levels": [0.1, 0.5]}]},
    {"task": "matching3d", "label": "m", "detectors": ["iss3d.pcl"], "descriptors": ["fpfh.pcl", "lsh"],
     "dataset": {"name": "shapes3d", "params": {"shapes": "box,scene", "points": 3000}},
     "transforms": [{"name": "noise3d", "levels": [0.1, 0.5]}]}]})";
  const json full = run(text);
  std::map<std::string, json> by_id;
  for (const auto& rec : full["records"]) by_id[rec["case_id"].get<std::string>()] = rec["metrics"];
  const std::set<std::string> pick = {"r/harris3d.pcl/scene/noise3d@0.5", "m/iss3d.pcl+lsh/box/noise3d@0.1"};
  ASSERT_TRUE(by_id.count(*pick.begin()) && by_id.count(*pick.rbegin()));
  Suite s = parse_suite(text, "t.json", builtin_registry());
  RunSettings rs;
  rs.repetitions = 1;  // as run() above
  rs.select = [&](size_t, const json& r) { return pick.count(r["case_id"].get<std::string>()) > 0; };
  const json only = run_suite(s, rs, false).report;
  ASSERT_EQ(only["records"].size(), 2u);
  for (const auto& rec : only["records"]) {
    ASSERT_EQ(rec["status"], "ok") << rec["error"];
    EXPECT_EQ(rec["metrics"], by_id[rec["case_id"].get<std::string>()]) << rec["case_id"];
  }
}

TEST(Tasks3D, SuiteErrorsNameThePath) {
  FBTEST_REQUIRE(PCL);
  auto err = [](const std::string& t) {
    try {
      parse_suite(t, "s.json", builtin_registry());
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err(R"({"tasks": [{"task": "repeatability3d", "detectors": ["sift3d"], "dataset": "shapes3d",
                   "transforms": [{"name": "rigid", "levels": [10]}]}]})")
                .find("closest: sift3d.pcl"),
            std::string::npos);
  EXPECT_NE(err(R"({"tasks": [{"task": "repeatability3d", "detectors": ["iss3d.pcl"], "dataset": "shapes3d",
                   "transforms": [{"name": "rigid", "levels": [200]}]}]})")
                .find("$.tasks[0].transforms[0].levels[0]"),
            std::string::npos);
  EXPECT_NE(err(R"({"tasks": [{"task": "matching3d", "detectors": ["iss3d.pcl"], "descriptors": ["lsh"],
                   "dataset": {"name": "shapes3d", "params": {"shapes": "cube"}}, "transforms": [{"name": "rigid", "levels": [1]}]}]})")
                .find("unknown shape 'cube'"),
            std::string::npos);
  EXPECT_NE(err(R"({"tasks": [{"task": "recognition3d", "descriptors": ["vfh.pcl"],
                   "dataset": {"name": "shapes3d", "params": {"shapes": "box"}}}]})")
                .find("at least two objects"),
            std::string::npos);
}

}  // namespace

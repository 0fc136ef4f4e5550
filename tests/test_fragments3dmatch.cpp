// The 3DMatch fragment layout (issue 13): the gt_info registration error by
// hand, featbench's own scene written in the layout and read back (the pose
// convention checked on the points), one-line errors for malformed files,
// and matching3d's registration recall over the scene's pairs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "datasets/fragments3dmatch.hpp"
#include "harness/app/builtin.hpp"
#include "harness/core/build_options.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/registry.hpp"
#include "harness/geometry/cloud3d.hpp"
#include "harness/geometry/rigid.hpp"
#include "harness/metrics/matching.hpp"
#include "test_parts.hpp"
#include "test_run.hpp"

using namespace fb;
namespace fs = std::filesystem;

namespace {

Eigen::Matrix4d motion(double angle_rad, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  T.topRightCorner<3, 1>() = t;
  return T;
}

std::string fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("fbtest-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d.string();
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

// Hand computation: e = [t; q.xyz] of inv(T_gt) T_est, RMSE^2 = e^T info e / info(0,0)
// with info = sum [I, -2[p]x]^T [I, -2[p]x].
//  - a translation offset t: RMSE = |t| exactly (info's top-left block is N I);
//  - a rotation offset by theta about z through the origin: every point moves
//    2 sin(theta/2) |p_xy|, and the form gives 2 |q x p| = 2 sin(theta/2) |p_xy|:
//    points (1,0,0) and (0,2,0) -> RMSE = 2 sin(theta/2) sqrt((1 + 4) / 2);
//  - both forms agree to second order on a general small offset (within 1%).
TEST(Fragments3DMatch, InformationRmseByHand) {
  const std::vector<Eigen::Vector3d> pts = {{1, 0, 0}, {0, 2, 0}};
  const Matrix6d info = registration_information(pts);
  EXPECT_DOUBLE_EQ(info(0, 0), 2.0);
  const Eigen::Matrix4d gt = motion(0.7, {1, 2, 3}, {0.3, -0.1, 2.0});
  const Eigen::Matrix4d shift = motion(0, {0, 0, 1}, {0.03, 0.04, 0});
  EXPECT_NEAR(information_rmse(gt * shift, gt, info), 0.05, 1e-12);
  const double theta = 2.0 * M_PI / 180;
  const Eigen::Matrix4d turn = motion(theta, {0, 0, 1}, {0, 0, 0});
  EXPECT_NEAR(information_rmse(gt * turn, gt, info), 2 * std::sin(theta / 2) * std::sqrt(2.5), 1e-12);
  // A general small offset: the exact RMSE over the same points.
  std::vector<Eigen::Vector3f> ptsf;
  std::vector<Eigen::Vector3d> cloud;
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d p(std::sin(k), std::cos(3 * k), 0.5 * std::sin(7 * k));
    cloud.push_back(p);
    ptsf.push_back(p.cast<float>());
  }
  const Eigen::Matrix4d off = motion(1.5 * M_PI / 180, {1, -1, 2}, {0.02, -0.01, 0.015});
  const double exact = transform_rmse(ptsf, gt * off, gt);
  EXPECT_NEAR(information_rmse(gt * off, gt, registration_information(cloud)), exact, 0.01 * exact);
}

// featbench's scene in the layout: 5 fragments, pairs j - i <= 2 (7), poses
// rigid; the convention x_i = T x_j holds on the points: every point of
// fragment j shared with fragment i lands on one of fragment i's points
// (within float rounding), at least 40% of fragment j; gt.info's info(0,0)
// is that shared count.
TEST(Fragments3DMatch, WrittenSceneReadsBackWithTheConvention) {
  const std::string dir = fresh_dir("frag-scene");
  FragmentSceneOptions o;
  o.fragments = 5;
  o.points = 6000;
  write_3dmatch_scene(dir, o);
  const std::vector<FragmentPose> poses = read_gt_log(dir + "/gt.log");
  const std::vector<FragmentInfo> infos = read_gt_info(dir + "/gt.info");
  ASSERT_EQ(poses.size(), 7u);
  ASSERT_EQ(infos.size(), 7u);
  for (size_t k = 0; k < poses.size(); ++k) {
    const FragmentPose& p = poses[k];
    EXPECT_EQ(p.n, 5);
    EXPECT_LE(p.j - p.i, 2);
    EXPECT_EQ(infos[k].i, p.i);
    EXPECT_EQ(infos[k].j, p.j);
    size_t dropped = 0;
    const Cloud ci = load_cloud_file(dir + "/cloud_bin_" + std::to_string(p.i) + ".ply", &dropped);
    const Cloud cj = load_cloud_file(dir + "/cloud_bin_" + std::to_string(p.j) + ".ply", &dropped);
    KdTree3 tree(ci.points);
    int landed = 0;
    for (const auto& x : cj.points) {
      const Eigen::Vector3d y = (p.T * x.cast<double>().homogeneous()).head<3>();
      const auto nn = tree.knn(y.cast<float>(), 1);
      landed += !nn.empty() && std::sqrt(nn[0].second) < 1e-5;
    }
    EXPECT_GE(landed, static_cast<int>(0.4 * cj.size())) << p.i << " " << p.j;
    EXPECT_EQ(infos[k].info(0, 0), landed) << p.i << " " << p.j;
  }
  fs::remove_all(dir);
}

// One line naming file:line (or the file) for each malformed input.
TEST(Fragments3DMatch, MalformedFilesGiveOneLine) {
  const std::string dir = fresh_dir("frag-bad");
  FragmentSceneOptions o;
  o.fragments = 3;
  o.points = 3000;
  write_3dmatch_scene(dir, o);
  const std::string log = dir + "/gt.log";
  write(log, "0 1 3\n1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  EXPECT_NE(error_of([&] { read_gt_log(log); }).find(log + ":1: block ends after 3 of 4"), std::string::npos)
      << error_of([&] { read_gt_log(log); });
  write(log, "0 1 3\n1 0 0 0\n0 1 0 0\n0 0 1 x\n0 0 0 1\n");
  EXPECT_NE(error_of([&] { read_gt_log(log); }).find(log + ":4: expected 4 numbers"), std::string::npos);
  write(log, "0 1 3\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n\n0 2 3\n2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_NE(error_of([&] { read_gt_log(log); }).find(log + ":7: pose of pair 0 2 is not rigid"), std::string::npos)
      << error_of([&] { read_gt_log(log); });
  write(log, "0 5 3\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_NE(error_of([&] { read_gt_log(log); }).find(log + ":1: fragment pair"), std::string::npos);
  const std::string info = dir + "/gt.info";
  write(info, "0 1 3\n1 0 0 0 0 0\n0 1 0 0 0 0\n0 0 1 0 0 0\n0 0 0 1 0 0\n0 0 0 0 1 0\n2 0 0 0 0 1\n");
  EXPECT_NE(error_of([&] { read_gt_info(info); }).find(info + ":1: information matrix of pair 0 1 is not symmetric"),
            std::string::npos);
  // The dataset: a fragment gt.log names that is missing; a pair without its gt.info block.
  write(log, "0 1 3\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n0 2 3\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  write(info, "0 1 3\n1 0 0 0 0 0\n0 1 0 0 0 0\n0 0 1 0 0 0\n0 0 0 1 0 0\n0 0 0 0 1 0\n0 0 0 0 0 1\n");
  const Registry& reg = builtin_registry();
  const ComponentRef ref =
      reg.resolve(json{{"name", "fragments-3dmatch"}, {"params", {{"root", dir}}}}, "dataset3d", "t.dataset");
  const auto ds = reg.create<CloudDataset>(ref);
  EXPECT_NE(error_of([&] { ds->check(); }).find(info + ": has no block for pair 0 2 of " + log + ":6"),
            std::string::npos)
      << error_of([&] { ds->check(); });
  fs::remove(dir + "/cloud_bin_2.ply");
  EXPECT_EQ(error_of([&] { ds->check(); }), dir + "/cloud_bin_2.ply: fragment named by " + dir + "/gt.log not found");
  fs::remove_all(dir);
}

// matching3d on featbench's own scene (generated, read back through the
// layout): every pair registers (clean fragments: RMSE far below 0.2 m),
// consecutive pairs have no recall value (3DMatch counts j > i + 1 only), the
// record states the gt_info form and metres; the same records on 1 thread.
TEST(Fragments3DMatch, Matching3DRegistersTheFragments) {
  FBTEST_REQUIRE(PCL);
  const std::string dir = fresh_dir("frag-task");
  const std::string suite = R"({"tasks": [
    {"task": "matching3d", "pairs": [{"detector": "iss3d.pcl", "descriptor": "fpfh.pcl"}],
     "dataset": {"name": "fragments-3dmatch", "params": {"root": ")" +
                            dir + R"(", "generate": true, "fragments": 4, "points": 8000}},
     "options": {"ransac_iterations": 3000}}]})";
  const json rep = fbtest::run_suite_text(suite);
  ASSERT_EQ(rep["records"].size(), 6u);  // pairs j - i <= 2 of 4 fragments + the scene aggregate
  int non_consecutive = 0;
  for (const auto& r : rep["records"]) {
    ASSERT_EQ(r["status"], "ok") << r.dump();
    if (r["transform"]["name"] == "scene-aggregate") continue;  // SceneAggregate* tests
    const auto& m = r["metrics"];
    EXPECT_EQ(r["transform"]["name"], "gt.log");
    EXPECT_EQ(r["registration"]["unit"], "m");
    EXPECT_EQ(r["registration"]["rmse_form"], "gt_info");
    EXPECT_EQ(r["registration"]["rmse_threshold"], 0.2);
    EXPECT_EQ(r["feature_match"]["tau1"], 0.1);
    EXPECT_LT(m["registration_rmse"].get<double>(), 0.05) << r["fragment_pair"];
    if (r["fragment_pair"]["consecutive"].get<bool>()) {
      EXPECT_TRUE(m["registration_recall"].is_null());
    } else {
      ++non_consecutive;
      EXPECT_EQ(m["registration_recall"], 1.0);
    }
    EXPECT_EQ(m["feature_match_recall"], 1.0);
  }
  EXPECT_EQ(non_consecutive, 2);
  const json one = fbtest::run_suite_text(suite, 1);
  for (size_t k = 0; k < rep["records"].size(); ++k)
    EXPECT_EQ(one["records"][k]["metrics"], rep["records"][k]["metrics"]);
  fs::remove_all(dir);
}

// The PCL peer and the native RANSAC on the same 150 matches of a known
// motion (noise 1 mm, 50% random outliers): both recover it within 3 mm RMSE
// over the points (the noise level; a wrong hypothesis is off by metres) and
// count the same inliers within 5.
TEST(Fragments3DMatch, PclAndNativeRansacAgree) {
  FBTEST_REQUIRE(PCL);
#if FB_BUILT(PCL)
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0, 1e-3);
  const Eigen::Matrix4d T = motion(1.1, {2, -1, 1}, {0.4, 0.3, -0.6});
  std::vector<Eigen::Vector3d> src, dst;
  std::vector<Eigen::Vector3f> pts;
  for (int k = 0; k < 150; ++k) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    pts.push_back(p.cast<float>());
    src.push_back(p);
    const Eigen::Vector3d q = (T * p.homogeneous()).head<3>();
    dst.push_back(k % 2 ? Eigen::Vector3d(u(rng), u(rng), u(rng))
                        : Eigen::Vector3d(q.x() + noise(rng), q.y() + noise(rng), q.z() + noise(rng)));
  }
  RigidRansacOptions o;
  o.inlier_threshold = 0.01;
  o.iterations = 2000;
  const RigidEstimate a = ransac_rigid(src, dst, o), b = ransac_rigid_pcl(src, dst, o);
  ASSERT_TRUE(a.ok);
  ASSERT_TRUE(b.ok);
  EXPECT_LT(transform_rmse(pts, a.T, T), 3e-3);
  EXPECT_LT(transform_rmse(pts, b.T, T), 3e-3);
  EXPECT_NEAR(a.inliers, 75, 5);
  EXPECT_NEAR(b.inliers, a.inliers, 5);
#endif
}

// Both estimators register featbench's fragment pairs (clean fragments)
// within 5 cm gt_info RMSE, selected per suite case by options.estimator.
TEST(Fragments3DMatch, PclEstimatorRegistersTheFragments) {
  FBTEST_REQUIRE(PCL);
  const std::string dir = fresh_dir("frag-pcl");
  const json rep = fbtest::run_suite_text(R"({"tasks": [
    {"task": "matching3d", "label": "native", "pairs": [{"detector": "iss3d.pcl", "descriptor": "fpfh.pcl"}],
     "dataset": {"name": "fragments-3dmatch", "params": {"root": ")" +
                                          dir + R"(", "generate": true, "fragments": 4, "points": 8000}}},
    {"task": "matching3d", "label": "pcl", "pairs": [{"detector": "iss3d.pcl", "descriptor": "fpfh.pcl"}],
     "dataset": {"name": "fragments-3dmatch", "params": {"root": ")" +
                                          dir + R"(", "generate": true, "fragments": 4, "points": 8000}},
     "options": {"estimator": "ransac.pcl"}}]})");
  ASSERT_EQ(rep["records"].size(), 12u);  // (5 pairs + the scene aggregate) x 2 estimators
  for (const auto& r : rep["records"]) {
    ASSERT_EQ(r["status"], "ok") << r.dump();
    if (r["transform"]["name"] == "scene-aggregate") continue;
    EXPECT_EQ(r["registration"]["estimator"], r["label"] == "pcl" ? "ransac.pcl" : "ransac.native");
    EXPECT_LT(r["metrics"]["registration_rmse"].get<double>(), 0.05) << r["label"] << r["fragment_pair"];
  }
  fs::remove_all(dir);
}

// Fragments cut from real scans Debian's opencv-doc ships: the bunny (metres)
// and the parasaurolophus model (millimetres, scaled by 1e-3). The layout
// round trip as for the synthetic scene: every shared point of fragment j
// lands on a point of fragment i under the written pose within 1e-5 m (float
// rounding of coordinates below 2 m), at least 40% of fragment j shared, and
// gt.info's info(0,0) is that shared count; the scan is in metres (the model
// spans 0.26 m along its longest axis, opencv-doc's file 262.7 mm).
TEST(Fragments3DMatch, RealScanFragmentsReadBackWithTheConvention) {
  for (const char* source : {"bunny", "parasaurolophus"}) {
    const std::string dir = fresh_dir(std::string("frag-real-") + source);
    FragmentSceneOptions o;
    o.fragments = 4;
    o.points = 5000;
    o.source = source;
    write_3dmatch_scene(dir, o);
    std::ifstream marker(dir + "/" + kSceneMarker);
    const std::string have((std::istreambuf_iterator<char>(marker)), std::istreambuf_iterator<char>());
    EXPECT_EQ(have, scene_marker(o));
    EXPECT_NE(have.find(std::string("source=") + source), std::string::npos);
    const std::vector<FragmentPose> poses = read_gt_log(dir + "/gt.log");
    const std::vector<FragmentInfo> infos = read_gt_info(dir + "/gt.info");
    ASSERT_EQ(poses.size(), 5u);  // j - i <= 2 of 4
    ASSERT_EQ(infos.size(), 5u);
    size_t total = 0;
    for (size_t k = 0; k < poses.size(); ++k) {
      const FragmentPose& p = poses[k];
      size_t dropped = 0;
      const Cloud ci = load_cloud_file(dir + "/cloud_bin_" + std::to_string(p.i) + ".ply", &dropped);
      const Cloud cj = load_cloud_file(dir + "/cloud_bin_" + std::to_string(p.j) + ".ply", &dropped);
      KdTree3 tree(ci.points);
      int landed = 0;
      Eigen::AlignedBox3d box;
      for (const auto& x : cj.points) {
        const Eigen::Vector3d y = (p.T * x.cast<double>().homogeneous()).head<3>();
        box.extend(x.cast<double>());
        const auto nn = tree.knn(y.cast<float>(), 1);
        landed += !nn.empty() && std::sqrt(nn[0].second) < 1e-5;
      }
      EXPECT_GE(landed, static_cast<int>(0.4 * cj.size())) << source << " " << p.i << " " << p.j;
      EXPECT_EQ(infos[k].info(0, 0), landed) << source << " " << p.i << " " << p.j;
      EXPECT_LT(box.sizes().maxCoeff(), 0.3) << source << ": not in metres";
      EXPECT_GT(box.sizes().maxCoeff(), 0.05) << source;
      total += cj.size();
    }
    EXPECT_GT(total, 0u);
    fs::remove_all(dir);
  }
  FragmentSceneOptions o;
  o.source = "parasaurolophus";
  EXPECT_NE(scene_origin(o).find("mm, scaled by 0.001 to metres"), std::string::npos) << scene_origin(o);
}

// A scan name that is not in the table, and a shipped scan that is missing
// (FEATBENCH_DATA_DIR pointed elsewhere): one line naming the file and the
// Debian package, at suite parse.
TEST(Fragments3DMatch, MissingShippedScanGivesOneLine) {
  EXPECT_EQ(error_of([] { check_scene_source("teapot", "t.source"); }),
            "t.source: unknown scene source 'teapot' (shapes, bunny, parasaurolophus, parasaurolophus-28k, rs1, rs22)");
  const std::string dir = fresh_dir("frag-nodata");
  fs::create_directories(dir);
  const char* old = std::getenv("FEATBENCH_DATA_DIR");
  const std::string keep = old ? old : "";
  ::setenv("FEATBENCH_DATA_DIR", dir.c_str(), 1);
  EXPECT_EQ(error_of([] { check_scene_source("bunny", "t.source"); }),
            dir + "/viz/data/bunny.ply: scan 'bunny' not found (install Debian's opencv-doc)");
  const std::string err = fbtest::suite_error(R"({"tasks": [
    {"task": "matching3d", "pairs": [{"detector": "iss3d.pcl", "descriptor": "fpfh.pcl"}],
     "dataset": {"name": "fragments-3dmatch", "params": {"generate": true, "source": "rs1"}}}]})");
  if (old) ::setenv("FEATBENCH_DATA_DIR", keep.c_str(), 1);
  else ::unsetenv("FEATBENCH_DATA_DIR");
  if (FB_BUILT(PCL))
    EXPECT_EQ(err,  // the suite parser names the suite file first
              "s.json: " + dir +
                  "/surface_matching/data/rs1_normals.ply: scan 'rs1' not found (install Debian's opencv-doc)");
  fs::remove_all(dir);
}

// The scene aggregate by hand: 5 pairs of a 4-fragment scene,
//   (0,1) consecutive, FMR 1, inlier ratio 0.3;  (0,2) registered, FMR 1, 0.2;
//   (1,2) consecutive, FMR 0, 0.04;              (1,3) not registered, FMR 1, 0.1;
//   (2,3) consecutive, failed.
// Registration recall = 1 registered / 2 non-consecutive = 0.5; FMR = 3 / 5
// pairs = 0.6 (the failed one counts 0); mean inlier ratio over the 4 that
// have one = 0.64 / 4 = 0.16.
TEST(Fragments3DMatch, SceneAggregateByHand) {
  const double nan = std::nan("");
  const std::vector<ScenePairResult> r = {{true, true, nan, 1, 0.3},
                                          {false, true, 1, 1, 0.2},
                                          {true, true, nan, 0, 0.04},
                                          {false, true, 0, 1, 0.1},
                                          {true, false, nan, nan, nan}};
  const SceneAggregate a = aggregate_scene(r);
  EXPECT_EQ(a.pairs, 5);
  EXPECT_EQ(a.non_consecutive, 2);
  EXPECT_EQ(a.registered, 1);
  EXPECT_EQ(a.failed, 1);
  EXPECT_DOUBLE_EQ(a.registration_recall, 0.5);
  EXPECT_DOUBLE_EQ(a.feature_match_recall, 0.6);
  EXPECT_NEAR(a.mean_inlier_ratio, 0.16, 1e-12);
  // Only consecutive pairs: no registration recall to count.
  EXPECT_TRUE(std::isnan(aggregate_scene({{true, true, nan, 1, 0.5}}).registration_recall));
}

// matching3d registers the parasaurolophus fragments (opencv-doc, metres):
// thresholds scaled to the 0.26 m model (mesh resolution ~4 mm at 4000
// points): tau1 1.5 cm, RANSAC 7.5 mm, success at RMSE <= 2 cm; every pair
// within 1 cm (the clean cut: a wrong hypothesis is off by the model's size),
// both non-consecutive pairs registered, FMR 1. The scene aggregate record
// has its own case id and the hand-countable values (5 pairs, 2
// non-consecutive, recall 1); records identical on 1 thread; a run selecting
// only the aggregate computes the same values.
TEST(Fragments3DMatch, Matching3DRegistersRealScanFragments) {
  FBTEST_REQUIRE(PCL);
  const std::string dir = fresh_dir("frag-real-task");
  const std::string text = R"({"tasks": [
    {"task": "matching3d", "label": "real", "pairs": [{"detector": "iss3d.pcl", "descriptor": "fpfh.pcl"}],
     "dataset": {"name": "fragments-3dmatch", "params": {"root": ")" +
                           dir + R"(", "generate": true, "fragments": 4, "points": 4000, "source": "parasaurolophus"}},
     "options": {"ransac_iterations": 2000, "tau1_m": 0.015, "ransac_threshold_m": 0.0075,
                 "registration_rmse_m": 0.02}}]})";
  const json rep = fbtest::run_suite_text(text);
  ASSERT_EQ(rep["records"].size(), 6u);
  const json* agg = nullptr;
  for (const auto& r : rep["records"]) {
    ASSERT_EQ(r["status"], "ok") << r.dump();
    if (r["transform"]["name"] == "scene-aggregate") {
      agg = &r;
      continue;
    }
    const auto& m = r["metrics"];
    EXPECT_NE(r["fragment_pair"]["generated_from"].get<std::string>().find("parasaurolophus_6700.ply (mm, scaled"),
              std::string::npos);
    EXPECT_LT(m["registration_rmse"].get<double>(), 0.01) << r["fragment_pair"];
    if (!r["fragment_pair"]["consecutive"].get<bool>()) EXPECT_EQ(m["registration_recall"], 1.0);
    EXPECT_EQ(m["feature_match_recall"], 1.0);
  }
  ASSERT_NE(agg, nullptr);
  EXPECT_EQ((*agg)["case_id"], "real/iss3d.pcl+fpfh.pcl/scene/aggregate");
  EXPECT_EQ((*agg)["metrics"]["scene_pairs"], 5.0);
  EXPECT_EQ((*agg)["metrics"]["scene_non_consecutive_pairs"], 2.0);
  EXPECT_EQ((*agg)["metrics"]["scene_registered_pairs"], 2.0);
  EXPECT_EQ((*agg)["metrics"]["scene_registration_recall"], 1.0);
  EXPECT_EQ((*agg)["metrics"]["scene_feature_match_recall"], 1.0);
  EXPECT_EQ((*agg)["scene_aggregate"]["pairs"].size(), 5u);
  const json one = fbtest::run_suite_text(text, 1);
  ASSERT_EQ(one["records"].size(), rep["records"].size());
  for (size_t k = 0; k < rep["records"].size(); ++k)
    EXPECT_EQ(one["records"][k]["metrics"], rep["records"][k]["metrics"]);
  Suite s = parse_suite(text, "t.json", builtin_registry());
  RunSettings rs;
  rs.repetitions = 1;
  rs.select = [](size_t, const json& r) { return r["case_id"] == "real/iss3d.pcl+fpfh.pcl/scene/aggregate"; };
  const json only = run_suite(s, rs, false).report;
  ASSERT_EQ(only["records"].size(), 1u);
  EXPECT_EQ(only["records"][0]["metrics"], (*agg)["metrics"]);
  fs::remove_all(dir);
}

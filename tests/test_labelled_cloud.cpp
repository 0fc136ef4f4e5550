// classification3d on real labelled point clouds (issue 13): the
// labelled-cloud dataset's two layouts (PLY with a label property,
// Semantic3D .txt + .labels) from fixtures written here, their one-line
// errors, unlabelled points excluded from scoring, F1 and the Wilson
// intervals against hand computations, and the real b9_training.ply that
// Debian's libcgal-demo ships (MMM variants and CGAL's random forest side by
// side).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include "datasets/range_scan.hpp"
#include "harness/app/builtin.hpp"
#include "harness/app/runner.hpp"
#include "harness/app/suite.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/registry.hpp"
#include "harness/core/sha256.hpp"
#include "harness/metrics/classification.hpp"
#include "harness/tasks/task.hpp"
#include "test_parts.hpp"
#include "test_run.hpp"

using namespace fb;

namespace {

std::string tmp(const std::string& name) { return ::testing::TempDir() + "fb-labelled-" + name; }

// A labelled scene: a flat ground (label 0) over x in [0, 20], y in [0, 10],
// and bushes (label 1: points scattered in a volume 0.5-2.5 m high) over
// y in [3, 7] at x in [4, 8] and [13, 17]; every third point unlabelled
// (-1). Flat against volumetric is what the local shape histogram sees
// (a flat roof would look like the ground to it).
struct Pt {
  double x, y, z;
  int label;
};
std::vector<Pt> scene_points() {
  std::vector<Pt> p;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 3000; ++i) {
    const double x = 20 * u(rng), y = 10 * u(rng);
    const bool bush = (x > 4 && x < 8 && y > 3 && y < 7) || (x > 13 && x < 17 && y > 3 && y < 7);
    const double z = bush ? 0.5 + 2 * u(rng) : 0.02 * u(rng);
    p.push_back({x + 600000, y + 240000, z + 80, i % 3 == 2 ? -1 : (bush ? 1 : 0)});
  }
  return p;
}

// Binary little-endian PLY: double x, y, z, int label (as CGAL writes b9).
void write_labelled_ply(const std::string& path, const std::vector<Pt>& pts, const std::string& label_name = "label") {
  std::ofstream o(path, std::ios::binary);
  o << "ply\nformat binary_little_endian 1.0\nelement vertex " << pts.size()
    << "\nproperty double x\nproperty double y\nproperty double z\nproperty int " << label_name << "\nend_header\n";
  for (const auto& p : pts) {
    o.write(reinterpret_cast<const char*>(&p.x), 8);
    o.write(reinterpret_cast<const char*>(&p.y), 8);
    o.write(reinterpret_cast<const char*>(&p.z), 8);
    o.write(reinterpret_cast<const char*>(&p.label), 4);
  }
}

json run_text(const std::string& text, int threads = 0) { return fbtest::run_suite_text(text, threads); }

std::string suite_for(const std::string& dataset_params, const std::string& extra = "") {
  return R"({"name": "lc", "seed": 1, "repetitions": 1, "tasks": [{"task": "classification3d",
    "dataset": {"name": "labelled-cloud", "params": )" +
         dataset_params + R"(},
    "descriptor": {"name": "lsh", "params": {"side": 2.0, "side_unit": "absolute"}},
    "smoothers": ["mrf.alpha-expansion"])" +
         extra + "}]}";
}

std::string load_error(const std::string& params) {
  try {
    const Registry& reg = builtin_registry();
    const auto d = reg.create<ScanDataset>(
        reg.resolve(json::parse(R"({"name": "labelled-cloud", "params": )" + params + "}"), "scanset3d", "$"));
    d->load(1);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// F1 and the Wilson interval by hand. Confusion [truth][predicted]
// {{8, 2, 0}, {1, 3, 0}, {0, 0, 0}}: F1_0 = 2*8/(10+9) = 16/19, F1_1 =
// 2*3/(4+5) = 2/3, class 2 has no truth: F1 null and left out of the mean
// (CGAL's mean_f1_score), mean F1 = (16/19 + 2/3)/2. Wilson 95% of recall_1
// = 3/4: centre (3 + 1.9208)/(4 + 3.8416) = 0.62753, half width
// 1.96 sqrt(3*1/4 + 0.9604)/7.8416 = 0.32689: [0.30064, 0.95442] (as
// statsmodels' proportion_confint(3, 4, method="wilson") gives).
TEST(LabelledCloud, F1AndWilsonIntervalByHand) {
  const metrics::ClassScores s = metrics::classification_scores({{8, 2, 0}, {1, 3, 0}, {0, 0, 0}});
  EXPECT_NEAR(s.f1[0], 16.0 / 19.0, 1e-12);
  EXPECT_NEAR(s.f1[1], 2.0 / 3.0, 1e-12);
  EXPECT_TRUE(std::isnan(s.f1[2]));
  EXPECT_NEAR(s.mean_f1, (16.0 / 19.0 + 2.0 / 3.0) / 2, 1e-12);
  EXPECT_NEAR(s.recall_low[1], 0.30064, 1e-4);
  EXPECT_NEAR(s.recall_high[1], 0.95442, 1e-4);
  EXPECT_TRUE(std::isnan(s.recall_low[2]));
  // Overall accuracy 11/14 over 14 trials, the same formula.
  const metrics::Interval oa = metrics::wilson_interval(11, 14);
  EXPECT_NEAR(s.overall_accuracy_low, oa.low, 1e-12);
  EXPECT_NEAR(s.overall_accuracy_high, oa.high, 1e-12);
  EXPECT_LT(oa.low, 11.0 / 14);
  EXPECT_GT(oa.high, 11.0 / 14);
  // F1 of a class with truth but no prediction is 0 (CGAL: p = 0, r = 0 -> 0).
  const metrics::ClassScores z = metrics::classification_scores({{5, 0}, {3, 0}});
  EXPECT_EQ(z.f1[1], 0.0);
  EXPECT_NEAR(z.mean_f1, (2.0 * 5 / (5 + 8) + 0) / 2, 1e-12);
}

// PLY fixture: unlabelled points are in the graph but never scored; the
// confusion holds exactly the labelled test points of the checkerboard's
// odd tiles; georeferenced coordinates (6e5 m) are recentred; the file's
// SHA-256 is in the record.
TEST(LabelledCloud, PlyFixtureScoresLabelledPointsOnly) {
  const std::string f = tmp("scene.ply");
  const auto pts = scene_points();
  write_labelled_ply(f, pts);
  const json rep =
      run_text(suite_for(R"({"file": ")" + f + R"(", "classes": "ground,vegetation", "neighbours": 6, "tile": 2.5})"));
  const auto& recs = rep["records"];
  ASSERT_EQ(recs.size(), 2u);
  // The test tiles: 2.5 m squares from the minimum corner with i + j odd.
  double x0 = pts[0].x, y0 = pts[0].y;
  for (const auto& p : pts) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
  }
  double labelled_test = 0, unlabelled_test = 0;
  for (const auto& p : pts)
    if ((static_cast<long long>(std::floor((p.x - x0) / 2.5)) + static_cast<long long>(std::floor((p.y - y0) / 2.5))) %
            2 !=
        0)
      (p.label >= 0 ? labelled_test : unlabelled_test) += 1;
  for (const auto& r : recs) {
    ASSERT_EQ(r["status"], "ok") << r.dump();
    const auto& m = r["metrics"];
    EXPECT_EQ(m["unlabelled_test_items"].get<double>(), unlabelled_test);
    EXPECT_EQ(m["test_polygons"].get<double>(), labelled_test + unlabelled_test);
    EXPECT_EQ(m["polygons.ground"].get<double>() + m["polygons.vegetation"].get<double>(), labelled_test);
    EXPECT_EQ(r["confusion"]["classes"], json({"ground", "vegetation"}));
    EXPECT_EQ(r["dataset"]["unit"], "points");
    ASSERT_EQ(r["dataset"]["files"].size(), 1u);
    EXPECT_EQ(r["dataset"]["files"][0]["sha256"], sha256_file(f));
    // Flat ground against scattered bushes: separable by the LSH (measured
    // below; the margin is loose on purpose).
    std::cout << "[fixture] " << r["variant"].get<std::string>() << " OA " << m["overall_accuracy"] << " mF1 "
              << m["mean_f1"] << "\n";
    EXPECT_GT(m["overall_accuracy"].get<double>(), 0.8) << r["variant"];
    EXPECT_GT(m["mean_f1"].get<double>(), 0.7) << r["variant"];
  }
  std::remove(f.c_str());
}

// Semantic3D layout: x y z intensity r g b lines, labels 0 (unlabelled) ..
// 8 one a line; label k is class k - 1 (man_made_terrain = 1 -> 0).
TEST(LabelledCloud, Semantic3DLayoutAndItsErrors) {
  const std::string txt = tmp("s3d.txt"), lab = tmp("s3d.labels");
  const auto pts = scene_points();
  {
    std::ofstream t(txt), l(lab);
    t.precision(12);
    for (const auto& p : pts) {
      t << p.x << " " << p.y << " " << p.z << " -1200 120 130 140\n";
      l << (p.label < 0 ? 0 : p.label == 0 ? 1 : 5) << "\n";  // man-made terrain, buildings
    }
  }
  const json rep = run_text(suite_for(R"({"file": ")" + txt + R"("})"));
  ASSERT_EQ(rep["records"].size(), 2u);
  const json& r = rep["records"][0];
  ASSERT_EQ(r["status"], "ok") << r.dump();
  EXPECT_EQ(r["confusion"]["classes"].size(), 8u);
  EXPECT_EQ(r["confusion"]["classes"][4], "building");
  EXPECT_GT(r["metrics"]["polygons.building"].get<double>(), 0.0);
  EXPECT_GT(r["metrics"]["polygons.man_made_terrain"].get<double>(), 0.0);
  EXPECT_EQ(r["metrics"]["polygons.car"].get<double>(), 0.0);
  EXPECT_TRUE(r["metrics"]["f1.car"].is_null());
  EXPECT_EQ(r["dataset"]["files"].size(), 2u);
  // One line naming the file for each malformed input.
  {
    std::ofstream l(lab, std::ios::app);
    l << "3\n";
  }
  std::string e = load_error(R"({"file": ")" + txt + R"("})");
  EXPECT_NE(e.find(lab), std::string::npos) << e;
  EXPECT_NE(e.find("more labels"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  {
    std::ofstream l(lab, std::ios::app);
    l << "9\n";
  }
  {
    std::ofstream l(lab);
    for (size_t i = 0; i < pts.size(); ++i) l << (i == 7 ? "9" : "1") << "\n";
  }
  e = load_error(R"({"file": ")" + txt + R"("})");
  EXPECT_NE(e.find(lab + ":8"), std::string::npos) << e;
  std::remove(lab.c_str());
  e = load_error(R"({"file": ")" + txt + R"("})");
  EXPECT_NE(e.find(lab), std::string::npos) << e;
  EXPECT_NE(e.find("not found"), std::string::npos) << e;
  std::remove(txt.c_str());
}

TEST(LabelledCloud, PlyErrorsNameTheFileAndValue) {
  const std::string f = tmp("bad.ply");
  auto pts = scene_points();
  write_labelled_ply(f, pts, "class");
  std::string e = load_error(R"({"file": ")" + f + R"(", "classes": "ground,vegetation"})");
  EXPECT_NE(e.find(f), std::string::npos) << e;
  EXPECT_NE(e.find("no point property 'label'"), std::string::npos) << e;
  EXPECT_NE(e.find("class"), std::string::npos) << e;
  // "label_property" names it; a label beyond the classes names the point.
  pts[41].label = 2;
  write_labelled_ply(f, pts, "class");
  e = load_error(R"({"file": ")" + f + R"(", "classes": "ground,vegetation", "label_property": "class"})");
  EXPECT_NE(e.find(f + ": point 42 (class)"), std::string::npos) << e;
  EXPECT_NE(e.find("label 2"), std::string::npos) << e;
  std::remove(f.c_str());
  e = load_error(R"({"file": ")" + f + R"("})");
  EXPECT_NE(e.find("not found"), std::string::npos) << e;
  // Unknown class names are refused when the suite is read.
  try {
    parse_suite(suite_for(R"({"file": "x.ply", "classes": "ground,sky"})"), "s.json", builtin_registry());
    ADD_FAILURE() << "accepted";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("unknown class 'sky'"), std::string::npos) << err.what();
  }
}

// The real data: CGAL's b9_training.ply from libcgal-demo (extracted by the
// build). Missing in a CGAL build is a failure, not a skip.
TEST(LabelledCloud, CgalB9RealLidar) {
  FBTEST_REQUIRE(CGAL);
  const json rep =
      run_text(suite_for(R"({"file": "cgal-data:points_3/b9_training.ply"})", R"(, "peers": ["cgal.random-forest"])"));
  const auto& recs = rep["records"];
  ASSERT_EQ(recs.size(), 3u);
  for (const auto& r : recs) ASSERT_EQ(r["status"], "ok") << r.dump();
  // 22300 points, 2447 labelled (ground 1567, vegetation 314, roof 566:
  // counted in the file); the 10 m checkerboard puts about half in the test tiles.
  const auto& m0 = recs[0]["metrics"];
  EXPECT_EQ(m0["train_polygons"].get<double>() + m0["test_polygons"].get<double>(), 22300.0);
  const double scored =
      m0["polygons.ground"].get<double>() + m0["polygons.vegetation"].get<double>() + m0["polygons.roof"].get<double>();
  EXPECT_GT(scored, 2447.0 * 0.3);
  EXPECT_LT(scored, 2447.0 * 0.7);
  for (const char* c : {"ground", "vegetation", "roof"})
    EXPECT_GT(m0[std::string("polygons.") + c].get<double>(), 0.0) << c;
  EXPECT_EQ(m0["test_polygons"].get<double>() - m0["unlabelled_test_items"].get<double>(), scored);
  EXPECT_EQ(recs[0]["dataset"]["files"][0]["sha256"],
            sha256_file(recs[0]["dataset"]["files"][0]["path"].get<std::string>()));
  for (const auto& r : recs) {
    const auto& m = r["metrics"];
    std::cout << "[b9] " << r["variant"].get<std::string>() << ": OA " << m["overall_accuracy"] << " ["
              << m["overall_accuracy_ci95_low"] << ", " << m["overall_accuracy_ci95_high"] << "] mF1 " << m["mean_f1"]
              << " mIoU " << m["mean_iou"] << "  F1 ground " << m["f1.ground"] << " vegetation " << m["f1.vegetation"]
              << " roof " << m["f1.roof"] << "  support " << m["polygons.ground"] << "/" << m["polygons.vegetation"]
              << "/" << m["polygons.roof"] << "\n";
    EXPECT_LE(m["overall_accuracy_ci95_low"].get<double>(), m["overall_accuracy"].get<double>());
    EXPECT_GE(m["overall_accuracy_ci95_high"].get<double>(), m["overall_accuracy"].get<double>());
  }
  // Measured at seed 1 (10 m tiles; 1167 scored test points: ground 756,
  // vegetation 163, roof 248): OA 0.822 (LSH 2 m + kNN) -> 0.860 (+ MRF;
  // vegetation F1 0.19 -> 0.00: the MRF smooths the sparse bushes into the
  // ground) against 0.995 for CGAL's forest (mF1 0.990; its multi-scale
  // eigen and elevation features see roofs and vegetation directly, the LSH
  // of a flat roof resembles the ground's). Margins about a third of the gaps.
  const auto& knn = recs[0]["metrics"];
  const auto& mrf = recs[1]["metrics"];
  const auto& rf = recs[2]["metrics"];
  EXPECT_GT(knn["overall_accuracy"].get<double>(), 0.75);
  EXPECT_GT(mrf["overall_accuracy"].get<double>(), knn["overall_accuracy"].get<double>() + 0.015);
  EXPECT_GT(rf["overall_accuracy"].get<double>(), 0.97);
  EXPECT_GT(rf["mean_f1"].get<double>(), 0.95);
  EXPECT_GT(rf["mean_f1"].get<double>(), mrf["mean_f1"].get<double>() + 0.2);
  // The same labels on one thread.
  const json rep1 =
      run_text(suite_for(R"({"file": "cgal-data:points_3/b9_training.ply"})", R"(, "peers": ["cgal.random-forest"])"),
               1);
  for (size_t k = 0; k < 3; ++k) EXPECT_EQ(rep1["records"][k]["confusion"], recs[k]["confusion"]) << k;
}

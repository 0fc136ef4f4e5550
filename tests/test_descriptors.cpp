// 2D descriptors and matching: the patch descriptors' definitions, the
// brute-force matcher against a naive reference, and the invariances the seed
// slides (Schmid, "Instance-level recognition") claim, each with a measured
// margin: ZNCC is unchanged by a I + b while SSD degrades; SIFT's orientation
// keeps descriptor matching under rotation while axis-aligned patches fail;
// SIFT on the real Graffiti pair gives a homography within a few pixels of
// H1to3p.xml. Also harris-laplace: the scale that makes Harris comparable.
// Affine-rectified ssd/zncc patches on an exact affine warp (issue 16).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <iostream>
#include <map>
#include <random>

#include "harness/app/builtin.hpp"
#include "datasets/images2d.hpp"
#include "descriptors/descriptor2d.hpp"
#include "descriptors/matching.hpp"
#include "harness/core/errors.hpp"
#include "detectors/detector2d.hpp"
#include "harness/app/runner.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

std::unique_ptr<Descriptor2D> desc(const std::string& name, const json& params = json::object()) {
  const Registry& r = builtin_registry();
  return r.create<Descriptor2D>(r.resolve(json{{"name", name}, {"params", params}}, "descriptor2d", "$"));
}

std::unique_ptr<Detector2D> detector(const std::string& name, const json& params = json::object()) {
  const Registry& r = builtin_registry();
  return r.create<Detector2D>(r.resolve(json{{"name", name}, {"params", params}}, "detector2d", "$"));
}

cv::Mat gray_shapes(int seed, cv::Size s = {480, 360}) {
  return fbtest::to_gray_for_test(synthetic_image(SyntheticKind::Shapes, s, static_cast<std::uint64_t>(seed)));
}

TEST(PatchDescriptors, ZnccIsInvariantToAffineIntensityAndSsdIsNot) {
  const cv::Mat img = gray_shapes(4);
  cv::Mat changed;
  img.convertTo(changed, CV_8U, 0.5, 40);  // no saturation: 0.5 * 255 + 40 < 255
  std::vector<cv::KeyPoint> kps;
  for (int i = 0; i < 40; ++i) kps.emplace_back(cv::Point2f(60.f + 9 * i, 100.f + 4 * i), 12.f);
  const Described za = desc("zncc")->compute(img, kps), zb = desc("zncc")->compute(changed, kps);
  ASSERT_EQ(za.descriptors.rows, zb.descriptors.rows);
  ASSERT_GT(za.descriptors.rows, 30);
  const Described sa = desc("ssd")->compute(img, kps), sb = desc("ssd")->compute(changed, kps);
  ASSERT_EQ(sa.descriptors.rows, za.descriptors.rows);  // no flat patch here
  double worst = 0;
  int textured = 0;
  for (int i = 0; i < za.descriptors.rows; ++i) {
    EXPECT_NEAR(cv::norm(za.descriptors.row(i)), 1.0, 1e-5);
    cv::Scalar mean, sd;
    cv::meanStdDev(sa.descriptors.row(i), mean, sd);
    if (sd[0] < 10) continue;  // low contrast: 8-bit rounding of 0.5 I dominates
    ++textured;
    const double zncc = za.descriptors.row(i).dot(zb.descriptors.row(i));  // unit-norm rows
    worst = std::max(worst, 1.0 - zncc);
  }
  // 8-bit rounding of 0.5 I + 40 is the only difference: on textured patches
  // ZNCC > 0.99 (measured 1 - 0.0015 worst).
  EXPECT_GT(textured, 10);
  EXPECT_LT(worst, 0.01);
  double rms = 0;
  for (int i = 0; i < sa.descriptors.rows; ++i)
    rms += cv::norm(sa.descriptors.row(i), sb.descriptors.row(i), cv::NORM_L2SQR);
  rms = std::sqrt(rms / (sa.descriptors.rows * sa.descriptors.cols));
  EXPECT_GT(rms, 20.0);  // the SSD sees the change (mean shift alone is tens of gray levels)
}

TEST(PatchDescriptors, FlatPatchesAreRejectedAndCounted) {
  cv::Mat img(200, 200, CV_8U, cv::Scalar(90));
  cv::rectangle(img, cv::Rect(120, 0, 80, 200), cv::Scalar(200), cv::FILLED);
  const std::vector<cv::KeyPoint> kps = {cv::KeyPoint(50, 100, 12), cv::KeyPoint(120, 100, 12), cv::KeyPoint(3, 3, 12)};
  const Described z = desc("zncc")->compute(img, kps);
  EXPECT_EQ(z.rejected_flat, 1);    // (50, 100): constant
  EXPECT_EQ(z.rejected_border, 1);  // (3, 3): patch leaves the image
  ASSERT_EQ(z.keypoints.size(), 1u);
  EXPECT_EQ(z.keypoints[0].pt, cv::Point2f(120, 100));
  const Described s = desc("ssd")->compute(img, kps);
  EXPECT_EQ(s.rejected_flat, 0);  // SSD is defined on flat patches
  EXPECT_EQ(s.keypoints.size(), 2u);
}

TEST(PatchDescriptors, OrientedPatchFollowsTheKeypointAngle) {
  // Rotating the image by 90 deg and the keypoint angle by 90 deg gives the same patch.
  const cv::Mat img = gray_shapes(9, {301, 301});
  cv::Mat rot;
  cv::rotate(img, rot, cv::ROTATE_90_COUNTERCLOCKWISE);  // (x, y) -> (y, 300 - x)
  const cv::KeyPoint a(cv::Point2f(120, 160), 20, 30);
  // Under the counter-clockwise rotation (image y down) angles decrease by 90 (mod 360).
  const cv::KeyPoint b(cv::Point2f(160, 300 - 120), 20, 300);
  const Described da = desc("ssd")->compute(img, {a}), db = desc("ssd")->compute(rot, {b});
  ASSERT_EQ(da.descriptors.rows, 1);
  ASSERT_EQ(db.descriptors.rows, 1);
  EXPECT_LT(cv::norm(da.descriptors, db.descriptors, cv::NORM_L2) / std::sqrt(121.0), 1.0);  // < 1 gray level RMS
}

template <class Fill>
cv::Mat random_mat(int rows, int cols, int type, std::mt19937& rng, Fill fill) {
  cv::Mat m(rows, cols, type);
  fill(m, rng);
  return m;
}

// Floats uniform in [0, 1) or bytes uniform in 0..255.
void uniform_fill(cv::Mat& m, std::mt19937& r) {
  std::uniform_real_distribution<float> U(0, 1);
  std::uniform_int_distribution<int> B(0, 255);
  for (int i = 0; i < m.rows; ++i)
    for (int j = 0; j < m.cols; ++j) {
      if (m.type() == CV_32F) m.at<float>(i, j) = U(r);
      else m.at<uchar>(i, j) = static_cast<uchar>(B(r));
    }
}

TEST(Matching, Knn2MatchesNaiveReferenceForL2AndHamming) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> U(0, 1);
  std::uniform_int_distribution<int> B(0, 255);
  for (DistanceType t : {DistanceType::L2, DistanceType::Hamming}) {
    const int type = t == DistanceType::L2 ? CV_32F : CV_8U;
    const int cols = t == DistanceType::L2 ? 64 : 32;
    auto fill = [&](cv::Mat& m, std::mt19937& r) {
      for (int i = 0; i < m.rows; ++i)
        for (int j = 0; j < m.cols; ++j) {
          if (type == CV_32F) m.at<float>(i, j) = U(r);
          else m.at<uchar>(i, j) = static_cast<uchar>(B(r));
        }
    };
    const cv::Mat q = random_mat(300, cols, type, rng, fill), tr = random_mat(700, cols, type, rng, fill);
    const Knn2 k = knn2(q, tr, t);
    for (int i = 0; i < q.rows; ++i) {
      float b1 = 1e30f, b2 = 1e30f;
      int j1 = -1;
      for (int j = 0; j < tr.rows; ++j) {
        const float d = descriptor_distance(q, i, tr, j, t);
        if (d < b1) {
          b2 = b1;
          b1 = d;
          j1 = j;
        } else if (d < b2) {
          b2 = d;
        }
      }
      EXPECT_NEAR(k.d1[i], b1, 1e-3f * std::max(1.f, b1));
      EXPECT_NEAR(k.d2[i], b2, 1e-3f * std::max(1.f, b2));
      if (std::fabs(b1 - b2) > 1e-3f) EXPECT_EQ(k.nn1[i], j1) << "row " << i;
    }
  }
}

// knn2_segments (the place votes' one product over every place) against knn2 per segment:
// segments of 600, 0, 1, 350 and 250 rows of 128-float (SIFT-sized) or 32-byte rows. Expected:
// the same neighbours and distances equal up to float rounding (relative 1e-5): each cell is the
// same dot product, but OpenBLAS picks its kernel by the matrix shape (a 1-row train took another
// path here and differed in the last bit), so a neighbour may differ only on a near-tie.
TEST(Matching, Knn2SegmentsEqualsKnn2PerSegment) {
  std::mt19937 rng(11);
  const std::vector<int> starts = {0, 600, 600, 601, 951, 1201};
  for (DistanceType t : {DistanceType::L2, DistanceType::Hamming}) {
    const int type = t == DistanceType::L2 ? CV_32F : CV_8U;
    const int cols = t == DistanceType::L2 ? 128 : 32;
    const cv::Mat q = random_mat(300, cols, type, rng, uniform_fill),
                  tr = random_mat(starts.back(), cols, type, rng, uniform_fill);
    const SegmentKnn2 k = knn2_segments(q, tr, starts, t);
    const int S = static_cast<int>(starts.size()) - 1;
    ASSERT_EQ(k.segments, S);
    for (int s = 0; s < S; ++s) {
      const Knn2 ref = knn2(q, tr.rowRange(starts[s], starts[s + 1]), t);
      for (int i = 0; i < q.rows; ++i) {
        const size_t c = static_cast<size_t>(i) * S + s;
        auto close = [](float a, float b) {
          return std::isinf(b) ? std::isinf(a) : std::fabs(a - b) <= 1e-5f * std::max(1.f, b);
        };
        EXPECT_TRUE(close(k.d1[c], ref.d1[i]))
            << "segment " << s << " row " << i << ": " << k.d1[c] << " " << ref.d1[i];
        EXPECT_TRUE(close(k.d2[c], ref.d2[i]))
            << "segment " << s << " row " << i << ": " << k.d2[c] << " " << ref.d2[i];
        if (ref.nn1[i] < 0 || !(ref.d2[i] - ref.d1[i] < 1e-4f * std::max(1.f, ref.d1[i]))) {
          EXPECT_EQ(k.nn1[c], ref.nn1[i]) << "segment " << s << " row " << i;
          EXPECT_EQ(k.nn2[c] < 0, ref.nn2[i] < 0) << "segment " << s << " row " << i;
        }
      }
    }
  }
  EXPECT_THROW(knn2_segments(cv::Mat(), cv::Mat(3, 4, CV_32F), {0, 2}, DistanceType::L2), PreconditionError);
}

// ---- the seed's invariance claims, through the matching2d task ----

json run_matching(const std::string& pairs, const std::string& transforms, const std::string& dataset,
                  const std::string& options = "{}") {
  const std::string text = R"({"seed": 3, "repetitions": 1, "tasks": [{"task": "matching2d", "pairs": )" + pairs +
                           R"(, "dataset": )" + dataset + R"(, "transforms": )" + transforms + R"(, "options": )" +
                           options + "}]}";
  Suite s = parse_suite(text, "t.json", builtin_registry());
  RunSettings rs;
  rs.seed = 3;
  rs.repetitions = 1;
  return run_suite(s, rs, false).report;
}

double metric(const json& report, const std::string& detector, const std::string& descriptor,
              const std::string& transform, double level, const std::string& name) {
  double sum = 0;
  int n = 0;
  for (const auto& r : report["records"]) {
    if (r["components"]["detector"]["name"] != detector || r["components"]["descriptor"]["name"] != descriptor)
      continue;
    if (r["transform"]["name"] != transform || r["transform"]["level"] != level) continue;
    EXPECT_EQ(r["status"], "ok") << r["error"];
    if (r["metrics"][name].is_number()) sum += r["metrics"][name].get<double>();
    ++n;
  }
  EXPECT_GT(n, 0) << detector << "+" << descriptor << " " << transform << "@" << level;
  return n ? sum / n : 0;
}

const char* kShapes = R"({"name": "synthetic2d", "params": {"count": 2, "kind": "shapes"}})";

TEST(Invariance, ZnccSurvivesIlluminationChangeWhileSsdDegrades) {
  const json r =
      run_matching(R"([{"detector": "harris", "descriptor": "zncc"}, {"detector": "harris", "descriptor": "ssd"}])",
                   R"([{"name": "illumination", "levels": [0.5, 1.0], "params": {"offset": 40}}])", kShapes);
  // Recall at ratio 0.8, gain 0.5 and offset 40 (no saturation): measured
  // ZNCC 1.00, SSD 0.22; average precision ZNCC 1.00, SSD 0.65.
  const double z = metric(r, "harris", "zncc", "illumination", 0.5, "recall");
  const double s = metric(r, "harris", "ssd", "illumination", 0.5, "recall");
  EXPECT_GT(z, 0.9);
  EXPECT_LT(s, 0.5);
  EXPECT_GT(metric(r, "harris", "zncc", "illumination", 0.5, "average_precision"),
            metric(r, "harris", "ssd", "illumination", 0.5, "average_precision") + 0.2);
}

TEST(Invariance, SiftOrientationKeepsMatchingUnderRotationAxisAlignedPatchesFail) {
  const json r = run_matching(
      R"([{"detector": "sift.opencv", "descriptor": "sift.opencv"}, {"detector": "harris", "descriptor": "ssd"},
          {"detector": "sift.opencv", "descriptor": {"name": "ssd", "params": {"orientation": false}}}])",
      R"([{"name": "rotation", "levels": [5, 45, 90]}])", kShapes);
  for (double a : {5.0, 45.0, 90.0}) {
    // Measured recall of SIFT at 5/45/90 deg: 0.89/0.84/0.90; require 0.6.
    EXPECT_GT(metric(r, "sift.opencv", "sift.opencv", "rotation", a, "recall"), 0.6) << a;
  }
  // Axis-aligned patches: fine at 5 deg (recall measured 0.99), useless at 45 deg (0.008).
  EXPECT_GT(metric(r, "harris", "ssd", "rotation", 5, "recall"), 0.5);
  EXPECT_LT(metric(r, "harris", "ssd", "rotation", 45, "recall"), 0.1);
  EXPECT_LT(metric(r, "sift.opencv", "ssd", "rotation", 45, "recall"), 0.15);
}

TEST(Invariance, SiftOnGraffitiRecoversThePublishedHomography) {
  // SIFT keypoints and descriptors, ratio 0.8, RANSAC: mean corner distance to
  // H1to3p.xml. Measured 2.56 px with the default 2 px RANSAC threshold and
  // 1.03 px with 1 px.
  const std::string pair = R"([{"detector": "sift.opencv", "descriptor": "sift.opencv"}])";
  const json d = run_matching(pair, "[]", R"("graffiti")");
  const json& m = d["records"][0]["metrics"];
  ASSERT_TRUE(m["homography_corner_error_px"].is_number()) << d["records"][0].dump();
  EXPECT_LT(m["homography_corner_error_px"].get<double>(), 4.0);
  const json t = run_matching(pair, "[]", R"("graffiti")", R"({"ransac_threshold": 1.0})");
  EXPECT_LT(t["records"][0]["metrics"]["homography_corner_error_px"].get<double>(), 2.0);
  EXPECT_EQ(t["records"][0]["metrics"]["homography_success_3px"], 1.0);
}

TEST(Matching2D, MetricsAreBoundedAndCurvesMonotone) {
  const json r = run_matching(
      R"([{"detector": "orb.opencv", "descriptor": "orb.opencv"}, {"detector": "sift.opencv", "descriptor": "zncc"}])",
      R"([{"name": "viewpoint", "levels": [30]}, {"name": "blur", "levels": [2]}])", kShapes,
      R"({"strategy": "threshold"})");
  for (const auto& rec : r["records"]) {
    ASSERT_EQ(rec["status"], "ok") << rec["error"];
    for (const char* k : {"matching_score", "average_precision", "precision", "recall"})
      if (rec["metrics"][k].is_number()) {
        EXPECT_GE(rec["metrics"][k].get<double>(), 0.0) << k;
        EXPECT_LE(rec["metrics"][k].get<double>(), 1.0 + 1e-9) << k << " " << rec["case_id"];
      }
    const auto& c = rec["curves"]["recall_vs_1-precision"];
    for (size_t i = 1; i < c["y"].size(); ++i) EXPECT_GE(c["y"][i].get<double>(), c["y"][i - 1].get<double>());
  }
}

TEST(HarrisLaplace, GivesHarrisAScaleSoScaleChangesCompareFairly) {
  // Region repeatability under a 1.6x zoom of a natural image: fixed-size
  // Harris regions cannot overlap (area ratio 2.56 > 1/0.6), scale-adapted
  // ones can. Measured: harris 0.00, harris-laplace 0.70, sift.opencv 0.68.
  const std::string text = R"({"repetitions": 1, "tasks": [{"task": "repeatability2d",
    "detectors": ["harris", "harris-laplace"],
    "dataset": {"name": "opencv-doc", "params": {"images": "leuvenA.jpg", "max_side": 640}},
    "transforms": [{"name": "scale", "levels": [1.6]}]}]})";
  Suite s = parse_suite(text, "t.json", builtin_registry());
  const json r = run_suite(s, RunSettings{}, false).report;
  std::map<std::string, double> rep;
  for (const auto& rec : r["records"]) rep[rec["components"]["detector"]["name"]] = rec["metrics"]["repeatability"];
  EXPECT_LT(rep["harris"], 0.05);
  EXPECT_GT(rep["harris-laplace"], 0.5);
}

TEST(Matching2D, SuiteErrorsNameThePath) {
  auto err = [](const std::string& t) {
    try {
      parse_suite(t, "s.json", builtin_registry());
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(
      err(R"({"tasks": [{"task": "matching2d", "detectors": ["harris"], "descriptors": ["sift"], "dataset": "graffiti"}]})")
          .find("$.tasks[0].descriptors[0]"),
      std::string::npos);
  EXPECT_NE(err(R"({"tasks": [{"task": "matching2d", "detectors": ["harris"], "dataset": "graffiti"}]})")
                .find("go together"),
            std::string::npos);
  EXPECT_NE(err(R"({"tasks": [{"task": "matching2d", "pairs": [{"detector": "harris"}], "dataset": "graffiti"}]})")
                .find("$.tasks[0].pairs[0]"),
            std::string::npos);
  EXPECT_NE(err(R"({"tasks": [{"task": "matching2d", "pairs": [{"detector": "harris", "descriptor": "ssd"}],
                   "dataset": "graffiti", "options": {"strategy": "nn", "ratio": 0.7}}]})")
                .find("$.tasks[0].options.ratio"),
            std::string::npos);
}

}  // namespace

// Affine-rectified patches (descriptors/patch.cpp, issue 16): leuvenA.jpg
// warped by an exact affine map A about the centre (symmetric positive
// definite: stretch 1.8 along 30 degrees, 0.6 across, a strong tilt). A
// circle of image 1 (M = (2 / size)^2 I) maps to the ellipse
// M' = A^-T M A^-1 of image 2 about A-mapped centre; its rectified patch is
// then the same patch (M'^(-1/2) = A M^(-1/2) for symmetric A), while the
// unrectified circle of equal area in image 2 covers another region. Measured
// mean ZNCC over the 95 SIFT points of size >= 4 px (axis-aligned, 320 px):
// rectified 0.980, unrectified 0.606; require a lead of 0.15 and > 0.85.
TEST(PatchDescriptors, AffineRectifiedZnccCorrelatesBetterUnderAnAffineWarp) {
  cv::Mat img1 = read_image(opencv_doc_dir() + "/data/leuvenA.jpg");
  cv::resize(img1, img1, cv::Size(), 320.0 / img1.cols, 320.0 / img1.cols, cv::INTER_AREA);
  cv::cvtColor(img1, img1, cv::COLOR_BGR2GRAY);
  const double t = 30 * CV_PI / 180;
  const cv::Matx22d R(std::cos(t), -std::sin(t), std::sin(t), std::cos(t));
  const cv::Matx22d A = R * cv::Matx22d(1.8, 0, 0, 0.6) * R.t();
  const cv::Point2d c(img1.cols / 2.0, img1.rows / 2.0);
  const cv::Vec2d shift = cv::Vec2d(c.x, c.y) - A * cv::Vec2d(c.x, c.y);
  const cv::Matx23d W(A(0, 0), A(0, 1), shift[0], A(1, 0), A(1, 1), shift[1]);
  cv::Mat img2;
  cv::warpAffine(img1, img2, W, img1.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);

  std::vector<cv::KeyPoint> all = detector("sift.opencv", {{"nfeatures", 400}})->detect(img1);
  Regions2D r1, r2;
  const cv::Matx22d Ai = A.inv();
  for (const auto& k : all) {
    if (k.size < 4) continue;
    cv::KeyPoint a = k;
    a.angle = -1;  // axis-aligned: the comparison is about the shape, not the orientation
    a.class_id = static_cast<int>(r1.keypoints.size());
    const double m = 4.0 / (a.size * a.size);
    const cv::Vec2d p2 = A * cv::Vec2d(a.pt.x, a.pt.y) + shift;
    const cv::Matx22d M2 = Ai.t() * cv::Matx22d(m, 0, 0, m) * Ai;
    cv::KeyPoint b = a;
    b.pt = cv::Point2f(static_cast<float>(p2[0]), static_cast<float>(p2[1]));
    b.size = static_cast<float>(a.size * std::sqrt(cv::determinant(A)));  // the ellipse's equal-area diameter
    r1.keypoints.push_back(a);
    r1.shapes.push_back({static_cast<float>(m), 0.f, static_cast<float>(m)});
    r2.keypoints.push_back(b);
    r2.shapes.push_back({static_cast<float>(M2(0, 0)), static_cast<float>(M2(0, 1)), static_cast<float>(M2(1, 1))});
  }
  ASSERT_GT(r1.keypoints.size(), 80u);  // 95 SIFT points of size >= 4 px
  const auto zncc = desc("zncc");
  // Mean ZNCC = 1 - |a - b|^2 / 2 over the regions both images kept.
  auto mean_zncc = [](const Described& a, const Described& b) {
    std::map<int, int> at;
    for (int i = 0; i < a.descriptors.rows; ++i) at[a.keypoints[i].class_id] = i;
    double sum = 0;
    int n = 0;
    for (int j = 0; j < b.descriptors.rows; ++j) {
      const auto it = at.find(b.keypoints[j].class_id);
      if (it == at.end()) continue;
      sum += 1 - 0.5 * cv::norm(a.descriptors.row(it->second), b.descriptors.row(j), cv::NORM_L2SQR);
      ++n;
    }
    EXPECT_GT(n, 40);
    return sum / n;
  };
  const double rectified = mean_zncc(zncc->compute(img1, r1), zncc->compute(img2, r2));
  const double circles = mean_zncc(zncc->compute(img1, r1.keypoints), zncc->compute(img2, r2.keypoints));
  std::cout << "[ measured ] mean ZNCC rectified " << rectified << ", unrectified " << circles << "\n";
  EXPECT_GT(rectified, circles + 0.15);
  EXPECT_GT(rectified, 0.85);

  // A circle given as its shape samples the same patch as the circle (to rounding),
  // and a descriptor that ignores shapes (sift.opencv) gives exactly what it gives without them.
  const Described with = zncc->compute(img1, r1), without = zncc->compute(img1, r1.keypoints);
  ASSERT_EQ(with.descriptors.rows, without.descriptors.rows);
  EXPECT_LT(cv::norm(with.descriptors, without.descriptors, cv::NORM_INF), 1e-4);
  const auto sift = desc("sift.opencv");
  EXPECT_EQ(cv::norm(sift->compute(img1, r1).descriptors, sift->compute(img1, r1.keypoints).descriptors, cv::NORM_INF),
            0.0);
  // The rectification can be switched off: then the shapes are ignored.
  const Described off = desc("zncc", {{"rectify", false}})->compute(img2, r2);
  const Described off_ref = zncc->compute(img2, r2.keypoints);
  EXPECT_EQ(cv::norm(off.descriptors, off_ref.descriptors, cv::NORM_INF), 0.0);
  // Shapes must be one per keypoint.
  Regions2D bad = r1;
  bad.shapes.pop_back();
  EXPECT_THROW(zncc->compute(img1, bad), PreconditionError);
}

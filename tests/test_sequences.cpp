// The homography-sequences dataset (datasets/sequences2d.cpp) on fixtures the
// tests write in the Oxford/VGG and HPatches layouts, the provenance of the
// input files, the HPatches-sequence protocol of matching2d
// (harness/metrics/hpatches_protocol.hpp) and the tie-aware AP.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include "datasets/images2d.hpp"
#include "datasets/transforms2d.hpp"
#include "harness/app/builtin.hpp"
#include "harness/app/runner.hpp"
#include "harness/app/suite.hpp"
#include "harness/core/sha256.hpp"
#include "harness/metrics/hpatches_protocol.hpp"
#include "harness/metrics/keypoint_consistency.hpp"
#include "harness/metrics/matching.hpp"
#include "test_util.hpp"

using namespace fb;
namespace fs = std::filesystem;

namespace {

std::string tmp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("fb_seq_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

void write_h(const std::string& path, const cv::Matx33d& H) {
  std::ofstream out(path);
  out << std::setprecision(17);
  for (int r = 0; r < 3; ++r) out << H(r, 0) << " " << H(r, 1) << " " << H(r, 2) << "\n";
}

const std::vector<double> kViewLevels = {10, 20, 30, 40, 50};

// A six-image sequence of `base` under featbench's own viewpoint transform at
// kViewLevels (exact homographies), in the Oxford or HPatches layout.
void write_sequence(const std::string& dir, const cv::Mat& base, bool oxford) {
  fs::create_directories(dir);
  const Registry& reg = builtin_registry();
  const auto t = reg.create<Transform2D>(reg.resolve("viewpoint", "transform2d", "$"));
  cv::imwrite(dir + (oxford ? "/img1.png" : "/1.png"), base);
  for (size_t k = 0; k < kViewLevels.size(); ++k) {
    const TransformedImage ti = t->apply(base, kViewLevels[k], 1);
    const std::string n = std::to_string(k + 2);
    cv::imwrite(dir + (oxford ? "/img" + n + ".png" : "/" + n + ".png"), ti.image);
    write_h(dir + (oxford ? "/H1to" + n + "p" : "/H_1_" + n), ti.H);
  }
}

cv::Mat doc_image(const std::string& f) { return read_image(opencv_doc_dir() + "/data/" + f); }

json run_text(const std::string& text, const std::string& source = "t.json") {
  Suite s = parse_suite(text, source, builtin_registry());
  RunSettings rs;
  rs.seed = 3;
  rs.repetitions = 1;
  return run_suite(s, rs, false).report;
}

std::string error_of(const std::string& text) {
  try {
    Suite s = parse_suite(text, "t.json", builtin_registry());
    RunSettings rs;
    rs.repetitions = 1;
    const json r = run_suite(s, rs, false).report;
    for (const auto& rec : r["records"])
      if (rec["status"] != "ok") return rec["error"].get<std::string>();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

std::string seq_dataset(const std::string& root, const std::string& extra = "") {
  return R"({"name": "homography-sequences", "params": {"root": ")" + root + "\"" + extra + "}}";
}

}  // namespace

// The same images and homographies through the Oxford layout on disk and
// through the viewpoint transform in memory give the same repeatability at
// each level: the loader reads images and H files exactly, and pairs 1->k
// carry k as their level (a curve over the sequence index).
TEST(HomographySequences, OxfordLayoutEqualsTheTransformsItWasWrittenFrom) {
  const std::string root = tmp_dir("oxford");
  const cv::Mat base = doc_image("graf1.png");
  write_sequence(root + "/graf", base, true);
  const std::string det = R"("detectors": ["harris"])";
  const json disk =
      run_text(R"({"tasks": [{"task": "repeatability2d", )" + det + R"(, "dataset": )" + seq_dataset(root) + "}]}");
  const json mem = run_text(R"({"tasks": [{"task": "repeatability2d", )" + det +
                            R"(, "dataset": {"name": "opencv-doc", "params": {"images": "graf1.png", "max_side": 0}},
        "transforms": [{"name": "viewpoint", "levels": [10, 20, 30, 40, 50]}]}]})");
  ASSERT_EQ(disk["records"].size(), 5u);
  ASSERT_EQ(mem["records"].size(), 5u);
  for (size_t k = 0; k < 5; ++k) {
    const json& d = disk["records"][k];
    ASSERT_EQ(d["status"], "ok") << d.dump();
    EXPECT_EQ(d["dataset"]["item"], "graf");
    EXPECT_EQ(d["transform"]["level"], static_cast<int>(k + 2));
    EXPECT_EQ(d["transform"]["target"], "img" + std::to_string(k + 2));
    // Text H with 17 digits: the same doubles, hence the same numbers (margin 1e-9 for the last bit).
    EXPECT_NEAR(d["metrics"]["repeatability"].get<double>(),
                mem["records"][k]["metrics"]["repeatability"].get<double>(), 1e-9);
    EXPECT_EQ(d["metrics"]["correspondences"], mem["records"][k]["metrics"]["correspondences"]);
  }
  // Provenance: the root and every file read with its SHA-256.
  const json& in = disk["provenance"]["inputs"];
  ASSERT_EQ(in["roots"].size(), 1u);
  EXPECT_EQ(in["roots"][0]["root"], root);
  EXPECT_EQ(in["files"].size(), 11u);  // 6 images, 5 H files
  for (const auto& f : in["files"]) {
    EXPECT_EQ(f["sha256"], sha256_file(f["path"].get<std::string>()));
    EXPECT_EQ(f["bytes"].get<long long>(), static_cast<long long>(fs::file_size(f["path"].get<std::string>())));
  }
  fs::remove_all(root);
}

// graf1 / graf3 with the published H1to3p as a two-image Oxford sequence
// (img1, img3, H1to3p) score as the graffiti dataset does.
TEST(HomographySequences, GraffitiAsATwoImageOxfordSequence) {
  const std::string root = tmp_dir("graf2");
  fs::create_directories(root + "/graf");
  fs::copy_file(opencv_doc_dir() + "/data/graf1.png", root + "/graf/img1.png");
  fs::copy_file(opencv_doc_dir() + "/data/graf3.png", root + "/graf/img3.png");
  write_h(root + "/graf/H1to3p", read_homography(opencv_doc_dir() + "/data/H1to3p.xml"));
  const std::string det = R"("detectors": ["harris"])";
  const json disk =
      run_text(R"({"tasks": [{"task": "repeatability2d", )" + det + R"(, "dataset": )" + seq_dataset(root) + "}]}");
  const json graf = run_text(R"({"tasks": [{"task": "repeatability2d", )" + det + R"(, "dataset": "graffiti"}]})");
  ASSERT_EQ(disk["records"].size(), 1u);
  EXPECT_EQ(disk["records"][0]["transform"]["level"], 3);
  EXPECT_NEAR(disk["records"][0]["metrics"]["repeatability"].get<double>(),
              graf["records"][0]["metrics"]["repeatability"].get<double>(), 1e-9);
  fs::remove_all(root);
}

// HPatches layout: i_ (illumination, no H files: identity) and v_ sequences;
// the split, the sequence list and the exclusion select among them; matching2d
// writes the protocol metrics and records the protocol.
TEST(HomographySequences, HPatchesLayoutSplitAndProtocolRecord) {
  const std::string root = tmp_dir("hpatches");
  const cv::Mat base = doc_image("box.png");
  write_sequence(root + "/v_box", base, false);
  fs::create_directories(root + "/i_box");
  for (int k = 1; k <= 6; ++k) {
    cv::Mat img;
    base.convertTo(img, -1, 1.0 - 0.1 * (k - 1), 10.0 * (k - 1));  // an illumination change
    cv::imwrite(root + "/i_box/" + std::to_string(k) + ".ppm", img);
  }
  const std::string pair = R"("pairs": [{"detector": "sift.opencv", "descriptor": "sift.opencv"}])";
  const json all = run_text(R"({"tasks": [{"task": "matching2d", )" + pair + R"(, "dataset": )" + seq_dataset(root) +
                            R"(, "options": {"keypoint_budget": 500}}]})");
  ASSERT_EQ(all["records"].size(), 10u);
  for (const auto& r : all["records"]) {
    ASSERT_EQ(r["status"], "ok") << r.dump();
    EXPECT_EQ(r["protocol"]["keypoint_budget"], 500);
    EXPECT_EQ(r["protocol"]["estimator"], "cv::findHomography RANSAC");
    EXPECT_LE(r["metrics"]["protocol_n_a"].get<double>(), 500);
    const std::string item = r["dataset"]["item"];
    if (item == "i_box") {
      EXPECT_NE(r["transform"]["homography"].get<std::string>().find("identity"), std::string::npos);
      // Same geometry, mild illumination change: SIFT's mutual NN are nearly all within 1 px
      // (measured 0.998-1.0, homography AUC@3px 0.997-0.998; margins to 0.8 and 0.5).
      EXPECT_GT(r["metrics"]["mma_1px"].get<double>(), 0.8) << r["transform"]["level"];
      EXPECT_GT(r["metrics"]["homography_auc_3px"].get<double>(), 0.5);
    }
    // MMA grows with the threshold.
    for (int t = 2; t <= 10; ++t)
      EXPECT_GE(r["metrics"]["mma_" + std::to_string(t) + "px"].get<double>(),
                r["metrics"]["mma_" + std::to_string(t - 1) + "px"].get<double>());
  }
  const json v = run_text(R"({"tasks": [{"task": "repeatability2d", "detectors": ["harris"], "dataset": )" +
                          seq_dataset(root, R"(, "split": "v")") + "}]}");
  ASSERT_EQ(v["records"].size(), 5u);
  EXPECT_EQ(v["records"][0]["dataset"]["item"], "v_box");
  const json listed = run_text(R"({"tasks": [{"task": "repeatability2d", "detectors": ["harris"], "dataset": )" +
                               seq_dataset(root, R"(, "sequences": "i_box")") + "}]}");
  ASSERT_EQ(listed["records"].size(), 5u);
  EXPECT_EQ(listed["records"][0]["dataset"]["item"], "i_box");
  EXPECT_NE(error_of(R"({"tasks": [{"task": "repeatability2d", "detectors": ["harris"], "dataset": )" +
                     seq_dataset(root, R"(, "exclude": "i_box,v_box")") + "}]}")
                .find("no sequence selected"),
            std::string::npos);
  fs::remove_all(root);
}

// max_side: image k scaled by S_k (pixel centres aligned), H' = S_k H S_1^-1.
// Hand computation: a 10 px shift at scale 1/2 is a 5 px shift.
TEST(HomographySequences, ResizeAdaptsTheHomography) {
  const std::string root = tmp_dir("resize");
  fs::create_directories(root + "/s");
  const cv::Mat base = doc_image("graf1.png");  // 800 x 640
  cv::imwrite(root + "/s/img1.png", base);
  cv::imwrite(root + "/s/img2.png", base);
  write_h(root + "/s/H1to2p", cv::Matx33d(1, 0, 10, 0, 1, 0, 0, 0, 1));
  const Registry& reg = builtin_registry();
  const auto ds =
      reg.create<ImageDataset>(reg.resolve(json::parse(seq_dataset(root, R"(, "max_side": 400)")), "dataset2d", "$"));
  const auto items = ds->load(1);
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].image.size(), cv::Size(400, 320));
  ASSERT_EQ(items[0].pairs.size(), 1u);
  const cv::Matx33d& H = items[0].pairs[0].H;
  EXPECT_NEAR(H(0, 2), 5.0, 1e-12);
  EXPECT_NEAR(H(1, 2), 0.0, 1e-12);
  EXPECT_NEAR(H(0, 0), 1.0, 1e-12);
  EXPECT_NE(items[0].pairs[0].note.find("max_side"), std::string::npos);
  fs::remove_all(root);
}

// A relative root is relative to the suite file's folder, and the records
// carry the folder actually read.
TEST(HomographySequences, RootRelativeToTheSuiteFile) {
  const std::string dir = tmp_dir("rel");
  fs::create_directories(dir + "/data/s");
  const cv::Mat base = doc_image("box.png");
  cv::imwrite(dir + "/data/s/img1.png", base);
  cv::imwrite(dir + "/data/s/img2.png", base);
  write_h(dir + "/data/s/H1to2p", cv::Matx33d::eye());
  const std::string suite = dir + "/suite.json";
  std::ofstream(suite) << R"({"tasks": [{"task": "repeatability2d", "detectors": ["harris"], "dataset": )" +
                              seq_dataset("data") + "}]}";
  Suite s = load_suite_file(suite, builtin_registry());
  RunSettings rs;
  rs.repetitions = 1;
  const json r = run_suite(s, rs, false).report;
  ASSERT_EQ(r["records"].size(), 1u);
  EXPECT_EQ(r["records"][0]["status"], "ok");
  EXPECT_EQ(r["records"][0]["dataset"]["params"]["root"], fs::canonical(dir).string() + "/data");
  fs::remove_all(dir);
}

// The shipped suites/sequences.json runs on a tree at data/sequences beside
// suites/ (here a one-sequence fixture): its one field.
TEST(HomographySequences, ShippedSuiteRunsOnATreeBesideIt) {
  const std::string dir = tmp_dir("suite");
  fs::create_directories(dir + "/suites");
  fs::copy_file(std::string(FB_SOURCE_DIR) + "/suites/sequences.json", dir + "/suites/sequences.json");
  const cv::Mat base = doc_image("box.png");
  write_sequence(dir + "/data/sequences/v_box", base, false);
  Suite s = load_suite_file(dir + "/suites/sequences.json", builtin_registry());
  RunSettings rs;
  rs.repetitions = 1;
  const json r = run_suite(s, rs, false).report;
  // 1 sequence x 5 pairs x (5 detectors + 3 matching pairs).
  EXPECT_EQ(r["records"].size(), 40u);
  for (const auto& rec : r["records"]) EXPECT_EQ(rec["status"], "ok") << rec.dump();
  fs::remove_all(dir);
}

// One line naming the file for each malformed input.
TEST(HomographySequences, BadInputNamesTheFile) {
  const std::string root = tmp_dir("bad");
  const cv::Mat base = doc_image("box.png");
  auto fresh = [&] {
    fs::remove_all(root + "/s");
    fs::create_directories(root + "/s");
    cv::imwrite(root + "/s/img1.png", base);
    cv::imwrite(root + "/s/img2.png", base);
    write_h(root + "/s/H1to2p", cv::Matx33d::eye());
  };
  const std::string suite =
      R"({"tasks": [{"task": "repeatability2d", "detectors": ["harris"], "dataset": )" + seq_dataset(root) + "}]}";
  auto expect_line = [&](const std::string& file, const std::string& words) {
    const std::string e = error_of(suite);
    EXPECT_NE(e.find(file), std::string::npos) << e;
    EXPECT_NE(e.find(words), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  };
  fresh();
  EXPECT_EQ(error_of(suite), "");
  fs::remove(root + "/s/H1to2p");
  expect_line(root + "/s/H1to2p", "homography file not found");
  fresh();
  write_h(root + "/s/H1to3p", cv::Matx33d::eye());  // an H without its image
  expect_line(root + "/s/H1to3p", "without its image img3");
  fresh();
  std::ofstream(root + "/s/H1to2p") << "1 0 0\n0 1 x\n0 0 1\n";
  expect_line(root + "/s/H1to2p", "'x' (number 6) is not a finite number");
  fresh();
  std::ofstream(root + "/s/H1to2p") << "1 0 0\n0 1 0\n";
  expect_line(root + "/s/H1to2p", "6 numbers, expected 9");
  fresh();
  fs::remove(root + "/s/img1.png");
  expect_line(root + "/s", "no first image");
  fresh();
  std::ofstream(root + "/s/img2.png", std::ios::trunc) << "not an image";
  expect_line(root + "/s/img2.png", "cannot decode image");
  EXPECT_NE(error_of(R"({"tasks": [{"task": "repeatability2d", "detectors": ["harris"], "dataset": )" +
                     seq_dataset(root + "/nowhere") + "}]}")
                .find("dataset root folder not found"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"tasks": [{"task": "repeatability2d", "detectors": ["harris"], "dataset": )" +
                     seq_dataset(root, R"(, "sequences": "t")") + "}]}")
                .find(root + "/t: sequence folder not found"),
            std::string::npos);
  fs::remove_all(root);
}

// ---- the HPatches-sequence protocol, against hand computations ----

TEST(HPatchesProtocol, MatchingAccuracyAtEachThreshold) {
  // Reprojection errors 0.5, 1.5, 2.5 and 20 px under a 10 px shift.
  const cv::Matx33d H(1, 0, 10, 0, 1, 0, 0, 0, 1);
  const std::vector<cv::Point2f> pa = {{0, 0}, {5, 5}, {7, 1}, {3, 3}};
  const std::vector<cv::Point2f> pb = {{10.5f, 0}, {15, 6.5f}, {17, 3.5f}, {13, 23}};
  const auto m = matching_accuracy(pa, pb, H, {1, 2, 3, 10, 20});
  EXPECT_DOUBLE_EQ(m[0], 0.25);
  EXPECT_DOUBLE_EQ(m[1], 0.5);
  EXPECT_DOUBLE_EQ(m[2], 0.75);
  EXPECT_DOUBLE_EQ(m[3], 0.75);
  EXPECT_DOUBLE_EQ(m[4], 1.0);  // <= t
  EXPECT_TRUE(std::isnan(matching_accuracy({}, {}, H, {1})[0]));
}

TEST(HPatchesProtocol, HomographyAucTermIntegratesTheAccuracyCurve) {
  // Errors 1 and 4 px, T = 5: acc(t) = 0 below 1, 1/2 on [1, 4), 1 on [4, 5]:
  // area (3 * 0.5 + 1 * 1) / 5 = 0.5 = mean of (1 - 1/5, 1 - 4/5).
  EXPECT_DOUBLE_EQ((homography_auc_term(1, 5) + homography_auc_term(4, 5)) / 2, 0.5);
  EXPECT_DOUBLE_EQ(homography_auc_term(7, 5), 0.0);
  EXPECT_DOUBLE_EQ(homography_auc_term(std::numeric_limits<double>::quiet_NaN(), 5), 0.0);
}

TEST(HPatchesProtocol, BudgetKeepsTheStrongestAndMutualNNIsSymmetric) {
  std::vector<cv::KeyPoint> k(5);
  const float resp[] = {0.1f, 0.5f, 0.3f, 0.5f, 0.2f};
  for (int i = 0; i < 5; ++i) k[i].response = resp[i];
  EXPECT_EQ(top_k_by_response(k, 3), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(top_k_by_response(k, 0).size(), 5u);
  // a0 -> b0 <- a1 (a1 is b0's nearest), a2 <-> b1: mutual pairs (1, 0), (2, 1).
  const cv::Mat a = (cv::Mat_<float>(3, 1) << 0.0f, 0.9f, 5.0f), b = (cv::Mat_<float>(2, 1) << 1.0f, 5.2f);
  EXPECT_EQ(mutual_nn(a, b, DistanceType::L2), (std::vector<std::pair<int, int>>{{1, 0}, {2, 1}}));
}

TEST(HPatchesProtocol, IdenticalViewsScorePerfectly) {
  Described d;
  cv::RNG rng(5);
  d.descriptors = cv::Mat(40, 8, CV_32F);
  rng.fill(d.descriptors, cv::RNG::UNIFORM, 0, 1);
  for (int i = 0; i < 40; ++i) d.keypoints.emplace_back(cv::Point2f(10.f * (i % 8) + 5, 13.f * (i / 8) + 3), 4.f);
  const auto r = hpatches_protocol(d, d, DistanceType::L2, cv::Matx33d::eye(), cv::Size(100, 80), {});
  EXPECT_EQ(r.matches, 40);
  EXPECT_DOUBLE_EQ(r.mma[0], 1.0);
  EXPECT_LT(r.corner_error_px, 1e-6);
  EXPECT_NEAR(r.auc[0], 1.0, 1e-6);
}

// Tie-aware AP (scikit-learn's average_precision_score): a constant score is
// one threshold step, so AP is the positive rate (HPatches issue #16), not 1
// and not what index order would give.
TEST(MatchingMetrics, TiedScoresGiveThePositiveRate) {
  // 10 candidates with one score, 3 correct (distinct regions), 3 correspondences.
  std::vector<Candidate> ranked;
  for (int k = 0; k < 10; ++k) ranked.push_back({1.0f, k, k, k < 3});
  EXPECT_DOUBLE_EQ(average_precision(count_ranking(ranked, 10, 10), 3), 0.3);
  // The correct ones last in index order: the same AP.
  for (int k = 0; k < 10; ++k) ranked[k].correct = k >= 7;
  EXPECT_DOUBLE_EQ(average_precision(count_ranking(ranked, 10, 10), 3), 0.3);
  // A tie inside a ranking: [c] then a tie of {c, w}: steps 1 * 1/1 + 1 * 2/3, over 2.
  const std::vector<Candidate> mixed = {{0.1f, 0, 0, true}, {0.2f, 1, 1, false}, {0.2f, 2, 2, true}};
  EXPECT_DOUBLE_EQ(average_precision(count_ranking(mixed, 3, 3), 2), (1.0 + 2.0 / 3) / 2);
}

// ---- orientation / scale consistency (repeatability2d), hand computations ----

TEST(KeypointConsistency, AnglesAndSizesCarriedByTheHomography) {
  // H: rotation by 90 deg and scale 2. A0 (angle 0, size 10) -> expected 90 deg, size 20;
  // A1 (45 deg, 12) -> expected 135 deg, size 24.
  const cv::Matx33d H(0, -2, 0, 2, 0, 0, 0, 0, 1);
  const std::vector<cv::KeyPoint> a = {cv::KeyPoint(10, 10, 10, 0), cv::KeyPoint(30, 20, 12, 45)};
  // B0: 95 deg (5 off), size 19 (ratio 0.95): consistent; B1: 165 deg (30 off), size 12 (0.5): not.
  const std::vector<cv::KeyPoint> b = {cv::KeyPoint(-20, 20, 19, 95), cv::KeyPoint(-40, 60, 12, 165)};
  const KeypointConsistency c = keypoint_consistency(a, b, H, {{0, 0}, {1, 1}});
  EXPECT_DOUBLE_EQ(c.orientation, 0.5);
  EXPECT_DOUBLE_EQ(c.scale, 0.5);
  // Angles wrap: 355 deg against an expected 5 deg is 10 deg off.
  const std::vector<cv::KeyPoint> a2 = {cv::KeyPoint(0, 0, 10, 5), cv::KeyPoint(5, 5, 11, 200)};
  const std::vector<cv::KeyPoint> b2 = {cv::KeyPoint(0, 0, 10, 355), cv::KeyPoint(5, 5, 11, 200)};
  EXPECT_DOUBLE_EQ(keypoint_consistency(a2, b2, cv::Matx33d::eye(), {{0, 0}, {1, 1}}).orientation, 1.0);
  // Fixed-scale, unoriented keypoints (Harris: size 7, angle -1): both null, with the reason.
  const std::vector<cv::KeyPoint> h = {cv::KeyPoint(0, 0, 7), cv::KeyPoint(5, 5, 7)};
  const KeypointConsistency n = keypoint_consistency(h, h, cv::Matx33d::eye(), {{0, 0}, {1, 1}});
  EXPECT_TRUE(std::isnan(n.orientation));
  EXPECT_TRUE(std::isnan(n.scale));
  EXPECT_NE(n.orientation_why.find("no orientation"), std::string::npos);
}

// Through the task: SIFT keeps its orientation and scale under a 30 deg rotation
// of graf1 (measured: orientation 0.875, scale 0.994 of 1488 correspondences;
// margin to 0.8), Harris (fixed scale, no orientation) gets nulls.
TEST(KeypointConsistency, SiftUnderRotationAndHarrisWithout) {
  const json r = run_text(R"({"tasks": [{"task": "repeatability2d", "detectors": ["sift.opencv", "harris"],
      "dataset": {"name": "opencv-doc", "params": {"images": "graf1.png", "max_side": 0}},
      "transforms": [{"name": "rotation", "levels": [30]}]}]})");
  ASSERT_EQ(r["records"].size(), 2u);
  for (const auto& rec : r["records"]) {
    ASSERT_EQ(rec["status"], "ok");
    if (rec["components"]["detector"]["name"] == "sift.opencv") {
      EXPECT_GT(rec["metrics"]["orientation_consistency"].get<double>(), 0.8) << rec["metrics"].dump();
      EXPECT_GT(rec["metrics"]["scale_consistency"].get<double>(), 0.8) << rec["metrics"].dump();
    } else {
      EXPECT_TRUE(rec["metrics"]["orientation_consistency"].is_null());
      EXPECT_TRUE(rec["metrics"]["scale_consistency"].is_null());
    }
  }
}

// The patches2d task (HPatches patch benchmark): the metrics on hand-computed
// cases, the jitter calibration, the hpatches-release layout on disk
// (fixtures written here) and the synthetic patches.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>

#include "datasets/hpatches_tasks.hpp"
#include "datasets/images2d.hpp"
#include "datasets/patches2d.hpp"
#include "harness/app/builtin.hpp"
#include "harness/app/runner.hpp"
#include "harness/app/suite.hpp"
#include "harness/metrics/patches.hpp"

using namespace fb;
namespace fs = std::filesystem;

namespace {

std::string tmp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("fb_patches_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

json run_text(const std::string& text, const std::string& source = "t.json") {
  Suite s = parse_suite(text, source, builtin_registry());
  RunSettings rs;
  rs.seed = 5;
  rs.repetitions = 1;
  return run_suite(s, rs, false).report;
}

std::string error_of(const std::string& text) {
  try {
    const json r = run_text(text);
    for (const auto& rec : r["records"])
      if (rec["status"] != "ok") return rec["error"].get<std::string>();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// A sequence of n patches cut from an opencv-doc image around a grid of
// frames; every target stack a copy of ref (a perfect correspondence) when
// `identical`, else cut under a 10 px shift with the calibrated jitter.
PatchSequence fixture_sequence(const std::string& name, const std::string& image, int n, bool identical,
                               int per_row = 4) {
  cv::Mat gray = read_image(opencv_doc_dir() + "/data/" + image);
  if (gray.channels() == 3) cv::cvtColor(gray, gray, cv::COLOR_BGR2GRAY);
  std::vector<PatchFrame> frames;
  for (int i = 0; i < n; ++i) frames.push_back({cv::Point2d(60 + 37 * (i % per_row), 60 + 37 * (i / per_row)), 24, 0});
  std::vector<PatchView> views(kPatchTargets, PatchView{gray, cv::Matx33d(1, 0, 10, 0, 1, 0, 0, 0, 1)});
  PatchSequence s = cut_sequence(name, gray, views, frames, 17);
  if (identical)
    for (auto& per_jitter : s.targets)
      for (cv::Mat& st : per_jitter) st = s.ref.clone();
  return s;
}

std::string disk_suite(const std::string& root, const std::string& descriptor = "sift.opencv",
                       const std::string& extra = "") {
  return R"({"tasks": [{"task": "patches2d", "descriptors": [")" + descriptor + R"("], "options": {"root": ")" + root +
         R"(", "verification_pairs": 400, "retrieval_queries": 20)" + extra + "}}]}";
}

}  // namespace

// Hand computations (the HPatches definitions in harness/metrics/patches.hpp).
TEST(PatchMetrics, HandComputedApAndAuc) {
  // Positives at distance 1 and 3, negatives at 2 and 4: of the 4 (pos, neg)
  // pairs, 3 rank the positive first -> AUC 3/4.
  EXPECT_NEAR(verification_balanced_auc({1, 3}, {2, 4}), 0.75, 1e-12);
  // A tie counts one half.
  EXPECT_NEAR(verification_balanced_auc({1}, {1}), 0.5, 1e-12);
  // Matching: NN distances 0.1..0.4, correct 1st and 3rd: precisions 1/1 and
  // 2/3 at the correct ones, recall over all 4 patches -> (1 + 2/3) / 4.
  EXPECT_NEAR(patch_matching_ap({0.1, 0.2, 0.3, 0.4}, {1, 0, 1, 0}), (1 + 2.0 / 3) / 4, 1e-12);
  EXPECT_EQ(patch_matching_ap({0.1, 0.2}, {0, 0}), 0.0);
  // Retrieval at pool 7: positives 1..5, the first two distractors 1.5 and 6
  // -> ranks 1 p, 2 d, 3..6 p, 7 d: (1 + 2/3 + 3/4 + 4/5 + 5/6) / 5.
  EXPECT_NEAR(retrieval_ap({1, 2, 3, 4, 5}, {1.5, 6, 0.1}, 7), (1 + 2.0 / 3 + 0.75 + 0.8 + 5.0 / 6) / 5, 1e-12);
  // Imbalanced verification: 10 positives -> the first 2 with the 4 negatives;
  // positives 0.5, 0.5 (kept), negatives 1..4: both first -> AP 1.
  EXPECT_NEAR(verification_imbalanced_ap({0.5, 0.5, 9, 9, 9, 9, 9, 9, 9, 9}, {1, 2, 3, 4}), 1.0, 1e-12);
}

// A constant descriptor (every distance equal) scores the positive rate, not 1 (HPatches #16).
TEST(PatchMetrics, ConstantDistancesScoreThePositiveRate) {
  const std::vector<double> pos(50, 2.0), neg(50, 2.0);
  EXPECT_NEAR(verification_balanced_auc(pos, neg), 0.5, 1e-12);
  // 10 positives (20% of 50) among 60 entries.
  EXPECT_NEAR(verification_imbalanced_ap(pos, neg), 10.0 / 60, 1e-12);
  // Retrieval: 5 positives in a pool of 100.
  EXPECT_NEAR(retrieval_ap(std::vector<double>(5, 1.0), std::vector<double>(200, 1.0), 100), 0.05, 1e-12);
  // Matching: all NN distances tied, 1 of 4 correct: precision 1/4 over recall 1/4.
  EXPECT_NEAR(patch_matching_ap({3, 3, 3, 3}, {1, 0, 0, 0}), 1.0 / 16, 1e-12);
}

// The jitter magnitudes reproduce the median overlaps they are calibrated to
// (hpatches-dataset README: easy ~0.85, hard ~0.72), on a fresh generator.
TEST(PatchJitter, MedianOverlapMatchesTheReadme) {
  for (PatchJitter j : kPatchJitters) {
    const double m = jitter_magnitude_for_overlap(jitter_target_overlap(j));
    std::uint64_t state = 99;
    std::vector<double> o(4001);
    for (double& v : o) v = jitter_overlap(draw_jitter(m, state));
    std::nth_element(o.begin(), o.begin() + 2000, o.end());
    // Sampling error of a median of 4001 draws: well under 0.02.
    EXPECT_NEAR(o[2000], jitter_target_overlap(j), 0.02) << jitter_name(j);
  }
  EXPECT_NEAR(jitter_overlap(cv::Matx23d(1, 0, 0, 0, 1, 0)), 1.0, 1e-6);
  // Shifted by half a side: intersection 1 x 2 of union 7 -> 2/6 = 1/3.
  EXPECT_NEAR(jitter_overlap(cv::Matx23d(1, 0, 1, 0, 1, 0)), 1.0 / 3, 1e-5);
}

// Perfect correspondences (target stacks = ref) give a perfect score with SIFT:
// matching mAP 1, verification AUC 1 (positives at distance 0).
TEST(Patches2D, PerfectCorrespondencesScoreOne) {
  const std::string root = tmp_dir("perfect");
  // 3 x 80 patches: every query has >= 95 distractors of other sequences (pool 100).
  write_hpatches_sequence(root, fixture_sequence("i_graf", "graf1.png", 80, true, 16));
  write_hpatches_sequence(root, fixture_sequence("v_graf", "graf3.png", 80, true, 16));
  write_hpatches_sequence(root, fixture_sequence("v_left", "left01.jpg", 80, true, 16));
  const json r = run_text(disk_suite(root, "sift.opencv", R"(, "splits": "full")"));
  ASSERT_EQ(r["records"].size(), 3u);  // one split x easy/hard/tough
  for (const auto& rec : r["records"]) {
    ASSERT_EQ(rec["status"], "ok") << rec.dump();
    const json& m = rec["metrics"];
    EXPECT_EQ(m["sequences"], 3);
    EXPECT_EQ(m["patches"], 240);
    EXPECT_NEAR(m["matching_map"].get<double>(), 1.0, 1e-9);
    EXPECT_NEAR(m["verification_auc_intra"].get<double>(), 1.0, 1e-9);
    EXPECT_NEAR(m["verification_auc_inter"].get<double>(), 1.0, 1e-9);
    EXPECT_NEAR(m["verification_ap_inter"].get<double>(), 1.0, 1e-9);
    EXPECT_NEAR(m["retrieval_map_100"].get<double>(), 1.0, 1e-9);
    EXPECT_TRUE(m["retrieval_map_500"].is_null());  // 240 patches: no pool of 500
  }
  fs::remove_all(root);
}

// The layout read back: split by i_/v_ and jitter, jittered patches score
// lower on hard than on easy, records name the sequences.
TEST(Patches2D, ReleaseLayoutSplitsAndJitterOrder) {
  const std::string root = tmp_dir("layout");
  write_hpatches_sequence(root, fixture_sequence("i_box", "box.png", 16, false));
  write_hpatches_sequence(root, fixture_sequence("v_graf", "graf1.png", 16, false));
  write_hpatches_sequence(root, fixture_sequence("v_left", "left01.jpg", 16, false));
  const json r = run_text(disk_suite(root));
  ASSERT_EQ(r["records"].size(), 6u);  // splits i, v x 3 jitters
  std::map<std::string, json> by;
  for (const auto& rec : r["records"]) {
    ASSERT_EQ(rec["status"], "ok") << rec.dump();
    by[rec["patches"]["split"].get<std::string>() + "@" + rec["patches"]["jitter"].get<std::string>()] = rec;
  }
  EXPECT_EQ(by["i@easy"]["metrics"]["sequences"], 1);
  EXPECT_EQ(by["v@easy"]["metrics"]["sequences"], 2);
  EXPECT_EQ(by["v@hard"]["patches"]["sequences"], json::array({"v_graf", "v_left"}));
  // One i_ sequence: no inter-sequence negative, said so.
  EXPECT_TRUE(by["i@easy"]["metrics"]["verification_auc_inter"].is_null());
  for (const char* sp : {"i", "v"}) {
    const double e = by[std::string(sp) + "@easy"]["metrics"]["matching_map"].get<double>();
    const double t = by[std::string(sp) + "@tough"]["metrics"]["matching_map"].get<double>();
    EXPECT_GT(e, 0.3) << sp;
    EXPECT_GE(e + 1e-9, t) << sp;  // more jitter never helps SIFT here
  }
  fs::remove_all(root);
}

// One line naming the missing or malformed file.
TEST(Patches2D, BadInputNamesTheFile) {
  const std::string root = tmp_dir("bad");
  auto expect_line = [&](const std::string& what, const std::string& words) {
    const std::string e = error_of(disk_suite(root));
    EXPECT_NE(e.find(what), std::string::npos) << e;
    EXPECT_NE(e.find(words), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  };
  expect_line(root, "no i_* / v_* sequence folder");
  write_hpatches_sequence(root, fixture_sequence("v_box", "box.png", 4, true));
  EXPECT_EQ(error_of(disk_suite(root)), "");
  fs::remove(root + "/v_box/h3.png");
  expect_line(root + "/v_box/h3.png", "missing patch file");
  cv::imwrite(root + "/v_box/h3.png", cv::Mat(3 * 65, 64, CV_8UC1, cv::Scalar(9)));
  expect_line(root + "/v_box/h3.png", "width 64, expected 65");
  cv::imwrite(root + "/v_box/h3.png", cv::Mat(100, 65, CV_8UC1, cv::Scalar(9)));
  expect_line(root + "/v_box/h3.png", "height 100 is not a multiple of 65");
  cv::imwrite(root + "/v_box/h3.png", cv::Mat(3 * 65, 65, CV_8UC1, cv::Scalar(9)));
  expect_line(root + "/v_box/h3.png", "3 patches, ref.png has 4");
  std::ofstream(root + "/v_box/h3.png", std::ios::trunc) << "not an image";
  expect_line(root + "/v_box/h3.png", "not a readable image");
  EXPECT_NE(error_of(R"({"tasks": [{"task": "patches2d", "descriptors": ["sift.opencv"]}]})").find("root"),
            std::string::npos);
  fs::remove_all(root);
}

// Synthetic patches from featbench's images and transforms: photometric
// transforms give i_ sequences, geometric ones v_; deterministic for a seed.
TEST(Patches2D, SyntheticSequencesFromTransforms) {
  const std::string suite =
      R"({"tasks": [{"task": "patches2d", "descriptors": ["sift.opencv", "orb.opencv"], "detectors": ["sift.opencv"],
    "dataset": {"name": "graffiti"}, "transforms": [
      {"name": "illumination", "levels": [0.6, 0.8, 1.2, 1.4, 1.6]},
      {"name": "viewpoint", "levels": [10, 20, 30, 40, 50]}],
    "options": {"max_patches": 60, "verification_pairs": 500, "retrieval_queries": 40}}]})";
  const json a = run_text(suite), b = run_text(suite);
  ASSERT_EQ(a["records"].size(), 12u);  // 2 descriptors x 2 splits x 3 jitters
  for (size_t k = 0; k < a["records"].size(); ++k) {
    const json& rec = a["records"][k];
    ASSERT_EQ(rec["status"], "ok") << rec.dump();
    EXPECT_EQ(rec["metrics"], b["records"][k]["metrics"]);
    EXPECT_EQ(rec["patches"]["source"], "synthetic");
    EXPECT_EQ(rec["metrics"]["sequences"], 1);
    // Above chance (AUC 0.5) for both descriptors at every jitter (measured: ORB 0.64 at tough,
    // the lowest), and SIFT described every patch.
    EXPECT_GT(rec["metrics"]["verification_auc_intra"].get<double>(), 0.6) << rec["case_id"];
    if (rec["components"]["descriptor"]["name"] == "sift.opencv") {
      EXPECT_EQ(rec["metrics"]["described_share"].get<double>(), 1.0);
    }
  }
}

// The shipped suites/hpatches-patches.json runs on a tree at
// data/hpatches-release beside suites/ (its one field, relative to the suite).
TEST(Patches2D, ShippedSuiteRunsOnATreeBesideIt) {
  const std::string dir = tmp_dir("suite");
  fs::create_directories(dir + "/suites");
  fs::copy_file(std::string(FB_SOURCE_DIR) + "/suites/hpatches-patches.json", dir + "/suites/hpatches-patches.json");
  fs::create_directories(dir + "/data/hpatches-release");
  write_hpatches_sequence(dir + "/data/hpatches-release", fixture_sequence("i_box", "box.png", 8, false));
  write_hpatches_sequence(dir + "/data/hpatches-release", fixture_sequence("v_graf", "graf1.png", 8, false));
  Suite s = load_suite_file(dir + "/suites/hpatches-patches.json", builtin_registry());
  RunSettings rs;
  rs.repetitions = 1;
  const json r = run_suite(s, rs, false).report;
  // 4 descriptors x splits i, v x 3 jitters.
  ASSERT_EQ(r["records"].size(), 24u);
  for (const auto& rec : r["records"]) {
    EXPECT_EQ(rec["status"], "ok") << rec.dump();
    EXPECT_EQ(rec["patches"]["root"], fs::canonical(dir).string() + "/suites/../data/hpatches-release");
  }
  fs::remove_all(dir);
}

// --- hpatches-benchmark's task files and splits (datasets/hpatches_tasks.hpp) ---
namespace {

// A sequence of constant patches: ref patch i has gray value ref[i], target
// image k (every jitter) ref[i] + step[i] * k. The ssd descriptor (11 x 11
// samples) of a constant patch is that value everywhere, so the distance of
// two patches is 11 |u - v|: every expectation below is a hand computation
// from the gray values. (Up to float rounding of the smoothing: equal
// distances of different values are not exact ties, so no positive is at
// the distance of a negative below.)
PatchSequence constant_sequence(const std::string& name, const std::vector<int>& ref, const std::vector<int>& step) {
  PatchSequence s;
  s.name = name;
  auto stack = [&](int add) {
    cv::Mat m(static_cast<int>(ref.size()) * kPatchSide, kPatchSide, CV_8UC1);
    for (size_t i = 0; i < ref.size(); ++i) PatchSequence::patch(m, static_cast<int>(i)).setTo(ref[i] + add * step[i]);
    return m;
  };
  s.ref = stack(0);
  for (auto& per_jitter : s.targets)
    for (int k = 1; k <= kPatchTargets; ++k) per_jitter.push_back(stack(k));
  return s;
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// i_a: refs 10, 40, 70, 77, + 1, 2, 3, 1 per target image; v_b: refs 100,
// 140, 180, 35, + 2 per target image. Distances below in gray levels (x 11).
struct TaskFixture {
  std::string dir, root, tasks;
  // Under tmp_dir(name): release/ and tasks/, or the layout `sub_root`, `sub_tasks` given.
  explicit TaskFixture(const std::string& name, const std::string& split = "t", const std::string& sub_root = "release",
                       const std::string& sub_tasks = "tasks")
      : dir(tmp_dir(name)), root(dir + "/" + sub_root), tasks(dir + "/" + sub_tasks) {
    fs::create_directories(root);
    fs::create_directories(tasks + "/splits");
    write_hpatches_sequence(root, constant_sequence("i_a", {10, 40, 70, 77}, {1, 2, 3, 1}));
    write_hpatches_sequence(root, constant_sequence("v_b", {100, 140, 180, 35}, {2, 2, 2, 2}));
    write_text(tasks + "/splits/splits.json",
               "{\"" + split + "\": {\"name\": \"" + split + "\", \"test\": [\"i_a\", \"v_b\"], \"train\": []}}");
    // Positives 2, 3, 4, 8, 5.
    write_text(tasks + "/verif_pos_split-" + split + ".csv",
               "s1,t1,idx1,s2,t2,idx2\nv_b,1,3,v_b,2,3\ni_a,0,0,i_a,3,0\ni_a,1,1,i_a,3,1\nv_b,0,2,v_b,4,2\n"
               "i_a,0,3,i_a,5,3\n");
    // Intra negatives 30, 31, 42, 1, 145.
    write_text(tasks + "/verif_neg_intra_split-" + split + ".csv",
               "s1,t1,idx1,s2,t2,idx2\ni_a,0,0,i_a,0,1\ni_a,1,1,i_a,1,2\nv_b,0,0,v_b,1,1\ni_a,0,3,i_a,2,2\n"
               "v_b,0,2,v_b,0,3\n");
    // Inter negatives 90, 18, 23, 24 and 7 (the last within one sequence:
    // tasks.py's gen_verif may draw the same sequence).
    write_text(tasks + "/verif_neg_inter_split-" + split + ".csv",
               "s1,t1,idx1,s2,t2,idx2\ni_a,0,0,v_b,0,0\nv_b,0,0,i_a,5,3\ni_a,0,3,v_b,0,0\nv_b,1,0,i_a,1,3\n"
               "i_a,0,2,i_a,0,3\n");
    write_text(tasks + "/retr_queries_split-" + split + ".csv", "s,idx\ni_a,1\nv_b,0\n");
    // 95 distractors (a pool of 100 with the 5 positives).
    std::string d = "s,idx\nv_b,3\ni_a,0\nv_b,0\n";
    for (int k = 0; k < 92; ++k) d += "v_b,1\n";
    write_text(tasks + "/retr_distractors_split-" + split + ".csv", d);
  }
  ~TaskFixture() { fs::remove_all(dir); }
  std::string suite(const std::string& extra = "") const {
    return R"({"tasks": [{"task": "patches2d", "descriptors": ["ssd"], "options": {"root": ")" + root +
           R"(", "split": "t", "tasks_dir": ")" + tasks + "\"" + extra + "}}]}";
  }
};

}  // namespace

// The embedded split lists: hpatches-benchmark e0c993c tasks/splits/splits.json
// has 40 test sequences in a, b and c, 57 in illum (every i_), 59 in view
// (every v_), 116 in full.
TEST(HPatchesTasks, BuiltinSplitsAreTheBenchmarks) {
  std::map<std::string, size_t> want = {{"a", 40}, {"b", 40}, {"c", 40}, {"illum", 57}, {"view", 59}, {"full", 116}};
  for (const std::string& n : hpatches_split_names()) {
    const HPatchesSplit s = builtin_hpatches_split(n);
    EXPECT_EQ(s.test.size(), want[n]) << n;
    EXPECT_EQ(std::set<std::string>(s.test.begin(), s.test.end()).size(), s.test.size()) << n;
  }
  for (const std::string& q : builtin_hpatches_split("illum").test) EXPECT_EQ(q.substr(0, 2), "i_");
  for (const std::string& q : builtin_hpatches_split("view").test) EXPECT_EQ(q.substr(0, 2), "v_");
  EXPECT_EQ(builtin_hpatches_split("a").test.front(), "i_ajuntament");  // the file's first test name
  EXPECT_THROW(builtin_hpatches_split("d"), InputError);
}

// The listed pairs and queries scored against the hand computation above.
TEST(HPatchesTasks, TaskFilesGiveTheHandComputedScores) {
  const TaskFixture f("csv");
  const json r = run_text(f.suite());
  ASSERT_EQ(r["records"].size(), 3u);  // split t x easy/hard/tough (the same values for each jitter)
  for (const auto& rec : r["records"]) {
    ASSERT_EQ(rec["status"], "ok") << rec.dump();
    EXPECT_EQ(rec["patches"]["split"], "t");
    EXPECT_EQ(rec["patches"]["split_source"], f.tasks + "/splits/splits.json");
    EXPECT_EQ(rec["patches"]["pairs"], "hpatches-benchmark task files");
    EXPECT_EQ(rec["transform"]["params"]["pairs"], "hpatches-benchmark task files");
    EXPECT_NE(rec["case_id"].get<std::string>().find("t@"), std::string::npos);
    const json& m = rec["metrics"];
    EXPECT_EQ(m["verification_pairs"], 5);
    // Balanced intra: 4 negatives above all 5 positives (20 of 25 pairs),
    // the negative at 1 below all: AUC 20 / 25.
    EXPECT_NEAR(m["verification_auc_intra"].get<double>(), 0.8, 1e-6);
    // Imbalanced: the negatives and the first int(0.2 * 5) = 1 positive (2);
    // intra the negative at 1 ranks above it: AP 1/2.
    EXPECT_NEAR(m["verification_ap_intra"].get<double>(), 0.5, 1e-6);
    // Inter: the negative at 7 is above 4 positives and below one: 24 / 25;
    // the positive at 2 ranks first: AP 1.
    EXPECT_NEAR(m["verification_auc_inter"].get<double>(), 0.96, 1e-6);
    EXPECT_NEAR(m["verification_ap_inter"].get<double>(), 1.0, 1e-6);
    // Matching, nearest target of each i_a ref per image k: k = 1 all correct
    // (AP 1); k = 2, 3: ref 77's nearest is patch 2 (70 + 3k) at 1, 2, ranked
    // before the 3 correct: AP (1/2 + 2/3 + 3/4) / 3 * 3/4 = 23/48; k = 4, 5:
    // ref 70's nearest is patch 3 (77 + k) at 11, 12, ranked after the 3
    // correct: AP 3/4. v_b: all correct, AP 1.
    const double i_a = (1 + 2 * 23.0 / 48 + 2 * 0.75) / 5;
    EXPECT_NEAR(m["matching_map"].get<double>(), (i_a + 1.0) / 2, 1e-6);
    EXPECT_NEAR(m["matching_success"].get<double>(), ((1 + 4 * 0.75) / 5 + 1.0) / 2, 1e-9);
    // Retrieval: query i_a#1 (40): positives at 2, 4, 6, 8, 10, distractor
    // v_b#3 (35) at 5 between the 2nd and 3rd (i_a#0 masked: the query's
    // sequence): AP (1 + 1 + 3/4 + 4/5 + 5/6) / 5; query v_b#0: its only
    // distractor of another sequence (i_a#0) at 90: AP 1.
    EXPECT_EQ(m["retrieval_queries"], 2);
    EXPECT_EQ(m["retrieval_distractors"], 95);
    EXPECT_NEAR(m["retrieval_map_100"].get<double>(), ((2 + 0.75 + 0.8 + 5.0 / 6) / 5 + 1) / 2, 1e-6);
    EXPECT_TRUE(m["retrieval_map_500"].is_null());  // a pool of 95 distractors
  }
}

// A split from a splits.json the user gives, and the embedded ones by name.
TEST(HPatchesTasks, SplitsSelectTheTestSequences) {
  const TaskFixture f("splits");
  write_text(f.dir + "/mine.json", R"({"x": {"name": "x", "test": ["v_b"], "train": ["i_a"]}})");
  const json r = run_text(R"({"tasks": [{"task": "patches2d", "descriptors": ["ssd"], "options": {"root": ")" + f.root +
                          R"(", "split": "x", "splits_file": ")" + f.dir + R"(/mine.json"}}]})");
  ASSERT_EQ(r["records"].size(), 3u);
  for (const auto& rec : r["records"]) {
    ASSERT_EQ(rec["status"], "ok") << rec.dump();
    EXPECT_EQ(rec["patches"]["sequences"], json::array({"v_b"}));
    EXPECT_EQ(rec["patches"]["split_source"], f.dir + "/mine.json");
    EXPECT_EQ(rec["patches"]["pairs"], "drawn");
    EXPECT_EQ(rec["transform"]["params"]["split"], "x");
  }
  // The embedded split "view" needs every v_ sequence of the release.
  const std::string e = error_of(R"({"tasks": [{"task": "patches2d", "descriptors": ["ssd"], "options": {"root": ")" +
                                 f.root + R"(", "split": "view"}}]})");
  EXPECT_NE(e.find("builtin:hpatches-benchmark@e0c993c: split \"view\" names sequence v_"), std::string::npos) << e;
}

// One line naming file:line (or the option) for each malformed input.
TEST(HPatchesTasks, BadTaskFilesNameFileAndLine) {
  const TaskFixture f("badcsv");
  const std::string pos = f.tasks + "/verif_pos_split-t.csv", q = f.tasks + "/retr_queries_split-t.csv";
  auto expect_line = [&](const std::string& file, const std::string& text, const std::string& words) {
    std::string old;
    {
      std::ifstream in(file);
      old.assign(std::istreambuf_iterator<char>(in), {});
    }
    write_text(file, text);
    const std::string e = error_of(f.suite());
    EXPECT_NE(e.find(words), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    write_text(file, old);
  };
  expect_line(pos, "s1,idx1,t1,s2,t2,idx2\n", pos + ":1: header \"s1,idx1,t1,s2,t2,idx2\"");
  expect_line(pos, "s1,t1,idx1,s2,t2,idx2\ni_a,0,0,i_a,1,0\ni_a,0,0,i_a,1\n", pos + ":3: 5 fields, expected 6");
  expect_line(pos, "s1,t1,idx1,s2,t2,idx2\ni_zz,0,0,i_a,1,0\n", pos + ":2: sequence \"i_zz\" is not in the release");
  expect_line(pos, "s1,t1,idx1,s2,t2,idx2\ni_a,0,0,i_a,7,0\n", pos + ":2: image id 7 is not in 0..5");
  expect_line(pos, "s1,t1,idx1,s2,t2,idx2\ni_a,0,x,i_a,1,0\n", pos + ":2: patch index \"x\" is not a non-negative");
  expect_line(q, "s,idx\ni_a,1\n\nv_b,4\n", q + ":4: patch index 4 is not in v_b (4 patches)");
  fs::remove(q);
  EXPECT_NE(error_of(f.suite()).find(q + ": missing hpatches-benchmark task file"), std::string::npos);
  // Options: tasks_dir without a split, an unknown embedded split.
  const std::string head = R"({"tasks": [{"task": "patches2d", "descriptors": ["ssd"], "options": {"root": ")" + f.root;
  EXPECT_NE(error_of(head + R"(", "tasks_dir": ")" + f.tasks + "\"}}]}").find("options.tasks_dir"), std::string::npos);
  EXPECT_NE(error_of(head + R"(", "split": "d"}}]})").find("options.split: split \"d\" is not one of"),
            std::string::npos);
  write_text(f.dir + "/bad.json", "{\"t\": ");
  EXPECT_NE(error_of(head + R"(", "split": "t", "splits_file": ")" + f.dir + "/bad.json\"}}]}")
                .find(f.dir + "/bad.json: not JSON"),
            std::string::npos);
}

// The shipped suites/hpatches-benchmark.json runs on a release and the
// benchmark's tasks folder at data/ beside suites/ (both paths relative to
// the suite), with split a: the pairs of the fixture above.
TEST(HPatchesTasks, ShippedSuiteReadsTheBenchmarkBesideIt) {
  const TaskFixture f("bsuite", "a", "data/hpatches-release", "data/hpatches-benchmark/tasks");
  fs::create_directories(f.dir + "/suites");
  fs::copy_file(std::string(FB_SOURCE_DIR) + "/suites/hpatches-benchmark.json",
                f.dir + "/suites/hpatches-benchmark.json");
  Suite s = load_suite_file(f.dir + "/suites/hpatches-benchmark.json", builtin_registry());
  RunSettings rs;
  rs.repetitions = 1;
  const json r = run_suite(s, rs, false).report;
  ASSERT_EQ(r["records"].size(), 4u * 3u);  // 4 descriptors x split a x 3 jitters
  for (const auto& rec : r["records"]) {
    ASSERT_EQ(rec["status"], "ok") << rec.dump();
    EXPECT_EQ(rec["patches"]["split"], "a");
    EXPECT_EQ(rec["patches"]["pairs"], "hpatches-benchmark task files");
    EXPECT_EQ(rec["patches"]["split_source"],
              fs::canonical(f.dir).string() + "/suites/../data/hpatches-benchmark/tasks/splits/splits.json");
    EXPECT_EQ(rec["metrics"]["verification_pairs"], 5);
  }
}

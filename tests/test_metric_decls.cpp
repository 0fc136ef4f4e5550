// The declared metrics (harness/metrics/metric_decl.hpp): the tables are well
// formed, and every metric a task writes is declared by that task, so that
// compare takes each direction from the report (suite.tasks[].metrics) and its
// guessing from names (reports/compare.cpp: default_direction) never runs on a
// report featbench wrote.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "harness/app/builtin.hpp"
#include "harness/app/runner.hpp"
#include "harness/app/suite.hpp"
#include "harness/metrics/matching.hpp"
#include "harness/metrics/metric_decl.hpp"
#include "harness/metrics/patches.hpp"
#include "harness/metrics/places.hpp"
#include "test_parts.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

std::vector<const metrics::MetricTable*> families() {
  return {&metrics::repeatability2d_metrics(), &metrics::matching2d_metrics(), &metrics::matching3d_metrics(),
          &metrics::normals3d_metrics(),       &metrics::edges_metrics(),      &metrics::repeatability3d_metrics(),
          &metrics::classification_metrics(),  &metrics::places_metrics(),     &metrics::recognition3d_metrics(),
          &metrics::patches2d_metrics(),       &metrics::retrieval2d_metrics()};
}

const json& declared(const std::string& task) {
  const ComponentInfo* info = builtin_registry().find(task, "task");
  EXPECT_NE(info, nullptr) << task;
  return info->extra.at("metrics");
}

}  // namespace

TEST(MetricDecls, TablesAreWellFormed) {
  size_t n = 0;
  for (const auto* t : families()) {
    std::set<std::string> names;
    for (const auto& d : *t) {
      const bool pattern = d.name.find("{}") != std::string::npos;
      EXPECT_EQ(pattern, !d.fill.empty()) << d.name;
      EXPECT_EQ(d.name.find("{}"), d.name.rfind("{}")) << d.name << ": one placeholder at most";
      EXPECT_FALSE(d.definition.empty()) << d.name;
      EXPECT_FALSE(d.source.empty()) << d.name;
      EXPECT_STRNE(metrics::unit_name(d.unit), "?") << d.name;
      for (const auto& e : metrics::expand(d)) {
        EXPECT_TRUE(names.insert(e).second) << e << " twice in one table";
        EXPECT_EQ(e.find("{}"), std::string::npos) << e;
        ++n;
      }
    }
  }
  // 13 + 18 + 9 + 2 + 31 + 9 + 38 + 18 + 6 names (the survey of issue 12);
  // issue 13: matching3d + 4 (FPR95, registration), classification 7 per-class
  // patterns over the 19-name class vocabulary + 18 exact = 151, places + 5;
  // patches2d 19 (12 exact + 2 x 2 verification + 7 retrieval pools); retrieval2d 14 (issue 16);
  // places + 12 for unexplored places (mapped_places, new_place_* and forward_accuracy_with_new);
  // matching3d + 7 scene_* of the per-scene aggregate record (fragments-3dmatch).
  EXPECT_EQ(n, 13u + 18 + 13 + 2 + 31 + 9 + 151 + 35 + 6 + 19 + 14 + 7);
}

TEST(MetricDecls, EveryTaskDeclaresItsSummaryColumns) {
  for (const auto* info : builtin_registry().list("task")) {
    const json& m = info->extra.at("metrics");
    EXPECT_FALSE(m.empty()) << info->name;
    for (auto it = m.begin(); it != m.end(); ++it)
      EXPECT_TRUE(*it == "higher" || *it == "lower" || *it == "none") << info->name << "." << it.key();
    if (info->extra.contains("summary"))
      for (const auto& col : info->extra["summary"]["metrics"])
        EXPECT_TRUE(m.contains(col[0].get<std::string>())) << info->name << ": summary column " << col[0];
    if (info->extra.contains("headline_metrics"))
      for (const auto& h : info->extra["headline_metrics"])
        EXPECT_TRUE(m.contains(h.get<std::string>())) << info->name << ": headline " << h;
  }
}

// Runs the determinism suite (every task, every 2D component, smoothers and
// object features) and the CI suite's classification block with a peer scene
// classifier: every metric and null reason of every record is declared.
TEST(MetricDecls, EveryEmittedMetricIsDeclared) {
  const Registry& reg = builtin_registry();
  std::vector<Suite> suites;
  suites.push_back(load_suite_file(std::string(FB_SOURCE_DIR) + "/suites/determinism.json", reg));
  if (FB_BUILT(CGAL))
    suites.push_back(parse_suite(R"({"name": "peers", "repetitions": 1, "tasks": [{"task": "classification3d",
      "dataset": {"name": "simulated-scans", "params": {"size": "tiny", "train_scenes": 1, "test_scenes": 1}},
      "smoothers": ["mrf.alpha-expansion"], "objects": "object-features", "peers": ["cgal.random-forest"]}]})",
                                 "peers.json", reg));
  std::set<std::string> tasks;
  size_t checked = 0;
  for (Suite& s : suites) {
    RunSettings rs;
    rs.seed = s.seed;
    rs.repetitions = 1;
    rs.threads = 2;
    const RunOutcome o = run_suite(s, rs, false);
    for (const auto& r : o.report["records"]) {
      if (r["status"] != "ok") continue;
      const std::string task = r["task"];
      tasks.insert(task);
      const json& m = declared(task);
      for (const char* field : {"metrics", "null_reasons"})
        for (auto it = r[field].begin(); it != r[field].end(); ++it) {
          EXPECT_TRUE(m.contains(it.key()))
              << task << " emits undeclared " << field << " '" << it.key() << "' (" << r["case_id"] << ")";
          ++checked;
        }
    }
  }
  // Every task, but those determinism.json "requires" a part this build lacks for.
  std::set<std::string> expect;
  for (const auto& n : builtin_registry().names("task")) expect.insert(n);
  if (!FB_BUILT(PCL))
    for (const char* t : {"repeatability3d", "matching3d", "recognition3d"}) expect.erase(t);
  if (!FB_BUILT(CGAL)) expect.erase("classification3d");
  EXPECT_EQ(tasks, expect) << "a task the suites do not cover";
  EXPECT_GT(checked, 1000u);
}

// The matching metrics as pure functions (harness/metrics/matching.hpp).
TEST(MatchingMetrics, MaximumMatchingBeatsTheGreedyAssignment) {
  // A0-B0 has the lowest error, so the greedy assignment takes it and leaves
  // A1 (whose only partner is B0) unmatched: greedy 1, maximum 2 (A0-B1, A1-B0).
  RegionPairs rp;
  rp.ia = {0, 1};
  rp.ib = {0, 1};
  rp.pairs = {{0.1, 0, 0}, {0.3, 0, 1}, {0.2, 1, 0}};
  EXPECT_EQ(one_to_one(rp).size(), 1u);
  EXPECT_EQ(max_matching(2, 2, rp), 2);
}

TEST(MatchingMetrics, AveragePrecisionIsTheMeanPrecisionAtEachCreditedMatch) {
  // Ranking: correct (A0,B0), wrong, correct duplicate of A0 (not credited), correct (A1,B1).
  const std::vector<Candidate> ranked = {{0.1f, 0, 0, true},
                                         {0.2f, 2, 1, false},
                                         {0.3f, 0, 2, true},
                                         {0.4f, 1, 1, true}};
  const RankingCounts c = count_ranking(ranked, 3, 3);
  EXPECT_EQ(c.correct_at, (std::vector<int>{0, 1, 1, 2, 3}));
  EXPECT_EQ(c.credit_at, (std::vector<int>{0, 1, 1, 1, 2}));
  // Credited at ranks 1 and 4: precision 1/1 and 3/4, over 2 correspondences (descperf.m).
  EXPECT_DOUBLE_EQ(average_precision(c, 2), (1.0 + 0.75) / 2);
  EXPECT_TRUE(std::isnan(average_precision(c, 0)));
}

TEST(MatchingMetrics, HomographyCornerErrorIsTheMeanCornerDistance) {
  const cv::Matx33d I = cv::Matx33d::eye();
  const cv::Matx33d shift(1, 0, 3, 0, 1, 4, 0, 0, 1);  // every corner moves by 5 px
  EXPECT_DOUBLE_EQ(homography_corner_error(I, I, cv::Size(640, 480)), 0.0);
  EXPECT_DOUBLE_EQ(homography_corner_error(shift, I, cv::Size(640, 480)), 5.0);
}

// Place recognition metrics (harness/metrics/places.hpp).
TEST(PlacesMetrics, RatesSharesAndConfusion) {
  const std::vector<int> truth = {0, 0, 1, 1, 2}, label = {0, 1, 1, 1, 0};
  const std::vector<char> hard = {0, 1, 0, 0, 1};
  EXPECT_DOUBLE_EQ(recognition_rate(truth, label), 3.0 / 5);
  EXPECT_DOUBLE_EQ(recognition_rate(truth, label, hard), 0.0);
  EXPECT_DOUBLE_EQ(error_share(truth, label, hard), 1.0);  // both wrong frames are hard
  EXPECT_TRUE(std::isnan(recognition_rate({}, {})));
  EXPECT_TRUE(std::isnan(error_share(truth, truth, hard)));
  EXPECT_EQ(place_confusion(3, truth, label), (std::vector<std::vector<int>>{{1, 1, 0}, {0, 2, 0}, {1, 0, 0}}));
  EXPECT_THROW(recognition_rate(truth, {0}), PreconditionError);
}

// Place-recognition retrieval metrics (issue 13): Recall@N with ties ranked
// against the query, the loop-closure precision-recall curve and its recall
// at 100% precision, by hand; and on the places task, Recall@1 equal to the
// single-view accuracy (the same argmax) and Recall@N growing with N.
#include <gtest/gtest.h>

#include <cmath>

#include "harness/app/builtin.hpp"
#include "harness/app/runner.hpp"
#include "harness/app/suite.hpp"
#include "harness/metrics/places.hpp"
#include "test_run.hpp"

using namespace fb;

// Three queries over four database entries.
//  q0: scores 0.9 0.5 0.3 0.1, positive {1}: rank 2.
//  q1: scores 0.2 0.8 0.8 0.1, positive {2}: tied with negative 1: rank 2.
//  q2: scores 0.5 0.5 0.5 0.5 (constant), positive {0}: rank 4 (not 1).
//  q3: no positive: left out. Recall@1 = 0, @2 = 2/3, @4 = 1.
TEST(PlaceRetrieval, RecallAtNByHandWithTiesAgainstTheQuery) {
  const std::vector<std::vector<double>> s = {{0.9, 0.5, 0.3, 0.1},
                                              {0.2, 0.8, 0.8, 0.1},
                                              {0.5, 0.5, 0.5, 0.5},
                                              {1, 0, 0, 0}};
  const std::vector<std::vector<char>> p = {{0, 1, 0, 0}, {0, 0, 1, 0}, {1, 0, 0, 0}, {0, 0, 0, 0}};
  const std::vector<double> r = recall_at_n(s, p, {1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(r[0], 0.0);
  EXPECT_DOUBLE_EQ(r[1], 2.0 / 3);
  EXPECT_DOUBLE_EQ(r[2], 2.0 / 3);
  EXPECT_DOUBLE_EQ(r[3], 1.0);
  EXPECT_TRUE(std::isnan(recall_at_n({{1.0}}, {{0}}, {1})[0]));
}

// Five decisions, confidence (highest first) 0.9 ok, 0.8 ok, 0.7 wrong,
// 0.6 ok, 0.5 wrong; 4 queries have a true loop closure (one of them, the
// wrong 0.5, is a query whose match was missed, and a sixth query with a
// match got no confident decision at all: confidence 0, wrong).
// Thresholds: 0.9 -> P 1, R 1/5; 0.8 -> P 1, R 2/5; 0.7 -> P 2/3, R 2/5;
// 0.6 -> P 3/4, R 3/5; 0.5 -> P 3/5; 0 -> P 3/6. Recall at 100% precision
// 2/5; AP = 1*(1/5) + 1*(1/5) + 3/4*(1/5) = 0.55.
TEST(PlaceRetrieval, LoopClosurePrecisionRecallByHand) {
  const PrCurve c = loop_closure_pr({0.9, 0.8, 0.7, 0.6, 0.5, 0.0}, {1, 1, 0, 1, 0, 0}, {1, 1, 0, 1, 1, 1});
  ASSERT_EQ(c.precision.size(), 6u);
  EXPECT_DOUBLE_EQ(c.recall_at_full_precision, 0.4);
  EXPECT_DOUBLE_EQ(c.precision[2], 2.0 / 3);
  EXPECT_DOUBLE_EQ(c.recall[3], 0.6);
  EXPECT_NEAR(c.average_precision, 0.55, 1e-12);
  // The most confident decision wrong: recall at 100% precision is 0.
  EXPECT_DOUBLE_EQ(loop_closure_pr({0.9, 0.5}, {0, 1}, {1, 1}).recall_at_full_precision, 0.0);
  // A tie group is accepted whole: a wrong decision tied with the first right one.
  EXPECT_DOUBLE_EQ(loop_closure_pr({0.9, 0.9}, {1, 0}, {1, 1}).recall_at_full_precision, 0.0);
}

TEST(PlaceRetrieval, PlacesTaskRecallAtN) {
  const char* suite = R"({"name": "p", "seed": 1, "tasks": [{"task": "places", "recognizers": ["place-votes"],
    "filters": ["hmm"], "options": {"positive_hops": 0},
    "dataset": {"name": "synthetic-places", "params": {"places": 6, "test_routes": 1, "route_length": 40,
                "training_routes": 0, "exploration_frames": 2, "width": 160, "height": 120}}}]})";
  const json rep = fbtest::run_suite_text(suite);
  ASSERT_EQ(rep["records"].size(), 1u);
  const json& r = rep["records"][0];
  ASSERT_EQ(r["status"], "ok") << r.dump();
  const auto& m = r["metrics"];
  // Recall@1 with the true place as the only positive is the single-view
  // accuracy, except where the argmax ties (the tie counts against the
  // frame here, for the lowest index there): at most that share apart.
  EXPECT_LE(m["recall_at_1"].get<double>(), m["single_view_accuracy"].get<double>() + 1e-12);
  EXPECT_LE(m["recall_at_1"].get<double>(), m["recall_at_5"].get<double>());
  EXPECT_LE(m["recall_at_5"].get<double>(), m["recall_at_10"].get<double>());
  EXPECT_DOUBLE_EQ(m["recall_at_10"].get<double>(), 1.0);  // 6 places: the top 10 hold them all
  EXPECT_LE(m["recall_at_100_precision"].get<double>(), m["single_view_accuracy"].get<double>() + 1e-12);
  EXPECT_EQ(r["retrieval"]["positive_hops"], 0);
  ASSERT_TRUE(r["curves"].contains("loop_closure_precision_vs_recall"));
  // One hop: the neighbours count too, so recall can only grow.
  std::string one = suite;
  one.replace(one.find("\"positive_hops\": 0"), 18, "\"positive_hops\": 1");
  const json rep1 = fbtest::run_suite_text(one);
  EXPECT_GE(rep1["records"][0]["metrics"]["recall_at_1"].get<double>(), m["recall_at_1"].get<double>());
}

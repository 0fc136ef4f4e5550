// The places task and its components: on the seeded synthetic world, HMM
// filtering beats single-view SIFT voting by a measured margin (the seed's
// 82 % -> 96 % claim, Kosecka et al. CVPR 2003); the world and the results
// do not depend on --threads; votes favour the true place on clean views;
// every bad-input path names its JSON path.
#include <gtest/gtest.h>

#include "harness/app/builtin.hpp"
#include "classifiers/place_recognition.hpp"
#include "datasets/places.hpp"
#include "harness/app/runner.hpp"
#include "harness/app/suite.hpp"
#include "test_run.hpp"

using namespace fb;

namespace {

// 8 places, two 80-frame test routes, one training route for Baum-Welch.
const char* kSuite = R"({"name": "places-test", "seed": 1, "repetitions": 1, "tasks": [{"task": "places",
  "recognizers": ["place-votes"],
  "filters": ["hmm", {"name": "hmm", "params": {"baum_welch": true}}],
  "dataset": {"name": "synthetic-places", "params": {"places": 8, "test_routes": 2, "route_length": 80}}}]})";

json run_text(const std::string& text, int threads) {
  Suite s = parse_suite(text, "t.json", builtin_registry());
  RunSettings rs;
  rs.seed = 1;
  rs.repetitions = 1;
  rs.threads = threads;
  return run_suite(s, rs, false).report;
}

using fbtest::suite_error;

}  // namespace

TEST(Places, HmmFilteringBeatsSingleViewVoting) {
  const json rep = run_text(kSuite, 0);
  ASSERT_EQ(rep["summary"]["failed"], 0);
  ASSERT_EQ(rep["records"].size(), 4u);
  double single = 0, fwd = 0, vit = 0, fwd_bw = 0, boundary_share = 0;
  for (const auto& r : rep["records"]) {
    const auto& m = r["metrics"];
    const bool bw = r["components"]["filter"]["params"]["baum_welch"].get<bool>();
    std::cout << r["case_id"].get<std::string>() << ": single " << m["single_view_accuracy"] << " forward "
              << m["forward_accuracy"] << " viterbi " << m["viterbi_accuracy"] << " hard: single "
              << m["single_view_accuracy_hard"] << " forward " << m["forward_accuracy_hard"]
              << " single-view errors on boundaries " << m["single_view_boundary_error_share"] << "\n";
    if (bw) {
      fwd_bw += m["forward_accuracy"].get<double>() / 2;
      EXPECT_GE(m["baum_welch_iterations"].get<double>(), 1);
      continue;
    }
    single += m["single_view_accuracy"].get<double>() / 2;
    fwd += m["forward_accuracy"].get<double>() / 2;
    vit += m["viterbi_accuracy"].get<double>() / 2;
    boundary_share += m["single_view_boundary_error_share"].get<double>() / 2;
    EXPECT_GT(m["degraded_frames"].get<double>(), 0);
    EXPECT_GT(m["occluded_frames"].get<double>(), 0);
    // Confusion rows are the truth and sum to the frames of each place.
    const auto& c = r["confusion"];
    ASSERT_EQ(c["classes"].size(), 8u);
    double total = 0;
    for (const auto& row : c["matrix"])
      for (const auto& v : row) total += v.get<double>();
    EXPECT_EQ(total, m["frames"].get<double>());
  }
  // Measured (seed 1, default world and filter parameters, mean of the two
  // 80-frame routes): single 0.850, forward 0.950 (+10.0 points), Viterbi
  // 0.994 (+14.4), forward after Baum-Welch 0.950; of the single-view errors,
  // 1 of 24 on a boundary frame (the rest: isolated degraded or
  // occluded views inside a place, which the place graph corrects). The seed:
  // 82 % -> 96 %.
  EXPECT_LT(single, 0.90);  // single-view recognition is clearly imperfect
  EXPECT_GT(single, 0.75);
  EXPECT_LT(boundary_share, 0.5);  // transitions are a minority of its errors
  EXPECT_GE(fwd - single, 0.07);
  EXPECT_GE(vit - single, 0.10);
  EXPECT_GE(fwd_bw - single, 0.07);
}

TEST(Places, ResultsDoNotDependOnThreads) {
  const char* small = R"({"name": "p", "tasks": [{"task": "places", "recognizers": ["place-votes"], "filters": ["hmm"],
    "dataset": {"name": "synthetic-places", "params": {"places": 4, "test_routes": 1, "route_length": 20,
                "training_routes": 0, "exploration_frames": 2, "width": 160, "height": 120}}}]})";
  const json a = run_text(small, 1), b = run_text(small, 2);
  ASSERT_EQ(a["records"].size(), 1u);
  EXPECT_EQ(a["records"][0]["metrics"], b["records"][0]["metrics"]);
  EXPECT_EQ(a["records"][0]["confusion"], b["records"][0]["confusion"]);
}

// A selection (run --filter / --shard) builds, scores and fits only for the
// recognizers and filters of its cases; those cases keep the full run's
// values (sampled new place included: its outside database is built then).
TEST(Places, SelectedCasesKeepTheFullRunsValues) {
  const char* text = R"({"name": "p", "tasks": [{"task": "places", "recognizers": ["place-votes"],
    "filters": ["hmm", {"name": "hmm", "params": {"new_place": true, "new_place_likelihood": "sampled",
                                                  "new_place_samples": 2}}],
    "dataset": {"name": "synthetic-places", "params": {"places": 4, "test_routes": 1, "route_length": 20,
                "training_routes": 0, "exploration_frames": 2, "width": 160, "height": 120,
                "outside_places": 2}}}]})";
  const json full = run_text(text, 0);
  ASSERT_EQ(full["records"].size(), 2u);
  for (size_t pick = 0; pick < 2; ++pick) {
    const json& want = full["records"][pick];
    Suite s = parse_suite(text, "t.json", builtin_registry());
    RunSettings rs;
    rs.seed = 1;
    rs.repetitions = 1;
    rs.select = [&](size_t, const json& r) { return r["case_id"] == want["case_id"]; };
    const json one = run_suite(s, rs, false).report;
    ASSERT_EQ(one["records"].size(), 1u) << want["case_id"];
    EXPECT_EQ(one["records"][0]["status"], "ok") << one["records"][0]["error"];
    EXPECT_EQ(one["records"][0]["metrics"], want["metrics"]) << want["case_id"];
  }
}

TEST(PlaceVotes, CleanViewsVoteForTheirPlace) {
  const Registry& reg = builtin_registry();
  const auto ds = reg.create<PlaceDataset>(reg.resolve(json{{"name", "synthetic-places"},
                                                            {"params",
                                                             {{"places", 5},
                                                              {"test_routes", 1},
                                                              {"route_length", 30},
                                                              {"degraded_fraction", 0.0},
                                                              {"occluded_fraction", 0.0},
                                                              {"boundary_frames", 0},
                                                              {"training_routes", 0}}}},
                                                       "dataset-places", "$"));
  const PlaceWorld w = ds->load(7);
  ASSERT_EQ(w.graph.size(), 5);
  ASSERT_EQ(w.exploration.frames.size(), 20u);
  for (int i = 0; i < 5; ++i)
    for (int j : w.graph.neighbours[i]) {  // undirected
      const auto& nj = w.graph.neighbours[j];
      EXPECT_NE(std::find(nj.begin(), nj.end(), i), nj.end());
    }
  for (const char* matching : {"place", "view"}) {
    const auto rec = reg.create<PlaceRecognizer>(
        reg.resolve(json{{"name", "place-votes"}, {"params", {{"matching", matching}}}}, "classifier", "$"));
    const auto index = rec->build(w.exploration, 5);
    EXPECT_EQ(index->views(), 15u);
    int ok = 0;
    for (const auto& f : w.test[0].frames) ok += argmax(index->scores(f.gray)) == f.place;
    EXPECT_GE(ok, 24) << matching;  // of 30 clean frames
    // A database view recognises itself.
    const auto c = index->scores(w.exploration.frames[5].gray);
    EXPECT_EQ(argmax(c), 1) << matching;
  }
  // A place missing from the exploration route.
  const auto rec = reg.create<PlaceRecognizer>(reg.resolve("place-votes", "classifier", "$"));
  EXPECT_THROW(rec->build(w.exploration, 6), std::invalid_argument);
}

TEST(PlaceVotes, LikelihoodIsTheSeedsNormalisedCount) {
  const auto p = vote_likelihood({3, 1, 0}, 0.0);
  EXPECT_DOUBLE_EQ(p[0], 0.75);
  EXPECT_DOUBLE_EQ(p[1], 0.25);
  EXPECT_DOUBLE_EQ(p[2], 0.0);
  const auto q = vote_likelihood({3, 1, 0}, 1.0);
  EXPECT_DOUBLE_EQ(q[2], 1.0 / 7);
  EXPECT_EQ(argmax({1, 3, 3}), 1);
  EXPECT_EQ(argmax({}), -1);
}

TEST(Places, BadInputNamesThePath) {
  auto suite = [](const std::string& task) { return R"({"name": "t", "tasks": [)" + task + "]}"; };
  const std::string ds = R"("dataset": {"name": "synthetic-places", "params": {"places": 4}})";
  EXPECT_NE(suite_error(suite(R"({"task": "places", "recognizers": ["hmm"], "filters": ["hmm"], )" + ds + "}"))
                .find("$.tasks[0].recognizers[0]: hmm is a sequence filter, not a place recognizer"),
            std::string::npos);
  EXPECT_NE(suite_error(
                suite(R"({"task": "places", "recognizers": ["place-votes"], "filters": ["place-votes"], )" + ds + "}"))
                .find("$.tasks[0].filters[0]"),
            std::string::npos);
  EXPECT_NE(suite_error(suite(R"({"task": "places", "recognizers": ["place-votes"], "filters": ["hmm"]})"))
                .find("$.tasks[0]: missing \"dataset\""),
            std::string::npos);
  EXPECT_NE(suite_error(suite(R"({"task": "places", "filters": ["hmm"], )" + ds + "}")).find("missing \"recognizers\""),
            std::string::npos);
  EXPECT_NE(
      suite_error(
          suite(
              R"({"task": "places", "recognizers": ["place-votes"], "filters": ["hmm"], "dataset": {"name": "synthetic-places", "params": {"dwell_min": 9, "dwell_max": 3}}})"))
          .find("$.tasks[0].dataset.params.dwell_min"),
      std::string::npos);
  EXPECT_NE(
      suite_error(
          suite(
              R"({"task": "places", "recognizers": ["place-votes"], "filters": [{"name": "hmm", "params": {"epsilon": 0.1}}], )" +
              ds + "}"))
          .find("$.tasks[0].filters[0].params.epsilon"),
      std::string::npos);
  EXPECT_NE(
      suite_error(
          suite(
              R"({"task": "places", "recognizers": [{"name": "place-votes", "params": {"ratio": 2}}], "filters": ["hmm"], )" +
              ds + "}"))
          .find("$.tasks[0].recognizers[0].params.ratio"),
      std::string::npos);
  EXPECT_NE(suite_error(
                suite(R"({"task": "places", "recognizers": ["place-votes"], "filters": ["hmm"], "routes": 3, )" + ds +
                      "}"))
                .find("$.tasks[0].routes: unknown key"),
            std::string::npos);
  EXPECT_NE(suite_error(
                suite(
                    R"({"task": "places", "recognizers": ["place-votes"], "filters": ["hmm"], "dataset": "graffiti"})"))
                .find("$.tasks[0].dataset"),
            std::string::npos);
}

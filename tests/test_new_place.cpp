// FAB-MAP's "new place" hypothesis in the place HMM (classifiers/new_place.hpp)
// and the precision/recall of its decision (harness/metrics/new_place.hpp),
// on hand-built routes.
#include <gtest/gtest.h>

#include <cmath>

#include "classifiers/new_place.hpp"
#include "classifiers/place_recognition.hpp"
#include "harness/app/builtin.hpp"
#include "harness/app/suite.hpp"
#include "harness/core/errors.hpp"
#include "harness/metrics/new_place.hpp"
#include "test_run.hpp"

using namespace fb;

namespace {
// A chain of four mapped places 0-1-2-3.
const std::vector<std::vector<int>> kChain = {{1}, {0, 2}, {1, 3}, {2}};
}  // namespace

// By hand, from the defaults (enter 0.05, stay_new 0.7, prior 1, margin 2): a
// frame that matches no place (counts 0) gives the mean-field place 0 + 2
// votes, likelihoods (1, 1, 1, 1, 3) / 7. Frame 1 from the initial
// (0.95 uniform over the map, 0.05 new): P(new) = 0.05*3 / (0.05*3 + 0.95) =
// 0.136364. Frame 2: prior 0.136364*0.7 + 0.863636*0.05 = 0.138636, P(new) =
// 0.415909 / (0.415909 + 0.861364) = 0.325623. Frame 3: prior 0.325623*0.7 +
// 0.674377*0.05 = 0.261655, P(new) = 0.784964 / (0.784964 + 0.738345) = 0.515302,
// the first frame decided new.
TEST(NewPlace, PosteriorOfTheNewPlaceByHand) {
  const std::vector<std::vector<double>> s(3, std::vector<double>(4, 0.0));
  const NewPlaceResult r = filter_new_place(kChain, s, NewPlaceOptions{});
  ASSERT_EQ(r.p_new.size(), 3u);
  EXPECT_NEAR(r.p_new[0], 0.136364, 1e-5);
  EXPECT_NEAR(r.p_new[1], 0.325623, 1e-5);
  EXPECT_NEAR(r.p_new[2], 0.515302, 1e-5);
  EXPECT_NE(r.place[1], -1);
  EXPECT_EQ(r.place[2], -1);
}

// A route through the map that enters an unexplored place for five frames and
// comes back: mapped frames have 20 votes for their place and 1 elsewhere
// (the counts place-votes gives a clear view), new frames 0-2 votes
// everywhere (chance matches). The new place is detected from its third
// frame (as by hand above: the evidence needs three frames to beat the 0.05
// prior) and released one frame after the route returns (the state's
// persistence 0.7): 3 of the 5 new frames, one false positive.
TEST(NewPlace, RouteEnteringAnUnexploredPlace) {
  std::vector<std::vector<double>> s;
  std::vector<char> truth;
  auto mapped = [&](int p) {
    std::vector<double> c(4, 1.0);
    c[p] = 20;
    s.push_back(c);
    truth.push_back(0);
  };
  auto unexplored = [&](double a, double b) {
    s.push_back({a, b, a, b});
    truth.push_back(1);
  };
  for (int p : {0, 0, 1, 1, 1}) mapped(p);
  unexplored(0, 1);
  unexplored(1, 0);
  unexplored(0, 0);
  unexplored(2, 0);
  unexplored(0, 1);
  for (int p : {2, 2, 3, 3}) mapped(p);
  const NewPlaceOptions o;
  const NewPlaceResult r = filter_new_place(kChain, s, o);
  // The mapped frames keep their place, but for the one right after the return.
  for (size_t t = 0; t < s.size(); ++t)
    if (!truth[t] && t != 10) EXPECT_EQ(r.place[t], t < 2 ? 0 : t < 5 ? 1 : t < 12 ? 2 : 3) << "frame " << t;
  const NewPlaceScore sc = new_place_score(truth, r.p_new, o.threshold);
  EXPECT_EQ(sc.new_frames, 5);
  EXPECT_GE(sc.true_positives, 3);
  EXPECT_LE(sc.decided_new - sc.true_positives, 1);
  EXPECT_GE(sc.precision, 0.75);
  EXPECT_GE(sc.recall, 0.6);
  // Every new frame has a higher P(new) than every mapped frame but the one
  // after the return: recall at 100% precision is at least 4/5 of the ranking's.
  EXPECT_GE(sc.pr.recall_at_full_precision, 0.6);
  EXPECT_GT(sc.pr.average_precision, 0.8);
  // Entering and leaving (new_place_visits): one visit, first decided on its
  // third frame (delay 2, as PosteriorOfTheNewPlaceByHand's third frame), the
  // one false "new" among the 9 mapped frames (frame 10, right after the return).
  std::vector<char> decided;
  for (int l : r.place) decided.push_back(l < 0);
  const NewPlaceVisits v = new_place_visits(truth, decided);
  EXPECT_EQ(v.visits, 1);
  EXPECT_EQ(v.detected, 1);
  EXPECT_DOUBLE_EQ(v.mean_delay, 2.0);
  EXPECT_EQ(v.mapped_frames, 9);
  EXPECT_EQ(v.false_new, 1);
  EXPECT_DOUBLE_EQ(v.false_new_rate, 1.0 / 9);
  EXPECT_TRUE(r.place[10] == -1 && r.place[9] == -1 && r.place[7] == -1 && r.place[6] != -1) << "as stated above";

  // The "hmm" classifier with new_place true (the places task's filter) is
  // the same model: the same P(new) and labels with the same options.
  const Registry& reg = builtin_registry();
  const ComponentRef ref =
      reg.resolve_as<SequenceFilter>(json::parse(
                                         R"({"name": "hmm", "params": {"stay": 0.7, "teleport": 0.02, "new_place": true,
        "new_place_enter": 0.05, "new_place_stay": 0.7, "new_place_margin": 2, "new_place_threshold": 0.5}})"),
                                     "$");
  PlaceGraph g;
  g.names = {"a", "b", "c", "d"};
  g.neighbours = kChain;
  const auto model = reg.create<SequenceFilter>(ref)->fit(g, {});
  ASSERT_TRUE(model->has_new_place());
  const std::vector<double> p = model->new_place_probability(s);
  ASSERT_EQ(p.size(), r.p_new.size());
  for (size_t t = 0; t < p.size(); ++t) EXPECT_NEAR(p[t], r.p_new[t], 1e-12) << "frame " << t;
  EXPECT_EQ(model->filter(s), r.place);
  // Viterbi: the most likely route enters the new place with the unexplored
  // stretch and, by hand, never leaves it: over the last 4 (clear, mapped)
  // frames a mapped view's likelihood is only 21 / 8.75 = 2.4 times the
  // mean-field place's ((20 + 3) / 4 + 2 votes, + prior 1), 2.4^4 = 33.2,
  // while leaving costs new->2 0.075, 2->2 0.656, 2->3 0.1445, 3->3 0.656
  // (0.95 x from_graph's 0.98 x 0.7 + 0.005 and 0.98 x 0.15 + 0.005) =
  // 0.00466 against staying 0.7^4 = 0.2401: 0.155 < 0.2401. The mean-field
  // likelihood bounds that ratio by the number of places (README: Unexplored places).
  const std::vector<int> vit = model->smooth(s);
  EXPECT_EQ(vit, std::vector<int>({0, 0, 1, 1, 1, -1, -1, -1, -1, -1, -1, -1, -1, -1}));
  // Without the state: no P(new), never "new".
  const auto plain = reg.create<SequenceFilter>(reg.resolve_as<SequenceFilter>(json("hmm"), "$"))->fit(g, {});
  EXPECT_FALSE(plain->has_new_place());
  EXPECT_TRUE(plain->new_place_probability(s).empty());
  for (int l : plain->filter(s)) EXPECT_GE(l, 0);
}

// Visits by hand: truth 0 1 1 0 1 1 1 0, decided 0 0 1 1 0 0 0 0: two
// visits, the first detected on its second frame (delay 1), the second
// missed; one of the three mapped frames decided new (frame 3).
TEST(NewPlace, VisitsDelayAndFalseRateByHand) {
  const NewPlaceVisits v = new_place_visits({0, 1, 1, 0, 1, 1, 1, 0}, {0, 0, 1, 1, 0, 0, 0, 0});
  EXPECT_EQ(v.visits, 2);
  EXPECT_EQ(v.detected, 1);
  EXPECT_DOUBLE_EQ(v.mean_delay, 1.0);
  EXPECT_EQ(v.mapped_frames, 3);
  EXPECT_DOUBLE_EQ(v.false_new_rate, 1.0 / 3);
  EXPECT_TRUE(std::isnan(new_place_visits({1, 1}, {0, 0}).mean_delay));
  EXPECT_TRUE(std::isnan(new_place_visits({1, 1}, {1, 0}).false_new_rate));
  const NewPlaceScore d = new_place_decisions({0, 1, 1, 0, 1, 1, 1, 0}, {0, 0, 1, 1, 0, 0, 0, 0});
  EXPECT_DOUBLE_EQ(d.precision, 0.5);  // frames 2 (new) and 3 (mapped) decided
  EXPECT_DOUBLE_EQ(d.recall, 0.2);     // 1 of 5
  EXPECT_NEAR(d.f1, 2 * 0.5 * 0.2 / 0.7, 1e-12);
}

// FAB-MAP's sampled likelihood (new_place_likelihood "sampled"): each row holds
// the 4 mapped counts, then 2 outside places' counts; the new place's count is
// their mean + margin 2. By hand, one clear view of place 0 (20, 1, 1, 1) with
// chance votes (1, 1) on the outside places, prior 1: sampled new count
// 1 + 2 = 3, likelihoods (21, 2, 2, 2, 4) / 31; from the initial (0.95 uniform
// over the map, 0.05 new): P(new) = 0.05*4 / (0.95*27/4 + 0.05*4) = 0.2 / 6.6125
// = 0.030246. The mean-field count is (20+1+1+1)/4 + 2 = 7.75, likelihood
// 8.75 / 35.75: P(new) = 0.4375 / (6.4125 + 0.4375) = 0.063869, twice as high:
// a clear mapped view lifts the mean-field place, not the sampled ones.
TEST(NewPlace, SampledLikelihoodByHand) {
  const Registry& reg = builtin_registry();
  auto fit = [&](const char* params) {
    PlaceGraph g;
    g.names = {"a", "b", "c", "d"};
    g.neighbours = kChain;
    const ComponentRef ref = reg.resolve_as<
        SequenceFilter>(json::parse(
                            std::string(
                                R"({"name": "hmm", "params": {"stay": 0.7, "teleport": 0.02, "new_place": true, )") +
                            params + "}}"),
                        "$");
    const auto filter = reg.create<SequenceFilter>(ref);
    return std::make_pair(filter->sampled_places(), filter->fit(g, {}));
  };
  const auto [k_sampled, sampled] = fit(R"("new_place_likelihood": "sampled", "new_place_samples": 2)");
  const auto [k_mean, mean_field] = fit(R"("new_place_likelihood": "mean-field")");
  EXPECT_EQ(k_sampled, 2);
  EXPECT_EQ(k_mean, 0);
  EXPECT_NEAR(sampled->new_place_probability({{20, 1, 1, 1, 1, 1}})[0], 0.2 / 6.6125, 1e-9);
  EXPECT_NEAR(mean_field->new_place_probability({{20, 1, 1, 1}})[0], 0.4375 / 6.85, 1e-9);
  EXPECT_EQ(with_sampled_place({20, 1, 1, 1, 1, 3}, 4, 2), std::vector<double>({20, 1, 1, 1, 4}));
  // Rows of the wrong size are refused (the task gives n + K values).
  EXPECT_THROW(sampled->filter({{20, 1, 1, 1}}), PreconditionError);

  // The route of RouteEnteringAnUnexploredPlace with chance votes (1, 1) on the outside places
  // everywhere: at the return, the clear mapped views now outweigh "new" (ratio 21 / 4 = 5.25 per
  // frame, 5.25^4 = 760 against the mean-field place's 33.2; leaving: 0.00466 x 760 = 3.5 > 0.2401),
  // so Viterbi comes back to places 2 and 3 where the mean-field model stayed new.
  std::vector<std::vector<double>> s;
  for (int p : {0, 0, 1, 1, 1}) {
    std::vector<double> c(4, 1.0);
    c[p] = 20;
    s.push_back(c);
  }
  for (auto ab : std::vector<std::pair<double, double>>{{0, 1}, {1, 0}, {0, 0}, {2, 0}, {0, 1}})
    s.push_back({ab.first, ab.second, ab.first, ab.second});
  for (int p : {2, 2, 3, 3}) {
    std::vector<double> c(4, 1.0);
    c[p] = 20;
    s.push_back(c);
  }
  std::vector<std::vector<double>> s_out = s;
  for (auto& row : s_out) row.insert(row.end(), {1.0, 1.0});
  // The paths as a plain re-implementation of the same recursions gave them (Python, by hand):
  // Viterbi new over the stretch, back at the return; the forward filter decides new from the
  // third unexplored frame and, unlike mean-field (frame 10 still new), releases at the return.
  EXPECT_EQ(sampled->smooth(s_out), std::vector<int>({0, 0, 1, 1, 1, -1, -1, -1, -1, -1, 2, 2, 3, 3}));
  EXPECT_EQ(mean_field->smooth(s).back(), -1);
  EXPECT_EQ(sampled->filter(s_out), std::vector<int>({0, 0, 1, 1, 1, 1, 1, -1, -1, -1, 2, 2, 3, 3}));
  EXPECT_EQ(mean_field->filter(s)[10], -1);
}

namespace {
// Six places, p2 and p4 withheld (withhold_places) or one third drawn
// (withhold); small frames; HMM without and with the new-place state.
std::string unexplored_suite(const std::string& options, const std::string& filters,
                             const std::string& dataset_extra = "") {
  return R"({"name": "np", "seed": 1, "tasks": [{"task": "places", "recognizers": ["place-votes"],
    "filters": )" +
         filters + R"(, "options": )" + options + R"(,
    "dataset": {"name": "synthetic-places", "params": {"places": 6, "test_routes": 1, "route_length": 60,
                "training_routes": 0, "exploration_frames": 2, "width": 160, "height": 120)" +
         dataset_extra + "}}}]}";
}
const char* kBoth = R"(["hmm", {"name": "hmm", "params": {"new_place": true}}])";

}  // namespace

TEST(NewPlace, PlacesTaskWithWithheldPlaces) {
  const json rep = fbtest::run_suite_text(unexplored_suite(R"({"withhold_places": "p2, p4"})", kBoth), 1);
  ASSERT_EQ(rep["records"].size(), 2u);
  const json& plain = rep["records"][0];
  const json& with = rep["records"][1];
  ASSERT_EQ(plain["status"], "ok") << plain.dump();
  ASSERT_EQ(with["status"], "ok") << with.dump();
  const auto& a = plain["metrics"];
  const auto& b = with["metrics"];
  EXPECT_EQ(with["new_place"]["withheld_places"], json::array({"p2", "p4"}));
  EXPECT_EQ(b["mapped_places"], 4);
  // Same route, same truth for both filters; the route enters a withheld place.
  EXPECT_EQ(a["new_place_frames"], b["new_place_frames"]);
  ASSERT_GT(b["new_place_frames"].get<int>(), 0);
  ASSERT_GT(b["new_place_visits"].get<int>(), 0);
  EXPECT_EQ(b["database_views"].get<int>(), 4 * 2);  // the exploration frames of the mapped places only
  // Without the state the HMM never says new: recall 0, precision undefined, no P(new) ranking.
  EXPECT_DOUBLE_EQ(a["new_place_recall"].get<double>(), 0.0);
  EXPECT_TRUE(a["new_place_precision"].is_null());
  EXPECT_TRUE(a["new_place_ap"].is_null());
  EXPECT_DOUBLE_EQ(a["new_place_false_rate"].get<double>(), 0.0);
  EXPECT_EQ(a["new_place_missed_visits"], a["new_place_visits"]);
  // With it (defaults: enter 0.05, margin 2, threshold 0.5), measured at seed 1:
  // 14 new frames in 2 visits, both detected (mean delay 4.5 frames), 5
  // frames decided new of which 4 are new (precision 0.8, recall 0.286), 1 of
  // the 46 mapped frames decided new (0.022), AP of P(new) 0.772, all-frame
  // accuracy 0.817 against the plain HMM's <= 46/60. The conservative
  // defaults trade recall for precision (README: Unexplored places).
  EXPECT_EQ(b["new_place_missed_visits"], 0);
  EXPECT_GE(b["new_place_recall"].get<double>(), 0.2);
  EXPECT_GE(b["new_place_precision"].get<double>(), 0.75);
  EXPECT_LT(b["new_place_false_rate"].get<double>(), 0.05);
  EXPECT_GT(b["forward_accuracy_with_new"].get<double>(), a["forward_accuracy_with_new"].get<double>() + 0.03);
  EXPECT_GT(b["new_place_ap"].get<double>(), 0.7);
  EXPECT_LE(b["new_place_detection_delay"].get<double>(), 6.0);
  ASSERT_TRUE(with["curves"].contains("new_place_precision_vs_recall"));
  // The confusion has a "new" row and column (5 x 5: four mapped places and new).
  EXPECT_EQ(with["confusion"]["classes"].back(), "new");
  EXPECT_EQ(with["confusion"]["matrix"].size(), 5u);
  // Mapped-frame accuracy: the plain HMM is right on at least as many mapped frames
  // minus those the new-place state wrongly calls new.
  EXPECT_GE(b["forward_accuracy"].get<double>(),
            a["forward_accuracy"].get<double>() - b["new_place_false_rate"].get<double>() - 1e-12);

  // Deterministic for any thread count.
  const json rep2 = fbtest::run_suite_text(unexplored_suite(R"({"withhold_places": "p2, p4"})", kBoth), 2);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(rep["records"][i]["metrics"], rep2["records"][i]["metrics"]) << i;
    EXPECT_EQ(rep["records"][i]["confusion"], rep2["records"][i]["confusion"]) << i;
  }
  // A seeded fraction: one third of six places = 2, the same draw on every run.
  const json f1 = fbtest::run_suite_text(unexplored_suite(R"({"withhold": 0.34})", kBoth), 1);
  const json f2 = fbtest::run_suite_text(unexplored_suite(R"({"withhold": 0.34})", kBoth), 2);
  ASSERT_EQ(f1["records"][1]["status"], "ok") << f1["records"][1].dump();
  EXPECT_EQ(f1["records"][1]["new_place"]["withheld_places"].size(), 2u);
  EXPECT_EQ(f1["records"][1]["new_place"], f2["records"][1]["new_place"]);
  EXPECT_EQ(f1["records"][1]["metrics"], f2["records"][1]["metrics"]);
  // Nothing withheld, plain HMM: no new_place_* metrics (the records of before).
  const json none = fbtest::run_suite_text(unexplored_suite("{}", R"(["hmm"])"), 1);
  EXPECT_FALSE(none["records"][0]["metrics"].contains("new_place_recall"));
}

// End to end: the same world with 6 outside places (outside_places), mean-field vs sampled on a
// route that enters the withheld p2 and p4.
TEST(NewPlace, SampledAgainstMeanFieldOnTheTask) {
  const char* filters = R"(["hmm", {"name": "hmm", "params": {"new_place": true}},
    {"name": "hmm", "params": {"new_place": true, "new_place_likelihood": "sampled", "new_place_samples": 6}}])";
  const std::string suite = unexplored_suite(R"({"withhold_places": "p2, p4"})", filters, R"(, "outside_places": 6)");
  const json rep = fbtest::run_suite_text(suite, 1);
  ASSERT_EQ(rep["records"].size(), 3u);
  for (const auto& r : rep["records"]) ASSERT_EQ(r["status"], "ok") << r.dump();
  const json& mean_field = rep["records"][1];
  const json& sampled = rep["records"][2];
  EXPECT_EQ(sampled["new_place"]["sampled_places"], 6);
  EXPECT_NE(sampled["new_place"]["likelihood"].get<std::string>().find("sampled"), std::string::npos);
  EXPECT_EQ(mean_field["new_place"]["sampled_places"], 0);
  // The outside places change neither the world nor the map's database: the plain and mean-field
  // records are those of the world without outside places (PlacesTaskWithWithheldPlaces' numbers).
  const json base = fbtest::run_suite_text(unexplored_suite(R"({"withhold_places": "p2, p4"})", kBoth), 1);
  EXPECT_EQ(base["records"][0]["metrics"], rep["records"][0]["metrics"]);
  EXPECT_EQ(base["records"][1]["metrics"], mean_field["metrics"]);
  const auto& a = mean_field["metrics"];
  const auto& b = sampled["metrics"];
  EXPECT_EQ(a["new_place_frames"], b["new_place_frames"]);
  EXPECT_EQ(a["single_view_accuracy"], b["single_view_accuracy"]);  // the same mapped scores
  // Measured at seed 1 (README: Unexplored places): the sampled likelihood ranks new frames above
  // mapped ones better than the mean-field one (AP 0.877 vs 0.772, recall at 100% precision 0.571
  // vs 0.286, no mapped frame called new), but its P(new) stays below the shared threshold 0.5
  // (recall 0 at it against 0.286): the mean of chance votes over the outside places is lower
  // than over the mapped ones. Margins: 0.05 on AP, 0.1 on recall at 100% precision.
  EXPECT_GT(b["new_place_ap"].get<double>(), a["new_place_ap"].get<double>() + 0.05);
  EXPECT_GT(b["new_place_recall_at_100_precision"].get<double>(),
            a["new_place_recall_at_100_precision"].get<double>() + 0.1);
  EXPECT_DOUBLE_EQ(b["new_place_false_rate"].get<double>(), 0.0);
  EXPECT_LE(b["new_place_recall"].get<double>(), a["new_place_recall"].get<double>());
  // Deterministic for any thread count.
  const json rep2 = fbtest::run_suite_text(suite, 2);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(rep["records"][i]["metrics"], rep2["records"][i]["metrics"]) << i;
    EXPECT_EQ(rep["records"][i]["confusion"], rep2["records"][i]["confusion"]) << i;
  }
  // More samples than the dataset gives, or samples without "sampled": one line at parse.
  EXPECT_EQ(
      fbtest::suite_error(
          unexplored_suite("{}",
                           R"([{"name": "hmm", "params": {"new_place": true, "new_place_likelihood": "sampled"}}])",
                           R"(, "outside_places": 3)")),
      "s.json: $.tasks[0].filters[0]: reads 8 sampled places outside the map (new_place_samples); the dataset gives 3 "
      "(its option outside_places)");
  EXPECT_NE(fbtest::suite_error(
                unexplored_suite("{}", R"([{"name": "hmm", "params": {"new_place": true, "new_place_samples": 3}}])"))
                .find("$.tasks[0].filters[0].params.new_place_samples: 'new_place_samples' only applies with "
                      "new_place_likelihood \"sampled\""),
            std::string::npos);
}

TEST(NewPlace, BadOptionsNameTheOption) {
  EXPECT_NE(fbtest::suite_error(unexplored_suite(R"({"withhold": 1.5})", kBoth)).find("$.tasks[0].options.withhold"),
            std::string::npos);
  EXPECT_NE(fbtest::suite_error(unexplored_suite(R"({"withhold": 0.2, "withhold_places": "p1"})", kBoth))
                .find("$.tasks[0].options.withhold_places: give 'withhold' or 'withhold_places', not both"),
            std::string::npos);
  EXPECT_NE(fbtest::suite_error(unexplored_suite(R"({"withhold_places": "p1,p1"})", kBoth)).find("named twice"),
            std::string::npos);
  EXPECT_NE(fbtest::suite_error(unexplored_suite("{}", R"([{"name": "hmm", "params": {"new_place_enter": 0.1}}])"))
                .find(
                    "$.tasks[0].filters[0].params.new_place_enter: 'new_place_enter' only applies with new_place true"),
            std::string::npos);
  EXPECT_NE(fbtest::suite_error(
                unexplored_suite("{}", R"([{"name": "hmm", "params": {"new_place": true, "new_place_threshold": 1}}])"))
                .find("$.tasks[0].filters[0].params.new_place_threshold: 'new_place_threshold' must lie strictly"),
            std::string::npos);
  // A name the world does not have: caught when the suite is parsed (synthetic-places knows its
  // names p0..p5 before load), one line naming the option and the value, before any case runs.
  EXPECT_EQ(fbtest::suite_error(unexplored_suite(R"({"withhold_places": "p1, p9"})", kBoth)),
            "s.json: $.tasks[0].options.withhold_places: no place \"p9\" in the dataset (its places: p0 .. p5)");
  EXPECT_NE(fbtest::suite_error(unexplored_suite(R"({"withhold_places": "p0,p1,p2,p3,p4,p5"})", kBoth))
                .find("$.tasks[0].options.withhold_places: every place withheld"),
            std::string::npos);
  EXPECT_EQ(fbtest::suite_error(unexplored_suite(R"({"withhold_places": "p5"})", kBoth)), "");
}

// Hand-counted decisions: truth 1 1 0 0, P(new) .9 .2 .7 .1 at 0.5: one true
// positive of two decisions and two new frames: precision 1/2, recall 1/2, F1 1/2.
TEST(NewPlace, PrecisionRecallByHand) {
  const NewPlaceScore s = new_place_score({1, 1, 0, 0}, {0.9, 0.2, 0.7, 0.1}, 0.5);
  EXPECT_EQ(s.true_positives, 1);
  EXPECT_DOUBLE_EQ(s.precision, 0.5);
  EXPECT_DOUBLE_EQ(s.recall, 0.5);
  EXPECT_DOUBLE_EQ(s.f1, 0.5);
  EXPECT_TRUE(std::isnan(new_place_score({0, 0}, {0.1, 0.2}, 0.5).precision));
  EXPECT_THROW(filter_new_place(kChain, {{1, 2}}, NewPlaceOptions{}), std::invalid_argument);
}

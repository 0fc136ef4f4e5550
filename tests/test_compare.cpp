// The regression gate: Mann–Whitney U against scipy's published values, the
// pairing and direction rules, timings (3x slower over ten repetitions fails,
// 2% jitter passes), Google Benchmark input, --normalize, and the CLI's exit
// codes (0 pass, 1 regression, 2 unusable input).
#include <gtest/gtest.h>

#include <fstream>

#include "harness/app/builtin.hpp"
#include "harness/core/errors.hpp"
#include "harness/app/runner.hpp"
#include "reports/compare.hpp"
#include "reports/mann_whitney.hpp"
#include "reports/report.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

// scipy.stats.mannwhitneyu documentation, "Examples" (the males/females ages
// of Conover, Practical Nonparametric Statistics): U1 = 17; exact p =
// 0.1111111111111111, method="asymptotic" p = 0.11134688653314041. The exact
// value is also 14 / C(9, 5) = 14 / 126 by enumerating all 126 splits.
TEST(MannWhitney, MatchesScipyDocumentationExample) {
  const std::vector<double> males = {19, 22, 16, 29, 24}, females = {20, 11, 17, 12};
  const MannWhitneyResult r = mann_whitney_u(males, females);
  EXPECT_EQ(r.u1, 17.0);
  EXPECT_TRUE(r.exact);
  EXPECT_NEAR(r.p_value, 14.0 / 126.0, 1e-12);
}

// Hand-computed: complete separation of 3 vs 3 has exact two-sided p =
// 2 / C(6, 3) = 0.1, so 3 repetitions can never reach alpha 0.05.
TEST(MannWhitney, CompleteSeparationOfThreeAgainstThree) {
  const MannWhitneyResult r = mann_whitney_u({1, 2, 3}, {4, 5, 6});
  EXPECT_EQ(r.u1, 0.0);
  EXPECT_NEAR(r.p_value, 0.1, 1e-12);
  // 4 vs 4 separated: 2 / C(8, 4) = 2 / 70.
  EXPECT_NEAR(mann_whitney_u({1, 2, 3, 4}, {5, 6, 7, 8}).p_value, 2.0 / 70.0, 1e-12);
}

// Normal approximation with ties (10 vs 10, the size the gate recommends).
// Expected value from scipy's formula evaluated by hand (Python, math.erfc):
// x = 1..10, y = 6..15: U1 = 12.5 (ties 6..10 counted half), U = 87.5,
// mu = 50, tie term = 5 * (2^3 - 2) = 30, sigma^2 = 100/12 * (21 - 30/380),
// z = (87.5 - 50 - 0.5) / sigma = 2.80221, p = erfc(z / sqrt 2) = 0.0050754.
TEST(MannWhitney, NormalApproximationWithTies) {
  std::vector<double> x, y;
  for (int i = 1; i <= 10; ++i) x.push_back(i), y.push_back(i + 5);
  const MannWhitneyResult r = mann_whitney_u(x, y);
  EXPECT_FALSE(r.exact);
  EXPECT_EQ(r.u1, 12.5);
  EXPECT_NEAR(r.p_value, 0.0050754, 2e-7);
  EXPECT_NEAR(mann_whitney_u(x, x).p_value, 1.0, 1e-12);
  EXPECT_EQ(mann_whitney_u({2, 2, 2}, {2, 2, 2}).p_value, 1.0);
}

TEST(Compare, DefaultDirectionsByName) {
  EXPECT_EQ(default_direction("repeatability"), "higher");
  EXPECT_EQ(default_direction("point_repeatability"), "higher");
  EXPECT_EQ(default_direction("mean_average_precision"), "higher");
  EXPECT_EQ(default_direction("ap"), "higher");
  EXPECT_EQ(default_direction("matching_score"), "higher");
  EXPECT_EQ(default_direction("mean_iou"), "higher");
  EXPECT_EQ(default_direction("localisation_error_px"), "lower");
  EXPECT_EQ(default_direction("mean_overlap_error"), "lower");
  EXPECT_EQ(default_direction("detect_ms"), "lower");
  EXPECT_EQ(default_direction("n_a"), "none");
  EXPECT_EQ(default_direction("overlap"), "none");
}

const char* kSuite = R"({"name": "gate-test", "seed": 3, "repetitions": 2, "tasks": [{"task": "repeatability2d",
  "label": "syn", "detectors": ["harris", "orb.opencv"],
  "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 200, "height": 150}},
  "transforms": [{"name": "rotation", "levels": [20]}, {"name": "viewpoint", "levels": [30]}]}]})";

const json& seeded_report() {
  static const json r = [] {
    Suite s = parse_suite(kSuite, "t.json", builtin_registry());
    RunSettings rs;
    rs.seed = s.seed;
    rs.repetitions = s.repetitions;
    rs.threads = 1;
    json j = run_suite(s, rs, false).report;
    sanitise_non_finite(j);
    return j;
  }();
  return r;
}

CompareResult cmp(const json& a, const json& b, const GateRules& g = {}) {
  CompareOptions o;
  o.rules = g;
  return compare_documents(a, "base.json", b, "new.json", o);
}

int count(const CompareResult& r, const std::string& status) {
  return static_cast<int>(
      std::count_if(r.findings.begin(), r.findings.end(), [&](const Finding& f) { return f.status == status; }));
}

TEST(Compare, ASeededReportAgainstItselfPasses) {
  const CompareResult r = cmp(seeded_report(), seeded_report());
  EXPECT_TRUE(r.passed()) << r.to_markdown();
  EXPECT_EQ(count(r, "regressed") + count(r, "improved") + count(r, "missing") + count(r, "new"), 0);
  // 4 cases x 13 metrics, all unchanged, plus 4 x 3 timings.
  EXPECT_EQ(count(r, "unchanged"), 4 * 13 + 4 * 3);
  EXPECT_NE(r.to_markdown().find("## featbench compare: PASS"), std::string::npos);
}

TEST(Compare, ALoweredRepeatabilityFailsNamingTheCase) {
  json n = seeded_report();
  json& rec = n["records"][2];
  const std::string id = rec["case_id"];
  ASSERT_TRUE(rec["metrics"]["repeatability"].is_number());
  rec["metrics"]["repeatability"] = rec["metrics"]["repeatability"].get<double>() - 0.01;
  // Pairing is by fields, not by case_id: a renamed id still pairs.
  n["records"][0]["case_id"] = "renamed";
  const CompareResult r = cmp(seeded_report(), n);
  EXPECT_FALSE(r.passed());
  ASSERT_EQ(count(r, "regressed"), 1);
  for (const auto& f : r.findings)
    if (f.status == "regressed") {
      EXPECT_EQ(f.case_name, id);
      EXPECT_EQ(f.metric, "repeatability");
      EXPECT_NEAR(*f.base - *f.now, 0.01, 1e-12);
    }
  const std::string md = r.to_markdown();
  EXPECT_NE(md.find("FAIL"), std::string::npos);
  EXPECT_NE(md.find("| " + id + " | repeatability |"), std::string::npos) << md;
  // A raised value is an improvement and passes, unless every change must fail.
  json up = seeded_report();
  up["records"][2]["metrics"]["repeatability"] = up["records"][2]["metrics"]["repeatability"].get<double>() + 0.01;
  EXPECT_TRUE(cmp(seeded_report(), up).passed());
  GateRules strict;
  strict.quality_any_change = true;
  EXPECT_FALSE(cmp(seeded_report(), up, strict).passed());
  // A lower error is better; a higher one regresses; counts are not gated.
  json err = seeded_report();
  err["records"][1]["metrics"]["n_a"] = err["records"][1]["metrics"]["n_a"].get<double>() + 7;
  EXPECT_TRUE(cmp(seeded_report(), err).passed());
  EXPECT_FALSE(cmp(seeded_report(), err, strict).passed());
  err["records"][1]["metrics"]["localisation_error_px"] = 99.0;
  EXPECT_FALSE(cmp(seeded_report(), err).passed());
}

TEST(Compare, RulesOverrideToleranceAndDirection) {
  json n = seeded_report();
  n["records"][2]["metrics"]["repeatability"] = n["records"][2]["metrics"]["repeatability"].get<double>() - 0.01;
  const GateRules loose =
      GateRules::from_json(json::parse(R"({"metrics": [{"match": "repeat*", "abs": 0.02}]})"), "r.json");
  EXPECT_TRUE(cmp(seeded_report(), n, loose).passed());
  const GateRules off =
      GateRules::from_json(json::parse(R"({"metrics": [{"match": "repeatability", "direction": "none"}]})"), "r.json");
  EXPECT_TRUE(cmp(seeded_report(), n, off).passed());
  const GateRules other_label =
      GateRules::from_json(json::parse(R"({"metrics": [{"match": "repeatability", "label": "x*", "abs": 1}]})"),
                           "r.json");
  EXPECT_FALSE(cmp(seeded_report(), n, other_label).passed());
  try {
    GateRules::from_json(json::parse(R"({"metrics": [{"match": "a", "tolerance": 1}]})"), "rules.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "rules.json: $.metrics[0].tolerance: unknown field");
  }
  EXPECT_THROW(GateRules::from_json(json::parse(R"({"timing": {"clock": "gpu"}})"), "r.json"), InputError);
}

TEST(Compare, CasesOnOneSideFailedCasesAndOtherSuitesAreReported) {
  json n = seeded_report();
  const std::string gone = n["records"][3]["case_id"];
  n["records"].erase(3);
  n["records"][0]["status"] = "failed";
  n["records"][0]["error"] = "boom";
  n["suite"]["hash"] = "fnv1a64:0000000000000000";
  json extra = seeded_report()["records"][1];
  extra["transform"]["level"] = 45;
  n["records"].push_back(extra);
  const CompareResult r = cmp(seeded_report(), n);
  EXPECT_FALSE(r.passed());
  EXPECT_EQ(count(r, "missing"), 1);
  EXPECT_EQ(count(r, "failed"), 1);
  EXPECT_EQ(count(r, "new"), 1);
  ASSERT_EQ(r.notes.size() >= 1, true);
  EXPECT_NE(r.notes[0].find("different suites"), std::string::npos);
  const std::string md = r.to_markdown();
  EXPECT_NE(md.find(gone), std::string::npos);
  EXPECT_NE(md.find("boom"), std::string::npos);
  GateRules lenient;
  lenient.missing_case = lenient.failed_case = "warn";
  EXPECT_TRUE(cmp(seeded_report(), n, lenient).passed()) << cmp(seeded_report(), n, lenient).to_markdown();
}

// Ten repetitions of a timing, base samples fixed.
json with_timing(double factor, const std::vector<double>& jitter = {}) {
  json r = seeded_report();
  std::vector<double> s;
  for (int i = 0; i < 10; ++i) {
    const double base = 2.0 + 0.01 * ((i * 7) % 10);  // 2.00 .. 2.09, shuffled
    s.push_back(base * factor * (jitter.empty() ? 1.0 : jitter[i]));
  }
  for (auto& rec : r["records"]) rec["timing"]["detect_b"] = timing_json(s, s);
  return r;
}

TEST(Compare, ThreeTimesSlowerOverTenRepetitionsFails) {
  const CompareResult r = cmp(with_timing(1.0), with_timing(3.0));
  EXPECT_FALSE(r.passed());
  EXPECT_EQ(count(r, "regressed"), 4);  // detect_b of each of the 4 cases
  for (const auto& f : r.findings)
    if (f.status == "regressed") {
      EXPECT_EQ(f.metric, "timing.detect_b");
      // 10 vs 10 completely separated: normal approximation, no ties:
      // z = (100 - 50 - 0.5) / sqrt(100 * 21 / 12) = 3.7418, p = 1.8267e-4.
      EXPECT_NEAR(*f.p_value, 1.8267e-4, 1e-7);
    }
  // The same slowdown, only warned.
  GateRules warn;
  warn.timing_on_regression = "warn";
  const CompareResult w = cmp(with_timing(1.0), with_timing(3.0), warn);
  EXPECT_TRUE(w.passed());
  EXPECT_EQ(count(w, "warning"), 4);
}

TEST(Compare, TwoPercentJitterPasses) {
  std::vector<double> jitter;
  for (int i = 0; i < 10; ++i) jitter.push_back(1.0 + 0.02 * ((i % 3) - 1) + 0.01);  // 0.99 .. 1.03
  const CompareResult r = cmp(with_timing(1.0), with_timing(1.0, jitter));
  EXPECT_TRUE(r.passed()) << r.to_markdown();
  EXPECT_EQ(count(r, "regressed"), 0);
  // 20% slower but with 3 repetitions per side: not testable, warned only.
  json b = seeded_report(), n = seeded_report();
  for (auto& rec : b["records"]) rec["timing"]["detect_b"] = timing_json({1, 1.01, 1.02}, {1, 1.01, 1.02});
  for (auto& rec : n["records"]) rec["timing"]["detect_b"] = timing_json({1.2, 1.21, 1.22}, {1.2, 1.21, 1.22});
  const CompareResult few = cmp(b, n);
  EXPECT_TRUE(few.passed());
  bool warned = false;
  for (const auto& f : few.findings)
    warned |= f.status == "warning" && f.note.find("too few repetitions") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(Compare, NormalizeScalesByCalibration) {
  json b = with_timing(1.0), n = with_timing(2.0);
  b["provenance"]["calibration"] = {{"workload", "w"}, {"median_ms", 20.0}};
  n["provenance"]["calibration"] = {{"workload", "w"}, {"median_ms", 40.0}};  // a machine half as fast
  EXPECT_FALSE(cmp(b, n).passed());
  CompareOptions o;
  o.normalize = true;
  const CompareResult r = compare_documents(b, "b", n, "n", o);
  EXPECT_TRUE(r.passed()) << r.to_markdown();
  EXPECT_DOUBLE_EQ(r.normalize_factor, 0.5);
  n["provenance"].erase("calibration");
  EXPECT_THROW(compare_documents(b, "b", n, "n", o), InputError);
}

json gbench(double factor, int reps = 10) {
  json bs = json::array();
  for (const char* name : {"BM_Detect/harris/320", "BM_Calibration/iterations:1"})  // names as bench/ writes them
    for (int i = 0; i < reps; ++i) {
      const double t = (std::string(name).rfind("BM_Calibration", 0) == 0 ? 20.0 : 3.0 * factor) * (1.0 + 0.001 * i);
      bs.push_back({{"name", name},
                    {"run_name", name},
                    {"run_type", "iteration"},
                    {"repetitions", reps},
                    {"repetition_index", i},
                    {"iterations", 100},
                    {"real_time", t * 1e6},
                    {"cpu_time", t * 1e6},
                    {"time_unit", "ns"}});
    }
  bs.push_back({{"name", "BM_Detect/harris/320_mean"},
                {"run_name", "BM_Detect/harris/320"},
                {"run_type", "aggregate"},
                {"aggregate_name", "mean"},
                {"real_time", 1.0},
                {"cpu_time", 1.0},
                {"time_unit", "ns"}});
  return {{"context", {{"date", "2024-01-01"}, {"executable", "featbench_bench"}}}, {"benchmarks", bs}};
}

TEST(Compare, GoogleBenchmarkJsonIsGatedTheSameWay) {
  EXPECT_TRUE(cmp(gbench(1.0), gbench(1.0)).passed());
  const CompareResult r = cmp(gbench(1.0), gbench(3.0));
  EXPECT_FALSE(r.passed());
  ASSERT_EQ(count(r, "regressed"), 1);
  for (const auto& f : r.findings)
    if (f.status == "regressed") {
      EXPECT_EQ(f.case_name, "BM_Detect/harris/320");
      EXPECT_NEAR(*f.base, 3.0 * 1.0045, 1e-9);  // ms, median of the iteration entries (aggregate ignored)
    }
  EXPECT_TRUE(cmp(gbench(1.0), gbench(1.02)).passed());
  CompareOptions o;
  o.normalize = true;  // BM_Calibration is present on both sides
  EXPECT_DOUBLE_EQ(compare_documents(gbench(1.0), "b", gbench(1.0), "n", o).normalize_factor, 1.0);
  EXPECT_THROW(cmp(gbench(1.0), seeded_report()), InputError);
}

std::string write_tmp(const std::string& name, const std::string& text) {
  const std::string p = ::testing::TempDir() + name;
  std::ofstream(p) << text;
  return p;
}

TEST(CompareCli, ExitCodes) {
  const std::string a = write_tmp("cmp_a.json", seeded_report().dump());
  json low = seeded_report();
  low["records"][1]["metrics"]["repeatability"] = -1.0;
  const std::string b = write_tmp("cmp_b.json", low.dump());
  std::string out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " compare " + a + " " + a, &out), 0) << out;
  EXPECT_NE(out.find("PASS"), std::string::npos);
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " compare " + a + " " + b, &out), 1) << out;
  EXPECT_NE(out.find(low["records"][1]["case_id"].get<std::string>()), std::string::npos) << out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " compare --json " + a + " " + b, &out), 1);
  EXPECT_FALSE(json::parse(out)["passed"].get<bool>());
  const std::string trunc = write_tmp("cmp_trunc.json", "{\"schema_version\": 1, \"records\": [");
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " compare " + a + " " + trunc, &out), 2);
  EXPECT_NE(out.find("cmp_trunc.json: malformed JSON"), std::string::npos) << out;
  const std::string v9 = write_tmp("cmp_v9.json", "{\"schema_version\": 9, \"records\": []}");
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " compare " + v9 + " " + a, &out), 2);
  EXPECT_NE(out.find("schema_version"), std::string::npos) << out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " compare " + a + " /nonexistent.json", &out), 2);
  EXPECT_NE(out.find("/nonexistent.json"), std::string::npos);
  const std::string badrec = write_tmp("cmp_badrec.json", "{\"schema_version\": 1, \"records\": [{\"task\": 1}]}");
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " compare " + a + " " + badrec, &out), 2);
  EXPECT_NE(out.find("$.records[0].task"), std::string::npos) << out;
  const std::string rules = write_tmp("cmp_rules.json", R"({"quality": {"abs": "x"}})");
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " compare --rules " + rules + " " + a + " " + a, &out), 2);
  EXPECT_NE(out.find("$.quality.abs"), std::string::npos) << out;
}

}  // namespace

namespace {

// The CI baseline must belong to the CI suite as committed: if suites/ci.json
// changes, the baseline must be refreshed (README: "Refreshing the baseline").
TEST(CompareCi, BaselineMatchesTheCiSuite) {
  const std::string root = FB_SOURCE_DIR;
  const json base = load_comparable(root + "/suites/ci-baseline.json");
  const Suite s = load_suite_file(root + "/suites/ci.json", builtin_registry());
  EXPECT_EQ(base["suite"]["hash"], s.hash) << "suites/ci.json changed: refresh suites/ci-baseline.json";
  EXPECT_EQ(base["summary"]["failed"], 0);
  EXPECT_TRUE(base["provenance"].contains("calibration"));
  EXPECT_NO_THROW(GateRules::load(root + "/suites/ci-rules.json"));
}

}  // namespace

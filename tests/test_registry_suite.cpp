// The registry and suite validation: the registered names, every component
// buildable from its defaults, and each bad-input path failing before anything
// runs with one message that names the JSON path. Also the CLI's exit codes.
#include <gtest/gtest.h>

#include <set>

#include <fstream>

#include "harness/app/builtin.hpp"
#include "datasets/edges2d.hpp"
#include "classifiers/place_recognition.hpp"
#include "classifiers/scan_classifier.hpp"
#include "classifiers/scene_classifier.hpp"
#include "datasets/images2d.hpp"
#include "datasets/places.hpp"
#include "descriptors/descriptor2d.hpp"
#include "detectors/detector2d.hpp"
#include "detectors/edge2d.hpp"
#include "harness/app/suite.hpp"
#include "datasets/transforms2d.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

TEST(Registry, RegisteredNames) {
  const Registry& r = builtin_registry();
  EXPECT_EQ(r.names("detector2d"),
            (std::vector<std::string>{"akaze.opencv", "brisk.opencv", "command", "fast.opencv", "features.file",
                                      "harris", "harris-laplace", "harris.opencv", "orb.opencv", "sift.opencv"}));
  EXPECT_EQ(r.names("descriptor2d"), (std::vector<std::string>{"brisk.opencv", "command", "features.file", "orb.opencv",
                                                               "sift.opencv", "ssd", "zncc"}));
  EXPECT_EQ(r.names("transform2d"),
            (std::vector<std::string>{"blur", "illumination", "illumination-gradient", "jpeg", "noise", "rotation",
                                      "scale", "translation", "viewpoint"}));
  EXPECT_EQ(r.names("dataset2d"), (std::vector<std::string>{"graffiti", "opencv-doc", "synthetic2d"}));
  EXPECT_EQ(r.names("task"),
            (std::vector<std::string>{"classification3d", "edges2d", "matching2d", "matching3d", "places",
                                      "recognition3d", "repeatability2d", "repeatability3d"}));
  EXPECT_EQ(r.names("dataset3d"), (std::vector<std::string>{"opencv-doc-3d", "shapes3d"}));
  EXPECT_EQ(r.names("transform3d"),
            (std::vector<std::string>{"decimate", "noise3d", "outliers", "partial-view", "rigid", "voxel"}));
  EXPECT_EQ(r.names("normals3d"), (std::vector<std::string>{"normals.pcl"}));
  EXPECT_EQ(r.names("detector3d"),
            (std::vector<std::string>{"command", "features.file", "harris3d.pcl", "iss3d.pcl", "sift3d.pcl"}));
  EXPECT_EQ(r.names("descriptor3d"),
            (std::vector<std::string>{"command", "features.file", "fpfh.pcl", "lsh", "pfh.pcl", "shot.pcl"}));
  EXPECT_EQ(r.names("global3d"), (std::vector<std::string>{"vfh.pcl"}));
  EXPECT_EQ(r.names("edge2d"),
            (std::vector<std::string>{"canny.opencv", "cumani", "log", "sobel-color", "sobel.opencv"}));
  EXPECT_EQ(r.names("edgeset2d"), (std::vector<std::string>{"synthetic-edges"}));
  EXPECT_EQ(r.names("dataset-places"), (std::vector<std::string>{"synthetic-places"}));
  EXPECT_EQ(r.names("classifier"), (std::vector<std::string>{"hmm", "place-votes"}));
  EXPECT_EQ(r.names("classifier3d"),
            (std::vector<std::string>{"cgal.random-forest", "knn-codebook", "mrf.alpha-expansion", "object-features"}));
  EXPECT_EQ(r.names("scanset3d"), (std::vector<std::string>{"simulated-scans"}));
}

// Every kind, every component: it resolves from its defaults, is documented,
// and builds through the interface it was registered with. A component with
// parameters the user must set (extra "required_params": an external
// command's template) refuses its defaults, naming the parameter.
TEST(Registry, EveryComponentBuildsFromItsDefaults) {
  const Registry& r = builtin_registry();
  std::set<std::string> kinds;
  for (const auto* c : r.list()) {
    EXPECT_FALSE(c->doc.empty()) << c->name;
    for (const auto& p : c->params.specs()) EXPECT_FALSE(p.doc.empty()) << c->name << "." << p.name;
    if (c->extra.contains("required_params")) {
      for (const auto& p : c->extra["required_params"]) {
        try {
          r.resolve(c->name, c->kind, "$.x");
          ADD_FAILURE() << c->kind << " " << c->name << " resolved without " << p;
        } catch (const InputError& e) {
          EXPECT_EQ(std::string(e.what()).rfind("$.x.params." + p.get<std::string>() + ": ", 0), 0u) << e.what();
        }
      }
      kinds.insert(c->kind);
      continue;
    }
    const ComponentRef ref = r.resolve(c->name, c->kind, "$");
    EXPECT_NE(r.build(ref, c->kind), nullptr) << c->kind << " " << c->name;
    EXPECT_NE(r.interface_of(c->name, c->kind), nullptr) << c->name;
    if (c->kind == "transform2d") EXPECT_TRUE(c->extra.contains("level")) << c->name;
    kinds.insert(c->kind);
  }
  // The kinds the built-in registry has (tests/test_registry_suite.cpp's list of names checks the rest).
  EXPECT_EQ(kinds,
            (std::set<std::string>{"classifier", "classifier3d", "dataset-places", "dataset2d", "dataset3d",
                                   "descriptor2d", "descriptor3d", "detector2d", "detector3d", "edge2d", "edgeset2d",
                                   "global3d", "normals3d", "scanset3d", "task", "transform2d", "transform3d"}));
}

// Asking for the wrong interface of a kind is a sentence, at suite time and at build time.
TEST(Registry, WrongInterfaceIsASentence) {
  const Registry& r = builtin_registry();
  try {
    r.require<PolygonClassifier>("mrf.alpha-expansion", "$.tasks[0].classifier");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "$.tasks[0].classifier: mrf.alpha-expansion is a label smoother, not a polygon classifier");
  }
  try {
    r.create<ObjectClassifier>(r.resolve("knn-codebook", "classifier3d", "$"));
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "knn-codebook is a polygon classifier, not an object classifier");
  }
}

std::string suite_error(const std::string& text) {
  try {
    parse_suite(text, "s.json", builtin_registry());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kGood = R"({"name": "t", "tasks": [{"task": "repeatability2d",
  "detectors": ["harris", {"name": "fast.opencv", "params": {"threshold": 30}}],
  "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 160, "height": 120}},
  "transforms": [{"name": "rotation", "levels": [10, 20]}]}]})";

TEST(Suite, ValidSuiteParsesAndCountsCases) {
  const Suite s = parse_suite(kGood, "s.json", builtin_registry());
  EXPECT_EQ(s.case_count(), 2u * 1u * 2u);
  EXPECT_EQ(s.hash.rfind("fnv1a64:", 0), 0u);
  EXPECT_EQ(parse_suite(kGood, "s.json", builtin_registry()).hash, s.hash);
}

TEST(Suite, EmbeddedDefaultSuiteIsValid) {
  const Suite s = default_suite(builtin_registry());
  EXPECT_GT(s.case_count(), 100u);
}

struct BadCase {
  std::string name, text;
  std::vector<std::string> expect;  // substrings of the one-line message
};
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }


class BadSuite : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadSuite, FailsWithAMessageNamingThePath) {
  const std::string msg = suite_error(GetParam().text);
  ASSERT_FALSE(msg.empty()) << "accepted: " << GetParam().text;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  EXPECT_EQ(msg.rfind("s.json: ", 0), 0u) << msg;
  for (const auto& e : GetParam().expect) EXPECT_NE(msg.find(e), std::string::npos) << "'" << e << "' not in: " << msg;
}

std::string with(const std::string& from, const std::string& to) {
  std::string s = kGood;
  const auto p = s.find(from);
  if (p == std::string::npos) throw std::logic_error("fixture lacks " + from);
  return s.replace(p, from.size(), to);
}

INSTANTIATE_TEST_SUITE_P(
    Paths, BadSuite,
    ::testing::Values(
        BadCase{"malformed", R"({"tasks": [ {"task": "repeatability2d",, }]})", {"malformed JSON", "line 1, column"}},
        BadCase{"unknown_detector",
                with("\"harris\"", "\"haris\""),
                {"$.tasks[0].detectors[0]", "unknown detector2d 'haris'", "closest: harris"}},
        BadCase{"unknown_param",
                with("\"threshold\": 30", "\"treshold\": 30"),
                {"$.tasks[0].detectors[1].params.treshold", "unknown parameter", "closest: threshold"}},
        BadCase{"wrong_type",
                with("\"threshold\": 30", "\"threshold\": \"30\""),
                {"$.tasks[0].detectors[1].params.threshold", "expected int"}},
        BadCase{"fractional_int", with("\"threshold\": 30", "\"threshold\": 30.5"), {"expected int"}},
        BadCase{"out_of_range",
                with("\"threshold\": 30", "\"threshold\": 300"),
                {"$.tasks[0].detectors[1].params.threshold", "out of range [1, 255]"}},
        BadCase{"level_out_of_range",
                with("[10, 20]", "[10, 200]"),
                {"$.tasks[0].transforms[0].levels[1]", "out of range [-180, 180]"}},
        BadCase{"unknown_transform",
                with("\"rotation\"", "\"rotate\""),
                {"$.tasks[0].transforms[0].name", "closest: rotation"}},
        BadCase{"unknown_task",
                with("\"repeatability2d\"", "\"repeatability\""),
                {"$.tasks[0].task", "closest: repeatability2d"}},
        BadCase{"unknown_task_key",
                with("\"detectors\"", "\"detector\""),
                {"$.tasks[0].detector", "closest: detectors"}},
        BadCase{"unknown_top_key", with("\"name\": \"t\"", "\"nme\": \"t\""), {"$.nme", "closest: name"}},
        BadCase{"bad_option",
                with("\"detectors\"", "\"options\": {\"overlap_threshold\": 2}, \"detectors\""),
                {"$.tasks[0].options.overlap_threshold", "out of range"}},
        BadCase{"detector_as_transform", with("\"rotation\"", "\"harris\""), {"'harris' is a detector2d"}},
        BadCase{"no_tasks", R"({"tasks": []})", {"$.tasks", "non-empty"}},
        BadCase{"duplicate_detector", with("\"harris\",", "\"harris\", \"harris\","), {"listed twice"}},
        BadCase{"bad_seed", with("\"name\": \"t\"", "\"seed\": -4"), {"$.seed"}},
        BadCase{"conflicting_params",
                with("\"harris\"", "{\"name\": \"harris\", \"params\": {\"top_n\": 5}}"),
                {"$.tasks[0].detectors[0].params.top_n", "only applies"}}),
    [](const auto& info) { return info.param.name; });

TEST(Suite, DuplicateLabelsAreRejected) {
  const std::string t = R"({"task": "repeatability2d", "detectors": ["harris"], "dataset": "graffiti"})";
  const std::string msg = suite_error("{\"tasks\": [" + t + "," + t + "]}");
  EXPECT_NE(msg.find("$.tasks[1].label"), std::string::npos) << msg;
}

// ---- the command line ----

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(Cli, ValidateExitCodes) {
  std::string out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " validate " + write_temp("good.json", kGood), &out), 0) << out;
  EXPECT_NE(out.find("4 case(s)"), std::string::npos) << out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " validate " + write_temp("bad.json", with("\"harris\"", "\"haris\"")),
                              &out),
            2);
  EXPECT_NE(out.find("unknown detector2d 'haris'"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " validate /nonexistent/suite.json", &out), 2);
  EXPECT_NE(out.find("/nonexistent/suite.json"), std::string::npos) << out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " run --bogus-flag", &out), 2) << out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " run --threads -3", &out), 2) << out;
}

TEST(Cli, BadSuiteWritesNoReport) {
  const std::string report = ::testing::TempDir() + "never.json";
  std::remove(report.c_str());
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " run " + write_temp("bad2.json", "{\"tasks\": 3}") + " --out " + report),
            2);
  std::ifstream in(report);
  EXPECT_FALSE(in.good());
}

TEST(Cli, ListJsonDescribesEveryParameter) {
  std::string out;
  ASSERT_EQ(fbtest::run_shell(fbtest::cli() + " list --json", &out), 0);
  const json j = json::parse(out);
  bool found = false;
  for (const auto& c : j["components"])
    if (c["name"] == "harris") {
      found = true;
      EXPECT_EQ(c["kind"], "detector2d");
      for (const auto& p : c["params"]) {
        EXPECT_TRUE(p.contains("type"));
        EXPECT_TRUE(p.contains("default"));
        EXPECT_TRUE(p.contains("doc"));
      }
    }
  EXPECT_TRUE(found);
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " list --kind nosuchkind", &out), 2);
}

TEST(Cli, RunWritesAReportAndSummary) {
  const std::string report = ::testing::TempDir() + "cli-report.json";
  std::string out;
  ASSERT_EQ(fbtest::run_shell(fbtest::cli() + " run " + write_temp("run.json", kGood) + " --out " + report +
                                  " --threads 2 --repetitions 2 --seed 9",
                              &out),
            0)
      << out;
  EXPECT_NE(out.find("harris"), std::string::npos) << out;
  std::ifstream in(report);
  const json j = json::parse(in);
  EXPECT_EQ(j["provenance"]["seed"], 9);
  EXPECT_EQ(j["provenance"]["repetitions"], 2);
  EXPECT_EQ(j["records"].size(), 4u);
}

}  // namespace

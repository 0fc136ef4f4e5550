// The registry and suite validation: the registered names, every component
// buildable from its defaults, and each bad-input path failing before anything
// runs with one message that names the JSON path. Also the CLI's exit codes.
#include <gtest/gtest.h>

#include <map>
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
#include "test_parts.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

// The names of a build with every optional part; fbtest::built_only takes out
// those of the parts this build lacks.
TEST(Registry, RegisteredNames) {
  const Registry& r = builtin_registry();
  EXPECT_EQ(r.names("detector2d"),
            fbtest::built_only("detector2d",
                               {"akaze.opencv", "brisk.opencv", "command", "fast.opencv", "features.file", "harris",
                                "harris-affine", "harris-laplace", "harris.opencv", "hessian-affine", "hessian-laplace",
                                "mser.opencv", "orb.opencv", "sift.opencv"}));
  EXPECT_EQ(r.names("descriptor2d"), fbtest::built_only("descriptor2d", {"brisk.opencv", "command", "features.file",
                                                                         "orb.opencv", "sift.opencv", "ssd", "zncc"}));
  EXPECT_EQ(r.names("transform2d"),
            fbtest::built_only("transform2d", {"blur", "illumination", "illumination-gradient", "jpeg", "noise",
                                               "rotation", "scale", "translation", "viewpoint"}));
  EXPECT_EQ(r.names("dataset2d"), fbtest::built_only("dataset2d", {"graffiti", "homography-sequences", "opencv-doc",
                                                                   "stereo-pairs", "synthetic2d"}));
  EXPECT_EQ(r.names("task"), fbtest::built_only("task", {"classification3d", "edges2d", "matching2d", "matching3d",
                                                         "patches2d", "places", "recognition3d", "repeatability2d",
                                                         "repeatability3d", "retrieval2d"}));
  EXPECT_EQ(r.names("dataset3d"), fbtest::built_only("dataset3d", {"fragments-3dmatch", "opencv-doc-3d", "shapes3d"}));
  EXPECT_EQ(r.names("transform3d"),
            fbtest::built_only("transform3d", {"decimate", "noise3d", "outliers", "partial-view", "rigid", "voxel"}));
  EXPECT_EQ(r.names("normals3d"), fbtest::built_only("normals3d", {"normals.pcl"}));
  EXPECT_EQ(r.names("detector3d"),
            fbtest::built_only("detector3d", {"command", "features.file", "harris3d.pcl", "iss3d.pcl", "sift3d.pcl"}));
  EXPECT_EQ(r.names("descriptor3d"),
            fbtest::built_only("descriptor3d", {"command", "features.file", "fpfh.pcl", "lsh", "pfh.pcl", "shot.pcl"}));
  EXPECT_EQ(r.names("global3d"), fbtest::built_only("global3d", {"vfh.pcl"}));
  EXPECT_EQ(r.names("edge2d"),
            fbtest::built_only("edge2d", {"canny.opencv", "cumani", "log", "sobel-color", "sobel.opencv"}));
  EXPECT_EQ(r.names("edgeset2d"), fbtest::built_only("edgeset2d", {"synthetic-edges"}));
  EXPECT_EQ(r.names("dataset-places"), fbtest::built_only("dataset-places", {"synthetic-places"}));
  EXPECT_EQ(r.names("classifier"),
            fbtest::built_only("classifier", {"descriptor-voting", "hmm", "place-votes", "vocabulary-index"}));
  EXPECT_EQ(r.names("classifier3d"), fbtest::built_only("classifier3d", {"cgal.random-forest", "knn-codebook",
                                                                         "mrf.alpha-expansion", "object-features"}));
  EXPECT_EQ(r.names("scanset3d"), fbtest::built_only("scanset3d", {"labelled-cloud", "simulated-scans"}));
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
  std::set<std::string> expected = {"classifier",   "classifier3d", "dataset-places", "dataset2d",  "dataset3d",
                                    "descriptor2d", "descriptor3d", "detector2d",     "detector3d", "edge2d",
                                    "edgeset2d",    "global3d",     "normals3d",      "scanset3d",  "task",
                                    "transform2d",  "transform3d"};
  // Kinds whose every component belongs to a part not built (detector3d and
  // descriptor3d keep features.file and command, which need no library;
  // scanset3d keeps labelled-cloud, which reads clouds from disk without CGAL).
  if (!FB_BUILT(PCL))
    for (const char* k : {"normals3d", "global3d"}) expected.erase(k);
  EXPECT_EQ(kinds, expected);
}

// The optional parts' tables (each folder's register.cpp) against what the
// build registers. With a part: each of its entries is registered, and every
// component wrapping the part's library (origin "pcl", "cgal") is in its
// table. Without it: none is registered, and naming one is an InputError
// saying which option builds it, not "unknown".
TEST(OptionalParts, TablesMatchTheRegistrations) {
  const Registry& r = builtin_registry();
  std::map<std::pair<std::string, std::string>, std::string> listed;  // (kind, name) -> part
  size_t built = 0, not_built = 0;
  for (const auto& c : builtin_optional_components()) {
    EXPECT_TRUE(listed.emplace(std::make_pair(c.kind, c.name), c.part).second)
        << "listed twice: " << c.kind << " " << c.name;
    std::string option;
    for (const auto& p : kOptionalParts)
      if (std::string(c.part) == p.name) option = p.option;
    ASSERT_FALSE(option.empty()) << c.part;
    if (fbtest::part_built(c.part)) {
      ++built;
      EXPECT_NE(r.find(c.name, c.kind), nullptr)
          << c.kind << " " << c.name << " (part " << c.part << ") is not registered";
      EXPECT_EQ(r.not_built_option(c.name, c.kind), "");
    } else {
      ++not_built;
      EXPECT_EQ(r.find(c.name, c.kind), nullptr) << c.kind << " " << c.name;
      EXPECT_EQ(r.not_built_option(c.name, c.kind), option);
      try {
        r.resolve(json{{"name", c.name}}, c.kind, "$.x");
        ADD_FAILURE() << c.name << " resolved";
      } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "$.x.name: '" + std::string(c.name) + "' needs featbench built with " + option + "=ON");
      }
    }
  }
  // PCL: 3 keypoint detectors, normals, 3 local and 1 global descriptor; CGAL:
  // simulated-scans (native, but its ray casting is CGAL's) and cgal.random-forest.
  EXPECT_EQ(built + not_built, 10u);
  for (const auto* c : r.list())
    if (c->origin == "pcl" || c->origin == "cgal") {
      const auto it = listed.find({c->kind, c->name});
      if (it == listed.end())
        ADD_FAILURE() << c->kind << " " << c->name << " (origin " << c->origin
                      << ") is missing from its folder's optional_*() table";
      else EXPECT_EQ(it->second, c->origin) << c->kind << " " << c->name;
    }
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

// "requires" (README: Build options): a task that needs a part this build
// lacks is skipped (not resolved, so its components may be absent), listed in
// Suite::skipped; with the part it is planned as if the key were absent.
std::string requires_suite(const std::string& with_pcl, const std::string& with_both) {
  const std::string task = R"("task": "repeatability2d", "detectors": ["harris"],
    "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 160, "height": 120}},
    "transforms": [{"name": "rotation", "levels": [10]}]})";
  return R"({"name": "req", "repetitions": 1, "tasks": [{"label": "always", )" + task + R"(, {"label": "with-pcl", )" +
         with_pcl + task + R"(, {"label": "with-both", )" + with_both + task + "]}";
}

TEST(Suite, RequiresSkipsTasksOfPartsNotBuilt) {
  const Suite s = parse_suite(requires_suite(R"("requires": ["pcl"], )", R"("requires": ["cgal", "pcl"], )"), "s.json",
                              builtin_registry());
  std::vector<std::string> planned, skipped, expect_planned = {"always"}, expect_skipped;
  (FB_BUILT(PCL) ? expect_planned : expect_skipped).push_back("with-pcl");
  (FB_BUILT(PCL) && FB_BUILT(CGAL) ? expect_planned : expect_skipped).push_back("with-both");
  for (const auto& t : s.tasks) {
    planned.push_back(t.label);
    EXPECT_EQ(s.spec["tasks"][t.index]["label"], t.label);
  }
  for (const auto& k : s.skipped) {
    skipped.push_back(k.label);
    EXPECT_EQ(s.spec["tasks"][k.index]["label"], k.label);
    EXPECT_EQ(k.task, "repeatability2d");
  }
  EXPECT_EQ(planned, expect_planned);
  EXPECT_EQ(skipped, expect_skipped);
  if (!FB_BUILT(PCL) && !FB_BUILT(CGAL)) {
    ASSERT_EQ(s.skipped.size(), 2u);
    EXPECT_EQ(s.skipped[1].missing, (std::vector<std::string>{"cgal", "pcl"}));
    EXPECT_EQ(s.skipped[1].reason,
              "requires cgal: featbench was built with FEATBENCH_WITH_CGAL=OFF; requires pcl: featbench was built with "
              "FEATBENCH_WITH_PCL=OFF");
    EXPECT_EQ(s.skipped_lines()[0],
              "s.json: $.tasks[1] (repeatability2d 'with-pcl') skipped: requires pcl: featbench was built with "
              "FEATBENCH_WITH_PCL=OFF");
  }
  // An empty list requires nothing.
  EXPECT_TRUE(parse_suite(requires_suite(R"("requires": [], )", ""), "s.json", builtin_registry()).skipped.empty());
  EXPECT_EQ(suite_error(requires_suite(R"("requires": ["vtk"], )", "")),
            "s.json: $.tasks[1].requires[0]: unknown part \"vtk\" (one of: pcl, cgal)");
  EXPECT_EQ(suite_error(requires_suite(R"("requires": "pcl", )", "")),
            "s.json: $.tasks[1].requires: expected an array of parts (pcl, cgal), got \"pcl\"");
  // A suite of which nothing would run is refused.
  const std::string only = R"({"tasks": [{"task": "repeatability2d", "requires": ["pcl"], "detectors": ["harris"],
    "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 160, "height": 120}},
    "transforms": [{"name": "rotation", "levels": [10]}]}]})";
  if (FB_BUILT(PCL)) EXPECT_EQ(suite_error(only), "");
  else
    EXPECT_EQ(suite_error(only),
              "s.json: $.tasks: every task is skipped (requires pcl: featbench was built with FEATBENCH_WITH_PCL=OFF)");
}

// The CLI prints one line per skipped task on stderr; the report lists them
// in suite.skipped_tasks and has no record of theirs.
TEST(Cli, RunListsSkippedTasksInTheReport) {
  const std::string report = ::testing::TempDir() + "cli-skipped.json";
  std::string out;
  ASSERT_EQ(fbtest::run_shell(fbtest::cli() + " run " +
                                  write_temp("req.json", requires_suite(R"("requires": ["pcl"], )",
                                                                        R"("requires": ["cgal", "pcl"], )")) +
                                  " --quiet --out " + report,
                              &out),
            0)
      << out;
  const size_t expect = (FB_BUILT(PCL) ? 0 : 1) + (FB_BUILT(PCL) && FB_BUILT(CGAL) ? 0 : 1);
  size_t lines = 0;
  for (size_t p = out.find(") skipped: requires "); p != std::string::npos; p = out.find(") skipped: requires ", p + 1))
    ++lines;
  EXPECT_EQ(lines, expect) << out;
  EXPECT_EQ(static_cast<size_t>(std::count(out.begin(), out.end(), '\n')), expect) << out;
  std::ifstream in(report);
  const json j = json::parse(in);
  ASSERT_TRUE(j["suite"]["skipped_tasks"].is_array());
  EXPECT_EQ(j["suite"]["skipped_tasks"].size(), expect);
  for (const auto& k : j["suite"]["skipped_tasks"]) EXPECT_NE(k["label"], "always");
  std::set<std::string> labels;
  for (const auto& r : j["records"]) labels.insert(r["label"].get<std::string>());
  EXPECT_EQ(labels.size(), 3 - expect);
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " validate " + write_temp("req2.json", requires_suite("", "")), &out), 0);
}

// A suite naming a component of a part not built: one line saying which
// option builds it, exit 2 (with the part: valid). The same for the MRF's CGAL solvers.
TEST(OptionalParts, NamingAComponentOfAPartNotBuiltIsOneLine) {
  const std::string suite = write_temp("needs-pcl.json", R"({"tasks": [{"task": "repeatability3d",
    "detectors": ["iss3d.pcl"], "dataset": {"name": "shapes3d", "params": {"shapes": "box", "points": 500}},
    "transforms": [{"name": "rigid", "levels": [30]}]}]})");
  std::string out;
  const int rc = fbtest::run_shell(fbtest::cli() + " validate " + suite, &out);
  if (FB_BUILT(PCL)) {
    EXPECT_EQ(rc, 0) << out;
  } else {
    EXPECT_EQ(rc, 2) << out;
    EXPECT_EQ(out, "featbench: error: " + suite +
                       ": $.tasks[0].detectors[0]: 'iss3d.pcl' needs featbench built with FEATBENCH_WITH_PCL=ON\n");
  }
  const Registry& r = builtin_registry();
  for (const char* solver : {"cgal", "cgal-csr"}) {
    const json ref = {{"name", "mrf.alpha-expansion"}, {"params", {{"solver", solver}}}};
    if (FB_BUILT(CGAL)) {
      EXPECT_NO_THROW(r.resolve(ref, "classifier3d", "$.s"));
    } else {
      try {
        r.resolve(ref, "classifier3d", "$.s");
        ADD_FAILURE() << solver << " accepted";
      } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()),
                  std::string("$.s.params.solver: '") + solver + "' needs featbench built with FEATBENCH_WITH_CGAL=ON");
      }
    }
  }
}

}  // namespace

// Reports are untrusted input (README: "Untrusted reports"): they travel between
// people and CI jobs, and rendering or comparing one must never run a command,
// inject markup, write outside the output folder or crash. Every report that
// table, plot, html and compare read is checked against reports/report.schema.json
// first; a bad one is one line "featbench: error: FILE: $.json.path: ..." and exit 2.
//
// The payloads below are those of featbench issue 19: a label with a newline
// followed by a gnuplot command ran that command through `featbench plot` (and
// `featbench html`); Markdown tables passed <img onerror>, <script> and
// [x](javascript:) through; CSV kept =HYPERLINK(...); a mistyped record gave
// nlohmann's "internal error".
#include <gtest/gtest.h>

#include <dirent.h>
#include <sys/stat.h>

#include <fstream>
#include <functional>
#include <regex>
#include <set>
#include <sstream>

#include "harness/app/builtin.hpp"
#include "harness/core/errors.hpp"
#include "harness/app/runner.hpp"
#include "reports/compare.hpp"
#include "reports/plot.hpp"
#include "reports/report.hpp"
#include "reports/report_check.hpp"
#include "reports/table.hpp"
#include "test_parts.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

std::string data(const std::string& name) { return std::string(FB_TEST_DATA) + "/" + name; }

using fbtest::slurp;

bool exists(const std::string& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0;
}

std::vector<std::string> list_dir(const std::string& dir) {
  std::vector<std::string> out;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d))
      if (std::string(e->d_name) != "." && std::string(e->d_name) != "..") out.push_back(e->d_name);
    ::closedir(d);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// A fresh empty folder under the test temp dir.
std::string fresh_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "fb-untrusted-" + name;
  EXPECT_EQ(fbtest::run_shell("rm -rf '" + d + "' && mkdir -p '" + d + "'"), 0);
  return d;
}

std::string write_json(const std::string& path, const json& j) {
  std::ofstream(path) << j.dump(1);
  return path;
}

const json& small() {
  static const json r = read_report(data("small-report.json"));
  return r;
}

size_t count_of(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string l;
  while (std::getline(ss, l)) out.push_back(l);
  return out;
}

bool gnuplot() { return gnuplot_available(); }

// ---------------------------------------------------------------------------
// The schema against real reports, and the checker's messages.

TEST(UntrustedReports, SchemaUsesOnlyTheKeywordsTheCheckerWords) {
  // valijson implements draft 7; the messages are worded from these keywords
  // (reports/report_check.cpp: violation). A new keyword must be added there.
  const std::set<std::string> keywords = {"$schema", "$id",         "$defs",      "$ref",
                                          "title",   "description", "type",       "const",
                                          "enum",    "required",    "properties", "additionalProperties",
                                          "items",   "pattern",     "minimum"};
  const json schema = json::parse(report_schema_text());
  EXPECT_EQ(schema, json::parse(slurp(std::string(FB_SOURCE_DIR) + "/reports/report.schema.json")))
      << "the embedded schema is stale: re-run cmake";
  std::function<void(const json&, const std::string&)> walk = [&](const json& s, const std::string& at) {
    if (!s.is_object()) return;
    for (auto it = s.begin(); it != s.end(); ++it) {
      EXPECT_TRUE(keywords.count(it.key())) << at << ": keyword " << it.key();
      if (it.key() == "properties" || it.key() == "$defs")
        for (auto p = it->begin(); p != it->end(); ++p) walk(*p, at + "/" + it.key() + "/" + p.key());
      else if (it.key() == "items" || it.key() == "additionalProperties") walk(*it, at + "/" + it.key());
    }
  };
  walk(schema, "#");
}

TEST(UntrustedReports, RealReportsSatisfyTheSchema) {
  const std::string root = FB_SOURCE_DIR;
  // The handwritten test report, and the committed CI baseline (featbench run suites/ci.json).
  EXPECT_NO_THROW(read_report(data("small-report.json")));
  EXPECT_NO_THROW(read_report(root + "/suites/ci-baseline.json"));
  EXPECT_NO_THROW(load_comparable(root + "/suites/ci-baseline.json"));
  // Tasks the CI suite lacks, small: places records have no "transform",
  // recognition3d and edges2d have their own shapes.
  const char* suite = R"({"name": "schema", "seed": 1, "repetitions": 1, "tasks": [
    {"task": "recognition3d", "label": "rec", "requires": ["pcl"], "descriptors": ["vfh.pcl"],
     "dataset": {"name": "shapes3d", "params": {"shapes": "sphere,box", "points": 500}}, "options": {"views": 4}},
    {"task": "edges2d", "label": "edges", "detectors": ["canny.opencv"],
     "dataset": {"name": "synthetic-edges", "params": {"count": 1}}, "transforms": [{"name": "noise", "levels": [8]}]},
    {"task": "places", "label": "places", "recognizers": ["place-votes"], "filters": ["hmm"],
     "dataset": {"name": "synthetic-places", "params": {"places": 3, "test_routes": 1, "route_length": 10, "training_routes": 0}}}]})";
  Suite s = parse_suite(suite, "schema.json", builtin_registry());
  RunSettings rs;
  rs.seed = s.seed;
  rs.repetitions = 1;
  rs.threads = 1;
  json report = run_suite(s, rs, false).report;
  sanitise_non_finite(report);
  std::set<std::string> tasks;
  for (const auto& r : report["records"]) tasks.insert(r["task"].get<std::string>());
  std::set<std::string> expect = {"recognition3d", "edges2d", "places"};
  if (!FB_BUILT(PCL)) expect.erase("recognition3d");
  EXPECT_EQ(tasks, expect);
  EXPECT_NO_THROW(validate_report(report, "run.json"));
}

// A mutation of the small report and the one line it must give.
struct BadCase {
  std::function<void(json&)> mutate;
  std::string message;  // after "FILE: "
};

std::vector<BadCase> bad_cases() {
  return {
      {[](json& j) { j["records"][3]["metrics"]["repeatability"] = "x"; },
       R"($.records[3].metrics.repeatability: expected a number or null, got "x")"},
      {[](json& j) { j["records"][1]["components"]["detector"] = 5; },
       "$.records[1].components.detector: expected an object, got 5"},
      {[](json& j) { j["records"][1]["components"]["detector"]["name"] = json::array(); },
       "$.records[1].components.detector.name: expected a string, got an array"},
      {[](json& j) { j["records"][2]["timing"]["detect_b"] = "fast"; },
       R"($.records[2].timing.detect_b: expected an object, got "fast")"},
      {[](json& j) { j["records"][2]["timing"]["detect_b"]["wall_ms"]["median"] = "1"; },
       R"($.records[2].timing.detect_b.wall_ms.median: expected a number, got "1")"},
      {[](json& j) { j["records"][0]["transform"]["level"] = "20"; },
       R"($.records[0].transform.level: expected a number or null, got "20")"},
      {[](json& j) { j["records"][12].erase("error"); }, R"($.records[12]: missing required key "error")"},
      {[](json& j) { j["records"][4]["status"] = "weird"; },
       R"($.records[4].status: expected one of "ok", "failed", got "weird")"},
      {[](json& j) { j["records"][5]["dataset"]["item"] = 3; }, "$.records[5].dataset.item: expected a string, got 3"},
      {[](json& j) { j["records"][13]["curves"]["recall_vs_1-precision"]["x"] = "abc"; },
       R"($.records[13].curves["recall_vs_1-precision"].x: expected an array, got "abc")"},
      {[](json& j) { j["records"][15]["confusion"]["matrix"][1][2] = "4"; },
       R"($.records[15].confusion.matrix[1][2]: expected a number, got "4")"},
      {[](json& j) { j["suite"]["tasks"][0]["headline_metrics"][0] = 1; },
       "$.suite.tasks[0].headline_metrics[0]: expected a string, got 1"},
      {[](json& j) { j["summary"]["cases"] = "16"; }, R"($.summary.cases: expected an integer, got "16")"},
      {[](json& j) { j["records"][7] = 7; }, "$.records[7]: expected an object, got 7"},
      {[](json& j) { j["records"] = json::object(); }, "$.records: expected an array, got an object"},
      {[](json& j) { j["records"][0]["metrics"]["a\nb"] = "\n"; },
       R"($.records[0].metrics["a\nb"]: expected a number or null, got "\n")"},
      {[](json& j) { j.erase("tool"); }, R"($: missing required key "tool")"},
      {[](json& j) { j["suite"]["hash"] = "md5:1"; },
       R"($.suite.hash: expected a string matching "^fnv1a64:[0-9a-f]{16}$", got "md5:1")"},
      // replaced by 100000 nested arrays in the file (write_report)
      {[](json& j) { j["provenance"]["extra"] = "@DEEP@"; }, "nests deeper than 64 levels (not a featbench report)"},
  };
}

std::string write_report(const std::string& path, const json& j) {
  std::string text = j.dump(1);
  if (const auto p = text.find("\"@DEEP@\""); p != std::string::npos)
    text.replace(p, 8, std::string(100000, '[') + std::string(100000, ']'));
  std::ofstream(path) << text;
  return path;
}

TEST(UntrustedReports, EveryMistypedFieldIsOneLineNamingThePath) {
  const std::string dir = fresh_dir("bad");
  int k = 0;
  for (const auto& c : bad_cases()) {
    json j = small();
    c.mutate(j);
    const std::string path = write_report(dir + "/bad" + std::to_string(k++) + ".json", j);
    try {
      read_report(path);
      ADD_FAILURE() << "accepted: " << c.message;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), path + ": " + c.message);
    }
    try {
      load_comparable(path);
      ADD_FAILURE() << "compare accepted: " << c.message;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), path + ": " + c.message);
    }
  }
}

// Each command that reads a report, through the CLI: exit 2, one line, the path.
TEST(UntrustedReports, EveryCommandRefusesAMistypedRecordWithExitTwo) {
  const std::string dir = fresh_dir("cli");
  const std::string good = write_json(dir + "/good.json", small());
  // metrics, components and timing mistyped; a failed record without "error".
  const std::vector<BadCase> cases = {bad_cases()[0], bad_cases()[1], bad_cases()[3], bad_cases()[6]};
  int k = 0;
  for (const auto& c : cases) {
    json j = small();
    c.mutate(j);
    const std::string path = write_report(dir + "/r" + std::to_string(k++) + ".json", j);
    const std::string want = "featbench: error: " + path + ": " + c.message + "\n";
    for (const std::string& cmd :
         {"table " + path, "table --confusion " + path, "plot " + path + " --out " + dir + "/fig",
          "html " + path + " --out " + dir + "/r.html",
          k % 2 ? "compare " + good + " " + path : "compare " + path + " " + good}) {
      std::string out;
      EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " " + cmd, &out), 2) << cmd << "\n" << out;
      EXPECT_EQ(out, want) << cmd;
    }
  }
  EXPECT_FALSE(exists(dir + "/fig"));
  EXPECT_FALSE(exists(dir + "/r.html"));
}

// Optional keys are optional: a record without "transform" (places has none)
// and a failed record with a null error render everywhere.
TEST(UntrustedReports, OptionalKeysAreReadSafely) {
  json j = small();
  j["records"][12]["error"] = nullptr;
  j["records"][15].erase("transform");
  j["records"][14].erase("curves");
  const std::string dir = fresh_dir("optional");
  const std::string path = write_json(dir + "/r.json", j);
  std::string out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " table " + path, &out), 0) << out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " table --confusion " + path, &out), 0) << out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " html --no-plots " + path + " --out " + dir + "/r.html", &out), 0)
      << out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " compare " + path + " " + path, &out), 0) << out;
  if (gnuplot())
    EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " plot " + path + " --out " + dir + "/fig", &out), 0) << out;
}

json gbench_doc() {
  return json::parse(R"({"context": {"executable": "featbench_bench", "date": "2026-01-01"}, "benchmarks": [
    {"name": "BM_A", "run_name": "BM_A", "run_type": "iteration", "real_time": 1.0, "cpu_time": 1.0, "time_unit": "ms"},
    {"name": "BM_A_mean", "run_name": "BM_A", "run_type": "aggregate", "aggregate_name": "mean", "real_time": 1.0,
     "cpu_time": 1.0, "time_unit": "ms"}]})");
}

TEST(UntrustedReports, GoogleBenchmarkFilesAreCheckedToo) {
  const std::string dir = fresh_dir("gbench");
  const std::string good = write_json(dir + "/good.json", gbench_doc());
  std::string out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " compare " + good + " " + good, &out), 0) << out;
  const std::vector<BadCase> cases = {
      {[](json& j) { j["benchmarks"][0]["real_time"] = "x"; },
       R"($.benchmarks[0].real_time: expected a number, got "x")"},
      {[](json& j) { j["benchmarks"][0].erase("cpu_time"); }, R"($.benchmarks[0]: missing required key "cpu_time")"},
      {[](json& j) { j["benchmarks"][0]["error_occurred"] = "yes"; },
       R"($.benchmarks[0].error_occurred: expected true or false, got "yes")"},
      {[](json& j) { j["benchmarks"][1]["time_unit"] = "fortnight"; },
       R"($.benchmarks[1].time_unit: expected one of "ns", "us", "ms", "s", got "fortnight")"},
      {[](json& j) { j["benchmarks"][1] = 3; }, "$.benchmarks[1]: expected an object, got 3"},
      {[](json& j) { j["benchmarks"][0]["name"] = 3; }, "$.benchmarks[0].name: expected a string, got 3"},
      {[](json& j) { j["context"] = "ctx"; }, R"($.context: expected an object, got "ctx")"},
      {[](json& j) { j["benchmarks"] = 1; }, "$.benchmarks: expected an array, got 1"},
  };
  int k = 0;
  for (const auto& c : cases) {
    json j = gbench_doc();
    c.mutate(j);
    const std::string path = write_json(dir + "/b" + std::to_string(k++) + ".json", j);
    EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " compare " + good + " " + path, &out), 2) << out;
    EXPECT_EQ(out, "featbench: error: " + path + ": " + c.message + "\n");
  }
  // A malformed file: nlohmann's text without its exception prefix.
  std::ofstream(dir + "/trunc.json") << "{\"benchmarks\": [";
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " compare " + good + " " + dir + "/trunc.json", &out), 2) << out;
  EXPECT_EQ(out.find("json.exception"), std::string::npos) << out;
  EXPECT_NE(out.find("trunc.json: malformed JSON at line 1, column 17"), std::string::npos) << out;
  // A number past double's range: nlohmann throws out_of_range, not parse_error.
  std::ofstream(dir + "/big.json") << "{\"benchmarks\": [], \"x\": 1e999}";
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " compare " + good + " " + dir + "/big.json", &out), 2) << out;
  EXPECT_EQ(out, "featbench: error: " + dir + "/big.json: malformed JSON: number overflow parsing '1e999'\n");
  std::ofstream(dir + "/big-report.json") << "{\"schema_version\": 1e999}";
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " table " + dir + "/big-report.json", &out), 2) << out;
  EXPECT_NE(out.find("number overflow parsing '1e999'"), std::string::npos) << out;
}

// ---------------------------------------------------------------------------
// Injection payloads.

// The small report with report text replaced by `p(name)`: the syn task's
// label, a component name, the headline metric's name, the transform's name and
// unit, the curve's name and axis label, a timing key.
json with_payloads(const std::function<std::string(const std::string&)>& p) {
  json j = small();
  const std::string label = p("label"), metric = p("metric"), comp = p("component"), tname = p("transform"),
                    unit = p("unit"), curve = p("curve"), xlabel = p("xlabel"), tkey = p("timing");
  for (auto& t : j["suite"]["tasks"])
    if (t["label"] == "syn") {
      t["label"] = label;
      t["headline_metrics"] = {metric};
      t["metrics"][metric] = "higher";
    }
  for (auto& r : j["records"]) {
    if (r["label"] == "syn") {
      r["label"] = label;
      r["case_id"] = p("case") + r["case_id"].get<std::string>();
      if (r["metrics"].contains("repeatability")) {
        r["metrics"][metric] = r["metrics"]["repeatability"];
        r["metrics"].erase("repeatability");
      }
      if (r["components"]["detector"]["name"] == "sift.opencv") r["components"]["detector"]["name"] = comp;
      if (r["transform"]["name"] == "viewpoint") {
        r["transform"]["name"] = tname;
        r["transform"]["unit"] = unit;
      }
      if (r["timing"].contains("detect_b")) {
        r["timing"][tkey] = r["timing"]["detect_b"];
        r["timing"].erase("detect_b");
      }
    }
    if (r.contains("curves")) {
      json c = r["curves"]["recall_vs_1-precision"];
      c["x_label"] = xlabel;
      r["curves"] = {{curve, c}};
      r["components"]["descriptor"]["name"] =
          p("descriptor") + r["components"]["descriptor"]["name"].get<std::string>();
    }
    if (r.contains("confusion")) {
      r["case_id"] = p("confusion-case");
      r["confusion"]["classes"][0] = p("class");
    }
  }
  return j;
}

// gnuplot: a newline ends the command and "system", "!" and "load" run
// commands; backquotes and @macros would substitute. Each payload touches its
// own marker file if any of this reaches gnuplot as code.
std::string gnuplot_payload(const std::string& marker, const std::string& what) {
  const std::string m = marker + "-" + what;
  return "x\nsystem \"touch " + m + "-system\"\n!touch " + m + "-bang\n#' \"q\" `touch " + m + "-bq` @x ''\\'\r" +
         "print system('touch " + m + "-print')\n";
}

TEST(UntrustedReports, PlotRunsNoCommandFromReportText) {
  if (!gnuplot()) GTEST_SKIP() << "gnuplot not installed";
  std::string out;
  {
    // The issue's case: a newline and a command in the task label (main ran it).
    const std::string dir = fresh_dir("gnuplot-label");
    json j = small();
    const std::string label = "x\nsystem \"touch " + dir + "/MARK\"\n#";
    for (auto& t : j["suite"]["tasks"])
      if (t["label"] == "syn") t["label"] = label;
    for (auto& r : j["records"])
      if (r["label"] == "syn") r["label"] = label;
    const std::string path = write_json(dir + "/r.json", j);
    EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " plot " + path + " --out " + dir + "/fig", &out), 0) << out;
    EXPECT_NE(out.find("4 figure(s), 8 file(s)"), std::string::npos) << out;  // 3 and the confusion heatmap
    EXPECT_FALSE(exists(dir + "/MARK"));
  }
  const std::string dir = fresh_dir("gnuplot");
  const std::string marker = dir + "/MARK";
  const json j = with_payloads([&](const std::string& w) { return gnuplot_payload(marker, w); });
  const std::string path = write_json(dir + "/r.json", j);
  ASSERT_EQ(fbtest::run_shell("cd '" + dir + "' && " + fbtest::cli() + " plot " + path + " --out " + dir + "/fig",
                              &out),
            0)
      << out;
  EXPECT_NE(out.find("4 figure(s), 8 file(s)"), std::string::npos) << out;
  ASSERT_EQ(fbtest::run_shell("cd '" + dir + "' && " + fbtest::cli() + " html " + path + " --out " + dir + "/r.html",
                              &out),
            0)
      << out;
  // Nothing ran: no marker anywhere, and only the report, the figures and the page exist.
  EXPECT_EQ(list_dir(dir), (std::vector<std::string>{"fig", "r.html", "r.json"}));
  const auto figs = list_dir(dir + "/fig");
  EXPECT_EQ(figs.size(), 4u * 4u) << ::testing::PrintToString(figs);  // .gp .dat .svg .png
  // The labels are drawn as text, on one line: in the SVG each series' title is
  // the component label with its control characters as spaces, XML-escaped.
  for (const auto& f : figs) {
    if (f.size() < 4 || f.substr(f.size() - 4) != ".svg") continue;
    const std::string svg = slurp(dir + "/fig/" + f);
    EXPECT_NE(svg.find("touch " + marker), std::string::npos) << f << ": the payload is shown as text";
    EXPECT_EQ(svg.find("\ntouch"), std::string::npos) << f;
  }
  for (const auto& f : figs)
    if (f.size() > 3 && f.substr(f.size() - 3) == ".gp")
      for (const auto& l : lines_of(slurp(dir + "/fig/" + f)))
        EXPECT_TRUE(l.rfind("system", 0) != 0 && l.rfind("!", 0) != 0 && l.rfind("print", 0) != 0) << f << ": " << l;
}

TEST(UntrustedReports, FigureFilesStayInTheOutputFolder) {
  if (!gnuplot()) GTEST_SKIP() << "gnuplot not installed";
  const std::string dir = fresh_dir("names");
  json j = small();
  // Stems from labels: "../", "/" and ".." in every position, a leading "-" and
  // ".", one far over NAME_MAX, and two labels that sanitise to the same stem.
  const std::vector<std::string> labels = {"../../escape",        "/tmp/abs/..", "-e", ".hidden",
                                           std::string(600, 'L'), "a/b",         "a_b"};
  json recs = json::array();
  for (size_t k = 0; k < labels.size(); ++k)
    for (size_t i = 0; i < 12; ++i) {  // the syn records
      json r = j["records"][i];
      r["label"] = labels[k];
      r["case_id"] = labels[k] + "/" + r["case_id"].get<std::string>();
      recs.push_back(r);
    }
  j["records"] = recs;
  json tasks = json::array();
  for (const auto& l : labels) {
    json t = j["suite"]["tasks"][0];
    t["label"] = l;
    tasks.push_back(t);
  }
  j["suite"]["tasks"] = tasks;
  const std::string path = write_json(dir + "/r.json", j);
  const auto figs = make_figures(read_report(path), {});
  std::set<std::string> names;
  for (const auto& f : figs) {
    EXPECT_EQ(f.name.find('/'), std::string::npos) << f.name;
    EXPECT_NE(f.name[0], '.');
    EXPECT_NE(f.name[0], '-');
    EXPECT_LE(f.name.size(), 130u);
    EXPECT_TRUE(names.insert(f.name).second) << "two figures named " << f.name;
  }
  EXPECT_EQ(figs.size(), labels.size() * 2);  // repeatability vs viewpoint, time vs input size
  std::string out;
  ASSERT_EQ(fbtest::run_shell("mkdir -p '" + dir + "/a/b' && cd '" + dir + "/a/b' && " + fbtest::cli() + " plot " +
                                  path + " --out out",
                              &out),
            0)
      << out;
  EXPECT_EQ(list_dir(dir), (std::vector<std::string>{"a", "r.json"}));
  EXPECT_EQ(list_dir(dir + "/a"), (std::vector<std::string>{"b"}));
  EXPECT_EQ(list_dir(dir + "/a/b"), (std::vector<std::string>{"out"}));
  EXPECT_EQ(list_dir(dir + "/a/b/out").size(), figs.size() * 4);
  EXPECT_FALSE(exists("/tmp/abs"));
}

// HTML, inline SVG included: the page is the only markup.
TEST(UntrustedReports, HtmlEscapesEveryText) {
  const std::string dir = fresh_dir("html");
  const json j = with_payloads([](const std::string& w) {
    return "<script>alert('" + w + "')</script><img src=x onerror=alert(1)>\"'&--><!--";
  });
  const std::string path = write_json(dir + "/r.json", j);
  std::string out;
  const std::string plots = gnuplot() ? "" : " --no-plots";
  ASSERT_EQ(fbtest::run_shell(fbtest::cli() + " html" + plots + " " + path + " --out " + dir + "/r.html", &out), 0)
      << out;
  const std::string page = slurp(dir + "/r.html");
  // The one script is the page's own (click-to-sort, reports/html.cpp), last in <body>.
  EXPECT_EQ(count_of(page, "<script"), 1u);
  EXPECT_NE(page.find("<script>\n(function () {\n  function key(row, i) {"), std::string::npos);
  EXPECT_EQ(page.find("<script>alert("), std::string::npos);
  EXPECT_EQ(page.find("<img"), std::string::npos);
  EXPECT_EQ(page.find("<!--"), std::string::npos);
  EXPECT_NE(page.find("&lt;script&gt;alert("), std::string::npos);
}

// Markdown (table --format md, compare's summary on stdout and --md-out): no
// raw HTML, no link or image, no extra row or cell.
void expect_inert_markdown(const std::string& text, const std::string& what) {
  // featbench's own tags (compare's folded sections, bold, footnote marks) are
  // the only markup; none comes from the report.
  const std::string md = std::regex_replace(text, std::regex("</?(details|summary|b|sup)( open)?>"), "");
  EXPECT_EQ(md.find('<'), std::string::npos) << what << "\n" << md;
  EXPECT_FALSE(std::regex_search(md, std::regex(R"((^|[^\\])\]\()"))) << what << ": a link target";
  EXPECT_FALSE(std::regex_search(md, std::regex(R"((^|[^\\])\[)"))) << what << ": an unescaped [";
  EXPECT_FALSE(std::regex_search(md, std::regex(R"((^|[^\\])`)"))) << what << ": an unescaped backquote";
  for (const auto& l : lines_of(md))
    // The payload's newline did not end the line: "injected" only ever follows an escaped pipe.
    if (l.find("injected") != std::string::npos)
      EXPECT_NE(l.find(R"(\| injected \| row \|)"), std::string::npos) << what << ": " << l;
}

std::string md_payload(const std::string& w) {
  return "<img src=x onerror=alert(1)> <script>alert(1)</script> [x](javascript:alert(1)) ![i](http://t/" + w +
         ") a|b `c` \\| \n| injected | row |\n&amp;";
}

TEST(UntrustedReports, MarkdownCarriesNoMarkupLinksOrRows) {
  const std::string dir = fresh_dir("md");
  const json j = with_payloads(md_payload);
  const std::string path = write_json(dir + "/r.json", j);
  std::string out;
  ASSERT_EQ(fbtest::run_shell(fbtest::cli() + " table " + path + " --rows component --cols transform@level", &out), 0)
      << out;
  expect_inert_markdown(out, "table");
  const auto lines = lines_of(out);
  ASSERT_EQ(lines.size(), 2u + 3u) << out;  // header, rule, three components
  // Every row has the header's number of cells.
  auto cells = [](const std::string& l) {
    static const std::regex border(R"((^|[^\\])\|)");
    return std::distance(std::sregex_iterator(l.begin(), l.end(), border), std::sregex_iterator());
  };
  for (const auto& l : lines) EXPECT_EQ(cells(l), cells(lines[0])) << l;
  // The text survives, escaped: rendered it reads as written (newlines as spaces).
  EXPECT_NE(out.find("&lt;img src=x onerror=alert(1)&gt; &lt;script&gt;alert(1)&lt;/script&gt; "
                     "\\[x\\](javascript:alert(1))"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find(R"(a\|b \`c\` \\\|  \| injected \| row \| &amp;amp;)"), std::string::npos) << out;
  ASSERT_EQ(fbtest::run_shell(fbtest::cli() + " table --confusion " + path, &out), 0) << out;
  expect_inert_markdown(out, "confusion");
  // compare: a regression on a payload case, on stdout and in --md-out.
  json worse = j;
  for (auto& r : worse["records"])
    if (r["status"] == "ok" && r["metrics"].contains(md_payload("metric"))) r["metrics"][md_payload("metric")] = 0.01;
  worse["suite"]["name"] = md_payload("suite");
  worse["provenance"]["git_commit"] = md_payload("commit");
  worse["records"][12]["error"] = md_payload("error");
  const std::string wpath = write_json(dir + "/w.json", worse);
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " compare " + path + " " + wpath + " --md-out " + dir + "/c.md", &out), 1)
      << out;
  EXPECT_NE(out.find("FAIL"), std::string::npos);
  EXPECT_NE(out.find("regressed"), std::string::npos);
  expect_inert_markdown(out, "compare stdout");
  expect_inert_markdown(slurp(dir + "/c.md"), "compare --md-out");
}

TEST(UntrustedReports, CsvCellsAreNeverFormulas) {
  json j = small();
  const std::vector<std::string> names =
      {"=HYPERLINK(\"http://x\",\"y\")", "+1+2", "-2+3", "@SUM(A1)", "\tx", "a,b\nc"};
  for (size_t i = 0; i < 12; ++i) j["records"][i]["components"]["detector"]["name"] = names[i / 2];
  j["records"][0]["transform"]["level"] = -5;
  j["records"][1]["transform"]["level"] = -5;
  TableOptions t;
  t.metric = "repeatability";
  t.rows = "detector";
  t.cols = "level";
  t.format = "csv";
  const std::string csv = render_pivot(make_pivot(j, t), "csv", 3);
  for (const std::string& want : {"\"'=HYPERLINK(\"\"http://x\"\",\"\"y\"\")\",", "\n'+1+2,", "\n'-2+3,",
                                  "\n'@SUM(A1),", "\n'\tx,", "\n\"a,b\nc\","})
    EXPECT_NE(csv.find(want), std::string::npos) << want << " in\n" << csv;
  EXPECT_EQ(lines_of(csv)[0], "detector \\ level,-5,20,40");  // plain numbers stay numbers
  EXPECT_EQ(csv_escape("-0.25"), "-0.25");
  EXPECT_EQ(csv_escape("-1e-3"), "-1e-3");
  EXPECT_EQ(csv_escape("-inf"), "'-inf");
  EXPECT_EQ(csv_escape("=1"), "'=1");
  EXPECT_EQ(csv_escape("\r=1"), "\"'\r=1\"");
  // ESC (terminal sequences when a table is printed) and the other control
  // characters become spaces in every format; CSV keeps tab, CR and LF (quoted).
  EXPECT_EQ(csv_escape("a\x1b[2J"), "a [2J");
  EXPECT_EQ(html_escape("a\x1b[2J<"), "a [2J&lt;");
  EXPECT_EQ(markdown_escape("a\x1b[2J"), "a \\[2J");
}

TEST(UntrustedReports, LatexHasNoLiveCommand) {
  const json j = with_payloads([](const std::string&) { return "\\input{/etc/passwd}\n\n[5cm]%$#_&^~{}<>|"; });
  TableOptions t;
  t.metric = "\\input{/etc/passwd}\n\n[5cm]%$#_&^~{}<>|";
  t.rows = "component";
  t.cols = "transform@level";
  const std::string tex = render_pivot(make_pivot(j, t), "latex", 3);
  EXPECT_EQ(tex.find("\\input"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\textbackslash{}input\\{/etc/passwd\\}  "
                     "{[}5cm{]}\\%\\$\\#\\_\\&\\textasciicircum{}\\textasciitilde{}\\{\\}"
                     "\\textless{}\\textgreater{}\\textbar{}"),
            std::string::npos)
      << tex;
  EXPECT_EQ(lines_of(tex).size(), 6u + 3u) << tex;  // no blank line, no extra line
  // Several confusion matrices are each named by a comment line: inert too.
  json two = j;
  two["records"][14]["confusion"] = two["records"][15]["confusion"];
  const auto cms = confusions(two, {});
  ASSERT_EQ(cms.size(), 2u);
  const std::string many = render_confusions(cms, "latex", 3);
  EXPECT_EQ(many.find("\\input"), std::string::npos) << many;
  const std::string html = render_confusions(cms, "html", 3);
  EXPECT_NE(html.find(R"(<!-- \input{/etc/passwd}  [5cm]%$#_&amp;^~{}&lt;&gt;| -->)"), std::string::npos) << html;
  EXPECT_EQ(count_of(html, "-->"), 2u);
}

}  // namespace

#pragma once
// Suites: a JSON file naming tasks, each with components, a dataset,
// transforms with levels and metric options. parse_suite validates all of it
// against the registry before anything runs.
#include <memory>
#include <string>
#include <vector>

#include "harness/core/registry.hpp"
#include "harness/tasks/task.hpp"

namespace fb {

struct PlannedTask {
  size_t index = 0;   // position in the suite's "tasks" (spec["tasks"][index])
  std::string task;   // registered task name
  std::string label;  // unique within the suite
  ComponentRef options;
  std::unique_ptr<TaskPlan> plan;
  // From the task's registration (ComponentInfo::extra), copied into the
  // report's suite.tasks[] for compare/table/plot: metric -> "higher" |
  // "lower" | "none", and the headline metrics plotted and tabled by default.
  json metrics = json::object();
  json headline = json::array();
};

// A task of the suite not run because its "requires" names an optional part
// (harness/core/build_options.hpp) this featbench was built without. The
// report lists it in suite.skipped_tasks; run and validate print one line.
struct SkippedTask {
  size_t index = 0;  // position in the suite's "tasks"
  std::string task, label;
  std::vector<std::string> missing;  // the required parts not built ("pcl", "cgal")
  std::string reason;                // "requires pcl: featbench was built with FEATBENCH_WITH_PCL=OFF"
  json to_json() const {
    return json{{"index", index}, {"task", task}, {"label", label}, {"missing", missing}, {"reason", reason}};
  }
};

struct Suite {
  std::string source;  // file name, or "<default>"
  json spec;           // the suite as read
  std::string name;
  std::uint64_t seed = 1;
  int repetitions = 3;
  int seeds = 1;                // "seeds": runs of the whole suite with seed, seed + 1, ... (reports/seeds.hpp)
  double case_timeout_s = 600;  // "case_timeout_s": RunSettings::case_timeout_s
  std::string hash;             // "fnv1a64:<hex>" of the canonical JSON
  std::vector<PlannedTask> tasks;
  std::vector<SkippedTask> skipped;
  // "<source>: $.tasks[i] (task 'label') skipped: <reason>", one per skipped task.
  std::vector<std::string> skipped_lines() const;
  // The plugins loaded for this run (harness/app/plugins.hpp), for provenance.
  json plugins = json::array();
  size_t case_count() const;
};

// Deepest nesting of arrays and objects a suite may have (the documents are
// a few levels deep; the cap keeps recursive code from overflowing the stack).
constexpr int kMaxSuiteDepth = 64;

// Parses untrusted JSON text: InputError "line L, column C: <message>" for
// malformed JSON, a number beyond double range, or arrays/objects nested
// deeper than max_depth (checked before anything recursive sees the text).
// For other readers of user files (reports, rules) too.
json parse_json_document(const std::string& text, int max_depth);

// Throws InputError "<source>: <json path>: <message>" for any invalid entry,
// "<source>: line L, column C: <message>" for malformed JSON, a number beyond
// double range or nesting deeper than kMaxSuiteDepth.
Suite parse_suite(const std::string& text, const std::string& source, const Registry& reg);
Suite load_suite_file(const std::string& path, const Registry& reg);
Suite default_suite(const Registry& reg);

}  // namespace fb

#pragma once
// `featbench compare BASE NEW`: the regression gate. Pairs the cases of two
// featbench reports (or two Google Benchmark JSON files) by their fields,
// compares every metric with its direction and every timing with a relative
// threshold plus a two-sided Mann–Whitney U test on the repetitions (as
// Google Benchmark's tools/compare.py does), and says plainly what regressed,
// improved, is unchanged, is on one side only, or failed.
// Rules file format and defaults: README.md ("The regression gate").
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fb {

using json = nlohmann::json;

// One per-metric rule of the rules file: first match wins (in file order).
struct MetricRule {
  std::string match;                         // glob on the metric name ("repeatability", "timing.detect_*", "n_*")
  std::string label = "*";                   // glob on the task label (featbench) or "gbench"
  std::optional<std::string> direction;      // "higher" | "lower" | "none" (none: not gated)
  std::optional<double> abs, rel;            // allowed change: max(abs, rel * |base|) (timings: rel only)
  std::optional<std::string> on_regression;  // "fail" | "warn"
};

struct GateRules {
  // Quality metrics (deterministic for a fixed seed): a change within
  // max(abs, rel * |base|) is "unchanged"; beyond it, a worse value regresses.
  double quality_abs = 1e-9;
  double quality_rel = 0.0;
  bool quality_any_change = false;  // "fail_on": "any-change": every change fails, improvements and counts too
  // Timings: regressed when the median is more than `timing_rel` slower AND the
  // samples differ (two-sided Mann–Whitney U, p < alpha).
  double timing_rel = 0.10;
  double alpha = 0.05;
  std::string clock = "wall";                 // "wall" | "cpu"
  std::string timing_on_regression = "fail";  // "fail" | "warn"
  int min_repetitions = 4;                    // below this per side the test is not run (warning)
  std::string missing_case = "fail";          // case in BASE, absent from NEW: "fail" | "warn"
  std::string failed_case = "fail";           // ok in BASE, failed in NEW: "fail" | "warn"
  std::vector<MetricRule> metrics;

  // Reads and validates a rules object; throws InputError "<file>: <json path>: ...".
  static GateRules from_json(const json& j, const std::string& file);
  static GateRules load(const std::string& path);
};

struct CompareOptions {
  GateRules rules;
  bool normalize = false;  // scale NEW times by base_calibration / new_calibration
};

// One comparison line.
struct Finding {
  std::string case_name;  // case_id (featbench) or run_name (gbench)
  std::string label;
  std::string metric;  // metric name, "timing.<key>", or "" for a case-level finding
  std::string kind;    // "quality" | "timing" | "case"
  // "regressed" | "improved" | "unchanged" | "changed" (not gated or any-change) |
  // "warning" | "missing" (BASE only) | "new" (NEW only) | "failed"
  std::string status;
  std::optional<double> base, now;
  std::optional<double> p_value;
  std::string direction;  // higher | lower | none
  bool fails = false;     // makes the gate fail
  std::string note;
};

struct CompareResult {
  std::string base_path, new_path, format;  // format: "featbench" | "gbench"
  json base_info, new_info;                 // suite / commit / calibration summary of each side
  std::vector<std::string> notes;           // report-level warnings (different suites, few repetitions, ...)
  std::vector<Finding> findings;
  double normalize_factor = 1.0;
  bool passed() const;
  json to_json() const;
  std::string to_markdown() const;
};

// A featbench report or a Google Benchmark JSON file, read for comparison.
// Throws InputError naming the file (and field) for missing, malformed or
// unsupported input.
json load_comparable(const std::string& path);

// Compares two documents returned by load_comparable (or a report in memory).
// Throws InputError for unusable combinations (a featbench report against a
// gbench file; --normalize without calibration on both sides).
CompareResult compare_documents(const json& base, const std::string& base_path, const json& now,
                                const std::string& new_path, const CompareOptions& opt);

// Direction of a metric by name when the report does not say: documented
// fallback (README): error/_ms/time -> lower; repeatability, precision,
// recall, ap/map, accuracy, iou, score, correspondences, f1/fom -> higher;
// anything else (counts such as n_a) -> none.
std::string default_direction(const std::string& metric);

}  // namespace fb

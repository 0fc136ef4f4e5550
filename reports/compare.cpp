// The regression gate (see compare.hpp). Statistics: reports/mann_whitney.hpp.
#include "reports/compare.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "harness/core/errors.hpp"
#include "reports/calibration.hpp"
#include "reports/mann_whitney.hpp"
#include "reports/report.hpp"
#include "reports/report_check.hpp"
#include "reports/table.hpp"

namespace fb {
namespace {

bool glob(const std::string& pattern, const std::string& s) { return ::fnmatch(pattern.c_str(), s.c_str(), 0) == 0; }

struct Timing {
  std::vector<double> wall, cpu;
};

struct Case {
  std::string key, name, label;
  bool failed = false;
  std::string error;
  std::map<std::string, std::optional<double>> metrics;
  std::map<std::string, std::string> null_reasons;
  std::map<std::string, Timing> timing;
};

struct Side {
  std::string path, format, suite_name, suite_hash;
  std::optional<double> calibration_ms;
  std::string calibration_workload;
  std::map<std::string, json> directions;  // label -> {metric: direction}
  std::vector<Case> cases;
  json info;
};

std::string str_or(const json& j, const char* k, const std::string& d = "") {
  return j.is_object() && j.contains(k) && j[k].is_string() ? j[k].get<std::string>() : d;
}

std::vector<double> samples_of(const json& stats) {
  std::vector<double> v;
  if (!stats.is_object()) return v;
  if (stats.contains("samples") && stats["samples"].is_array())
    for (const auto& s : stats["samples"])
      if (s.is_number()) v.push_back(s.get<double>());
  if (v.empty() && stats.contains("median") && stats["median"].is_number()) v.push_back(stats["median"].get<double>());
  return v;
}

Side read_featbench(const json& j, const std::string& path) {
  Side s;
  s.path = path;
  s.format = "featbench";
  if (!j.contains("records") || !j["records"].is_array()) throw InputError(path, "$.records: missing or not an array");
  s.suite_name = j.contains("suite") ? str_or(j["suite"], "name") : "";
  s.suite_hash = j.contains("suite") ? str_or(j["suite"], "hash") : "";
  if (j.contains("suite") && j["suite"].contains("tasks") && j["suite"]["tasks"].is_array())
    for (const auto& t : j["suite"]["tasks"])
      if (t.contains("metrics") && t["metrics"].is_object()) s.directions[str_or(t, "label")] = t["metrics"];
  const json& prov = member(j, "provenance");
  if (prov.contains("calibration") && prov["calibration"].is_object() && prov["calibration"].contains("median_ms") &&
      prov["calibration"]["median_ms"].is_number()) {
    s.calibration_ms = prov["calibration"]["median_ms"].get<double>();
    s.calibration_workload = str_or(prov["calibration"], "workload");
  }
  s.info = {{"format", "featbench"},
            {"suite", s.suite_name},
            {"suite_hash", s.suite_hash},
            {"git_commit", str_or(prov, "git_commit")},
            {"start_time", str_or(prov, "start_time")},
            {"cpu_model", prov.contains("machine") ? str_or(prov["machine"], "cpu_model") : ""},
            {"calibration_ms", s.calibration_ms ? json(*s.calibration_ms) : json(nullptr)}};
  std::set<std::string> seen;
  const json& recs = j["records"];
  for (size_t i = 0; i < recs.size(); ++i) {
    const json& r = recs[i];
    const std::string at = json_path_index("$.records", i);
    if (!r.is_object()) throw InputError(path, at + ": expected an object, got " + describe_value(r));
    for (const char* k : {"task", "label", "status"})
      if (!r.contains(k) || !r[k].is_string())
        throw InputError(path, at + "." + k + ": " +
                                   (r.contains(k) ? "expected a string, got " + describe_value(r[k])
                                                  : std::string("missing")));
    Case c;
    c.label = r["label"];
    c.name = str_or(r, "case_id", at);
    c.failed = r["status"] != "ok";
    c.error = str_or(r, "error");
    // The pairing key: every field that defines the case, not the display id.
    const json& ds = member(r, "dataset");
    const json& tr = member(r, "transform");
    const json& comps = member(r, "components");
    json key = {{"task", r["task"]},
                {"label", r["label"]},
                {"components", comps.is_null() ? json::object() : comps},
                {"dataset",
                 {{"name", member(ds, "name")}, {"params", member(ds, "params")}, {"item", member(ds, "item")}}},
                {"transform",
                 {{"name", member(tr, "name")},
                  {"params", member(tr, "params")},
                  {"level", member(tr, "level")},
                  {"target", member(tr, "target")}}}};
    c.key = key.dump(-1, ' ', false, json::error_handler_t::replace);
    if (!seen.insert(c.key).second) throw InputError(path, at + ": duplicate case " + describe_value(json(c.name)));
    if (r.contains("metrics")) {
      if (!r["metrics"].is_object())
        throw InputError(path, at + ".metrics: expected an object, got " + describe_value(r["metrics"]));
      for (auto it = r["metrics"].begin(); it != r["metrics"].end(); ++it) {
        if (it->is_number()) c.metrics[it.key()] = it->get<double>();
        else if (it->is_null()) c.metrics[it.key()] = std::nullopt;
        else
          throw InputError(path, json_path_member(at + ".metrics", it.key()) + ": expected a number or null, got " +
                                     describe_value(*it));
      }
    }
    if (r.contains("null_reasons") && r["null_reasons"].is_object())
      for (auto it = r["null_reasons"].begin(); it != r["null_reasons"].end(); ++it)
        if (it->is_string()) c.null_reasons[it.key()] = it->get<std::string>();
    if (r.contains("timing")) {
      if (!r["timing"].is_object())
        throw InputError(path, at + ".timing: expected an object, got " + describe_value(r["timing"]));
      for (auto it = r["timing"].begin(); it != r["timing"].end(); ++it) {
        Timing t;
        t.wall = samples_of(member(*it, "wall_ms"));
        t.cpu = samples_of(member(*it, "cpu_ms"));
        if (!t.wall.empty() || !t.cpu.empty()) c.timing[it.key()] = t;
      }
    }
    s.cases.push_back(std::move(c));
  }
  return s;
}

double unit_to_ms(const std::string& unit, const std::string& path, const std::string& at) {
  if (unit == "ns") return 1e-6;
  if (unit == "us") return 1e-3;
  if (unit == "ms") return 1.0;
  if (unit == "s") return 1e3;
  throw InputError(path, at + ".time_unit: unknown unit " + describe_value(json(unit)));
}

// Google Benchmark JSON (--benchmark_format=json / --benchmark_out): one case
// per run_name, its per-repetition "iteration" entries as samples. Aggregates
// (mean, median, stddev, cv) are recomputed here and ignored.
Side read_gbench(const json& j, const std::string& path) {
  Side s;
  s.path = path;
  s.format = "gbench";
  if (!member(j, "benchmarks").is_array()) throw InputError(path, "$.benchmarks: expected an array");
  const json& ctx = member(j, "context");
  s.suite_name = str_or(ctx, "executable");
  std::map<std::string, size_t> index;
  const json& bs = j["benchmarks"];
  for (size_t i = 0; i < bs.size(); ++i) {
    const json& b = bs[i];
    const std::string at = json_path_index("$.benchmarks", i);
    if (!b.is_object() || !b.contains("name") || !b["name"].is_string())
      throw InputError(path, at + ".name: missing or not a string");
    if (str_or(b, "run_type", "iteration") == "aggregate") continue;
    const std::string run = str_or(b, "run_name", b["name"].get<std::string>());
    auto [it, fresh] = index.emplace(run, s.cases.size());
    if (fresh) {
      Case c;
      c.key = c.name = run;
      c.label = "gbench";
      s.cases.push_back(c);
    }
    Case& c = s.cases[it->second];
    if (member(b, "error_occurred") == true) {
      c.failed = true;
      c.error = str_or(b, "error_message", "error_occurred");
      continue;
    }
    const double f = unit_to_ms(str_or(b, "time_unit", "ns"), path, at);
    for (const char* k : {"real_time", "cpu_time"})
      if (!b.contains(k) || !b[k].is_number()) throw InputError(path, at + "." + k + ": missing or not a number");
    c.timing["time"].wall.push_back(b["real_time"].get<double>() * f);
    c.timing["time"].cpu.push_back(b["cpu_time"].get<double>() * f);
  }
  // BM_Calibration (bench/bench_calibration.cpp) runs the report's calibration
  // workload: its median time is this file's calibration for --normalize.
  for (auto it = s.cases.begin(); it != s.cases.end(); ++it)
    if ((it->name == "BM_Calibration" || it->name.rfind("BM_Calibration/", 0) == 0) &&
        !it->timing["time"].wall.empty()) {
      std::vector<double> v = it->timing["time"].wall;
      std::sort(v.begin(), v.end());
      s.calibration_ms = v[v.size() / 2];
      s.calibration_workload = kCalibrationWorkload;
      s.cases.erase(it);
      break;
    }
  s.info = {{"format", "gbench"},
            {"executable", s.suite_name},
            {"date", str_or(ctx, "date")},
            {"host_name", str_or(ctx, "host_name")},
            {"calibration_ms", s.calibration_ms ? json(*s.calibration_ms) : json(nullptr)}};
  return s;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string fmt_opt(const std::optional<double>& v) { return v ? fmt(*v) : "null"; }

}  // namespace

std::string default_direction(const std::string& metric) {
  std::string m = metric;
  std::transform(m.begin(), m.end(), m.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* w : {"error", "_ms", "time", "latency", "seconds"})
    if (m.find(w) != std::string::npos) return "lower";
  for (const char* w : {"repeatability", "precision", "recall", "accuracy", "iou", "score", "correspondences", "fom"})
    if (m.find(w) != std::string::npos) return "higher";
  // Short words only as whole tokens (so "n_ap" or "map" count, "overlap" does not).
  std::stringstream ss(m);
  std::string tok;
  while (std::getline(ss, tok, '_'))
    if (tok == "ap" || tok == "map" || tok == "auc" || tok == "f1" || tok == "f") return "higher";
  return "none";
}

GateRules GateRules::from_json(const json& j, const std::string& file) {
  GateRules g;
  auto bad = [&](const std::string& at, const std::string& msg) { return InputError(file, at + ": " + msg); };
  if (!j.is_object()) throw bad("$", "expected an object");
  auto only = [&](const json& o, const std::string& at, std::initializer_list<const char*> keys) {
    if (!o.is_object()) throw bad(at, "expected an object");
    for (auto it = o.begin(); it != o.end(); ++it)
      if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return it.key() == k; }))
        throw bad(json_path_member(at, it.key()), "unknown field");
  };
  auto number = [&](const json& o, const char* k, const std::string& at, double& out) {
    if (!o.contains(k)) return;
    if (!o[k].is_number() || o[k].get<double>() < 0) throw bad(at + "." + k, "expected a number >= 0");
    out = o[k].get<double>();
  };
  auto choice = [&](const json& o, const char* k, const std::string& at, std::string& out,
                    std::initializer_list<const char*> allowed) {
    if (!o.contains(k)) return;
    const std::string v = o[k].is_string() ? o[k].get<std::string>() : std::string();
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return v == a; })) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw bad(at + "." + k, "expected one of: " + list);
    }
    out = v;
  };
  only(j, "$", {"quality", "timing", "cases", "metrics", "description"});
  if (j.contains("quality")) {
    const json& q = j["quality"];
    only(q, "$.quality", {"abs", "rel", "fail_on"});
    number(q, "abs", "$.quality", g.quality_abs);
    number(q, "rel", "$.quality", g.quality_rel);
    std::string f = "regression";
    choice(q, "fail_on", "$.quality", f, {"regression", "any-change"});
    g.quality_any_change = f == "any-change";
  }
  if (j.contains("timing")) {
    const json& t = j["timing"];
    only(t, "$.timing", {"rel", "alpha", "clock", "on_regression", "min_repetitions"});
    number(t, "rel", "$.timing", g.timing_rel);
    number(t, "alpha", "$.timing", g.alpha);
    if (g.alpha <= 0 || g.alpha >= 1) throw bad("$.timing.alpha", "expected a number in (0, 1)");
    choice(t, "clock", "$.timing", g.clock, {"wall", "cpu"});
    choice(t, "on_regression", "$.timing", g.timing_on_regression, {"fail", "warn"});
    if (t.contains("min_repetitions")) {
      if (!t["min_repetitions"].is_number_integer() || t["min_repetitions"].get<int>() < 2)
        throw bad("$.timing.min_repetitions", "expected an integer >= 2");
      g.min_repetitions = t["min_repetitions"];
    }
  }
  if (j.contains("cases")) {
    only(j["cases"], "$.cases", {"missing", "failed"});
    choice(j["cases"], "missing", "$.cases", g.missing_case, {"fail", "warn"});
    choice(j["cases"], "failed", "$.cases", g.failed_case, {"fail", "warn"});
  }
  if (j.contains("metrics")) {
    if (!j["metrics"].is_array()) throw bad("$.metrics", "expected an array of rules");
    for (size_t i = 0; i < j["metrics"].size(); ++i) {
      const json& r = j["metrics"][i];
      const std::string at = "$.metrics[" + std::to_string(i) + "]";
      only(r, at, {"match", "label", "direction", "abs", "rel", "on_regression"});
      MetricRule m;
      if (!r.contains("match") || !r["match"].is_string()) throw bad(at + ".match", "missing or not a string");
      m.match = r["match"];
      if (r.contains("label")) {
        if (!r["label"].is_string()) throw bad(at + ".label", "expected a string");
        m.label = r["label"];
      }
      std::string d;
      choice(r, "direction", at, d, {"higher", "lower", "none"});
      if (!d.empty()) m.direction = d;
      double v = -1;
      number(r, "abs", at, v);
      if (v >= 0) m.abs = v;
      v = -1;
      number(r, "rel", at, v);
      if (v >= 0) m.rel = v;
      std::string o;
      choice(r, "on_regression", at, o, {"fail", "warn"});
      if (!o.empty()) m.on_regression = o;
      g.metrics.push_back(m);
    }
  }
  return g;
}

GateRules GateRules::load(const std::string& path) { return from_json(parse_json_file(path, "rules file"), path); }

json load_comparable(const std::string& path) {
  json j = parse_json_file(path);
  if (j.is_object() && j.contains("benchmarks") && !j.contains("schema_version")) {  // Google Benchmark
    validate_gbench(j, path);
    return j;
  }
  if (!j.is_object() || !j.contains("schema_version"))
    throw InputError(path, "neither a featbench report (no schema_version) nor Google Benchmark JSON (no benchmarks)");
  if (!j["schema_version"].is_number_integer() || j["schema_version"].get<long long>() != kReportSchemaVersion)
    throw InputError(path, "$.schema_version: " + describe_value(j["schema_version"]) + " is not supported (expected " +
                               std::to_string(kReportSchemaVersion) + ")");
  validate_report(j, path);
  return j;
}

namespace {

Side read_side(const json& j, const std::string& path) {
  if (j.is_object() && j.contains("benchmarks") && !j.contains("schema_version")) return read_gbench(j, path);
  return read_featbench(j, path);
}

const MetricRule* find_rule(const GateRules& g, const std::string& label, const std::string& metric) {
  for (const auto& r : g.metrics)
    if (glob(r.match, metric) && glob(r.label, label)) return &r;
  return nullptr;
}

void compare_quality(const Case& b, const Case& n, const Side& bs, const GateRules& g, CompareResult& out) {
  std::set<std::string> names;
  for (const auto& [k, v] : b.metrics) names.insert(k);
  for (const auto& [k, v] : n.metrics) names.insert(k);
  for (const auto& m : names) {
    const MetricRule* rule = find_rule(g, b.label, m);
    std::string dir;
    if (rule && rule->direction) dir = *rule->direction;
    else if (bs.directions.count(b.label) && bs.directions.at(b.label).contains(m) &&
             bs.directions.at(b.label)[m].is_string())
      dir = bs.directions.at(b.label)[m];
    else dir = default_direction(m);
    const bool gated = dir != "none" || g.quality_any_change;
    const double abs_tol = rule && rule->abs ? *rule->abs : g.quality_abs;
    const double rel_tol = rule && rule->rel ? *rule->rel : g.quality_rel;
    const bool warn_only = rule && rule->on_regression == std::string("warn");
    Finding f;
    f.case_name = n.name;
    f.label = b.label;
    f.metric = m;
    f.kind = "quality";
    f.direction = dir;
    const auto bi = b.metrics.find(m), ni = n.metrics.find(m);
    if (bi != b.metrics.end()) f.base = bi->second;
    if (ni != n.metrics.end()) f.now = ni->second;
    auto mark_bad = [&](const std::string& note) {
      f.status = dir == "none" ? "changed" : "regressed";
      f.note = note;
      if (gated && warn_only) f.status = "warning";
      f.fails = gated && !warn_only;
    };
    auto mark_better = [&](const std::string& note) {
      f.status = dir == "none" ? "changed" : "improved";
      f.note = note;
      if (g.quality_any_change) {
        f.fails = !warn_only;
        f.note += (f.note.empty() ? "" : "; ") + std::string("any change fails (quality.fail_on = any-change)");
      }
    };
    if (ni == n.metrics.end()) {
      mark_bad("metric missing in NEW");
    } else if (bi == b.metrics.end()) {
      f.status = "new";
      f.note = "metric only in NEW";
      f.fails = g.quality_any_change;
    } else if (!f.base && !f.now) {
      f.status = "unchanged";
      f.note = "null on both sides";
    } else if (f.base && !f.now) {
      const auto r = n.null_reasons.find(m);
      mark_bad("now null" + (r != n.null_reasons.end() ? ": " + r->second : std::string()));
    } else if (!f.base && f.now) {
      mark_better("was null, now computed");
    } else {
      const double d = *f.now - *f.base, tol = std::max(abs_tol, rel_tol * std::fabs(*f.base));
      if (std::fabs(d) <= tol) f.status = "unchanged";
      else if (dir == "none") {
        f.status = "changed";
        f.fails = g.quality_any_change && !warn_only;
        if (f.fails) f.note = "any change fails (quality.fail_on = any-change)";
      } else if ((dir == "higher") == (d < 0)) mark_bad("");
      else mark_better("");
    }
    out.findings.push_back(f);
  }
}

void compare_timing(const Case& b, const Case& n, const GateRules& g, double factor, CompareResult& out) {
  std::set<std::string> keys;
  for (const auto& [k, v] : b.timing) keys.insert(k);
  for (const auto& [k, v] : n.timing) keys.insert(k);
  for (const auto& k : keys) {
    const std::string metric = "timing." + k;
    Finding f;
    f.case_name = n.name;
    f.label = b.label;
    f.metric = metric;
    f.kind = "timing";
    f.direction = "lower";
    const MetricRule* rule = find_rule(g, b.label, metric);
    if (rule && rule->direction == std::string("none")) f.direction = "none";
    const double thr = rule && rule->rel ? *rule->rel : g.timing_rel;
    const bool warn_only = (rule && rule->on_regression ? *rule->on_regression : g.timing_on_regression) == "warn";
    const auto bi = b.timing.find(k), ni = n.timing.find(k);
    if (bi == b.timing.end() || ni == n.timing.end()) {
      f.status = bi == b.timing.end() ? "new" : "warning";
      f.note = bi == b.timing.end() ? "timing only in NEW" : "timing missing in NEW";
      out.findings.push_back(f);
      continue;
    }
    std::vector<double> xs = g.clock == "cpu" ? bi->second.cpu : bi->second.wall;
    std::vector<double> ys = g.clock == "cpu" ? ni->second.cpu : ni->second.wall;
    if (xs.empty() || ys.empty()) continue;
    for (auto& y : ys) y *= factor;
    f.base = median_of(xs);
    f.now = median_of(ys);
    const double rel = *f.base > 0 ? *f.now / *f.base - 1.0 : 0.0;
    const int nmin = static_cast<int>(std::min(xs.size(), ys.size()));
    const bool testable = nmin >= g.min_repetitions;
    if (testable) f.p_value = mann_whitney_u(xs, ys).p_value;
    const bool significant = testable && *f.p_value < g.alpha;
    char rb[64];
    std::snprintf(rb, sizeof rb, "%+.1f%%", 100 * rel);
    if (f.direction == "none") {
      f.status = "unchanged";
      f.note = "not gated";
    } else if (rel > thr) {
      if (!testable) {
        f.status = "warning";
        f.note = "median " + std::string(rb) + " beyond the " + fmt(100 * thr) +
                 "% threshold, but too few repetitions to test (" + std::to_string(xs.size()) + " vs " +
                 std::to_string(ys.size()) + ", need " + std::to_string(g.min_repetitions) + " per side)";
      } else if (significant) {
        f.status = warn_only ? "warning" : "regressed";
        f.fails = !warn_only;
        if (warn_only) f.note = "timing regressions only warn (timing.on_regression = warn)";
      } else {
        f.status = "unchanged";
        f.note = "median " + std::string(rb) + " but not significant (Mann-Whitney p = " + fmt(*f.p_value) + ")";
      }
    } else if (rel < -thr && significant) {
      f.status = "improved";
    } else {
      f.status = "unchanged";
    }
    out.findings.push_back(f);
  }
}

}  // namespace

CompareResult compare_documents(const json& base, const std::string& base_path, const json& now,
                                const std::string& new_path, const CompareOptions& opt) {
  const Side bs = read_side(base, base_path), ns = read_side(now, new_path);
  const GateRules& g = opt.rules;
  if (bs.format != ns.format)
    throw InputError(new_path, "is " + ns.format + " JSON but " + base_path + " is " + bs.format +
                                   ": compare two featbench reports or two Google Benchmark files");
  CompareResult out;
  out.base_path = base_path;
  out.new_path = new_path;
  out.format = bs.format;
  out.base_info = bs.info;
  out.new_info = ns.info;
  if (opt.normalize) {
    if (!bs.calibration_ms)
      throw InputError(base_path, "--normalize: no calibration (provenance.calibration.median_ms" +
                                      std::string(bs.format == "gbench" ? " or BM_Calibration" : "") + ")");
    if (!ns.calibration_ms)
      throw InputError(new_path, "--normalize: no calibration (provenance.calibration.median_ms" +
                                     std::string(ns.format == "gbench" ? " or BM_Calibration" : "") + ")");
    if (bs.calibration_workload != ns.calibration_workload)
      throw InputError(new_path, "--normalize: calibration workload '" + ns.calibration_workload + "' differs from '" +
                                     bs.calibration_workload + "' in " + base_path);
    out.normalize_factor = *bs.calibration_ms / *ns.calibration_ms;
    out.notes.push_back("times in NEW scaled by base/new calibration = " + fmt(*bs.calibration_ms) + " / " +
                        fmt(*ns.calibration_ms) + " = " + fmt(out.normalize_factor) +
                        " (corrects single-thread scalar speed only)");
  }
  if (bs.format == "featbench" && bs.suite_hash != ns.suite_hash)
    out.notes.push_back("the reports come from different suites ('" + bs.suite_name + "' " + bs.suite_hash + " vs '" +
                        ns.suite_name + "' " + ns.suite_hash +
                        "): cases are paired by their fields; cases on one side only are listed");
  std::map<std::string, const Case*> by_key;
  for (const auto& c : ns.cases) by_key[c.key] = &c;
  std::set<std::string> matched;
  int min_reps = 1 << 30;
  std::string min_key;
  for (const auto& b : bs.cases) {
    const auto it = by_key.find(b.key);
    Finding f;
    f.case_name = b.name;
    f.label = b.label;
    f.kind = "case";
    if (it == by_key.end()) {
      f.status = "missing";
      f.note = "case in BASE, absent from NEW";
      f.fails = g.missing_case == "fail";
      out.findings.push_back(f);
      continue;
    }
    matched.insert(b.key);
    const Case& n = *it->second;
    f.case_name = n.name;
    if (b.failed && n.failed) {
      f.status = "warning";
      f.note = "failed in both: " + n.error;
      out.findings.push_back(f);
      continue;
    }
    if (n.failed) {
      f.status = "failed";
      f.note = n.error;
      f.fails = g.failed_case == "fail";
      out.findings.push_back(f);
      continue;
    }
    if (b.failed) {
      f.status = "improved";
      f.note = "failed in BASE (" + b.error + "), ok in NEW";
      f.fails = g.quality_any_change;
      out.findings.push_back(f);
      continue;
    }
    compare_quality(b, n, bs, g, out);
    compare_timing(b, n, g, out.normalize_factor, out);
    for (const auto& [k, t] : b.timing)
      if (n.timing.count(k)) {
        const int reps =
            static_cast<int>(std::min((g.clock == "cpu" ? t.cpu : t.wall).size(),
                                      (g.clock == "cpu" ? n.timing.at(k).cpu : n.timing.at(k).wall).size()));
        if (reps < min_reps) min_reps = reps, min_key = k;
      }
  }
  for (const auto& n : ns.cases)
    if (!matched.count(n.key)) {
      Finding f;
      f.case_name = n.name;
      f.label = n.label;
      f.kind = "case";
      f.status = "new";
      f.note = n.failed ? "case only in NEW, failed: " + n.error : "case only in NEW";
      f.fails = n.failed && g.failed_case == "fail";
      out.findings.push_back(f);
    }
  if (min_reps < (1 << 30) && min_reps < kUTestRecommendedRepetitions)
    out.notes.push_back(
        "timing '" + min_key + "' has as few as " + std::to_string(min_reps) + " repetition(s); the U test needs " +
        std::to_string(g.min_repetitions) + " per side to run and " + std::to_string(kUTestRecommendedRepetitions) +
        " to be trustworthy (Google Benchmark's advice); run with --repetitions 10 to gate the timings that repeat");
  return out;
}

bool CompareResult::passed() const {
  return std::none_of(findings.begin(), findings.end(), [](const Finding& f) { return f.fails; });
}

json CompareResult::to_json() const {
  json counts = json::object();
  json items = json::array();
  for (const auto& f : findings) {
    counts[f.status] = counts.value(f.status, 0) + 1;
    json j = {{"case", f.case_name}, {"label", f.label}, {"metric", f.metric},       {"kind", f.kind},
              {"status", f.status},  {"fails", f.fails}, {"direction", f.direction}, {"note", f.note}};
    j["base"] = f.base ? json(*f.base) : json(nullptr);
    j["new"] = f.now ? json(*f.now) : json(nullptr);
    if (f.base && f.now) {
      j["change"] = *f.now - *f.base;
      j["relative_change"] = *f.base != 0 ? json(*f.now / *f.base - 1) : json(nullptr);
    }
    if (f.p_value) j["p_value"] = *f.p_value;
    items.push_back(j);
  }
  json out = {{"passed", passed()},
              {"format", format},
              {"base", {{"path", base_path}, {"info", base_info}}},
              {"new", {{"path", new_path}, {"info", new_info}}},
              {"normalize_factor", normalize_factor},
              {"notes", notes},
              {"counts", counts},
              {"findings", items}};
  sanitise_non_finite(out);
  return out;
}

namespace {

// Every text from the reports (case ids, metric names, notes quoting errors
// and suite names, paths, provenance) goes through this: README, "Untrusted reports".
std::string md_escape(const std::string& s) { return markdown_escape(s); }

std::string change_text(const Finding& f) {
  if (!f.base || !f.now) return "";
  const double d = *f.now - *f.base;
  std::string s = (d >= 0 ? "+" : "") + fmt(d);
  if (*f.base != 0) {
    char b[64];
    std::snprintf(b, sizeof b, " (%+.1f%%)", 100 * (*f.now / *f.base - 1));
    s += b;
  }
  if (f.p_value) s += ", p = " + fmt(*f.p_value);
  return s;
}

}  // namespace

std::string CompareResult::to_markdown() const {
  std::ostringstream os;
  std::map<std::string, int> counts;
  for (const auto& f : findings) ++counts[f.status];
  const long failing = std::count_if(findings.begin(), findings.end(), [](const Finding& f) { return f.fails; });
  os << "## featbench compare: " << (passed() ? "PASS" : "FAIL") << "\n\n";
  auto side = [&](const char* what, const std::string& p, const json& info) {
    os << "- " << what << ": " << md_escape(p);
    if (format == "featbench")
      os << " — suite '" << md_escape(string_member(info, "suite")) << "' ("
         << md_escape(string_member(info, "suite_hash")) << "), commit "
         << md_escape(string_member(info, "git_commit").substr(0, 12)) << ", "
         << md_escape(string_member(info, "start_time"));
    else
      os << " — Google Benchmark, " << md_escape(string_member(info, "executable")) << ", "
         << md_escape(string_member(info, "date"));
    os << "\n";
  };
  side("base", base_path, base_info);
  side("new", new_path, new_info);
  os << "\n"
     << failing << " failing the gate; " << counts["regressed"] << " regressed, " << counts["improved"] << " improved, "
     << counts["unchanged"] << " unchanged, " << counts["changed"] << " changed (not gated), " << counts["warning"]
     << " warnings, " << counts["missing"] << " missing in NEW, " << counts["new"] << " only in NEW, "
     << counts["failed"] << " failed.\n";
  for (const auto& n : notes) os << "\n> **Note:** " << md_escape(n) << "\n";
  auto section = [&](const std::string& title, auto pred) {
    std::vector<const Finding*> sel;
    for (const auto& f : findings)
      if (pred(f)) sel.push_back(&f);
    if (sel.empty()) return;
    os << "\n### " << title << " (" << sel.size()
       << ")\n\n| case | metric | base → new | change | note |\n| --- | --- | --- | --- | --- |\n";
    const size_t limit = 200;
    for (size_t i = 0; i < sel.size() && i < limit; ++i) {
      const Finding& f = *sel[i];
      std::string m = f.metric.empty() ? "(case)" : f.metric;
      if (f.kind == "timing") m += " (ms)";
      os << "| " << md_escape(f.case_name) << " | " << md_escape(m) << " | "
         << (f.base || f.now || f.kind != "case" ? fmt_opt(f.base) + " → " + fmt_opt(f.now) : "") << " | "
         << change_text(f) << " | " << md_escape(f.status + (f.note.empty() ? "" : ": " + f.note)) << " |\n";
    }
    if (sel.size() > limit) os << "\n… and " << sel.size() - limit << " more (see --json).\n";
  };
  section("Failing the gate", [](const Finding& f) { return f.fails; });
  section("Warnings", [](const Finding& f) { return !f.fails && (f.status == "warning" || f.status == "missing"); });
  section("Improved", [](const Finding& f) { return !f.fails && f.status == "improved"; });
  section("Cases or metrics only in NEW", [](const Finding& f) { return !f.fails && f.status == "new"; });
  section("Changed, not gated", [](const Finding& f) { return !f.fails && f.status == "changed"; });
  section("Regressed, not failing", [](const Finding& f) { return !f.fails && f.status == "regressed"; });
  os << "\n" << counts["unchanged"] << " comparisons unchanged (listed in --json).\n";
  return os.str();
}

}  // namespace fb

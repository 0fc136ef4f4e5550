// Multi-seed merging and its statistics (see seeds.hpp).
#include "reports/seeds.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "harness/core/util.hpp"
#include "reports/report_check.hpp"
#include "reports/table.hpp"

namespace fb {

double student_t_975(int df) {
  // t(0.975, df), df = 1..30 (any statistics table, e.g. NIST/SEMATECH e-Handbook 1.3.6.7.2).
  static const double t[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                             2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                             2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (df < 1) return std::nan("");
  if (df <= 30) return t[df - 1];
  const double z = 1.959964;
  return z + (z * z * z + z) / (4.0 * df);
}

json seed_statistics(const std::vector<json>& values) {
  std::vector<double> v;
  for (const auto& x : values)
    if (x.is_number()) v.push_back(x.get<double>());
  json out = {{"n", v.size()}, {"mean", nullptr}, {"std", nullptr}, {"ci95", nullptr}};
  if (v.empty()) return out;
  double mean = 0;
  for (double x : v) mean += x;
  mean /= v.size();
  out["mean"] = mean;
  if (v.size() < 2) return out;
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  const double sd = std::sqrt(ss / (v.size() - 1));
  const double h = student_t_975(static_cast<int>(v.size()) - 1) * sd / std::sqrt(static_cast<double>(v.size()));
  out["std"] = sd;
  out["ci95"] = {mean - h, mean + h};
  return out;
}

json pool_seed_timings(const std::vector<const json*>& timings) {
  if (timings.empty()) return json::object();
  json out = *timings[0];
  for (auto it = out.begin(); it != out.end(); ++it) {
    const std::string key = it.key();
    json& entry = *it;
    if (!entry.is_object()) continue;
    long reps = 0;
    bool all_reps = true;
    for (const auto* t : timings) {
      const json& e = member(*t, key);
      if (member(e, "repetitions").is_number_integer()) reps += e["repetitions"].get<long>();
      else all_reps = false;
    }
    if (all_reps && entry.contains("repetitions")) entry["repetitions"] = reps;
    for (auto f = entry.begin(); f != entry.end(); ++f) {
      if (!f->is_object() || !f->contains("samples") || !(*f)["samples"].is_array()) continue;
      std::vector<double> v;
      bool ok = true;
      for (const auto* t : timings) {
        const json& samples = member(member(member(*t, key), f.key()), "samples");
        if (!samples.is_array()) {
          ok = false;
          break;
        }
        for (const auto& x : samples)
          if (x.is_number()) v.push_back(x.get<double>());
      }
      if (!ok || v.empty()) continue;
      json pooled = json::array();
      for (double x : v) pooled.push_back(x);
      (*f)["samples"] = pooled;
      (*f)["median"] = median(v);
      double lo = v[0], hi = v[0];
      for (double x : v) lo = std::min(lo, x), hi = std::max(hi, x);
      (*f)["min"] = lo;
      (*f)["max"] = hi;
    }
  }
  return out;
}

json merge_seed_reports(const std::vector<json>& reports, const std::vector<std::uint64_t>& seeds) {
  if (reports.empty() || reports.size() != seeds.size()) throw std::logic_error("merge_seed_reports: no reports");
  json out = reports[0];
  const size_t k = reports.size();
  // Records of each seed by case id.
  std::vector<std::map<std::string, const json*>> by_id(k);
  for (size_t s = 0; s < k; ++s)
    for (const auto& r : reports[s]["records"]) by_id[s][r["case_id"].get<std::string>()] = &r;
  json seed_list = json::array();
  for (auto s : seeds) seed_list.push_back(s);
  long failed = 0;
  for (auto& rec : out["records"]) {
    const std::string id = rec["case_id"];
    std::vector<const json*> rs;
    for (size_t s = 0; s < k; ++s) {
      const auto it = by_id[s].find(id);
      if (it == by_id[s].end()) throw std::logic_error("merge_seed_reports: case " + id + " missing under a seed");
      rs.push_back(it->second);
    }
    rec["seeds"] = seed_list;
    for (size_t s = 0; s < k; ++s)
      if ((*rs[s])["status"] != "ok") {
        rec["status"] = "failed";
        rec["error"] = "seed " + std::to_string(seeds[s]) + ": " + string_member(*rs[s], "error");
        rec["metrics"] = json::object();
        rec["timing"] = json::object();
        break;
      }
    if (rec["status"] != "ok") {
      ++failed;
      continue;
    }
    std::set<std::string> names;
    for (const auto* r : rs)
      for (auto it = (*r)["metrics"].begin(); it != (*r)["metrics"].end(); ++it) names.insert(it.key());
    json per_seed = json::object(), aggregates = json::object(), metrics = json::object();
    for (const auto& m : names) {
      std::vector<json> v;
      for (const auto* r : rs) v.push_back(member(member(*r, "metrics"), m));
      per_seed[m] = v;
      aggregates[m] = seed_statistics(v);
      metrics[m] = aggregates[m]["mean"];
      if (metrics[m].is_null() && !rec["null_reasons"].contains(m))
        for (const auto* r : rs)
          if (member(member(*r, "null_reasons"), m).is_string()) rec["null_reasons"][m] = (*r)["null_reasons"][m];
    }
    // A reason stays only where the mean is null.
    for (auto it = rec["null_reasons"].begin(); it != rec["null_reasons"].end();)
      it = metrics.contains(it.key()) && !metrics[it.key()].is_null() ? rec["null_reasons"].erase(it) : std::next(it);
    rec["metrics"] = metrics;
    std::vector<const json*> timings;
    for (const auto* r : rs) timings.push_back(&member(*r, "timing"));
    rec["timing"] = pool_seed_timings(timings);
    rec["per_seed"] = per_seed;
    rec["aggregates"] = aggregates;
  }
  out["summary"]["failed"] = failed;
  // Component summaries: per seed, the mean over the component's successful cases.
  const std::vector<std::string> labels = component_labels(out["records"]);
  for (auto& c : out["components"]) {
    const json key = c["components"];
    std::map<std::string, std::vector<std::vector<double>>> per;  // metric -> seed -> values
    for (const auto& rec : out["records"]) {
      if (rec["label"] != c["label"] || rec["components"] != key || rec["status"] != "ok") continue;
      for (auto it = rec["per_seed"].begin(); it != rec["per_seed"].end(); ++it) {
        auto& slots = per[it.key()];
        slots.resize(k);
        for (size_t s = 0; s < k && s < it->size(); ++s)
          if ((*it)[s].is_number()) slots[s].push_back((*it)[s].get<double>());
      }
    }
    // mean_metrics: the mean over the cases of their seed means.
    json mm = json::object();
    std::map<std::string, std::pair<double, int>> sum;
    for (const auto& rec : out["records"])
      if (rec["label"] == c["label"] && rec["components"] == key && rec["status"] == "ok")
        for (auto it = rec["metrics"].begin(); it != rec["metrics"].end(); ++it)
          if (it->is_number()) sum[it.key()].first += it->get<double>(), ++sum[it.key()].second;
    for (const auto& [m, sn] : sum) mm[m] = sn.first / sn.second;
    c["mean_metrics"] = mm;
    json ag = json::object();
    for (const auto& [m, slots] : per) {
      std::vector<json> means;
      for (const auto& v : slots) {
        if (v.empty()) {
          means.push_back(nullptr);
          continue;
        }
        double a = 0;
        for (double x : v) a += x;
        means.push_back(a / v.size());
      }
      ag[m] = seed_statistics(means);
      ag[m]["per_seed"] = means;
    }
    c["aggregates"] = ag;
    // Timing: the median over the component's cases of their pooled medians.
    std::map<std::string, std::vector<double>> times;
    for (const auto& rec : out["records"])
      if (rec["label"] == c["label"] && rec["components"] == key && rec["status"] == "ok")
        for (auto it = rec["timing"].begin(); it != rec["timing"].end(); ++it)
          if (member(member(*it, "wall_ms"), "median").is_number())
            times[it.key()].push_back((*it)["wall_ms"]["median"].get<double>());
    if (!times.empty()) {
      json t = json::object();
      for (const auto& [m, v] : times) t[m] = {{"median_of_medians_ms", median(v)}};
      c["timing"] = t;
    }
  }
  out["provenance"]["seeds"] = seed_list;
  return out;
}

}  // namespace fb

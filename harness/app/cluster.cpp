#include "harness/app/cluster.hpp"

#include <fcntl.h>
#include <fnmatch.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "harness/app/runner.hpp"
#include "harness/core/build_info.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/util.hpp"
#include "reports/report.hpp"

namespace fb {

ShardSpec parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  auto number = [&](const std::string& part) -> long {
    if (part.empty() || part.size() > 6 || part.find_first_not_of("0123456789") != std::string::npos)
      throw InputError("--shard " + text, "expected I/N with 0 <= I < N (e.g. 0/4)");
    return std::stol(part);
  };
  if (slash == std::string::npos) throw InputError("--shard " + text, "expected I/N with 0 <= I < N (e.g. 0/4)");
  const long i = number(text.substr(0, slash)), n = number(text.substr(slash + 1));
  if (n < 1 || n > 100000) throw InputError("--shard " + text, "N must be in [1, 100000]");
  if (i >= n) throw InputError("--shard " + text, "the shard index I is 0-based and must be below N");
  return ShardSpec{static_cast<int>(i), static_cast<int>(n)};
}

int shard_of(const std::string& label, size_t k, int count) {
  constexpr std::uint64_t kGolden = 0x9E3779B97F4A7C15ull;                           // 2^64 / phi, odd
  const std::uint64_t x = fnv1a64(label) + static_cast<std::uint64_t>(k) * kGolden;  // mod 2^64
  return static_cast<int>((static_cast<unsigned __int128>(x) * static_cast<unsigned>(count)) >> 64);
}

int ShardSpec::of(const std::string& label, size_t k) const {
  if (dealt) {
    const auto it = dealt->find({label, k});
    if (it != dealt->end()) return it->second;
  }
  return shard_of(label, k, count);
}

json ShardSpec::to_json() const {
  json j{{"index", index}, {"count", count}, {"assignment", dealt ? kCostAssignment : kShardAssignment}};
  if (dealt) j["costs"] = costs_digest;
  return j;
}

DealtCases deal_by_cost(const json& report, const std::string& path, int count) {
  if (!report.contains("records") || !report["records"].is_array())
    throw InputError(path, "has no \"records\" array: --shard-costs takes a featbench report");
  struct Case {
    double cost;
    size_t task, k;
    std::string label;
  };
  std::vector<Case> cases;
  std::map<std::string, size_t> next_k, task_order;
  for (const auto& r : report["records"]) {
    if (!r.is_object() || !r.contains("label") || !r["label"].is_string())
      throw InputError(path, "a record has no string \"label\": --shard-costs takes a featbench report");
    const std::string label = r["label"];
    task_order.emplace(label, task_order.size());
    // A full report lists a task's cases in their order k; a shard or partial
    // report gives it as case_index.
    const size_t k = r.contains("case_index") && r["case_index"].is_number_unsigned() ? r["case_index"].get<size_t>()
                                                                                      : next_k[label];
    next_k[label] = k + 1;
    const std::string task = r.value("task", std::string());
    if (task == "classification3d" || task == "places" || task == "recognition3d") continue;
    double cost = 0;
    if (r.contains("timing") && r["timing"].is_object())
      for (const auto& t : r["timing"]) {
        if (!t.is_object()) continue;
        for (const char* clock : {"cpu_ms", "wall_ms"})
          if (t.contains(clock) && t[clock].is_object() && t[clock].contains("median") &&
              t[clock]["median"].is_number()) {
            cost += t[clock]["median"].get<double>() * std::max(1, t.value("repetitions", 1));
            break;
          }
      }
    cases.push_back({cost, task_order[label], k, label});
  }
  std::stable_sort(cases.begin(), cases.end(), [](const Case& a, const Case& b) {
    if (a.cost != b.cost) return a.cost > b.cost;
    return a.task != b.task ? a.task < b.task : a.k < b.k;
  });
  std::vector<double> load(static_cast<size_t>(count), 0.0);
  DealtCases out;
  for (const Case& c : cases) {
    const size_t j = static_cast<size_t>(std::min_element(load.begin(), load.end()) - load.begin());
    load[j] += c.cost;
    out[{c.label, c.k}] = static_cast<int>(j);
  }
  return out;
}

bool filter_matches(const std::vector<std::string>& globs, const json& rec) {
  auto m = [](const std::string& g, const std::string& s) { return ::fnmatch(g.c_str(), s.c_str(), 0) == 0; };
  for (const auto& g : globs) {
    if (m(g, rec.value("case_id", std::string())) || m(g, rec.value("label", std::string()))) return true;
    if (rec.contains("components") && rec["components"].is_object())
      for (const auto& c : rec["components"])
        if (c.is_object())
          for (const char* key : {"name", "as"})
            if (c.contains(key) && c[key].is_string() && m(g, c[key].get<std::string>())) return true;
  }
  return false;
}

json Selection::to_json() const {
  if (filters.empty() && !shard.active()) return nullptr;
  json j = json::object();
  if (!filters.empty()) j["filter"] = filters;
  if (shard.active()) j["shard"] = shard.to_json();
  return j;
}

std::function<bool(size_t, const json&)> make_selector(const Selection& sel) {
  if (!sel.active()) return {};
  return [sel](size_t k, const json& rec) {
    const std::string id = rec.value("case_id", std::string());
    if (!sel.filters.empty() && !filter_matches(sel.filters, rec)) return false;
    if (sel.shard.active() && sel.shard.of(rec.value("label", std::string()), k) != sel.shard.index) return false;
    return sel.finished.count(id) == 0;
  };
}

// ---- checkpoint ----

std::string Checkpoint::path_for(const std::string& out_path) {
  const std::string suffix = ".partial.jsonl";
  const auto slash = out_path.rfind('/');
  const std::string dir = slash == std::string::npos ? "" : out_path.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? out_path : out_path.substr(slash + 1);
  if (name.size() + suffix.size() <= 255) return out_path + suffix;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a64(name)));
  return dir + "." + hex + suffix;
}

json Checkpoint::header(const Suite& s, const RunSettings& rs, const Selection& sel) {
  return json{{"featbench_checkpoint", 1},
              {"suite_hash", s.hash},
              {"git_commit", build_git_commit()},
              {"featbench_version", featbench_version()},
              {"seed", rs.seed},
              {"repetitions", rs.repetitions},
              {"selection", sel.to_json()}};
}

Checkpoint::Loaded Checkpoint::load(const std::string& path, const json& expected) {
  Loaded out;
  std::ifstream in(path);
  if (!in) return out;
  out.found = true;
  std::string line;
  if (!std::getline(in, line)) return out;  // empty: killed before the header
  json head;
  try {
    head = json::parse(line);
  } catch (const std::exception&) {
    throw InputError(path, "line 1: not a featbench checkpoint header (delete the file to start afresh)");
  }
  for (auto it = expected.begin(); it != expected.end(); ++it)
    if (head.value(it.key(), json()) != *it)
      throw InputError(path, "\"" + it.key() + "\" is " + head.value(it.key(), json()).dump() + ", this run's is " +
                                 it->dump() + ": --resume continues only the same suite, commit, seed and selection");
  while (std::getline(in, line)) {
    json j;
    try {
      j = json::parse(line);
    } catch (const std::exception&) {
      ++out.torn_lines;
      continue;
    }
    if (!j.is_object() || !j.contains("record") || !j.contains("case_index")) {
      ++out.torn_lines;
      continue;
    }
    json r = j["record"];
    r["case_index"] = j["case_index"];
    out.records.push_back(std::move(r));
  }
  return out;
}

Checkpoint::Checkpoint(const std::string& path, const json& header, bool append) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | (append ? 0 : O_TRUNC) | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot write the checkpoint (" + std::strerror(errno) + ")");
  const off_t size = ::lseek(fd_, 0, SEEK_END);
  if (size == 0) {
    const std::string line = header.dump() + "\n";
    if (::write(fd_, line.data(), line.size()) != static_cast<ssize_t>(line.size()))
      throw std::runtime_error(path + ": cannot write the checkpoint");
  } else {
    // A line cut by a kill: start on a fresh line so the next one parses (read back: O_RDWR).
    char last = '\n';
    if (::pread(fd_, &last, 1, size - 1) == 1 && last != '\n') (void)!::write(fd_, "\n", 1);
  }
}

Checkpoint::~Checkpoint() {
  if (fd_ >= 0) ::close(fd_);
}

void Checkpoint::add(size_t k, const json& record) {
  const std::string id = record.value("case_id", std::string());
  json copy = record;
  copy.erase("case_index");
  sanitise_non_finite(copy);
  const std::string line = json{{"case_index", k}, {"record", copy}}.dump() + "\n";
  std::lock_guard<std::mutex> lock(mu_);
  if (fd_ < 0 || !seen_.insert(id).second) return;
  // One write() per line: a kill leaves at most the last line cut.
  if (::write(fd_, line.data(), line.size()) != static_cast<ssize_t>(line.size())) {
    // A full disk: the run goes on without its checkpoint (the report is what counts).
    ::close(fd_);
    fd_ = -1;
  }
}

void Checkpoint::remove() {
  std::lock_guard<std::mutex> lock(mu_);
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(path_.c_str());
}

// ---- merge ----

void order_records(json& records, const json& suite_tasks, bool strip) {
  std::map<std::string, size_t> task_pos;
  for (size_t i = 0; i < suite_tasks.size(); ++i) task_pos.emplace(suite_tasks[i].value("label", std::string()), i);
  std::vector<json> v(records.begin(), records.end());
  auto key = [&](const json& r) {
    const auto it = task_pos.find(r.value("label", std::string()));
    return std::make_pair(it == task_pos.end() ? task_pos.size() : it->second,
                          r.contains("case_index") ? r["case_index"].get<long long>() : -1LL);
  };
  std::stable_sort(v.begin(), v.end(), [&](const json& a, const json& b) { return key(a) < key(b); });
  records = json::array();
  for (auto& r : v) {
    if (strip) r.erase("case_index");
    records.push_back(std::move(r));
  }
}

void recompute_summaries(json& report) {
  long cases = 0, failed = 0;
  for (const auto& r : report["records"]) {
    ++cases;
    if (r.value("status", std::string()) != "ok") ++failed;
  }
  report["summary"]["cases"] = cases;
  report["summary"]["failed"] = failed;
  report["components"] = summarise(report["records"]);
}

json merge_shard_reports(const std::vector<json>& reps, const std::vector<std::string>& paths) {
  if (reps.empty()) throw InputError("merge", "needs at least one shard report");
  auto field = [](const json& r, const char* where, const char* key) -> json {
    return r.contains(where) && r[where].is_object() ? r[where].value(key, json()) : json();
  };
  const json& first = reps[0];
  // Every shard ran the same thing.
  const std::vector<std::pair<const char*, const char*>> same = {{"suite", "hash"},
                                                                 {"provenance", "git_commit"},
                                                                 {"provenance", "seed"},
                                                                 {"provenance", "repetitions"},
                                                                 {"provenance", "featbench_version"}};
  for (size_t i = 0; i < reps.size(); ++i) {
    if (!reps[i].contains("shard") || !reps[i]["shard"].is_object())
      throw InputError(paths[i], "has no \"shard\": not a report of run --shard I/N");
    for (const auto& [where, key] : same)
      if (field(reps[i], where, key) != field(first, where, key))
        throw InputError(paths[i], std::string(where) + "." + key + " is " + field(reps[i], where, key).dump() + ", " +
                                       paths[0] + " has " + field(first, where, key).dump() +
                                       ": shards of different runs");
    if (reps[i].value("filter", json()) != first.value("filter", json()))
      throw InputError(paths[i], "filter " + reps[i].value("filter", json()).dump() + " differs from " + paths[0] +
                                     "'s " + first.value("filter", json()).dump());
  }
  const int count = first["shard"].value("count", 0);
  std::map<int, std::string> seen;
  for (size_t i = 0; i < reps.size(); ++i) {
    const json& sh = reps[i]["shard"];
    if (sh.value("count", 0) != count)
      throw InputError(paths[i], "shard.count is " + std::to_string(sh.value("count", 0)) + ", " + paths[0] + " has " +
                                     std::to_string(count));
    for (const char* key : {"assignment", "costs"})
      if (sh.value(key, json()) != first["shard"].value(key, json()))
        throw InputError(paths[i], std::string("shard.") + key + " is " + sh.value(key, json()).dump() + ", " +
                                       paths[0] + " has " + first["shard"].value(key, json()).dump() +
                                       ": shards dealt differently (every shard needs the same --shard-costs)");
    const int idx = sh.value("index", -1);
    if (idx < 0 || idx >= count) throw InputError(paths[i], "shard.index " + std::to_string(idx) + " out of range");
    if (seen.count(idx))
      throw InputError(paths[i], "shard " + std::to_string(idx) + "/" + std::to_string(count) + " given twice (also " +
                                     seen[idx] + ")");
    seen[idx] = paths[i];
  }
  if (static_cast<int>(seen.size()) != count) {
    std::string missing;
    for (int k = 0; k < count; ++k)
      if (!seen.count(k)) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
    throw InputError("merge", "shard(s) " + missing + " of " + std::to_string(count) + " missing");
  }
  json merged = first;
  merged.erase("shard");
  json records = json::array();
  std::map<std::string, std::string> owner;
  json shards = json::array();
  double wall = 0;
  std::string start = field(first, "provenance", "start_time").get<std::string>();
  std::string end = field(first, "provenance", "end_time").get<std::string>();
  for (size_t i = 0; i < reps.size(); ++i) {
    for (const auto& r : reps[i]["records"]) {
      const std::string id = r.value("case_id", std::string());
      if (!owner.emplace(id, paths[i]).second)
        throw InputError(paths[i], "case " + id + " is also in " + owner[id] + ": overlapping shards");
      if (!r.contains("case_index")) throw InputError(paths[i], "record " + id + " has no \"case_index\"");
      records.push_back(r);
    }
    const json& p = reps[i]["provenance"];
    wall = std::max(wall, p.value("wall_s", 0.0));
    start = std::min(start, p.value("start_time", start));
    end = std::max(end, p.value("end_time", end));
    shards.push_back({{"index", reps[i]["shard"]["index"]},
                      {"cases", reps[i]["records"].size()},
                      {"wall_s", p.value("wall_s", 0.0)},
                      {"machine", p.value("machine", json())},
                      {"start_time", p.value("start_time", json())},
                      {"end_time", p.value("end_time", json())}});
  }
  order_records(records, merged["suite"]["tasks"], true);
  merged["records"] = std::move(records);
  merged["provenance"]["start_time"] = start;
  merged["provenance"]["end_time"] = end;
  merged["provenance"]["wall_s"] = wall;  // the longest shard's
  std::sort(shards.begin(), shards.end(), [](const json& a, const json& b) { return a["index"] < b["index"]; });
  merged["provenance"]["merged_shards"] = shards;
  recompute_summaries(merged);
  return merged;
}

std::vector<std::string> list_cases(Suite& suite, const RunSettings& rs, const std::vector<std::string>& filters) {
  std::mutex mu;
  std::map<std::string, std::vector<std::string>> by_label;
  RunSettings r = rs;
  r.repetitions = 1;
  r.select = [&](size_t, const json& rec) {
    if (!filters.empty() && !filter_matches(filters, rec)) return false;
    std::lock_guard<std::mutex> lock(mu);
    by_label[rec.value("label", std::string())].push_back(rec.value("case_id", std::string()));
    return false;
  };
  run_suite(suite, r, false);
  std::vector<std::string> out;
  for (const auto& t : suite.tasks) {
    auto& v = by_label[t.label];
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    out.insert(out.end(), v.begin(), v.end());
  }
  return out;
}

}  // namespace fb

#include "harness/app/runner.hpp"

#include <opencv2/core.hpp>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iomanip>
#include <mutex>
#include <map>
#include <sstream>
#include <csignal>
#include <thread>
#include <unistd.h>

#include "harness/tasks/input_guard.hpp"
#include "harness/core/input_files.hpp"
#include "harness/core/command.hpp"
#include "harness/core/parallel.hpp"
#include "harness/core/process.hpp"
#include "harness/core/timed.hpp"
#include "harness/core/util.hpp"
#include "reports/calibration.hpp"
#include "reports/report.hpp"
#include "reports/table.hpp"

namespace fb {

// ---- interruption ----

namespace {
std::atomic<int> g_signal{0};

// The children of external commands run in process groups of their own, so
// a terminal's Ctrl-C does not reach them: the first signal tells every
// running command to end its group (SIGTERM, then SIGKILL: it returns within
// the 2 s), and an exit before they returned kills the groups first.
extern "C" void on_interrupt(int sig) {
  int expected = 0;
  if (!g_signal.compare_exchange_strong(expected, sig)) {  // second signal
    kill_processes_now();
    _exit(kExitInterruptedBase + sig);
  }
  cancel_processes();
}

// Cancels the running task's parallel loops on a signal; if they have not
// returned 2 s later, says so and exits (nothing was written yet).
class InterruptWatch {
 public:
  explicit InterruptWatch(tbb::task_group& tg) : tg_(tg), thread_([this] { watch(); }) {}
  ~InterruptWatch() {
    done_ = true;
    thread_.join();
  }

 private:
  void watch() {
    using namespace std::chrono;
    while (!done_) {
      if (const int sig = g_signal.load()) {
        tg_.cancel();
        const auto t0 = steady_clock::now();
        while (!done_ && steady_clock::now() - t0 < seconds(2)) std::this_thread::sleep_for(milliseconds(10));
        if (!done_) {
          std::fprintf(stderr, "\nfeatbench: %s; running cases abandoned, no report written\n",
                       Interrupted(sig).what());
          std::fflush(stderr);
          kill_processes_now();
          _exit(kExitInterruptedBase + sig);
        }
        return;
      }
      std::this_thread::sleep_for(milliseconds(20));
    }
  }
  tbb::task_group& tg_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};
}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int interrupt_signal() { return g_signal.load(); }

// ---- running ----

namespace {
// The one record of a task that could not run at all: failed, with the task's
// dataset named as the suite gave it.
json task_failure_record(const PlannedTask& t, const json& spec, const std::string& message) {
  json rec = new_record(t.task, CaseId{t.label, "task-failed", "", ""});
  rec["components"] = json::object();
  json ds = spec.is_object() ? spec.value("dataset", json()) : json();
  const std::string name = ds.is_string() ? ds.get<std::string>()
                           : ds.is_object() && ds.contains("name") && ds["name"].is_string()
                               ? ds["name"].get<std::string>()
                               : "";
  rec["dataset"] = {{"name", name},
                    {"params", ds.is_object() ? ds.value("params", json::object()) : json::object()},
                    {"item", ""}};
  rec["transform"] = {{"name", "none"}, {"params", json::object()}, {"level", nullptr}};
  fail_record(rec, "the task could not run (its other cases are missing): " + message);
  return rec;
}
}  // namespace

RunOutcome run_suite(Suite& suite, const RunSettings& settings, bool show_progress) {
  const int threads = settings.threads > 0 ? settings.threads : static_cast<int>(tbb::info::default_concurrency());
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  // Cases run in parallel; each component call runs single-threaded so that
  // timings are per core and library results cannot depend on scheduling.
  const int cv_threads = cv::getNumThreads();
  cv::setNumThreads(0);

  RunOutcome out;
  const std::string start = iso8601_utc_now();
  const Stopwatch sw;
  Progress progress(show_progress);
  json records = json::array();
  json metric_info = json::object();
  for (auto& t : suite.tasks) {
    t.plan->check_data();
  }
  reset_input_violation();
  reset_external_commands();
  reset_input_files();
  set_case_budget(settings.case_timeout_s);
  // The series policy holds for this run only (unit tests run suites and time calls in one process).
  struct MinTimeScope {
    double before = series_min_time();
    explicit MinTimeScope(double s) { set_series_min_time(s); }
    ~MinTimeScope() { set_series_min_time(before); }
  } min_time_scope(settings.min_time_s);
  // The total is known before the first case runs (a selection lowers it as tasks find their cases).
  long all_cases = 0;
  for (const auto& t : suite.tasks) all_cases += static_cast<long>(t.plan->case_count());
  progress.plan(suite.tasks.size(), all_cases);
  // Tasks run side by side, up to `threads` at once (one after another with
  // one thread), started in the suite's order, so that one task's serial
  // stages (a places world, a codebook's training, the last cases of its
  // loops) overlap another task's parallel loops. A task starts beside
  // running ones only while their memory estimates (footprint bytes) stay
  // within kSideBySideBytes together. Each task's records keep their slot:
  // the report's order is the suite's, and every case's numbers are its own
  // (each is seeded per case), whatever ran beside it. (Not wrapped in
  // tbb::this_task_arena::isolate: measured, an isolated task's calls took
  // twice the CPU time at --threads 1, 100 vs 47 CPU-s for the default suite.)
  constexpr double kSideBySideBytes = 2.0 * 1024 * 1024 * 1024;
  struct Slot {
    std::vector<json> done;
    bool failed = false;
    double bytes = 0;
  };
  const size_t n_tasks = suite.tasks.size();
  std::vector<Slot> slots(n_tasks);
  for (size_t ti = 0; ti < n_tasks; ++ti) slots[ti].bytes = suite.tasks[ti].plan->footprint().bytes;
  std::mutex mu;
  size_t next = 0;
  int running = 0;
  double running_bytes = 0;
  tbb::task_group tg;
  std::function<void()> start_more;  // under mu
  auto run_one = [&](size_t ti) {
    auto& t = suite.tasks[ti];
    Slot& slot = slots[ti];
    {
      std::unique_ptr<Progress> task_progress = progress.task(t.label, static_cast<long>(t.plan->case_count()));
      try {
        if (!interrupt_signal()) slot.done = t.plan->run(settings, *task_progress);
      } catch (const std::exception& e) {
        // A task that fails as a whole (its data cannot be read after all, a
        // bug) fails its own block: the other tasks' cases are kept.
        if (!interrupt_signal()) {
          const bool data = dynamic_cast<const InputError*>(&e) != nullptr;
          slot.failed = true;
          slot.done = {task_failure_record(t, suite.spec["tasks"][t.index],
                                           (data ? "" : "internal error: ") + std::string(e.what()))};
        }
      }
    }
    // The checkpoint (run --resume) gets the cases of tasks that finish them only at their end
    // (it ignores the ones it was told as they finished).
    // A task that failed as a whole is not checkpointed: a resume runs it again.
    for (size_t i = 0; i < slot.done.size() && !slot.failed && !interrupt_signal(); ++i)
      settings.record_done(slot.done[i].contains("case_index") ? slot.done[i]["case_index"].get<size_t>() : i,
                           slot.done[i]);
  };
  start_more = [&] {
    while (next < n_tasks && !interrupt_signal() && running < threads &&
           (running == 0 || running_bytes + slots[next].bytes <= kSideBySideBytes)) {
      const size_t ti = next++;
      ++running;
      running_bytes += slots[ti].bytes;
      // A thread waiting inside one task's loops may pick up another whole
      // task meanwhile: tasks hold no lock across their loops.
      tg.run([&, ti] {
        // A task may start on a thread that waits inside another task's timed
        // call (a worker picks up whatever is queued): it then runs as a
        // segment of its own, kept out of that call's CPU figures, as a loop
        // chunk is (harness/core/parallel.hpp); elsewhere it is not measured.
        // Its wall time cannot be kept out; the call's wall_ms includes it.
        detail::run_chunk(nullptr, [&] { run_one(ti); });
        std::lock_guard<std::mutex> lock(mu);
        --running;
        running_bytes -= slots[ti].bytes;
        start_more();
      });
    }
  };
  {
    // The tasks' parallel loops run inside the group, so that a signal can
    // cancel them (no new case starts).
    InterruptWatch watch(tg);
    {
      std::lock_guard<std::mutex> lock(mu);
      start_more();
    }
    tg.wait();
  }
  // Every task ended in a critical section of `mu` after writing its slot;
  // taking it once more orders those writes before the reads below for
  // ThreadSanitizer too (it does not see oneTBB's own synchronisation: the
  // uninstrumented libtbb.so), and start_more goes while it is held.
  std::unique_lock<std::mutex> finished(mu);
  start_more = nullptr;
  finished.unlock();
  if (const int sig = interrupt_signal()) throw Interrupted(sig);
  for (auto& slot : slots)
    for (auto& r : slot.done) records.push_back(std::move(r));
  progress.finish();
  cv::setNumThreads(cv_threads);
  // A component that wrote into a shared input may have changed cases other
  // than its own: no report is better than a wrong one.
  if (const std::string v = input_violation(); !v.empty())
    throw std::logic_error(v + "; the run's numbers cannot be trusted, no report written");
  for (const auto& r : records) {
    ++out.cases;
    if (r["status"] != "ok") ++out.failed;
  }
  const double wall_s = sw.wall_ms() / 1e3;
  json prov = provenance(settings.seed, threads, settings.repetitions, suite.hash, start, iso8601_utc_now());
  prov["wall_s"] = wall_s;
  prov["case_timeout_s"] = settings.case_timeout_s;
  prov["min_time_s"] = settings.min_time_s;
  prov["plugins"] = suite.plugins;
  // The external commands the run's components ran (template, program, an
  // example command line, start-up cost); [] when none.
  json commands = external_commands();  // in the order tasks side by side noted them: sorted
  std::sort(commands.begin(), commands.end(), [](const json& a, const json& b) { return a.dump() < b.dump(); });
  prov["external_commands"] = commands;
  // Every input file read (path, bytes, SHA-256) and the roots of datasets read from disk.
  prov["inputs"] = input_files_json();
  // Machine speed for `compare --normalize`, measured after the cases so it
  // sees the machine in the state the cases ran in (about 0.1 s).
  prov["calibration"] = calibrate();
  json tasks = json::array();
  for (const auto& t : suite.tasks)
    tasks.push_back({{"task", t.task},
                     {"label", t.label},
                     {"options", t.options.params.values()},
                     {"metrics", t.metrics},
                     {"headline_metrics", t.headline}});
  json skipped = json::array();
  for (const auto& k : suite.skipped) skipped.push_back(k.to_json());
  out.report = json{{"schema_version", kReportSchemaVersion},
                    {"tool", "featbench"},
                    {"suite",
                     {{"name", suite.name},
                      {"source", suite.source},
                      {"hash", suite.hash},
                      {"tasks", tasks},
                      {"skipped_tasks", skipped},
                      {"spec", suite.spec}}},
                    {"provenance", prov},
                    {"summary", {{"cases", out.cases}, {"failed", out.failed}}},
                    {"records", records},
                    {"components", summarise(records)}};
  return out;
}

json summarise(const json& records) {
  struct Acc {
    json head;
    long cases = 0, failed = 0;
    std::map<std::string, std::pair<double, long>> sums;  // metric -> (sum, n)
    std::map<std::string, std::vector<double>> times;     // timing key -> medians
  };
  std::map<std::string, Acc> acc;
  for (const auto& r : records) {
    const std::string key = r["label"].get<std::string>() + "|" + r["components"].dump();
    Acc& a = acc[key];
    if (a.cases == 0) a.head = {{"task", r["task"]}, {"label", r["label"]}, {"components", r["components"]}};
    ++a.cases;
    if (r["status"] != "ok") {
      ++a.failed;
      continue;
    }
    for (auto it = r["metrics"].begin(); it != r["metrics"].end(); ++it)
      if (it->is_number()) {
        auto& s = a.sums[it.key()];
        s.first += it->get<double>();
        ++s.second;
      }
    for (auto it = r["timing"].begin(); it != r["timing"].end(); ++it)
      if (it->contains("wall_ms") && (*it)["wall_ms"].is_object())
        a.times[it.key()].push_back((*it)["wall_ms"]["median"].get<double>());
  }
  json out = json::array();
  for (auto& [k, a] : acc) {
    json s = a.head;
    s["cases"] = a.cases;
    s["failed"] = a.failed;
    json means = json::object();
    for (const auto& [m, sn] : a.sums) means[m] = sn.first / sn.second;
    s["mean_metrics"] = means;
    json t = json::object();
    for (const auto& [m, v] : a.times) t[m] = {{"median_of_medians_ms", median(v)}};
    s["timing"] = t;
    out.push_back(s);
  }
  return out;
}

std::string human_summary(const json& report, const Registry& reg) {
  std::ostringstream os;
  os << "featbench: suite '" << report["suite"]["name"].get<std::string>() << "', "
     << report["summary"]["cases"].get<long>() << " cases, " << report["summary"]["failed"].get<long>() << " failed, "
     << std::fixed << std::setprecision(1) << report["provenance"]["wall_s"].get<double>() << " s on "
     << report["provenance"]["threads"].get<int>() << " threads\n";
  if (const json* sk = report["suite"].contains("skipped_tasks") ? &report["suite"]["skipped_tasks"] : nullptr;
      sk && !sk->empty()) {
    os << "skipped: ";
    for (size_t i = 0; i < sk->size(); ++i)
      os << (i ? ", " : "") << (*sk)[i]["label"].get<std::string>() << " (" << (*sk)[i]["reason"].get<std::string>()
         << ")";
    os << "\n";
  }
  // A row's name: its components by role (the order tables and figures use),
  // a display alias ("as") for its name; the name column fits each task's longest.
  auto row_name = [](const json& c) {
    std::string name;
    for (const auto& role : component_role_order(c["components"]))
      name += (name.empty() ? "" : " + ") +
              c["components"][role].value("as", c["components"][role]["name"].get<std::string>());
    return name;
  };
  // Rows of one task with the same names (a component under several
  // parameter sets) get the parameters that tell them apart.
  const json& comps = report["components"];
  std::vector<std::string> base(comps.size());
  for (size_t i = 0; i < comps.size(); ++i) base[i] = row_name(comps[i]);
  std::vector<std::string> names = base;
  for (size_t i = 0; i < comps.size(); ++i) {
    std::vector<size_t> same;
    for (size_t j = 0; j < comps.size(); ++j)
      if (base[j] == base[i] && comps[j]["label"] == comps[i]["label"]) same.push_back(j);
    if (same.size() < 2) continue;
    std::string extra;
    for (auto role = comps[i]["components"].begin(); role != comps[i]["components"].end(); ++role) {
      if (!role->contains("params") || !(*role)["params"].is_object()) continue;
      for (auto it = (*role)["params"].begin(); it != (*role)["params"].end(); ++it) {
        bool differs = false;
        for (size_t j : same) {
          const json& o = comps[j]["components"];
          differs |= !o.contains(role.key()) || !o[role.key()].contains("params") ||
                     o[role.key()]["params"].value(it.key(), json()) != *it;
        }
        if (differs)
          extra +=
              (extra.empty() ? "" : ",") + it.key() + "=" + (it->is_string() ? it->get<std::string>() : it->dump());
      }
    }
    if (!extra.empty()) names[i] += " [" + extra + "]";
  }
  std::map<std::string, size_t> name_width;
  for (size_t i = 0; i < comps.size(); ++i) {
    size_t& w = name_width[comps[i]["label"].get<std::string>()];
    w = std::max({w, size_t{36}, names[i].size()});
  }
  std::string last_label;
  json columns;
  int width = 36;
  for (size_t ci = 0; ci < comps.size(); ++ci) {
    const json& c = comps[ci];
    const std::string label = c["label"];
    width = static_cast<int>(name_width[label]);
    if (label != last_label) {
      // Each task declares the metrics and the timing its summary shows
      // (ComponentInfo::extra["summary"]: {"metrics": [[name, header]...], "timing": key}).
      const ComponentInfo* info = reg.find(c["task"].get<std::string>(), "task");
      columns = info && info->extra.contains("summary") ? info->extra["summary"] : json{{"metrics", json::array()}};
      os << "\n[" << label << "] (" << c["task"].get<std::string>() << ")\n";
      os << std::left << std::setw(width + 2) << "  components" << std::right << std::setw(7) << "cases" << std::setw(7)
         << "failed";
      for (const auto& m : columns["metrics"]) os << std::setw(11) << m[1].get<std::string>();
      if (columns.contains("timing")) os << std::setw(11) << "ms";
      os << "\n";
      last_label = label;
    }
    const std::string& name = names[ci];
    os << "  " << std::left << std::setw(width) << name << std::right << std::setw(7) << c["cases"].get<long>()
       << std::setw(7) << c["failed"].get<long>();
    for (const auto& m : columns["metrics"]) {
      const auto& mm = c["mean_metrics"];
      const std::string key = m[0];
      std::ostringstream v;
      if (!mm.contains(key)) v << "-";
      else v << std::fixed << std::setprecision(key.rfind("n_", 0) == 0 ? 0 : 3) << mm[key].get<double>();
      os << std::setw(11) << v.str();
    }
    if (columns.contains("timing")) {
      const std::string tk = columns["timing"];
      std::ostringstream v;
      if (c["timing"].contains(tk))
        v << std::fixed << std::setprecision(2) << c["timing"][tk]["median_of_medians_ms"].get<double>();
      else v << "-";
      os << std::setw(11) << v.str();
    }
    os << "\n";
  }
  return os.str();
}

}  // namespace fb

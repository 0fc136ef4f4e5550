#pragma once
// A task is a benchmark (repeatability2d, later matching2d, edges2d, ...): it
// validates its block of a suite, expands it into cases, runs them in parallel
// and returns one JSON record per case (layout: reports/REPORT_FORMAT.md).
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "harness/core/footprint.hpp"
#include "harness/core/registry.hpp"

namespace fb {

// harness/core/timed.hpp
struct ChildTiming;
struct Samples;
struct MeterReading;

struct RunSettings {
  std::uint64_t seed = 1;
  int repetitions = 3;  // timed repetitions of every component call: the most a series runs
  // A series stops early once its calls have taken this long (seconds of
  // wall time; 0: always `repetitions` calls): harness/core/timed.hpp.
  double min_time_s = 0.5;
  int threads = 0;  // 0: all cores
  // Budget of each timed series of component calls (seconds; 0: none): past
  // it the case fails with the reason and the run goes on (harness/core/timed.hpp).
  double case_timeout_s = 600;
  // Which cases run (run --filter, --shard, --resume: harness/app/selection.hpp);
  // empty: every case. It sees the case's position k among its task's cases
  // (the full run's order, the record's case_index) and the record's skeleton
  // (case_id, label, components), and is called from parallel loops. Tasks ask
  // runs() before a case's own work and leave the unselected out (keep_selected).
  std::function<bool(size_t k, const json& record)> select;
  bool runs(size_t k, const json& record) const { return !select || select(k, record); }
  // Told each finished case as it finishes (run's checkpoint for --resume),
  // with its position k among the task's cases; from parallel loops. Tasks
  // that finish their records only at their end leave it to the runner.
  std::function<void(size_t k, const json& record)> finished;
  void record_done(size_t k, const json& record) const {
    if (finished) finished(k, record);
  }
};

// Progress on stderr for anything that takes more than a few seconds.
// One overall line: task k of N (k: the tasks started so far; the label of the
// latest), cases done / total (the total of every task's case_count() before
// the first case runs, less the cases a selection leaves out as tasks find
// them), elapsed, and an ETA from the running cost per case (the running
// tasks' shares counted from their steps). Redrawn in place on a terminal, a
// plain line every 10 s otherwise (CI logs). Tasks that run side by side
// (harness/app/runner.cpp) each report to a child of the run's Progress.
class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled) {}
  ~Progress();
  // The whole run, before its first task: its tasks and their cases.
  void plan(size_t tasks, long cases);
  // A new task with `cases` cases: its step counts restart (one task at a time).
  void begin(const std::string& label, long cases = 0);
  // A task that runs beside others: its own steps, its end counted here.
  std::unique_ptr<Progress> task(const std::string& label, long cases);
  void add_total(long n) { total_ += n; }
  void tick(long n = 1);
  // The current task ended with `kept` of its `cases` cases (the rest not selected).
  void task_done(long cases, long kept);
  void finish();

 private:
  void print_locked(double now, bool force);
  double running_share_locked() const;  // running tasks' cases done, from their steps
  bool enabled_;
  Progress* parent_ = nullptr;
  std::atomic<long> total_{0}, done_{0};
  std::mutex mu_;
  double last_print_ = -1e9;
  double start_ = -1;
  bool printed_ = false;
  std::string label_;
  size_t tasks_ = 0, task_ = 0;
  long cases_total_ = 0, cases_done_ = 0, task_cases_ = 0;
  std::vector<Progress*> running_;  // children not yet done
};

class TaskPlan {
 public:
  virtual ~TaskPlan() = default;
  virtual size_t case_count() const = 0;
  // Checks that the data the plan needs is there (files exist), without loading it.
  virtual void check_data() const = 0;
  // Its size before anything runs, for the suite's limits (harness/core/footprint.hpp).
  virtual Footprint footprint() const { return {}; }
  // Runs every case. A component that throws fails its cases only.
  virtual std::vector<json> run(const RunSettings& s, Progress& progress) = 0;
};

class Task {
 public:
  virtual ~Task() = default;
  // `spec` is the task's object in the suite, `path` its JSON path, `options`
  // its resolved "options". Throws InputError naming the JSON path.
  virtual std::unique_ptr<TaskPlan> plan(const json& spec, const std::string& path, const ParamSet& options,
                                         const Registry& reg) const = 0;
};

template <>
struct Kind<Task> {
  static constexpr const char* name = "task";
  static constexpr const char* what = "task";
};

// The identity of a case, the record's "case_id": its parts joined by '/',
// empty parts left out. Every task builds its ids through this one type.
struct CaseId {
  std::string label;       // the task's label in the suite
  std::string components;  // the components' labels (component_label), joined by '+' where several
  std::string item;        // the dataset item, or the dataset for whole-dataset cases
  std::string pair;        // "transform@level", a pair's or a route's id; empty when the case has none
  std::string str() const;
};

// Common record skeleton (task, label, status) shared by every task.
json new_record(const std::string& task, const CaseId& id);
// Sets metrics[name] = v, or null plus null_reasons[name] = reason when v is not finite.
void set_metric(json& record, const std::string& name, double v, const std::string& reason);
// Timing entry from per-repetition samples. With `child` (a component that
// ran processes: external commands), also child_cpu_ms, child_wall_ms,
// processes_per_call and process_start (REPORT_FORMAT.md: timing).
json timing_json(const std::vector<double>& wall_ms, const std::vector<double>& cpu_ms,
                 const ChildTiming* child = nullptr);
// The same from a stage's measured samples (Meter, harness/core/timed.hpp):
// with their minor faults and peak-memory growth.
json timing_json(const Samples& s);
json timing_json(const MeterReading& r);
void fail_record(json& record, const std::string& message);
// A task's records in its full-run order, null where runs() said no: drops the
// null and the unselected ones; with a selection each kept record gets
// "case_index" (its position k), which merge uses to restore a full run's
// order. Tells `progress` how many were kept.
void keep_selected(const RunSettings& s, std::vector<json>& records, Progress& progress);
// Writes the classification metrics (harness/metrics/classification.hpp) of
// confusion matrix c[truth][predicted] over `classes` (default: the
// range-scan classes; harness/tasks/classification3d.cpp) into rec:
// per-class precision / recall (with its 95% Wilson interval) / IoU / F1 /
// polygons (support), overall_accuracy (with its interval), mean_iou,
// mean_f1, and rec["confusion"]. Returns rec.
json classification_metrics(json& rec, const std::vector<std::vector<double>>& c,
                            const std::vector<std::string>& classes);
json classification_metrics(json& rec, const std::vector<std::vector<double>>& c);

// Short display name of a component: its name, plus the parameters the suite set.
std::string component_label(const ComponentRef& ref);

}  // namespace fb

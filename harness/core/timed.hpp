#pragma once
// Component calls timed over repetitions, within the case time budget.
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "harness/core/parallel.hpp"
#include "harness/core/process.hpp"
#include "harness/core/util.hpp"

namespace fb {

// A case's timed series of calls ran past the budget (RunSettings::case_timeout_s).
class CaseTimeout : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The budget of one timed series of component calls, in seconds (0: none).
// run_suite sets it from --case-timeout or the suite's "case_timeout_s".
void set_case_budget(double seconds);
double case_budget();
// Throws CaseTimeout if `elapsed_s` is over the budget; `done` of `reps` calls ran.
void check_case_budget(double elapsed_s, int done, int reps);

// The series length policy (as Google Benchmark's --benchmark_min_time with a
// maximum count): a timed series repeats the call until its calls together
// have taken `min_time_s` of wall time or `reps` calls have run, whichever
// comes first; at least one call. A cheap call thus gets `reps` samples and an
// expensive one (an O(n^2) match of 16k descriptors) is not repeated
// needlessly. run_suite sets it from --min-time (RunSettings::min_time_s);
// 0 (the default of a bare process, as in unit tests): always `reps` calls.
void set_series_min_time(double seconds);
double series_min_time();

// Component objects built inside a timed call (a library object the
// component keeps per thread, built on a thread's first call: ObjectPool in
// harness/core/pool.hpp) are timed apart: the builder adds its cost here and
// timed_repetitions takes it out of the call's time and reports it as setup.
struct SetupCosts {
  double wall_ms = 0, cpu_ms = 0;
  long count = 0;
};
SetupCosts& this_thread_setup_costs();

// This thread's resource counters (getrusage RUSAGE_THREAD; ru_maxrss is the
// process's peak resident set, the kernel keeps no per-thread peak).
struct ResourceSample {
  long minor_faults = 0;
  long max_rss_kb = 0;
};
ResourceSample this_thread_resources();

// What the calls of a timed series cost beyond this thread's clocks: per call
// the minor page faults of the threads that worked for it (attributed as the
// CPU time is: harness/core/parallel.hpp) and the growth of the process's peak
// resident set (the memory the call added above any earlier peak, in KiB;
// under concurrency other threads' calls add to it too), the component objects
// built during the calls (SetupCosts, excluded from the call times), and what
// the calls spent in child processes (external commands,
// harness/core/process.hpp). This thread's CPU clock does not see a child's
// CPU time, so it is recorded apart: per call, the children's user + system
// CPU (wait4) and their own wall time (spawn to exit), and the start-up cost
// the component measured.
struct ChildTiming {
  std::vector<double> cpu_ms, wall_ms;  // one per call, when any call started a process
  long processes = 0;                   // over all calls
  ProcessStart start;
  std::vector<double> minor_faults, rss_growth_kb;  // one per call
  SetupCosts setup;                                 // over all calls
  bool any() const { return processes > 0; }
};

// Calls f() up to `reps` times (the series length policy above), timing each
// call (wall time, and the CPU time of every thread that worked for the call:
// the attribution of harness/core/parallel.hpp) into `wall` / `cpu`, and returns the
// first call's result. Once the calls together have taken longer than the
// case budget it stops and throws CaseTimeout: the case fails with that
// reason and the run goes on. A single call is not interrupted; its cost is
// known when it returns. With `child`, the call's resource figures and the
// child processes each call ran are recorded into it as well.
template <class F>
auto timed_repetitions(int reps, std::vector<double>& wall, std::vector<double>& cpu, ChildTiming* child, F&& f) {
  using R = std::decay_t<decltype(f())>;
  double total_ms = 0;
  const double min_ms = series_min_time() * 1e3;
  ChildCosts before;
  SetupCosts setup0;
  ResourceSample res0;
  auto start = [&] {
    if (child) {
      before = this_thread_child_costs();
      res0 = this_thread_resources();
    }
    setup0 = this_thread_setup_costs();
  };
  // Whether another call is due after `done` calls.
  auto account = [&](const Stopwatch& sw, const CpuAccount& used, int done) {
    const double c = used.cpu_ms(), w = sw.wall_ms();
    const SetupCosts& s1 = this_thread_setup_costs();
    cpu.push_back(c - (s1.cpu_ms - setup0.cpu_ms));
    wall.push_back(w - (s1.wall_ms - setup0.wall_ms));
    if (child) {
      const ResourceSample res1 = this_thread_resources();
      child->minor_faults.push_back(static_cast<double>(used.minor_faults.load()));
      child->rss_growth_kb.push_back(static_cast<double>(res1.max_rss_kb - res0.max_rss_kb));
      child->setup.wall_ms += s1.wall_ms - setup0.wall_ms;
      child->setup.cpu_ms += s1.cpu_ms - setup0.cpu_ms;
      child->setup.count += s1.count - setup0.count;
      const ChildCosts& after = this_thread_child_costs();
      child->cpu_ms.push_back(after.cpu_ms - before.cpu_ms);
      child->wall_ms.push_back(after.wall_ms - before.wall_ms);
      child->processes += after.processes - before.processes;
      if (after.processes > before.processes) child->start = after.start;
    }
    total_ms += w;
    check_case_budget(total_ms / 1e3, done, reps);
    return done < reps && !(min_ms > 0 && total_ms >= min_ms);
  };
  if constexpr (std::is_void_v<R>) {
    for (int r = 0;; ++r) {
      start();
      CpuAccount used;
      Stopwatch sw;
      {
        AttributedSegment segment(&used);
        f();
      }
      if (!account(sw, used, r + 1)) break;
    }
  } else {
    R first{};
    for (int r = 0;; ++r) {
      start();
      CpuAccount used;
      Stopwatch sw;
      {
        AttributedSegment segment(&used);
        R v = f();
        if (r == 0) first = std::move(v);
      }
      if (!account(sw, used, r + 1)) break;
    }
    return first;
  }
}

// One stage measured once, as a timed call is (an evaluation, a training, one
// step of a filter; work that is not a component call repeated by the
// series policy): from construction to stop(), its wall time, the CPU time
// and minor page faults of every thread that worked for it, and the growth of
// the process's peak resident set. Started and stopped on one thread; a
// Meter opened inside another is taken out of the outer one's CPU figures
// only when it is a loop chunk (AttributedSegment), so stop it before
// starting the next stage.
struct MeterReading {
  double wall_ms = 0, cpu_ms = 0, minor_faults = 0, rss_growth_kb = 0;
  MeterReading& operator+=(const MeterReading& o);  // stages one after the other
};
class Meter {
 public:
  using Reading = MeterReading;
  Meter();
  Meter(const Meter&) = delete;
  Meter& operator=(const Meter&) = delete;
  // Ends the measurement; a second call returns the same figures.
  const Reading& stop();

 private:
  CpuAccount used_;
  Stopwatch sw_;
  long rss0_kb_;
  AttributedSegment segment_;
  bool stopped_ = false;
  Reading r_;
};

// A stage's samples (one Reading per measured call or step) in the form
// timing_json (harness/tasks/task.hpp) writes: wall, cpu, and the resource
// figures in `resources`.
struct Samples {
  std::vector<double> wall, cpu;
  ChildTiming resources;
  void add(const Meter::Reading& r);
  Samples() = default;
  explicit Samples(const Meter::Reading& r) { add(r); }
};

template <class F>
auto timed_repetitions(int reps, std::vector<double>& wall, std::vector<double>& cpu, F&& f) {
  return timed_repetitions(reps, wall, cpu, static_cast<ChildTiming*>(nullptr), std::forward<F>(f));
}

}  // namespace fb

#pragma once
// Component calls timed over repetitions, within the case time budget.
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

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

// What the calls of a timed series spent in child processes (external
// commands, harness/core/process.hpp). This thread's CPU clock does not see
// a child's CPU time, so it is recorded apart: per call, the children's user
// + system CPU (wait4) and their own wall time (spawn to exit), and the
// start-up cost the component measured.
struct ChildTiming {
  std::vector<double> cpu_ms, wall_ms;  // one per call, when any call started a process
  long processes = 0;                   // over all calls
  ProcessStart start;
  bool any() const { return processes > 0; }
};

// Calls f() `reps` times, timing each call (wall, and this thread's CPU) into
// `wall` / `cpu`, and returns the first call's result. Once the calls together
// have taken longer than the case budget it stops and throws CaseTimeout: the
// case fails with that reason and the run goes on. A single call is not
// interrupted; its cost is known when it returns. With `child`, the child
// processes each call ran are timed into it as well.
template <class F>
auto timed_repetitions(int reps, std::vector<double>& wall, std::vector<double>& cpu, ChildTiming* child, F&& f) {
  using R = std::decay_t<decltype(f())>;
  double total_ms = 0;
  ChildCosts before;
  auto start = [&] {
    if (child) before = this_thread_child_costs();
  };
  auto account = [&](const Stopwatch& sw, int done) {
    cpu.push_back(sw.cpu_ms());
    wall.push_back(sw.wall_ms());
    if (child) {
      const ChildCosts& after = this_thread_child_costs();
      child->cpu_ms.push_back(after.cpu_ms - before.cpu_ms);
      child->wall_ms.push_back(after.wall_ms - before.wall_ms);
      child->processes += after.processes - before.processes;
      if (after.processes > before.processes) child->start = after.start;
    }
    total_ms += wall.back();
    check_case_budget(total_ms / 1e3, done, reps);
  };
  if constexpr (std::is_void_v<R>) {
    for (int r = 0; r < reps; ++r) {
      start();
      Stopwatch sw;
      f();
      account(sw, r + 1);
    }
  } else {
    R first{};
    for (int r = 0; r < reps; ++r) {
      start();
      Stopwatch sw;
      R v = f();
      if (r == 0) first = std::move(v);
      account(sw, r + 1);
    }
    return first;
  }
}

template <class F>
auto timed_repetitions(int reps, std::vector<double>& wall, std::vector<double>& cpu, F&& f) {
  return timed_repetitions(reps, wall, cpu, static_cast<ChildTiming*>(nullptr), std::forward<F>(f));
}

}  // namespace fb

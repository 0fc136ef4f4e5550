#pragma once
// Runs a validated suite: every task's cases in parallel (TBB, --threads),
// then assembles the report (provenance, records, per-component summaries).
#include <string>

#include "harness/app/suite.hpp"

namespace fb {

struct RunOutcome {
  json report;
  size_t cases = 0, failed = 0;
};

// Settings with seed/repetitions already overridden from the command line.
// After SIGINT/SIGTERM (once install_interrupt_handlers() ran) no new case
// starts; run_suite throws Interrupted as soon as the running ones return, and
// if they have not within 2 s the process exits with 128 + signal. Nothing is
// written either way.
RunOutcome run_suite(Suite& suite, const RunSettings& settings, bool progress);

// SIGINT and SIGTERM set a flag that run_suite watches; a second signal exits at once.
void install_interrupt_handlers();
// The signal received (0: none).
int interrupt_signal();

// Per-component summaries: for each (task label, component set), the case
// counts and the mean of every numeric metric over the successful cases.
json summarise(const json& records);

// Short human summary of a report, one line per (task, component).
std::string human_summary(const json& report, const Registry& reg);

}  // namespace fb

#pragma once
// Runs a validated suite: every task's cases in parallel (TBB, --threads),
// then assembles the report (provenance, records, per-component summaries).
#include <string>

#include "harness/suite.hpp"

namespace fb {

struct RunOutcome {
  json report;
  size_t cases = 0, failed = 0;
};

// Settings with seed/repetitions already overridden from the command line.
RunOutcome run_suite(Suite& suite, const RunSettings& settings, bool progress);

// Per-component summaries: for each (task label, component set), the case
// counts and the mean of every numeric metric over the successful cases.
json summarise(const json& records);

// Short human summary of a report, one line per (task, component).
std::string human_summary(const json& report);

}  // namespace fb

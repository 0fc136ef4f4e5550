#pragma once
// Runs a suite given as JSON text (seed 1, one repetition, `threads` 0 = all)
// and returns its report: the helper of the task tests of issue 13.
#include <string>

#include "harness/app/builtin.hpp"
#include "harness/app/runner.hpp"
#include "harness/app/suite.hpp"

namespace fbtest {

inline fb::json run_suite_text(const std::string& text, int threads = 0) {
  fb::Suite s = fb::parse_suite(text, "t.json", fb::builtin_registry());
  fb::RunSettings rs;
  rs.seed = 1;
  rs.repetitions = 1;
  rs.threads = threads;
  return fb::run_suite(s, rs, false).report;
}

}  // namespace fbtest

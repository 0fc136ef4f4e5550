#pragma once
// Runs a suite given as JSON text (seed 1, one repetition, `threads` 0 = all)
// and returns its report: the helper of the task tests of issue 13.
#include <string>

#include "harness/app/builtin.hpp"
#include "harness/app/runner.hpp"
#include "harness/app/suite.hpp"
#include "harness/core/errors.hpp"

namespace fbtest {

inline fb::json run_suite_text(const std::string& text, int threads = 0) {
  fb::Suite s = fb::parse_suite(text, "t.json", fb::builtin_registry());
  fb::RunSettings rs;
  rs.seed = 1;
  rs.repetitions = 1;
  rs.threads = threads;
  return fb::run_suite(s, rs, false).report;
}

// The one-line message parsing a suite given as text raises ("" when it parses).
inline std::string suite_error(const std::string& text) {
  try {
    fb::parse_suite(text, "s.json", fb::builtin_registry());
  } catch (const fb::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace fbtest

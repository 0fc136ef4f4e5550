// Fuzz target: suite parsing and validation (parse_suite + every plan's
// check_data), as `featbench validate` and `run` do it. A suite is untrusted
// input: whatever the bytes, the answer is a suite or an InputError (exit 2).
// Any other exception, a crash, a sanitizer report, a hang or an allocation
// beyond the fuzzer's limits is a finding. Built with libFuzzer in the
// sanitizer build (scripts/sanitize.sh fuzz); in every build the replay driver
// runs the corpus in fuzz/corpus/suite as a regression test.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "harness/app/builtin.hpp"
#include "harness/core/errors.hpp"
#include "harness/app/suite.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    fb::Suite s = fb::parse_suite(text, "fuzz.json", fb::builtin_registry());
    for (auto& t : s.tasks) t.plan->check_data();
    (void)s.case_count();
  } catch (const fb::InputError&) {
    // the documented answer to bad input
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_suite: not an InputError: %s\n", e.what());
    std::abort();
  }
  return 0;
}

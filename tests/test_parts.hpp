#pragma once
// Tests of an optional part (README: Build options) in a build without it:
// skipped with the reason, never silently missing. FBTEST_REQUIRE(PCL) as the
// first statement of a test body; a test file that calls PCL or CGAL itself
// compiles that code under #if FB_BUILT(PCL) and keeps the test names.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "harness/app/builtin.hpp"
#include "harness/core/build_options.hpp"

#define FBTEST_REQUIRE(PART) \
  if (!FB_BUILT(PART)) GTEST_SKIP() << "needs featbench built with FEATBENCH_WITH_" #PART "=ON"

namespace fbtest {

// Whether the optional part named as in suites ("pcl", "cgal") is built.
inline bool part_built(const std::string& part) {
  for (const auto& p : fb::kOptionalParts)
    if (part == p.name) return p.built;
  ADD_FAILURE() << "no optional part '" << part << "'";
  return false;
}

// `names` of `kind` without the optional components this build lacks: what
// the built-in registry has, from the list of a build with every part.
inline std::vector<std::string> built_only(const std::string& kind, std::vector<std::string> names) {
  std::vector<std::string> out;
  const auto optional = fb::builtin_optional_components();
  for (const auto& n : names) {
    bool keep = true;
    for (const auto& c : optional)
      if (kind == c.kind && n == c.name && !part_built(c.part)) keep = false;
    if (keep) out.push_back(n);
  }
  return out;
}

}  // namespace fbtest

#pragma once
// The featbench command line as a library call, for a user-owned main (as
// Google Benchmark's benchmark_main): every subcommand (list, run, validate,
// compare, table, plot, html) over the registry it is given.
//
//   int main(int argc, char** argv) {
//     fb::Registry r;
//     fb::register_builtin_components(r);  // harness/app/builtin.hpp
//     my_components(r);                    // the user's own
//     return fb::run_cli(argc, argv, r);
//   }
//
// Returns the process exit code (README: Exit codes). Plugins named on the
// command line or in a suite are added to `registry`.
#include "harness/core/registry.hpp"

namespace fb {

int run_cli(int argc, char** argv, Registry& registry);

}  // namespace fb

#!/usr/bin/env bash
# Command 2: set up, build everything (library, CLI, tests, benchmarks) and run ctest.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/setup.sh"
build_dir=${FEATBENCH_BUILD_DIR:-$root/build}
cd "$build_dir"
exec ctest --output-on-failure -j "$(nproc)" "$@"

#!/usr/bin/env bash
# Command 1: set up, build, then run featbench (default: the embedded default suite).
# Usage: scripts/run.sh [featbench arguments]   e.g. scripts/run.sh run --out report.json
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/setup.sh" featbench
build_dir=${FEATBENCH_BUILD_DIR:-$root/build}
if [ $# -eq 0 ]; then set -- run; fi
exec "$build_dir/featbench" "$@"

#!/usr/bin/env bash
# Sanitizer and fuzz checks (README: Guarantees), run by .ci/run after the tests.
# Usage: scripts/sanitize.sh [address] [thread] [fuzz]     (no argument: all three)
#   address  clang ASan + UBSan build in build-asan/ (with libFuzzer coverage, so the
#            fuzz targets come from the same objects): the whole ctest, then the CI suite,
#            whose records must equal the (GCC-built) baseline's: any-change gate.
#   thread   clang TSan build of the CLI in build-tsan/: the determinism suite at
#            --threads 2 (suppressions: tests/tsan.supp, each one explained).
#   fuzz     each fuzz target for FEATBENCH_FUZZ_SECONDS (default 30) on a copy of its
#            corpus in fuzz/corpus/ (needs build-asan/; new inputs are not kept).
# Exit status: non-zero on any sanitizer report, test failure or fuzz finding.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
if [ $# -eq 0 ]; then set -- address thread fuzz; fi
export FEATBENCH_EXTRA_PACKAGES="clang libclang-rt-14-dev"
export CC=clang CXX=clang++
# Leaks are not checked: OpenCV, TBB and VTK keep process-lifetime allocations.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
asan() {
  FEATBENCH_BUILD_DIR="$root/build-asan" \
    FEATBENCH_CMAKE_ARGS="-DFEATBENCH_SANITIZE=address -DFEATBENCH_FUZZ=ON -DFEATBENCH_BENCH=OFF" \
    "$root/scripts/setup.sh" featbench featbench_tests fuzz_suite fuzz_report
}
for step in "$@"; do
  case "$step" in
    address)
      echo "== sanitize: ASan + UBSan: ctest, CI suite" >&2
      asan
      (cd build-asan && ctest --output-on-failure -j "$(nproc)")
      build-asan/featbench run suites/ci.json --out build-asan/ci-report.json --quiet --threads 2
      # Another compiler (clang, -O1, instrumented) must give the baseline's numbers exactly.
      build-asan/featbench compare suites/ci-baseline.json build-asan/ci-report.json --rules suites/ci-rules.json \
        --timing warn --md-out build-asan/ci-compare.md >/dev/null ||
        { cat build-asan/ci-compare.md >&2; exit 1; }
      ;;
    thread)
      echo "== sanitize: TSan: determinism suite at --threads 2" >&2
      FEATBENCH_BUILD_DIR="$root/build-tsan" \
        FEATBENCH_CMAKE_ARGS="-DFEATBENCH_SANITIZE=thread -DFEATBENCH_BENCH=OFF" "$root/scripts/setup.sh" featbench
      TSAN_OPTIONS="suppressions=$root/tests/tsan.supp:halt_on_error=1:report_signal_unsafe=0" \
        build-tsan/featbench run suites/determinism.json --out build-tsan/determinism.json --quiet --threads 2
      # The check can fail: a planted race in a loop of fb::parallel_for must be reported.
      clang++ -std=c++17 -O1 -g -fsanitize=thread -I"$root" tests/tsan_selfcheck.cpp -o build-tsan/tsan_selfcheck -ltbb
      if TSAN_OPTIONS="suppressions=$root/tests/tsan.supp" build-tsan/tsan_selfcheck >/dev/null 2>build-tsan/selfcheck.log ||
        ! grep -q "data race" build-tsan/selfcheck.log; then
        echo "sanitize: TSan did not report the planted race of tests/tsan_selfcheck.cpp" >&2
        exit 1
      fi
      ;;
    fuzz)
      seconds=${FEATBENCH_FUZZ_SECONDS:-30}
      asan
      for t in suite report; do
        echo "== sanitize: fuzz_$t for ${seconds} s" >&2
        work=$(mktemp -d)
        cp fuzz/corpus/$t/* "$work/"
        # Findings are written to build-asan/fuzz-findings/ (add them to the corpus as regression tests).
        mkdir -p build-asan/fuzz-findings
        build-asan/fuzz/fuzz_$t -max_total_time="$seconds" -timeout=20 -rss_limit_mb=3072 -max_len=65536 \
          -artifact_prefix=build-asan/fuzz-findings/$t- -print_final_stats=1 "$work" 2>build-asan/fuzz_$t.log ||
          { tail -60 build-asan/fuzz_$t.log >&2; rm -rf "$work"; exit 1; }
        tail -12 build-asan/fuzz_$t.log >&2
        rm -rf "$work"
      done
      ;;
    *) echo "sanitize.sh: unknown step '$step' (address, thread, fuzz)" >&2; exit 2 ;;
  esac
done
echo "sanitize: $* passed" >&2

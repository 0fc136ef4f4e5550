#!/usr/bin/env bash
# featbench setup: install the Debian packages featbench needs (only those missing),
# configure a Release build in build/ and build the requested targets.
# Usage: scripts/setup.sh [TARGET...]   (no target: everything)
# Quick when already done: dpkg is only queried, cmake only re-runs what changed.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${FEATBENCH_BUILD_DIR:-$root/build}

packages=(
  g++ cmake make ninja-build pkg-config git ccache
  libopencv-dev opencv-doc
  libpcl-dev libcgal-dev libeigen3-dev
  nlohmann-json3-dev libbenchmark-dev libgtest-dev libgmock-dev libtbb-dev libcli11-dev libopenblas-dev libnanoflann-dev libmaxflow-dev libvalijson-dev
  gnuplot-nox chromium
  clang-format-14
  libzip-dev python3-opencv python3-numpy
)

# FEATBENCH_EXTRA_PACKAGES: more packages for a special build (scripts/sanitize.sh: clang).
if [ -n "${FEATBENCH_EXTRA_PACKAGES:-}" ]; then
  read -r -a extra_packages <<<"$FEATBENCH_EXTRA_PACKAGES"
  packages+=("${extra_packages[@]}")
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'ok installed'; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "featbench setup: installing ${missing[*]}" >&2
  if [ "$(id -u)" -ne 0 ]; then
    echo "featbench setup: packages missing and not root; run as root or install: ${missing[*]}" >&2
    exit 2
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q >&2
  apt-get install -y -q --no-install-recommends "${missing[@]}" >&2
fi

# ccache, with paths taken relative to the checkout: a second clone on the same
# machine (CI's, a worktree) reuses the objects of the first.
export CCACHE_BASEDIR="$root"
# Debug-info builds (the sanitizer builds' -g1) would otherwise hash the build
# directory too, and never hit across clones.
export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-true}
export CCACHE_MAXSIZE=${CCACHE_MAXSIZE:-8G}
generator=()
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
  extra=()  # FEATBENCH_CMAKE_ARGS: more cache settings, e.g. -DFEATBENCH_SANITIZE=thread
  if [ -n "${FEATBENCH_CMAKE_ARGS:-}" ]; then read -r -a extra <<<"$FEATBENCH_CMAKE_ARGS"; fi
  launcher=()
  if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi
  cmake -S "$root" -B "$build_dir" "${generator[@]}" "${launcher[@]}" -DCMAKE_BUILD_TYPE=Release "${extra[@]}" >&2
fi
jobs=${FEATBENCH_JOBS:-$(nproc)}
if [ $# -gt 0 ]; then
  for t in "$@"; do cmake --build "$build_dir" --target "$t" -j "$jobs" >&2; done
else
  cmake --build "$build_dir" -j "$jobs" >&2
fi

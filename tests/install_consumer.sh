#!/usr/bin/env bash
# ctest install_consumer: featbench's installed package, consumed the way a
# user consumes it (README: Adding your own component).
#  1. cmake --install into a temporary prefix, which says which optional parts
#     (FEATBENCH_WITH_PCL, FEATBENCH_WITH_CGAL) it has;
#  2. every installed header compiles on its own (the public headers are
#     self-contained with OpenCV, Eigen, nlohmann-json and TBB only);
#  3. examples/own-detector configured and built against the prefix alone
#     (find_package(featbench)): a user-owned main and a run-time plugin;
#  4. the example's suite run with the user's binary and with the installed
#     featbench + the plugin: both succeed, and their metrics are identical
#     (featbench compare with any-change rules).
set -euo pipefail
build=$1
src=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/fb-install.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build" --prefix "$prefix" >"$work/install.log" 2>&1 || { cat "$work/install.log"; exit 1; }
for f in "$prefix/bin/featbench" "$prefix/lib/cmake/featbench/featbenchConfig.cmake" \
         "$prefix/lib/cmake/featbench/featbenchConfigVersion.cmake" "$prefix/include/featbench/featbench.hpp" \
         "$prefix/include/featbench/harness/core/version.hpp"; do
  [ -e "$f" ] || { echo "install_consumer: $f not installed"; exit 1; }
done
ls "$prefix"/lib/libfeatbench.so* >/dev/null
# The package says which optional parts it was built with (README: Build options),
# in CMake (featbench_WITH_PCL) and in C++ (FEATBENCH_WITH_PCL), as the build's cache has them.
for part in PCL CGAL; do
  v=$(sed -n "s/^FEATBENCH_WITH_$part:[A-Z]*=//p" "$build/CMakeCache.txt")
  case ${v^^} in OFF | 0 | NO | FALSE | N | IGNORE | NOTFOUND | "" | *-NOTFOUND) on=OFF one=0 ;; *) on=ON one=1 ;; esac
  grep -qx "set(featbench_WITH_$part $on)" "$prefix/lib/cmake/featbench/featbenchConfig.cmake" \
    || { echo "install_consumer: featbenchConfig.cmake lacks set(featbench_WITH_$part $on)"; exit 1; }
  grep -qx "#define FEATBENCH_WITH_$part $one" "$prefix/include/featbench/harness/core/build_options.hpp" \
    || { echo "install_consumer: build_options.hpp lacks FEATBENCH_WITH_$part $one"; exit 1; }
done

# 2. Each installed header on its own.
cxx=${FB_CXX:-${CXX:-c++}}
flags=${FB_EXAMPLE_FLAGS:-}
n=0
while IFS= read -r h; do
  rel=${h#"$prefix/include/featbench/"}
  printf '#include "%s"\n' "$rel" >"$work/one.cpp"
  "$cxx" -std=c++17 -fsyntax-only $flags -I"$prefix/include" -I"$prefix/include/featbench" \
    -I/usr/include/opencv4 -I/usr/include/eigen3 "$work/one.cpp" \
    || { echo "install_consumer: installed header $rel does not compile on its own"; exit 1; }
  n=$((n + 1))
done < <(find "$prefix/include/featbench" -name '*.hpp' | sort)
echo "install_consumer: $n installed headers compile on their own"

# 3. The example, against the prefix only.
launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S "$src/examples/own-detector" -B "$work/example" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_C_COMPILER="${FB_C:-${CC:-cc}}" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_MODULE_LINKER_FLAGS="$flags" "${launcher[@]}" >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/example" -j 2 >"$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }

# 4. The suite with the user's main, and with the installed featbench + the plugin.
cd "$work"
"$work/example/my-featbench" run "$src/examples/own-detector/suite.json" --quiet --out "$work/own.json"
"$prefix/bin/featbench" run "$src/examples/own-detector/suite.json" --quiet --out "$work/plugin.json" \
  --plugin "$work/example/libown_plugin.so"
cp "$src/suites/ci-rules.json" "$work/rules.json"
"$prefix/bin/featbench" compare "$work/own.json" "$work/plugin.json" --rules "$work/rules.json" >"$work/compare.md" \
  || { cat "$work/compare.md"; echo "install_consumer: main and plugin runs differ"; exit 1; }
python3 - "$work/own.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
own = [x for x in r["records"] if x["components"].get("detector", {}).get("name") == "shi-tomasi"]
assert own, "no shi-tomasi record"
bad = [x["case_id"] for x in own if x["status"] != "ok"]
assert not bad, "failed cases: %s" % bad
print("install_consumer: %d shi-tomasi records ok" % len(own))
PY
echo "install_consumer: ok"

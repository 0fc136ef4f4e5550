#!/usr/bin/env bash
# Formatting gate: every tracked C++ file (*.cpp, *.hpp, *.cpp.in) under the source
# directories must be left unchanged by clang-format with the repository's .clang-format.
# Usage: scripts/check_format.sh          check; exit 1 and list the files that differ
#        scripts/check_format.sh --fix    reformat those files in place
# Pinned to clang-format 14 (Debian 12: apt-get install clang-format-14): other major
# versions lay out some constructs differently, so the gate refuses to run with them.
# CLANG_FORMAT=/path/to/clang-format-14 overrides the binary.
# Exit status: 0 formatted, 1 some files differ, 2 clang-format 14 missing or failing.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

dirs=(harness datasets detectors descriptors classifiers reports tests bench fuzz)

cf=${CLANG_FORMAT:-}
if [ -z "$cf" ]; then
  for c in clang-format-14 clang-format; do
    if command -v "$c" >/dev/null 2>&1; then cf=$c; break; fi
  done
fi
if [ -z "$cf" ]; then
  echo "check_format: clang-format 14 not found (Debian 12: apt-get install clang-format-14)" >&2
  exit 2
fi
version=$("$cf" --version 2>/dev/null || true)
if ! [[ $version =~ version\ 14\. ]]; then
  echo "check_format: need clang-format 14, $cf says: ${version:-nothing}" >&2
  exit 2
fi

mapfile -d '' files < <(git ls-files -z -- "${dirs[@]}" | grep -zE '\.(cpp|hpp|cpp\.in)$')
if [ ${#files[@]} -eq 0 ]; then
  echo "check_format: no C++ files found under ${dirs[*]}" >&2
  exit 2
fi

if [ "${1:-}" = "--fix" ]; then
  "$cf" --style=file -i -- "${files[@]}"
  echo "check_format: formatted ${#files[@]} files with $version"
  exit 0
fi

bad=()
for f in "${files[@]}"; do
  # --dry-run -Werror: exit 1 with a diagnostic per change; a crash or a bad
  # .clang-format also fails, and is reported apart below.
  if ! out=$("$cf" --style=file --dry-run -Werror --ferror-limit=1 -- "$f" 2>&1); then
    if [[ $out == *"[-Wclang-format-violations]"* ]]; then
      bad+=("$f")
    else
      echo "check_format: clang-format failed on $f:" >&2
      echo "$out" >&2
      exit 2
    fi
  fi
done

if [ ${#bad[@]} -gt 0 ]; then
  echo "check_format: ${#bad[@]} of ${#files[@]} files are not formatted ($version):" >&2
  printf '  %s\n' "${bad[@]}" >&2
  echo "fix with: scripts/check_format.sh --fix   (or: $cf -i FILE...)" >&2
  exit 1
fi
echo "check_format: ${#files[@]} files formatted ($version)"

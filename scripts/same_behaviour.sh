#!/usr/bin/env bash
# Checks that a change of structure changed nothing a user sees: builds the
# featbench CLI of BASE (a git commit) beside the one of the checkout, then
# compares, between the two,
#   - `featbench list --json`, byte for byte;
#   - the default-suite report, record by record, with "provenance" and every
#     "timing" object left out (those differ between any two runs).
# Usage: scripts/same_behaviour.sh BASE [THREADS]    (needs git and python3)
# Exit 0: the same; 1: a difference (printed); 2: usage.
# The base is built in build-same/base/ (a git worktree; ccache makes it quick).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if [ $# -lt 1 ]; then
  echo "usage: scripts/same_behaviour.sh BASE [THREADS]" >&2
  exit 2
fi
base=$(git -C "$root" rev-parse --verify "$1^{commit}") || { echo "same_behaviour: no commit '$1'" >&2; exit 2; }
threads=${2:-2}
command -v python3 >/dev/null || { echo "same_behaviour: needs python3" >&2; exit 2; }
work=$root/build-same
mkdir -p "$work"
if [ ! -d "$work/base" ]; then
  git -C "$root" worktree add --detach "$work/base" "$base" >&2
else
  git -C "$work/base" checkout -q --detach "$base"
fi
FEATBENCH_BUILD_DIR="$work/base/build" "$work/base/scripts/setup.sh" featbench
"$root/scripts/setup.sh" featbench
old=$work/base/build/featbench
new=$root/build/featbench

status=0
"$old" list --json >"$work/list-base.json"
"$new" list --json >"$work/list-new.json"
if cmp -s "$work/list-base.json" "$work/list-new.json"; then
  echo "list --json: byte-identical ($(wc -c <"$work/list-new.json") bytes)"
else
  echo "list --json: DIFFERENT"
  diff "$work/list-base.json" "$work/list-new.json" | head -40 || true
  status=1
fi

"$old" run --quiet --threads "$threads" --out "$work/default-base.json"
"$new" run --quiet --threads "$threads" --out "$work/default-new.json"
python3 - "$work/default-base.json" "$work/default-new.json" <<'EOF' || status=1
import json, sys

def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if k != "timing"}
    if isinstance(o, list):
        return [strip(v) for v in o]
    return o

a, b = (json.load(open(p)) for p in sys.argv[1:3])
for r in (a, b):
    r.pop("provenance", None)
a, b = strip(a), strip(b)
diffs = []
for key in sorted(set(a) | set(b)):
    if key == "records":
        continue
    if a.get(key) != b.get(key):
        diffs.append(f"top-level '{key}' differs")
ra = {r["case_id"]: r for r in a.get("records", [])}
rb = {r["case_id"]: r for r in b.get("records", [])}
if [r["case_id"] for r in a["records"]] != [r["case_id"] for r in b["records"]]:
    diffs.append("record order or case ids differ")
for cid in sorted(set(ra) | set(rb)):
    if ra.get(cid) != rb.get(cid):
        diffs.append(f"record {cid} differs")
if diffs:
    print(f"default suite: {len(diffs)} DIFFERENCES (of {len(ra)} records)")
    for d in diffs[:40]:
        print("  " + d)
    sys.exit(1)
print(f"default suite: identical except provenance and timings ({len(ra)} records)")
EOF
exit $status

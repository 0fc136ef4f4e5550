#!/usr/bin/env bash
# ctest cluster_cli: partial runs, shards, merge and resume end to end on the
# CI suite (README: Running on a cluster).
#   1. `cases` lists the case ids of a full run of suites/ci.json (105 in a full build);
#      --filter narrows the list and `run --filter` runs exactly those.
#   2. 4 shards (threads 1 and 2 mixed) merged equal the unsharded run: the
#      regression gate passes (compare --rules suites/ci-rules.json) and every
#      record's metrics, null reasons, curves and confusion are identical, in
#      the same order; so do 4 shards dealt by --shard-costs. merge refuses a
#      missing and a repeated shard, and shards dealt differently (exit 2).
#   3. A run stopped by SIGTERM exits 143 within 3 s leaving its checkpoint; a
#      --resume of it killed with kill -9 midway; a second --resume finishes;
#      the final metrics equal the uninterrupted run's.
# usage: cluster_cli.sh FEATBENCH SOURCE_DIR WORK_DIR
set -euo pipefail
fb=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cd "$src"
suite=suites/ci.json
fail() { echo "cluster_cli: FAIL: $*" >&2; exit 1; }

# Same cases, same order, same results (timing aside).
same_metrics() {
  python3 - "$1" "$2" <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
ra, rb = a["records"], b["records"]
ia, ib = [r["case_id"] for r in ra], [r["case_id"] for r in rb]
if ia != ib:
    sys.exit(f"case ids differ: {len(ia)} vs {len(ib)}; first difference: "
             f"{next((x, y) for x, y in zip(ia + [None], ib + [None]) if x != y)}")
for x, y in zip(ra, rb):
    for k in ("status", "metrics", "null_reasons", "curves", "confusion", "error", "components", "dataset", "transform"):
        if x.get(k) != y.get(k):
            sys.exit(f"{x['case_id']}: '{k}' differs")
if a["summary"] != b["summary"]:
    sys.exit(f"summary differs: {a['summary']} vs {b['summary']}")
ca = {(c["label"], json.dumps(c["components"], sort_keys=True)): c["mean_metrics"] for c in a["components"]}
cb = {(c["label"], json.dumps(c["components"], sort_keys=True)): c["mean_metrics"] for c in b["components"]}
if ca != cb:
    sys.exit("component summaries differ")
print(f"same metrics: {len(ra)} cases")
EOF
}

# ---- 1. cases and --filter ----
"$fb" cases "$suite" --threads 2 >"$work/cases.txt"
n=$(wc -l <"$work/cases.txt")
[ "$n" -gt 0 ] || fail "cases listed nothing"
"$fb" cases "$suite" --threads 2 --filter 'ci-graffiti' --filter 'sift*' >"$work/cases-f.txt"
nf=$(wc -l <"$work/cases-f.txt")
[ "$nf" -gt 0 ] && [ "$nf" -lt "$n" ] || fail "--filter listed $nf of $n cases"
"$fb" run "$suite" --quiet --threads 2 --filter 'ci-graffiti' --filter 'sift*' --out "$work/filtered.json" || rc=$?
[ "${rc:-0}" -eq 0 ] || [ "${rc:-0}" -eq 3 ] || fail "filtered run exit ${rc:-0}"
python3 - "$work/filtered.json" "$work/cases-f.txt" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
ids = sorted(x["case_id"] for x in r["records"])
listed = sorted(open(sys.argv[2]).read().split())
assert ids == listed, f"run --filter ran {len(ids)} cases, cases --filter listed {len(listed)}"
assert r["filter"] == ["ci-graffiti", "sift*"], r.get("filter")
print(f"filter: {len(ids)} cases, recorded as {r['filter']}")
EOF
# A bad --out fails before any case runs (exit 4, README: Exit codes), in well under the run's time.
rc=0
"$fb" run "$suite" --quiet --out "$work/no-such-dir/r.json" 2>"$work/badout.err" || rc=$?
[ "$rc" -eq 4 ] || fail "bad --out exit $rc, expected 4"
# (A build without an optional part also says, one line per task, which tasks it skips.)
[ "$(grep -vc 'skipped: requires' "$work/badout.err")" -eq 1 ] ||
  fail "bad --out: expected one line, got: $(cat "$work/badout.err")"
rc=0
"$fb" run "$suite" --quiet --shard 4/4 --out "$work/x.json" 2>"$work/badshard.err" || rc=$?
[ "$rc" -eq 2 ] || fail "--shard 4/4 exit $rc, expected 2"

# ---- 2. shards and merge ----
"$fb" run "$suite" --threads 2 --out "$work/full.json" >/dev/null 2>"$work/full.err"
# cases lists what a full run runs (105 in a full build: suites/ci-baseline.json).
read -r full_n tasks_n < <(python3 -c "import json; r=json.load(open('$work/full.json')); print(r['summary']['cases'], len(r['suite']['tasks']))")
[ "$n" -eq "$full_n" ] || fail "cases listed $n case ids, the full run has $full_n"
cmp -s "$work/cases.txt" <(python3 -c "
import json; r=json.load(open('$work/full.json')); labels=[t['label'] for t in r['suite']['tasks']]
for l in labels: print(*sorted(x['case_id'] for x in r['records'] if x['label']==l), sep='\n')") ||
  fail "cases lists other ids than the full run's"
# Progress into a log (not a terminal): plain lines, the total known from the first line on.
grep -q "^\[featbench\] task [1-9]/$tasks_n " "$work/full.err" || fail "no progress line: $(head -3 "$work/full.err")"
first=$(grep -m1 '^\[featbench\] task' "$work/full.err")
case $first in *"/$full_n cases"*ETA*) ;; *) fail "first progress line without the total of $full_n cases: $first" ;; esac
if grep -q $'\r' "$work/full.err"; then fail "carriage returns in a log"; fi
echo "progress: $first"
for i in 0 1 2 3; do
  "$fb" run "$suite" --quiet --threads $((1 + i % 2)) --shard "$i/4" --out "$work/shard$i.json"
done
"$fb" merge "$work"/shard{3,1,0,2}.json --out "$work/merged.json"
"$fb" compare "$work/full.json" "$work/merged.json" --rules suites/ci-rules.json --timing warn >"$work/compare.md" ||
  fail "compare full vs merged exit $? ($(tail -5 "$work/compare.md"))"
same_metrics "$work/full.json" "$work/merged.json" || fail "merged shards differ from the unsharded run"
python3 - "$work" <<'EOF'
import json, sys
w = sys.argv[1]
counts = [json.load(open(f"{w}/shard{i}.json"))["shard"]["cases"] for i in range(4)]
full = json.load(open(f"{w}/full.json"))["summary"]["cases"]
assert sum(counts) == full and min(counts) > 0, (counts, full)
# Every task's cases are dealt evenly (harness/app/cluster.hpp shard_of: a run
# of L neighbours within 3 of L/N): each shard holds its share of every task.
from collections import Counter
tasks = Counter(r["label"] for r in json.load(open(f"{w}/full.json"))["records"])
for i in range(4):
    got = Counter(r["label"] for r in json.load(open(f"{w}/shard{i}.json"))["records"])
    for label, n in tasks.items():
        assert abs(got[label] - n / 4) <= 3, (i, label, got[label], n)
print("shard sizes", counts)
EOF
rc=0
# --shard-costs: the same 4 shards dealt by the full run's measured CPU merge to the same metrics;
# a cost-dealt shard does not merge with a Weyl-dealt one; --shard-costs needs --shard.
for i in 0 1 2 3; do
  "$fb" run "$suite" --quiet --threads 1 --shard "$i/4" --shard-costs "$work/full.json" --out "$work/cshard$i.json"
done
"$fb" merge "$work"/cshard{0,1,2,3}.json --out "$work/cmerged.json"
same_metrics "$work/full.json" "$work/cmerged.json" || fail "cost-dealt shards differ from the unsharded run"
rc=0
"$fb" merge "$work"/cshard{0,1,2}.json "$work/shard3.json" --out "$work/m4.json" 2>"$work/merge-mixed.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q "shard.assignment" "$work/merge-mixed.err" || fail "merge of differently dealt shards: exit $rc"
rc=0
"$fb" run "$suite" --quiet --shard-costs "$work/full.json" --out "$work/x.json" 2>"$work/costs-noshard.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q "needs --shard" "$work/costs-noshard.err" || fail "--shard-costs without --shard: exit $rc"
rc=0
"$fb" merge "$work"/shard{0,1,2}.json --out "$work/m2.json" 2>"$work/merge-missing.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q "missing" "$work/merge-missing.err" || fail "merge of 3 of 4 shards: exit $rc"
rc=0
"$fb" merge "$work"/shard{0,1,2,3,1}.json --out "$work/m3.json" 2>"$work/merge-twice.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q "given twice" "$work/merge-twice.err" || fail "merge with a shard twice: exit $rc"
[ ! -e "$work/m2.json" ] && [ ! -e "$work/m3.json" ] || fail "a refused merge left a report"

# ---- 3. interrupt, kill -9, resume ----
out=$work/resumed.json ck=$work/resumed.json.partial.jsonl
wait_lines() { # wait until the checkpoint has more than $1 lines (header + cases)
  for _ in $(seq 600); do
    [ -f "$ck" ] && [ "$(wc -l <"$ck")" -gt "$1" ] && return 0
    kill -0 "$pid" 2>/dev/null || fail "the run ended before its checkpoint had $1 lines"
    sleep 0.1
  done
  fail "checkpoint never reached $1 lines"
}
"$fb" run "$suite" --quiet --threads 2 --out "$out" &
pid=$!
wait_lines 20
t0=$(date +%s.%N)
kill -TERM "$pid"
rc=0
wait "$pid" || rc=$?
t1=$(date +%s.%N)
[ "$rc" -eq 143 ] || fail "SIGTERM: exit $rc, expected 143"
python3 -c "import sys; d=$t1-$t0; print(f'SIGTERM: stopped in {d:.2f} s'); sys.exit(d > 3)" || fail "SIGTERM took over 3 s"
[ ! -e "$out" ] || fail "an interrupted run left a report"
n1=$(($(wc -l <"$ck") - 1))
"$fb" run "$suite" --quiet --threads 2 --resume --out "$out" &
pid=$!
wait_lines $((n1 + 15))
kill -KILL "$pid"
wait "$pid" || true
[ ! -e "$out" ] || fail "a killed run left a report"
n2=$(($(wc -l <"$ck") - 1))
echo "checkpoint: $n1 cases after SIGTERM, $n2 after kill -9"
[ "$n2" -gt "$n1" ] || fail "the resumed run added nothing to the checkpoint"
"$fb" run "$suite" --quiet --threads 2 --resume --out "$out"
[ ! -e "$ck" ] || fail "the finished run left its checkpoint"
same_metrics "$work/full.json" "$out" || fail "the resumed run differs from the uninterrupted one"
python3 -c "import json,sys; r=json.load(open('$out')); sys.exit(0 if r['provenance']['resumed_cases'] >= $n2 else 1)" ||
  fail "provenance.resumed_cases"
# A checkpoint of another seed is refused (exit 2).
"$fb" run "$suite" --quiet --threads 2 --out "$work/s.json" &
pid=$!
ck=$work/s.json.partial.jsonl
wait_lines 3
kill -KILL "$pid"
wait "$pid" || true
rc=0
"$fb" run "$suite" --quiet --seed 8 --resume --out "$work/s.json" 2>"$work/seed.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q '"seed"' "$work/seed.err" || fail "resume with another seed: exit $rc: $(cat "$work/seed.err")"
echo "cluster_cli: ok"
rm -rf "$work"

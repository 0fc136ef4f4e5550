#!/usr/bin/env python3
"""The speed ratios of issue 15 from ONE run of featbench_bench.

Every contender and its peer run in the same process, pinned to one core,
interleaved at random (Google Benchmark's --benchmark_enable_random_interleaving),
each repeated; the table gives per-call CPU time, min and median over the
repetitions, and the ratio of the minima (the least disturbed calls of each;
under load the medians move more) beside the ratio of the medians.

  python3 scripts/bench_ratios.py [--bench build/bench/featbench_bench] [--reps 9]
      [--core 1] [--json-out run.json] [--full]

--full adds the 20,000-keypoint OpenCV repeatability case (~37 s of CPU per
call, times the repetitions). Exit 0 with the table on stdout; 2 when the benchmark binary is
missing or fails.
"""
import argparse
import json
import os
import subprocess
import sys

# (row label, featbench benchmark, peer benchmark, target ratio: featbench / peer <= target, or None)
ROWS = []
for w in (320, 640, 1280, 2048):
    ROWS.append((f"harris vs harris.opencv (cv::cornerHarris + same selection), {w}px wide",
                 f"BM_Detect/harris/{w}", f"BM_Detect/harris.opencv/{w}", 1.0))
for s in (256, 512, 2048):
    ROWS.append((f"canny.opencv (map + points) vs cvtColor + GaussianBlur + cv::Canny, {s}^2",
                 f"BM_EdgesNoGradient/canny.opencv/{s}", f"BM_EdgesBare/{s}", 1.2))
for s in (256, 512, 2048):
    ROWS.append((f"canny.opencv (map + points + gradient plane) vs the same, {s}^2",
                 f"BM_Edges/canny.opencv/{s}", f"BM_EdgesBare/{s}", None))
for s in (256, 512, 2048):
    ROWS.append((f"cumani (sigma 1) vs the same, {s}^2", f"BM_Edges/cumani/{s}", f"BM_EdgesBare/{s}",
                 4.0 if s >= 512 else None))
for n in (1000, 5000, 20000):
    # featbench / OpenCV <= 1/100 at 5k and 20k.
    ROWS.append((f"repeatability, {n} keypoints: featbench vs cv::evaluateFeatureDetector",
                 f"BM_Repeatability_featbench/{n}", f"BM_Repeatability_opencv/{n}/iterations:1",
                 0.01 if n >= 5000 else None))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bench", default="build/bench/featbench_bench")
    ap.add_argument("--reps", type=int, default=9)
    ap.add_argument("--core", default="1")
    ap.add_argument("--min-time", default="0.1")
    ap.add_argument("--json-out")
    ap.add_argument("--full", action="store_true")
    a = ap.parse_args()
    if not os.access(a.bench, os.X_OK):
        print(f"bench_ratios: {a.bench}: not an executable (build it: cmake --build build)", file=sys.stderr)
        return 2
    rows = [r for r in ROWS if a.full or not r[2].startswith("BM_Repeatability_opencv/20000")]
    names = sorted({n for r in rows for n in r[1:3]})
    filt = "^(" + "|".join(n.replace(".", r"\.") for n in names) + ")$"
    cmd = ["taskset", "-c", a.core, a.bench, f"--benchmark_filter={filt}",
           f"--benchmark_repetitions={a.reps}", "--benchmark_enable_random_interleaving=true",
           f"--benchmark_min_time={a.min_time}", "--benchmark_format=json"]
    try:
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        print(f"bench_ratios: {a.bench} failed: {e}", file=sys.stderr)
        return 2
    d = json.loads(out)
    if a.json_out:
        with open(a.json_out, "w") as f:
            f.write(out)
    cpu = {}
    for b in d["benchmarks"]:
        if b.get("run_type") == "iteration":
            unit = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
            cpu.setdefault(b["run_name"], []).append(b["cpu_time"] * unit)
    ctx = d.get("context", {})
    print(f"featbench_bench on {ctx.get('host_name', '?')}, {ctx.get('num_cpus', '?')} CPUs, "
          f"load average {' '.join(f'{x:.1f}' for x in ctx.get('load_avg', []))}, {ctx.get('date', '')}; "
          f"taskset -c {a.core}, {a.reps} repetitions interleaved, CPU ms per call")
    print()
    print("| comparison | featbench min / median | peer min / median | ratio of minima (of medians) | target |")
    print("| --- | --- | --- | --- | --- |")
    for label, mine, peer, target in rows:
        if mine not in cpu or peer not in cpu:
            print(f"| {label} | (not run) | | | |")
            continue
        m, p = sorted(cpu[mine]), sorted(cpu[peer])
        mm, pm = m[len(m) // 2], p[len(p) // 2]
        r_min, r_med = m[0] / p[0], mm / pm
        tgt = ""
        if target is not None:
            met = max(r_min, r_med) <= target
            tgt = f"<= {target:g}x: {'met' if met else ('min only' if r_min <= target else 'NOT met')}"
        ratio = f"{r_min:.3f}x ({r_med:.3f}x)"
        if r_min < 0.1:  # a speed-up: also as the peer's multiple
            ratio += f" = 1/{1 / r_min:.0f} (1/{1 / r_med:.0f})"
        print(f"| {label} | {m[0]:.3f} / {mm:.3f} | {p[0]:.3f} / {pm:.3f} | {ratio} | {tgt} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())

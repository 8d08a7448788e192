#!/usr/bin/env python3
"""Fitted growth exponent b of t = a N^b per benchmark family, by least squares of log t
against log N, from Google Benchmark JSON on stdin (bench_scaling --benchmark_format=json).
Uses the CPU time (the machine may be shared; wall time then includes waiting)."""
import json
import math
import re
import sys
from collections import defaultdict

runs = json.load(sys.stdin)["benchmarks"]
# With --benchmark_repetitions the medians, otherwise the single runs.
use_median = any(r.get("aggregate_name") == "median" for r in runs)
series = defaultdict(list)
for r in runs:
    if use_median != (r.get("aggregate_name") == "median"):
        continue
    m = re.match(r"(.*)/N:(\d+)$", r["run_name"] if "run_name" in r else r["name"])
    if m:
        series[m.group(1)].append((int(m.group(2)), r["cpu_time"], r["time_unit"]))


def fit(points):
    xs = [math.log(n) for n, _, _ in points]
    ys = [math.log(t) for _, t, _ in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    return b


for name, pts in series.items():
    pts.sort()
    line = ", ".join(f"N={n}: {t:.0f} {u}" for n, t, u in pts)
    full = fit(pts)
    red = fit([p for p in pts if p[0] >= 3]) if len(pts) > 2 else float("nan")
    print(f"{name}: exponent {full:.2f} over N=2..{pts[-1][0]} ({red:.2f} over N>=3)")
    print(f"  {line}")

#!/usr/bin/env python3
"""Cost of one force evaluation against N, from bench_forces: the log-log slope.

  build/benchmarks/bench_forces --benchmark_filter='^force_evaluation<' \\
      --benchmark_format=json --benchmark_out=forces.json
  benchmarks/force_scaling.py forces.json

Prints ns per particle for each N and the least-squares slope of log(cpu time) against
log(N) over 1024..65536 (issue 5 target: <= 1.1) and over 256..65536.
"""
import json
import math
import re
import sys


def slope(points):
    xs = [math.log(n) for n, _ in points]
    ys = [math.log(t) for _, t in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def main():
    data = json.load(open(sys.argv[1]))
    by_dim = {}
    for b in data["benchmarks"]:
        m = re.match(r"force_evaluation<(\d)>/(\d+)$", b["name"])
        if m and b.get("run_type", "iteration") == "iteration":
            scale = {"ns": 1.0, "us": 1e3, "ms": 1e6}[b["time_unit"]]
            by_dim.setdefault(int(m.group(1)), []).append((int(m.group(2)), b["cpu_time"] * scale))
    for d, pts in sorted(by_dim.items()):
        pts.sort()
        per = ", ".join(f"N={n}: {t / n:.1f} ns" for n, t in pts)
        print(f"{d}D per particle: {per}")
        print(f"{d}D slope 1024..65536: {slope([p for p in pts if p[0] >= 1024]):.3f}; "
              f"256..65536: {slope(pts):.3f}")


if __name__ == "__main__":
    main()

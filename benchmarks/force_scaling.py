#!/usr/bin/env python3
"""Cost of one force evaluation against N, from bench_forces: the log-log slope, and the
ratio to the bare pair loop over the same pairs.

  build/benchmarks/bench_forces --benchmark_filter='^(force_evaluation|bare_pair_loop)<' \\
      --benchmark_repetitions=3 --benchmark_format=json --benchmark_out=forces.json
  benchmarks/force_scaling.py forces.json

Prints ns per particle for each N (the fastest repetition where there are several), the
least-squares slope of log(cpu time) against log(N) from N = 1024 to the largest N and over
all N, and the evaluation's cost over the bare loop's at each N.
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
    times = {}  # (name, dim) -> {N: fastest cpu time, ns}
    for b in data["benchmarks"]:
        m = re.match(r"(force_evaluation|bare_pair_loop)<(\d)>/(\d+)$", b.get("run_name", b["name"]))
        if m and b.get("run_type", "iteration") == "iteration":
            scale = {"ns": 1.0, "us": 1e3, "ms": 1e6}[b["time_unit"]]
            t = times.setdefault((m.group(1), int(m.group(2))), {})
            n = int(m.group(3))
            t[n] = min(t.get(n, math.inf), b["cpu_time"] * scale)
    for (name, d), by_n in sorted(times.items(), key=lambda kv: (kv[0][1], kv[0][0] != "force_evaluation")):
        pts = sorted(by_n.items())
        per = ", ".join(f"N={n}: {t / n:.1f} ns" for n, t in pts)
        print(f"{d}D {name} per particle: {per}")
        largest = pts[-1][0]
        print(f"{d}D {name} slope 1024..{largest}: {slope([p for p in pts if p[0] >= 1024]):.3f}; "
              f"{pts[0][0]}..{largest}: {slope(pts):.3f}")
        bare = times.get(("bare_pair_loop", d), {})
        if name == "force_evaluation" and bare:
            ratios = ", ".join(f"N={n}: {t / bare[n]:.2f}" for n, t in pts if n in bare)
            print(f"{d}D evaluation over bare loop: {ratios}")


if __name__ == "__main__":
    main()

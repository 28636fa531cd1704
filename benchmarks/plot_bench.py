#!/usr/bin/env python3
"""Charts of a `loosepack bench` folder: speed_accuracy, scaling and failure_map (PNG, SVG).

  benchmarks/plot_bench.py DIR

Reads DIR/traces.csv, DIR/scaling.csv and DIR/summary.csv; writes the charts into DIR and
the fitted log-log slopes of time-to-tolerance against N into DIR/scaling_slopes.csv.
"""
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from plot_common import rows, save  # noqa: E402  (beside this script)

COLOURS = {"fire": "C0", "fire2006": "C1", "cg": "C2", "lbfgs": "C3", "newton": "C4"}
OUTCOMES = ["converged", "stalled", "line_search_failed", "diverged", "budget_exhausted",
            "not_applicable", "stopped_by_callback"]
OUTCOME_COLOURS = ["#4caf50", "#ffb300", "#e53935", "#8e24aa", "#1e88e5", "#bdbdbd", "#000000"]


def no_chart(out, name):
    """No rows for this chart (a bench run with --scene or --method): none drawn, and none
    left from an earlier bench in the folder."""
    for ext in ("png", "svg"):
        path = os.path.join(out, f"{name}.{ext}")
        if os.path.exists(path):
            os.remove(path)


def speed_accuracy(out):
    traces = rows(os.path.join(out, "traces.csv"))
    scenes = list(dict.fromkeys(r["scene"] for r in traces))
    if not scenes:
        return no_chart(out, "speed_accuracy")
    cols = min(3, len(scenes))
    nrows = math.ceil(len(scenes) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(5 * cols, 3.8 * nrows), squeeze=False)
    for ax, scene in zip(axes.flat, scenes):
        methods = list(dict.fromkeys(r["method"] for r in traces if r["scene"] == scene))
        for m in methods:
            pts = [(float(r["seconds"]), float(r["residual"])) for r in traces
                   if r["scene"] == scene and r["method"] == m and float(r["residual"]) > 0]
            if not pts:
                continue
            t, res = zip(*pts)
            style = "-" if m in COLOURS else ":"
            ax.plot([max(x, 1e-4) for x in t], res, style, color=COLOURS.get(m), label=m, lw=1.3)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.axhline(1e-9, color="grey", lw=0.6, ls="--")
        ax.set_title(scene)
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("max |F| / <f_n>")
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(scenes):]:
        ax.axis("off")
    fig.suptitle("Residual against wall time (dashed: tol 1e-9)")
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    save(fig, out, "speed_accuracy")


def fit_slope(ns, ts):
    xs = [math.log(n) for n in ns]
    ys = [math.log(t) for t in ts]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx


def scaling(out):
    data = rows(os.path.join(out, "scaling.csv"))
    slopes = []
    fig, ax = plt.subplots(figsize=(6, 4.5)) if data else (None, None)
    for m in dict.fromkeys(r["method"] for r in data):
        pts = sorted((int(r["n"]), float(r["wall_seconds"]), int(r["force_evals"])) for r in data
                     if r["method"] == m and r["termination"] in ("converged", "stalled"))
        if len(pts) < 2:
            continue
        ns, ts, evals = zip(*pts)
        s = fit_slope(ns, ts)
        per_eval = fit_slope(ns, [t / e for t, e in zip(ts, evals)])
        slopes.append((m, len(ns), ns[0], ns[-1], s, per_eval))
        ax.plot(ns, ts, "o-", color=COLOURS.get(m), label=f"{m}: slope {s:.2f}")
    if data:
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("N (3D, phi = 0.65, random start)")
        ax.set_ylabel("time to tolerance (s)")
        if slopes:
            ax.legend()
        save(fig, out, "scaling")
    else:
        no_chart(out, "scaling")
    with open(os.path.join(out, "scaling_slopes.csv"), "w") as f:
        f.write("method,points,n_min,n_max,slope_time,slope_time_per_eval\n")
        for m, k, a, b, s, pe in slopes:
            f.write(f"{m},{k},{a},{b},{s:.3f},{pe:.3f}\n")


def failure_map(out):
    data = rows(os.path.join(out, "summary.csv"))
    if not data:
        return no_chart(out, "failure_map")
    scenes = list(dict.fromkeys(r["scene"] for r in data))
    methods = list(dict.fromkeys(r["method"] for r in data))
    cell = {(r["scene"], r["method"]): r for r in data}
    fig, ax = plt.subplots(figsize=(1.5 * len(methods) + 2, 0.55 * len(scenes) + 1.5))
    for i, s in enumerate(scenes):
        for j, m in enumerate(methods):
            r = cell.get((s, m))
            if r is None:
                continue
            k = OUTCOMES.index(r["termination"]) if r["termination"] in OUTCOMES else 6
            ax.add_patch(plt.Rectangle((j, i), 1, 1, color=OUTCOME_COLOURS[k]))
            label = r["termination"].replace("_", " ")
            if r["termination"] != "not_applicable":
                label += f"\n{float(r['max_residual']):.0e}"
            ax.text(j + 0.5, i + 0.5, label, ha="center", va="center", fontsize=6)
    ax.set_xlim(0, len(methods))
    ax.set_ylim(len(scenes), 0)
    ax.set_xticks([j + 0.5 for j in range(len(methods))], methods, rotation=30, ha="right")
    ax.set_yticks([i + 0.5 for i in range(len(scenes))], scenes)
    ax.set_title("How each run ended (and its final residual)")
    save(fig, out, "failure_map")


def main():
    out = sys.argv[1]
    speed_accuracy(out)
    scaling(out)
    failure_map(out)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""What a coarser resolution would have given, estimated from finished runs.

  benchmarks/resolution_estimate.py [--resolution R] RUN...

For each run folder (its trace.csv and decompress.log), cuts the run where its step was
first halved below R, refits phi_c and z_c on the states accepted up to there (the fit of
`fit_jamming_point`: states with p <= 1e-4, or failing 4 of them, the states from the
lowest pressure up to 5x it) and prints both fits and the force evaluations spent up to
the cut. An estimate, not a rerun: a run at resolution R also clamps its proposed steps to
at least R, so its trajectory can part from the cut one before the cut.
"""
import argparse
import csv
import math
import os
import pathlib

from trial_costs import trials_of  # beside this script

PRESSURE_MAX = 1e-4  # DecompressionConfig::fit_pressure_max
MIN_POINTS = 4
FALLBACK_SPAN = 5.0  # fallback_pressure_span


def line_fit(x, y):
    """Least squares y = y_mean + slope (x - x_mean)."""
    x_mean, y_mean = sum(x) / len(x), sum(y) / len(y)
    sxx = sum((a - x_mean) ** 2 for a in x)
    sxy = sum((a - x_mean) * (b - y_mean) for a, b in zip(x, y))
    return sxy / sxx, x_mean, y_mean


def jamming_fit(states):
    window = [s for s in states if 0 < s[1] <= PRESSURE_MAX]
    if len(window) < MIN_POINTS:
        window = sorted((s for s in states if s[1] > 0), key=lambda s: s[1])
        keep = min(len(window), MIN_POINTS)
        while keep < len(window) and window[keep][1] <= FALLBACK_SPAN * window[0][1]:
            keep += 1
        window = window[:keep]
    if len(window) < 3:
        return math.nan, math.nan
    slope, phi_mean, p_mean = line_fit([s[0] for s in window], [s[1] for s in window])
    z_slope, sqrt_p_mean, z_mean = line_fit([math.sqrt(s[1]) for s in window], [s[2] for s in window])
    return phi_mean - p_mean / slope, z_mean - z_slope * sqrt_p_mean


def estimate(run, resolution):
    with open(os.path.join(run, "trace.csv")) as f:
        states = [(float(r["phi"]), float(r["pressure"]), float(r["z"])) for r in csv.DictReader(f)]
    _, trials = trials_of(pathlib.Path(run) / "decompress.log")
    total = trials[-1].total if trials else 0
    accepted, cut = 0, None
    for t in trials:
        if t.accepted:
            accepted += 1
        elif t.halved_to < resolution:
            cut = (accepted, t.total)
            break
    cut = cut or (accepted, total)
    return jamming_fit(states), total, jamming_fit(states[: cut[0] + 1]), cut[1], states[cut[0]][1]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--resolution", type=float, default=1e-4)
    parser.add_argument("runs", nargs="+")
    args = parser.parse_args()
    print("run,phi_c,z_c,force_evals,phi_c_cut,z_c_cut,force_evals_cut,pressure_at_cut")
    for run in args.runs:
        (phi_c, z_c), evals, (phi_cut, z_cut), evals_cut, p_cut = estimate(run, args.resolution)
        print(f"{os.path.basename(os.path.normpath(run))},{phi_c:.5f},{z_c:.3f},{evals},"
              f"{phi_cut:.5f},{z_cut:.3f},{evals_cut},{p_cut:.3e}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Redoes the last failed trial of finished frictional runs in rounds, committing the
springs between rounds: does a trial that stalled or ran out of budget in the run balance
when its springs are committed along the way?

For each run folder: the last jammed state (jammed.json) is scaled to the phi of the last
trial that failed (decompress.log), as the decompression's affine step does, and relaxed by
`loosepack minimise` for at most --round evaluations; each round starts from the state the
last one reached, whose springs (the trial springs, projected onto the Coulomb cone) it
reads as committed. Two differences from a trial of the run: contacts the step opened are
left out of the scaled state (the state reader refuses them), so their springs come back at
zero if they close again; and minimise's stall window is longer than a round, so a round
ends on convergence or on its budget only.

Usage: recommit_trials.py [--loosepack BIN] [--round K] [--max-rounds M] RUN...
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile


def last_failed_trial(log_path):
    """(phi, the run's outcome text) of the last trial that was not resolved."""
    last = None
    for line in open(log_path):
        m = re.match(r"\s+phi ([0-9.]+) not resolved \((.*)\)\s+evals\s+(\d+)", line)
        if m:
            last = (float(m.group(1)), f"{m.group(2)}, {int(m.group(3)):,} evaluations")
    return last


def scaled_state(state, phi):
    """The state at packing fraction phi by an affine scaling, without the opened contacts."""
    dim = state["dim"]
    factor = (state["phi"] / phi) ** (1.0 / dim)
    out = dict(state)
    out["box"] = [b * factor for b in state["box"]]
    out["positions"] = [[c * factor for c in p] for p in state["positions"]]
    out["phi"] = phi
    box, x, d = out["box"], out["positions"], out["diameters"]

    def overlaps(c):
        i, j = c["i"], c["j"]
        r2 = 0.0
        for k in range(dim):
            dx = x[i][k] - x[j][k]
            dx -= box[k] * round(dx / box[k])
            r2 += dx * dx
        return math.sqrt(r2) < 0.5 * (d[i] + d[j])

    out["contacts"] = [c for c in state["contacts"] if overlaps(c)]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--loosepack", default="build/loosepack")
    ap.add_argument("--round", type=int, default=50_000, help="evaluations per round")
    ap.add_argument("--max-rounds", type=int, default=10)
    ap.add_argument("runs", nargs="+")
    args = ap.parse_args()
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    for run in args.runs:
        name = os.path.basename(os.path.normpath(run))
        trial = last_failed_trial(os.path.join(run, "decompress.log"))
        jammed = os.path.join(run, "jammed.json")
        if trial is None or not os.path.exists(jammed):
            print(f"{name}: no failed trial or no jammed.json", file=sys.stderr)
            continue
        phi, outcome = trial
        with tempfile.TemporaryDirectory() as work:
            state_path = os.path.join(work, "s0.json")
            json.dump(scaled_state(json.load(open(jammed)), phi), open(state_path, "w"))
            total, result = 0, f"not balanced after {args.max_rounds} rounds"
            for k in range(1, args.max_rounds + 1):
                out, report = os.path.join(work, f"s{k}.json"), os.path.join(work, f"r{k}.json")
                subprocess.run([args.loosepack, "minimise", state_path, "--out", out, "--report", report,
                                "--max-evals", str(args.round), "--quiet"], env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                if not os.path.exists(report):
                    result = f"minimise failed in round {k}"
                    break
                r = json.load(open(report))
                total += r["force_evaluations"]
                if r["converged"]:
                    s = json.load(open(out))
                    result = (f"balanced after {k - 1} commits: p = {s['pressure']:.2e}, "
                              f"energy per particle {r['energy'] / len(s['positions']):.2e}")
                    break
                state_path = out
            print(f"{name}: trial at phi {phi:.8f} | in the run: {outcome} | in rounds of "
                  f"{args.round:,}: {result}, {total:,} evaluations", flush=True)


if __name__ == "__main__":
    main()

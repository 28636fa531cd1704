#!/usr/bin/python3
"""Evaluations each minimiser setting needs over many random states: the measurement that
chooses the defaults of FIRE and CG.

For every scene class (dimension, N, phi: near jamming 0.65 / 0.86, far 0.70 / 0.90) it
makes SEEDS random starts with `loosepack random`, relaxes each with every setting by
`minimiser_tuning`, and reports per class the geometric mean of the evaluations and of the
wall time, with the failures. FIRE's path is chaotic (a 2x spread in evaluations between
neighbouring settings on one state), so only means over seeds are compared.

Usage: benchmarks/minimiser_defaults.py [--sizes 1024] [--seeds 8] [--jobs 2]
       [--settings FILE] [--out runs/minimiser-defaults]
SETTINGS lines: METHOD [OPTION=VALUE ...] (minimiser_tuning's options); without --settings
the built-in list below. Writes OUT/runs.csv (one row per relaxation, resumable: rows
present are kept) and prints the Markdown table.
"""
import argparse
import csv
import math
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BUILT_IN = """fire
fire n_delay=5
fire half_step_back=0
fire2006
cg
lbfgs
lbfgs-lean
"""
CLASSES = [(3, 0.65), (3, 0.70), (2, 0.86), (2, 0.90)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1024")
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--classes", default=",".join(f"{d}d-{phi}" for d, phi in CLASSES))
    ap.add_argument("--settings")
    ap.add_argument("--out", default="runs/minimiser-defaults")
    ap.add_argument("--bin", default=str(ROOT / "build/loosepack"))
    ap.add_argument("--tuning", default=str(ROOT / "build/benchmarks/minimiser_tuning"))
    a = ap.parse_args()
    settings = [l.split() for l in (Path(a.settings).read_text() if a.settings else BUILT_IN).splitlines()
                if l.strip() and not l.startswith("#")]
    out = Path(a.out)
    (out / "states").mkdir(parents=True, exist_ok=True)
    classes = [(int(c.split("d-")[0]), float(c.split("d-")[1])) for c in a.classes.split(",")]

    runs_csv = out / "runs.csv"
    fields = ["dim", "n", "phi", "seed", "setting", "termination", "force_evals", "seconds"]
    done = {}
    if runs_csv.exists():
        for r in csv.DictReader(runs_csv.open()):
            done[(r["dim"], r["n"], r["phi"], r["seed"], r["setting"])] = r

    tasks = []
    for n in map(int, a.sizes.split(",")):
        for dim, phi in classes:
            for seed in range(1, a.seeds + 1):
                state = out / "states" / f"{dim}d-n{n}-phi{phi}-seed{seed}.json"
                if not state.exists():
                    subprocess.run([a.bin, "random", "--dim", str(dim), "--n", str(n), "--phi", str(phi),
                                    "--seed", str(seed), "--out", str(state)], check=True)
                for s in settings:
                    key = (str(dim), str(n), str(phi), str(seed), " ".join(s))
                    if key not in done:
                        tasks.append((key, state, s))

    def run(task):
        key, state, s = task
        p = subprocess.run([a.tuning, str(state), *s], capture_output=True, text=True)
        cols = p.stdout.strip().split(",")
        if p.returncode not in (0, 1) or len(cols) < 7:
            sys.exit(f"minimiser_tuning failed on {state} {s}: {p.stderr}")
        return dict(zip(fields, [*key[:5], cols[3], cols[4], cols[6]]))

    new = not runs_csv.exists()
    with runs_csv.open("a", newline="") as f, ThreadPoolExecutor(a.jobs) as pool:
        w = csv.DictWriter(f, fieldnames=fields)
        if new:
            w.writeheader()
        for k, row in enumerate(pool.map(run, tasks)):
            w.writerow(row)
            f.flush()
            done[tuple(row[c] for c in ("dim", "n", "phi", "seed", "setting"))] = row
            if (k + 1) % 20 == 0:
                print(f"{k + 1} of {len(tasks)} relaxations", file=sys.stderr)

    def gmean(xs):
        return math.exp(sum(map(math.log, xs)) / len(xs)) if xs else float("nan")

    groups = {}
    for r in done.values():
        groups.setdefault((int(r["dim"]), int(r["n"]), float(r["phi"])), {}).setdefault(r["setting"], []).append(r)
    for (dim, n, phi), by_setting in sorted(groups.items()):
        print(f"\n{dim}D, N = {n}, phi = {phi} ({a.seeds} seeds; geometric means)\n")
        print("| setting | evaluations | wall s | not converged |")
        print("|---|---|---|---|")
        for s in [" ".join(x) for x in settings]:
            rows = by_setting.get(s, [])
            ok = [r for r in rows if r["termination"] == "converged"]
            print(f"| {s} | {gmean([int(r['force_evals']) for r in ok]):,.0f} | "
                  f"{gmean([max(float(r['seconds']), 1e-3) for r in ok]):.3g} | {len(rows) - len(ok)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())

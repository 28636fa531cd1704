#!/usr/bin/env python3
"""Does a frictional branch's collapse belong to the packing or to the solver?

For each finished decompression folder: its last jammed state (jammed.json) is taken the
step the run took last, to the phi of its unjammed trial (summary.json, phi_unjammed), and
relaxed there by every method (FIRE on the Coulomb law; CG, L-BFGS and Newton in passes on
the incremental potential), each stopping once the energy per particle falls below the
run's unjamming threshold. Where every method unjams, the collapse is the packing's; where
one balances a jammed state, the run's solver missed it.

Usage: benchmarks/collapse_check.py RUN_DIR... [--out FILE.md]
  LOOSEPACK=binary (default build/loosepack), MAX_EVALS (default 500000, the trial budget of
  a frictional decompression), NEWTON_MAX_EVALS (default 5000: each Newton step assembles
  and factorises the Hessian of Pi, 0.1-0.3 s at 3D N = 1024).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

METHODS = [("fire", "coulomb"), ("cg", "passes"), ("lbfgs", "passes"), ("newton", "passes")]


def check(binary, run, max_evals, newton_max_evals, work):
    summary = json.load(open(os.path.join(run, "summary.json")))
    phi_u = summary["unjamming_bracket"]["phi_unjammed"]
    last = summary["last_jammed"]
    rows = []
    for method, solver in METHODS:
        out = os.path.join(work, f"{os.path.basename(run)}-{method}.json")
        report = out.replace(".json", "-report.json")
        cmd = [binary, "minimise", os.path.join(run, "jammed.json"), "--out", out, "--report", report,
               "--phi", repr(phi_u), "--unjammed-energy", "1e-16", "--minimiser", method,
               "--friction-solver", solver, "--max-evals",
               str(newton_max_evals if method == "newton" else max_evals), "--quiet"]
        code = subprocess.run(cmd, stderr=subprocess.PIPE, text=True).returncode
        if not os.path.exists(report):
            rows.append((method, f"exit {code}", "", "", "", ""))
            continue
        r = json.load(open(report))
        ending = "unjammed" if r["unjammed"] else r["termination"]
        rows.append((method, ending, f"{r['pressure']:.2e}", f"{r['z']:.3f}", r["force_evaluations"],
                     f"{r['wall_seconds']:.1f}"))
    return summary, phi_u, last, rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", help="also write the table here (Markdown)")
    a = ap.parse_args()
    binary = os.environ.get("LOOSEPACK", "build/loosepack")
    max_evals = int(os.environ.get("MAX_EVALS", "500000"))
    newton_max_evals = int(os.environ.get("NEWTON_MAX_EVALS", "5000"))
    lines = ["| run | last jammed phi, p | next phi | method | ending | p | z | evaluations | s |",
             "|---|---|---|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as work:
        for run in a.runs:
            s, phi_u, last, rows = check(binary, run, max_evals, newton_max_evals, work)
            for k, (method, ending, p, z, evals, sec) in enumerate(rows):
                head = (f"{s['dim']}D mu {s['mu']:g} seed {s['seed']}", f"{last['phi']:.5f}, {last['pressure']:.1e}",
                        f"{phi_u:.5f}") if k == 0 else ("", "", "")
                lines.append("| " + " | ".join(map(str, (*head, method, ending, p, z, evals, sec))) + " |")
            print("\n".join(lines[-len(rows):]), flush=True)
    if a.out:
        with open(a.out, "w") as f:
            f.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

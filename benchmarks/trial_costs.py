#!/usr/bin/env python3
"""Where a decompression's force evaluations go, from the trial lines of its decompress.log.

Usage: benchmarks/trial_costs.py RUN_FOLDER... [--csv OUT.csv]

Per run: evaluations of the frictional compression's steps (0 with the frictionless
preparation), of accepted trials and of trials that did not balance (stalled, budget) or
unjammed; the largest accepted trial; and how many accepted trials came after k >= 1
failed trials in a row (the longest such k); and the trials at a phi where one had failed
before (from an earlier state), failed or accepted. These say what a cheaper rule for a
failing trial (a smaller budget, fewer retries, no retry of a failed phi) would have
changed. failed_bracket is the width of [highest failed phi below the last accepted one,
the last accepted one]: how closely the failures bracket the end of the jammed branch.
failed_after_accepted counts the failed trials that came right after an accepted one (their
step grown from it, up to twice the accepted step): what a slower step growth could save.
"""
import argparse
import collections
import csv
import pathlib
import re
import sys

ACCEPTED = re.compile(r"^step\s+(\d+)\s+phi (\S+)\s+p (\S+).*evals\s+(\d+)\s+total\s+(\d+)")
FAILED = re.compile(r"^\s+phi (\S+) (unjammed|not resolved \((\w+)[^)]*\))\s+evals\s+(\d+)"
                    r"\s+total\s+(\d+); step halved to (\S+)")
RESUMING = re.compile(r"^resuming .* after (\d+) trials")
COMPRESS = re.compile(r"^compress .*evals\s+(\d+)")

# One trial of a run: phi as logged, its evaluations, the run's total after it, and after a
# failed trial the step it halved to (None after an accepted one).
Trial = collections.namedtuple("Trial", "accepted evals kind phi total halved_to")


def trials_of(log: pathlib.Path):
    """The frictional compression's evaluations and the trials of a run, in the order run;
    a resumed run's repeated lines are counted once."""
    compression_evals = 0
    trials = []
    for line in log.read_text().splitlines():
        if line.startswith("preparing "):
            # the run starts (again, if its folder lost its checkpoint or it was killed
            # before the first one)
            compression_evals = 0
            trials.clear()
        elif m := RESUMING.match(line):
            del trials[int(m.group(1)):]  # lines after the checkpoint were run again
        elif m := COMPRESS.match(line):
            compression_evals += int(m.group(1))
        elif m := ACCEPTED.match(line):
            if int(m.group(1)) > 0:  # step 0 is the prepared state
                trials.append(Trial(True, int(m.group(4)), "accepted", m.group(2), int(m.group(5)), None))
        elif m := FAILED.match(line):
            kind = "unjammed" if m.group(2) == "unjammed" else m.group(3)
            trials.append(Trial(False, int(m.group(4)), kind, m.group(1), int(m.group(5)), float(m.group(6))))
    return compression_evals, trials


def costs_of(log: pathlib.Path) -> dict:
    compression_evals, trials = trials_of(log)
    kinds = collections.Counter(t.kind for t in trials)
    row = {"run": log.parent.name, "compression_evals": compression_evals,
           "accepted": kinds["accepted"],
           "accepted_evals": sum(t.evals for t in trials if t.accepted),
           "max_accepted_evals": max((t.evals for t in trials if t.accepted), default=0),
           "failed": sum(1 for t in trials if not t.accepted),
           "failed_evals": sum(t.evals for t in trials if not t.accepted),
           "budget": kinds["budget_exhausted"], "stalled": kinds["stalled"],
           "unjammed": kinds["unjammed"],
           "other": sum(n for k, n in kinds.items()
                        if k not in ("accepted", "budget_exhausted", "stalled", "unjammed")),
           "accepted_after_failures": 0, "longest_failure_run_recovered": 0,
           "failed_at_failed_phi": 0, "failed_at_failed_phi_evals": 0, "accepted_at_failed_phi": 0,
           "failed_after_accepted": 0, "failed_after_accepted_evals": 0}
    streak = 0
    failed_phis = set()
    for k, (ok, evals, _, phi, _, _) in enumerate(trials):
        if not ok and k > 0 and trials[k - 1].accepted:
            row["failed_after_accepted"] += 1
            row["failed_after_accepted_evals"] += evals
        if ok and streak > 0:
            row["accepted_after_failures"] += 1
            row["longest_failure_run_recovered"] = max(row["longest_failure_run_recovered"], streak)
        streak = 0 if ok else streak + 1
        # A phi tried again from a later state: whether a failure there repeats.
        if phi in failed_phis:
            row["accepted_at_failed_phi" if ok else "failed_at_failed_phi"] += 1
            if not ok:
                row["failed_at_failed_phi_evals"] += evals
        if not ok:
            failed_phis.add(phi)
    row["trailing_failures"] = streak
    # The jammed branch's end as the failures bracket it: the last accepted phi and the
    # highest phi below it where a trial failed.
    accepted_phis = [float(t.phi) for t in trials if t.accepted]
    last = accepted_phis[-1] if accepted_phis else float("nan")
    below = [float(t.phi) for t in trials if not t.accepted and float(t.phi) < last]
    row["last_accepted_phi"] = last
    row["failed_bracket"] = f"{last - max(below):.3g}" if below else ""
    spent = row["accepted_evals"] + row["failed_evals"]
    row["failed_share"] = round(row["failed_evals"] / spent, 3) if spent else 0.0
    return row


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=pathlib.Path)
    parser.add_argument("--csv", type=pathlib.Path)
    args = parser.parse_args()
    rows = []
    for folder in args.runs:
        log = folder / "decompress.log"
        if not log.is_file():
            print(f"trial_costs: {log} does not exist", file=sys.stderr)
            return 2
        rows.append(costs_of(log))
    with (open(args.csv, "w", newline="") if args.csv else sys.stdout) as out:
        writer = csv.DictWriter(out, fieldnames=list(rows[0].keys()))
        writer.writeheader()
        writer.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())

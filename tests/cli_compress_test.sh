#!/usr/bin/env bash
# End-to-end checks of `loosepack compress` (2D, N = 512, random start of seed 2):
# - a ladder's files: trace.csv with a row per rung at its pressure, a state per rung, the
#   jamming-point fit in summary.json;
# - a run SIGKILLed at a random rung and resumed gives the same files as the uninterrupted
#   one, apart from the timing fields; a finished run resumes to exit 0;
# - one target pressure from a state file.
# The kill point comes from LOOSEPACK_TEST_SEED (random when unset, and printed).
# Usage: cli_compress_test.sh LOOSEPACK_BINARY
set -uo pipefail
bin=$1
source "$(dirname "$0")/cli_common.sh"
check() { if eval "$1"; then pass; else fail "$2"; fi; }
run=(compress --random --dim 2 --n 512 --seed 2 --pressure-sweep 1e-2:1e-6:3 --quiet)

"$bin" "${run[@]}" --out "$work/a"
check '[ $? -eq 0 ]' "the reference ladder failed"
python3 - "$work/a" <<'PY' && pass || fail "compress outputs"
import csv, json, os, sys
d = sys.argv[1]
s = json.load(open(os.path.join(d, "summary.json")))
targets = s["config"]["pressures"]
assert len(targets) == 13 and targets[0] == 1e-2 and targets[-1] == 1e-6, targets
rows = list(csv.DictReader(open(os.path.join(d, "trace.csv"))))
assert len(rows) == 13, len(rows)
tol = s["config"]["pressure_tol"]
for row, target, rung in zip(rows, targets, s["rungs"]):
    assert abs(float(row["pressure"]) - target) <= tol * target, (row, target)
    assert rung["converged"], (row, rung)  # balanced by the stopping rule (its round-off floor at low p)
phis = [float(r["phi"]) for r in rows]
assert phis == sorted(phis, reverse=True), phis
assert sorted(os.listdir(os.path.join(d, "states"))) == [f"rung_{k:03d}.json" for k in range(13)]
fit = s["fit"]
assert fit is not None and fit["points"] >= 4 and 0.83 < fit["phi_c"] < min(phis), fit
assert s["unconverged_rungs"] == 0, s
PY

seed=${LOOSEPACK_TEST_SEED:-$((RANDOM * 32768 + RANDOM))}
RANDOM=$seed
at=$((1 + RANDOM % 7))  # at least 5 rungs before the end: the kill lands first
echo "cli_compress: kill after rung $at of 13 (LOOSEPACK_TEST_SEED=$seed)"
killed="$work/killed"
"$bin" "${run[@]}" --out "$killed" 2>/dev/null &
kill_after_rows $! "$killed" $((at + 2))
check 'python3 -c "import json, sys; json.load(open(sys.argv[1]))" "$killed/checkpoint.json"' \
  "checkpoint.json after a SIGKILL does not parse"
"$bin" compress --resume "$killed" --quiet
check '[ $? -eq 0 ]' "the resumed ladder failed (seed $seed)"
same_outputs "$work/a" "$killed" && pass || fail "the resumed ladder differs from the uninterrupted one (seed $seed)"
"$bin" compress --resume "$work/a" --quiet
check '[ $? -eq 0 ]' "resuming a finished ladder does not exit 0"

"$bin" compress "$work/a/states/rung_004.json" --pressure 2e-4 --out "$work/one" --quiet
check '[ $? -eq 0 ]' "one target pressure from a state failed"
python3 - "$work/one" <<'PY' && pass || fail "one target pressure"
import json, os, sys
s = json.load(open(os.path.join(sys.argv[1], "summary.json")))
r = s["rungs"][0]
assert r["converged"] and abs(r["pressure_error"]) <= s["config"]["pressure_tol"], r
state = json.load(open(os.path.join(sys.argv[1], "jammed.json")))
assert abs(state["pressure"] - 2e-4) <= 2e-7, state["pressure"]
PY
finish cli_compress_test

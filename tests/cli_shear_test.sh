#!/usr/bin/env bash
# End-to-end checks of `loosepack shear` (2D, N = 1024, the shared s2d_086 scene):
# - its files: stress_strain.csv with a row per step, a state per plastic event, the summary;
# - the same command twice gives the same files, apart from the timing fields;
# - a run SIGKILLed at a random step and resumed gives the same files as the uninterrupted one,
#   and the kill leaves a checkpoint that parses.
# The kill point comes from LOOSEPACK_TEST_SEED (random when unset, and printed).
# Usage: cli_shear_test.sh LOOSEPACK_BINARY SCENES_DIR
set -uo pipefail
bin=$1
scenes=$2
source "$(dirname "$0")/cli_common.sh"
check() { if eval "$1"; then pass; else fail "$2"; fi; }
run=(shear "$scenes/s2d_086.json" --strain-step 2e-3 --max-strain 0.06 --quiet)


"$bin" "${run[@]}" --out "$work/a"
check '[ $? -eq 0 ]' "the reference shear run failed"
python3 - "$work/a" <<'PY' && pass || fail "shear outputs"
import csv, json, os, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(d, "stress_strain.csv"))))
assert len(rows) == 31, len(rows)
assert [int(r["step"]) for r in rows] == list(range(31))
assert abs(float(rows[-1]["strain"]) - 0.06) < 1e-15
assert all(r["converged"] == "1" for r in rows)
events = [int(r["step"]) for r in rows if r["event"] == "1"]
assert sorted(os.listdir(os.path.join(d, "events"))) == [f"step_{k:06d}.json" for k in events], events
for k in events:
    prev, now = (float(rows[i]["shear_stress"]) for i in (k - 1, k))
    assert now < prev, (k, prev, now)
s = json.load(open(os.path.join(d, "summary.json")))
assert s["steps"] == 30 and s["events"] == len(events) and s["unconverged_steps"] == 0, s
assert s["shear_modulus_xy"] > 0, s
state = json.load(open(os.path.join(d, "state.json")))
assert abs(state["shear"] - 0.06) < 1e-12, state["shear"]
PY
"$bin" "${run[@]}" --out "$work/b"
same_outputs "$work/a" "$work/b" && pass || fail "the same shear command twice gives different files"

seed=${LOOSEPACK_TEST_SEED:-$((RANDOM * 32768 + RANDOM))}
RANDOM=$seed
at=$((2 + RANDOM % 18))  # at least 11 steps before the end: the kill lands first
echo "cli_shear: kill after step $at of 30 (LOOSEPACK_TEST_SEED=$seed)"
killed="$work/killed"
"$bin" "${run[@]}" --out "$killed" 2>/dev/null &
kill_after_rows $! "$killed" $((at + 2)) stress_strain.csv 10
check 'python3 -c "import json, sys; json.load(open(sys.argv[1]))" "$killed/checkpoint.json"' \
  "checkpoint.json after a SIGKILL does not parse"
check '[ ! -e "$killed/summary.json" ]' "the killed run had finished before the kill (seed $seed)"
"$bin" shear --resume "$killed" --quiet
check '[ $? -eq 0 ]' "the resumed shear run failed (seed $seed)"
same_outputs "$work/a" "$killed" && pass || fail "the resumed shear run differs from the uninterrupted one (seed $seed)"
expect_code() { "$bin" "$@" >/dev/null 2>&1; echo $?; }
check '[ "$(expect_code shear "$scenes/s2d_086.json" --out "$work/a")" -eq 2 ]' "shear --out over a run is not refused"
check '[ "$(expect_code shear --resume "$work/a")" -eq 0 ]' "resuming a finished shear run does not exit 0"
finish cli_shear_test

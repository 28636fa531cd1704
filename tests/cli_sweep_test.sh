#!/usr/bin/env bash
# loosepack sweep and aggregate: parallel runs, a killed sweep resumed, task lines, merging.
# Usage: cli_sweep_test.sh path/to/loosepack
set -uo pipefail
bin=$1
source "$(dirname "$0")/cli_common.sh"

args=(--mu 0,0.5 --seeds 2 --scenes 2d-n32 --out "$work/sweep")

# A sweep killed mid-way leaves no child running, and the next one finishes the rest.
"$bin" sweep "${args[@]}" --jobs 2 --quiet &
sweep_pid=$!
for _ in $(seq 1 300); do
  [ -n "$(ls "$work"/sweep/*/checkpoint.json 2>/dev/null)" ] && break
  sleep 0.01
done
kill -9 "$sweep_pid"
wait "$sweep_pid" 2>/dev/null
sleep 0.3
if pgrep -f "decompress.*$work/sweep" >/dev/null; then fail "children of a killed sweep still run"; else pass; fi
# Its session is on record (written as it starts and after every run), not ended.
python3 -c "import json,sys; j=json.load(open('$work/sweep/sweep.json')); s=j['sessions']; sys.exit(not (len(s)==1 and s[0]['ended'] is False))" \
  && pass || fail "killed sweep: no unended session in sweep.json"
"$bin" sweep "${args[@]}" --jobs 2 --quiet
rc=$?
[ "$rc" -le 1 ] && pass || fail "resumed sweep exit $rc"
n=$(ls "$work"/sweep/*/summary.json 2>/dev/null | wc -l)
[ "$n" -eq 4 ] && pass || fail "resumed sweep: $n of 4 runs finished"
python3 -c "import json,sys; j=json.load(open('$work/sweep/sweep.json')); s=j['sessions']
sys.exit(not (len(s)==2 and s[1]['ended'] and s[1]['ran']==s[1]['to_run'] and abs(j['wall_seconds']-sum(x['wall_seconds'] for x in s))<1e-9))" \
  && pass || fail "sweep.json after the resumed sweep: $(cat "$work/sweep/sweep.json")"
# Runs that did not converge are listed as unresolved (they have a summary saying so),
# apart from runs that left no summary (failed): none here.
python3 -c "import json,sys; j=json.load(open('$work/sweep/sweep.json')); s=j['sessions'][1]
ok = s['failed'] == [] and all(not json.load(open('$work/sweep/'+r+'/summary.json'))['converged'] for r in s['unresolved'])
sys.exit(not ok)" && pass || fail "sweep.json unresolved/failed: $(cat "$work/sweep/sweep.json")"
# A run that cannot start (its run.json is a folder) leaves no summary: the sweep goes on,
# exits 1 and lists it as failed.
mkdir -p "$work/sw3/2d-n32-mu0-quench-static-seed1/run.json"
"$bin" sweep --mu 0 --seeds 2 --scenes 2d-n32 --out "$work/sw3" --quiet 2>/dev/null
rc=$?
python3 -c "import json,sys; s=json.load(open('$work/sw3/sweep.json'))['sessions'][0]
sys.exit(not (s['failed'] == ['2d-n32-mu0-quench-static-seed1'] and s['unresolved'] == [] and s['ran'] == 2))" \
  && [ "$rc" -eq 1 ] && [ -f "$work/sw3/2d-n32-mu0-quench-static-seed2/summary.json" ] && pass \
  || fail "a run that could not start: exit $rc, $(cat "$work/sw3/sweep.json")"

# A sweep killed while its only run is in flight still has that time on record: sweep.json
# is rewritten every --record-every seconds, not only as runs end.
"$bin" sweep --mu 0.5 --seeds 1 --scenes 2d-n256 --jobs 1 --record-every 0.2 --out "$work/sw4" --quiet &
sweep_pid=$!
sleep 2
{ kill -9 "$sweep_pid"; wait "$sweep_pid"; } 2>/dev/null
python3 -c "import json,sys; s=json.load(open('$work/sw4/sweep.json'))['sessions'][0]
sys.exit(not (s['ran'] == 0 and s['wall_seconds'] >= 1.3))" \
  && pass || fail "killed sweep: in-flight time not on record: $(cat "$work/sw4/sweep.json")"

# Finished runs are skipped; the task list holds only the runs still to do, and running a
# task line (as GNU parallel or a Slurm array would) finishes that run.
before=$(stat -c %Y "$work"/sweep/2d-n32-mu0-quench-static-seed1/summary.json)
"$bin" sweep "${args[@]}" --quiet || true
after=$(stat -c %Y "$work"/sweep/2d-n32-mu0-quench-static-seed1/summary.json)
[ "$before" = "$after" ] && pass || fail "a finished run was run again"
"$bin" sweep "${args[@]}" --tasks "$work/none.txt" 2>/dev/null
[ ! -s "$work/none.txt" ] && pass || fail "task list of a finished sweep is not empty"
"$bin" sweep --mu 0,0.5 --seeds 3 --scenes 2d-n32 --out "$work/sweep" --tasks "$work/tasks.txt" 2>/dev/null
[ "$(wc -l <"$work/tasks.txt")" -eq 2 ] && pass || fail "task list: $(wc -l <"$work/tasks.txt") lines, not 2"
# Each run on one thread unless asked: the sweep parallelises over runs.
[ "$(grep -c -- "'--threads' '1'" "$work/tasks.txt")" -eq 2 ] && pass || fail "task lines lack --threads 1"
"$bin" sweep --mu 0 --seeds 1 --scenes 2d-n32 --out "$work/sweep-threads" --threads 2 --tasks - 2>/dev/null |
  grep -q -- "'--threads' '2'" && pass || fail "sweep --threads 2 not passed to its runs"
while read -r line; do eval "$line" >/dev/null 2>&1; done <"$work/tasks.txt"
[ -f "$work/sweep/2d-n32-mu0.5-quench-static-seed3/summary.json" ] && pass || fail "a task line did not finish its run"
eval "$(head -1 "$work/tasks.txt")" 2>/dev/null && pass || fail "a finished task line run again failed"

# Bad plans are refused before anything runs.
for bad in "--mu -1" "--scenes 4d-n32" "--seeds 0" "--history reset=0" "--prep warm" "--record-every 0" "--record-every nan"; do
  # shellcheck disable=SC2086
  "$bin" sweep $bad --out "$work/bad" --quiet 2>/dev/null
  rc=$?
  [ "$rc" -eq 2 ] && [ ! -e "$work/bad" ] && pass || fail "sweep $bad: exit $rc"
done

# Aggregate: the table has one row per mu, with both seeds; files and figures are written.
"$bin" aggregate "$work/sweep" --out "$work/agg" --no-plots >"$work/agg.md" 2>/dev/null
rc=$?
[ "$rc" -eq 0 ] && pass || fail "aggregate exit $rc"
for f in jamming_points.csv jamming_points.md power_laws.csv collapse.csv states.csv distributions.csv report.md provenance.json; do
  [ -s "$work/agg/$f" ] && pass || fail "aggregate wrote no $f"
done
grep -q "| 2 | 32 | quench | static | 0.5 | 3 |" "$work/agg.md" && pass || fail "no mu = 0.5 row with 3 runs: $(cat "$work/agg.md")"
grep -q "| 2 | 32 | quench | static | 0 | 3 |" "$work/agg.md" && pass || fail "no mu = 0 row with 3 runs"
# Every run reports its single-particle floppy modes, so every row counts all its runs.
python3 -c "import csv,sys; r=list(csv.DictReader(open('$work/agg/jamming_points.csv'))); sys.exit(not r or any(x['local_floppy_known'] != x['runs'] for x in r))" \
  && pass || fail "jamming_points.csv: local_floppy_known is not the run count: $(cat "$work/agg/jamming_points.csv")"
grep -q '"sweeps"' "$work/agg/provenance.json" && grep -q "sweep --mu 0,0.5" "$work/agg/provenance.json" \
  && pass || fail "provenance does not name the sweep command"
# Every run and the aggregate name the build: version and git commit.
commit=$("$bin" --version | sed -n 's/^loosepack [0-9.]* (\(.*\))$/\1/p')
[ -n "$commit" ] && pass || fail "--version names no commit: $("$bin" --version)"
grep -q "\"commit\": \"$commit\"" "$work/sweep/2d-n32-mu0-quench-static-seed1/summary.json" \
  && pass || fail "summary.json does not name the commit $commit"
python3 -c "import json,sys; p=json.load(open('$work/agg/provenance.json')); sys.exit(p['runs_by_commit'] != {'$commit': 6})" \
  && pass || fail "provenance runs_by_commit: $(grep -A3 runs_by_commit "$work/agg/provenance.json")"
# One run folder is an aggregate too; an empty folder or a malformed summary is refused.
"$bin" aggregate "$work/sweep/2d-n32-mu0-quench-static-seed1" --out "$work/agg1" --no-plots >/dev/null 2>&1 \
  && pass || fail "aggregate of one run folder"
mkdir -p "$work/empty"
"$bin" aggregate "$work/empty" --out "$work/agg2" --no-plots >/dev/null 2>&1
[ $? -eq 2 ] && pass || fail "aggregate of an empty folder is not refused"
cp -r "$work/sweep/2d-n32-mu0-quench-static-seed1" "$work/broken"
echo '{"dim": 2' >"$work/broken/summary.json"
"$bin" aggregate "$work/broken" --out "$work/agg3" --no-plots >/dev/null 2>"$work/err"
[ $? -eq 2 ] && grep -q "summary" "$work/err" && pass || fail "malformed summary not refused: $(cat "$work/err")"
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  "$bin" aggregate "$work/sweep" --out "$work/aggp" >/dev/null 2>&1
  [ -s "$work/aggp/jamming_points_2d.png" ] && [ -s "$work/aggp/jamming_points_2d.svg" ] && pass \
    || fail "no figure drawn"
  # Runs at mu = 0 alone have no positive mu to set the log axis by.
  "$bin" aggregate "$work/sweep/2d-n32-mu0-quench-static-seed1" --out "$work/aggp0" >/dev/null 2>&1
  [ -s "$work/aggp0/jamming_points_2d.png" ] && pass || fail "no figure drawn for mu = 0 alone"
fi

# Every run logs its trials: benchmarks/trial_costs.py finds as many accepted and failed
# trials in the log of each (two were killed and resumed) as its summary counts.
costs=$(python3 "$(dirname "$0")/../benchmarks/trial_costs.py" "$work"/sweep/*-seed1 "$work"/sweep/*-seed2 2>&1)
python3 - "$work/sweep" <<EOF && pass || fail "trial lines do not match the summaries: $costs"
import csv, io, json, sys
rows = list(csv.DictReader(io.StringIO("""$costs""")))
ok = len(rows) == 4
for r in rows:
    s = json.load(open(f"{sys.argv[1]}/{r['run']}/summary.json"))
    ok &= int(r["accepted"]) == s["steps"] and int(r["failed"]) == s["unjammed_trials"] + s["unconverged_trials"]
    ok &= int(r["accepted_evals"]) + int(r["failed_evals"]) <= s["force_evaluations"]
sys.exit(not ok)
EOF
# benchmarks/resolution_estimate.py refits each run as the solver did: uncut, its phi_c,
# z_c and force evaluations are those of the summary.
est=$(python3 "$(dirname "$0")/../benchmarks/resolution_estimate.py" --resolution 1e-300 "$work"/sweep/*-seed1 "$work"/sweep/*-seed2 2>&1)
python3 - "$work/sweep" <<EOF && pass || fail "resolution_estimate.py does not refit the summaries: $est"
import csv, io, json, sys
rows = list(csv.DictReader(io.StringIO("""$est""")))
ok = len(rows) == 4
for r in rows:
    s = json.load(open(f"{sys.argv[1]}/{r['run']}/summary.json"))
    ok &= int(r["force_evals"]) == s["force_evaluations"] == int(r["force_evals_cut"])
    ok &= abs(float(r["phi_c"]) - s["phi_c"]) < 1e-5 and abs(float(r["z_c"]) - s["z_c"]) < 1e-3
    ok &= r["phi_c"] == r["phi_c_cut"]
sys.exit(not ok)
EOF

# A sweep of another size distribution passes it to every run; aggregating its runs with
# the default ones of the same scene is refused, naming both.
"$bin" sweep --mu 0 --seeds 1 --scenes 2d-n32 --dist uniform:0.9:1.1 --out "$work/poly" --quiet >/dev/null 2>&1 \
  && pass || fail "sweep --dist"
grep -q '"size_distribution": "uniform:0.9:1.1"' "$work/poly/2d-n32-mu0-quench-static-seed1/summary.json" \
  && pass || fail "the sweep's run does not carry --dist"
"$bin" aggregate "$work/poly" "$work/sweep" --out "$work/agg4" --no-plots >/dev/null 2>"$work/err"
[ $? -eq 2 ] && grep -q "size distribution uniform:0.9:1.1" "$work/err" && grep -q "(default)" "$work/err" \
  && pass || fail "runs of two size distributions aggregated together: $(cat "$work/err")"
"$bin" aggregate "$work/poly" --out "$work/agg5" --no-plots >/dev/null 2>&1 && pass || fail "aggregate of the --dist sweep"

finish cli_sweep

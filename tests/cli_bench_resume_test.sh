#!/usr/bin/env bash
# loosepack bench --scene, --method, --resume: every finished run is a record in OUT/records;
# a rerun with --resume reuses them and writes the same CSV files; unknown names and a
# damaged record are refused with exit 2. Two runs of one small scene per call: seconds.
set -u
exe="$1"
. "$(dirname "$0")/cli_common.sh"
export OPENBLAS_NUM_THREADS=1  # the suite is serial; a loaded machine makes BLAS threads spin
out="$work/out"
bench() { "$exe" bench --quick --no-plots --out "$out" "$@"; }
small() { bench --scene s2d_086 --method fire,cg "$@"; }
csvs="runs.csv summary.csv scaling.csv traces.csv"

# same_csv A B [timeless]: the CSV files of folders A and B are equal, byte for byte or,
# with `timeless`, apart from the timing columns (wall_seconds; seconds in traces.csv).
same_csv() {
  python3 - "$@" <<'PY'
import csv, sys
a, b = sys.argv[1], sys.argv[2]
timeless = len(sys.argv) > 3
for name in ["runs.csv", "summary.csv", "scaling.csv", "traces.csv"]:
    ta, tb = (open(f"{d}/{name}").read() for d in (a, b))
    if timeless:
        def drop(text):
            rows = list(csv.reader(text.splitlines()))
            keep = [k for k, c in enumerate(rows[0]) if c not in ("wall_seconds", "seconds")]
            return [[r[k] for k in keep] for r in rows]
        ta, tb = drop(ta), drop(tb)
    if ta != tb:
        sys.exit(f"{name} differs")
PY
}

# 1. A first run writes one record per run, and clears records of an earlier bench.
mkdir -p "$out/records"
echo '{}' > "$out/records/suite-s3d_065-fire-0.json"
if small 2> "$work/first.err"; then pass; else fail "first run: exit $?"; cat "$work/first.err" >&2; fi
listed=$(cd "$out/records" && ls -A | tr '\n' ' ')
[ "$listed" = "suite-s2d_086-cg-0.json suite-s2d_086-fire-0.json " ] && pass || fail "records: $listed"
if python3 - "$out/records" "$(nproc)" <<'PY'
import json, sys
for method in ("fire", "cg"):
    r = json.load(open(f"{sys.argv[1]}/suite-s2d_086-{method}-0.json"))
    assert r["format"] == "loosepack-bench-run/1" and r["kind"] == "suite", r["format"]
    # --threads defaults to every core
    assert r["settings"] == {"quick": True, "repeats": 1, "budget": 200000,
                             "threads": int(sys.argv[2])}, r["settings"]
    run = r["run"]
    assert (run["scene"], run["method"], run["repeat"], run["dim"]) == ("s2d_086", method, 0, 2)
    assert run["summary"]["termination"] == "converged", run["summary"]
    assert len(run["trace"]) >= 2 and run["trace"][-1][1] == run["force_evals"]
    assert isinstance(run["distance_to_reference"], float)  # frictionless: measured
    assert run["start_residual"] is None  # NaN: not a Newton run
PY
then pass; else fail "record contents"; fi
grep -q "reference minimum" "$work/first.err" && pass || fail "first run: no reference computed"
mkdir "$work/first" && for f in $csvs bench.json; do cp "$out/$f" "$work/first/"; done

# 2. --resume reuses every run, computes no reference, and writes the same CSV files.
if small --resume 2> "$work/resume.err"; then pass; else fail "resume: exit $?"; cat "$work/resume.err" >&2; fi
[ "$(grep -c ' reused$' "$work/resume.err")" = 2 ] && pass || fail "resume: not every run reused"
grep -q "reference minimum" "$work/resume.err" && fail "resume: reference computed" || pass
same_csv "$work/first" "$out" && pass || fail "resume: CSV files differ"
if python3 - "$work/first/bench.json" "$out/bench.json" <<'PY'
import json, sys
first, again = (json.load(open(p)) for p in sys.argv[1:])
assert first["reused_runs"] == 0 and again["reused_runs"] == 2, (first, again)
assert again["resume"] is True and again["scenes"] == ["s2d_086"] and again["methods"] == ["fire", "cg"]
assert again["run_seconds"] == first["run_seconds"] > 0, (first, again)
assert again["wall_seconds"] > 0
PY
then pass; else fail "bench.json"; fi

# 3. A run whose record is missing (killed before it ended) is run again, alone.
rm "$out/records/suite-s2d_086-cg-0.json"
if small --resume 2> "$work/partial.err"; then pass; else fail "partial resume: exit $?"; fi
[ "$(grep -c ' reused$' "$work/partial.err")" = 1 ] && grep -q '^s2d_086 *cg .* s$' "$work/partial.err" \
  && pass || fail "partial resume: not fire reused and cg run"
[ -s "$out/records/suite-s2d_086-cg-0.json" ] && pass || fail "partial resume: no new record"
same_csv "$work/first" "$out" timeless && pass || fail "partial resume: CSV files differ"

# 4. Records made with other settings are run again (here: another number of repeats).
if small --resume --repeats 2 2> "$work/repeats.err"; then pass; else fail "--repeats 2: exit $?"; fi
grep -q ' reused$' "$work/repeats.err" && fail "--repeats 2 reused a record of --repeats 1" || pass
[ "$(ls "$out/records" | wc -l)" = 4 ] && pass || fail "--repeats 2: $(ls "$out/records")"
# Nor are they reused under another thread count: the same results, other timings.
if small --resume --repeats 2 --threads $(($(nproc) + 1)) 2> "$work/threads.err"; then pass; else fail "--threads: exit $?"; fi
grep -q ' reused$' "$work/threads.err" && fail "--threads reused a record of another thread count" || pass
# A first repeat slower than --repeat-below is not repeated.
if small --resume --repeats 2 --repeat-below 1e-9 2> "$work/below.err"; then pass; else fail "--repeat-below: exit $?"; fi
[ "$(grep -c 'not repeated: the first took' "$work/below.err")" = 2 ] && pass || fail "--repeat-below: $(cat "$work/below.err")"
[ "$(grep -c '^1,' "$out/runs.csv")" = 0 ] && pass || fail "--repeat-below: repeat 1 in runs.csv"
grep -q '"skipped_repeats": 2' "$out/bench.json" && pass || fail "--repeat-below: bench.json $(cat "$out/bench.json")"

# 5. Bad input: exit 2, a message naming the bad value, and the records left as they were.
expect_refusal() {  # expect_refusal WHAT PATTERN ARGS...
  local what=$1 pattern=$2
  shift 2
  local before after rc
  before=$(cd "$out/records" && md5sum * | md5sum)
  bench "$@" 2> "$work/bad.err"
  rc=$?
  after=$(cd "$out/records" && md5sum * | md5sum)
  if [ $rc = 2 ] && grep -q -- "$pattern" "$work/bad.err" && [ "$before" = "$after" ]; then
    pass
  else
    fail "$what: exit $rc, records $([ "$before" = "$after" ] && echo kept || echo changed): $(cat "$work/bad.err")"
  fi
}
expect_refusal "unknown scene" "unknown scene 's9d_000'.*s2d_086, nj2d_1e-4" --scene s2d_086,s9d_000
expect_refusal "full-suite scene in --quick" "s3d_070.*full suite only" --scene s3d_070
expect_refusal "unknown method" "unknown method 'sgd'.*fire2006" --method fire,sgd --resume
expect_refusal "probe in --quick" "unknown method 'fire_dt0.5'" --method fire_dt0.5
expect_refusal "no run selected" "random3d_n256: no run of this scene" --scene random3d_n256 --method fire2006
"$exe" bench --quick --scene s9d_000 --out "$work/fresh" 2> /dev/null
[ ! -e "$work/fresh" ] && pass || fail "unknown scene: the output folder was created"
damaged="$out/records/suite-s2d_086-fire-0.json"
head -c 200 "$damaged" > "$work/cut" && cp "$work/cut" "$damaged"
expect_refusal "truncated record" "damaged record: $damaged" --scene s2d_086 --method fire,cg --resume --repeats 2
python3 -c "import json; j=json.load(open('$out/records/suite-s2d_086-cg-0.json')); j['run'].pop('z'); json.dump(j, open('$damaged', 'w'))"
expect_refusal "record without a field" "$damaged.*no field 'z'" --scene s2d_086 --method fire,cg --resume --repeats 2
python3 -c "import json; j=json.load(open('$out/records/suite-s2d_086-cg-0.json')); json.dump(j, open('$damaged', 'w'))"
expect_refusal "record under another name" "$damaged: holds the record of suite-s2d_086-cg-0.json" \
  --scene s2d_086 --method fire,cg --resume --repeats 2

finish cli_bench_resume

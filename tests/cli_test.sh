#!/usr/bin/env bash
# End-to-end checks of the loosepack executable: exit codes, messages naming bad values,
# the output files of a small decompression, and resuming a killed run.
# Usage: cli_test.sh LOOSEPACK_BINARY SCENES_DIR
set -uo pipefail
bin=$1
scenes=$2
source "$(dirname "$0")/cli_common.sh"

# expect CODE PATTERN -- ARGS...: exit code CODE and stderr matching PATTERN.
expect() {
  local code=$1 pattern=$2
  shift 3
  "$bin" "$@" >"$work/out" 2>"$work/err"
  local got=$?
  if [ "$got" -ne "$code" ]; then
    fail "loosepack $* exited $got, expected $code; stderr: $(head -c 300 "$work/err")"
  elif [ -n "$pattern" ] && ! grep -qiE -- "$pattern" "$work/err"; then
    fail "loosepack $*: stderr does not mention '$pattern': $(head -c 300 "$work/err")"
  else
    pass
  fi
}

expect 0 "" -- --help
expect 0 "" -- decompress --help
# Bad input (flags, state files, checkpoints, output paths, memory) is catalogued in
# cli_bad_input_test.sh; the refusals below need the run made here.

# Minimise a shared scene and export it.
expect 0 "" -- minimise "$scenes/s2d_086.json" --out "$work/relaxed.json" --report "$work/report.json" --quiet
grep -q '"converged": true' "$work/report.json" && pass || fail "minimise report not converged"
grep -q '"termination": "converged"' "$work/report.json" && pass || fail "minimise report lacks termination"
expect 0 "" -- export "$work/relaxed.json" --xyz "$work/relaxed.xyz"
[ "$(head -n1 "$work/relaxed.xyz")" = "1024" ] && pass || fail "xyz first line is not N"
expect 1 "did not converge" -- minimise "$scenes/s3d_065.json" --out "$work/b.json" --max-evals 10
# Damped dynamics finishes a state FIRE left part-relaxed (residual ~3e-4).
expect 1 "did not converge" -- minimise "$scenes/s2d_086.json" --out "$work/part.json" --max-evals 3000
# loosepack's own L-BFGS relaxes a shared scene and reports itself, and a decompression runs on it.
expect 0 "" -- minimise "$scenes/s2d_086.json" --minimiser lbfgs-lean --out "$work/lean.json" --report "$work/lean.report.json" --quiet
grep -q '"minimiser": "lbfgs-lean"' "$work/lean.report.json" && grep -q '"converged": true' "$work/lean.report.json" &&
  pass || fail "minimise --minimiser lbfgs-lean did not report a converged lbfgs-lean run"
expect 0 "" -- decompress --dim 2 --n 32 --minimiser lbfgs-lean --out "$work/lean-run" --quiet
grep -q '"minimiser": "lbfgs-lean"' "$work/lean-run/summary.json" && pass || fail "decompress summary lacks lbfgs-lean"
# Threads change nothing but the time: 6,000 particles take the threaded loops.
expect 0 "" -- random --dim 3 --n 6000 --phi 0.66 --seed 2 --out "$work/big.json"
for t in 1 2; do
  "$bin" minimise "$work/big.json" --minimiser cg --max-evals 300 --threads $t --out "$work/big.$t.json" \
    --report "$work/big.$t.report.json" --quiet 2>/dev/null
done
cmp -s "$work/big.1.json" "$work/big.2.json" && pass || fail "minimise --threads 1 and 2 wrote different states"
diff <(grep -v wall_seconds "$work/big.1.report.json") <(grep -v wall_seconds "$work/big.2.report.json") >/dev/null &&
  grep -q '"force_evaluations": 300' "$work/big.1.report.json" && pass ||
  fail "minimise --threads 1 and 2 wrote different reports"
expect 0 "" -- minimise "$work/part.json" --minimiser damped --out "$work/finished.json" --report "$work/damped.json" --quiet
grep -q '"minimiser": "damped"' "$work/damped.json" && grep -q '"converged": true' "$work/damped.json" &&
  pass || fail "damped dynamics did not finish a part-relaxed state"

# A small decompression: outputs, exact trace header, bad --out reuse.
run="$work/run2d"
expect 0 "" -- decompress --dim 2 --n 64 --seed 3 --out "$run" --quiet
for f in summary.json trace.csv jammed.json checkpoint.json; do
  [ -s "$run/$f" ] && pass || fail "decompress did not write $f"
done
header=$(head -n1 "$run/trace.csv")
[ "$header" = "step,phi,pressure,energy_per_particle,z,contacts,rattlers,sliding_fraction,max_residual,iterations,force_evals,seconds" ] \
  && pass || fail "trace.csv header is '$header'"
for key in dim n mu seed phi_c z_c phi_c_err z_c_err steps force_evaluations wall_seconds converged last_jammed; do
  grep -q "\"$key\"" "$run/summary.json" && pass || fail "summary.json lacks $key"
done
grep -q '"verdict": "isostatic"' "$run/summary.json" && pass || fail "summary.json rigidity verdict is not isostatic"
expect 2 "already holds a run" -- decompress --dim 2 --n 64 --out "$run"
expect 2 "do not pass --n" -- decompress --resume "$run" --n 10
expect 0 "" -- decompress --resume "$run" --quiet

# Killing and resuming runs, and repeating them bit for bit: cli_resume_test.sh.

# --moduli: moduli.csv beside the trace, a row per trace row with its step, phi, pressure and
# z, and B > 0; the run itself unchanged; kept by --resume; refused with friction.
moduli_run="$work/moduli2d"
expect 0 "" -- decompress --dim 2 --n 64 --seed 3 --moduli --out "$moduli_run" --quiet
header=$(head -n1 "$moduli_run/moduli.csv")
[ "$header" = "step,phi,pressure,z,bulk_modulus,shear_modulus,bulk_modulus_affine,shear_modulus_affine,seconds" ] \
  && pass || fail "moduli.csv header is '$header'"
python3 - "$moduli_run" <<'PY' && pass || fail "moduli.csv does not follow trace.csv row by row with B > 0"
import csv, sys
d = sys.argv[1]
trace = list(csv.DictReader(open(f"{d}/trace.csv")))
moduli = list(csv.DictReader(open(f"{d}/moduli.csv")))
assert len(trace) == len(moduli) > 2, (len(trace), len(moduli))
for t, m in zip(trace, moduli):
    assert all(t[k] == m[k] for k in ("step", "phi", "pressure", "z")), (t, m)
    assert float(m["bulk_modulus"]) > 0 and float(m["shear_modulus"]) <= float(m["shear_modulus_affine"]), m
PY
diff <(cut -d, -f1-11 "$run/trace.csv") <(cut -d, -f1-11 "$moduli_run/trace.csv") >/dev/null && pass ||
  fail "--moduli changed the trace"
grep -q '"moduli": true' "$moduli_run/run.json" && grep -q '"moduli": false' "$run/run.json" && pass ||
  fail "run.json does not record moduli"
cp "$moduli_run/moduli.csv" "$work/moduli-before.csv"
expect 0 "" -- decompress --resume "$moduli_run" --quiet
cmp -s "$moduli_run/moduli.csv" "$work/moduli-before.csv" && pass || fail "resuming a finished run changed its moduli.csv"
expect 2 "do not pass --moduli" -- decompress --resume "$run" --moduli
expect 2 "--moduli needs a frictionless run \(mu = 0\).*got mu = 0.5" -- \
  decompress --dim 2 --n 64 --mu 0.5 --moduli --out "$work/moduli-mu" --quiet
[ ! -e "$work/moduli-mu" ] && pass || fail "decompress --moduli --mu 0.5 left a folder"
# aggregate: the G/B law and its points from the run with moduli; the other counted.
expect 0 "" -- aggregate "$moduli_run" "$run" --out "$work/moduli-agg" --no-plots
grep -q "^2,64,frictionless,static,G_over_B_vs_dz," "$work/moduli-agg/power_laws.csv" && pass ||
  fail "aggregate power_laws.csv lacks G_over_B_vs_dz"
[ -s "$work/moduli-agg/moduli.csv" ] && grep -q "1 frictionless run with moduli.csv (1 without, left out)" \
  "$work/moduli-agg/report.md" && pass || fail "aggregate did not write moduli.csv or count the runs without"

# A LAMMPS dump beside the run: a frame per accepted step, TIMESTEP the trace's step; a
# resume goes on with it, and may not add or move one.
dumped="$work/dumped"
expect 0 "" -- decompress --dim 2 --n 32 --seed 3 --out "$dumped" --dump "$work/frames.dump" --quiet
steps=$(tail -n +2 "$dumped/trace.csv" | cut -d, -f1)
[ "$(awk '/^ITEM: TIMESTEP$/ { getline; print }' "$work/frames.dump")" = "$steps" ] && pass ||
  fail "the dump's timesteps are not the trace's steps"
[ "$(grep -c '^ITEM: ATOMS id type x y z radius fx fy fz$' "$work/frames.dump")" -eq "$(echo "$steps" | wc -l)" ] &&
  pass || fail "the dump does not have one frame per trace row"
[ "$(wc -l <"$work/frames.dump")" -eq $(((32 + 9) * $(echo "$steps" | wc -l))) ] && pass || fail "dump frames are not 41 lines each"
cp "$work/frames.dump" "$work/frames-before.dump"
expect 2 "started without --dump" -- decompress --resume "$run" --dump "$work/late.dump"
expect 2 "writes its dump to .*frames.dump" -- decompress --resume "$dumped" --dump "$work/elsewhere.dump"
expect 0 "" -- decompress --resume "$dumped" --dump "$work/frames.dump" --quiet
cmp -s "$work/frames.dump" "$work/frames-before.dump" && pass || fail "resuming a finished run changed its dump"

# Formats: a state through LAMMPS data and extended XYZ and back, bit for bit; a dump frame;
# the material constants kept from a state or given.
expect 0 "" -- convert "$run/jammed.json" "$work/jammed.data"
expect 0 "" -- convert "$work/jammed.data" "$work/from-data.json"
expect 0 "" -- convert "$run/jammed.json" "$work/jammed.xyz"
expect 0 "" -- convert "$work/jammed.xyz" "$work/from-xyz.json"
expect 0 "" -- convert "$run/jammed.json" "$work/jammed.lmp"
expect 0 "" -- convert "$work/jammed.lmp" "$work/jammed.extxyz"
expect 0 "" -- convert "$work/jammed.extxyz" "$work/from-both.json"
expect 0 "" -- convert "$run/jammed.json" "$work/jammed.dump"
expect 0 "" -- convert "$scenes/f2d_mu0.5.json" "$work/friction.json"
expect 0 "" -- convert "$scenes/f2d_mu0.5.json" "$work/friction-off.json" --mu 0
expect 0 "" -- convert "$work/jammed.xyz" "$work/given.json" --mu 0.3 --kt-ratio 0.5
python3 - "$run/jammed.json" "$work" "$scenes/f2d_mu0.5.json" <<'PY' && pass || fail "convert does not round-trip states"
import json, sys
original, work, friction = json.load(open(sys.argv[1])), sys.argv[2], json.load(open(sys.argv[3]))
for name in ("from-data", "from-xyz", "from-both"):
    back = json.load(open(f"{work}/{name}.json"))
    for key in ("dim", "box", "diameters", "positions", "mu", "kn", "kt"):
        assert back[key] == original[key], (name, key)
    # The contacts are found again from the positions: the same pairs and forces.
    assert back["contacts"] == original["contacts"], name
dump = open(f"{work}/jammed.dump").read().splitlines()
assert dump[1] == "0" and int(dump[3]) == len(original["positions"]), dump[:4]
kept = json.load(open(f"{work}/friction.json"))
assert kept["mu"] == friction["mu"] and kept["kt"] == friction["kt"]
springs = {(c["i"], c["j"]): c["spring"] for c in kept["contacts"]}  # every contact, 0 if unlisted
assert all(springs[(c["i"], c["j"])] == c["spring"] for c in friction["contacts"])
off = json.load(open(f"{work}/friction-off.json"))
assert off["mu"] == 0 and all(c["spring"] == [0.0, 0.0] for c in off["contacts"])
given = json.load(open(f"{work}/given.json"))
assert given["mu"] == 0.3 and given["kt"] == 0.5 and given["kn"] == 1
PY

# Rigidity analysis: the jammed state of the run above and an unrelaxed scene.
expect 0 "" -- analyse --help
expect 0 "" -- analyse "$run/jammed.json" --json "$work/rigidity.json"
grep -qE '"floppy_modes": 0,' "$work/rigidity.json" && pass || fail "jammed state has floppy modes"
grep -qE '"verdict": "(isostatic|hyperstatic)"' "$work/rigidity.json" && pass || fail "jammed state not rigid"
for key in n rattlers contacts sliding_contacts dofs constraints rank rank_tolerance floppy_modes \
  hessian_zero_modes isostatic_contacts excess_contacts lowest_eigenvalue verdict; do
  grep -q "\"$key\"" "$work/rigidity.json" && pass || fail "analyse JSON lacks $key"
done
grep -qi "verdict" "$work/out" && pass || fail "analyse prints no table"
expect 0 "" -- analyse "$scenes/s2d_086.json" --json "$work/random.json"
grep -q '"verdict": "hypostatic"' "$work/random.json" && pass || fail "an unrelaxed random state is not hypostatic"
# The moduli: positive numbers and a D^2 x D^2 tensor for the jammed state, null for the
# unrelaxed one.
python3 - "$work/rigidity.json" "$work/random.json" <<'PY' && pass || fail "analyse moduli"
import json, sys
jammed, random = (json.load(open(p)) for p in sys.argv[1:])
assert 0 < jammed["bulk_modulus"] < jammed["bulk_modulus_affine"], jammed
assert 0 < jammed["shear_modulus"] < jammed["shear_modulus_affine"], jammed
d = jammed["dim"]
c = jammed["elastic_tensor"]
assert len(c) == d * d and all(len(row) == d * d for row in c), c
assert abs(sum(c[i * d + i][k * d + k] for i in range(d) for k in range(d)) / d**2 - jammed["bulk_modulus"]) < 1e-9 * jammed["bulk_modulus"]
for key in ("bulk_modulus", "bulk_modulus_affine", "shear_modulus", "shear_modulus_affine", "elastic_tensor"):
    assert random[key] is None, (key, random)
PY

# A frictional triangle of pressed discs: no rattlers with friction, one floppy mode.
printf '{"format": "loosepack-state/1", "dim": 2, "box": [10, 10], "mu": 0.5, "diameters": [1, 1, 1], "positions": [[5.5196152422706632, 5], [4.7401923788646684, 5.45], [4.7401923788646684, 4.55]]}' >"$work/triangle.json"
expect 0 "" -- analyse "$work/triangle.json" --json "$work/triangle-rigidity.json"
grep -q '"floppy_modes": 1,' "$work/triangle-rigidity.json" && pass || fail "frictional triangle: floppy modes"
grep -q '"constraints": 6,' "$work/triangle-rigidity.json" && pass || fail "frictional triangle: constraints"

# Size distributions: the defaults spelt out are the default start byte for byte; a file
# of diameters is the start's, in its order; a run carries its distribution and a
# --continue with another is refused.
expect 0 "" -- random --dim 2 --n 64 --out "$work/rdef.json"
expect 0 "" -- random --dim 2 --n 64 --dist bidisperse:1.4:0.5 --out "$work/rbi.json"
cmp -s "$work/rdef.json" "$work/rbi.json" && pass || fail "random --dist bidisperse:1.4 differs from the 2D default"
expect 0 "" -- random --dim 3 --n 64 --out "$work/rdef3.json"
expect 0 "" -- random --dim 3 --n 64 --dist mono --out "$work/rmono.json"
cmp -s "$work/rdef3.json" "$work/rmono.json" && pass || fail "random --dist mono differs from the 3D default"
python3 -c "
import random; random.seed(4)
print('# diameters'); [print(repr(random.uniform(0.8, 1.25))) for _ in range(300)]" >"$work/d300.txt"
expect 0 "" -- random --dim 3 --diameters "$work/d300.txt" --out "$work/rfile.json"
python3 - "$work/d300.txt" "$work/rfile.json" <<'PY' && pass || fail "random --diameters does not give the file's diameters"
import json, sys
listed = [float(l) for l in open(sys.argv[1]) if not l.startswith("#")]
state = json.load(open(sys.argv[2]))
sys.exit(not (state["diameters"] == listed and len(state["positions"]) == 300))
PY
expect 0 "" -- decompress --dim 2 --n 64 --dist lognormal:1:0.1 --out "$work/poly" --quiet
grep -q '"size_distribution": "lognormal:1:0.1"' "$work/poly/summary.json" && pass || fail "summary lacks the distribution"
grep -q '"verdict": "isostatic"' "$work/poly/summary.json" && pass || fail "polydisperse run not isostatic"
expect 2 'holds a run with size_distribution = "lognormal:1:0.1", not "lognormal:1:0.2"' -- \
  decompress --dim 2 --n 64 --dist lognormal:1:0.2 --out "$work/poly" --continue --quiet
expect 0 "has finished" -- decompress --dim 2 --n 64 --dist lognormal:1:0.1 --out "$work/poly" --continue
expect 2 "do not pass --dist" -- decompress --resume "$work/poly" --dist mono

finish cli_test

#!/usr/bin/env bash
# loosepack bench: the quick suite runs end to end once (no timing assertions), and bad
# input is refused with exit 2.
set -euo pipefail
exe="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

set +e
"$exe" bench --quick --repeats 0 --out "$tmp/x" 2> "$tmp/err"; rc=$?
set -e
[[ $rc == 2 ]] || fail "--repeats 0: exit $rc"
grep -q -- "--repeats" "$tmp/err" || fail "--repeats 0: message does not name the flag"
set +e
"$exe" bench --quick --scenes "$tmp/none" --out "$tmp/x" 2> "$tmp/err"; rc=$?
set -e
[[ $rc == 2 ]] || fail "--scenes missing: exit $rc"

# One BLAS thread: the suite is serial, and a loaded machine makes OpenBLAS threads spin.
OPENBLAS_NUM_THREADS=1 "$exe" bench --quick --quiet --out "$tmp/out"
for f in runs.csv summary.csv traces.csv scaling.csv bench.json; do
  [[ -s "$tmp/out/$f" ]] || fail "missing $f"
done
head -1 "$tmp/out/summary.csv" | grep -q '^scene,group,dim,n,method,termination,' || fail "summary header"
# Every quick scene and method has a row, and the frictional scene maps CG's line-search
# failure (or any ending) without a silent gap.
for s in s3d_065 s2d_086 nj2d_1e-4 f2d_mu0.5; do
  for m in fire fire2006 cg lbfgs newton; do
    grep -q "^$s,[^,]*,[23],[0-9]*,$m," "$tmp/out/summary.csv" || fail "no row for $s $m"
  done
done
grep -q '^f2d_mu0.5,frictional,2,64,newton,converged,' "$tmp/out/summary.csv" || fail "newton on friction"
if /usr/bin/python3 -c 'import matplotlib' 2> /dev/null; then
  for c in speed_accuracy scaling failure_map; do
    [[ -s "$tmp/out/$c.png" && -s "$tmp/out/$c.svg" ]] || fail "chart $c"
  done
fi
echo "cli_bench: ok"

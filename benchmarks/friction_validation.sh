#!/usr/bin/env bash
# Frictional validation (hours on 2 cores, so not part of ctest): 3D monodisperse N = 1024
# at mu = 1 over seeds 1-3, mean phi_c in [0.540, 0.575] and z_c in [3.8, 4.3]; 2D
# bidisperse N = 512 over mu = 0, 0.01, 0.1, 1, phi_c and z_c falling with mu (means over
# seeds 1..SEEDS_2D). All runs use --prep frictional: friction on during the compression.
# 3D N = 1024 at mu = 0.1 (seed 1) is run too, for its cost.
# Usage: benchmarks/friction_validation.sh [SEEDS_2D]   LOOSEPACK=path picks the binary,
# JOBS=k the runs in parallel (default: all cores).
# Run folders go to runs/friction-validation/; finished runs are reused, killed ones resumed.
set -uo pipefail
cd "$(dirname "$0")/.."
seeds_2d=${1:-1}
bin=${LOOSEPACK:-./build/loosepack}
out=runs/friction-validation
jobs=${JOBS:-$(nproc)}
mkdir -p "$out"

run() {  # dim n mu seed
  local dir="$out/$1d-n$2-mu$3-seed$4"
  if [ -f "$dir/summary.json" ]; then return; fi
  if [ -f "$dir/checkpoint.json" ]; then
    "$bin" decompress --resume "$dir" --quiet >/dev/null 2>>"$dir.err"
  else
    "$bin" decompress --dim "$1" --n "$2" --mu "$3" --seed "$4" --prep frictional --out "$dir" \
      --quiet >/dev/null 2>"$dir.err"
  fi
}

export -f run
export bin out
{
  for seed in 1 2; do echo 3 1024 1 "$seed"; done
  for mu in 0 0.01 0.1 1; do
    for seed in $(seq 1 "$seeds_2d"); do echo 2 512 "$mu" "$seed"; done
  done
  echo 3 1024 1 3
  echo 3 1024 0.1 1
} | xargs -P "$jobs" -L 1 bash -c 'run "$@"' _

python3 - "$out" "$seeds_2d" <<'PY'
import json, os, sys
out, seeds_2d = sys.argv[1], int(sys.argv[2])
def summary(dim, n, mu, seed):
    path = os.path.join(out, f"{dim}d-n{n}-mu{mu}-seed{seed}", "summary.json")
    return json.load(open(path)) if os.path.exists(path) else None
failures = 0
def check(ok, what):
    global failures
    print(("ok   " if ok else "FAIL ") + what)
    failures += 0 if ok else 1
print("| dim | N | mu | seed | phi_c | z_c | last jammed phi (p) | n_s | ending | force evaluations | wall s |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
rows = [(3, 1024, "1", s) for s in (1, 2, 3)] + [(3, 1024, "0.1", 1)]
rows += [(2, 512, mu, s) for mu in ("0", "0.01", "0.1", "1") for s in range(1, seeds_2d + 1)]
for dim, n, mu, seed in rows:
    s = summary(dim, n, mu, seed)
    if s is None:
        print(f"| {dim} | {n} | {mu} | {seed} | - | - | - | - | missing | - | - |")
        continue
    print(f"| {dim} | {n} | {mu} | {seed} | {s['phi_c']:.5f} | {s['z_c']:.3f} | "
          f"{s['unjamming_bracket']['phi_jammed']:.5f} ({s['unjamming_bracket']['pressure_jammed']:.1e}) | "
          f"{s['last_jammed']['sliding_fraction']:.3f} | {s['ending'].split(':')[0] if 'ending' in s else ('bracketed' if s['converged'] else 'unresolved')} | "
          f"{s['force_evaluations']} | {s['wall_seconds']:.0f} |")
three = [summary(3, 1024, "1", s) for s in (1, 2, 3)]
if all(three):
    phi = sum(s["phi_c"] for s in three) / 3
    z = sum(s["z_c"] for s in three) / 3
    check(0.540 <= phi <= 0.575, f"3D mu = 1 mean phi_c {phi:.4f} in [0.540, 0.575]")
    check(3.8 <= z <= 4.3, f"3D mu = 1 mean z_c {z:.3f} in [3.8, 4.3]")
else:
    check(False, "3D mu = 1: runs missing")
means = []
for mu in ("0", "0.01", "0.1", "1"):
    runs = [summary(2, 512, mu, s) for s in range(1, seeds_2d + 1)]
    runs = [r for r in runs if r]
    if not runs:
        check(False, f"2D mu = {mu}: runs missing")
        continue
    means.append((mu, sum(r["phi_c"] for r in runs) / len(runs), sum(r["z_c"] for r in runs) / len(runs)))
for (mu_a, phi_a, z_a), (mu_b, phi_b, z_b) in zip(means, means[1:]):
    check(phi_b < phi_a, f"2D phi_c falls from mu {mu_a} ({phi_a:.4f}) to {mu_b} ({phi_b:.4f})")
    check(z_b < z_a, f"2D z_c falls from mu {mu_a} ({z_a:.3f}) to {mu_b} ({z_b:.3f})")
sys.exit(1 if failures else 0)
PY

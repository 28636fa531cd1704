#!/usr/bin/env bash
# Wall time of `loosepack analyse` on a frictionless jammed packing, and where it goes.
# Usage: benchmarks/bench_analyse.sh [DIM] [N] [SEED] [RESOLUTION]  (defaults 3 16384 1 1e-4)
# The jammed packing is made once by `loosepack decompress` with the given resolution (1e-4
# instead of the default 1e-6 keeps a 3D N = 16384 run near 10 minutes) and reused from
# runs/bench-analyse/. Prints a markdown table. LOOSEPACK=path picks the binary (default
# build/loosepack).
set -euo pipefail
cd "$(dirname "$0")/.."
dim=${1:-3}
n=${2:-16384}
seed=${3:-1}
resolution=${4:-1e-4}
bin=${LOOSEPACK:-./build/loosepack}
dir=runs/bench-analyse/${dim}d-n${n}-seed${seed}-res${resolution}
if [ ! -s "$dir/jammed.json" ]; then
  rm -rf "$dir"
  mkdir -p "$(dirname "$dir")"
  echo "making the jammed packing in $dir (decompress --resolution $resolution)" >&2
  "$bin" decompress --dim "$dim" --n "$n" --seed "$seed" --resolution "$resolution" --out "$dir" --quiet >&2
fi
"$bin" analyse "$dir/jammed.json" --json "$dir/rigidity.json" --quiet
python3 - "$dir/rigidity.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
s = r["seconds"]
print("| N | N' | contacts | rank | floppy | zero modes | excess | lowest eigenvalue | verdict |")
print("|---|---|---|---|---|---|---|---|---|")
print(f"| {r['n']} | {r['backbone_particles']} | {r['backbone_contacts']} | {r['rank']} | "
      f"{r['floppy_modes']} | {r['hessian_zero_modes']} | {r['excess_contacts']:g} | "
      f"{r['lowest_eigenvalue']:.4g} | {r['verdict']} |")
print()
print("| total s | contacts and rattlers | assembly | rank (SPQR) | mode count (CHOLMOD) | lowest eigenvalue |")
print("|---|---|---|---|---|---|")
print(f"| {s['total']:.2f} | {s['network']:.2f} | {s['assembly']:.2f} | {s['rank']:.2f} | "
      f"{s['factorisation']:.2f} | {s['eigenvalue']:.2f} |")
PY

#!/usr/bin/env bash
# Wall time and force evaluations of one frictionless decompression per minimiser, on the
# same seed. Usage: benchmarks/decompression.sh [DIM] [N] [SEED]  (defaults 3 1024 1)
# Prints a markdown table; run folders go to runs/bench-decompression/. LOOSEPACK=path picks
# the binary (default build/loosepack); METHODS="fire cg" picks the minimisers.
set -euo pipefail
cd "$(dirname "$0")/.."
dim=${1:-3}
n=${2:-1024}
seed=${3:-1}
out=runs/bench-decompression
bin=${LOOSEPACK:-./build/loosepack}
mkdir -p "$out"
echo "| minimiser | phi_c | z_c | steps | force evaluations | wall s | exit |"
echo "|---|---|---|---|---|---|---|"
for m in ${METHODS:-fire cg lbfgs lbfgs-lean}; do
  dir="$out/${dim}d-n${n}-seed${seed}-$m"
  rm -rf "$dir"
  code=0
  "$bin" decompress --dim "$dim" --n "$n" --seed "$seed" --minimiser "$m" --out "$dir" --quiet \
    >/dev/null 2>"$dir.err" || code=$?
  if [ -f "$dir/summary.json" ]; then
    python3 - "$dir/summary.json" "$m" "$code" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"| {sys.argv[2]} | {s['phi_c']:.6f} | {s['z_c']:.4f} | {s['steps']} | {s['force_evaluations']} | "
      f"{s['wall_seconds']:.1f} | {sys.argv[3]} |")
PY
  else
    echo "| $m | - | - | - | - | - | $code: $(tail -n1 "$dir.err") |"
  fi
done

#!/usr/bin/env bash
# The README's stress-strain figure: 3D N = 1024 (the shared scene s3d_065, phi = 0.65)
# relaxed without friction, then sheared quasistatically to strain 0.5 in steps of 1e-3,
# at mu = 0 and at mu = 1 (the same relaxed state with friction switched on, zero springs).
# Writes data/reference/shear/{mu0,mu1}/ (the runs' stress_strain.csv, summary.json and
# run.json) and data/reference/shear/stress_strain_3d.{png,svg}.
# Usage: benchmarks/shear_curves.sh [LOOSEPACK] (default build/loosepack); OUT=DIR keeps the
# full run folders there (default a temporary folder); PYTHON=... a python3 with matplotlib.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$root/build/loosepack}
out=${OUT:-$(mktemp -d)}
python=${PYTHON:-/usr/bin/python3}  # with matplotlib, as aggregate --python
dest=$root/data/reference/shear
mkdir -p "$out" "$dest"
"$bin" minimise "$root/data/scenes/s3d_065.json" --out "$out/start_mu0.json" --quiet
"$python" - "$out/start_mu0.json" "$out/start_mu1.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["mu"] = 1.0
json.dump(s, open(sys.argv[2], "w"))
PY
for mu in 0 1; do
  [ -f "$out/mu$mu/summary.json" ] || if [ -f "$out/mu$mu/checkpoint.json" ]; then
    "$bin" shear --resume "$out/mu$mu" --quiet
  else
    "$bin" shear "$out/start_mu$mu.json" --strain-step 1e-3 --max-strain 0.5 --out "$out/mu$mu" --quiet
  fi
  mkdir -p "$dest/mu$mu"
  cp "$out/mu$mu/stress_strain.csv" "$out/mu$mu/summary.json" "$out/mu$mu/run.json" "$dest/mu$mu/"
done
"$python" "$root/benchmarks/plot_shear.py" "$dest" stress_strain_3d "$dest/mu0=mu = 0" "$dest/mu1=mu = 1"
echo "figure: $dest/stress_strain_3d.png"

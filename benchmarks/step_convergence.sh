#!/usr/bin/env bash
# Convergence of the frictional protocol in its own steps (3D N = 1024, mu = 1, seeds 1-3):
# the defaults; the decompression's largest step halved twice; the frictional preparation's
# step halved twice; its per-relaxation cap doubled twice. One decompress per setting and
# seed, JOBS at a time; finished runs are skipped on a rerun (--continue). Prints phi_c and
# z_c per setting (mean and standard error over the seeds).
# Usage: benchmarks/step_convergence.sh [EXTRA decompress FLAGS...]
#   LOOSEPACK=binary (default build/loosepack), JOBS=k (default: all cores),
#   OUT=folder (default runs/step_convergence), SEEDS="1 2 3", MU=1.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${LOOSEPACK:-build/loosepack}
jobs=${JOBS:-$(nproc)}
out=${OUT:-runs/step_convergence}
seeds=${SEEDS:-1 2 3}
mu=${MU:-1}
settings=(
  "default|"
  "max_step_2.5e-3|--max-step 2.5e-3"
  "max_step_1.25e-3|--max-step 1.25e-3"
  "prep_step_2.5e-3|--prep-step 2.5e-3"
  "prep_step_1.25e-3|--prep-step 1.25e-3"
  "prep_cap_40000|--prep-max-evals 40000"
  "prep_cap_80000|--prep-max-evals 80000"
)
mkdir -p "$out"
tasks=()
for s in $seeds; do
  for entry in "${settings[@]}"; do
    name=${entry%%|*}
    flags=${entry#*|}
    tasks+=("$bin decompress --dim 3 --n 1024 --mu $mu --seed $s --prep frictional $flags $* --out $out/$name-seed$s --continue --quiet")
  done
done
# Exit 1 (unresolved) is a result, not an error.
printf '%s\n' "${tasks[@]}" | xargs -P "$jobs" -I{} sh -c '{} > /dev/null 2>&1 || [ $? -eq 1 ]'
python3 - "$out" "${settings[@]}" <<'PY'
import json, math, os, sys
out, settings = sys.argv[1], [s.split("|")[0] for s in sys.argv[2:]]
print("| setting | phi_c | z_c | endings | wall s (sum) |")
print("|---|---|---|---|---|")
for name in settings:
    runs = [json.load(open(os.path.join(out, d, "summary.json")))
            for d in sorted(os.listdir(out)) if d.startswith(name + "-seed")
            and os.path.exists(os.path.join(out, d, "summary.json"))]
    if not runs:
        continue
    def stat(key):
        v = [r[key] for r in runs]
        m = sum(v) / len(v)
        e = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1) / len(v)) if len(v) > 1 else float("nan")
        return f"{m:.5f} ± {e:.5f}" if key == "phi_c" else f"{m:.3f} ± {e:.3f}"
    endings = ", ".join(r["ending"].split(":")[0] for r in runs)
    print(f"| {name} | {stat('phi_c')} | {stat('z_c')} | {endings} | {sum(r['wall_seconds'] for r in runs):.0f} |")
PY

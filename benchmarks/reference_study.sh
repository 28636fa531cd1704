#!/usr/bin/env bash
# The reference study (docs/results.md), resumable: rerun it after a kill and
# finished runs are skipped, the others resumed from their checkpoints.
#  1. the default sweep: mu in {0, 0.001, 0.01, 0.1, 0.2, 0.5, 1, 10} x seeds 1-5 x
#     {3D monodisperse, 2D bidisperse 1:1.4} N = 1024, the quench (the random start at
#     phi_i relaxed with friction on by damped MD), history kept;
#  2. the same with the frictional compression as the preparation, seeds 1..SEEDS_EXTRA;
#  3. the same with the frictionless preparation, seeds 1..SEEDS_EXTRA (phi_c and n_s
#     against mu for every preparation);
#  4. mu = 1 with the history reset every 2 and every 8 steps and with none, seeds
#     1..SEEDS_EXTRA (z against phi per history);
# then `loosepack aggregate` of all four into DEST, with provenance.json (commands, sessions,
# machine, commits) and the figures.
# Seed by seed: seed 1 of every setting of all four sweeps, then seed 2, and so on, so that
# every table row and figure has runs behind it early and later seeds add the error bars.
# Each stage is the same sweep restricted by --seeds; its runs keep their names, so a later
# stage skips them.
# Usage: benchmarks/reference_study.sh
#   LOOSEPACK=binary (default build/loosepack), JOBS=k (default: all cores),
#   SEEDS_EXTRA=k (default 2), OUT=folder of the runs (default data/reference/runs),
#   DEST=aggregate folder (default data/reference).
# The runs' results (summary, trace, histograms, log) are small and kept in the repository,
# so the study continues on another machine; their checkpoints and jammed states are not
# (.gitignore): a run in flight when a machine goes away starts again.
set -uo pipefail
cd "$(dirname "$0")/.."
bin=${LOOSEPACK:-build/loosepack}
jobs=${JOBS:-$(nproc)}
seeds_extra=${SEEDS_EXTRA:-2}
out=${OUT:-data/reference/runs}
dest=${DEST:-data/reference}
export OPENBLAS_NUM_THREADS=1  # the rigidity analysis of each run: one core per run

sweep() {  # sweep FOLDER ARGS...: exit 1 (runs that ended unresolved) is a result, not an error
  local folder=$1
  shift
  "$bin" sweep --out "$out/$folder" --jobs "$jobs" "$@"
  local rc=$?
  if [ "$rc" -gt 1 ]; then
    echo "reference_study: sweep $folder failed (exit $rc)" >&2
    exit "$rc"
  fi
}

for seed in $(seq 1 5); do
  sweep default --seeds "$seed" --moduli
  if [ "$seed" -le "$seeds_extra" ]; then
    sweep frictional-prep --prep frictional --seeds "$seed" --moduli
    sweep histories --mu 1 --history reset=2,reset=8,none --seeds "$seed"
    sweep frictionless-prep --prep frictionless --seeds "$seed" --moduli
  fi
done
"$bin" aggregate "$out/default" "$out/frictional-prep" "$out/frictionless-prep" "$out/histories" --out "$dest"

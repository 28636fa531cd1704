#!/usr/bin/env bash
# A fixed-length, seeded libFuzzer run: run_fuzz.sh TARGET SEED_CORPUS WORK_DIR RUNS.
# New inputs go to WORK_DIR (emptied first), never into the versioned seed corpus; a crash
# leaves its input there as crash-* (or leak-*, timeout-*) to reproduce with `TARGET FILE`.
set -euo pipefail
target=$1 seeds=$2 work=$3 runs=$4
rm -rf "$work"
mkdir -p "$work/corpus"
exec "$target" -seed=1 -runs="$runs" -max_len=16384 -timeout=20 -rss_limit_mb=2048 \
  -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus" "$seeds"

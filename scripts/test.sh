#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite with ctest: the fast tests, the CLI tests
# and the validation runs (label `validation`, several minutes on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cd build
ctest --output-on-failure -j"$(nproc)" "$@"

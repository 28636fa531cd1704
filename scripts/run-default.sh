#!/usr/bin/env bash
# Sets up, builds and runs the default job: a frictionless 3D decompression of N = 1024
# monodisperse spheres to the jamming point, printing phi_c and z_c.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
./build/loosepack decompress --dim 3 --n 1024 --mu 0 --seed 1 "$@"

#!/usr/bin/env bash
# Installs the Debian packages loosepack needs (only those missing), then configures and
# builds it in build/. Idempotent: a second run installs nothing and rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

# libopenblas0-pthread becomes the system BLAS (Debian alternatives): SuiteSparse's
# supernodal factorisations with the reference BLAS make `loosepack analyse` 8x slower.
# python3-matplotlib draws the charts of `loosepack bench`; lammps (lmp) reads loosepack's
# LAMMPS data files in tests/cli_lammps_test.sh and is the reference of
# benchmarks/lammps_compare.py. clang with its sanitizer
# and libFuzzer runtimes (libclang-rt-14-dev) and llvm-symbolizer (llvm-14) build and run the
# sanitizer tests and the fuzz targets (preset asan, scripts/test.sh); libomp-dev is clang's
# OpenMP (gcc brings its own). pybind11-dev,
# python3-pybind11 and python3-dev build the Python module (python/), which python3-numpy
# runs and python3-pytest tests (tests/python; python3-ase: its XYZ files both ways).
packages=(build-essential python3 cmake libeigen3-dev libnlopt-cxx-dev libsuitesparse-dev catch2
          libcli11-dev nlohmann-json3-dev libfmt-dev libbenchmark-dev libspectra-dev
          libopenblas0-pthread libomp-dev python3-matplotlib lammps clang libclang-rt-14-dev llvm-14
          pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pytest python3-ase)
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# Unity builds: the sources share the instantiations of Eigen and the JSON library, so a
# whole build takes less compiler time (sanitized: 855 s against 1,391 s; CI's Release build
# 4.6 minutes against 8.3). LOOSEPACK_UNITY=OFF for quicker rebuilds of single files.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCMAKE_UNITY_BUILD="${LOOSEPACK_UNITY:-ON}" >/dev/null
cmake --build build -j"$(nproc)"

# The Python module: a loosepack.pth in the site-packages of Debian's /usr/bin/python3 points
# at build/python, so that `/usr/bin/python3 -c "import loosepack"` works from any folder.
# Rewritten only when it names another folder.
if [ -f build/python/loosepack/__init__.py ] && ls build/python/loosepack/_loosepack*.so >/dev/null 2>&1; then
  site=$(/usr/bin/python3 -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
  pth="$site/loosepack.pth"
  want="$(pwd)/build/python"
  if [ "$(cat "$pth" 2>/dev/null)" != "$want" ]; then
    $sudo mkdir -p "$site"
    echo "$want" | $sudo tee "$pth" >/dev/null
    echo "python: $pth -> $want" >&2
  fi
else
  echo "python: the module was not built (pybind11 missing); loosepack.pth not written" >&2
fi

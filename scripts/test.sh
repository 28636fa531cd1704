#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite with ctest: the fast tests, the CLI tests
# and the validation runs (label `validation`, several minutes on 2 cores). Then the fast
# tests again under AddressSanitizer and UndefinedBehaviorSanitizer (CMake preset asan,
# clang, build-asan/), with the short libFuzzer runs of the input readers (fuzz_*), less
# the four slowest.
# LOOSEPACK_ASAN=0 skips the sanitizer build.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
(cd build && ctest --output-on-failure -j"$(nproc)" "$@")

if [ "${LOOSEPACK_ASAN:-1}" != 0 ]; then
  cmake --preset asan >/dev/null
  cmake --build build-asan -j"$(nproc)"
  # Symbolised stacks in sanitizer reports; -fno-sanitize-recover already makes UB fatal.
  if [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then
    export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
  fi
  export UBSAN_OPTIONS="print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
  # libomp's thread pool is freed after LeakSanitizer looks: not a leak of ours.
  export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
  # The frictional decompressions and the bench smoke test run 5-25x slower sanitized (the
  # history variants 43 s unsanitized, over 13 minutes sanitized, on a slow 2-core box;
  # the preparation's budgets 6 s against 151 s, a preparation left to FIRE 3 s against
  # 49 s); they run unsanitized above, the rest of the code paths here (cli_sweep runs the
  # frictional preparation, and the forced FIRE stall its damped-dynamics fallback).
  # cli_resume runs at N = 256 here (228 s sanitized at 512).
  (cd build-asan && LOOSEPACK_RESUME_N=256 ctest --output-on-failure -j"$(nproc)" -L fast \
    -E "every accepted frictional state|frictional checkpoint restores|history variants reset|a step grows at most twofold|frictional preparation relaxes its last state|does not use damped dynamics|^cli_friction$|^cli_bench$")
fi

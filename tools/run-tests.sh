#!/usr/bin/env bash
# Installs what is missing, builds lode with warnings as errors, and runs the whole test
# suite through ctest. Then builds the unit tests of the libraries with AddressSanitizer
# and UndefinedBehaviorSanitizer and runs them (skip with LODE_SKIP_SANITIZERS=1).
# Idempotent: a second run only rebuilds what changed.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash tools/setup-deps.sh
# LODE_WITH_CALCULIX=1: also build ccx with external user materials (docs/linking.md "CalculiX"),
# so that the calculix tests run instead of reporting themselves skipped.
if [[ "${LODE_WITH_CALCULIX:-0}" == 1 ]]; then bash tools/build-ccx-with-lode.sh; fi

JOBS="${LODE_JOBS:-$(nproc)}"
BUILD="${LODE_TEST_BUILD_DIR:-build/ci}"
# Every option the suite needs is set here, so that a build folder configured differently
# before (e.g. by tools/run-demo.sh, which leaves the tests out) is brought back to it.
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DLODE_WERROR=ON -DLODE_BUILD_BENCH=ON \
  -DLODE_BUILD_TESTS=ON -DLODE_BUILD_TOOLS=ON -DLODE_BUILD_DEM=ON -DLODE_BUILD_CALIBRATION=ON >/dev/null
cmake --build "$BUILD" -j "$JOBS"
ctest --test-dir "$BUILD" --output-on-failure -j "$JOBS" --timeout 600

if [[ "${LODE_SKIP_SANITIZERS:-0}" != 1 ]]; then
  SAN="${LODE_SAN_BUILD_DIR:-build/asan-ubsan}"
  cmake -S . -B "$SAN" -DCMAKE_BUILD_TYPE=Debug -DLODE_WERROR=ON -DLODE_SANITIZE=address,undefined \
    -DLODE_BUILD_BENCH=OFF -DLODE_BUILD_TOOLS=OFF -DLODE_BUILD_DEM=OFF -DLODE_BUILD_FORTRAN_TESTS=OFF >/dev/null
  cmake --build "$SAN" -j "$JOBS"
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir "$SAN" --output-on-failure -j "$JOBS" --timeout 900 -L "${LODE_SAN_LABELS:-constitutive|calibration|capi}"
fi

#!/usr/bin/env bash
# Builds the fuzz targets (clang-14, see CMakeLists.txt) and runs each for SECONDS seconds
# (default 120) under `nice -n ${LODE_FUZZ_NICE:-10}`, starting from the kept seed corpus bench/fuzz/corpus/<target>
# and writing new inputs to build/fuzz/corpus/<target>. A crash leaves build/fuzz/crash-* (or
# leak-*, timeout-*): copy it into bench/fuzz/corpus/<target>/ as a regression input once fixed.
#   bench/fuzz/run.sh [SECONDS] [TARGET...]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
SECONDS_PER_TARGET="${1:-120}"
shift || true
TARGETS=("$@")
if ((${#TARGETS[@]} == 0)); then TARGETS=(dataset_csv sidecar model_file lammps_data checkpoint sweep_config lammps_log); fi
BUILD="${LODE_FUZZ_BUILD_DIR:-build/fuzz}"
CC=clang-14 CXX=clang++-14 cmake -S bench/fuzz -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$BUILD" -j "${LODE_JOBS:-2}"
for t in "${TARGETS[@]}"; do
  mkdir -p "$BUILD/corpus/$t" "$BUILD/artifacts/$t"
  echo "== $t: ${SECONDS_PER_TARGET} s"
  (cd "$BUILD/artifacts/$t" && LODE_FUZZ_TMP=/dev/shm
    nice -n "${LODE_FUZZ_NICE:-10}" "../../fuzz_$t" -max_total_time="$SECONDS_PER_TARGET" -max_len=65536 \
      -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      "../../corpus/$t" "$ROOT/bench/fuzz/corpus/$t" 2>&1 |
    grep -E "^(#[0-9]+.*(DONE|pulse)|Done|stat::number_of_executed_units|stat::peak_rss|==[0-9]+==|SUMMARY|fuzz finding)" || true)
done

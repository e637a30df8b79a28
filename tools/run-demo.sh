#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: installs missing packages, builds lode
# (Release) and calibrates the five stress-envelope models.
#
#   tools/run-demo.sh              calibrate from the dataset shipped in data/
#   tools/run-demo.sh --fresh-dem  first run a fresh `quick` DEM sweep (long: see docs/sweeps.md)
#
# Outputs go to out/demo/ (model file, report); the report table is printed.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash tools/setup-deps.sh

JOBS="${LODE_JOBS:-$(nproc)}"
BUILD="${LODE_DEMO_BUILD_DIR:-build/release}"
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DLODE_BUILD_TESTS=OFF -DLODE_BUILD_BENCH=OFF >/dev/null
cmake --build "$BUILD" -j "$JOBS" --target lode
LODE="$BUILD/tools/lode"
OUT="out/demo"
mkdir -p "$OUT"

echo "== $("$LODE" --version)"
echo "== The five stress envelopes for an example material (mu_TXC = 0.5, WW with Psi = 0.8):"
for model in dp mc ww mn ld; do
  echo "-- $model"
  "$LODE" envelope --model "$model" --mu-txc 0.5 --psi 0.8 --theta-deg=-30,-15,0,15,30
done

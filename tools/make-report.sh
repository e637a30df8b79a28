#!/usr/bin/env bash
# Regenerates the reproduction report (issue 7 item 3) from a dataset with one command:
#
#   tools/make-report.sh [DATASET.csv] [OUT_DIR] [BUILD_DIR]
#
# Defaults: data/envelopes_smoke.csv, docs/report, build/release. It fits the dataset (`lode fit`),
# writes the model file beside the report (OUT_DIR/model.json) and then runs `lode report`, so
# the report's tables, figures and model come from the same data. The exact commands are
# echoed and recorded in the report (its first line and the model's provenance).
# With several mu_s in the data set MU_S=<value> to choose which one the model file is fitted to
# (the report itself fits and tabulates every mu_s).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
data="${1:-data/envelopes_smoke.csv}"
out="${2:-docs/report}"
build="${3:-build/release}"
lode="${LODE:-$build/tools/lode}"
cd "$root"
if [[ ! -x "$lode" ]]; then
  echo "make-report: $lode not found; build it first (cmake --preset release && cmake --build --preset release) or set LODE=" >&2
  exit 1
fi
if [[ ! -f "$data" ]]; then
  echo "make-report: dataset $data not found (run the sweep first, see docs/sweeps.md)" >&2
  exit 1
fi
mkdir -p "$out"
model="$out/model.json"
# One model file per mu_s would need one fit per mu_s; the report fits every mu_s itself and
# overlays this model where its provenance says which mu_s it belongs to.
set -x
# --allow-warnings: on the shipped smoke data every surface has fit warnings (listed in the
# report's surface table); the best-ranked one is written with them.
"$lode" fit --data "$data" ${MU_S:+--mu-s "$MU_S"} --allow-warnings --out "$model"
"$lode" report --data "$data" --model-file "$model" --out-dir "$out"

#!/usr/bin/env bash
# Are a preset's error bars honest? Reruns points of a dataset with other seeds and compares
# the scatter of mu across seeds with the standard errors the runs state
# (docs/accuracy.md "Error bars against the scatter across seeds").
#
#   bench/seed_scatter.sh [-l LODE] [-o OUTDIR] [-b BASE.csv] [-m MU_S] [-i "0.1 0.2"]
#                         [-f FLOWS_JSON] [-s "2 3 4"] [-p PRESET] [-R OVERRIDES_JSON] [-j JOBS]
#
# Runs `lode sweep` (resumable, `nice -n 10`) over mu_s MU_S, the I values, the flows
# (a JSON list as in a sweep config; default every theta_D of the reference grid and simple
# shear) and the seeds at preset PRESET (default reference; OVERRIDES_JSON changes its knobs as
# a sweep config's "overrides" do, e.g. '{"window-start": 2, "window-end": 6}') into
# OUTDIR/seeds.csv, then
# bench/seed_scatter.py compares every (flow, I) across the seeds, with the rows of BASE.csv
# (default data/reference/envelopes_muMU_S.csv) as one more seed where it has them.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
LODE="${ROOT}/build/release/tools/lode"
OUT="${ROOT}/build/seed_scatter"
BASE=""
MU=0.3
INERTIAL="0.1 0.2"
FLOWS='["txc", -20, -10, "pure-shear", 10, 20, "txe", "simple-shear"]'
SEEDS="2 3 4"
PRESET="reference"
OVERRIDES="{}"
JOBS=2
while getopts "l:o:b:m:i:f:s:p:R:j:" opt; do
  case "$opt" in
    l) LODE="$OPTARG" ;; o) OUT="$OPTARG" ;; b) BASE="$OPTARG" ;; m) MU="$OPTARG" ;;
    i) INERTIAL="$OPTARG" ;; f) FLOWS="$OPTARG" ;; s) SEEDS="$OPTARG" ;; p) PRESET="$OPTARG" ;;
    R) OVERRIDES="$OPTARG" ;; j) JOBS="$OPTARG" ;; *) sed -n 2,15p "$0"; exit 2 ;;
  esac
done
[[ -x "$LODE" ]] || { echo "seed_scatter.sh: no lode at $LODE (use -l)" >&2; exit 2; }
[[ -n "$BASE" ]] || BASE="${ROOT}/data/reference/envelopes_mu${MU}.csv"
mkdir -p "$OUT"
cat > "$OUT/seeds.json" <<JSON
{"name": "seed-scatter-mu${MU}", "mu_s": [${MU}], "inertial_number": [$(echo $INERTIAL | tr ' ' ',')],
 "flows": ${FLOWS}, "fidelity": "${PRESET}", "overrides": ${OVERRIDES},
 "seeds": [$(echo $SEEDS | tr ' ' ',')]}
JSON
nice -n 10 "$LODE" sweep --config "$OUT/seeds.json" --out "$OUT/seeds.csv" --jobs "$JOBS" --resume
args=(--mu-s "$MU" "$OUT/seeds.csv")
# The base dataset is one more seed only when its runs had the same knobs (the preset's).
[[ -f "$BASE" && "$OVERRIDES" == "{}" ]] && args+=(--fidelity "$PRESET" "$BASE")
/usr/bin/python3 "${ROOT}/bench/seed_scatter.py" "${args[@]}" | tee "$OUT/seed_scatter.md"

#!/usr/bin/env bash
# What continuation buys in a sweep (docs/accuracy.md, "Continuation"): the same grid run three
# ways with `lode sweep`, then a per-point table by bench/continuation_table.py:
#   fresh      every point from a random packing (continuation "none");
#   continued  "continuation": "descending-inertial-number", the preset's own floors;
#   relaxed    continued, with phase 2 and the minimum window shortened by the overrides of -r
#              (applied to every point, so the chain heads run fresh at the shorter floors too).
#
#   bench/continuation_compare.sh [-l LODE] [-o OUTDIR] [-p PRESET] [-m MU_S] [-f "txc simple-shear"]
#                                 [-i "0.1 0.03 0.01"] [-r '"equilibration-strain": 0.2, "window-end": 1.2']
#                                 [-j JOBS]
#
# Sweeps run under `nice -n 10` with --resume, so rerunning the script continues them.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
LODE="${ROOT}/build/release/tools/lode"
OUT="${ROOT}/build/continuation_compare"
PRESET="targeted"
MU=0.1
FLOWS="txc simple-shear"
INERTIAL="0.1 0.03 0.01"
RELAX='"equilibration-strain": 0.2, "window-end": 1.2'
JOBS=1
while getopts "l:o:p:m:f:i:r:j:" opt; do
  case "$opt" in
    l) LODE="$OPTARG" ;; o) OUT="$OPTARG" ;; p) PRESET="$OPTARG" ;; m) MU="$OPTARG" ;;
    f) FLOWS="$OPTARG" ;; i) INERTIAL="$OPTARG" ;; r) RELAX="$OPTARG" ;; j) JOBS="$OPTARG" ;;
    *) sed -n 2,14p "$0"; exit 2 ;;
  esac
done
[[ -x "$LODE" ]] || { echo "continuation_compare.sh: no lode at $LODE (use -l)" >&2; exit 2; }
mkdir -p "$OUT"
flows_json=$(printf '"%s",' $FLOWS); flows_json="[${flows_json%,}]"
i_json=$(printf '%s,' $INERTIAL); i_json="[${i_json%,}]"
write_config() {  # NAME CONTINUATION OVERRIDES
  printf '{"name": "%s", "mu_s": [%s], "inertial_number": %s, "flows": %s, "fidelity": "%s", "continuation": "%s", "overrides": {%s}}\n' \
    "$1" "$MU" "$i_json" "$flows_json" "$PRESET" "$2" "$3" > "$OUT/$1.json"
}
write_config fresh none ""
write_config continued descending-inertial-number ""
write_config relaxed descending-inertial-number "$RELAX"
for v in fresh continued relaxed; do
  resume=()
  [[ -f "$OUT/$v.csv" ]] && resume=(--resume)
  echo "== $v: $LODE sweep --config $OUT/$v.json --out $OUT/$v.csv --jobs $JOBS"
  nice -n 10 "$LODE" sweep --config "$OUT/$v.json" --out "$OUT/$v.csv" --jobs "$JOBS" \
    --progress-interval 120 "${resume[@]}"
done
/usr/bin/python3 "$ROOT/bench/continuation_table.py" "$OUT"

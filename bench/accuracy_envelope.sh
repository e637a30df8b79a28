#!/usr/bin/env bash
# Cost of the 30-point envelope of docs/accuracy.md (TXC, -15, pure shear, +15, TXE, simple
# shear x I in {1e-3, 3e-3, 1e-2, 3e-2, 0.1}, one mu_s) from `lode sweep --dry-run`, for the
# fixed presets and for the `targeted` preset at its minimum window (a lower bound) and at
# its strain cap (an upper bound). The throughput is measured once (--calibrate) and reused.
#
#   bench/accuracy_envelope.sh [-l LODE] [-o OUTDIR] [-p "quick standard"] [-r RATE] [-j JOBS]
#
# Prints the total line of each dry run. No DEM point is run.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
LODE="${ROOT}/build/release/tools/lode"
OUT="${ROOT}/build/accuracy_envelope"
PRESETS="quick standard"
RATE=""
JOBS=2
while getopts "l:o:p:r:j:" opt; do
  case "$opt" in
    l) LODE="$OPTARG" ;; o) OUT="$OPTARG" ;; p) PRESETS="$OPTARG" ;; r) RATE="$OPTARG" ;;
    j) JOBS="$OPTARG" ;; *) sed -n 2,10p "$0"; exit 2 ;;
  esac
done
[[ -x "$LODE" ]] || { echo "accuracy_envelope.sh: no lode at $LODE (use -l)" >&2; exit 2; }
mkdir -p "$OUT"
base="${ROOT}/docs/examples/sweeps/envelope_targeted.json"
rate_args=(--calibrate)
[[ -n "$RATE" ]] && rate_args=(--throughput "$RATE")
dry() {  # label fidelity overrides-json
  /usr/bin/python3 - "$base" "$OUT/$1.json" "$2" "$3" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["name"] = "envelope-" + sys.argv[3]
c["fidelity"] = sys.argv[3]
if sys.argv[4]:
    c["overrides"] = json.loads(sys.argv[4])
json.dump(c, open(sys.argv[2], "w"), indent=1)
PY
  echo "== $1"
  nice -n 10 "$LODE" sweep --config "$OUT/$1.json" --out "$OUT/$1.csv" --jobs "$JOBS" --dry-run \
    "${rate_args[@]}" | grep -E "^# (lode sweep|throughput|total)"
}
for p in $PRESETS; do dry "$p" "$p" ""; done
dry targeted-min targeted ""
dry targeted-cap targeted '{"window-end": 20}'

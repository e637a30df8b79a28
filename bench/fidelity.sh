#!/usr/bin/env bash
# The speed/accuracy trade of the fidelity presets, measured (docs/conventions.md §7).
#
# Runs the same small set of points (TXC, pure shear, TXE, simple shear at one mu_s and the
# given I values) with `lode sweep` at each preset and at a higher-fidelity reference, then
# bench/fidelity_table.py writes the table (wall time and the error of mu, Psi = mu_TXE/mu_TXC
# and theta_sigma against the reference) and a plot. Every sweep is resumable: rerunning the
# script continues where it stopped.
#
#   bench/fidelity.sh [-l LODE] [-o OUTDIR] [-p "smoke quick"] [-r PRESET] [-R OVERRIDES_JSON]
#                     [-m MU_S] [-i "0.1"] [-j JOBS] [-n]     (-n: dry run, cost estimates only)
#
# Defaults: presets "smoke quick", reference = quick with 4x the particles and twice the
# averaging window ("quick" + {"particles": 4000, "window-end": 5}), mu_s 0.1, I 0.1, 2 jobs.
# The configs are written as OUTDIR/NAME.config.json (OUTDIR/NAME.json is the sidecar of NAME.csv).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
LODE="${ROOT}/build/release/tools/lode"
OUT="${ROOT}/build/fidelity"
PRESETS="smoke quick"
REF_PRESET="quick"
REF_OVERRIDES='{"particles": 4000, "window-end": 5}'
MU=0.1
INERTIAL="0.1"
JOBS=2
DRY=""
while getopts "l:o:p:r:R:m:i:j:n" opt; do
  case "$opt" in
    l) LODE="$OPTARG" ;; o) OUT="$OPTARG" ;; p) PRESETS="$OPTARG" ;; r) REF_PRESET="$OPTARG" ;;
    R) REF_OVERRIDES="$OPTARG" ;; m) MU="$OPTARG" ;; i) INERTIAL="$OPTARG" ;; j) JOBS="$OPTARG" ;;
    n) DRY="--dry-run" ;; *) sed -n 2,16p "$0"; exit 2 ;;
  esac
done
[[ -x "$LODE" ]] || { echo "fidelity.sh: no lode at $LODE (use -l)" >&2; exit 2; }
mkdir -p "$OUT"
ILIST="$(echo "$INERTIAL" | tr ' ' ',')"

config() {  # name preset overrides
  cat > "$OUT/$1.config.json" <<JSON
{"name": "fidelity-$1", "mu_s": [$MU], "inertial_number": [$ILIST],
 "flows": ["txc", "pure-shear", "txe", "simple-shear"], "fidelity": "$2",
 "overrides": $3, "seeds": [1]}
JSON
}

NAMES=""
for p in $PRESETS; do config "$p" "$p" '{}'; NAMES="$NAMES $p"; done
# The reference's own config is named "baseline", so that the preset `reference` can be compared.
config baseline "$REF_PRESET" "$REF_OVERRIDES"
NAMES="$NAMES baseline"

# Run the cheap presets first, alternating nothing: each sweep uses all the jobs.
for n in $NAMES; do
  echo "== $n" >&2
  if [[ -n "$DRY" ]]; then
    "$LODE" sweep --config "$OUT/$n.config.json" $DRY --jobs "$JOBS" --calibrate | tail -1
  else
    "$LODE" sweep --config "$OUT/$n.config.json" --out "$OUT/$n.csv" --jobs "$JOBS" --resume
  fi
done
[[ -n "$DRY" ]] && exit 0
/usr/bin/python3 "$ROOT/bench/fidelity_table.py" --reference "$OUT/baseline.csv" \
  --out "$OUT/fidelity" $(for p in $PRESETS; do echo "$OUT/$p.csv"; done)

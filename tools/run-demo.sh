#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: installs missing packages, builds lode
# (Release) and calibrates the five stress-envelope models (DP, MC, WW, MN, LD) with the rate
# law against DEM data, one interparticle friction at a time, printing the report tables.
#
#   tools/run-demo.sh              calibrate from the datasets shipped in data/: for each mu_s the
#                                  reference envelope with the most rows, of
#                                  data/reference/envelopes_mu<mu_s>.csv (every mu within 1 %) and
#                                  data/reference/earlier_protocol/ (errors stated 2x too small, its
#                                  README), where one exists, else the smoke dataset
#                                  (data/envelopes_smoke.csv, N = 300, a few strain units)
#   tools/run-demo.sh --fresh-dem  first run a fresh DEM sweep (docs/examples/sweeps/shipped-smoke.json,
#                                  72 points at the smoke preset: about half an hour on 2 cores)
#                                  and calibrate from it alone
#
# Outputs (model files, full reports) go to out/demo/.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
FRESH=0
for arg in "$@"; do
  case "$arg" in
    --fresh-dem) FRESH=1 ;;
    -h|--help) sed -n 2,11p "$0"; exit 0 ;;
    *) echo "run-demo.sh: unknown argument $arg" >&2; exit 2 ;;
  esac
done
bash tools/setup-deps.sh

JOBS="${LODE_JOBS:-$(nproc)}"
BUILD="${LODE_DEMO_BUILD_DIR:-build/release}"
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DLODE_BUILD_TESTS=OFF -DLODE_BUILD_BENCH=OFF >/dev/null
cmake --build "$BUILD" -j "$JOBS" --target lode
LODE="$BUILD/tools/lode"
OUT="out/demo"
mkdir -p "$OUT"
echo "== $("$LODE" --version)"

SMOKE="data/envelopes_smoke.csv"
if [[ $FRESH == 1 ]]; then
  SMOKE="$OUT/fresh_envelopes_smoke.csv"
  echo "== Fresh DEM sweep into $SMOKE (resumable: rerun the same command after an interruption)"
  "$LODE" sweep --config docs/examples/sweeps/shipped-smoke.json --out "$SMOKE" --jobs "$JOBS" --resume
fi
sidecar_field() {  # CSV FIELD: a field of the dataset's sidecar
  /usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])' "${1%.csv}.json" "$2" 2>/dev/null || echo "see sidecar"
}
mu_s_values() {  # CSV: its mu_s values
  awk -F, 'NR==1{for(i=1;i<=NF;i++) if($i=="mu_s") c=i; next} c{print $c}' "$1" | sort -u -g
}
rows_of() {  # CSV MU_S: its rows at that mu_s
  awk -F, -v m="$2" 'NR==1{for(i=1;i<=NF;i++) if($i=="mu_s") c=i; next} $c==m' "$1" | wc -l
}
# For each mu_s: the shipped reference envelope with the most rows (not with --fresh-dem), else
# the smoke data.
declare -A DATA_OF
for mu_s in $(mu_s_values "$SMOKE"); do DATA_OF[$mu_s]="$SMOKE"; done
if [[ $FRESH == 0 ]]; then
  declare -A REF_ROWS
  for ref in data/reference/earlier_protocol/envelopes_mu*.csv data/reference/envelopes_mu*.csv; do
    [[ -f "$ref" && "$ref" != *_seed* ]] || continue
    for mu_s in $(mu_s_values "$ref"); do
      n=$(rows_of "$ref" "$mu_s")
      if (( n >= ${REF_ROWS[$mu_s]:-1} )); then DATA_OF[$mu_s]="$ref"; REF_ROWS[$mu_s]=$n; fi
    done
  done
fi
for mu_s in $(printf '%s\n' "${!DATA_OF[@]}" | sort -g); do
  DATA="${DATA_OF[$mu_s]}"
  rows=$(rows_of "$DATA" "$mu_s")
  echo
  echo "== mu_s = $mu_s: $DATA ($rows rows, fidelity $(sidecar_field "$DATA" fidelity); made by: $(sidecar_field "$DATA" command))"
  if [[ "$DATA" == *earlier_protocol* ]]; then
    echo "== (the earlier reference protocol: its stated errors are about 2x too small, data/reference/earlier_protocol/README.md)"
  fi
  echo "== lode fit (least squares over all Lode angles; model selection at 3 %)"
  "$LODE" fit --data "$DATA" --mu-s "$mu_s" --tolerance 3 --rate-law auto --allow-warnings \
    --out "$OUT/model_mu_s_${mu_s}.json" --report "$OUT/report_mu_s_${mu_s}.md"
done
echo
echo "== Model files and full reports: $OUT/ (lode eval --model-file $OUT/model_mu_s_<mu_s>.json ...)"

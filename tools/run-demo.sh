#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: installs missing packages, builds lode
# (Release) and calibrates the five stress-envelope models (DP, MC, WW, MN, LD) with the rate
# law against DEM data, one interparticle friction at a time, printing the report tables.
#
#   tools/run-demo.sh              calibrate from the dataset shipped in data/
#   tools/run-demo.sh --fresh-dem  first run a fresh DEM sweep (docs/examples/sweeps/shipped-smoke.json,
#                                  72 points at the smoke preset: about half an hour on 2 cores)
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

DATA="data/envelopes_smoke.csv"
if [[ $FRESH == 1 ]]; then
  DATA="$OUT/fresh_envelopes_smoke.csv"
  echo "== Fresh DEM sweep into $DATA (resumable: rerun the same command after an interruption)"
  "$LODE" sweep --config docs/examples/sweeps/shipped-smoke.json --out "$DATA" --jobs "$JOBS" --resume
fi
echo "== Dataset: $DATA (made by: $(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["command"])' "${DATA%.csv}.json" 2>/dev/null || echo 'see sidecar'))"

# One calibration per interparticle friction in the data.
MU_S_LIST=$(awk -F, 'NR==1{for(i=1;i<=NF;i++) if($i=="mu_s") c=i; next} c{print $c}' "$DATA" | sort -u -g)
# Each fit prints its diagnostics (named warnings: at_bound, high_correlation,
# large_relative_stderr, chi2_too_low/high, not_converged, no_covariance, ill_posed), its
# well-posed I range (Barker et al. 2015) and, per flow type, the rate law chosen by AIC
# (power mu_c + A I^alpha or Jop mu_1 + (mu_2 - mu_1)/(1 + I_0/I)). The surfaces' law is chosen
# by AIC too (--rate-law auto). Model selection skips fits with warnings; when every candidate
# has one, --allow-warnings lets the most suitable be written anyway and says so.
for mu_s in $MU_S_LIST; do
  echo
  echo "== mu_s = $mu_s: lode fit (least squares over all Lode angles; model selection at 3 %)"
  "$LODE" fit --data "$DATA" --mu-s "$mu_s" --tolerance 3 --rate-law auto --allow-warnings \
    --out "$OUT/model_mu_s_${mu_s}.json" --report "$OUT/report_mu_s_${mu_s}.md"
done
echo
echo "== Model files and full reports: $OUT/ (lode eval --model-file $OUT/model_mu_s_<mu_s>.json ...)"

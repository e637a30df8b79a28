#!/usr/bin/env bash
# The reference envelopes of data/reference/ (docs/sweeps.md, "Reference dataset"): one
# resumable `lode sweep` per mu_s (and one for the second seed of TXC and TXE at I <= 1e-2),
# run one after the other so that whole envelopes finish first. Every sweep continues its
# committed CSV with --resume, so running this again (on any machine, after
# tools/setup-deps.sh and a build) goes on where the last run stopped. Within one mu_s the
# cheapest points start first (--order cheapest-first), so that a run stopped after a few hours
# leaves whole envelopes at the higher inertial numbers; -o longest-first keeps every job busy
# to the end instead.
#
#   tools/run-reference-sweep.sh [-l LODE] [-j JOBS] [-o ORDER] [-d] [MU_S | CHECK ...]
#                                                      (default: 0.3 0.1 0.03 0)
#
# CHECK names a config data/reference/configs/CHECK.json other than an envelope's, written to
# data/reference/CHECK.csv: ptcheck_pt1e-4, ptcheck_pt1e-6 and ptcheck_full_velocity are the
# P_T and contact-velocity checks beside the mu_s = 0.1 envelope (docs/sweeps.md, "P_T check").
# A lode built from uncommitted code (version ending in -dirty) is refused: the rows record the
# version, and it must name code that others can check out (-d allows it, for trials).
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
LODE="${ROOT}/build/release/tools/lode"
JOBS=2
ORDER=cheapest-first
ALLOW_DIRTY=0
while getopts "l:j:o:d" opt; do
  case "$opt" in
    l) LODE="$OPTARG" ;; j) JOBS="$OPTARG" ;; o) ORDER="$OPTARG" ;; d) ALLOW_DIRTY=1 ;;
    *) sed -n 2,19p "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
MUS=("$@")
((${#MUS[@]})) || MUS=(0.3 0.1 0.03 0)
[[ -x "$LODE" ]] || { echo "run-reference-sweep.sh: no lode at $LODE (build it, or use -l)" >&2; exit 2; }
version="$("$LODE" --version)"
if [[ "$version" == *-dirty* && $ALLOW_DIRTY == 0 ]]; then
  echo "run-reference-sweep.sh: $LODE is $version, built from uncommitted code; commit and rebuild (or -d)" >&2
  exit 2
fi
cd "$ROOT"
run_one() {  # CONFIG OUT
  local config=$1 out=$2 resume=()
  [[ -f "$out" ]] && resume=(--resume)
  "$LODE" sweep --config "$config" --out "$out" --jobs "$JOBS" --order "$ORDER" --progress-interval 300 "${resume[@]}"
}
for mu in "${MUS[@]}"; do
  if [[ -f "data/reference/configs/reference_mu${mu}.json" ]]; then
    for cfg in "reference_mu${mu}" "reference_mu${mu}_seed2"; do
      config="data/reference/configs/${cfg}.json"
      [[ -f "$config" ]] || { echo "run-reference-sweep.sh: no $config" >&2; exit 2; }
      run_one "$config" "data/reference/envelopes_${cfg#reference_}.csv"
    done
  elif [[ -f "data/reference/configs/${mu}.json" ]]; then
    run_one "data/reference/configs/${mu}.json" "data/reference/${mu}.csv"
  else
    echo "run-reference-sweep.sh: no data/reference/configs/reference_mu${mu}.json or ${mu}.json" >&2
    exit 2
  fi
done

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
#   tools/run-reference-sweep.sh [-l LODE] [-j JOBS] [-o ORDER] [MU_S ...]
#                                                      (default: 0.3 0.1 0.03 0)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
LODE="${ROOT}/build/release/tools/lode"
JOBS=2
ORDER=cheapest-first
while getopts "l:j:o:" opt; do
  case "$opt" in
    l) LODE="$OPTARG" ;; j) JOBS="$OPTARG" ;; o) ORDER="$OPTARG" ;; *) sed -n 2,13p "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
MUS=("$@")
((${#MUS[@]})) || MUS=(0.3 0.1 0.03 0)
[[ -x "$LODE" ]] || { echo "run-reference-sweep.sh: no lode at $LODE (build it, or use -l)" >&2; exit 2; }
cd "$ROOT"
for mu in "${MUS[@]}"; do
  for cfg in "reference_mu${mu}" "reference_mu${mu}_seed2"; do
    config="data/reference/configs/${cfg}.json"
    out="data/reference/envelopes_${cfg#reference_}.csv"
    [[ -f "$config" ]] || { echo "run-reference-sweep.sh: no $config" >&2; exit 2; }
    resume=()
    [[ -f "$out" ]] && resume=(--resume)
    "$LODE" sweep --config "$config" --out "$out" --jobs "$JOBS" --order "$ORDER" --progress-interval 300 "${resume[@]}"
  done
done

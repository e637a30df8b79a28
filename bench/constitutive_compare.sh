#!/bin/sh
# Constitutive benchmark, side by side: several bench_constitutive binaries (e.g. two commits)
# on one or more kernel instruction sets, runs alternating, one pinned core; prints the median
# ns per point of every benchmark for every (binary, instruction set).
#
#   sh bench/constitutive_compare.sh [-r REPS] [-i "avx512 avx2 baseline"] [-f FILTER] BIN...
#
# REPS (default 3) rounds; in each round every binary runs once per instruction set, in
# order, so slow drifts of a shared machine hit all of them alike. FILTER is the
# --benchmark_filter regex (default: everything). The instruction set is chosen with
# LODE_KERNEL_ISA (kernel_isa.hpp); a binary built before that variable existed ignores it.
# Output: one line per (benchmark, binary, isa): name, binary number (1 = first), isa, median.
set -eu
reps=3
isas="$(printf '%s' "${LODE_KERNEL_ISA:-auto}")"
filter='.'
while getopts "r:i:f:" opt; do
  case $opt in
    r) reps=$OPTARG ;;
    i) isas=$OPTARG ;;
    f) filter=$OPTARG ;;
    *) echo "usage: $0 [-r REPS] [-i ISAS] [-f FILTER] BIN..." >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[ $# -ge 1 ] || { echo "usage: $0 [-r REPS] [-i ISAS] [-f FILTER] BIN..." >&2; exit 2; }
cpu=$(($(nproc) - 1))
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
r=0
while [ $r -lt "$reps" ]; do
  r=$((r + 1))
  for isa in $isas; do
    i=0
    for bin in "$@"; do
      i=$((i + 1))
      LODE_KERNEL_ISA=$isa taskset -c "$cpu" "$bin" --benchmark_min_time=0.3 \
        --benchmark_filter="$filter" 2>/dev/null |
        awk -v b="$i" -v isa="$isa" '/^BM_/ && match($0, /ns_per_point=[0-9.]+/) {
          print $1, b, isa, substr($0, RSTART + 13, RLENGTH - 13) }' >> "$tmp"
    done
  done
done
sort -k1,1 -k2,2n -k3,3 -k4,4g "$tmp" | awk '
  { k = $1 " " $2 " " $3; n[k]++; v[k, n[k]] = $4; if (!(k in seen)) { seen[k] = 1; order[++m] = k } }
  END { for (j = 1; j <= m; j++) { k = order[j]; printf "%s %s\n", k, v[k, int((n[k] + 1) / 2)] } }'

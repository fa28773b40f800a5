#!/usr/bin/env bash
# Whole-process wall time of `hevsim run` on a scenario (default: the E&EC cycle analysis):
# start, plugin loading, validation, run, atomic output. Prints min / median / mean over N runs.
set -eu
cd "$(dirname "$0")/.."
bin=${HEVSIM:-build/bin/hevsim}
scen=${1:-scenarios/paper/eec_cycle_analysis.yaml}
n=${N:-30}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
"$bin" run "$scen" --out "$work/warm" -q
for i in $(seq "$n"); do
  s=$(date +%s%N); "$bin" run "$scen" --out "$work/r$i" -q; e=$(date +%s%N)
  echo $(( (e - s) / 1000 ))
done | sort -n | awk -v scen="$scen" '{a[NR]=$1; s+=$1} END {printf "hevsim run %s: %d runs, min %.1f ms, median %.1f ms, mean %.1f ms\n", scen, NR, a[1]/1000, a[int((NR+1)/2)]/1000, s/NR/1000}'

#!/usr/bin/env bash
# Whole-process wall time of `hevsim calibrate --fuel` on a calibration set (default: the Camry's
# three tests, scenarios/calibration/camry_fuel.yaml): reading the set, preparing every test,
# the grid and the NLopt fit (each evaluation runs every test), the checks, atomic outputs.
# Prints min / median / max over N runs and the evaluations of one. Target: under 10 s.
set -eu
cd "$(dirname "$0")/.."
bin=${HEVSIM:-build/bin/hevsim}
set_file=${1:-scenarios/calibration/camry_fuel.yaml}
n=${N:-10}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
for i in $(seq "$n"); do
  s=$(date +%s%N); "$bin" calibrate --fuel "$set_file" --out "$work/r$i" -q 2>/dev/null; e=$(date +%s%N)
  echo $(( (e - s) / 1000 ))
done | sort -n | awk -v f="$set_file" '{a[NR]=$1} END {printf "hevsim calibrate --fuel %s: %d runs, min %.3f s, median %.3f s, max %.3f s\n", f, NR, a[1]/1e6, a[int((NR+1)/2)]/1e6, a[NR]/1e6}'
/usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(f\"{j['evaluations']} evaluations of {len(set(s['test'] for s in j['segments']))} tests ({j['algorithm']})\")" "$work/r1/fit.json"

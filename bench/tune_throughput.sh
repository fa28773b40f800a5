#!/usr/bin/env bash
# Candidate runs per second of `hevsim tune` on the one-lap CS scenario (bench/tune/one_lap_cs.tune.yaml:
# 2000 DIRECT-L candidates of the thermostat, one case each), with --jobs 1 and --jobs 2, from
# tune.json's timing.search_* (the optimiser's passes alone: no process start, baseline or output),
# and the ratio of the two (the same script's peer run). Then the wall time of the shipped series
# studies (scenarios/tuning/series_cs_*.tune.yaml, 7 cycles, DP references included).
# Median of REPEATS runs (default 3). Targets (docs/tuning.md): >= 500 candidate runs/s on 2 cores;
# each shipped series study under 5 minutes.
#   bench/tune_throughput.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
hevsim=$build/bin/hevsim
repeats=${REPEATS:-3}
[ -x "$hevsim" ] || { echo "tune_throughput: build first ($hevsim missing)" >&2; exit 2; }
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
rate() {  # jobs -> median candidate runs/s
  local j=$1 i
  for i in $(seq "$repeats"); do
    rm -rf "$work/t"
    "$hevsim" tune bench/tune/one_lap_cs.tune.yaml --out "$work/t" --jobs "$j" -q --no-plot >/dev/null
    python3 -c "import json; t=json.load(open('$work/t/tune.json'))['timing']; print(t['search_case_runs_per_s'], t['search_case_runs'], t['search_seconds'])"
  done | sort -n | awk '{a[NR]=$0} END {print a[int((NR+1)/2)]}'
}
r1=$(rate 1); r2=$(rate 2)
read -r c1 n1 s1 <<<"$r1"; read -r c2 n2 s2 <<<"$r2"
printf "one-lap CS tune, --jobs 1: %.0f candidate runs/s (%d runs in %.2f s)\n" "$c1" "$n1" "$s1"
printf "one-lap CS tune, --jobs 2: %.0f candidate runs/s (%d runs in %.2f s); jobs 2 / jobs 1 = %.2f\n" "$c2" "$n2" "$s2" \
  "$(python3 -c "print($c2/$c1)")"
for f in scenarios/tuning/series_cs_*.tune.yaml; do
  rm -rf "$work/s"
  s=$(date +%s.%N)
  "$hevsim" tune "$f" --out "$work/s" --jobs 2 -q --no-plot >/dev/null
  e=$(date +%s.%N)
  python3 -c "
import json
t = json.load(open('$work/s/tune.json'))['timing']
print(f\"$(basename "$f"): {$e - $s:.1f} s wall, {t['case_runs']} case runs, {t['evaluations']} evaluations\")"
done

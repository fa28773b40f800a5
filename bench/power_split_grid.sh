#!/usr/bin/env bash
# Grid convergence of the power-split DP (scenarios/examples/power_split_prius_<cycle>_dp.yaml):
# the plan's fuel (g, strategy.predicted_fuel_kwh x 3600 / 42.6 MJ/kg) and the DP's solve time
# for SOC points x engine-point grids (speeds x torques over 1200-3950 rpm and up to 100 N m).
#   bash bench/power_split_grid.sh [udds|hwfet|jn1015]     (default udds; run it under the build lock)
set -eu
cd "$(dirname "$0")/.."
bin=${HEVSIM:-build/bin/hevsim}
cycle=${1:-udds}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
# speeds x torques: speed_points speed_step_rpm torque_points torque_first_nm torque_step_nm
grids=("6 500 10 10 10" "12 250 20 5 5" "23 125 40 2.5 2.5")
printf '| SOC points (resolution) |'
for g in "${grids[@]}"; do set -- $g; printf ' %s x %s + off |' "$1" "$3"; done
printf '\n|---|'; for g in "${grids[@]}"; do printf -- '---|'; done; printf '\n'
for points in ${POINTS:-201 401 801 1601 3201}; do
  res=$(awk -v n="$points" 'BEGIN { printf "%.10g", 30 / (n - 1) }')
  printf '| %s (%s %%) |' "$points" "$res"
  for g in "${grids[@]}"; do
    set -- $g
    "$bin" run "scenarios/examples/power_split_prius_${cycle}_dp.yaml" --out "$work/o" --force -v \
      --set strategy.soc_resolution_pct="$res" --set powertrain.speed_points="$1" \
      --set powertrain.speed_step_rpm="$2" --set powertrain.torque_points="$3" \
      --set powertrain.torque_first_nm="$4" --set powertrain.torque_step_nm="$5" 2>"$work/log" ||
      { printf ' no schedule |'; continue; }  # the terminal window erodes on coarse grids (docs/dp.md)
    t=$(sed -n 's/.*solved in \([0-9.e-]*\) s.*/\1/p' "$work/log")
    g_fuel=$(python3 -c "import json; s = json.load(open('$work/o/summary.json')); print('%.2f' % (s['strategy']['predicted_fuel_kwh'] * 3600 / 42.6))")
    printf ' %s g (%.2f s) |' "$g_fuel" "$t"
  done
  printf '\n'
done

#!/usr/bin/env bash
# The engine and conventional-car models against their documented equations, each expectation
# computed here by hand (tests/integration/engine_models_hand.py, from the equations in
# plugins/shaft/engine_curves.cpp, engine_thermal.hpp and plugins/powertrain/conventional.cpp):
# FASTSim's power-fraction fuel; a cold start's extra fuel (FASTSim's thermal model); key-off
# start-stop (engine off at standstill, the 12 V battery's energy accounted); converter slip; the
# shift schedule (which speed it compares); BSFC, motor and machine map clamps in the summary; a
# parallel car's warm-up; the DP and ECMS over gears against an enumeration of every gear.
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
make_work
py=/usr/bin/python3
hand="$(dirname "${BASH_SOURCE[0]}")/engine_models_hand.py"
"$py" "$hand" write "$work" || { echo "FAIL writing the test car"; exit 1; }
run() {  # run NAME SCENARIO [--set ...]
  local name=$1 scen=$2; shift 2
  "$HEVSIM" run "$scen" --out "$work/$name" -q "$@" 2>"$work/$name.err" || { echo "run $name failed: $(cat "$work/$name.err")"; return 1; }
}
check() {  # check WHAT RUN [RUN2]: the hand model's verdict on the run(s)
  "$py" "$hand" "$@" "$work" >"$work/check.out" 2>&1 || { cat "$work/check.out"; return 1; }
}

run warm "$work/car.yaml"
ok "power-fraction fuel per interval = P / (k eta(P / P_rated)), idle floor, fuel cut" 'check fuel warm'
run cold "$work/car.yaml" --set powertrain.engine.thermal.initial_temp_c=22
ok "cold start: extra fuel = the thermal model's equations on the short trace" 'check cold cold warm'
run stop "$work/car.yaml" --set powertrain.start_stop=true
ok "key-off start-stop: engine off at standstill, 12 V energy = accessories x off time, recharged" 'check stop stop'
run slip "$work/car.yaml" --set powertrain.converter_lockup_speed_mps=20 --set powertrain.converter_slip=0.1
ok "converter: engine at w / (1 - s), slip loss T_g (w_e - w), idling while braking unlocked" 'check slip slip'
run shift "$work/shift.yaml"
ok "shift schedule: up on the next gear's speed, down on the present gear's" 'check shift shift'
run clamps "$work/clamps.yaml"
ok "BSFC map clamps reported in summary.json (one per look-up outside the axes)" 'check clamps clamps'
# Every map's clamps reach summary.json: the series run's motor map with its speed axis scaled to
# 1.2 x 4400 rpm (every interval turning faster with power flowing looks the map up at least once;
# unscaled, the lap never leaves the map: 0), the parallel machine's and engine's.
run series "$SRC/scenarios/paper/eec_1lap_cs_rule_based.yaml"
run series_short "$SRC/scenarios/paper/eec_1lap_cs_rule_based.yaml" --set powertrain.motor.efficiency_map.x_scale=1.2
run parallel "$SRC/scenarios/examples/parallel_hev_jn1015.yaml"
ok "motor, machine and engine map clamps in summary.json" '"$py" -c "
import csv, json, sys
d = \"$work\"
s0 = json.load(open(d + \"/series/summary.json\"))[\"powertrain\"][\"motor\"][\"efficiency_map_clamps\"]
s1 = json.load(open(d + \"/series_short/summary.json\"))[\"powertrain\"][\"motor\"][\"efficiency_map_clamps\"]
beyond = sum(1 for r in csv.DictReader(open(d + \"/series_short/timeseries.csv\"))
             if float(r[\"motor_speed_rpm\"]) > 4400 * 1.2 and float(r[\"motor_elec_kw\"]) != 0)
p = json.load(open(d + \"/parallel/summary.json\"))[\"powertrain\"]
sys.exit(0 if s0 == 0 and beyond > 0 and s1 >= beyond and \"efficiency_map_clamps\" in p[\"machine\"] and \"fuel_model\" in p[\"engine\"] else 1)"'
# The parallel car's engine warms up too: more fuel from cold, the balance still closed.
run parallel_cold "$SRC/scenarios/examples/parallel_hev_jn1015.yaml" --set powertrain.engine.thermal.initial_temp_c=22
ok "parallel: a cold start burns more, the balance closes" '"$py" -c "
import json, sys
w = json.load(open(\"$work/parallel/summary.json\"))[\"energy\"]
c = json.load(open(\"$work/parallel_cold/summary.json\"))[\"energy\"]
sys.exit(0 if c[\"fuel_kwh\"] > w[\"fuel_kwh\"] and abs(c[\"balance_residual_kwh\"]) < 1e-9 else 1)"'
# The DP over gears against every fixed gear: each interval's fuel is the least of the gears that
# follow the trace (the car has no memory, so the optimum is per interval).
for g in 1 2 3 4 5 6; do run "gear$g" "$work/gear$g.yaml" || break; done
run dp "$work/dp.yaml"
ok "DP on the conventional car (gear as control) = the best admissible gear in every interval" 'check dp dp'
run ecms "$work/ecms.yaml"
ok "ECMS on the conventional car (no battery: fuel alone) = the best admissible gear too" 'check dp ecms'
finish

#!/usr/bin/env bash
# hevsim calibrate: recovers the known parameters of the SYNTHETIC log within its standard errors
# (the truth computed here from the EPA numbers and the unit definitions), writes its outputs
# atomically, exits 1 with a message on an infeasible fit and leaves nothing behind, fits the
# motor map's efficiency scale from a motor electrical log, and A/B/C input errors are config errors.
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
make_work
ex=$SRC/scenarios/examples
py=/usr/bin/python3

"$HEVSIM" calibrate "$ex/calibrate_road_load.yaml" "$ex/calibrate_road_load_log.yaml" --out "$work/fit" -q; rc=$?
ok "calibrate exit 0" '[ $rc -eq 0 ]'
ok "four outputs" '[ -s "$work/fit/fit.yaml" ] && [ -s "$work/fit/calibrated.yaml" ] && [ -s "$work/fit/fit.json" ] && [ -s "$work/fit/table2.txt" ]'
ok "no temporary folders left" '[ -z "$(ls -A "$work" | grep "^\.")" ]'
# The log was made with A = 45 lbf, B = 0.075 lbf/mph, C = 0.01735 lbf/mph^2 (1 lbf = 4.4482216152605 N, 1 mph = 0.44704 m/s).
check_truth() {
  $py - "$1" <<'PY'
import json, sys
lbf, mph = 4.4482216152605, 0.44704
truth = {"a_n": 45.0 * lbf, "b_n_per_mps": 0.075 * lbf / mph, "c_n_per_mps2": 0.01735 * lbf / mph ** 2}
fit = json.load(open(sys.argv[1]))
bad = 0
for p in fit["parameters"]:
    t = truth[p["name"]]
    se = p["standard_error"]
    good = se is not None and se > 0 and abs(p["value"] - t) <= 3 * se and p["value"] >= 0
    print("%s fit %.6g +- %.3g, true %.6g: %s" % (p["name"], p["value"], se or 0, t, "ok" if good else "OUTSIDE"))
    bad += not good
sys.exit(1 if bad or len(fit["parameters"]) != 3 else 0)
PY
}
ok "A, B, C within 3 standard errors of the truth" 'check_truth "$work/fit/fit.json" >"$work/truth.txt"' || cat "$work/truth.txt"
ok "fragment states SEs and residual RMS" 'grep -q "^# residual RMS: .* kW before, .* kW after" "$work/fit/fit.yaml" && grep -q "^#   a_n = .* +- " "$work/fit/fit.yaml"'
ok "fragment is a valid scenario fragment" '"$HEVSIM" validate --fragment "$work/fit/fit.yaml" >/dev/null'
ok "table 2 before/after/log rows" 'grep -q "^Positive propulsion energy .* Wh/km" "$work/fit/table2.txt" && grep -q "after-log" "$work/fit/table2.txt"'
"$HEVSIM" run "$work/fit/calibrated.yaml" --out "$work/run" -q; rc=$?
ok "calibrated scenario runs" '[ $rc -eq 0 ]'
# Equivalents in summary.json, by hand from the fitted C and A: CdA = 2 C / rho, Crr = A / (m g).
ok "summary reports equivalent CdA and Crr" '$py - "$work/run/summary.json" "$work/fit/fit.json" <<'"'"'PY'"'"'
import json, sys
s = json.load(open(sys.argv[1]))["vehicle"]
f = {p["name"]: p["value"] for p in json.load(open(sys.argv[2]))["parameters"]}
cda, crr = 2 * f["c_n_per_mps2"] / 1.2, f["a_n"] / (1927.78 * 9.81)
sys.exit(0 if abs(s["equivalent_cd_a_m2"] - cda) <= 1e-9 * cda and abs(s["equivalent_crr"] - crr) <= 1e-9 * crr else 1)
PY'
"$HEVSIM" calibrate "$ex/calibrate_road_load.yaml" "$ex/calibrate_road_load_log.yaml" --out "$work/fit" -q 2>"$work/err"; rc=$?
ok "refuses a non-empty --out" '[ $rc -eq 2 ] && grep -q "not empty" "$work/err"'

# Infeasible: the same log with the power's sign reversed asks for a negative road load.
$py - "$SRC/data/measured/SYNTHETIC_road_load_log_bmw330e.csv" "$work/neg.csv" <<'PY'
import sys
with open(sys.argv[1]) as f, open(sys.argv[2], "w") as o:
    for line in f:
        if line[0].isdigit():
            t, v, p = line.strip().split(",")
            line = "%s,%s,%.6f\n" % (t, v, -float(p))
        o.write(line)
PY
sed "s#file: ../../data/measured/SYNTHETIC_road_load_log_bmw330e.csv#file: $work/neg.csv#; s#extends: calibrate_road_load.yaml#extends: $ex/calibrate_road_load.yaml#" \
  "$ex/calibrate_road_load_log.yaml" >"$work/neg_log.yaml"
"$HEVSIM" calibrate "$ex/calibrate_road_load.yaml" "$work/neg_log.yaml" --out "$work/neg_out" -q 2>"$work/err"; rc=$?
ok "infeasible fit: exit 1 with a message" '[ $rc -eq 1 ] && grep -q "no physical road load fits this log" "$work/err"'
ok "infeasible fit writes nothing" '[ ! -e "$work/neg_out" ] && [ -z "$(ls -A "$work" | grep "^\.neg_out")" ]'
# Not identifiable: a coast-down fit of the mass factor.
"$HEVSIM" calibrate "$ex/calibrate_road_load.yaml" --coastdown --fit physical --out "$work/cd" -q 2>"$work/err"; rc=$?
ok "mass factor from a coast-down: exit 1, says not identifiable" '[ $rc -eq 1 ] && grep -q "rotating_inertia_factor (the mass factor) is not identifiable" "$work/err"'
"$HEVSIM" calibrate "$ex/calibrate_road_load.yaml" "$ex/calibrate_road_load_log.yaml" --fit a_n,cd_a_m2 --out "$work/mix" -q 2>"$work/err"; rc=$?
ok "mixed forms: usage error" '[ $rc -eq 2 ] && grep -q "mixes the A/B/C form" "$work/err"'

# A/B/C input errors are configuration errors naming the keys.
cat >"$work/both.yaml" <<EOS
hevsim: 1
cycle: {type: cycle.standard, name: udds}
vehicle: {type: vehicle.road_load, mass_kg: 1500, cd_a_m2: 0.7, crr: 0.01, coefficients: {a_n: 150, b_n_per_mps: 1, c_n_per_mps2: 0.4}}
EOS
"$HEVSIM" validate "$work/both.yaml" 2>"$work/err"; rc=$?
ok "coefficients with cd_a_m2/crr: exit 2 naming both" '[ $rc -eq 2 ] && grep -q "both.yaml:3:.*error: vehicle.coefficients: give either coefficients (A, B, C) or cd_a_m2 and crr, not both (got coefficients and cd_a_m2, crr)" "$work/err"'

# Motor efficiency scale: a motor electrical log made by hevsim itself with the map scaled by 0.97.
cat >"$work/motor_model.yaml" <<EOS
hevsim: 1
extends: [$ex/calibrate_road_load.yaml, $SRC/scenarios/components/motor_uqm100_scaled.yaml, $SRC/scenarios/components/battery_lfp_18p9kwh.yaml]
powertrain: {type: powertrain.bev}
EOS
"$HEVSIM" run "$work/motor_model.yaml" --set powertrain.motor.efficiency_map.value_scale=0.97 --out "$work/motor_run" -q; rc=$?
ok "EV run for the motor log" '[ $rc -eq 0 ]'
cat >"$work/motor_log.yaml" <<EOS
hevsim: 1
extends: $ex/calibrate_road_load.yaml
vehicle: {type: vehicle.measured, file: $work/motor_run/timeseries.csv, load_point: motor_electrical, power_column: motor_elec_kw}
EOS
"$HEVSIM" calibrate "$work/motor_model.yaml" "$work/motor_log.yaml" --out "$work/motor_fit" -q 2>"$work/err"; rc=$?
ok "motor fit exit 0" '[ $rc -eq 0 ]' || cat "$work/err"
ok "motor_efficiency_scale = 0.97" '$py -c "import json,sys; p=json.load(open(\"$work/motor_fit/fit.json\"))[\"parameters\"][0]; sys.exit(0 if p[\"name\"]==\"motor_efficiency_scale\" and abs(p[\"value\"]-0.97) <= 1e-6 else 1)"'
ok "motor fragment sets value_scale" 'grep -q "value_scale: 0.97" "$work/motor_fit/fit.yaml"'

finish

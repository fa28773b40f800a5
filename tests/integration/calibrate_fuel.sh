#!/usr/bin/env bash
# hevsim calibrate --fuel: recovers the known peak efficiency and idle fuel of a SYNTHETIC fuel log
# generated here from the documented model (engine_models_hand.py: power-fraction fuel, idle floor,
# fuel cut); warns on the mistakes that would otherwise be silent (a log in the wrong unit - also the
# road-load fit given a fuel-flow column as wheel power -, a key at its bound, a fit that barely
# helped, a key the logs do not move); keeps validation segments out of the fit; reports bad set
# files at file:line:col; and meets the Camry study's targets on the real tests.
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
make_work
py=/usr/bin/python3
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

# The synthetic log: the test car (one gear, FASTSim power-fraction fuel, no accessories: idling
# burns exactly the idle floor) on the UDDS, fuel in g/s with the true peak 0.35 and idle 2.0 kW.
"$py" - "$here" "$work" "$SRC" <<'PY'
import csv, sys
sys.path.insert(0, sys.argv[1])
import engine_models_hand as h
d, src = sys.argv[2], sys.argv[3]
h.write(d)
v = [float(r["speed_mps"]) for r in csv.DictReader(open(f"{src}/data/cycles/udds.csv"))]
with open(f"{d}/SYNTHETIC_fuel_log.csv", "w") as f:
    f.write("# SYNTHETIC: the documented model with peak_efficiency 0.35, idle_fuel_kw 2.0\ntime_s,speed_mps,fuel_g_per_s\n")
    for k in range(len(v)):
        kw = h.interval(v[k], v[k + 1], other=0.0)[0] if k + 1 < len(v) else 0.0
        f.write(f"{k},{v[k]!r},{kw / h.LHV!r}\n")
PY
cat >"$work/model.yaml" <<EOF
hevsim: 1
extends: car.yaml
simulation: {accessory_load_kw: 0}
powertrain: {engine: {power_fraction: {peak_efficiency: 0.30}, idle_fuel_kw: 1.0}}
EOF
set_file() {  # set_file NAME PEAK_MAX UNIT [EXTRA_FIT_LINE] [SEGMENTS]
  cat >"$work/$1.yaml" <<EOF
hevsim_calibration: 1
model: model.yaml
fit:
  - {key: powertrain.engine.power_fraction.peak_efficiency, min: 0.25, max: $2}
  - {key: powertrain.engine.idle_fuel_kw, min: 0, max: 5}
$4
tests:
  - name: synthetic
    log: SYNTHETIC_fuel_log.csv
    fuel_column: fuel_g_per_s
    fuel_unit: $3
$5
EOF
}
value() { "$py" -c "import json,sys; j=json.load(open('$1')); print([p['value'] for p in j['parameters'] if p['key'].endswith('$2')][0])"; }
warned() { grep -q "$2" "$1/err" && "$py" -c "import json,sys; sys.exit(0 if any('$2' in w for w in json.load(open('$1/fit.json'))['warnings']) else 1)"; }

set_file good 0.45 g_per_s "" ""
"$HEVSIM" calibrate --fuel "$work/good.yaml" --out "$work/good" -q 2>"$work/good.err"; rc=$?
ok "synthetic fit: exit 0" '[ $rc -eq 0 ]' || cat "$work/good.err"
ok "outputs" '[ -s "$work/good/fit.yaml" ] && [ -s "$work/good/calibrated.yaml" ] && [ -s "$work/good/fit.json" ] && [ -s "$work/good/fuel.txt" ] && [ -s "$work/good/trace_synthetic.csv" ]'
ok "peak efficiency 0.35 recovered (1e-4)" '"$py" -c "import sys; sys.exit(0 if abs($(value "$work/good/fit.json" peak_efficiency) - 0.35) < 3.5e-5 else 1)"'
ok "idle fuel 2.0 kW recovered (1e-3)" '"$py" -c "import sys; sys.exit(0 if abs($(value "$work/good/fit.json" idle_fuel_kw) - 2.0) < 2e-3 else 1)"'
ok "no warning on a sound fit" '[ ! -s "$work/good.err" ] && "$py" -c "import json,sys; sys.exit(0 if not json.load(open(\"$work/good/fit.json\"))[\"warnings\"] else 1)"'
ok "fragment validates, calibrated scenario runs" '"$HEVSIM" validate --fragment "$work/good/fit.yaml" >/dev/null && "$HEVSIM" run "$work/good/calibrated.yaml" --out "$work/good_run" -q'
mv "$work/good.err" "$work/good/err" 2>/dev/null

# The log's unit wrong (g/s declared kW): a level of 1/42.5 of the model's is a warning, not an answer.
set_file unit 0.45 kw "" ""
"$HEVSIM" calibrate --fuel "$work/unit.yaml" --out "$work/unit" -q 2>"$work/unit.err"; mv "$work/unit.err" "$work/unit/err"
ok "wrong fuel unit: warned (stderr and fit.json)" 'warned "$work/unit" "implausible"'
# The bound below the truth: the key ends at its bound, with a warning.
set_file bound 0.33 g_per_s "" ""
"$HEVSIM" calibrate --fuel "$work/bound.yaml" --out "$work/bound" -q 2>"$work/bound.err"; mv "$work/bound.err" "$work/bound/err"
ok "a key at its bound: warned" 'warned "$work/bound" "ended at its bound 0.33"'
# A key that does not move the fuel (no start-stop: the 12 V recharge power) fitted alone.
set_file flat 0.45 g_per_s "  - {key: powertrain.lv_recharge_kw, min: 0.1, max: 2}" ""
"$HEVSIM" calibrate --fuel "$work/flat.yaml" --out "$work/flat" -q --fit powertrain.lv_recharge_kw 2>"$work/flat.err"; mv "$work/flat.err" "$work/flat/err"
ok "a fit that barely lowers the residual: warned" 'warned "$work/flat" "lowered the residual RMS by only"'
ok "a key the logs do not move: warned" 'warned "$work/flat" "does not change the fuel"'

# Validation segments stay out of the fit: held out, the second half changes nothing.
set_file halves 0.45 g_per_s "" "    segments:
      - {name: first, to_s: 700}
      - {name: second, from_s: 700}"
set_file first 0.45 g_per_s "" "    segments:
      - {name: first, to_s: 700}"
"$py" - "$work" <<'PY'
import sys  # a distorted second half: 30 % more fuel after 700 s
d = sys.argv[1]
rows = open(f"{d}/SYNTHETIC_fuel_log.csv").read().splitlines()
out = rows[:2] + [r if float(r.split(",")[0]) < 700 else ",".join(r.split(",")[:2] + [repr(1.3 * float(r.split(",")[2]))]) for r in rows[2:]]
open(f"{d}/SYNTHETIC_fuel_log_distorted.csv", "w").write("\n".join(out) + "\n")
PY
sed -i 's|log: SYNTHETIC_fuel_log.csv|log: SYNTHETIC_fuel_log_distorted.csv|' "$work/halves.yaml" "$work/first.yaml"
"$HEVSIM" calibrate --fuel "$work/halves.yaml" --out "$work/held" -q --hold-out second 2>/dev/null
"$HEVSIM" calibrate --fuel "$work/first.yaml" --out "$work/only_first" -q 2>/dev/null
ok "held-out segment: the same fit as without it" '[ "$(value "$work/held/fit.json" peak_efficiency)" = "$(value "$work/only_first/fit.json" peak_efficiency)" ] && [ "$(value "$work/held/fit.json" idle_fuel_kw)" = "$(value "$work/only_first/fit.json" idle_fuel_kw)" ]'
ok "held-out segment reported as validation, +30 % off" '"$py" -c "
import json, sys
s = {x[\"segment\"]: x for x in json.load(open(\"$work/held/fit.json\"))[\"segments\"]}
sys.exit(0 if s[\"second\"][\"set\"] == \"validation\" and s[\"first\"][\"set\"] == \"calibration\" and abs(s[\"second\"][\"error_after\"] + 0.3 / 1.3) < 1e-3 else 1)"'
ok "fuel.txt lists the validation set apart" 'grep -q "^validation  *second" "$work/held/fuel.txt"'

# A bad set file: located errors, exit 2, nothing written.
cat >"$work/bad.yaml" <<EOF
hevsim_calibration: 1
model: model.yaml
fit:
  - {key: powertrain.engine.idle_fuel_kw, min: 3, max: 1}
tests:
  - name: synthetic
    log: SYNTHETIC_fuel_log.csv
    fuel_colum: fuel_g_per_s
    fuel_unit: cm3_per_s
EOF
"$HEVSIM" calibrate --fuel "$work/bad.yaml" --out "$work/bad_out" -q 2>"$work/err"; rc=$?
ok "bad set file: exit 2, nothing written" '[ $rc -eq 2 ] && [ ! -e "$work/bad_out" ]'
ok "unknown key at file:line:col with did-you-mean" 'grep -q "bad.yaml:8:5: error: tests\[0\].fuel_colum: unknown key .fuel_colum. (did you mean .fuel_column.?)" "$work/err"'
ok "min above max, at its line" 'grep -q "bad.yaml:4:.*error: fit\[0\].max: must be above min = 3 (got 1)" "$work/err"'

# The road-load fit given the Camry's fuel-flow column (cm^3/s) as a wheel-power log (kW) by mistake.
cat >"$work/mistake_log.yaml" <<EOF
hevsim: 1
extends: $SRC/scenarios/validation/camry_2018_xle.yaml
vehicle: {type: vehicle.measured, file: $SRC/data/measured/anl_d3_2018_camry_xle_61811012.csv, time_column: "Time[s]",
          load_point: wheel, power_column: "Eng_FuelFlow_Direct_DI[ccps]", mass_kg: 1700.97}
EOF
"$HEVSIM" calibrate "$SRC/scenarios/validation/camry_2018_xle.yaml" "$work/mistake_log.yaml" --out "$work/mistake" -q 2>"$work/mistake.err"; rc=$?
mv "$work/mistake.err" "$work/mistake/err" 2>/dev/null
ok "fuel flow as wheel power: the log's level warned" '[ $rc -eq 0 ] && warned "$work/mistake" "implausible for one vehicle"'
ok "fuel flow as wheel power: B and C at their bound warned" 'warned "$work/mistake" "b_n_per_mps ended at its bound" && warned "$work/mistake" "c_n_per_mps2 ended at its bound"'

# The study (docs/validation.md): the Camry within +-5 % on every calibration segment, peak <= 41 %.
"$HEVSIM" calibrate --fuel "$SRC/scenarios/calibration/camry_fuel.yaml" --out "$work/camry" -q 2>"$work/camry.err"; rc=$?
ok "Camry calibration: exit 0" '[ $rc -eq 0 ]' || cat "$work/camry.err"
ok "Camry: every calibration segment within 5 %, peak efficiency <= 0.41, level plausible" '"$py" -c "
import json, sys
j = json.load(open(\"$work/camry/fit.json\"))
segs = [s for s in j[\"segments\"] if s[\"set\"] == \"calibration\"]
peak = [p[\"value\"] for p in j[\"parameters\"] if p[\"key\"].endswith(\"peak_efficiency\")][0]
sys.exit(0 if len(segs) == 5 and all(abs(s[\"error_after\"]) <= 0.05 for s in segs) and peak <= 0.41 and not any(\"implausible\" in w for w in j[\"warnings\"]) else 1)"'
# A fitted model that misses the trace (no kick-down on the US06) is said to, not fitted silently.
"$HEVSIM" calibrate --fuel "$SRC/scenarios/calibration/camry_fuel.yaml" --out "$work/nokick" -q --set powertrain.kickdown=false 2>"$work/nokick.err"
mv "$work/nokick.err" "$work/nokick/err"
ok "the fitted model's own run warnings: warned" 'warned "$work/nokick" "missed"'
finish

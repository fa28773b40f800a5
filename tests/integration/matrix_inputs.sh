#!/usr/bin/env bash
# hevsim matrix and careless inputs (issue 13): --resume reruns a case whose inputs changed (an
# edited extended file, an edited data file) or whose files are damaged, and continues only a
# hevsim output; metric paths are checked on a first case before the others run (a typo: exit 2,
# nothing written; a metric the case lacks: a warning, the case folders kept); implausible results
# are flagged in results.json and results.csv; generated ids stay valid folder names.
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
make_work
metric() {  # results.json case-id metric
  /usr/bin/python3 -c "
import json, sys
for r in json.load(open(sys.argv[1]))['cases']:
    if r['id'] == sys.argv[2]: print(r['metrics'][sys.argv[3]])" "$@"
}

printf 'vehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}\nhevsim: 1\n' >"$work/comp.yaml"
printf 'hevsim: 1\nextends: comp.yaml\ncycle: {type: cycle.standard, name: udds}\n' >"$work/base.yaml"
printf 'time_s,speed_mps\n0,0\n10,10\n20,12\n30,0\n' >"$work/trace.csv"
cat >"$work/m.yaml" <<EOS
hevsim_matrix: 1
base: base.yaml
axes:
  cycle.name: [udds, hwfet]
cases:
  - {id: csvcase, cycle: {type: cycle.csv, file: trace.csv}}
metrics: [cycle.positive_propulsion_energy_kwh]
EOS
resumed() { grep -o "([0-9]* resumed)" "$work/err" | tr -dc 0-9; }
"$HEVSIM" matrix run "$work/m.yaml" --out "$work/o" -q 2>"$work/err"; rc=$?
ok "first run: exit 0" '[ $rc -eq 0 ]'
ok "the output folder and every case folder hold the marker" '[ -f "$work/o/.hevsim-output" ] && [ -f "$work/o/cases/csvcase/.hevsim-output" ]'
ok "case.json records the input hash and each file's hash" 'grep -q "\"input_hash\"" "$work/o/cases/csvcase/case.json" && grep -q "\"fnv1a64\"" "$work/o/cases/csvcase/case.json"'
"$HEVSIM" matrix run "$work/m.yaml" --out "$work/o" --resume -q 2>"$work/err"
ok "resume with nothing changed keeps all 3" '[ "$(resumed)" = 3 ]'
before=$(metric "$work/o/results.json" name-udds cycle.positive_propulsion_energy_kwh)
sed -i 's/crr: 0.009/crr: 0.011/' "$work/comp.yaml"
"$HEVSIM" matrix run "$work/m.yaml" --out "$work/o" --resume -q 2>"$work/err"
ok "an edited extended file: every case runs again" '[ "$(resumed)" = 0 ]'
after=$(metric "$work/o/results.json" name-udds cycle.positive_propulsion_energy_kwh)
ok "... with the new inputs ($before -> $after)" '[ "$before" != "$after" ]'
printf 'time_s,speed_mps\n0,0\n10,10\n20,14\n30,0\n' >"$work/trace.csv"
"$HEVSIM" matrix run "$work/m.yaml" --out "$work/o" --resume -q 2>"$work/err"
ok "an edited data file: its case runs again" '[ "$(resumed)" = 2 ]'
sed -i '$d' "$work/o/cases/name-hwfet/timeseries.csv"
"$HEVSIM" matrix run "$work/m.yaml" --out "$work/o" --resume -q 2>"$work/err"
ok "a truncated time series: its case runs again" '[ "$(resumed)" = 2 ] && [ "$(wc -l <"$work/o/cases/name-hwfet/timeseries.csv")" -gt 700 ]'
rm "$work/o/cases/name-udds/scenario.resolved.yaml"
"$HEVSIM" matrix run "$work/m.yaml" --out "$work/o" --resume -q 2>"$work/err"
ok "a missing resolved scenario: its case runs again" '[ "$(resumed)" = 2 ] && [ -s "$work/o/cases/name-udds/scenario.resolved.yaml" ]'
echo '{"id": "name-udds"' >"$work/o/cases/name-udds/case.json"
"$HEVSIM" matrix run "$work/m.yaml" --out "$work/o" --resume -q 2>"$work/err"; rc=$?
ok "a damaged case.json: its case runs again" '[ $rc -eq 0 ] && [ "$(resumed)" = 2 ]'
mkdir -p "$work/notmine" && echo keep >"$work/notmine/notes.txt"
"$HEVSIM" matrix run "$work/m.yaml" --out "$work/notmine" --resume -q 2>"$work/err"; rc=$?
ok "--resume into a folder hevsim did not write: exit 2, untouched" \
  '[ $rc -eq 2 ] && grep -q "not a hevsim output" "$work/err" && [ "$(ls -A "$work/notmine")" = notes.txt ]'

# ---- metric paths, checked before the other cases run -------------------------------------------
sed 's/metrics: \[cycle.positive_propulsion_energy_kwh\]/metrics: [cycle.distance_km, cycle.positiv_propulsion_energy_kwh]/' "$work/m.yaml" >"$work/typo.yaml"
"$HEVSIM" matrix run "$work/typo.yaml" --out "$work/typo" 2>"$work/err"; rc=$?
ok "a metric with a typo: exit 2 at its matrix line, with the right name" \
  '[ $rc -eq 2 ] && grep -q "typo.yaml:7:30: error: metrics: .cycle.positiv_propulsion_energy_kwh. is not a number in the summary of case csvcase (did you mean .cycle.positive_propulsion_energy_kwh.?)" "$work/err"'
ok "... and nothing written" '[ ! -e "$work/typo" ]'
sed 's/metrics: \[cycle.positive_propulsion_energy_kwh\]/metrics: [strategy.predicted_fuel_kwh]/' "$work/m.yaml" >"$work/absent.yaml"
"$HEVSIM" matrix run "$work/absent.yaml" --out "$work/absent" 2>"$work/err"; rc=$?
ok "a metric no case has: a warning, then exit 1 (every case failed)" \
  '[ $rc -eq 1 ] && grep -q "warning: metrics: .strategy.predicted_fuel_kwh. is not in the summary of case csvcase" "$work/err"'
ok "... and the case folders are kept" '[ -s "$work/absent/cases/name-udds/summary.json" ] && [ -s "$work/absent/cases/csvcase/timeseries.csv" ]'

# ---- implausible results are flagged -----------------------------------------------------------
printf 'time_s,speed_kmh\n0,0\n10,60\n20,110\n30,0\n' >"$work/kmh.csv"
cat >"$work/flag.yaml" <<EOS
hevsim_matrix: 1
base: base.yaml
cases:
  - {id: fine, cycle.name: udds}
  - {id: kmh-as-mps, cycle: {type: cycle.csv, file: kmh.csv, speed_column: speed_kmh}}
metrics: [cycle.distance_km]
EOS
"$HEVSIM" matrix run "$work/flag.yaml" --out "$work/flag" 2>"$work/err"; rc=$?
ok "a km/h trace read as m/s: the run succeeds (exit 0)" '[ $rc -eq 0 ]'
ok "... its row carries the warning in results.json" \
  '/usr/bin/python3 -c "
import json, sys
rows = {r[\"id\"]: r for r in json.load(open(sys.argv[1]))[\"cases\"]}
assert rows[\"fine\"][\"warnings\"] == [], rows[\"fine\"]
assert any(\"top speed 396 km/h\" in w for w in rows[\"kmh-as-mps\"][\"warnings\"]), rows[\"kmh-as-mps\"]
" "$work/flag/results.json"'
ok "... and a warning count in results.csv" 'grep -q "^kmh-as-mps,ok,.*,[1-9],[0-9.e-]*$" "$work/flag/results.csv" && grep -q "^fine,ok,.*,0,[0-9.e-]*$" "$work/flag/results.csv"'
ok "... and in the progress line" 'grep -q "ok kmh-as-mps (.*warning" "$work/err"'

# ---- generated ids stay plain folder names -----------------------------------------------------
{
  echo "hevsim_matrix: 1"; echo "base: base.yaml"; echo "axes:"
  echo "  vehicle.mass_kg: [2100.000000000000000000000000000000000001]"
  echo "  vehicle.cd_a_m2: [0.7500000000000000000000000000000000000000001]"
  echo "  vehicle.crr: [0.00900000000000000000000000000000000000000001]"
  echo "  cycle: [{type: cycle.standard, name: udds}]"
  echo "  simulation.time_step_s: [1.000000000000000000000000000000000000000000001]"
} >"$work/long.yaml"
id=$("$HEVSIM" matrix list "$work/long.yaml" | cut -f1)
ok "a long generated id is cut to at most 200 characters (${#id})" '[ ${#id} -le 200 ] && [ ${#id} -ge 100 ]'

finish

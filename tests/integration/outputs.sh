#!/usr/bin/env bash
# Output contract: the three files, units in the header, refusing to clobber, --force, atomic
# failure (no partial output), exit codes, and that the CLI links no plugin.
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0 n=0
ok() { n=$((n + 1)); if ! eval "$2"; then fail=$((fail + 1)); echo "FAIL $1"; fi; }
scen=$SRC/scenarios/paper/eec_cycle_analysis.yaml
"$HEVSIM" run "$scen" --out "$work/a" -q; rc=$?; ok "run exit 0" '[ $rc -eq 0 ]'
ok "three outputs" '[ -s "$work/a/summary.json" ] && [ -s "$work/a/timeseries.csv" ] && [ -s "$work/a/scenario.resolved.yaml" ]'
ok "header carries units" 'head -1 "$work/a/timeseries.csv" | grep -q "^time_s,speed_mps,accel_mps2,grade_pct,wheel_force_n,wheel_power_kw$"'
ok "rows = intervals" '[ $(($(wc -l <"$work/a/timeseries.csv") - 1)) -eq 1869 ]'
ok "summary has the cycle metrics" 'grep -q "\"positive_propulsion_energy_wh_per_km\"" "$work/a/summary.json"'
"$HEVSIM" run "$scen" --out "$work/a" -q 2>"$work/err"; rc=$?
ok "refuses a non-empty --out" '[ $rc -eq 2 ] && grep -q "not empty" "$work/err"'
"$HEVSIM" run "$scen" --out "$work/a" --force -q; rc=$?; ok "--force replaces" '[ $rc -eq 0 ] && [ -s "$work/a/summary.json" ]'
ok "no temporary folders left" '[ -z "$(ls -A "$work" | grep "^\.")" ]'
"$HEVSIM" run "$scen" --out "$work/b" --set vehicle.mass_kg=2100 -q
ok "--set changes the result" '! cmp -s "$work/a/summary.json" "$work/b/summary.json" && grep -q "mass_kg: 2100" "$work/b/scenario.resolved.yaml"'
cat >"$work/nan.yaml" <<EOS
hevsim: 1
plugin_paths: [$BUILD/tests/bad_plugins/faulty]
cycle: {type: cycle.standard, name: udds}
vehicle: {type: vehicle.fixture_nan, bad_step: 7}
EOS
"$HEVSIM" run "$work/nan.yaml" --out "$work/c" 2>"$work/err"; rc=$?
ok "NaN from a plugin: exit 1 naming plugin, step, value" '[ $rc -eq 1 ] && grep -q "plugin .vehicle.fixture_nan. at step 7" "$work/err" && grep -q "not finite" "$work/err"'
ok "failed run leaves no output" '[ ! -e "$work/c" ] && [ -z "$(ls -A "$work" | grep "^\.c")" ]'
"$HEVSIM" frobnicate >/dev/null 2>&1; rc=$?; ok "unknown command exit 2" '[ $rc -eq 2 ]'
"$HEVSIM" run "$scen" >/dev/null 2>&1; rc=$?; ok "run without --out exit 2" '[ $rc -eq 2 ]'
"$HEVSIM" plugins describe cycle.standrad 2>"$work/err"; rc=$?
ok "describe unknown type suggests" '[ $rc -eq 2 ] && grep -q "did you mean .cycle.standard." "$work/err"'
"$HEVSIM" plugins describe vehicle.road_load --json >"$work/d.json"
ok "describe --json" 'python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d[\"params\"][0][\"unit\"]==\"kg\"" "$work/d.json"'
if command -v readelf >/dev/null; then
  ok "CLI needs the framework" 'readelf -d "$BUILD/bin/hevsim" | grep NEEDED | grep -q libhevsim_framework'
  ok "no plugin among NEEDED" '[ -z "$(readelf -d "$BUILD/bin/hevsim" | grep NEEDED | grep hevsim | grep -v libhevsim_framework)" ]'
fi
echo "$((n - fail)) passed, $fail failed"
[ "$fail" -eq 0 ]

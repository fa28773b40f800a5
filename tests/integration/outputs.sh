#!/usr/bin/env bash
# Output contract: the three files, units in the header, refusing to clobber, --force, atomic
# failure (no partial output), exit codes, and that the CLI links no plugin.
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
make_work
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
nan_vehicle_scenario "$work/nan.yaml"
"$HEVSIM" run "$work/nan.yaml" --allow-plugin-paths --out "$work/c" 2>"$work/err"; rc=$?
ok "NaN from a plugin: exit 1 naming plugin, step, value" '[ $rc -eq 1 ] && grep -q "plugin .vehicle.fixture_nan. at step 7" "$work/err" && grep -q "not finite" "$work/err"'
ok "failed run leaves no output" '[ ! -e "$work/c" ] && [ -z "$(ls -A "$work" | grep "^\.c")" ]'
# --out never clobbers by accident.
touch "$work/afile"; echo keep >"$work/afile"
"$HEVSIM" run "$scen" --out "$work/afile" -q 2>"$work/err"; rc=$?
ok "--out naming a file is refused" '[ $rc -eq 2 ] && grep -q "exists and is not a directory" "$work/err" && [ "$(cat "$work/afile")" = keep ]'
"$HEVSIM" run "$scen" --out "$work/afile" --force -q 2>"$work/err"; rc=$?
ok "--force does not replace a file" '[ $rc -eq 2 ] && [ "$(cat "$work/afile")" = keep ]'
"$HEVSIM" run "$scen" --out "$work/afile/sub" -q 2>"$work/err"; rc=$?
ok "--out under a file fails, file kept" '[ $rc -ne 0 ] && [ "$(cat "$work/afile")" = keep ] && [ -z "$(ls -A "$work" | grep "^\.afile")" ]'
mkdir "$work/emptydir"
"$HEVSIM" run "$scen" --out "$work/emptydir" -q; rc=$?
ok "an existing empty --out is used" '[ $rc -eq 0 ] && [ -s "$work/emptydir/summary.json" ]'
# A failing run with --force leaves the old results untouched.
cp "$work/a/summary.json" "$work/a_summary.before"
"$HEVSIM" run "$work/nan.yaml" --allow-plugin-paths --out "$work/a" --force -q 2>/dev/null; rc=$?
ok "failed --force run keeps the old DIR" '[ $rc -eq 1 ] && cmp -s "$work/a/summary.json" "$work/a_summary.before" && [ -s "$work/a/timeseries.csv" ]'
# Runs killed (SIGKILL) at many moments: DIR is absent or whole, never partial; an old DIR under
# --force stays whole; a stale temporary folder does not stop the next run.
dp=$SRC/scenarios/paper/eec_1lap_cs_dp.yaml
partial=0 whole=0 absent=0
for d in 0.01 0.03 0.05 0.08 0.1 0.12 0.14 0.16 0.18 0.2 0.22 0.25 0.3 0.4; do
  rm -rf "$work/k"
  "$HEVSIM" run "$dp" --out "$work/k" -q 2>/dev/null & pid=$!
  sleep "$d"; kill -9 "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
  if [ ! -e "$work/k" ]; then absent=$((absent + 1))
  elif [ -s "$work/k/summary.json" ] && [ -s "$work/k/timeseries.csv" ] && [ -s "$work/k/scenario.resolved.yaml" ]; then whole=$((whole + 1))
  else partial=$((partial + 1)); fi
done
ok "killed runs never leave a partial DIR (absent $absent, whole $whole)" '[ $partial -eq 0 ]'
"$HEVSIM" run "$dp" --out "$work/k2" -q; cp -r "$work/k2" "$work/k2.before"
bad_old=0
for d in 0.02 0.06 0.1 0.15 0.2 0.3; do
  "$HEVSIM" run "$dp" --out "$work/k2" --force -q --set battery.initial_soc_pct=14.5 2>/dev/null & pid=$!
  sleep "$d"; kill -9 "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
  # Either the old results or the new ones, whole.
  if ! { [ -s "$work/k2/summary.json" ] && [ -s "$work/k2/timeseries.csv" ] && [ -s "$work/k2/scenario.resolved.yaml" ]; }; then bad_old=$((bad_old + 1)); fi
done
ok "killed --force runs leave the old or the new DIR whole" '[ $bad_old -eq 0 ]'
"$HEVSIM" run "$dp" --out "$work/k3" -q; rc=$?
ok "stale temporary folders do not block a new run" '[ $rc -eq 0 ] && [ -s "$work/k3/summary.json" ]'
"$HEVSIM" frobnicate >/dev/null 2>&1; rc=$?; ok "unknown command exit 2" '[ $rc -eq 2 ]'
"$HEVSIM" run "$scen" >/dev/null 2>&1; rc=$?; ok "run without --out exit 2" '[ $rc -eq 2 ]'
"$HEVSIM" plugins describe cycle.standrad 2>"$work/err"; rc=$?
ok "describe unknown type suggests" '[ $rc -eq 2 ] && grep -q "did you mean .cycle.standard." "$work/err"'
"$HEVSIM" plugins describe vehicle.road_load --json >"$work/d.json"
ok "describe --json" 'python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d[\"params\"][0][\"unit\"]==\"kg\"" "$work/d.json"'
if command -v readelf >/dev/null; then
  ok "CLI needs the kernel and the SDK" 'readelf -d "$BUILD/bin/hevsim" | grep NEEDED | grep -q libhevsim_kernel && readelf -d "$BUILD/bin/hevsim" | grep NEEDED | grep -q libhevsim_sdk'
  ok "no plugin among NEEDED" '[ -z "$(readelf -d "$BUILD/bin/hevsim" | grep NEEDED | grep hevsim | grep -v "libhevsim_kernel\|libhevsim_sdk")" ]'
fi
finish

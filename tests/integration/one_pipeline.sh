#!/usr/bin/env bash
# One run pipeline: the same scenario run by `hevsim run`, by `hevsim.run(..., out=)` from Python
# and as a matrix case gives the same summary.json and timeseries.csv, byte for byte, and the same
# resolved scenario (but for the header line naming what wrote it). A matrix error reaches the
# user as one located message through the CLI's shared error ladder.
set -u
. "$(dirname "$0")/lib/common.bash"
make_work
scen=$SRC/scenarios/paper/eec_1lap_cs_rule_based.yaml
case_dir=$work/mx/cases/only

"$HEVSIM" run "$scen" --out "$work/cli" -q; ok "hevsim run exits 0" '[ $? -eq 0 ]'
# The Python module is not built under HEVSIM_SANITIZE (an instrumented extension cannot load into
# the system's interpreter); there the comparison is CLI against matrix only.
compared=("$case_dir")
if [ -d "$BUILD/python/hevsim" ]; then
  PYTHONPATH=$BUILD/python /usr/bin/python3 -c "import hevsim, sys; hevsim.run(sys.argv[1], out=sys.argv[2])" \
    "$scen" "$work/py"
  ok "hevsim.run(out=) exits 0" '[ $? -eq 0 ]'
  compared+=("$work/py")
fi
cat >"$work/m.yaml" <<YAML
hevsim_matrix: 1
name: one
base: $scen
cases:
  - {id: only}
metrics: [energy.fuel_kwh]
YAML
"$HEVSIM" matrix run "$work/m.yaml" --out "$work/mx" -q 2>/dev/null
ok "hevsim matrix run exits 0" '[ $? -eq 0 ]'
for d in "${compared[@]}"; do
  ok "summary.json of $(basename "$d") is the CLI's, byte for byte" 'cmp -s "$work/cli/summary.json" "$d/summary.json"'
  ok "timeseries.csv of $(basename "$d") is the CLI's, byte for byte" 'cmp -s "$work/cli/timeseries.csv" "$d/timeseries.csv"'
  ok "scenario.resolved.yaml of $(basename "$d") is the CLI's but for its header" \
    'cmp -s <(grep -v "^#" "$work/cli/scenario.resolved.yaml") <(grep -v "^#" "$d/scenario.resolved.yaml")'
done
ok "the matrix case's resolved scenario names its matrix and case" \
  'grep -q "^# Matrix: .*m.yaml, case only" "$case_dir/scenario.resolved.yaml"'

# Errors through the ladder: a located configuration error (exit 2, file:line:col) and a bad
# results file (exit 2, one line naming the file), never an unlocated exception text.
cat >"$work/bad.yaml" <<YAML
hevsim_matrix: 1
base: $scen
axes: {vehicle.mass_kg: [-5]}
YAML
"$HEVSIM" matrix validate "$work/bad.yaml" >/dev/null 2>"$work/err"; rc=$?
ok "a bad case is exit 2" '[ $rc -eq 2 ]'
ok "... located at the override in the matrix file" 'grep -q "^$work/bad.yaml:3:[0-9]*: error: vehicle.mass_kg: " "$work/err"'
ok "... and counted" 'tail -1 "$work/err" | grep -q "^1 error; nothing was run$"'
printf '{"hevsim_matrix_results": 1, ' >"$work/broken.json"
"$HEVSIM" matrix compare "$work/broken.json" "$work/broken.json" >/dev/null 2>"$work/err2"; rc=$?
ok "a damaged results file is exit 2" '[ $rc -eq 2 ]'
ok "... in one message naming the file" \
  '[ "$(wc -l <"$work/err2")" -eq 1 ] && grep -q "^hevsim matrix: error: $work/broken.json: not a hevsim matrix results file: not valid JSON" "$work/err2"'
finish

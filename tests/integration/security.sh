#!/usr/bin/env bash
# Files decide nothing they should not (issue 13): a scenario's plugin_paths run no code without
# the opt-in (validate, run, compare-cycle, matrix); --plot starts no shell; merge writes nowhere a
# case id in a results file points; --force replaces only a hevsim output; errors never echo a
# file they were pointed at; temporaries of dead processes are removed, live ones kept.
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
make_work
udds=$SRC/scenarios/cycles/udds.yaml

# ---- plugin_paths: an untrusted folder with a scenario and a library whose constructor runs ----
u=$work/untrusted
mkdir -p "$u"
cp "$BUILD/tests/bad_plugins/untrusted/libuntrusted_marker.so" "$u/"
cat >"$u/scenario.yaml" <<EOS
hevsim: 1
plugin_paths: [.]
cycle: {type: cycle.standard, name: udds}
vehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}
EOS
cat >"$u/matrix.yaml" <<EOS
hevsim_matrix: 1
base: scenario.yaml
axes: {vehicle.mass_kg: [2100, 2800]}
EOS
export HEVSIM_TEST_MARKER=$work/MARKER
refused() {  # name command...: exit 2, the opt-in named, no marker
  local name=$1; shift
  rm -f "$HEVSIM_TEST_MARKER"
  "$@" >"$work/out" 2>"$work/err"; local rc=$?
  ok "$name: exit 2 (got $rc)" '[ $rc -eq 2 ]'
  ok "$name: the error says how to opt in" 'grep -q "pass --allow-plugin-paths (or set HEVSIM_ALLOW_SCENARIO_PLUGINS=1)" "$work/err"'
  ok "$name: no code ran" '[ ! -e "$HEVSIM_TEST_MARKER" ]'
}
refused validate "$HEVSIM" validate "$u/scenario.yaml"
refused run "$HEVSIM" run "$u/scenario.yaml" --out "$work/o_run"
ok "run: nothing written" '[ ! -e "$work/o_run" ]'
refused compare-cycle "$HEVSIM" compare-cycle "$u/scenario.yaml" "$udds"
refused "matrix validate" "$HEVSIM" matrix validate "$u/matrix.yaml"
refused "matrix run" "$HEVSIM" matrix run "$u/matrix.yaml" --out "$work/o_matrix"
refused "env set to something else than 1" env HEVSIM_ALLOW_SCENARIO_PLUGINS=yes "$HEVSIM" validate "$u/scenario.yaml"
# The test can see code run: with the opt-in the constructor runs (and the library, no plugin, is refused).
rm -f "$HEVSIM_TEST_MARKER"
"$HEVSIM" validate "$u/scenario.yaml" --allow-plugin-paths >/dev/null 2>"$work/err"; rc=$?
ok "with --allow-plugin-paths the library is loaded (exit 3, marker)" '[ $rc -eq 3 ] && [ -e "$HEVSIM_TEST_MARKER" ]'
rm -f "$HEVSIM_TEST_MARKER"
HEVSIM_ALLOW_SCENARIO_PLUGINS=1 "$HEVSIM" validate "$u/scenario.yaml" >/dev/null 2>&1; rc=$?
ok "with HEVSIM_ALLOW_SCENARIO_PLUGINS=1 the library is loaded" '[ $rc -eq 3 ] && [ -e "$HEVSIM_TEST_MARKER" ]'
unset HEVSIM_TEST_MARKER

# ---- --plot: the output path is one argument, never shell text ----------------------------------
evil="$work/p'; touch $work/INJECTED; echo '"
"$HEVSIM" run "$udds" --out "$evil" --plot -q >/dev/null 2>"$work/err"; rc=$?
ok "--plot with shell text in --out: run exit 0" '[ $rc -eq 0 ] && [ -s "$evil/summary.json" ]'
ok "--plot with shell text in --out: nothing injected" '[ ! -e "$work/INJECTED" ]'

# ---- --force replaces only a previous hevsim output ---------------------------------------------
mkdir -p "$work/mine"
printf 'hevsim: 1\ncycle: {type: cycle.standard, name: udds}\nvehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}\n' >"$work/mine/s.yaml"
echo "my notes" >"$work/mine/notes.txt"
(cd "$work/mine" && "$HEVSIM" run s.yaml --out . --force -q) 2>"$work/err"; rc=$?
ok "--out . --force in a folder of one's own: exit 2, nothing deleted" \
  '[ $rc -eq 2 ] && grep -q "is not a hevsim output" "$work/err" && [ -s "$work/mine/s.yaml" ] && [ "$(cat "$work/mine/notes.txt")" = "my notes" ]'
"$HEVSIM" run "$udds" --out "$work/prev" -q
ok "every output folder holds the marker" '[ -f "$work/prev/.hevsim-output" ]'
"$HEVSIM" run "$udds" --out "$work/prev" --force -q; rc=$?
ok "--force replaces a previous hevsim output" '[ $rc -eq 0 ] && [ -s "$work/prev/summary.json" ]'
mkdir -p "$work/faked" && ln -s "$work/mine/notes.txt" "$work/faked/.hevsim-output"
echo keep >"$work/faked/data.txt"
"$HEVSIM" run "$udds" --out "$work/faked" --force -q 2>/dev/null; rc=$?
ok "a marker that is a symbolic link does not count" '[ $rc -eq 2 ] && [ "$(cat "$work/faked/data.txt")" = keep ]'

# ---- matrix merge: case ids from a results file are held to the id rules -------------------------
"$HEVSIM" matrix run "$SRC/tests/fixtures/matrix/small.yaml" --out "$work/shard" -q 2>/dev/null || true
mkdir -p "$work/x" && echo keep >"$work/x/keep.txt"
python3 - "$work/shard/results.json" "$work/evil_shard" <<'PY'
import json, os, shutil, sys
src, dst = sys.argv[1], sys.argv[2]
j = json.load(open(src))
old = j["cases"][0]["id"]
j["case_ids"] = [("../../x" if i == old else i) for i in j["case_ids"]]
j["cases"][0]["id"] = "../../x"
os.makedirs(os.path.join(dst, "cases"), exist_ok=True)
json.dump(j, open(os.path.join(dst, "results.json"), "w"))
PY
"$HEVSIM" matrix merge "$work/m/out" "$work/evil_shard" >/dev/null 2>"$work/err"; rc=$?
ok "merge with a case id '../../x': exit 2 naming the file and the id" \
  '[ $rc -eq 2 ] && grep -q "evil_shard/results.json: not a hevsim matrix results file: case_ids\[0\] is not a case id" "$work/err"'
ok "merge touched nothing outside OUT" '[ "$(cat "$work/x/keep.txt")" = keep ] && [ ! -e "$work/m" ]'

# ---- errors quote at most a short excerpt of a file they were pointed at -------------------------
for i in $(seq 1 30); do echo "S3CRET-$i-the-rest-of-this-line-must-never-be-printed-by-hevsim"; done >"$work/secret.txt"
cat >"$work/echo_cycle.yaml" <<EOS
hevsim: 1
cycle: {type: cycle.csv, file: secret.txt}
vehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}
EOS
printf 'hevsim: 1\nextends: secret.txt\ncycle: {type: cycle.standard, name: udds}\n' >"$work/echo_extends.yaml"
printf 'hevsim: 1\nextends: %s\nvehicle: {type: vehicle.measured, file: secret.txt}\n' "$udds" >"$work/echo_log.yaml"
b64=$(head -c 3000 /dev/urandom | base64 -w0)
printf 'a,b\n%s,%s\n' "$b64" "$b64" >"$work/secret_cells.csv"
printf 'hevsim: 1\ncycle: {type: cycle.csv, file: secret_cells.csv, time_column: a, speed_column: b}\nvehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}\n' >"$work/echo_cells.yaml"
for f in echo_cycle echo_extends echo_log echo_cells; do
  "$HEVSIM" validate "$work/$f.yaml" >/dev/null 2>"$work/err"; rc=$?
  ok "$f: exit 2" '[ $rc -eq 2 ]'
  ok "$f: no line of the file in the messages" '! grep -q "the-rest-of-this-line" "$work/err" && ! grep -q "$(sed -n 2p "$work/secret_cells.csv" | cut -c1-40)" "$work/err"'
  # The header (the column names) and the first bad cell, each cut short; nothing of other rows.
  ok "$f: at most two excerpts" '[ "$(grep -o "S3CRET-[0-9]*" "$work/err" | sort -u | wc -l)" -le 2 ]'
done

# ---- a .env named as a data file: no header line, no cell of it in any message ------------------
# (as a cycle, a map, a calibration log, a fuel-fit log; once every one of ten error lines quoted
# the header 'DB_PASSWORD=hunter2' and the first line quoted 'API_KEY=sk-live-...')
printf 'DB_PASSWORD=hunter2\nAPI_KEY=sk-live-0123456789abcdef\nAWS_SECRET=wJalrXUtnFEMI\n' >"$work/.env"
printf 'hevsim: 1\ncycle: {type: cycle.csv, file: .env}\nvehicle: {type: vehicle.road_load, mass_kg: 2800, cd_a_m2: 0.75, crr: 0.009}\n' >"$work/env_cycle.yaml"
printf 'hevsim: 1\nextends: %s\nvehicle: {type: vehicle.measured, file: .env}\n' "$udds" >"$work/env_log.yaml"
printf 'hevsim: 1\nextends: %s\npowertrain:\n  motor:\n    efficiency_map: {type: map.csv, file: .env}\n' \
  "$SRC/scenarios/paper/eec_1lap_cs_rule_based.yaml" >"$work/env_map.yaml"
printf 'hevsim_calibration: 1\nmodel: %s\nfit:\n  - {key: powertrain.engine.idle_fuel_kw, min: 0, max: 5}\ntests:\n  - {name: t, log: .env, time_column: time_s, fuel_column: f, fuel_unit: g_per_s}\n' \
  "$SRC/scenarios/validation/camry_2018_xle.yaml" >"$work/env_fuel.yaml"
no_secret() { ! grep -Eq "hunter2|DB_PASSWORD|sk-live|API_KEY|wJalr|AWS_SECRET" "$work/err"; }
for f in env_cycle env_log env_map; do
  "$HEVSIM" validate "$work/$f.yaml" >/dev/null 2>"$work/err"; rc=$?
  ok "$f: exit 2, refused at the header, nothing of the file shown" '[ $rc -eq 2 ] && grep -q "is not a column name\|row_axis" "$work/err" && no_secret'
done
"$HEVSIM" calibrate "$SRC/scenarios/examples/calibrate_road_load.yaml" "$work/env_log.yaml" --out "$work/env_fit" -q \
  >/dev/null 2>"$work/err"; rc=$?
ok "calibrate with a .env as its log: exit 2, nothing of the file shown" '[ $rc -eq 2 ] && no_secret'
"$HEVSIM" calibrate --fuel "$work/env_fuel.yaml" --out "$work/env_fuel" -q >/dev/null 2>"$work/err"; rc=$?
ok "calibrate --fuel with a .env as its log: exit 2, nothing of the file shown" '[ $rc -eq 2 ] && grep -q "is not a column name" "$work/err" && no_secret'

# ---- temporaries: those of dead processes go, live ones and look-alikes stay ---------------------
mkdir -p "$work/t"
sleep 0 & dead=$!; wait $dead
for d in ".out.tmp-$dead-1" ".out.tmp-$$-2" ".out.tmp-notes"; do
  mkdir -p "$work/t/$d"; printf 'hevsim output folder\nhost: %s\npid: 1\n' "$(hostname)" >"$work/t/$d/.hevsim-output"
done
mkdir -p "$work/t/.out.tmp-$dead-3" && echo mine >"$work/t/.out.tmp-$dead-3/notes.txt"  # no marker: not hevsim's
"$HEVSIM" run "$udds" --out "$work/t/out" -q; rc=$?
ok "a run beside stale temporaries succeeds" '[ $rc -eq 0 ]'
ok "the dead process's temporary is removed" '[ ! -e "$work/t/.out.tmp-$dead-1" ]'
ok "a live process's temporary is kept" '[ -d "$work/t/.out.tmp-$$-2" ]'
ok "look-alikes are kept" '[ -d "$work/t/.out.tmp-notes" ] && [ -s "$work/t/.out.tmp-$dead-3/notes.txt" ]'

finish

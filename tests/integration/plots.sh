#!/usr/bin/env bash
# tools/hevsim-plot: `hevsim run --plot` and the plotting tool itself render each plot (speed/SOC,
# positive wheel power, fuel, gen-set map, engine map) as a valid PNG of the fixed size, draw no map
# of a part a run does not have, overlay a measured fuel column, leave the CS threshold off a
# whole-trip DP, print their usage on --help; without matplotlib, `hevsim run --plot` says how to get it.
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL $*"; fail=$((fail + 1)); }
plot=$(dirname "$HEVSIM")/hevsim-plot
[ -x "$plot" ] || { bad "hevsim-plot is not beside hevsim ($plot)"; echo "$pass passed, $fail failed"; exit 1; }

# PNG signature, then the IHDR chunk: width and height (big-endian) at bytes 16-23.
png_size() {
  /usr/bin/python3 - "$1" <<'PY'
import struct, sys
b = open(sys.argv[1], "rb").read(24)
if b[:8] != b"\x89PNG\r\n\x1a\n" or b[12:16] != b"IHDR":
    print("not-a-png"); sys.exit(0)
w, h = struct.unpack(">II", b[16:24])
print(f"{w}x{h}")
PY
}
expect() {  # expect FILE WxH
  [ -f "$1" ] || { bad "missing ${1#"$work"/}"; return; }
  local got; got=$(png_size "$1")
  [ "$got" = "$2" ] && ok || bad "${1#"$work"/}: expected a ${2} PNG, got $got"
}

if ! /usr/bin/python3 -c "import matplotlib" 2>/dev/null && ! python3 -c "import matplotlib" 2>/dev/null; then
  if [ "${CI:-}" = true ]; then bad "python3-matplotlib missing on CI"
  else echo "SKIP plots: Python 3 with matplotlib not installed (apt-get install python3-matplotlib)"; fi
  echo "$pass passed, $fail failed"; [ "$fail" -eq 0 ]; exit
fi

# Two small runs: one E&EC lap in CS with the rule-based strategy, one with ECMS.
s1=$SRC/scenarios/paper/eec_1lap_cs_rule_based.yaml s2=$SRC/scenarios/paper/eec_1lap_cs_ecms.yaml
"$HEVSIM" run "$s1" --out "$work/rb" --plot -q >"$work/plot.out" 2>"$work/plot.err" || bad "hevsim run --plot failed: $(cat "$work/plot.err")"
grep -q "plot" "$work/plot.err" && bad "hevsim run --plot complained: $(cat "$work/plot.err")"
[ -s "$work/plot.out" ] && bad "hevsim run --plot -q printed: $(head -3 "$work/plot.out")" || ok
ls -A "$work/rb" | grep -q "tmp" && bad "a temporary file was left in the run folder: $(ls -A "$work/rb")" || ok
expect "$work/rb/speed_soc.png" 1200x800
expect "$work/rb/wheel_power.png" 1200x600
expect "$work/rb/genset_map.png" 1000x800
expect "$work/rb/fuel.png" 1200x800
[ -e "$work/rb/engine_map.png" ] && bad "a series run got an engine_map.png (its engine is on the gen-set map)" || ok
"$HEVSIM" run "$s2" --out "$work/ecms" -q || bad "hevsim run $s2"
"$plot" "$work/rb" "$work/ecms" --out "$work/both" >"$work/list" 2>"$work/err" || bad "hevsim-plot with two runs: $(cat "$work/err")"
[ -s "$work/err" ] && bad "hevsim-plot wrote to stderr: $(head -5 "$work/err")"
expect "$work/both/speed_soc.png" 1200x800
expect "$work/both/wheel_power.png" 1200x600
expect "$work/both/genset_map.png" 1000x800
expect "$work/both/fuel.png" 1200x800
[ "$(wc -l <"$work/list")" -eq 4 ] && ok || bad "hevsim-plot should list the 4 files it wrote"
# A conventional run (the Camry on its UDDS test): its engine on its own map, and its fuel beside the
# measured fuel flow that rides along as a cycle channel (cm^3/s, converted with the run's density).
"$HEVSIM" run "$SRC/scenarios/validation/camry_2018_xle.yaml" --out "$work/camry" --plot -q 2>"$work/err" || bad "camry --plot: $(cat "$work/err")"
expect "$work/camry/engine_map.png" 1000x800
expect "$work/camry/fuel.png" 1200x800
[ -e "$work/camry/genset_map.png" ] && bad "a conventional run got a blank genset_map.png" || ok
# The overlay's numbers: the plot labels the measured cumulative fuel; by hand from the log:
# sum of cm^3/s x 1 s x 0.743 g/cm^3 x 42.67 kJ/g / 3600 over the whole file.
/usr/bin/python3 - "$SRC" "$work/camry" <<'PY' && ok || bad "the measured fuel overlay"
import sys
sys.path.insert(0, sys.argv[1] + "/tools")
import hevsim_plot_engine as e
import json, yaml, csv
run = type("R", (), {})()
run.resolved = yaml.safe_load(open(sys.argv[2] + "/scenario.resolved.yaml"))
run.summary = json.load(open(sys.argv[2] + "/summary.json"))
t, kw, label = e.measured_fuel(run, None)
rows = list(csv.DictReader(open(sys.argv[1] + "/data/measured/anl_d3_2018_camry_xle_61811012.csv")))
hand = sum(float(r["Eng_FuelFlow_Direct_DI[ccps]"]) for r in rows[:-1]) * 0.743 * 42.67 / 3600
got = e.cumulative_kwh(t, kw)[-1]
sys.exit(0 if abs(got - hand) <= 1e-9 * hand and "Eng_FuelFlow" in label else 1)
PY
# A whole-trip DP has no CD phase: no CS-threshold line (its SOC window is drawn).
/usr/bin/python3 -c "
import sys; sys.path.insert(0, '$SRC/tools'); import hevsim_plot_engine as e
lines = dict(e.soc_lines_for({'scope': 'whole_trip', 'cs_threshold_pct': 14, 'soc_min_pct': 40, 'soc_max_pct': 70}))
cs = dict(e.soc_lines_for({'scope': 'cs_only', 'cs_threshold_pct': 14}))
sys.exit(0 if 'cs_threshold_pct' not in lines and 'soc_min_pct' in lines and 'cs_threshold_pct' in cs else 1)" && ok || bad "CS threshold on a whole-trip DP"
"$plot" --help >"$work/help" 2>&1 && grep -q "^hevsim-plot RUN_DIR" "$work/help" && ! grep -q "exec" "$work/help" && ok || bad "hevsim-plot --help: $(head -3 "$work/help")"
# A run without a powertrain (cycle analysis) still plots.
"$HEVSIM" run "$SRC/scenarios/cycles/udds.yaml" --out "$work/udds" -q && "$plot" "$work/udds" --only wheel_power,speed_soc >/dev/null 2>&1 &&
  [ "$(png_size "$work/udds/wheel_power.png")" = 1200x600 ] && ok || bad "hevsim-plot on an analysis-only run"
# Usage errors.
"$plot" "$work/nope" >/dev/null 2>&1; [ $? -eq 2 ] && ok || bad "hevsim-plot on a missing folder should exit 2"

# Without matplotlib: a stand-in package that fails to import hides the real one.
mkdir -p "$work/nompl/matplotlib"
echo 'raise ImportError("hidden by the test")' >"$work/nompl/matplotlib/__init__.py"
PYTHONPATH="$work/nompl" "$HEVSIM" run "$s1" --out "$work/nompl_run" --plot -q 2>"$work/nompl.err"
grep -q "apt-get install python3-matplotlib" "$work/nompl.err" && ok || bad "no how-to for matplotlib: $(cat "$work/nompl.err")"
[ -f "$work/nompl_run/summary.json" ] && ok || bad "the results were not written when plotting failed"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]

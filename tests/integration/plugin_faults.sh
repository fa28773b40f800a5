#!/usr/bin/env bash
# Contained plugin faults: a plugin that throws, returns NaN or infinity, or breaks an invariant
# (negative fuel, SOC outside 0-100 %) stops the run with exit 1, an error naming the plugin type,
# the step, the time and the value, and leaves no output (tests/fixtures/bad_plugins/faults.cpp).
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
make_work
# A resolved powertrain scenario (absolute paths, every default) to wrap plugins of.
"$HEVSIM" run "$SRC/scenarios/paper/eec_1lap_cs_rule_based.yaml" --out "$work/base" -q || { echo "FAIL base run"; exit 1; }
base=$work/base/scenario.resolved.yaml
# wrap NAME SECTION HOW BAD_STEP: the section becomes {type: ROLE.fixture_bad, inner: <old section>}
wrap() {
  python3 - "$base" "$work/$1.yaml" "$2" "$3" "$4" "$BUILD/tests/bad_plugins/faulty" <<'PY'
import sys, yaml
src, dst, sec, how, step, plug = sys.argv[1:]
d = yaml.safe_load(open(src))
d["plugin_paths"] = [plug]
# A component (motor, genset) lives inside the powertrain section.
parent = d["powertrain"] if sec in ("motor", "genset") else d
parent[sec] = {"type": sec + ".fixture_bad", "how": how, "bad_step": int(step), "inner": parent[sec]}
d.pop("reports", None)
yaml.safe_dump(d, open(dst, "w"), sort_keys=False)
PY
}
# check NAME SECTION HOW STEP TEXT...: exit 1, every TEXT in stderr, no output dir, no temp dir.
check() {
  local name=$1 sec=$2 how=$3 step=$4; shift 4
  n=$((n + 1))
  wrap "$name" "$sec" "$how" "$step"
  "$HEVSIM" run "$work/$name.yaml" --allow-plugin-paths --out "$work/out_$name" >"$work/stdout" 2>"$work/stderr"
  local rc=$? problems=""
  [ "$rc" -eq 1 ] || problems+=" exit=$rc (want 1);"
  [ -e "$work/out_$name" ] && problems+=" output directory was created;"
  ls -a "$work" | grep -q "^\.out_$name" && problems+=" temporary output left behind;"
  for want in "$@"; do grep -qF -- "$want" "$work/stderr" || problems+=" missing '$want';"; done
  if [ -n "$problems" ]; then
    fail=$((fail + 1)); echo "FAIL $name:$problems"; sed 's/^/    | /' "$work/stderr"
  fi
}
check genset_negative_fuel genset negative_fuel 40 \
  "plugin 'genset.fixture_bad' at step 40 (t = 40 s): negative fuel power (got -2.5)"
check genset_nan genset nan 41 "plugin 'genset.fixture_bad' at step 41 (t = 41 s): electrical power is not finite (got nan)"
check battery_soc_120 battery soc_120 12 "plugin 'battery.fixture_bad' at step 12 (t = 12 s): SOC outside 0-100 % (got 120)"
check battery_soc_negative battery soc_negative 3 "plugin 'battery.fixture_bad' at step 3 (t = 3 s): SOC outside 0-100 % (got -3)"
check battery_nan battery nan 0 "plugin 'battery.fixture_bad' at step 0 (t = 0 s): SOC is not finite (got nan)"
check battery_inf_loss battery inf_loss 30 "plugin 'battery.fixture_bad' at step 30 (t = 30 s): battery loss is not finite (got -inf)"
check strategy_throws strategy std 77 "plugin 'strategy.fixture_bad' at step 77 (t = 77 s) in step(): threw fixture strategy failure"
check strategy_throws_int strategy int 5 "plugin 'strategy.fixture_bad' at step 5 (t = 5 s) in step(): threw a non-standard exception"
check motor_inf motor inf 20 "plugin 'motor.fixture_bad' at step 20 (t = 20 s): electrical power is not finite (got inf)"
check motor_throws motor throw 9 "plugin 'motor.fixture_bad' at step 9 (t = 9 s) in step(): fixture motor failure"
# A vehicle (outside the step loop's plugins) with NaN wheel power.
nan_vehicle_scenario "$work/nan.yaml"
n=$((n + 1))
"$HEVSIM" run "$work/nan.yaml" --allow-plugin-paths --out "$work/out_nan" 2>"$work/stderr"; rc=$?
if [ $rc -ne 1 ] || [ -e "$work/out_nan" ] || ! grep -qF "plugin 'vehicle.fixture_nan' at step 7 (t = 7 s): wheel power is not finite (got nan)" "$work/stderr"; then
  fail=$((fail + 1)); echo "FAIL vehicle_nan: rc=$rc"; sed 's/^/    | /' "$work/stderr"
fi
# A working battery's limits bind: not a fault. The powertrain keeps within them (the bus's
# headroom), so the demand it cannot carry is trace miss, nothing is unmet, and the energy balance
# still closes: fuel + chemical = wheel + losses + accessories + OBD (run exit 0).
# An impossible battery configuration is a configuration error instead (exit 2; see
# tests/fixtures/scenarios/invalid/battery_*.yaml).
n=$((n + 1))
"$HEVSIM" run "$SRC/scenarios/paper/eec_1lap_cs_rule_based.yaml" --out "$work/base_limits" -q 2>"$work/stderr" &&
"$HEVSIM" run "$SRC/scenarios/paper/eec_1lap_cs_rule_based.yaml" --out "$work/unmet" -q \
  --set battery.max_discharge_current_a=60 2>"$work/stderr"; rc=$?
if [ $rc -ne 0 ] || ! python3 - "$work/base_limits/summary.json" "$work/unmet/summary.json" <<'PY'
import json, sys
a = json.load(open(sys.argv[1]))["energy"]
e = json.load(open(sys.argv[2]))["energy"]
assert e["battery_unmet_kwh"] == 0 and e["battery_unmet_steps"] == 0, e
assert e["trace_miss_kwh"] > a["trace_miss_kwh"] + 0.5, (a["trace_miss_kwh"], e["trace_miss_kwh"])
losses = sum(v for v in e["losses"].values())
lhs = e["fuel_kwh"] + e["battery_chemical_net_kwh"]
rhs = e["wheel_net_kwh"] + losses + e["accessory_kwh"] + e["obd_kwh"]
assert abs(lhs - rhs) < 1e-9 * e["throughput_kwh"], (lhs, rhs)
PY
then fail=$((fail + 1)); echo "FAIL battery_limits_bind: rc=$rc"; sed 's/^/    | /' "$work/stderr"; fi
finish

#!/usr/bin/env bash
# The installed SDK: `cmake --install` into a temporary prefix, then examples/out_of_tree_strategy
# configured against it (find_package(hevsim CONFIG) via CMAKE_PREFIX_PATH) and built, and its
# scenario run by the installed CLI with the plugin found through HEVSIM_PLUGIN_PATH.
set -u
: "${SRC:?}" "${BUILD:?}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL $*"; fail=$((fail + 1)); }
p=$work/prefix
cmake --install "$BUILD" --prefix "$p" >"$work/install.log" 2>&1 || { cat "$work/install.log"; bad "cmake --install"; }
for x in lib/cmake/hevsim/hevsimConfig.cmake lib/cmake/hevsim/hevsimConfigVersion.cmake lib/cmake/hevsim/hevsimTargets.cmake \
         lib/cmake/hevsim/HevsimPlugin.cmake lib/cmake/hevsim/plugin_manifest.cpp.in include/hevsim/plugin.hpp; do
  [ -e "$p/$x" ] || bad "installed SDK lacks $x"
done
# Kernel-private headers (framework/kernel/include/kernel/*.hpp) are not part of the SDK.
leaked=$(find "$p/include" -type f | grep -v '^'"$p"'/include/hevsim/[a-z_]*\.hpp$')
[ -z "$leaked" ] && [ ! -e "$p/include/kernel" ] && [ ! -e "$p/include/hevsim/kernel" ] || bad "private headers installed: $leaked"
for h in "$SRC"/framework/kernel/include/kernel/*.hpp; do
  # (same name as an SDK header, as limits.hpp, is fine; the same file is not)
  cmp -s "$h" "$p/include/hevsim/$(basename "$h")" 2>/dev/null && bad "kernel-private header $(basename "$h") installed"
done
ok

# Configure and build the example against the prefix only (no hevsim source or build tree).
ex=$work/example  # a copy: the build must not depend on the source folder
cp -r "$SRC/examples/out_of_tree_strategy" "$ex"
if cmake -S "$ex" -B "$ex/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$p" -DCMAKE_INSTALL_PREFIX="$work/plugin_prefix" \
     >"$work/configure.log" 2>&1 && cmake --build "$ex/build" -j2 >"$work/build.log" 2>&1; then
  ok
else
  cat "$work/configure.log" "$work/build.log" | tail -40; bad "the example does not configure and build against the installed SDK"
fi
lib=$ex/build/libhevsim_thermostat.so
if [ -f "$lib" ]; then
  readelf -d "$lib" | grep -E 'RPATH|RUNPATH' | grep -q "$p/lib" || bad "example plugin has no RPATH to $p/lib: $(readelf -d "$lib" | grep -E 'RPATH|RUNPATH')"
  readelf -d "$lib" | grep NEEDED | grep -q libhevsim_sdk || bad "example plugin does not link libhevsim_sdk"
  readelf -d "$lib" | grep NEEDED | grep -q libhevsim_kernel && bad "example plugin links the kernel (plugins see only the SDK)"
  grep -q "$BUILD" <(readelf -d "$lib") && bad "example plugin refers to the build tree $BUILD"
  ok
fi

# Run the example scenario with the installed CLI; the plugin comes from HEVSIM_PLUGIN_PATH.
out=$work/run
if HEVSIM_PLUGIN_PATH="$ex/build" "$p/bin/hevsim" run "$SRC/examples/out_of_tree_strategy/thermostat_eec.yaml" --out "$out" -q >"$work/run.log" 2>&1; then
  /usr/bin/python3 - "$out/summary.json" "$out/timeseries.csv" <<'PY' && ok || bad "example run results"
import csv, json, sys
s = json.load(open(sys.argv[1]))
def find(d, key):
    if isinstance(d, dict):
        for k, v in d.items():
            if k == key: return v
            r = find(v, key)
            if r is not None: return r
    return None
starts = find(s, "genset_starts_commanded")
peak = find(s, "peak_request_kw")
assert starts is not None and starts >= 1, f"strategy summary: genset_starts_commanded = {starts}"
assert peak is not None and 10 < peak <= 30, f"strategy summary: peak_request_kw = {peak}"
rows = list(csv.DictReader(open(sys.argv[2])))
soc = [float(r["soc_pct"]) for r in rows]
assert min(soc) > 10, f"SOC left the thermostat band: min {min(soc)}"
print(f"example run: {starts} gen-set starts, peak request {peak} kW, min SOC {min(soc):.2f} %")
PY
else
  cat "$work/run.log"; bad "installed hevsim cannot run the example scenario with HEVSIM_PLUGIN_PATH"
fi
# Without the plugin path the type is unknown (exit 2: configuration error).
env -u HEVSIM_PLUGIN_PATH "$p/bin/hevsim" validate "$SRC/examples/out_of_tree_strategy/thermostat_eec.yaml" >/dev/null 2>"$work/v.err"
[ $? -eq 2 ] && grep -q "unknown strategy type 'strategy.thermostat_ramp'" "$work/v.err" && ok || bad "the example validated without its plugin on HEVSIM_PLUGIN_PATH"
# The example also installs beside the built-in plugins of that prefix.
cmake --install "$ex/build" --prefix "$p" >/dev/null 2>&1 && [ -f "$p/lib/hevsim/plugins/libhevsim_thermostat.so" ] &&
  env -u HEVSIM_PLUGIN_PATH "$p/bin/hevsim" plugins list | grep -q strategy.thermostat_ramp && ok ||
  bad "the installed example plugin is not found in <prefix>/lib/hevsim/plugins"
# A new architecture without a kernel rebuild: the out-of-tree fuel-cell powertrain, built against
# the installed SDK (it reuses the shipped motor component) and run with the shipped strategy.dp.
fc=$work/fuel_cell
cp -r "$SRC/examples/out_of_tree_powertrain" "$fc"
if cmake -S "$fc" -B "$fc/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$p" >"$work/fc_configure.log" 2>&1 &&
   cmake --build "$fc/build" -j2 >"$work/fc_build.log" 2>&1; then
  ok
else
  cat "$work/fc_configure.log" "$work/fc_build.log" | tail -40; bad "the out-of-tree powertrain does not build against the installed SDK"
fi
if HEVSIM_PLUGIN_PATH="$fc/build" "$p/bin/hevsim" run "$SRC/examples/out_of_tree_powertrain/fuel_cell_eec_dp.yaml" --out "$work/fc_run" -q \
     >"$work/fc_run.log" 2>&1; then
  /usr/bin/python3 - "$work/fc_run/summary.json" <<'PY' && ok || bad "fuel-cell DP run results"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["powertrain"]["type"] == "powertrain.fuel_cell", s["powertrain"]
st = s["strategy"]
assert st["type"] == "strategy.dp" and st["solved"] and st["control_variable"] == "fc_power_kw", st
e = s["energy"]
assert abs(e["balance_residual_kwh"]) < 1e-9 * e["throughput_kwh"], e
assert s["soc"]["final_pct"] >= s["soc"]["initial_pct"] - 0.1, s["soc"]
assert e["fuel_kwh"] > 0 and s["fuel"]["fuel_g"] > 0
print(f"fuel-cell DP: {s['fuel']['fuel_g']:.1f} g H2, SOC {s['soc']['initial_pct']} -> {s['soc']['final_pct']:.2f} %")
PY
else
  cat "$work/fc_run.log"; bad "the out-of-tree powertrain's scenario does not run with strategy.dp"
fi
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]

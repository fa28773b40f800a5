#!/usr/bin/env bash
# Broken plugin libraries give their own clear error and exit 3 through the CLI; a good
# out-of-tree plugin loads through HEVSIM_PLUGIN_PATH and through plugin_paths (with the opt-in).
set -u
: "${HEVSIM:?}" "${SRC:?}" "${BUILD:?}"
bad=$BUILD/tests/bad_plugins
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scen=$SRC/scenarios/cycles/udds.yaml
fail=0 n=0
check() {  # name expected_rc expected_text command...
  local name=$1 want=$2 text=$3; shift 3
  n=$((n + 1))
  "$@" >"$work/out" 2>"$work/err"
  local rc=$?
  if [ "$rc" -ne "$want" ] || ! grep -qF -- "$text" "$work/err" "$work/out"; then
    fail=$((fail + 1)); echo "FAIL $name: rc=$rc (want $want), want text '$text'"; sed 's/^/    | /' "$work/err"
  fi
}
check no_manifest 3 "no hevsim manifest" env HEVSIM_PLUGIN_PATH=$bad/no_manifest "$HEVSIM" validate "$scen"
check wrong_abi 3 "built for plugin ABI 999" env HEVSIM_PLUGIN_PATH=$bad/wrong_abi "$HEVSIM" validate "$scen"
check twice 3 "registers type 'obd.fixture_twice' twice" env HEVSIM_PLUGIN_PATH=$bad/twice "$HEVSIM" validate "$scen"
check duplicate 3 "plugin type 'cycle.csv' is registered twice" env HEVSIM_PLUGIN_PATH=$bad/duplicate_builtin "$HEVSIM" plugins list
check missing_dir 3 "does not exist" env HEVSIM_PLUGIN_PATH=$work/nowhere "$HEVSIM" plugins list
cat >"$work/throws.yaml" <<EOS
hevsim: 1
plugin_paths: [$bad/throws]
cycle: {type: cycle.standard, name: udds}
vehicle: {type: vehicle.fixture_throws}
EOS
check throws 3 "failed in its constructor: fixture constructor failure" "$HEVSIM" run "$work/throws.yaml" --allow-plugin-paths --out "$work/o_throws"
[ -e "$work/o_throws" ] && { fail=$((fail + 1)); echo "FAIL throws: output left"; }
cat >"$work/good.yaml" <<EOS
hevsim: 1
plugin_paths: [$bad/good]
cycle: {type: cycle.standard, name: udds}
vehicle: {type: vehicle.fixture_constant, power_kw: 2}
EOS
check good_plugin_paths 0 "ok" "$HEVSIM" validate "$work/good.yaml" --allow-plugin-paths
check good_plugin_paths_env 0 "ok" env HEVSIM_ALLOW_SCENARIO_PLUGINS=1 "$HEVSIM" validate "$work/good.yaml"
# Without the opt-in a scenario's plugin_paths load nothing (tests/integration/security.sh has more).
check plugin_paths_refused 2 "pass --allow-plugin-paths (or set HEVSIM_ALLOW_SCENARIO_PLUGINS=1)" "$HEVSIM" validate "$work/good.yaml"
check good_env 0 "vehicle.fixture_constant" env HEVSIM_PLUGIN_PATH=$bad/good "$HEVSIM" plugins list
echo "$((n - fail)) passed, $fail failed"
[ "$fail" -eq 0 ]

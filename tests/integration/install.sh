#!/usr/bin/env bash
# `cmake --install` gives bin/, lib/hevsim/plugins/, share/hevsim/; the installed CLI finds its
# plugins and data with no environment variables, from any working directory.
set -u
: "${SRC:?}" "${BUILD:?}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
cmake --install "$BUILD" --prefix "$work/prefix" >/dev/null || { echo "FAIL cmake --install"; exit 1; }
p=$work/prefix
for x in bin/hevsim bin/hevsim-plot lib/libhevsim_sdk.so lib/libhevsim_kernel.so include/hevsim/components.hpp share/hevsim/data/cycles/udds.csv share/hevsim/scenarios/paper/eec_cycle_analysis.yaml \
         share/hevsim/schemas/scenario.schema.json include/hevsim/plugin.hpp; do
  [ -e "$p/$x" ] || { echo "FAIL installed tree lacks $x"; fail=1; }
done
ls "$p"/lib/hevsim/plugins/libhevsim_*.so >/dev/null 2>&1 || { echo "FAIL no plugins in lib/hevsim/plugins"; fail=1; }
ls "$p"/lib/hevsim/plugins | grep -q bad_ && { echo "FAIL test fixtures were installed"; fail=1; }
cd "$work" && env -u HEVSIM_PLUGIN_PATH "$p/bin/hevsim" run "$p/share/hevsim/scenarios/paper/eec_cycle_analysis.yaml" --out "$work/run" -q ||
  { echo "FAIL installed hevsim cannot run the shipped scenario"; fail=1; }
grep -q "$p/lib/hevsim/plugins" <(env -u HEVSIM_PLUGIN_PATH "$p/bin/hevsim" plugins list --json) || { echo "FAIL plugins not from the installed folder"; fail=1; }
[ "$fail" -eq 0 ] && echo "1 passed, 0 failed" || echo "0 passed, 1 failed"
[ "$fail" -eq 0 ]

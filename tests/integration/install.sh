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
# The Python package (when built): importable from the documented site-packages path, using the
# installed plugins and data (docs/python.md).
if [ -d "$BUILD/python/hevsim" ]; then
  py=$p/lib/python3/dist-packages
  [ -f "$py/hevsim/__init__.py" ] && ls "$py"/hevsim/_core*.so >/dev/null 2>&1 || { echo "FAIL Python package not installed in $py/hevsim"; fail=1; }
  out=$(cd "$work" && env -u HEVSIM_PLUGIN_PATH PYTHONPATH="$py" /usr/bin/python3 -c "
import hevsim
r = hevsim.run('$p/share/hevsim/scenarios/paper/eec_cycle_analysis.yaml')
libs = {t['library'] for t in hevsim.plugins() if t['type'] != 'strategy.python'}
print(hevsim.prefix, all(l.startswith('$p/lib/hevsim/plugins/') for l in libs), r.summary['cycle']['distance_km'] > 35)") ||
    { echo "FAIL installed Python package cannot run the shipped scenario"; fail=1; }
  [ "$out" = "$p True True" ] || { echo "FAIL installed Python package: prefix/plugins/run: $out"; fail=1; }
fi
[ "$fail" -eq 0 ] && echo "1 passed, 0 failed" || echo "0 passed, 1 failed"
[ "$fail" -eq 0 ]

#!/usr/bin/env bash
# Streaming outputs (output.timeseries): a thinned series holds exactly the rows of the full one
# at intervals 0, n, 2n, ... and the last; `none` writes the header alone; the summary and every
# report do not depend on what is written; a long run's memory does not grow with its time series
# (about 1 KiB per interval when the kernel kept it: 100 laps of E&EC would add about 180 MB).
set -u
: "${HEVSIM:?}" "${SRC:?}"
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
make_work
sc=$SRC/scenarios/paper/eec_1lap_cs_rule_based.yaml

"$HEVSIM" run "$sc" --out "$work/full" -q || { echo "FAIL full run"; exit 1; }
"$HEVSIM" run "$sc" --out "$work/thin" -q --set output.timeseries=every_n --set output.every_n=7 || { echo "FAIL thin run"; exit 1; }
"$HEVSIM" run "$sc" --out "$work/none" -q --set output.timeseries=none || { echo "FAIL none run"; exit 1; }

ok "thinned rows are the full run's rows 0, 7, 14, ... and the last" "python3 - '$work' <<'PY'
import json, sys
d = sys.argv[1]
full = open(d + '/full/timeseries.csv').read().splitlines()
thin = open(d + '/thin/timeseries.csv').read().splitlines()
n = len(full) - 1  # intervals
keep = [k for k in range(n) if k % 7 == 0 or k == n - 1]
want = [full[0]] + [full[1 + k] for k in keep]
s = json.load(open(d + '/thin/summary.json'))
ok = thin == want and s['output'] == {'timeseries': 'every_n', 'every_n': 7, 'rows': len(keep)} and n > 100
if not ok: print(len(thin), len(want), s['output'])
sys.exit(0 if ok else 1)
PY"

ok "none writes the header alone and says so" "python3 - '$work' <<'PY'
import json, sys
d = sys.argv[1]
full = open(d + '/full/timeseries.csv').read().splitlines()
none = open(d + '/none/timeseries.csv').read().splitlines()
s = json.load(open(d + '/none/summary.json'))
f = json.load(open(d + '/full/summary.json'))
sys.exit(0 if none == full[:1] and s['output'] == {'timeseries': 'none', 'rows': 0} and f['output']['rows'] == len(full) - 1 else 1)
PY"

ok "the summary, reports included, does not depend on the output setting" "python3 - '$work' <<'PY'
import json, sys
d = sys.argv[1]
def strip(p):
    j = json.load(open(p)); j.pop('output'); j['scenario'].pop('file', None); return j
a = strip(d + '/full/summary.json')
sys.exit(0 if a == strip(d + '/thin/summary.json') == strip(d + '/none/summary.json') and 'ec' in a else 1)
PY"

ok "every_n must be a whole number >= 1 (exit 2)" "! '$HEVSIM' validate '$sc' --set output.every_n=0 2>'$work/err' && grep -q 'output.every_n' '$work/err'"
ok "an unknown timeseries choice is an error (exit 2)" "'$HEVSIM' validate '$sc' --set output.timeseries=some >/dev/null 2>&1; [ \$? -eq 2 ]"

# Peak memory of a run (KiB), measured by the parent of the process.
peak_kib() {
  python3 - "$@" <<'PY'
import resource, subprocess, sys
subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
PY
}
lap1=$(peak_kib "$HEVSIM" run "$SRC/scenarios/paper/eec_3lap_rule_based.yaml" --set cycle.laps=1 --out "$work/l1" -q)
lap100=$(peak_kib "$HEVSIM" run "$SRC/scenarios/paper/eec_3lap_rule_based.yaml" --set cycle.laps=100 --out "$work/l100" -q)
# The trip itself (trace, demand, the strategy's plan) needs about 170 KB per lap: 17 MB for 100.
ok "100 laps need less than 60 MB more than 1 lap (got $(( (lap100 - lap1) / 1024 )) MB)" "[ $((lap100 - lap1)) -lt $((60 * 1024)) ]"
ok "the 100-lap series is whole" "[ \$(wc -l <'$work/l100/timeseries.csv') -gt 180000 ]"

finish

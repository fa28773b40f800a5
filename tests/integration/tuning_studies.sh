#!/usr/bin/env bash
# The shipped tuning studies (scenarios/tuning/, docs/tuning.md) meet their stated targets, each
# figure recomputed here from tune.json's per-case baseline, tuned and DP values:
#   series CS (thermostat and power follower): the tuned rules close >= 60 % of the DP's gap on the
#     training cycles (mean SOC-corrected fuel) and >= 40 % on the held-out ones, with every
#     constraint held on every training cycle (checked from the constraint metrics);
#   parallel example: tuned fuel within 5 % of the DP's on JN1015 with the final SOC in 55-56 %.
set -u
. "$(dirname "$0")/lib/common.bash"
make_work
for s in series_cs_thermostat series_cs_power_follower parallel_jn1015_rules; do
  "$HEVSIM" tune "$SRC/scenarios/tuning/$s.tune.yaml" --out "$work/$s" --jobs 2 -q --no-plot >/dev/null
  ok "$s: tune exits 0 (a feasible best)" '[ $? -eq 0 ]'
done
check() {  # study -> python verdict
  python3 - "$work/$1/tune.json" "$1" <<'PY'
import json, sys
t = json.load(open(sys.argv[1])); name = sys.argv[2]
def mean(rows, k): return sum(r[k] for r in rows) / len(rows)
sets = {s: [r for r in t["cases"] if r["set"] == s] for s in ("training", "held_out")}
bad = []
if name.startswith("series"):
    for s, target in (("training", 0.60), ("held_out", 0.40)):
        rows = sets[s]
        b, x, d = mean(rows, "baseline"), mean(rows, "tuned"), mean(rows, "reference")
        closed = (b - x) / (b - d)
        if closed < target: bad.append(f"{s}: {closed:.3f} of the gap closed < {target}")
    for r in sets["training"]:
        m = r["constraint_metrics"]
        if not (m["soc.min_pct"]["tuned"] >= 12 and m["soc.max_pct"]["tuned"] <= 17.1 and m["soc.final_pct"]["tuned"] >= 13.99
                and m["energy.trace_miss_kwh"]["tuned"] <= m["energy.trace_miss_kwh"]["baseline"] + 0.001):
            bad.append(f"{r['id']}: a constraint does not hold: {m}")
else:
    r = sets["training"][0]
    fuel, soc = r["report"]["energy.fuel_kwh"], r["report"]["soc.final_pct"]
    if not fuel["tuned"] <= 1.05 * fuel["reference"]: bad.append(f"fuel {fuel['tuned']} > 1.05 x DP {fuel['reference']}")
    if not 55 <= soc["tuned"] <= 56: bad.append(f"final SOC {soc['tuned']} outside 55-56 %")
if bad: print("; ".join(bad))
sys.exit(1 if bad else 0)
PY
}
for s in series_cs_thermostat series_cs_power_follower parallel_jn1015_rules; do
  ok "$s meets its targets" 'check $s'
done
finish

#!/usr/bin/env bash
# tools/paper-tables: it runs with today's summary keys, and what it prints for Tables 3 and 4 is
# what fresh runs' summary.json say, with the comparisons (DP vs rule-based, the OBD change)
# recomputed here from those summaries; the other report.sae_j1711 method is printed, or its
# null explained, as the runs' ec.cycle_by_cycle says.
set -u
: "${HEVSIM:?}" "${SRC:?}"
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.bash"
make_work
/usr/bin/python3 "$SRC/tools/paper-tables" --hevsim "$HEVSIM" >"$work/headline.txt" 2>"$work/err.txt"; rc=$?
ok "paper-tables runs (exit $rc: $(head -c 300 "$work/err.txt"))" '[ $rc -eq 0 ]'
/usr/bin/python3 "$SRC/tools/paper-tables" --hevsim "$HEVSIM" --method cycle_by_cycle >"$work/cbc.txt" 2>"$work/err2.txt"; rc=$?
ok "paper-tables --method cycle_by_cycle runs (exit $rc: $(head -c 300 "$work/err2.txt"))" '[ $rc -eq 0 ]'
for s in eec_3lap_rule_based eec_3lap_dp_cs eec_3lap_ecms_cs eec_1lap_cs_dp eec_1lap_cs_dp_obd eec_1lap_cs_ecms \
  eec_1lap_cs_ecms_obd eec_1lap_cs_rule_based eec_1lap_cs_rule_based_obd eec_1lap_cs_dp_measured \
  eec_j1711_rule_based eec_j1711_dp eec_j1711_ecms; do
  "$HEVSIM" run "$SRC/scenarios/paper/$s.yaml" --out "$work/$s" -q; rc=$?
  ok "$s runs" '[ $rc -eq 0 ]'
done
/usr/bin/python3 - "$work" <<'PY'; rc=$?
import json, os, re, sys
w = sys.argv[1]
S = {d: json.load(open(os.path.join(w, d, "summary.json"))) for d in os.listdir(w) if os.path.isdir(os.path.join(w, d))}
bad = []
def check(what, ok):
    if not ok: bad.append(what)
def rows(text):
    """Markdown table rows as lists of cells, keyed by their first cell."""
    return {c[0]: c for c in ([x.strip() for x in l.strip().strip("|").split("|")] for l in text.splitlines() if l.startswith("| "))}
def near(cell, v, dec):
    return cell != "-" and abs(float(cell) - v) <= 0.5 * 10 ** -dec + 1e-9 * abs(v)
def pct(x, y):
    return 100 * (y / x - 1)
for name, fname in [("headline", "headline.txt"), ("cycle_by_cycle", "cbc.txt")]:
    text = open(os.path.join(w, fname)).read()
    t3 = text.split("Table 3 (")[1].split("Table 3, the other")[0]
    r = rows(t3)
    runs = [S["eec_3lap_rule_based"], S["eec_3lap_dp_cs"], S["eec_3lap_ecms_cs"]]
    ec = [s["ec"] if name == "headline" else s["ec"]["cycle_by_cycle"] for s in runs]
    for label, k in [("UF-weighted total EC", "uf_weighted_total_wh_per_km"), ("CS fuel EC (SOC-corrected)", "cs_fuel_corrected_wh_per_km"),
                     ("CD distance", "cd_range_km")]:
        for col, e in zip([3, 5, 6], ec):
            check(f"{name} Table 3 {label} col {col}: {r[label][col]} vs {e[k]}", (r[label][col] == "-") if e[k] is None else near(r[label][col], e[k], 2))
    for label, path, dec in [("fuel energy", ("energy", "fuel_kwh"), 3), ("gen-set starts", ("powertrain", "genset", "starts"), 0),
                             ("trace miss", ("energy", "trace_miss_kwh"), 3), ("final SOC", ("soc", "final_pct"), 2)]:
        for col, s in zip([3, 5, 6], runs):
            v = s
            for p in path: v = v[p]
            check(f"{name} Table 3 {label} col {col}: {r[label][col]} vs {v}", near(r[label][col], v, dec))
    m = re.search(r"DP vs rule-based: UF-weighted total paper -7.2 %, hevsim ([-+][0-9.]+|-(?=;))", text)
    tot = [e["uf_weighted_total_wh_per_km"] for e in ec]
    check(f"{name}: DP vs rule-based printed", m is not None)
    if m:
        check(f"{name}: DP vs rule-based {m.group(1)}", m.group(1) == "-" if None in tot[:2] else abs(float(m.group(1)) - pct(tot[0], tot[1])) <= 0.005)
    # A null cycle_by_cycle figure comes with the run's own status.
    for s, who in zip(runs, ["rule-based", "DP", "ECMS"]):
        c = s["ec"]["cycle_by_cycle"]
        said = f"- {who}: cycle_by_cycle UF-weighted figures null, status {c['status']}" in text
        check(f"{name}: {who} cycle_by_cycle null explained ({c['status']})", said == (c["uf_weighted_total_wh_per_km"] is None))
    # Table 3 by the J1711 procedure: its columns are the procedure runs' ec, beside the trip-level reading.
    tj = rows(text.split("Table 3 by the SAE J1711 procedure")[1].split("Table 4 (")[0])
    jr = [S["eec_j1711_rule_based"], S["eec_j1711_dp"], S["eec_j1711_ecms"]]
    for label, k in [("UF-weighted total EC", "uf_weighted_total_wh_per_km"), ("UF-weighted fuel EC", "uf_weighted_fuel_wh_per_km"),
                     ("CD distance (J1711: D_n)", "cd_range_km"), ("CS fuel EC (SOC-corrected)", "cs_fuel_corrected_wh_per_km")]:
        for col, s in zip([4, 7, 9], jr):
            check(f"{name} J1711 {label} col {col}: {tj[label][col]} vs {s['ec'][k]}", near(tj[label][col], s["ec"][k], 2))
        for col, s in zip([3, 6, 8], runs):
            check(f"{name} trip-level {label} col {col}", near(tj[label][col], s["ec"]["paper_trip_level"][k], 2))
    for s in jr:
        check(f"{name}: J1711 procedure status ok", s["ec"]["cycle_by_cycle"]["status"] == "ok" and s["ec"]["uf_weighted_total_wh_per_km"] is not None)
    t4 = rows(text.split("Table 4 (")[1])
    for strat in ["dp", "ecms", "rule_based"]:
        a0, a1 = S[f"eec_1lap_cs_{strat}"], S[f"eec_1lap_cs_{strat}_obd"]
        e0 = a0["ec"] if name == "headline" else a0["ec"]["cycle_by_cycle"]
        e1 = a1["ec"] if name == "headline" else a1["ec"]["cycle_by_cycle"]
        row = t4[f"hevsim {strat}"]
        check(f"{name} Table 4 {strat} raw", near(row[1], e0["cs_fuel_wh_per_km"], 2) and near(row[2], e1["cs_fuel_wh_per_km"], 2))
        check(f"{name} Table 4 {strat} change", near(row[3].replace(" %", ""), pct(e0["cs_fuel_wh_per_km"], e1["cs_fuel_wh_per_km"]), 2))
        check(f"{name} Table 4 {strat} corrected change",
              near(row[6].replace(" %", ""), pct(e0["cs_fuel_corrected_wh_per_km"], e1["cs_fuel_corrected_wh_per_km"]), 2))
        check(f"{name} Table 4 {strat} OBD events", row[7].split()[0] == str(a1["obd"]["events"]))
    same = all(s["ec"]["paper_trip_level"][k] == s["ec"]["cycle_by_cycle"][k] for n, s in S.items() if n.startswith("eec_1lap")
               for k in ["cs_fuel_wh_per_km", "cs_fuel_corrected_wh_per_km"])
    check(f"{name}: Table 4 methods equal said iff equal", ("the other method: equal on all" in text) == same)
for b in bad: print("FAIL", b)
sys.exit(1 if bad else 0)
PY
ok "printed figures equal the runs' summaries" '[ $rc -eq 0 ]'
finish

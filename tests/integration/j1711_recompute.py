#!/usr/bin/env python3
"""Recomputes every figure of summary.json's "ec" section from the run's own files.

    /usr/bin/python3 tests/integration/j1711_recompute.py RUN_DIR...

Each RUN_DIR holds what `hevsim run` wrote: timeseries.csv, summary.json, scenario.resolved.yaml.
Nothing of hevsim is imported or called. The arithmetic is written here from the definitions:
SAE J1711 cycle by cycle as its public descriptions state it (FASTSim simdrivelabel.py's
UF_i = UF(D_i) - UF(D_i-1); J1711-2010's CS NEC tolerance of 1 % of fuel energy per SAE paper
2026-01-0422), the paper's eq. (17) read trip-level, and the SAE J2841 utility factor with the
coefficients EPA OMEGA quotes (data/components/sae_j2841_uf.yaml). Definitions of each key:
docs/battery_strategy_ec.md. Every leaf of summary["ec"] must be matched by a recomputed value
(numbers to 1e-9 relative), and no recomputed key may be missing from the summary.
"""
import csv
import json
import math
import os
import sys

import yaml

KM_PER_MILE = 1.609344
# SAE J2841 (SEP2010) Table 2 fits, as quoted by EPA OMEGA utility_factors.py (FUF, labelUF):
# UF(d) = 1 - exp(-sum_i c_i (d/ND)^i), d/ND capped at 2 as OMEGA does.
J2841 = {
    "fuf": (399.0, [10.52, -7.282, -26.37, 79.08, -77.36, 26.07]),
    "mdiuf": (400.0, [13.1, -18.7, 5.22, 8.15, 3.53, -1.34, -4.01, -3.90, -1.15, 3.88]),
}
REL, ABS = 1e-9, 1e-12


def uf(curve, miles):
    if miles <= 0:
        return 0.0
    nd, c = J2841[curve]
    x = min(2.0, miles / nd)
    return 1.0 - math.exp(-sum(ci * x ** (i + 1) for i, ci in enumerate(c)))


def per_km(kwh, km):
    return kwh * 1000.0 / km if km > 0 else None


class Rows:
    """The time series, one list per column."""

    def __init__(self, path):
        with open(path, newline="") as f:
            r = csv.reader(f)
            self.names = next(r)
            cols = [[] for _ in self.names]
            for row in r:
                for i, v in enumerate(row):
                    cols[i].append(float(v))
        self.col = dict(zip(self.names, cols))
        self.n = len(cols[0])


def sums(ts, dt, a, b):
    """Energies over intervals [a, b): chemical battery energy out = terminal + R I^2 loss."""
    h = dt / 3600.0
    s = dict(m=0.0, fuel=0.0, dc=0.0, chem=0.0, wheel=0.0, cs=False)
    v, f, p, loss, mode = (ts.col[k] for k in ("speed_mps", "fuel_kw", "battery_kw", "battery_loss_kw", "mode_cs"))
    w = ts.col.get("wheel_power_kw")
    for k in range(a, b):
        s["m"] += v[k] * dt
        s["fuel"] += f[k] * h
        s["dc"] += p[k] * h
        s["chem"] += (p[k] + loss[k]) * h
        if w is not None:
            s["wheel"] += max(w[k], 0.0) * h
        s["cs"] = s["cs"] or mode[k] != 0
    s["km"] = s["m"] / 1000.0
    return s


def efficiency(ts, rep):
    """Energy-to-fuel efficiency of the SOC correction, and where it came from."""
    if rep["soc_correction_efficiency"] > 0:
        return rep["soc_correction_efficiency"], "parameter soc_correction_efficiency"
    g = ts.col.get("genset_elec_kw")
    if g is None:
        raise AssertionError("run has no genset_elec_kw column and no soc_correction_efficiency")
    f = ts.col["fuel_kw"]
    gen = sum(g[k] for k in range(ts.n) if f[k] > 0)
    fuel = sum(f[k] for k in range(ts.n) if f[k] > 0)
    assert fuel > 0 and gen > 0
    return gen / fuel, "genset_elec_kw / fuel_kw over the run's intervals with fuel"


def weighted(out, have_cs, fuel_cd, ac_cd, ufv, cs_fuel):
    if not have_cs:
        out.update(uf_weighted_fuel_wh_per_km=None, uf_weighted_ac_wh_per_km=None, uf_weighted_total_wh_per_km=None)
        return
    fuel = fuel_cd + cs_fuel * (1.0 - ufv)  # eq. (17); CS electricity is zero after the correction
    out.update(uf_weighted_fuel_wh_per_km=fuel, uf_weighted_ac_wh_per_km=ac_cd, uf_weighted_total_wh_per_km=fuel + ac_cd)


def trip_level(ts, dt, rep, soc0):
    """Paper eq. (17) read trip-level: CD/CS by mode_cs, one UF at the CD distance."""
    mode = ts.col["mode_cs"]
    cd_idx = [k for k in range(ts.n) if mode[k] == 0]
    cs_idx = [k for k in range(ts.n) if mode[k] != 0]
    cd, cs = (sum_over(ts, dt, idx) for idx in (cd_idx, cs_idx))
    eta_ch = rep["charger_efficiency"]
    u = uf(rep["uf_curve"], cd["km"] / KM_PER_MILE)
    reached = bool(cs_idx)
    soc = ts.col["soc_pct"]
    o = dict(cd_range_km=cd["km"], cd_range_mi=cd["km"] / KM_PER_MILE, utility_factor=u, cd_fuel_kwh=cd["fuel"],
             cd_battery_dc_kwh=cd["dc"], cd_battery_chemical_kwh=cd["chem"],
             cd_fuel_wh_per_km=per_km(cd["fuel"], cd["km"]), cd_dc_wh_per_km=per_km(cd["dc"], cd["km"]),
             cd_ac_wh_per_km=per_km(cd["chem"] / eta_ch, cd["km"]), cs_reached=reached, cs_distance_km=cs["km"],
             cs_entry_soc_pct=(soc0 if cs_idx[0] == 0 else soc[cs_idx[0] - 1]) if reached else None,
             cs_final_soc_pct=soc[-1] if reached else None, cs_fuel_kwh=cs["fuel"], cs_battery_dc_kwh=cs["dc"],
             cs_battery_chemical_kwh=cs["chem"], cs_fuel_wh_per_km=per_km(cs["fuel"], cs["km"]))
    have_cs = reached and cs["km"] > 0
    corr = None
    if have_cs:
        eta, src = efficiency(ts, rep)
        corr = cs["fuel"] + cs["chem"] / eta
        o.update(soc_correction_efficiency=eta, soc_correction_efficiency_source=src, cs_fuel_corrected_kwh=corr)
    else:
        o.update(soc_correction_efficiency=None, soc_correction_efficiency_source=None, cs_fuel_corrected_kwh=None)
    o["cs_fuel_corrected_wh_per_km"] = per_km(corr, cs["km"]) if have_cs else None
    cd_f = cd["fuel"] * 1000.0 / cd["km"] if cd["km"] > 0 else 0.0
    cd_a = cd["chem"] / eta_ch * 1000.0 / cd["km"] if cd["km"] > 0 else 0.0
    weighted(o, have_cs, cd_f * u, cd_a * u, u, corr * 1000.0 / cs["km"] if have_cs else 0.0)
    return o


def sum_over(ts, dt, idx):
    s = dict(m=0.0, fuel=0.0, dc=0.0, chem=0.0)
    h = dt / 3600.0
    for k in idx:
        s["m"] += ts.col["speed_mps"][k] * dt
        s["fuel"] += ts.col["fuel_kw"][k] * h
        s["dc"] += ts.col["battery_kw"][k] * h
        s["chem"] += (ts.col["battery_kw"][k] + ts.col["battery_loss_kw"][k]) * h
    s["km"] = s["m"] / 1000.0
    return s


def cycles_of(ts, summary, rep):
    """Test cycles as (label, first, end) interval ranges: the trace's parts, or the whole trip."""
    parts = summary["cycle"].get("parts") or []
    if rep["cycles_from"] == "whole_trip" or not parts:
        return [("whole trip", 0, ts.n)]
    t = ts.col["time_s"]
    firsts = [(p["label"], t.index(p["start_s"])) for p in parts]
    if firsts[0][1] > 0:
        firsts.insert(0, ("before " + firsts[0][0], 0))
    out = []
    for i, (label, a) in enumerate(firsts):
        b = firsts[i + 1][1] if i + 1 < len(firsts) else ts.n
        if b > a:
            out.append((label, a, b))
    return out


def cycle_by_cycle(ts, dt, rep, summary):
    """SAE J1711: CD cycles weighted by UF_i = UF(D_i) - UF(D_i-1), the CS test by 1 - UF(D_n)."""
    eta_ch, curve = rep["charger_efficiency"], rep["uf_curve"]
    cyc = cycles_of(ts, summary, rep)
    rows, ss, first_cs = [], [], None
    for i, (label, a, b) in enumerate(cyc):
        s = sums(ts, dt, a, b)
        ss.append(s)
        nec = -s["chem"]
        basis, ref = ("fuel", s["fuel"]) if s["fuel"] > 0 else (("tractive", s["wheel"]) if s["wheel"] > 0 else ("none", s["wheel"]))
        pct = 100.0 * nec / ref if ref > 0 else None
        if pct is not None and abs(pct) <= rep["cd_end_nec_pct"] and first_cs is None:
            first_cs = i
        rows.append(dict(cycle=i + 1, label=label, first_interval=a, intervals=b - a, distance_km=s["km"],
                         fuel_kwh=s["fuel"], battery_dc_kwh=s["dc"], battery_chemical_kwh=s["chem"],
                         ac_kwh=s["chem"] / eta_ch, fuel_wh_per_km=per_km(s["fuel"], s["km"]),
                         dc_wh_per_km=per_km(s["dc"], s["km"]), ac_wh_per_km=per_km(s["chem"] / eta_ch, s["km"]),
                         nec_kwh=nec, nec_basis=basis, nec_basis_kwh=ref, nec_pct=pct))
    n_cd = len(cyc) if first_cs is None else first_cs
    transition = n_cd > 0 and (n_cd < len(cyc) or ss[n_cd - 1]["cs"])
    d = prev = wf = wdc = wac = 0.0
    for i, r in enumerate(rows):
        d += ss[i]["km"]
        r["cumulative_distance_km"] = d
        if i < n_cd:
            u_i = uf(curve, d / KM_PER_MILE) - prev
            prev = uf(curve, d / KM_PER_MILE)
            r["phase"] = "transition" if transition and i == n_cd - 1 else "cd"
            r["uf_weight"] = u_i
            if ss[i]["km"] > 0:
                wf += u_i * ss[i]["fuel"] * 1000.0 / ss[i]["km"]
                wdc += u_i * ss[i]["dc"] * 1000.0 / ss[i]["km"]
                wac += u_i * ss[i]["chem"] / eta_ch * 1000.0 / ss[i]["km"]
        else:
            r["phase"], r["uf_weight"] = "cs", None
    dn = sum(s["km"] for s in ss[:n_cd])
    un = uf(curve, dn / KM_PER_MILE)
    o = dict(cd_end_nec_pct=rep["cd_end_nec_pct"], cs_nec_tolerance_pct=rep["cs_nec_tolerance_pct"], cycles=rows,
             cd_cycles=n_cd, transition_cycle=n_cd if transition else None, cd_range_km=dn, cd_range_mi=dn / KM_PER_MILE,
             utility_factor=un, cd_fuel_wh_per_km=wf / un if un > 0 else None,
             cd_dc_wh_per_km=wdc / un if un > 0 else None, cd_ac_wh_per_km=wac / un if un > 0 else None)
    # The CS test: the trip's cycles from the first CS cycle on (hevsim runs no separate CS test yet).
    if first_cs is not None:
        cs = sums(ts, dt, cyc[first_cs][1], ts.n)
        test = dict(source="same_trip", cycles=len(cyc) - first_cs)
    else:
        cs = dict(km=0.0, fuel=0.0, dc=0.0, chem=0.0)
        test = dict(source="none", cycles=0)
    have = first_cs is not None and cs["km"] > 0
    nec_pct = -100.0 * cs["chem"] / cs["fuel"] if cs["fuel"] > 0 else None
    balanced = nec_pct is not None and abs(nec_pct) <= rep["cs_nec_tolerance_pct"]
    test.update(distance_km=cs["km"], fuel_kwh=cs["fuel"], battery_dc_kwh=cs["dc"], battery_chemical_kwh=cs["chem"],
                nec_kwh=-cs["chem"], nec_pct=nec_pct, nec_within_tolerance=balanced)
    corr_wpk = 0.0
    if have:
        eta, src = efficiency(ts, rep)
        corr = cs["fuel"] + cs["chem"] / eta
        corr_wpk = corr * 1000.0 / cs["km"]
        test.update(soc_correction_efficiency=eta, soc_correction_efficiency_source=src, fuel_corrected_kwh=corr)
    else:
        test.update(soc_correction_efficiency=None, soc_correction_efficiency_source=None, fuel_corrected_kwh=None)
    status = "ok" if have and balanced else ("cs_test_not_charge_balanced" if have else "no_cs_test")
    o.update(cs_test=test, status=status, cs_distance_km=cs["km"] if have else None,
             cs_fuel_wh_per_km=per_km(cs["fuel"], cs["km"]) if have else None,
             cs_fuel_corrected_wh_per_km=corr_wpk if have else None)
    weighted(o, status == "ok", wf, wac, un, corr_wpk)
    o["cycles_from"] = rep["cycles_from"]
    return o, cyc


HEADLINE = ["cd_range_km", "cd_range_mi", "utility_factor", "cd_fuel_wh_per_km", "cd_dc_wh_per_km", "cd_ac_wh_per_km",
            "cs_distance_km", "cs_fuel_wh_per_km", "cs_fuel_corrected_wh_per_km", "uf_weighted_fuel_wh_per_km",
            "uf_weighted_ac_wh_per_km", "uf_weighted_total_wh_per_km"]


def expected_ec(run):
    summary = json.load(open(os.path.join(run, "summary.json")))
    resolved = yaml.safe_load(open(os.path.join(run, "scenario.resolved.yaml")))
    ts = Rows(os.path.join(run, "timeseries.csv"))
    reps = [r for r in resolved.get("reports", []) if r["type"] == "report.sae_j1711"]
    assert len(reps) == 1, "one report.sae_j1711 section expected"
    rep, dt = reps[0], float(resolved["simulation"]["time_step_s"])
    soc0 = float(resolved["battery"]["initial_soc_pct"])
    trip = trip_level(ts, dt, rep, soc0)
    cbc, cyc = cycle_by_cycle(ts, dt, rep, summary)
    g = ts.col.get("genset_elec_kw")
    f = ts.col["fuel_kw"]
    gen = sum(g[k] for k in range(ts.n) if f[k] > 0) if g else 0.0
    fuel = sum(x for x in f if x > 0)
    e = dict(method=rep["method"], charger_efficiency=rep["charger_efficiency"], uf_curve=rep["uf_curve"],
             uf_nd_mi=J2841[rep["uf_curve"]][0], genset_average_efficiency=gen / fuel if g and fuel > 0 and gen > 0 else None,
             distance_km=sum(v * dt for v in ts.col["speed_mps"]) / 1000.0)
    chosen = trip if rep["method"] == "paper_trip_level" else cbc
    e.update({k: chosen[k] for k in HEADLINE})
    e["paper_trip_level"], e["cycle_by_cycle"] = trip, cbc
    # Eq. (8) check of the chemical-energy definition: -dSOC/100 C per cycle.
    cap, soc = float(resolved["battery"]["capacity_kwh"]), ts.col["soc_pct"]
    for (label, a, b), row in zip(cyc, cbc["cycles"]):
        s_a = soc0 if a == 0 else soc[a - 1]
        by_soc = -(soc[b - 1] - s_a) / 100.0 * cap
        assert abs(by_soc - row["battery_chemical_kwh"]) < 1e-9 * max(1.0, abs(by_soc)), (label, by_soc, row)
    return e, summary["ec"]


def compare(exp, got, path, bad, seen):
    if isinstance(exp, dict):
        if not isinstance(got, dict):
            bad.append(f"{path}: expected an object, got {got!r}")
            return
        for k in set(exp) | set(got):
            if k not in got:
                bad.append(f"{path}.{k}: missing from summary.json (expected {exp[k]!r})")
            elif k not in exp:
                bad.append(f"{path}.{k}: in summary.json but not recomputed here (got {got[k]!r})")
            else:
                compare(exp[k], got[k], f"{path}.{k}", bad, seen)
    elif isinstance(exp, list):
        if not isinstance(got, list) or len(got) != len(exp):
            bad.append(f"{path}: expected {len(exp)} elements, got {got!r}")
            return
        for i, (a, b) in enumerate(zip(exp, got)):
            compare(a, b, f"{path}[{i}]", bad, seen)
    else:
        seen.append(path)
        if isinstance(exp, bool) or exp is None or isinstance(exp, str):
            ok = type(exp) is type(got) and exp == got
        else:
            ok = isinstance(got, (int, float)) and not isinstance(got, bool) and math.isclose(exp, got, rel_tol=REL, abs_tol=ABS)
        if not ok:
            bad.append(f"{path}: expected {exp!r}, got {got!r}")


def main(runs):
    fail = 0
    for run in runs:
        exp, got = expected_ec(run)
        bad, seen = [], []
        compare(exp, got, "ec", bad, seen)
        name = os.path.basename(os.path.normpath(run))
        for b in bad:
            print(f"FAIL {name}: {b}")
        print(f"{'FAIL' if bad else 'ok'} {name}: {len(seen)} ec figures recomputed, {len(bad)} differ")
        fail += bool(bad)
    return 1 if fail else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

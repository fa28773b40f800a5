#!/usr/bin/env python3
"""A parameter sweep from Python: the rule-based gen-set operating point of the paper's 3-lap run
(scenarios/paper/eec_3lap_rule_based.yaml), run in threads (hevsim releases the GIL), with a
matplotlib figure of fuel, SOC-corrected CS fuel and the lowest CS SOC against the point.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/sweep.py --out out/sweep.png
"""
import argparse
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import hevsim

SRC = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default=os.path.join(SRC, "scenarios", "paper", "eec_3lap_rule_based.yaml"))
    ap.add_argument("--points", default="20,21,22,23,24,25,26,27", help="operating points, kW")
    ap.add_argument("--out", default="out/sweep.png", help="figure file (PNG)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    a = ap.parse_args()
    points = [float(p) for p in a.points.split(",")]

    def one(kw):
        r = hevsim.run(a.scenario, set={"strategy.operating_point_kw": kw})
        cs = r["mode_cs"] == 1
        return {"kw": kw, "fuel_kwh": r.summary["energy"]["fuel_kwh"],
                "cs_corrected_wh_per_km": r.summary["ec"]["cs_fuel_corrected_wh_per_km"],
                "min_cs_soc_pct": float(r["soc_pct"][cs].min()) if cs.any() else float("nan"),
                "soc": r["soc_pct"], "t": r["time_s"]}

    with ThreadPoolExecutor(a.jobs) as pool:
        rows = list(pool.map(one, points))
    print(f"{'point kW':>9} {'fuel kWh':>9} {'CS fuel corr. Wh/km':>20} {'lowest CS SOC %':>16}")
    for r in rows:
        print(f"{r['kw']:9.1f} {r['fuel_kwh']:9.3f} {r['cs_corrected_wh_per_km']:20.2f} {r['min_cs_soc_pct']:16.2f}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    kw = np.array([r["kw"] for r in rows])
    ax1.plot(kw, [r["cs_corrected_wh_per_km"] for r in rows], "o-", label="CS fuel, SOC-corrected")
    ax1.set_xlabel("rule-based operating point (kW)")
    ax1.set_ylabel("Wh/km")
    ax1b = ax1.twinx()
    ax1b.plot(kw, [r["min_cs_soc_pct"] for r in rows], "s--", color="tab:red", label="lowest CS SOC")
    ax1b.axhline(12, color="tab:red", lw=0.8, ls=":")
    ax1b.set_ylabel("lowest SOC in CS (%)", color="tab:red")
    ax1.set_title("Operating-point sweep")
    for r in rows[:: max(1, len(rows) // 4)]:
        ax2.plot(r["t"] / 60, r["soc"], lw=0.8, label=f"{r['kw']:g} kW")
    ax2.axhspan(12, 17, color="0.9")
    ax2.set_xlabel("time (min)")
    ax2.set_ylabel("SOC (%)")
    ax2.legend()
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    fig.savefig(a.out, dpi=110)
    print("wrote", a.out)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""docs/sdp.md's table from the results.csv of scenarios/matrix/sdp.yaml: the SOC-corrected fuel
(ec.paper_trip_level.cs_fuel_corrected_kwh) of each strategy per vehicle and cycle, SDP against
the DP, the share of the rule-based-to-DP gap SDP closes, and their means over the training and
the held-out cycles.   python3 bench/sdp_table.py out/sdp/matrix/results.csv"""
import csv
import sys

TRAINING = ["udds", "hwfet"]          # with the 10-15 mode, which the matrix does not run
HELD_OUT = ["us06", "la92", "nycc", "sc03"]
STRATEGIES = ["rule_based", "ecms", "dp", "sdp"]
METRIC = "ec.paper_trip_level.cs_fuel_corrected_kwh"


def load(path):
    fuel = {}
    for r in csv.DictReader(open(path)):
        over = dict(kv.split("=", 1) for kv in r["overrides"].split(";"))
        vehicle, strategy = over["base"].rsplit("/", 1)[-1].removesuffix(".yaml").split("_cs_")
        fuel[(vehicle, strategy, over["cycle.name"])] = float(r[METRIC]) if r["status"] == "ok" else None
    return fuel


def main():
    fuel = load(sys.argv[1])
    print("| vehicle | cycles | cycle | rule-based | ECMS | DP | SDP | SDP vs DP | gap closed |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|")
    for vehicle in ["paper", "parallel"]:
        for group, cycles in (("training", TRAINING), ("held-out", HELD_OUT)):
            over, closed = [], []
            for c in cycles:
                v = {s: fuel.get((vehicle, s, c)) for s in STRATEGIES}
                cells = [f"{v[s]:.3f}" if v[s] is not None else "n/a" for s in STRATEGIES]
                vs = gap = "n/a"
                if v["dp"] is not None and v["sdp"] is not None:
                    over.append(v["sdp"] / v["dp"] - 1)
                    vs = f"{100 * over[-1]:+.1f} %"
                    if v["rule_based"] is not None and v["rule_based"] != v["dp"]:
                        closed.append((v["rule_based"] - v["sdp"]) / (v["rule_based"] - v["dp"]))
                        gap = f"{100 * closed[-1]:.0f} %"
                print(f"| {vehicle} | {group} | {c} | " + " | ".join(cells) + f" | {vs} | {gap} |")
            if over:
                print(f"| {vehicle} | {group} | **mean** ({len(over)} cycles) | | | | | "
                      f"**{100 * sum(over) / len(over):+.1f} %** | **{100 * sum(closed) / len(closed):.0f} %** |")


if __name__ == "__main__":
    main()

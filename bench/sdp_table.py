#!/usr/bin/env python3
"""docs/sdp.md's table from the results.csv of scenarios/matrix/sdp.yaml: the SOC-corrected fuel
(ec.paper_trip_level.cs_fuel_corrected_kwh) of each strategy per vehicle and cycle, SDP against
the DP, the share of the rule-based-to-DP gap SDP closes, and their means over the training and
the held-out cycles.   python3 bench/sdp_table.py out/sdp/matrix/results.csv"""
import csv
import sys

TRAINING = ["udds", "hwfet"]          # with the 10-15 mode, which the matrix does not run
HELD_OUT = ["us06", "la92", "nycc", "sc03"]
STRATEGIES = ["rule_based", "ecms", "dp", "sdp", "sdplookahead"]
SDPS = ["sdp", "sdplookahead"]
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
    print("| vehicle | cycles | cycle | rule-based | ECMS | DP | SDP | SDP lookahead | SDP vs DP | gap closed "
          "| lookahead vs DP | gap closed |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for vehicle in ["paper", "parallel"]:
        for group, cycles in (("training", TRAINING), ("held-out", HELD_OUT)):
            over = {s: [] for s in SDPS}
            closed = {s: [] for s in SDPS}
            for c in cycles:
                v = {s: fuel.get((vehicle, s, c)) for s in STRATEGIES}
                cells = [f"{v[s]:.3f}" if v[s] is not None else "n/a" for s in STRATEGIES]
                for s in SDPS:
                    vs = gap = "n/a"
                    if v["dp"] is not None and v[s] is not None:
                        over[s].append(v[s] / v["dp"] - 1)
                        vs = f"{100 * over[s][-1]:+.1f} %"
                        if v["rule_based"] is not None and v["rule_based"] != v["dp"]:
                            closed[s].append((v["rule_based"] - v[s]) / (v["rule_based"] - v["dp"]))
                            gap = f"{100 * closed[s][-1]:.0f} %"
                    cells += [vs, gap]
                print(f"| {vehicle} | {group} | {c} | " + " | ".join(cells) + " |")
            if over["sdp"]:
                means = []
                for s in SDPS:
                    means += [f"**{100 * sum(over[s]) / len(over[s]):+.1f} %**",
                              f"**{100 * sum(closed[s]) / len(closed[s]):.0f} %**"]
                print(f"| {vehicle} | {group} | **mean** ({len(over['sdp'])} cycles) | | | | | | " + " | ".join(means) + " |")


if __name__ == "__main__":
    main()

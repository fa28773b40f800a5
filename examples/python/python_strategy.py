#!/usr/bin/env python3
"""A strategy written in Python: an equivalent-consumption minimisation (ECMS) that asks the
plan's powertrain what each candidate control would do (plan.powertrain.evaluate) and picks the
least fuel + s x battery energy, s adapted to the SOC. Compared with the C++ rule-based, ECMS and
DP strategies on the paper's one-lap CS cycle.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/python_strategy.py
"""
import argparse
import os
import time

import hevsim

SRC = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
PAPER = os.path.join(SRC, "scenarios", "paper")


class PyEcms(hevsim.Strategy):
    """cost(u) = fuel_kw(u) + s * battery_kw(u), s = s0 + kp * (target - SOC) (kW fuel per kW electric).

    Each candidate is costed in the mode it runs in once started (powertrain.running_mode): from
    "off", a start's warm-up interval burns fuel for nothing, and a myopic comparison would never
    start the gen-set.
    """

    def __init__(self, s0=3.8, kp=1.0, target_soc_pct=14.0):
        self.s0, self.kp, self.target = s0, kp, target_soc_pct

    def check(self, plan):
        if plan.control_names != ["genset_cmd_kw"]:
            raise hevsim.ConfigError([hevsim.Diagnostic("", None, None, "type", "PyEcms commands a series gen-set (genset_cmd_kw)")])

    def prepare(self, plan):
        self.pt = plan.powertrain
        self.candidates = [[c] for c in plan.controls[0].candidates]
        self.pt.plan_controls(self.candidates)  # planners announce the controls they will evaluate
        self.running = [self.pt.running_mode(c) for c in self.candidates]
        self.decisions = 0

    def decide(self, inp):
        s = self.s0 + self.kp * (self.target - inp.soc_pct)
        best, best_cost = self.candidates[0], float("inf")
        for c, m in zip(self.candidates, self.running):
            f = self.pt.evaluate(inp.step, m, c)
            if not f.feasible:
                continue
            cost = f.fuel_kw + s * f.battery_kw
            if cost < best_cost:
                best, best_cost = c, cost
        self.decisions += 1
        return hevsim.Output(best, 1)

    def summary(self):
        return {"s0": self.s0, "kp": self.kp, "decisions": self.decisions}


def report(label, r, seconds):
    ec = r.summary["ec"]
    print(f"{label:24s} fuel {r.summary['energy']['fuel_kwh']:7.3f} kWh  final SOC {r.summary['soc']['final_pct']:6.2f} %  "
          f"CS fuel {ec['cs_fuel_wh_per_km']:7.2f} Wh/km, SOC-corrected {ec['cs_fuel_corrected_wh_per_km']:7.2f}  ({seconds * 1e3:.0f} ms)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--s0", type=float, default=3.8, help="equivalence factor at the target SOC (about 1 / gen-set efficiency)")
    ap.add_argument("--kp", type=float, default=1.0, help="its change per %% of SOC below the target")
    a = ap.parse_args()
    hevsim.set_log_level(-1)
    base = os.path.join(PAPER, "eec_1lap_cs_ecms.yaml")
    t = time.perf_counter()
    r = hevsim.run(base, strategy=PyEcms(a.s0, a.kp))
    report("Python ECMS", r, time.perf_counter() - t)
    for name in ("eec_1lap_cs_rule_based", "eec_1lap_cs_ecms", "eec_1lap_cs_dp"):
        t = time.perf_counter()
        r = hevsim.run(os.path.join(PAPER, name + ".yaml"))
        report(name.replace("eec_1lap_cs_", "C++ "), r, time.perf_counter() - t)


if __name__ == "__main__":
    main()

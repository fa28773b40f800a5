#!/usr/bin/env python3
"""Python API overheads (docs/python.md). Run from the source tree after a build:

    PYTHONPATH=build/python /usr/bin/python3 bench/python_api.py [REPEATS]

1. hevsim.run vs the CLI (`hevsim run`, a new process each time: start, plugin loading,
   validation, run, outputs) on the E&EC analysis and the 3-lap rule-based run;
2. steps per second with a Python strategy (a constant, and the rule-based thermostat written in
   Python) against the C++ strategy.rule_based, and the per-step overhead;
3. steps per second of hevsim.env driven by a trivial policy.
Medians of REPEATS (default 20) runs; figures are this machine's, at the time of the run.
"""
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

t0 = time.perf_counter()
import hevsim  # noqa: E402
from hevsim.env import EnergyManagementEnv  # noqa: E402
import_s = time.perf_counter() - t0
hevsim.set_log_level(-1)

SRC = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
HEVSIM = os.environ.get("HEVSIM", os.path.join(SRC, "build", "bin", "hevsim"))
REPEATS = int(sys.argv[1]) if len(sys.argv) > 1 else 20
ANALYSIS = os.path.join(SRC, "scenarios", "paper", "eec_cycle_analysis.yaml")
RULE = os.path.join(SRC, "scenarios", "paper", "eec_3lap_rule_based.yaml")


def median_s(fn, n=REPEATS, warm=2):
    for _ in range(warm):
        fn()
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts), min(ts)


class Constant(hevsim.Strategy):
    def decide(self, inp):
        return 0.0


class Thermostat(hevsim.Strategy):
    """strategy.rule_based's rules (paper section 2.4) at the 3-lap scenario's settings."""

    def prepare(self, plan):
        self.cs = self.on = False
        self.last = -math.inf

    def decide(self, inp):
        t, soc = inp.time_s, inp.soc_pct
        if not self.cs and soc < 14.0:
            self.cs = True
        if self.cs:
            since = t - self.last
            if not self.on and soc < 14.0 and since >= 10.0:
                self.on, self.last = True, t
            elif self.on and soc >= 17.0 and since >= 10.0:
                self.on, self.last = False, t
        return hevsim.Output([27.0 if self.on else 0.0], 1 if self.cs else 0)


def main():
    print(f"import hevsim (loads {len(hevsim.plugins())} plugin types): {import_s * 1e3:.1f} ms")
    print(f"\n1. hevsim.run vs the CLI, median (min) of {REPEATS}")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "o")
        for path in (ANALYSIS, RULE):
            name = os.path.basename(path)
            cli = median_s(lambda: subprocess.run([HEVSIM, "run", path, "--out", out, "--force", "-q"], check=True))
            py = median_s(lambda: hevsim.run(path))
            py_out = median_s(lambda: hevsim.run(path, out=out, force=True))
            steps = hevsim.run(path).summary["scenario"]["intervals"]
            print(f"  {name} ({steps} intervals):")
            print(f"    hevsim run (process)         {cli[0] * 1e3:7.2f} ms ({cli[1] * 1e3:.2f})")
            print(f"    hevsim.run(path)             {py[0] * 1e3:7.2f} ms ({py[1] * 1e3:.2f})")
            print(f"    hevsim.run(path, out=DIR)    {py_out[0] * 1e3:7.2f} ms ({py_out[1] * 1e3:.2f})")

    print(f"\n2. Python strategies on {os.path.basename(RULE)}, whole hevsim.run, median of {REPEATS}")
    steps = hevsim.run(RULE).summary["scenario"]["intervals"]
    cpp = median_s(lambda: hevsim.run(RULE))[0]
    ref = hevsim.run(RULE).summary["energy"]
    assert hevsim.run(RULE, strategy=Thermostat()).summary["energy"] == ref  # same run
    print(f"  C++ strategy.rule_based       {cpp * 1e3:7.2f} ms")
    for label, make in (("Python constant (return 0.0)", Constant), ("Python thermostat", Thermostat)):
        t = median_s(lambda: hevsim.run(RULE, strategy=make()))[0]
        over = (t - cpp) / steps
        print(f"  {label:29s} {t * 1e3:7.2f} ms: {steps / t / 1e6:.2f} M steps/s, {over * 1e6:.2f} us per step over the C++ run")

    print("\n3. hevsim.env, trivial policy (always action 0), one episode of the 3-lap run")
    for period in (1.0, 10.0):
        env = EnergyManagementEnv(RULE, decision_period_s=period, discrete=True)

        def episode():
            env.reset()
            while True:
                _, _, term, trunc, _ = env.step(0)
                if term or trunc:
                    return

        t = median_s(episode, n=max(3, REPEATS // 4), warm=1)[0]
        decisions = math.ceil(env.intervals / env.steps_per_decision)
        print(f"  decision period {period:4.0f} s: {t * 1e3:7.2f} ms per episode, {env.intervals / t / 1e3:8.1f} k steps/s, "
              f"{decisions / t / 1e3:6.1f} k env.step()/s ({t / decisions * 1e6:.1f} us each)")


if __name__ == "__main__":
    main()

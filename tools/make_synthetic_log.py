#!/usr/bin/env python3
"""Writes data/measured/eec_synthetic_wheel_log.csv: a SYNTHETIC stand-in for the paper's E&EC test
log (the real one is not public). It is NOT a measurement.

Construction: the road-load wheel power of each 1 s interval of one E&EC lap (hevsim's
vehicle.road_load at test mass: timeseries.csv of `hevsim run scenarios/paper/eec_cycle_analysis.yaml`),
written as the interval's mean (a logger's average, vehicle.measured's `sample_meaning:
interval_mean`) and multiplied by 1.1585: the paper's measured 15.85 % excess wheel energy
(Table 2). Usage: make_synthetic_log.py RUN_DIR OUT_CSV
"""
import csv
import math
import sys

run, out = sys.argv[1], sys.argv[2]
rows = list(csv.DictReader(open(f"{run}/timeseries.csv")))
p = [float(r["wheel_power_kw"]) for r in rows]
n = len(p) + 1
# Sample speeds from the interval means: v_k + v_k+1 = 2 vbar_k, with v_0 = 0.
vbar = [float(r["speed_mps"]) for r in rows]
v = [0.0] * n
for k in range(n - 1):
    v[k + 1] = max(0.0, 2 * vbar[k] - v[k])
with open(out, "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["time_s", "speed_mps", "wheel_power_kw"])
    for j in range(n):
        pj = p[j] * 1.1585 if j < n - 1 else 0.0
        w.writerow([j, f"{v[j]:.6f}", f"{pj:.6f}"])

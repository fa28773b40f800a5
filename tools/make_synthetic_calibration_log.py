#!/usr/bin/env python3
"""Writes data/measured/SYNTHETIC_road_load_log_bmw330e.csv: a SYNTHETIC chassis-dynamometer log
(not a measurement) made from the road-load equation with known parameters, on which
`hevsim calibrate` must recover them (docs/calibration.md, data/measured/PROVENANCE.md).

Known parameters: the 2022 BMW 330e's EPA target coefficients (EPA test car list 2022) at its
equivalent test weight, and rotating_inertia_factor 1 (the dyno simulates the test weight):
  A = 45.000 lbf, B = 0.0750 lbf/mph, C = 0.01735 lbf/mph^2, m = 4250 lb = 1927.78 kg.
Trace: EPA UDDS then HWFET (data/cycles), 1 Hz. Row k holds the mean wheel power of the second
that starts at its time (vehicle.measured sample_meaning: interval_mean) with hevsim's
discretisation: v = (v_k + v_k+1)/2, a = v_k+1 - v_k, F = m a + A [v > 0] + B v + C v^2, P = F v,
plus Gaussian noise of 0.3 kW (seeded: the file is reproducible). Usage:
  /usr/bin/python3 tools/make_synthetic_calibration_log.py [OUT.csv]
"""
import os
import random
import sys

LBF = 4.4482216152605  # N
MPH = 0.44704          # m/s
A_N = 45.000 * LBF
B_N_PER_MPS = 0.0750 * LBF / MPH
C_N_PER_MPS2 = 0.01735 * LBF / MPH ** 2
MASS_KG = 4250 * 0.45359237
NOISE_KW = 0.3
SEED = 16

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def speeds(name):
    with open(os.path.join(root, "data", "cycles", name)) as f:
        next(f)
        return [float(line.split(",")[1]) for line in f if line.strip()]


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "data", "measured", "SYNTHETIC_road_load_log_bmw330e.csv")
    v = speeds("udds.csv") + speeds("hwfet.csv")[1:]
    rng = random.Random(SEED)
    rows = []
    for k in range(len(v)):
        if k + 1 < len(v):
            vm = 0.5 * (v[k] + v[k + 1])
            a = v[k + 1] - v[k]
            f = MASS_KG * a + (A_N if vm > 0 else 0.0) + B_N_PER_MPS * vm + C_N_PER_MPS2 * vm * vm
            p = f * vm / 1000.0 + (rng.gauss(0.0, NOISE_KW) if vm > 0 else 0.0)
        else:
            p = 0.0
        rows.append((k, v[k], p))
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        f.write("# SYNTHETIC log, not a measurement: made by tools/make_synthetic_calibration_log.py from the road-load\n"
                "# equation with A = 45.000 lbf, B = 0.0750 lbf/mph, C = 0.01735 lbf/mph^2 (2022 BMW 330e EPA targets),\n"
                "# m = 1927.78 kg, i = 1, UDDS + HWFET, noise 0.3 kW (seed 16). See data/measured/PROVENANCE.md.\n")
        f.write("time_s,speed_mps,wheel_power_kw\n")
        for t, s, p in rows:
            f.write("%d,%.6f,%.6f\n" % (t, s, p))
    os.replace(tmp, out)


if __name__ == "__main__":
    main()

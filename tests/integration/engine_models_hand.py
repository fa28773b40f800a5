"""Hand calculations for tests/integration/engine_models.sh (not a test itself).

`write DIR` writes a small conventional car and its cycles; `WHAT RUN... DIR` checks hevsim's
outputs against the documented equations computed here, independently of the code under test.
"""
import csv
import json
import math
import os
import sys

# The test car: one gear, constant full-load torque, FASTSim's power-fraction fuel.
M, A, B, C = 1500.0, 150.0, 2.0, 0.4  # kg; N, N/(m/s), N/(m/s)^2
G, ETA_G, R = 8.0, 0.9, 0.3           # overall ratio, gear efficiency, wheel radius m
W_IDLE, DRAG, TMAX = 80.0, 10.0, 500.0  # rad/s, N m, N m
FRAC, EFF = [0.0, 0.1, 0.3, 1.0], [0.10, 0.30, 0.36, 0.30]
PEAK, P_RATED, IDLE_FUEL, LHV = 0.35, 100.0, 2.0, 42.5
ACC, ETA_ALT = 0.5, 0.5  # accessories kW, alternator efficiency
# Thermal model defaults (engine_thermal.hpp): C, f, G0, T_open, dT, eps, offset, lag, e_min, ambient.
TH = dict(c=40.0, f=0.3, g=20.0, t_open=85.0, dt_open=5.0, eps=40.0, off=0.0, lag=12.0, emin=0.2, amb=22.0)
# Start-stop defaults (conventional.cpp): usable 12 V energy, recharge power, charge efficiency.
LV_USABLE_KJ, LV_RCH, LV_EFF = 0.1 * 3600, 0.5, 0.9
# The trace: 5 s stop, 0 -> 10 m/s in 5 s, 10 s at 10 m/s, 10 -> 0 in 5 s, 15 s stop.
SPEEDS = [0.0] * 5 + [2.0 * i for i in range(6)] + [10.0] * 9 + [10.0 - 2.0 * i for i in range(6)] + [0.0] * 15


def eta(p_kw):
    x = p_kw / P_RATED
    for i in range(len(FRAC) - 1):
        if x <= FRAC[i + 1]:
            e = EFF[i] + (x - FRAC[i]) / (FRAC[i + 1] - FRAC[i]) * (EFF[i + 1] - EFF[i])
            return e * PEAK / max(EFF)
    return EFF[-1] * PEAK / max(EFF)


def engine_fuel(w, te):
    """conventional.cpp engine_fuel: warm fuel for brake torque te at w, the idle floor at idle speed."""
    fuel = te * w / 1000.0 / eta(te * w / 1000.0) if te > 0 else 0.0
    return max(fuel, IDLE_FUEL) if w <= W_IDLE else fuel


def interval(v0, v1, other=ACC, rch=0.0, lockup=0.0, slip=0.0):
    """One interval of the documented conventional model: (fuel kW, brake kW, engine speed, clutch loss kW)."""
    v, a = 0.5 * (v0 + v1), v1 - v0
    f = M * a + (A if v > 0 else 0.0) + B * v + C * v * v
    tv, w = R * f, G * v / R
    tg = tv / G / ETA_G if tv > 0 else tv / G * ETA_G
    alt = (other + rch) / ETA_ALT
    unlocked = v < lockup
    if not w > 0 or (tg <= 0 and (w < W_IDLE or unlocked)):  # idle declutched
        te = alt * 1000.0 / W_IDLE
        return engine_fuel(W_IDLE, te), te * W_IDLE / 1000.0, W_IDLE, 0.0
    if tg > 0:
        we = max(w / (1.0 - slip) if unlocked else w, W_IDLE)
        te = min(tg + alt * 1000.0 / we, TMAX)
        return engine_fuel(we, te), te * we / 1000.0, we, tg * (we - w) / 1000.0
    brake = tg + DRAG + alt * 1000.0 / w
    te = brake if brake > 0 else 0.0
    return engine_fuel(w, te), te * w / 1000.0, w, 0.0


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def write(d):
    write_csv(f"{d}/trace.csv", ["time_s", "speed_mps"], [(i, v) for i, v in enumerate(SPEEDS)])
    write_csv(f"{d}/curves.csv", ["speed_rad_s", "max_torque_nm", "drag_torque_nm"],
              [(0, TMAX, DRAG), (1000, TMAX, DRAG)])
    write_csv(f"{d}/pf.csv", ["fc_pwr_out_frac", "fc_eff"], list(zip(FRAC, EFF)))
    car = f"""hevsim: 1
name: test_car
simulation: {{time_step_s: 1, accessory_load_kw: {ACC}}}
cycle: {{type: cycle.csv, file: trace.csv}}
vehicle: {{type: vehicle.road_load, mass_kg: {M}, coefficients: {{a_n: {A}, b_n_per_mps: {B}, c_n_per_mps2: {C}}}}}
powertrain:
  type: powertrain.conventional
  gear_ratios: [{G}]
  gear_efficiency: {ETA_G}
  wheel_radius_m: {R}
  alternator_efficiency: {ETA_ALT}
  engine:
    type: engine.curves
    file: curves.csv
    fuel_model: power_fraction
    power_fraction: {{file: pf.csv, peak_efficiency: {PEAK}, rated_power_kw: {P_RATED}}}
    idle_speed_rad_s: {W_IDLE}
    inertia_kg_m2: 0
    idle_fuel_kw: {IDLE_FUEL}
    fuel_lhv_mj_per_kg: {LHV}
"""
    open(f"{d}/car.yaml", "w").write(car)
    # Thermal section present only when a test sets it: --set creates powertrain.engine.thermal.
    ramp = [min(30.0, 0.5 * i) for i in range(61)] + [max(0.0, 30.0 - 0.5 * i) for i in range(1, 61)]
    write_csv(f"{d}/ramp.csv", ["time_s", "speed_mps"], [(i, v) for i, v in enumerate(ramp)])
    open(f"{d}/shift.yaml", "w").write(f"""hevsim: 1
extends: car.yaml
cycle: {{file: ramp.csv}}
powertrain: {{gear_ratios: [14.7, 8.48, 5.46, 4.08], upshift_shaft_speed_rad_s: 250, downshift_shaft_speed_rad_s: 120}}
""")
    src = os.environ["SRC"]
    open(f"{d}/clamps.yaml", "w").write(f"""hevsim: 1
extends: car.yaml
simulation: {{accessory_load_kw: 0}}
powertrain:
  engine:
    fuel_model: bsfc_map
    power_fraction: null
    bsfc_map: {{type: map.csv, file: {src}/data/components/engine_ci37_bsfc_g_per_kWh.csv, quantity: bsfc_g_per_kwh,
               out_of_range: clamp}}
    speed_unit: rpm   # the map's axis; the curves' speeds are read in rpm too (their curves are flat)
""")
    udds = list(csv.DictReader(open(f"{src}/data/cycles/udds.csv")))
    for g in range(1, 7):
        write_csv(f"{d}/udds_gear{g}.csv", ["time_s", "speed_mps", "gear"],
                  [(r["time_s"], r["speed_mps"], g) for r in udds])
        open(f"{d}/gear{g}.yaml", "w").write(f"""hevsim: 1
extends: {src}/scenarios/examples/conventional_udds.yaml
cycle: {{type: cycle.csv, file: udds_gear{g}.csv, gear_column: gear}}
powertrain: {{gear_source: cycle}}
""")
    open(f"{d}/dp.yaml", "w").write(f"""hevsim: 1
extends: {src}/scenarios/examples/conventional_udds.yaml
powertrain: {{gear_source: control}}
strategy: {{type: strategy.dp, decision_period_s: 1}}
""")
    open(f"{d}/ecms.yaml", "w").write(f"""hevsim: 1
extends: {src}/scenarios/examples/conventional_udds.yaml
powertrain: {{gear_source: control}}
strategy: {{type: strategy.ecms, decision_period_s: 1}}
""")


def series(d, run):
    rows = list(csv.DictReader(open(f"{d}/{run}/timeseries.csv")))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def summary(d, run):
    return json.load(open(f"{d}/{run}/summary.json"))


def close(a, b, rel=1e-9, absolute=1e-12):
    return abs(a - b) <= rel * max(abs(a), abs(b)) + absolute


def expect(cond, msg):
    if not cond:
        print("FAIL:", msg)
        sys.exit(1)


def check_fuel(d, run):
    s = series(d, run)
    for k in range(len(SPEEDS) - 1):
        f = interval(SPEEDS[k], SPEEDS[k + 1])[0]
        expect(close(s["fuel_kw"][k], f), f"interval {k}: fuel {s['fuel_kw'][k]} kW, by hand {f}")
    e = summary(d, run)["energy"]
    expect(abs(e["balance_residual_kwh"]) < 1e-12, f"balance residual {e['balance_residual_kwh']}")


def check_cold(d, cold, warm):
    s = series(d, cold)
    t, extra = TH["amb"], 0.0
    # By hand, the first interval (idling at 22 degC with 1 kW on the alternator shaft, power fraction
    # 0.01: efficiency (0.10 + 0.1 x 0.2) x 0.35 / 0.36): 1 / 0.11667 / (1 - exp(-22 / 12)) = 10.2026 kW.
    first = 1.0 / (0.12 * 0.35 / 0.36) / (1 - math.exp(-22 / 12))
    expect(close(s["fuel_kw"][0], first), f"first cold interval {s['fuel_kw'][0]}, by hand {first}")
    for k in range(len(SPEEDS) - 1):
        fw, brake, _, _ = interval(SPEEDS[k], SPEEDS[k + 1])
        fc = fw / max(TH["emin"], 1 - math.exp(-(t - TH["off"]) / TH["lag"]))
        expect(close(s["fuel_kw"][k], fc), f"interval {k}: cold fuel {s['fuel_kw'][k]}, by hand {fc}")
        expect(close(s["coolant_temp_c"][k], t), f"interval {k}: coolant {s['coolant_temp_c'][k]}, by hand {t}")
        extra += fc - fw
        opened = min(1.0, max(0.0, (t - TH["t_open"]) / TH["dt_open"]))
        q_in = TH["f"] * max(0.0, fc - brake)
        q_out = 1e-3 * TH["g"] * (1 + opened * (TH["eps"] - 1)) * (t - TH["amb"])
        t += (q_in - q_out) / TH["c"]
    got = summary(d, cold)["energy"]["fuel_kwh"] - summary(d, warm)["energy"]["fuel_kwh"]
    expect(extra > 0 and close(got, extra / 3600.0), f"cold - warm = {got} kWh, by hand {extra / 3600.0}")
    expect(close(summary(d, cold)["powertrain"]["engine"]["coolant_temp_final_c"], t), "final coolant temperature")


def check_stop(d, run):
    s, e_kj, off = series(d, run), 0.0, 0
    for k in range(len(SPEEDS) - 1):
        if SPEEDS[k] == 0 and SPEEDS[k + 1] == 0 and e_kj + ACC <= LV_USABLE_KJ:
            expect(s["engine_on"][k] == 0 and s["fuel_kw"][k] == 0, f"interval {k}: the engine should be off")
            expect(close(s["lv_battery_loss_kw"][k], -ACC), f"interval {k}: the 12 V battery gives the accessories")
            e_kj += ACC
            off += 1
        else:
            rch = min(LV_RCH, e_kj / LV_EFF) if e_kj > 0 else 0.0
            f = interval(SPEEDS[k], SPEEDS[k + 1], rch=rch)[0]
            expect(s["engine_on"][k] == 1 and close(s["fuel_kw"][k], f), f"interval {k}: fuel {s['fuel_kw'][k]}, by hand {f}")
            expect(close(s["lv_battery_loss_kw"][k], rch), f"interval {k}: recharge {s['lv_battery_loss_kw'][k]}, by hand {rch}")
            e_kj = max(0.0, e_kj - LV_EFF * rch)
        expect(close(s["lv_deficit_kj"][k], e_kj), f"interval {k}: 12 V deficit {s['lv_deficit_kj'][k]}, by hand {e_kj}")
    sm = summary(d, run)
    ss = sm["powertrain"]["start_stop"]
    # 20 standstill intervals (5 at the start, 15 at the end), every one within the 12 V battery's 360 kJ.
    expect(off == 20 and ss["engine_off_s"] == off, f"engine off {ss['engine_off_s']} s, by hand {off}")
    expect(close(ss["lv_accessory_kwh"], ACC * off / 3600.0), "12 V accessory energy")
    expect(close(ss["lv_deficit_end_kwh"], e_kj / 3600.0), "12 V deficit at the end")
    expect(ss["restarts"] == 1, f"restarts {ss['restarts']}")
    en = sm["energy"]
    expect(close(en["accessory_kwh"], ACC * (len(SPEEDS) - 1) / 3600.0), "the ledger's accessory energy")
    expect(abs(en["balance_residual_kwh"]) < 1e-12, f"balance residual {en['balance_residual_kwh']}")


def check_slip(d, run):
    s = series(d, run)
    for k in range(len(SPEEDS) - 1):
        f, _, we, slip_kw = interval(SPEEDS[k], SPEEDS[k + 1], lockup=20.0, slip=0.1)
        expect(close(s["fuel_kw"][k], f), f"interval {k}: fuel {s['fuel_kw'][k]}, by hand {f}")
        expect(close(s["engine_speed_rad_s"][k], we), f"interval {k}: engine speed {s['engine_speed_rad_s'][k]}, by hand {we}")
        expect(close(s["clutch_loss_kw"][k], slip_kw, 1e-9, 1e-9), f"interval {k}: slip loss {s['clutch_loss_kw'][k]}, by hand {slip_kw}")


def check_shift(d, run):
    s = series(d, run)
    ratios, up, down = [14.7, 8.48, 5.46, 4.08], 250.0, 120.0
    gear, other = 1, 1
    ramp = [min(30.0, 0.5 * i) for i in range(61)] + [max(0.0, 30.0 - 0.5 * i) for i in range(1, 61)]
    differs = False
    for k in range(len(ramp) - 1):
        wv = 0.5 * (ramp[k] + ramp[k + 1]) / R
        while gear < len(ratios) and wv * ratios[gear] > up:  # the next gear's shaft speed
            gear += 1
        while gear > 1 and wv * ratios[gear - 1] < down:  # the present gear's
            gear -= 1
        gear = 1 if wv == 0 else gear
        while other < len(ratios) and wv * ratios[other - 1] > up:  # the old docs' reading: the present gear
            other += 1
        while other > 1 and wv * ratios[other - 1] < down:
            other -= 1
        differs = differs or other != gear
        expect(s["gear"][k] == gear, f"interval {k}: gear {s['gear'][k]}, the documented rule gives {gear}")
    expect(differs, "the trace does not tell the two readings of the rule apart")


def check_clamps(d, run):
    s = series(d, run)
    rows = list(csv.reader(open(f"{os.environ['SRC']}/data/components/engine_ci37_bsfc_g_per_kWh.csv")))
    xs, ys = [float(r[0]) for r in rows[1:]], [float(v) for v in rows[0][1:]]
    rpm = 30 / math.pi
    outside = sum(1 for w, t in zip(s["engine_speed_rad_s"], s["engine_torque_nm"])
                  if t > 0 and w >= W_IDLE and (not xs[0] <= w * rpm <= xs[-1] or not ys[0] <= t <= ys[-1]))
    got = summary(d, run)["powertrain"]["engine"]["bsfc_map_clamps"]
    expect(outside > 0 and got == outside, f"bsfc_map_clamps {got}, look-ups outside the axes {outside}")


def check_dp(d, run):
    dp = series(d, run)
    gears = [series(d, f"gear{g}") for g in range(1, 7)]
    for k in range(len(dp["fuel_kw"])):
        ok = [g["fuel_kw"][k] for g in gears if g["trace_miss_kw"][k] <= 1e-9]
        expect(ok and close(dp["fuel_kw"][k], min(ok), 1e-12, 1e-12), f"interval {k}: DP fuel {dp['fuel_kw'][k]}, best gear {min(ok) if ok else None}")
    expect(summary(d, run)["energy"]["trace_miss_kwh"] < 1e-9, f"the {run} run misses the trace")


if __name__ == "__main__":
    what, args, d = sys.argv[1], sys.argv[2:-1], sys.argv[-1]
    if what == "write":
        write(args[0] if args else d)
    else:
        globals()["check_" + what](d, *args)

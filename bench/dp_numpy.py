#!/usr/bin/python3
"""bench/dp_numpy.py RUN_DIR LOAD_DIR [--repeat N]: bench_dp large's DP problem in NumPy.

The peer formulation beside hevsim's C++ solver (bench/dp_numpy_ratio.sh runs both): the same SOC
grid, controls, stage costs, battery transition, SOC window, terminal constraint and boundary-line
handling, vectorised over (controls x SOC points) per stage, one stage after another.

Inputs, from two `hevsim run` outputs of bench/dp_large.yaml:
  RUN_DIR   the benchmark run itself: the resolved scenario (grid, controls, battery pack), each
            control's fuel power (summary.json strategy.controls: the gen-set model), the plan's
            predicted fuel and the simulated trajectory (to compare the policies);
  LOAD_DIR  the same scenario with a battery that never caps regeneration: its bus_load_kw column is
            the load the DP plans (the motor's electrical power without a regen cap).
The battery model is written here from the equations in plugins/battery/battery.cpp's header
comment (eq. 7'-8'), not taken from hevsim: V_oc = Ns ocv(SOC), R = Ns/Np R_cell(SOC, 25 degC)
(linear in the CSV tables, discharge table for P >= 0), I = 2P'/(V_oc + sqrt(V_oc^2 - 4 R P')),
P' = 1000 P, limited by the current limits, the cell voltage limits, the peak-power point and the
SOC window, and SOC' = SOC - V_oc I dt / (3.6e6 C) * 100.
Prints the backward pass's time (median of N), the optimum beside hevsim's, and how many of the
simulated run's decisions the NumPy policy makes the same.
"""
import bisect
import csv
import json
import math
import pathlib
import sys
import time

import numpy as np
import yaml

SNAP = 1e-9  # hevsim's: a successor this close to a node (in cells) takes the node's value
INF = np.inf


def table(path, column):
    with open(path) as f:
        rows = list(csv.reader(f))
    head = rows[0]
    c = head.index(column)
    data = np.array([[float(v) for v in r] for r in rows[1:] if r])
    return data[:, 0], data[:, c]


class Pack:
    """Eq. (7')-(8') from rest (no RC pair), with the limits of battery.cpp's header and spec."""

    def __init__(self, b, dt):
        self.ns, self.np_ = b["cells_series"], b["cells_parallel"]
        self.ocv = table(b["ocv_file"], "ocv_V")
        col = format(b["temperature_c"], "g")  # the 25 degC column itself: no temperature interpolation
        self.rd, self.rc = table(b["rint_discharge_file"], col), table(b["rint_charge_file"], col)
        self.imax_d, self.imax_c = b["max_discharge_current_a"], b["max_charge_current_a"]
        self.vmin, self.vmax = b["cell_v_min"], b["cell_v_max"]
        self.smin, self.smax = b["soc_min_pct"], b["soc_max_pct"]
        self.j_per_pct = 3.6e6 * b["capacity_kwh"] / 100.0  # J per % SOC (eq. 8')
        self.dt = dt
        # For the scalar path (the boundary's root search): plain Python lists.
        self.tabs = [tuple(map(list, t)) for t in (self.ocv, self.rd, self.rc)]

    def states(self, soc):
        """Everything about the states `soc` that does not depend on the power."""
        f = np.clip(soc / 100.0, 0.0, 1.0)
        voc = self.ns * np.interp(f, *self.ocv)
        rd = self.ns / self.np_ * np.interp(f, *self.rd)
        rc = self.ns / self.np_ * np.interp(f, *self.rc)
        # Current limits: rated current, terminal voltage (>= Ns vmin discharging, <= Ns vmax
        # charging), the peak-power point V_oc / 2R, and the SOC window over the step.
        room_d = np.maximum(0.0, soc - self.smin) * self.j_per_pct / (voc * self.dt)
        room_c = np.maximum(0.0, self.smax - soc) * self.j_per_pct / (voc * self.dt)
        lim_d = np.minimum.reduce([np.full_like(soc, self.imax_d), np.maximum(0.0, (voc - self.ns * self.vmin) / rd), voc / (2 * rd), room_d])
        lim_c = np.minimum.reduce([np.full_like(soc, self.imax_c), np.maximum(0.0, (self.ns * self.vmax - voc) / rc), room_c])
        return dict(soc=soc, voc=voc, v2=voc * voc, r4d=4 * rd, r4c=4 * rc, lim_d=lim_d, neg_lim_c=-lim_c, k=voc * self.dt / self.j_per_pct)

    def step_one(self, soc, p_kw):
        """The same transition for one state, in plain Python (the root search calls it a few times a stage)."""
        f = min(max(soc / 100.0, 0.0), 1.0)
        o, d, c = self.tabs

        def lin(t):
            i = min(max(bisect.bisect_right(t[0], f) - 1, 0), len(t[0]) - 2)
            return t[1][i] + (f - t[0][i]) / (t[0][i + 1] - t[0][i]) * (t[1][i + 1] - t[1][i])

        voc = self.ns * lin(o)
        pw = p_kw * 1000.0
        if pw >= 0:
            r = self.ns / self.np_ * lin(d)
            lim = min(self.imax_d, max(0.0, (voc - self.ns * self.vmin) / r), voc / (2 * r), max(0.0, soc - self.smin) * self.j_per_pct / (voc * self.dt))
            i = min(2 * pw / (voc + math.sqrt(max(voc * voc - 4 * r * pw, 0.0))), lim)
            return max(soc - voc * self.dt / self.j_per_pct * i, min(soc, self.smin))
        r = self.ns / self.np_ * lin(c)
        lim = min(self.imax_c, max(0.0, (self.ns * self.vmax - voc) / r), max(0.0, self.smax - soc) * self.j_per_pct / (voc * self.dt))
        i = max(2 * pw / (voc + math.sqrt(voc * voc - 4 * r * pw)), -lim)
        return min(soc - voc * self.dt / self.j_per_pct * i, max(soc, self.smax))


def cost_to_go(x, J, b, Jb, x0, dx, n):
    """hevsim_dp::detail::cost_to_go for one x: J interpolated, the boundary cell from (b, Jb)."""
    s = (x - x0) / dx
    if not (-SNAP <= s <= n - 1 + SNAP) or x < b - 1e-12 * max(1.0, abs(b)):
        return INF
    i = min(int(s) if s > 0 else 0, n - 2)
    w = s - i
    xl, xr = x0 + dx * i, x0 + dx * (i + 1)
    if xl < b and Jb < INF and b < xr:
        if J[i + 1] == INF:
            return Jb if x <= b + 1e-12 else INF
        wb = (x - b) / (xr - b)
        return (1 - wb) * Jb + wb * J[i + 1]
    if w <= SNAP:
        return J[i]
    if w >= 1 - SNAP:
        return J[i + 1]
    return (1 - w) * J[i] + w * J[i + 1]


def lowest_reaching(f, lo, hi, flo, fhi, target):
    """The lowest x in [lo, hi] with f(x) >= target, f nondecreasing, f(lo) < target <= f(hi):
    false position (Illinois), bisection after 12 steps; as hevsim_dp::lowest_reaching."""
    a, b, fa, fb, side = lo, hi, flo - target, fhi - target, 0
    for it in range(200):
        if b - a <= 2.0**-44 * max(1.0, abs(b)):
            break
        x = b - fb * ((b - a) / (fb - fa)) if it < 12 and fb - fa > 0 else 0.5 * (a + b)
        if not a < x < b:
            x = 0.5 * (a + b)
        if not a < x < b:
            break
        fx = f(x) - target
        if fx >= 0:
            b, fb = x, fx
            if side == 1:
                fa *= 0.5
            side = 1
        else:
            a, fa = x, fx
            if side == -1:
                fb *= 0.5
            side = -1
    return b


def solve(pack, load, power, fuel_kw, x0, dx, n, terminal_low):
    """The backward pass. Controls must come in ascending power, so in every stage the controls
    that leave the battery discharging (load - P >= 0) are the first rows."""
    assert np.all(np.diff(power) > 0)
    grid = x0 + dx * np.arange(n)
    st = pack.states(grid)
    soc, voc, v2, k = st["soc"], st["voc"], st["v2"], st["k"]
    cost = fuel_kw * pack.dt / 3600.0  # kWh of fuel per stage and control
    N, U = len(load), len(power)
    inv_dx, top = 1.0 / dx, n - 1 + SNAP
    J = np.where(grid >= terminal_low - 1e-12, 0.0, INF)
    b, Jb = max(terminal_low, x0), 0.0
    policy = np.empty((N, n), dtype=np.uint8)
    infeasible = 0
    X, S, T, W, A, C = (np.empty((U, n)) for _ in range(6))
    I, I2 = np.empty((U, n), dtype=np.intp), np.empty((U, n), dtype=np.intp)
    OK, M = np.empty((U, n), dtype=bool), np.empty((U, n), dtype=bool)
    Jk, best, better = np.empty(n), np.empty(n, dtype=np.uint8), np.empty(n, dtype=bool)
    Jx = np.empty(n + 1)  # J and one more entry, so the right-hand node is a view
    for kk in range(N - 1, -1, -1):
        p = load[kk] - power  # + = the battery discharges
        pw = (p * 1000.0)[:, None]
        d = int((p >= 0).sum())
        # The transition (eq. 7'-8') of every state under every control.
        np.multiply(st["r4d"], pw[:d], out=T[:d])
        np.multiply(st["r4c"], pw[d:], out=T[d:])
        np.subtract(v2, T, out=T)
        np.maximum(T, 0.0, out=T)  # beyond peak power: the V_oc / 2R limit decides
        np.sqrt(T, out=T)
        np.add(T, voc, out=T)
        np.divide(2.0 * pw, T, out=T)  # I
        np.minimum(T[:d], st["lim_d"], out=T[:d])
        np.maximum(T[d:], st["neg_lim_c"], out=T[d:])
        np.multiply(T, k, out=T)
        np.subtract(soc, T, out=X)
        np.maximum(X[:d], pack.smin, out=X[:d])
        np.minimum(X[d:], pack.smax, out=X[d:])
        # Boundary line: the lowest state from which some control reaches b, and its cost-to-go.
        bk, Jbk = INF, INF
        if b < INF:
            for u in range(U):
                if not X[u, -1] >= b:
                    continue
                if X[u, 0] >= b:
                    bk = x0
                    break
                # Why from the grid's ends, not the bracketing cell: as hevsim does, so the roots agree.
                bu = lowest_reaching(lambda x: pack.step_one(x, p[u]), x0, grid[-1], pack.step_one(x0, p[u]), pack.step_one(grid[-1], p[u]), b)
                bk = min(bk, bu)
            if bk < INF:
                for u in range(U):
                    x = pack.step_one(bk, p[u])
                    if b - 1e-7 < x < b:
                        x = b  # root-search round-off onto the boundary
                    Jbk = min(Jbk, cost[u] + cost_to_go(x, J, b, Jb, x0, dx, n))
                if not Jbk < INF:
                    bk = INF
        # Relaxation: the kernel's rule (dp_kernel.hpp) for every control and state at once.
        np.subtract(X, x0, out=S)
        np.multiply(S, inv_dx, out=S)
        np.greater_equal(X, b - 1e-12 * max(1.0, abs(b)) if b < INF else -INF, out=OK)
        np.greater_equal(S, -SNAP, out=M)
        OK &= M
        np.less_equal(S, top, out=M)
        OK &= M
        np.add(S, SNAP, out=T)
        np.maximum(T, 0.0, out=T)
        np.minimum(T, n - 2.0, out=T)
        np.floor(T, out=T)
        np.copyto(I, T, casting="unsafe")
        np.subtract(S, T, out=W)
        Jx[:n] = J
        np.take(Jx, I, out=A)
        np.take(Jx[1:], I, out=C)
        with np.errstate(invalid="ignore"):  # inf - inf where both nodes are infeasible: NaN, never better
            np.subtract(C, A, out=T)
            T *= W
            T += A
        np.less_equal(W, SNAP, out=M)
        np.copyto(T, A, where=M)
        np.greater_equal(W, 1.0 - SNAP, out=M)
        np.copyto(T, C, where=M)
        T += cost[:, None]
        np.logical_not(OK, out=M)
        np.copyto(T, INF, where=M)
        # The cell that holds the boundary point: interpolated from the boundary's cost-to-go.
        bs = (b - x0) * inv_dx if b < INF else -1.0
        if 0 <= bs < n - 1 and x0 + dx * int(bs) < b:
            cell = int(bs)
            lo_, hi_ = (-INF if cell == 0 else cell), (INF if cell == n - 2 else cell + 1)
            np.subtract(I, cell, out=I2)
            for f in np.flatnonzero(I2.view(np.uintp) <= 1):  # indices cell and cell + 1: the candidates
                u, i = divmod(int(f), n)
                if OK[u, i] and lo_ <= S[u, i] < hi_:
                    T[u, i] = cost_to_go(X[u, i], J, b, Jb, x0, dx, n) + cost[u]
        # Running minimum over the controls; ties keep the earlier one, NaN is never better.
        Jk.fill(INF)
        best.fill(255)
        for u in range(U):
            np.less(T[u], Jk, out=better)
            np.copyto(Jk, T[u], where=better)
            np.copyto(best, u, where=better)
        infeasible += int(np.count_nonzero(best == 255))
        policy[kk] = best
        J = Jk.copy()
        b, Jb = bk, Jbk
    return J, b, Jb, policy, infeasible


def main():
    args = sys.argv[1:]
    repeat = 1
    if "--repeat" in args:
        i = args.index("--repeat")
        repeat = int(args[i + 1])
        del args[i:i + 2]
    if len(args) != 2:
        sys.exit(__doc__)
    run, load_dir = map(pathlib.Path, args)
    sc = yaml.safe_load((run / "scenario.resolved.yaml").read_text())
    summ = json.loads((run / "summary.json").read_text())
    s, dt = sc["strategy"], sc["simulation"]["time_step_s"]
    assert s["scope"] == "whole_trip" and s["decision_period_s"] == dt and not s["model_start"] and not s["top_rule"]
    assert sc["obd"]["type"] == "obd.none" and s["terminal"] == "at_least" and s["control_unit"] == "power_kw"
    ctl = summ["strategy"]["controls"]
    power = np.array([c["power_kw"] for c in ctl])
    # Each command's steady fuel: strategy.dp reports every control's fuel at its first planned
    # interval in its running mode, which for the series gen-set does not depend on the interval.
    fuel_kw = np.array([c["fuel_kw_at_start"] for c in ctl])
    x0, dx = s["soc_min_pct"], s["soc_resolution_pct"]
    n = int(np.floor((s["soc_max_pct"] - x0) / dx + 1e-9)) + 1

    def column(d, name):
        with open(d / "timeseries.csv") as f:
            r = csv.DictReader(f)
            return np.array([float(row[name]) for row in r])

    load = column(load_dir, "bus_load_kw")
    # The plan's load equals the run's except where the run's bus capped the motor: regeneration
    # the battery could not take (friction brakes instead) or drive power beyond what the battery
    # and gen-set could give (trace miss). The plan sees neither cap.
    run_load = column(run, "bus_load_kw")
    assert len(load) == len(run_load)
    capped = int(np.count_nonzero(load != run_load))
    pack = Pack(sc["battery"], dt)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        J, b, Jb, policy, infeasible = solve(pack, load, power, fuel_kw, x0, dx, n, s["terminal_soc_pct"])
        times.append(time.perf_counter() - t0)
    start = sc["battery"]["initial_soc_pct"]
    pred = cost_to_go(start, J, b, Jb, x0, dx, n)
    # hevsim's optimum: the backward pass's cost-to-go at the start (with battery_limits: clamp it
    # is fuel alone, the problem NumPy solves).
    assert s["battery_limits"] == "clamp", "run hevsim with --set strategy.battery_limits=clamp (NumPy clamps at the limits)"
    hev = summ["strategy"]["predicted_cost_kwh"]
    # The simulated run's decisions beside the NumPy policy at the same (nearest-grid) states.
    soc = column(run, "soc_pct")
    cmd = column(run, "genset_cmd_kw")
    soc_before = np.concatenate([[start], soc[:-1]])
    i0 = np.rint(np.clip((soc_before - x0) / dx, 0, n - 1)).astype(np.intp)
    u = policy[np.arange(len(load)), i0]
    same = int((power[np.minimum(u, len(power) - 1)] == cmd).sum())
    times.sort()
    print(json.dumps({
        "numpy_backward_pass_s": times[len(times) // 2], "times_s": times, "repeat": repeat,
        "stages": len(load), "soc_points": n, "controls": len(power),
        "predicted_fuel_kwh": pred, "hevsim_predicted_fuel_kwh": hev, "relative_difference": pred / hev - 1,
        "infeasible_states": infeasible, "hevsim_infeasible_states": summ["strategy"]["infeasible_states"],
        "decisions_equal": same, "decisions": len(load), "load_steps_capped": capped, "numpy": np.__version__,
    }))


if __name__ == "__main__":
    main()

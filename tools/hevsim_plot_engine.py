"""hevsim-plot's engine and fuel plots (imported by tools/hevsim-plot, installed beside it).

engine_map.png  the engine's operating points on its own map: brake efficiency over speed x torque
                (BSFC map: 3600 / (BSFC LHV); power fraction: FASTSim's curve of T w / P_rated;
                efficiency curve: over speed), its full-load curve, and where the run spent its
                time (powertrain.conventional and powertrain.parallel runs)
fuel.png        fuel power and cumulative fuel over time of every run, and a measured fuel column
                beside them (a cycle channel whose name holds "fuel", or --measured-fuel)
"""
import csv
import math
import re


def read_csv(path):
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    cols = {h: [] for h in rows[0]}
    for r in rows[1:]:
        for h, v in zip(rows[0], r):
            try:
                cols[h].append(float(v))
            except ValueError:
                cols[h].append(math.nan)
    return cols


def interp(x, xs, ys):
    """Linear, held beyond the ends."""
    if x <= xs[0]:
        return ys[0]
    for i in range(len(xs) - 1):
        if x <= xs[i + 1]:
            return ys[i] + (x - xs[i]) / (xs[i + 1] - xs[i]) * (ys[i + 1] - ys[i])
    return ys[-1]


def engine_section(run):
    pt = (run.resolved or {}).get("powertrain") or {}
    eng = pt.get("engine")
    return eng if isinstance(eng, dict) and eng.get("type") == "engine.curves" else None


def engine_points(run):
    """(speed rad/s, torque N m) of each interval in which the engine gave torque."""
    w = run.col("engine_speed_rad_s") or run.col("shaft_speed_rad_s")
    t = run.col("engine_torque_nm")
    if not w or not t:
        return []
    return [(a, b) for a, b in zip(w, t) if b > 0 and not (math.isnan(a) or math.isnan(b))]


def efficiency_function(run, eng):
    """Brake efficiency eta(w [rad/s], T [N m]) of the run's engine, and a label; None if unknown."""
    rpm = eng.get("speed_unit") == "rpm"
    lhv = float(eng.get("fuel_lhv_mj_per_kg", 42.5))
    model = eng.get("fuel_model")
    if model == "power_fraction":
        pf = eng["power_fraction"]
        c = read_csv(pf["file"])
        fx = c[pf.get("fraction_column") or "fc_pwr_out_frac"]
        name = pf.get("efficiency_column") or [h for h in c if h != (pf.get("fraction_column") or "fc_pwr_out_frac")][0]
        fe = c[name]
        facts = ((run.summary.get("powertrain") or {}).get("engine") or {})
        rated = float(facts.get("rated_power_kw") or pf.get("rated_power_kw") or 0)
        scale = float(facts.get("peak_efficiency") or max(fe)) / max(fe)
        return (lambda w, t: scale * interp(t * w / 1000.0 / rated, fx, fe)), "FASTSim power fraction"
    if model == "bsfc_map":
        m = eng["bsfc_map"]
        with open(m["file"], newline="") as f:
            rows = [r for r in csv.reader(f) if r]
        xs = [float(r[0]) * float(m.get("x_scale", 1)) for r in rows[1:]]
        ys = [float(v) * float(m.get("y_scale", 1)) for v in rows[0][1:]]
        vs = [[float(v) * float(m.get("value_scale", 1)) for v in r[1:]] for r in rows[1:]]

        def eta(w, t):
            n = w * 30 / math.pi if rpm else w
            row = [interp(t, ys, v) for v in vs]
            b = interp(n, xs, row)
            return 3600.0 / (b * lhv) if b > 0 else math.nan
        return eta, "BSFC map"
    c = read_csv(eng["file"])
    sp = [v * (math.pi / 30 if rpm else 1) for v in c[eng.get("speed_column", "speed_rad_s")]]
    ef = c[eng.get("efficiency_column", "efficiency")]
    return (lambda w, t: interp(w, sp, ef)), "efficiency over speed"


def plot_engine_map(plt, runs, out, save, size, dpi):
    shown = [r for r in runs if engine_section(r) and engine_points(r)]
    fig = plt.figure(figsize=size, dpi=dpi)
    if not shown:
        fig.text(0.5, 0.5, "no shaft engine in these runs (a series run's engine is on genset_map.png)",
                 ha="center", va="center")
    else:
        cols = 1 if len(shown) == 1 else 2
        axes = fig.subplots((len(shown) + cols - 1) // cols, cols, squeeze=False)
        for ax in axes.flat[len(shown):]:
            ax.set_visible(False)
        for ax, r in zip(axes.flat, shown):
            draw_engine(fig, ax, r)
    fig.tight_layout()
    save(fig, out, "engine_map")
    plt.close(fig)


def draw_engine(fig, ax, r):
    eng = engine_section(r)
    rpm = eng.get("speed_unit") == "rpm"
    to_rpm = 30 / math.pi
    c = read_csv(eng["file"])
    sp = [v * (math.pi / 30 if rpm else 1) for v in c[eng.get("speed_column", "speed_rad_s")]]
    tmax = c[eng.get("max_torque_column", "max_torque_nm")]
    pts = engine_points(r)
    w_hi = max(max(sp), max(p[0] for p in pts))
    t_hi = max(max(tmax), max(p[1] for p in pts)) * 1.05
    try:
        eta, label = efficiency_function(r, eng)
        ws = [sp[0] + (w_hi - sp[0]) * i / 60 for i in range(61)]
        ts = [t_hi * (j + 0.5) / 50 for j in range(50)]
        z = [[(eta(w, t) * 100 if t <= interp(w, sp, tmax) * 1.0001 else math.nan) for w in ws] for t in ts]
        cs = ax.contourf([w * to_rpm for w in ws], ts, z, levels=12, cmap="viridis")
        ax.contour([w * to_rpm for w in ws], ts, z, levels=cs.levels, colors="k", linewidths=0.3)
        fig.colorbar(cs, ax=ax, label=f"brake efficiency [%] ({label})")
    except (OSError, KeyError, ValueError, IndexError, ZeroDivisionError) as e:
        ax.text(0.5, 0.9, f"map not drawn: {e}", transform=ax.transAxes, ha="center", fontsize=8)
    ax.plot([w * to_rpm for w in sp], tmax, "k-", lw=1.5, label="full-load torque")
    used = {}
    for w, t in pts:
        k = (round(w * to_rpm / 50) * 50, round(t / 5) * 5)
        used[k] = used.get(k, 0) + 1
    total = sum(used.values())
    ax.scatter([k[0] for k in used], [k[1] for k in used], s=[8 + 300 * n / total for n in used.values()],
               c="red", marker="o", alpha=0.6, label="operating points (size: time share)", zorder=3)
    ax.set_xlabel("engine speed [rpm]")
    ax.set_ylabel("engine torque [N m]")
    ax.set_title(f"{r.name}: engine operating points", fontsize=10)
    ax.legend(loc="upper left", fontsize=8)


UNIT_PATTERNS = (("cm3_per_s", r"(\[(ccps|cc/s|cm3/s|cm\^3/s)\]|cm3_per_s|_ccps$)"),
                 ("g_per_s", r"(\[g/s\]|g_per_s$)"), ("kw", r"(\[kw\]|_kw$)"))


def fuel_unit_of(name):
    low = name.lower()
    for unit, pat in UNIT_PATTERNS:
        if re.search(pat, low):
            return unit
    return None


def measured_fuel(run, spec):
    """(time s, fuel kW, label) from --measured-fuel FILE:COLUMN:UNIT[:DENSITY] or the run's cycle
    channel whose name holds "fuel"; None when there is none. Raises ValueError on a bad unit."""
    cyc = (run.resolved or {}).get("cycle") or {}
    if spec:
        parts = spec.split(":")
        if len(parts) < 3:
            raise ValueError(f"--measured-fuel {spec}: expected FILE:COLUMN:UNIT[:DENSITY_KG_PER_L]")
        path, col, unit = parts[0], parts[1], parts[2]
        dens = float(parts[3]) if len(parts) > 3 else None
        tcol = "time_s" if path != cyc.get("file") else cyc.get("time_column", "time_s")
    else:
        names = [c for c in (cyc.get("channels") or []) if "fuel" in c.lower()]
        if cyc.get("type") != "cycle.csv" or not names:
            return None
        path, col, unit, dens, tcol = cyc["file"], names[0], fuel_unit_of(names[0]), None, cyc.get("time_column", "time_s")
    if unit not in ("cm3_per_s", "g_per_s", "kw"):
        raise ValueError(f"measured fuel column '{col}': unit unknown (name it ..._kw, ..._g_per_s or ..._ccps, "
                         "or give --measured-fuel FILE:COLUMN:UNIT)")
    fuel = run.summary.get("fuel") or {}
    lhv = float(fuel.get("fuel_lhv_mj_per_kg") or (run.summary.get("powertrain") or {}).get("fuel_lhv_mj_per_kg") or 0)
    dens = dens or float(fuel.get("fuel_density_kg_per_l") or 0)
    if unit != "kw" and not lhv:
        raise ValueError("measured fuel: the run names no fuel heating value")
    if unit == "cm3_per_s" and not dens:
        raise ValueError("measured fuel in cm^3/s: the run names no fuel density (report.fuel_economy), give "
                         "--measured-fuel FILE:COLUMN:cm3_per_s:DENSITY")
    c = read_csv(path)
    scale = 1.0 if unit == "kw" else lhv if unit == "g_per_s" else dens * lhv
    return c[tcol], [v * scale for v in c[col]], f"measured: {col}"


def cumulative_kwh(t, kw):
    out, s = [], 0.0
    for i in range(len(t)):
        dt = t[i + 1] - t[i] if i + 1 < len(t) else 0.0
        out.append(s / 3600.0)
        s += (kw[i] if not math.isnan(kw[i]) else 0.0) * dt
    return out


def plot_fuel(plt, runs, out, save, size, dpi, measured_spec=None):
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=size, dpi=dpi)
    notes = []
    for r in runs:
        t, f = r.col("time_s"), r.col("fuel_kw")
        if not t or not f:
            continue
        ax1.plot([v / 60 for v in t], f, lw=0.6, label=r.name)
        ax2.plot([v / 60 for v in t], cumulative_kwh(t, f), lw=1.2, label=f"{r.name}: {cumulative_kwh(t, f)[-1]:.3f} kWh")
    try:
        m = measured_fuel(runs[0], measured_spec) if runs else None
    except (ValueError, OSError, KeyError) as e:
        m, _ = None, notes.append(str(e))
    if m:
        mt, mk, label = m
        ax1.plot([v / 60 for v in mt], mk, lw=0.6, color="k", alpha=0.7, label=label)
        ax2.plot([v / 60 for v in mt], cumulative_kwh(mt, mk), lw=1.2, color="k",
                 label=f"{label}: {cumulative_kwh(mt, mk)[-1]:.3f} kWh")
    if not any(r.col("fuel_kw") for r in runs):
        notes.append("no fuel in these runs")
    for i, n in enumerate(notes):
        ax1.text(0.01, 0.95 - 0.08 * i, n, transform=ax1.transAxes, fontsize=8, va="top")
    ax1.set_ylabel("fuel power (LHV) [kW]")
    ax1.set_title("Fuel over time")
    ax2.set_ylabel("cumulative fuel [kWh]")
    ax2.set_xlabel("time [min]")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    save(fig, out, "fuel")
    plt.close(fig)


def measured_soc(run, spec):
    """(time s, SOC %, label) from --measured-soc FILE:COLUMN or a cycle channel whose name holds "soc"."""
    cyc = (run.resolved or {}).get("cycle") or {}
    if spec:
        path, _, col = spec.partition(":")
        tcol = cyc.get("time_column", "time_s") if path == cyc.get("file") else "time_s"
    else:
        names = [c for c in (cyc.get("channels") or []) if "soc" in c.lower()]
        if cyc.get("type") != "cycle.csv" or not names:
            return None
        path, col, tcol = cyc["file"], names[0], cyc.get("time_column", "time_s")
    c = read_csv(path)
    vals = c[col]
    frac = max((v for v in vals if not math.isnan(v)), default=0) <= 1.0
    return c[tcol], [v * 100 if frac else v for v in vals], f"measured: {col}"


def soc_lines_for(strategy):
    """SOC thresholds worth drawing: the window and levels of the strategy; the CS threshold only
    when the strategy has a CD phase (scope cs_only, or no scope at all)."""
    out = []
    whole_trip = strategy.get("scope") == "whole_trip"
    for k, v in sorted(strategy.items()):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        if not re.match(r"^(soc_|cs_threshold).*_pct$", k) or "resolution" in k or "seen" in k:
            continue
        if k.startswith("cs_threshold") and whole_trip:
            continue
        out.append((k, float(v)))
    return out

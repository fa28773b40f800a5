#!/usr/bin/env bash
# NumPy beside hevsim on bench_dp large's problem (bench/dp_large.yaml), in one run: the NumPy
# formulation (bench/dp_numpy.py) and `bench_dp large` on 1 and on 2 threads, interleaved in
# ROUNDS rounds (default 3; each hevsim figure is REPEAT runs, default 5); prints the medians, the
# ratios NumPy / hevsim and hevsim's speed-up on 2 threads, and the machine.
# The peer of the 2-thread speed-up: two 1-thread runs at once, as two processes that share
# nothing. Their combined throughput over one run alone is what this machine's two cores give
# this work when nothing is split (seen here from 1.8x to 2.0x: at times one of the two runs is
# 20-30 % slower than alone); the speed-up is also printed as a share of it.
# Run it with the build lock held, so that no build or test of another session competes:
#   flock /tmp/hevsim-build.lock bench/dp_numpy_ratio.sh
# hevsim's time is the whole run (planning, DP, forward run); NumPy's is its backward pass only.
set -eu
cd "$(dirname "$0")/.."
bin=${BUILD:-build}/bin
rounds=${ROUNDS:-3}
repeat=${REPEAT:-5}
py=/usr/bin/python3  # Debian's, with python3-numpy and python3-yaml
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The benchmark run (grid, controls, fuel, the optimum), and the load the DP plans: the motor's
# electrical power without a regen cap, from a run whose battery takes any regeneration.
# Both solve the same problem: power beyond the battery's limits is clamped (NumPy's formulation;
# hevsim's default prices it instead: battery_limits: penalty).
same="--set strategy.battery_limits=clamp"
"$bin/hevsim" run bench/dp_large.yaml --out "$work/run" -q --set strategy.threads=1 $same
"$bin/hevsim" run bench/dp_large.yaml --out "$work/load" -q --set strategy.threads=1 --set battery.max_charge_current_a=100000 \
  --set battery.cell_v_max=10 --set battery.initial_soc_pct=50
for r in $(seq "$rounds"); do
  for t in 1 2; do
    "$bin/bench_dp" large --threads "$t" --repeat "$repeat" $same | sed -n "s/^  times (s):/t$t/p" >>"$work/hevsim.txt"
  done
  "$bin/bench_dp" large --threads 1 --repeat "$repeat" $same | sed -n "s/^  times (s):/pa/p" >>"$work/hevsim.txt" &
  "$bin/bench_dp" large --threads 1 --repeat "$repeat" $same | sed -n "s/^  times (s):/pb/p" >"$work/pair_b.txt"
  wait
  cat "$work/pair_b.txt" >>"$work/hevsim.txt"
  "$py" bench/dp_numpy.py "$work/run" "$work/load" >>"$work/numpy.jsonl"
done
"$py" - "$work" <<'PY'
import json, pathlib, platform, statistics, sys, os, subprocess
w = pathlib.Path(sys.argv[1])
t = {"t1": [], "t2": [], "pa": [], "pb": []}
for line in (w / "hevsim.txt").read_text().split("\n"):
    if line:
        k, *v = line.split()
        t[k] += map(float, v)
runs = [json.loads(l) for l in (w / "numpy.jsonl").read_text().split("\n") if l]
h1, h2 = statistics.median(t["t1"]), statistics.median(t["t2"])
npy = statistics.median(r["numpy_backward_pass_s"] for r in runs)
r0 = runs[0]
model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.processor())
print(f"machine: {model}, {os.cpu_count()} cores; NumPy {r0['numpy']}, Python {platform.python_version()}")
print(f"problem: {r0['stages']} stages x {r0['soc_points']} SOC points x {r0['controls']} controls")
print(f"optimum: NumPy {r0['predicted_fuel_kwh']:.15g} kWh, hevsim {r0['hevsim_predicted_fuel_kwh']:.15g} kWh "
      f"(relative difference {r0['relative_difference']:.2g}); infeasible states {r0['infeasible_states']} vs {r0['hevsim_infeasible_states']}; "
      f"{r0['decisions_equal']} of {r0['decisions']} simulated decisions equal; {r0['load_steps_capped']} of the plan's load steps "
      f"differ from the run's (the run's bus capped the motor there; the plan sees no cap)")
print(f"hevsim, 1 thread:  median {h1:.3f} s of {len(t['t1'])} runs ({min(t['t1']):.3f} .. {max(t['t1']):.3f})")
print(f"hevsim, 2 threads: median {h2:.3f} s of {len(t['t2'])} runs ({min(t['t2']):.3f} .. {max(t['t2']):.3f}); speed-up {h1 / h2:.2f}x")
pa, pb = statistics.median(t["pa"]), statistics.median(t["pb"])
ceiling = h1 * (1 / pa + 1 / pb)
print(f"two 1-thread runs at once: medians {pa:.3f} s and {pb:.3f} s: the two cores give {ceiling:.2f}x one alone; "
      f"the 2-thread speed-up is {100 * h1 / h2 / ceiling:.0f} % of that")
each = ", ".join("%.2f" % r["numpy_backward_pass_s"] for r in runs)
print(f"NumPy:             median {npy:.2f} s of {len(runs)} runs ({each})")
print(f"ratio NumPy / hevsim: {npy / h1:.1f}x on 1 thread, {npy / h2:.1f}x on 2 threads")
PY

#!/usr/bin/env python3
"""Reinforcement learning on the paper vehicle: tabular Q-learning in hevsim.env's
EnergyManagementEnv (one E&EC lap in charge-sustaining mode, a decision every 10 s over the
gen-set's operating points), then the learned greedy policy against the C++ rule-based and DP
strategies on the same cycle.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/train_env.py [--episodes 600]

State: SOC (0.5 % bins over 11-18 %), wheel power (5 bins), gen-set running or not: 160 states.
A small table, so a few hundred episodes (seconds) give a policy between the rule-based and the
DP result; it does not keep the 12 % floor as the two do (the window is only a penalty here). Reward: the
environment's (minus fuel kWh, minus the SOC-window penalty) plus a terminal charge for ending below
the initial SOC at 0.75 kWh per point (about the fuel the gen-set needs to put a point back into the
18.9 kWh pack), so that charge-sustaining runs compare on fuel.
"""
import argparse
import os
import time

import numpy as np

import hevsim
from hevsim.env import OBSERVATION_NAMES, EnergyManagementEnv

SRC = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
PAPER = os.path.join(SRC, "scenarios", "paper")
SOC_EDGES = np.arange(11.0, 18.01, 0.5)
POWER_EDGES = np.array([0.0, 10.0, 30.0, 60.0])
I_SOC, I_P, I_MODE = (OBSERVATION_NAMES.index(n) for n in ("soc_pct", "wheel_power_kw", "powertrain_mode"))


def state(obs):
    s = int(np.searchsorted(SOC_EDGES, obs[I_SOC]))
    p = int(np.searchsorted(POWER_EDGES, obs[I_P]))
    running = int(obs[I_MODE] > 0)
    return (s * (len(POWER_EDGES) + 1) + p) * 2 + running


N_STATES = (len(SOC_EDGES) + 1) * (len(POWER_EDGES) + 1) * 2


def episode(env, q, rng, eps, alpha, gamma, learn=True):
    obs, _ = env.reset()
    s, total = state(obs), 0.0
    while True:
        a = int(rng.integers(env.action_space.n)) if rng.random() < eps else int(np.argmax(q[s]))
        obs, r, term, trunc, _ = env.step(a)
        s2 = state(obs)
        if learn:
            target = r if term else r + gamma * q[s2].max()
            q[s, a] += alpha * (target - q[s, a])
        s, total = s2, total + r
        if term or trunc:
            return total


def describe(label, r):
    ec = r.summary["ec"]
    print(f"{label:22s} fuel {r.summary['energy']['fuel_kwh']:7.3f} kWh  final SOC {r.summary['soc']['final_pct']:6.2f} %  "
          f"lowest SOC {r.summary['soc']['min_pct']:6.2f} %  CS fuel SOC-corrected {ec['cs_fuel_corrected_wh_per_km']:7.2f} Wh/km")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", type=int, default=600)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    hevsim.set_log_level(-1)
    scen = os.path.join(PAPER, "eec_1lap_cs_rule_based.yaml")
    env = EnergyManagementEnv(scen, decision_period_s=10.0, discrete=True, terminal_penalty_kwh_per_pct=0.75)
    print(f"actions (genset_cmd_kw): {[float(x[0]) for x in env.actions]}; {N_STATES} states; "
          f"{env.intervals} s per episode, {-(-env.intervals // env.steps_per_decision)} decisions")
    rng = np.random.default_rng(a.seed)
    q = np.zeros((N_STATES, env.action_space.n))
    t0 = time.perf_counter()
    for i in range(a.episodes):
        eps = max(0.05, 1.0 - i / (0.7 * a.episodes))
        ret = episode(env, q, rng, eps, alpha=0.2, gamma=0.995)
        if (i + 1) % max(1, a.episodes // 5) == 0:
            print(f"  episode {i + 1:4d}: epsilon {eps:.2f}, return {ret:8.3f} kWh")
    print(f"trained {a.episodes} episodes in {time.perf_counter() - t0:.1f} s")
    greedy = episode(env, q, rng, eps=0.0, alpha=0.0, gamma=1.0, learn=False)
    print(f"greedy policy return {greedy:.3f} kWh\n")
    describe("Q-learning (greedy)", env.result())
    describe("C++ rule-based", hevsim.run(scen))
    describe("C++ DP", hevsim.run(os.path.join(PAPER, "eec_1lap_cs_dp.yaml")))
    print("(DP starts at 14.00 %, the others at 13.99 %; the SOC-corrected CS fuel accounts for the end SOC)")


if __name__ == "__main__":
    main()

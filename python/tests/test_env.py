"""The environment: a fixed action sequence reproduces a CLI run with the same commands; an
episode's rewards sum to minus the fuel energy minus the penalties of the documented formula."""
import os

import numpy as np
import pytest

from conftest import PAPER, cli_run

from hevsim.env import OBSERVATION_NAMES, EnergyManagementEnv

SCEN = os.path.join(PAPER, "eec_1lap_cs_rule_based.yaml")


REPLAYED = ["eec_1lap_cs_rule_based", "eec_3lap_rule_based", "eec_1lap_cs_dp", "eec_1lap_cs_ecms_obd"]


def play(env, actions):
    obs, info = env.reset()
    out = {"obs": [obs], "reward": [], "info": [info]}
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out["obs"].append(obs)
        out["reward"].append(r)
        out["info"].append(info)
        if term or trunc:
            break
    return out, term


@pytest.mark.parametrize("name", REPLAYED)
def test_fixed_actions_reproduce_the_cli_run(hevsim, tmp_path, name):
    path = os.path.join(PAPER, name + ".yaml")
    summary, series = cli_run(path, tmp_path / "cli")
    env = EnergyManagementEnv(path, decision_period_s=1.0)
    assert env.control_names == ["genset_cmd_kw"] and env.action_space.shape == (1,)
    actions = [[c] for c in series["genset_cmd_kw"]]
    played, terminated = play(env, actions)
    assert terminated and len(played["reward"]) == len(actions)
    r = env.result()
    # The recorded CD/CS mode follows the rule-based strategy's entry rule (first interval starting
    # below 14 %); strategy.dp and strategy.ecms count a start at 14.0 % as CS already, so for
    # them mode_cs, and the CD/CS split of the SAE J1711 report made from it, differ.
    same_mode = "rule_based" in name
    for n, col in series.items():
        if n != "mode_cs" or same_mode:
            assert np.array_equal(r[n], col), n
    for k in ("cycle", "energy", "soc", "powertrain", "battery", "obd") + (("ec",) if same_mode else ()):
        assert r.summary.get(k) == summary.get(k), k
    assert r.summary["strategy"]["type"] == "external"
    # What the agent observed before each interval: the SOC the run had then, the interval's load.
    obs = np.array(played["obs"][:-1])
    soc_before = np.concatenate([[summary["soc"]["initial_pct"]], series["soc_pct"][:-1]])
    assert np.array_equal(obs[:, OBSERVATION_NAMES.index("soc_pct")], soc_before)
    assert np.array_equal(obs[:, OBSERVATION_NAMES.index("wheel_power_kw")], series["wheel_power_kw"])
    assert np.array_equal(obs[1:, OBSERVATION_NAMES.index("engine")], series["engine_state"][:-1])
    assert all(env.observation_space.contains(o) for o in played["obs"])


def test_rewards_sum_to_minus_fuel_minus_penalties(hevsim):
    low, high, w, wt = 13.5, 14.5, 300.0, 2.0
    env = EnergyManagementEnv(SCEN, decision_period_s=10.0, discrete=True, soc_low_pct=low, soc_high_pct=high,
                              soc_penalty_kwh_per_pct_h=w, terminal_soc_pct=60, terminal_penalty_kwh_per_pct=wt)
    rng = np.random.default_rng(3)
    actions = rng.integers(env.action_space.n, size=10_000)
    played, terminated = play(env, actions)
    assert terminated
    r = env.result()
    soc = r["soc_pct"]
    dt = r.summary["scenario"]["time_step_s"]
    # The penalty of the docstring, computed here from the run's SOC after each interval.
    window = w * np.sum(np.maximum(low - soc, 0) + np.maximum(soc - high, 0)) * dt / 3600
    terminal = wt * max(0.0, 60 - soc[-1])
    assert window > 0.1 and terminal > 0  # both terms are exercised
    total = sum(played["reward"])
    assert total == pytest.approx(-r.summary["energy"]["fuel_kwh"] - window - terminal, rel=1e-12)
    assert sum(i["soc_penalty_kwh"] for i in played["info"]) == pytest.approx(window, rel=1e-12)
    assert played["info"][-1]["terminal_penalty_kwh"] == pytest.approx(terminal, rel=1e-12)
    # Each action held for its 10 s period: the command column is the actions' controls repeated.
    n = len(soc)
    cmd = np.repeat([env.actions[a][0] for a in actions[: len(played["reward"])]], 10)[:n]
    assert np.array_equal(r["genset_cmd_kw"], cmd)
    assert len(played["reward"]) == -(-n // 10)


def test_reset_starts_the_same_episode_again(hevsim):
    env = EnergyManagementEnv(SCEN, decision_period_s=5.0, discrete=True)
    acts = np.random.default_rng(1).integers(env.action_space.n, size=2000)
    a, _ = play(env, acts)
    first = env.result()["soc_pct"]
    b, _ = play(env, acts)
    assert a["reward"] == b["reward"]
    assert np.array_equal(first, env.result()["soc_pct"])  # the first result's arrays outlive the reset


def test_actions_are_checked_and_clipped(hevsim):
    env = EnergyManagementEnv(SCEN, decision_period_s=1.0)
    env.reset(seed=0)
    env.step([1e6])  # beyond max: clipped to the gen-set's maximum
    assert env.column("genset_cmd_kw")[0] == env.action_space.high[0]
    with pytest.raises(ValueError):
        env.step([1.0, 2.0])
    with pytest.raises(hevsim.RunError, match="step 1 .*control is not finite"):
        env.step([float("nan")])
    denv = EnergyManagementEnv(SCEN, discrete=True)
    denv.reset()
    with pytest.raises(ValueError):
        denv.step(denv.action_space.n)
    with pytest.raises(ValueError, match="multiple of the time step"):
        EnergyManagementEnv(SCEN, decision_period_s=2.5)
    with pytest.raises(RuntimeError, match="needs it finished"):
        denv.result()

"""A Gymnasium-style environment over the kernel's own loop (kernel::Simulation, external decisions).

    env = hevsim.env.EnergyManagementEnv("scenarios/paper/eec_1lap_cs_rule_based.yaml", decision_period_s=10)
    obs, info = env.reset(seed=0)
    while True:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        if terminated or truncated:
            break
    env.result().summary["energy"]["fuel_kwh"]

Reward of a decision period (docs/python.md), in kWh (a negative energy):

    r = - sum_k fuel_kw[k] * dt / 3600
        - soc_penalty_kwh_per_pct_h * sum_k v[k] * dt / 3600
        - terminal_penalty_kwh_per_pct * max(0, terminal_soc_pct - soc_final)   (last period only)
    v[k] = max(0, soc_low_pct - soc[k]) + max(0, soc[k] - soc_high_pct)

over the intervals k of the period, soc[k] being the SOC after interval k. The sum of an episode's
rewards is minus the run's fuel energy minus the penalties (info holds each term).
"""
import itertools

import numpy as np

from . import _core
from .errors import InputError, RunError
from .result import Result
from .spaces import Box, Discrete

#: What each element of an observation is.
OBSERVATION_NAMES = ("soc_pct", "speed_mps", "accel_mps2", "wheel_power_kw", "time_fraction", "powertrain_mode", "engine")


class EnergyManagementEnv:
    """Energy management of one scenario as a reinforcement-learning environment.

    scenario, set, allow_scenario_code: as for ``hevsim.run``; its strategy section is not used
        (the agent decides), its powertrain's control space is the action space.
    decision_period_s: an action holds for this long (a multiple of the time step; the last period
        of a trip may be shorter).
    discrete: False: ``action_space`` is a Box over the control variables' [min, max] (actions are
        clipped to it, integer variables rounded); True: a Discrete over every combination of the
        variables' candidates (``env.actions[i]`` is the control of action i).
    soc_low_pct, soc_high_pct: the SOC window of the penalty. Default 12 and 17 %: the paper's CS
        window (section 3.2).
    soc_penalty_kwh_per_pct_h: weight of SOC outside the window. Default 500 kWh per %-point-hour:
        a point below the window for 10 s costs 1.4 kWh, against about 0.75 kWh of fuel for the
        gen-set to put that point back into the paper's 18.9 kWh pack (at about 25 % efficiency),
        so the window acts as a soft constraint.
    cs_threshold_pct: the recorded mode (``mode_cs``, which the reports use to split the trip into
        charge depleting and charge sustaining) turns 1 at the first interval that starts below it
        and stays 1, as strategy.rule_based's CD/CS rule. Default 14 %: the paper's (section 3.2).
    terminal_soc_pct, terminal_penalty_kwh_per_pct: charge a shortfall of the final SOC below
        terminal_soc_pct (default: the initial SOC) at this many kWh per point. Default 0 (off):
        the reward is then fuel and window only, as the issue states.

    Observation: float64 array of OBSERVATION_NAMES for the next interval (bounds from the trip).
    ``terminated`` at the end of the trip; ``truncated`` after ``max_decisions`` steps (if given).
    """

    metadata = {"render_modes": []}
    render_mode = None

    def __init__(self, scenario, decision_period_s=1.0, *, set=None, discrete=False, soc_low_pct=12.0, soc_high_pct=17.0,
                 soc_penalty_kwh_per_pct_h=500.0, cs_threshold_pct=14.0, terminal_soc_pct=None, terminal_penalty_kwh_per_pct=0.0,
                 max_decisions=None, allow_scenario_code=None):
        from . import _allowed
        # Why before the scenario is read: a bad argument is reported whatever the scenario.
        period = _number("decision_period_s", decision_period_s, low=0.0, open_low=True)
        soc_low_pct = _number("soc_low_pct", soc_low_pct, low=0.0, high=100.0)
        soc_high_pct = _number("soc_high_pct", soc_high_pct, low=0.0, high=100.0)
        if not soc_low_pct <= soc_high_pct:
            raise InputError(f"soc_low_pct: must be <= soc_high_pct (got {soc_low_pct} and {soc_high_pct})")
        self.soc_low_pct, self.soc_high_pct = soc_low_pct, soc_high_pct
        self.soc_penalty_kwh_per_pct_h = _number("soc_penalty_kwh_per_pct_h", soc_penalty_kwh_per_pct_h, low=0.0)
        self.cs_threshold_pct = _number("cs_threshold_pct", cs_threshold_pct, low=0.0, high=100.0)
        self.terminal_soc_pct = None if terminal_soc_pct is None else _number("terminal_soc_pct", terminal_soc_pct, low=0.0,
                                                                              high=100.0)
        self.terminal_penalty_kwh_per_pct = _number("terminal_penalty_kwh_per_pct", terminal_penalty_kwh_per_pct, low=0.0)
        self.max_decisions = None if max_decisions is None else _whole("max_decisions", max_decisions, low=1)
        self._sim = _core._Simulation(scenario, set, _allowed(allow_scenario_code), True)
        self.dt_s = self._sim.dt_s
        steps = period / self.dt_s
        self.steps_per_decision = int(round(steps)) if steps < 2**53 else 0
        if self.steps_per_decision < 1 or abs(steps - self.steps_per_decision) > 1e-9:
            raise InputError(f"decision_period_s: a positive multiple of the time step {self.dt_s} s (got {period})")
        self.decision_period_s = self.steps_per_decision * self.dt_s
        self.controls = self._sim.controls
        self.control_names = [c.name for c in self.controls]
        if not self._sim.has_battery:
            raise InputError("scenario: EnergyManagementEnv needs a powertrain with a battery (the SOC is observed)")
        if not self.controls:
            raise InputError("scenario: the scenario's powertrain has no control variables: nothing to decide")
        self._integer = np.array([c.integer for c in self.controls])
        low = np.array([c.min for c in self.controls], dtype=float)
        high = np.array([c.max for c in self.controls], dtype=float)
        self.discrete = bool(discrete)
        if self.discrete:
            cands = [list(c.candidates) if len(c.candidates) else [c.min, c.max] for c in self.controls]
            self.actions = [np.array(a, dtype=float) for a in itertools.product(*cands)]
            self.action_space = Discrete(len(self.actions))
        else:
            self.actions = None
            self.action_space = Box(low, high, names=self.control_names)
        self._sim.reset()
        d = self._sim.demand()
        speed, acc, wheel = d["speed_mps"], d["accel_mps2"], d["wheel_power_kw"]
        span = lambda a: (float(a.min()), float(a.max())) if len(a) else (0.0, 0.0)  # noqa: E731
        lo = [0.0, 0.0, span(acc)[0], span(wheel)[0], 0.0, 0.0, 0.0]
        hi = [100.0, span(speed)[1], span(acc)[1], span(wheel)[1], 1.0, float(self._sim.modes - 1), 2.0]
        self.observation_space = Box(lo, hi, names=OBSERVATION_NAMES)
        self.intervals = self._sim.intervals
        self._episode_started = False
        self._rng = np.random.default_rng()

    @property
    def np_random(self):
        return self._rng

    # -- Gymnasium API -------------------------------------------------------------------------

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            self.action_space.seed(seed)
            self.observation_space.seed(seed + 1)
        self._sim.reset()
        self._fuel = self._sim.column("fuel_kw")
        self._soc = self._sim.column("soc_pct")
        self._soc0 = self._sim.input().soc_pct
        self._decisions = 0
        self._cs = 0
        self._done = False
        self._episode_started = True
        self._last_obs = self._observe()
        return self._last_obs.copy(), self._info(0.0, 0.0, 0.0)

    def step(self, action):
        if not self._episode_started:
            raise RunError("step(): no episode has started; call reset() first")
        if self._done:
            raise RunError("step(): the episode has ended; call reset() for a new one")
        control = self._control(action)
        k0 = self._sim.next_step
        n = 0
        if not self._cs:
            # CD until an interval starts below the threshold: step one at a time until then.
            while n < self.steps_per_decision and not self._sim.done and self._sim.input().soc_pct >= self.cs_threshold_pct:
                n += self._sim.step(control, 1, 0)
            self._cs = int(n < self.steps_per_decision and not self._sim.done)
        if n < self.steps_per_decision:
            n += self._sim.step(control, self.steps_per_decision - n, self._cs)
        h = self.dt_s / 3600.0
        fuel_kwh = float(self._fuel[k0:k0 + n].sum()) * h
        soc = self._soc[k0:k0 + n]
        excess = np.maximum(self.soc_low_pct - soc, 0.0).sum() + np.maximum(soc - self.soc_high_pct, 0.0).sum()
        pen = self.soc_penalty_kwh_per_pct_h * float(excess) * h
        self._decisions += 1
        terminated = bool(self._sim.done)
        truncated = bool(not terminated and self.max_decisions is not None and self._decisions >= self.max_decisions)
        term_pen = 0.0
        if terminated:
            target = self._soc0 if self.terminal_soc_pct is None else float(self.terminal_soc_pct)
            term_pen = self.terminal_penalty_kwh_per_pct * max(0.0, target - float(self._soc[-1]))
            self._done = True
        if truncated:
            self._done = True
        reward = -fuel_kwh - pen - term_pen
        self._last_obs = self._observe()
        return self._last_obs.copy(), reward, terminated, truncated, self._info(fuel_kwh, pen, term_pen)

    def render(self):
        return None

    def close(self):
        pass

    # -- hevsim extras -------------------------------------------------------------------------

    def result(self):
        """The finished episode as a :class:`hevsim.Result` (summary.json, time series), as a run
        with these commands would give it; only once the episode has terminated."""
        if self._sim.next_step != self.intervals:
            raise RunError(f"result(): the episode is at interval {self._sim.next_step} of {self.intervals}; result() needs it finished")
        return Result(self._sim.finish())

    def column(self, name):
        """A live read-only view of one time-series column of the current episode."""
        return self._sim.column(name)

    @property
    def step_index(self):
        """The next interval of the trip."""
        return self._sim.next_step

    def _control(self, action):
        if self.discrete:
            if not self.action_space.contains(action):
                raise InputError(f"action: {_excerpt(action)} is not in {self.action_space}")
            return self.actions[int(action)]
        a = np.asarray(action, dtype=float).reshape(-1)
        if a.shape != self.action_space.shape:
            raise InputError(f"action: of shape {a.shape}; the action space is {self.action_space}")
        a = np.clip(a, self.action_space.low, self.action_space.high)
        if self._integer.any():
            a = np.where(self._integer, np.round(a), a)
        return a

    def _observe(self):
        if self._sim.done:
            last = self._last_obs if hasattr(self, "_last_obs") else np.zeros(len(OBSERVATION_NAMES))
            obs = last.copy()
            obs[0] = float(self._soc[-1])
            obs[4] = 1.0
            return obs
        i = self._sim.input()
        return np.array([i.soc_pct, i.speed_mps, i.accel_mps2, i.wheel_power_kw, i.step / self.intervals,
                         float(i.powertrain_mode), float(i.engine)])

    def _info(self, fuel_kwh, pen, term_pen):
        return {"fuel_kwh": fuel_kwh, "soc_penalty_kwh": pen, "terminal_penalty_kwh": term_pen,
                "step": self._sim.next_step, "decisions": self._decisions}


def _number(name, value, *, low=None, high=None, open_low=False):
    """``value`` as a finite float within [low, high] (low excluded with ``open_low``); else
    InputError naming the argument."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{name}: a number (got {_excerpt(value)}, a Python {type(value).__name__})")
    v = float(value)
    below = low is not None and (v <= low if open_low else v < low)
    if not np.isfinite(v) or below or (high is not None and v > high):
        lo = "" if low is None else f"{'>' if open_low else '>='} {low}"
        hi = "" if high is None else f"<= {high}"
        limits = " and ".join(x for x in (lo, hi) if x)
        raise InputError(f"{name}: a finite number{' ' + limits if limits else ''} (got {_excerpt(value)})")
    return v


def _whole(name, value, *, low):
    """``value`` as an int >= low; else InputError naming the argument."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise InputError(f"{name}: a whole number (got {_excerpt(value)}, a Python {type(value).__name__})")
    if value < low:
        raise InputError(f"{name}: a whole number >= {low} (got {int(value)})")
    return int(value)


def _excerpt(value, n=40):
    """A short printable repr of an argument for a message."""
    r = "".join(c if c.isprintable() else "?" for c in repr(value)[:n + 1])
    return r if len(r) <= n else r[:n] + "..."

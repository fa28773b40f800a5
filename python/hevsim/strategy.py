"""Strategies written in Python."""


class Strategy:
    """Base class of a Python strategy.

    The kernel calls it exactly as it calls a C++ strategy plugin (roles.hpp):

    - ``check(plan)`` once when the plant is built (``plan`` without the trip: ``intervals == 0``):
      raise ``hevsim.ConfigError`` (or any exception) when the powertrain lacks a control you need;
    - ``prepare(plan)`` before every run, with the whole trip: ``plan.demand`` (arrays per
      interval), ``plan.controls`` (the control space), ``plan.powertrain.evaluate(k, mode, control)``,
      ``plan.battery.predict(...)``; planners solve here;
    - ``decide(inp) -> control`` every interval: ``inp`` is a ``hevsim.Input`` (step, time_s, dt_s,
      soc_pct, speed_mps, accel_mps2, wheel_power_kw, powertrain_mode, engine; a cycle's channels,
      such as a prescribed gear, are in ``plan.demand["channels"]``); return a number
      (one control variable), a sequence (one value per variable, in control-space order), a dict
      ``{name: value}`` or ``hevsim.Output(control, mode)`` (mode 1 = charge sustaining, recorded
      in ``mode_cs``);
    - ``summary() -> dict`` after the run (goes into summary.json's ``strategy`` section).

    The plan and its powertrain, battery and OBD views work only during the run they belong to.
    """

    def check(self, plan):
        pass

    def prepare(self, plan):
        pass

    def decide(self, inp):
        raise NotImplementedError("a hevsim.Strategy needs decide(inp)")

    def summary(self):
        return {}

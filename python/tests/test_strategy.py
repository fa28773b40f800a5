"""Python strategies: the rule-based thermostat in Python gives the C++ plugin's run; the plan's
powertrain and battery are the models the run steps; errors are named; every architecture."""
import os
import sys

import hevsim
import numpy as np
import pytest

from conftest import PAPER, scenario

FIXTURES = os.path.join(os.path.dirname(__file__), "fixtures")
sys.path.insert(0, FIXTURES)
from thermostat import Broken, Thermostat  # noqa: E402

# The paper's runs, and one with a narrow window where the minimum on and off times decide.
RULE_BASED = [("eec_3lap_rule_based", None), ("eec_1lap_cs_rule_based", None), ("eec_1lap_cs_rule_based_obd", None),
              ("eec_1lap_cs_rule_based", {"strategy.soc_high_pct": 14.05, "strategy.min_on_time_s": 30, "strategy.min_off_time_s": 20})]
SHARED = ("cycle", "energy", "soc", "powertrain", "battery", "obd", "ec", "scenario")


def params_of(hevsim, path, sets=None):
    p = dict(hevsim.validate(path, set=sets)["strategy"])
    del p["type"]
    return p


def assert_same_run(a, b, tol=1e-12):
    assert list(a.timeseries) == list(b.timeseries)
    for k in a.timeseries:
        x, y = a[k], b[k]
        assert np.max(np.abs(x - y), initial=0.0) <= tol * max(1.0, np.max(np.abs(x), initial=0.0)), k


@pytest.mark.parametrize("name,sets", RULE_BASED, ids=[n + ("_narrow" if s else "") for n, s in RULE_BASED])
def test_thermostat_in_python_equals_the_plugin(hevsim, name, sets):
    path = os.path.join(PAPER, name + ".yaml")
    cpp = hevsim.run(path, set=sets)
    py = hevsim.run(path, set=sets, strategy=Thermostat(**params_of(hevsim, path, sets)))
    if sets:  # many short on/off cycles, so the minimum on and off times decide
        assert cpp.summary["strategy"]["genset_starts_commanded"] > 20
    assert_same_run(cpp, py)
    for k in SHARED:
        assert py.summary.get(k) == cpp.summary.get(k), k
    for k in ("cs_entered", "genset_starts_commanded", "genset_stops_commanded", "soc_floor_crossings", "mode_switches"):
        assert py.summary["strategy"][k] == cpp.summary["strategy"][k], k
    assert py.summary["strategy"]["type"] == "strategy.python"
    assert py.summary["strategy"]["class"] == "thermostat.Thermostat"
    assert py.resolved["strategy"] == {"type": "strategy.python", "module": "thermostat", "class": "Thermostat"}


def test_strategy_python_in_a_scenario_needs_the_opt_in(hevsim, monkeypatch):
    path = os.path.join(FIXTURES, "eec_3lap_python_thermostat.yaml")
    monkeypatch.delenv("HEVSIM_ALLOW_SCENARIO_PLUGINS", raising=False)
    with pytest.raises(hevsim.ConfigError) as e:
        hevsim.run(path)
    (d,) = e.value.diagnostics
    lines = open(path).read().split("\n")
    line = next(i for i, s in enumerate(lines) if "type: strategy.python" in s)
    assert (d.file, d.line, d.column) == (path, line + 1, lines[line].index("strategy.python") + 1)
    assert d.path == "strategy.type" and "opt-in" not in d.message and "HEVSIM_ALLOW_SCENARIO_PLUGINS=1" in d.message

    cpp = hevsim.run(os.path.join(PAPER, "eec_3lap_rule_based.yaml"))
    py = hevsim.run(path, allow_scenario_code=True)
    assert_same_run(cpp, py)
    assert py.summary["energy"] == cpp.summary["energy"]
    assert py.resolved["strategy"]["params"]["operating_point_kw"] == 27
    monkeypatch.setenv("HEVSIM_ALLOW_SCENARIO_PLUGINS", "1")
    assert hevsim.run(path).summary["energy"] == cpp.summary["energy"]


def test_strategy_python_errors_point_at_the_scenario(hevsim, tmp_path):
    base = os.path.join(PAPER, "eec_1lap_cs_rule_based.yaml")
    f = tmp_path / "s.yaml"
    f.write_text(f"hevsim: 1\nextends: {base}\nstrategy:\n  type: strategy.python\n  module: no_such_module_here\n  class: X\n")
    with pytest.raises(hevsim.ConfigError) as e:
        hevsim.run(f, allow_scenario_code=True)
    (d,) = e.value.diagnostics
    assert (d.file, d.line, d.column, d.path) == (str(f), 5, 11, "strategy.module")
    assert "cannot import module 'no_such_module_here'" in d.message
    f.write_text(f"hevsim: 1\nextends: {base}\nstrategy:\n  type: strategy.python\n  module: thermostat\n  class: Thermostat\n"
                 "  params: {no_such_param: 1}\n")
    (tmp_path / "thermostat.py").write_text(open(os.path.join(FIXTURES, "thermostat.py")).read())
    with pytest.raises(hevsim.ConfigError) as e:
        hevsim.run(f, allow_scenario_code=True)
    assert e.value.diagnostics[0].path == "strategy.params" and "no_such_param" in e.value.diagnostics[0].message


def test_check_refuses_a_powertrain_without_the_control(hevsim):
    with pytest.raises(hevsim.ConfigError) as e:
        hevsim.run(scenario("examples", "parallel_hev_jn1015.yaml"), strategy=Thermostat())
    (d,) = e.value.diagnostics
    assert d.path == "strategy.type" and "genset_cmd_kw" in d.message


def test_a_python_exception_stops_the_run_and_is_its_cause(hevsim):
    path = os.path.join(PAPER, "eec_1lap_cs_rule_based.yaml")
    with pytest.raises(hevsim.RunError) as e:
        hevsim.run(path, strategy=Broken(at=7, raises=True))
    assert "step 7" in str(e.value) and "strategy.python" in str(e.value)
    assert isinstance(e.value.__cause__, ValueError) and "bad luck at step 7" in str(e.value.__cause__)
    class Interrupted(hevsim.Strategy):
        def decide(self, inp):
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):  # Ctrl-C in a Python strategy stops the run as Ctrl-C
        hevsim.run(path, strategy=Interrupted())
    with pytest.raises(hevsim.RunError, match="control is not finite"):
        hevsim.run(path, strategy=Broken(at=3, returns=float("nan")))
    with pytest.raises(hevsim.RunError, match="2 control values given, the powertrain has 1"):
        hevsim.run(path, strategy=Broken(at=3, returns=[1.0, 2.0]))
    with pytest.raises(hevsim.RunError, match="a control is a number"):
        hevsim.run(path, strategy=Broken(at=3, returns="on"))
    with pytest.raises(hevsim.RunError, match="unknown control 'power'"):
        hevsim.run(path, strategy=Broken(at=3, returns={"power": 1.0}))


class Recorder(hevsim.Strategy):
    """Runs the thermostat and asks the plan what each of its decisions would do."""

    def __init__(self, **kw):
        self.inner = Thermostat(**kw)

    def prepare(self, plan):
        self.inner.prepare(plan)
        self.plan = plan
        self.pt = plan.powertrain
        self.pt_losses = self.pt.loss_names()
        self.evaluated, self.inputs, self.predicted = [], [], []
        self.pt.plan_controls([[c] for c in plan.controls[0].candidates])

    def decide(self, inp):
        out = self.inner.decide(inp)
        self.inputs.append(inp)
        f = self.pt.evaluate(inp.step, inp.powertrain_mode, out.control[:1])
        self.evaluated.append(f)
        # battery.rint has no memory: from the SOC before the interval and the power drawn in it,
        # predict() gives the SOC the run's step will give.
        self.predicted.append(self.plan.battery.predict(inp.soc_pct, f.battery_kw, inp.dt_s))
        return out


def test_the_plan_is_the_model_the_run_steps(hevsim):
    path = os.path.join(PAPER, "eec_1lap_cs_rule_based.yaml")
    rec = Recorder(**params_of(hevsim, path))
    r = hevsim.run(path, strategy=rec)
    # roles.hpp, per interval: fuel + battery = wheel + sum(losses) + accessories + OBD.
    losses = sum(r[n + "_loss_kw"] for n in rec.pt_losses)
    balance = r["fuel_kw"] + r["battery_kw"] - r["wheel_delivered_kw"] - losses - r["accessory_kw"] - r["obd_kw"]
    assert np.max(np.abs(balance)) < 1e-9
    ev = rec.evaluated
    assert len(ev) == len(r["fuel_kw"])
    # No OBD and no accessories: the planned flows are the stepped ones wherever the battery's
    # limits do not bind (evaluate() leaves them to the battery; the run caps regen by the charge
    # headroom and the drive by the discharge headroom: trace miss), up to the order of the sums.
    free = (r["battery_unmet_kw"] == 0) & (r["wheel_power_kw"] >= 0) & (r["trace_miss_kw"] == 0)
    assert free.mean() > 0.6
    assert np.array_equal(np.array([f.fuel_kw for f in ev])[free], r["fuel_kw"][free])
    assert np.max(np.abs(np.array([f.battery_kw for f in ev])[free] - r["battery_kw"][free])) < 1e-12
    assert np.array_equal(np.array([f.engine for f in ev]), r["engine_state"])
    # What decide saw: the SOC before each interval, the trip's speed and the previous engine state.
    soc_before = np.concatenate([[r.summary["soc"]["initial_pct"]], r["soc_pct"][:-1]])
    assert np.array_equal([i.soc_pct for i in rec.inputs], soc_before)
    assert np.array_equal([i.speed_mps for i in rec.inputs], r["speed_mps"])
    assert np.array_equal([i.engine for i in rec.inputs][1:], r["engine_state"][:-1])
    ok = np.array([p[0] for p in rec.predicted])
    assert ok[free].all()
    assert np.max(np.abs(np.array([p[1] for p in rec.predicted])[free] - r["soc_pct"][free])) <= 1e-12
    with pytest.raises(ValueError, match="run that has ended"):
        rec.plan.battery  # the plan ended with the run


class Default(hevsim.Strategy):
    """The powertrain's default control every interval: the run without a strategy."""

    def prepare(self, plan):
        self.c = plan.powertrain.default_control()

    def decide(self, inp):
        return self.c


@pytest.mark.parametrize("path,sets", [
    (scenario("examples", "parallel_hev_jn1015.yaml"), None),
    (scenario("examples", "parallel_hev_jn1015.yaml"), {"powertrain.gear_source": "control"}),
    (scenario("examples", "conventional_udds.yaml"), None),
    (scenario("examples", "conventional_udds.yaml"), {"powertrain.gear_source": "control"}),
], ids=["parallel", "parallel_gear_control", "conventional", "conventional_gear_control"])
def test_every_architecture_takes_a_python_strategy(hevsim, path, sets):
    ref = hevsim.run(path, set=sets)
    py = hevsim.run(path, set=sets, strategy=Default())
    assert_same_run(ref, py, tol=0)
    assert py.summary["energy"] == ref.summary["energy"]


class Points(hevsim.Strategy):
    """Records the powertrain's declared joint control points; drives the default control."""

    def prepare(self, plan):
        self.points = plan.powertrain.control_points()
        self.names = plan.control_names
        self.c = plan.powertrain.default_control()

    def decide(self, inp):
        return self.c


def test_control_points_are_the_declared_joint_points(hevsim):
    # docs/architectures.md: the power-split offers engine off (0, 0) and 12 speeds x 20 torques.
    p = Points()
    hevsim.run(scenario("examples", "power_split_prius_udds_ecms.yaml"), strategy=p)
    assert len(p.points) == 1 + 12 * 20
    assert all(len(c) == len(p.names) == 2 for c in p.points)
    assert [0.0, 0.0] in [list(c) for c in p.points]
    assert len({tuple(c) for c in p.points}) == len(p.points)
    # The series powertrain's space is the product of its one variable's candidates: none declared.
    s = Points()
    hevsim.run(os.path.join(PAPER, "eec_1lap_cs_rule_based.yaml"), strategy=s)
    assert s.points == []

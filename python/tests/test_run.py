"""hevsim.run against the CLI: the same summary.json and time series for every paper scenario;
results share memory with the kernel; out= writes the CLI's folder; scenarios from dicts."""
import filecmp
import gc
import glob
import json
import os
import threading

import numpy as np
import pytest

from conftest import PAPER, cli_run, read_csv, scenario

PAPER_SCENARIOS = sorted(glob.glob(os.path.join(PAPER, "*.yaml")))


@pytest.mark.parametrize("path", PAPER_SCENARIOS, ids=[os.path.basename(p)[:-5] for p in PAPER_SCENARIOS])
def test_paper_scenario_equals_cli(hevsim, tmp_path, path):
    summary, series = cli_run(path, tmp_path / "cli")
    r = hevsim.run(path)
    assert r.summary == summary
    assert list(r.timeseries) == list(series)
    for name, col in series.items():
        # timeseries.csv holds the shortest round-trip text of each double: equal, not close.
        assert np.array_equal(r.timeseries[name], col), name


def test_out_writes_the_cli_folder(hevsim, tmp_path):
    path = os.path.join(PAPER, "eec_1lap_cs_rule_based.yaml")
    cli_run(path, tmp_path / "cli")
    r = hevsim.run(path, out=tmp_path / "py")
    assert r.out == str(tmp_path / "py")
    for f in ("summary.json", "timeseries.csv", "scenario.resolved.yaml"):
        assert filecmp.cmp(tmp_path / "cli" / f, tmp_path / "py" / f, shallow=False), f
    with pytest.raises(FileExistsError):
        hevsim.run(path, out=tmp_path / "py")
    hevsim.run(path, out=tmp_path / "py", force=True)
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".")]  # no temporaries left


def test_set_overrides_as_the_cli(hevsim, tmp_path):
    path = os.path.join(PAPER, "eec_1lap_cs_rule_based.yaml")
    summary, _ = cli_run(path, tmp_path / "cli", "strategy.operating_point_kw=25", "battery.initial_soc_pct=15")
    a = hevsim.run(path, set={"strategy.operating_point_kw": 25, "battery.initial_soc_pct": 15.0})
    b = hevsim.run(path, set=["strategy.operating_point_kw=25", "battery.initial_soc_pct=15"])
    assert a.summary == summary == b.summary
    assert a.resolved["strategy"]["operating_point_kw"] == 25
    assert summary["soc"]["initial_pct"] == 15


def test_timeseries_are_views_that_keep_the_run(hevsim):
    r = hevsim.run(os.path.join(PAPER, "eec_cycle_analysis.yaml"))
    a = r.timeseries["wheel_power_kw"]
    assert not a.flags.writeable and not a.flags.owndata and a.dtype == np.float64
    assert np.shares_memory(a, r.timeseries["wheel_power_kw"])
    with pytest.raises(ValueError):
        a[0] = 1.0
    first = a.copy()
    del r
    gc.collect()
    # The array alone keeps the run's memory: reading it after the result is gone is fine.
    hevsim.run(os.path.join(PAPER, "eec_cycle_analysis.yaml"), set={"vehicle.mass_kg": 1500})
    assert np.array_equal(a, first)


def test_to_pandas_matches_read_csv(hevsim, tmp_path):
    pd = pytest.importorskip("pandas")
    path = os.path.join(PAPER, "eec_1lap_cs_ecms.yaml")
    cli_run(path, tmp_path / "cli")
    df = hevsim.run(path).to_pandas()
    ref = pd.read_csv(tmp_path / "cli" / "timeseries.csv", float_precision="round_trip").astype(float)
    pd.testing.assert_frame_equal(df, ref, check_exact=True)


def test_dict_scenario_equals_the_file(hevsim, monkeypatch):
    yaml = pytest.importorskip("yaml")
    path = os.path.join(PAPER, "eec_1lap_cs_rule_based.yaml")
    with open(path) as f:
        d = yaml.safe_load(f)
    monkeypatch.chdir(PAPER)  # a dict's file names (extends, data) are relative to the current folder
    r = hevsim.run(d)
    ref = hevsim.run(path)
    s, t = dict(r.summary), dict(ref.summary)
    s["scenario"] = {k: v for k, v in s["scenario"].items() if k != "file"}
    t["scenario"] = {k: v for k, v in t["scenario"].items() if k != "file"}
    assert s == t
    assert "file" not in r.summary["scenario"]
    assert r.resolved == ref.resolved
    for k in ref.timeseries:
        assert np.array_equal(r[k], ref[k]), k


def test_resolved_is_the_resolved_yaml(hevsim, tmp_path):
    yaml = pytest.importorskip("yaml")
    path = os.path.join(PAPER, "eec_3lap_dp_cs.yaml")
    r = hevsim.run(path, out=tmp_path / "o")
    with open(tmp_path / "o" / "scenario.resolved.yaml") as f:
        assert yaml.safe_load(f) == r.resolved


def test_threads_give_the_sequential_results(hevsim):
    # Correctness only (the speed-up is a benchmark: bench/python_threads.py).
    paths = [os.path.join(PAPER, "eec_3lap_dp_cs.yaml"), os.path.join(PAPER, "eec_3lap_rule_based.yaml")] * 2
    seq = [hevsim.run(p).summary for p in paths]
    out = [None] * len(paths)

    def work(i):
        out[i] = hevsim.run(paths[i]).summary

    ts = [threading.Thread(target=work, args=(i,)) for i in range(len(paths))]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    # strategy.dp says how many threads its backward pass ran on: solves at once share the cores,
    # so that count differs; nothing else may (the solution does not depend on it).
    for s in seq + out:
        s.get("strategy", {}).pop("threads", None)
    assert out == seq


def test_plugins_and_describe(hevsim):
    types = [p["type"] for p in hevsim.plugins()]
    assert "strategy.rule_based" in types and "strategy.python" in types and "powertrain.series" in types
    assert all(p["role"] == "strategy" for p in hevsim.plugins("strategy"))
    d = hevsim.describe("strategy.rule_based")
    op = next(p for p in d["params"] if p["key"] == "operating_point_kw")
    assert op["unit"] == "kW" and op["default"] == 20
    with pytest.raises(ValueError, match="did you mean 'strategy.rule_based'"):
        hevsim.describe("strategy.rule_basd")


def test_validate_returns_the_resolved_scenario(hevsim):
    res = hevsim.validate(os.path.join(PAPER, "eec_1lap_cs_dp.yaml"))
    assert res["strategy"]["type"] == "strategy.dp" and res["hevsim"] == 1
    frag = hevsim.validate(scenario("components", "battery_lfp_18p9kwh.yaml"), fragment=True)
    assert "battery" in frag


def test_matrix_run_equals_the_cli(hevsim, tmp_path):
    import subprocess
    from conftest import HEVSIM
    m = scenario("matrix", "cycles.yaml")
    subprocess.run([HEVSIM, "matrix", "run", m, "--out", str(tmp_path / "cli"), "-q"], check=True)
    with open(tmp_path / "cli" / "results.json") as f:
        cli = json.load(f)
    res = hevsim.matrix.run(m, jobs=2)
    assert res.out is None and len(res) == len(cli["cases"]) == 20
    strip = lambda rows: [{k: v for k, v in r.items() if k != "seconds"} for r in rows]  # noqa: E731
    assert strip(res.rows) == strip(cli["cases"])
    assert res.summaries["base-udds__mass_kg-2100"]["cycle"]["distance_km"] == res["base-udds__mass_kg-2100"]["metrics"]["cycle.distance_km"]
    df = pytest.importorskip("pandas") and res.to_pandas()
    assert df.loc["base-hwfet__mass_kg-2800", "cycle.distance_km"] == res["base-hwfet__mass_kg-2800"]["metrics"]["cycle.distance_km"]


def test_to_pandas_says_how_to_get_pandas(hevsim, monkeypatch):
    import sys
    monkeypatch.setitem(sys.modules, "pandas", None)  # as if pandas were not installed
    r = hevsim.run(os.path.join(PAPER, "eec_cycle_analysis.yaml"))
    with pytest.raises(ImportError, match="python3-pandas"):
        r.to_pandas()
    assert len(r.timeseries["time_s"]) == r.summary["scenario"]["intervals"]

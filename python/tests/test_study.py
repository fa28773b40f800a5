"""hevsim.gap and hevsim.tune against the CLI: the same gap.json and the same tune.json best, a
dict tuning file equal to its file, and located errors from a bad one."""
import json
import os
import subprocess

import pytest

from conftest import HEVSIM, PAPER

BASE = os.path.join(PAPER, "eec_1lap_cs_rule_based.yaml")


def test_gap_equals_the_cli(hevsim, tmp_path):
    hevsim.run(BASE, out=tmp_path / "rb")
    hevsim.run(os.path.join(PAPER, "eec_1lap_cs_dp.yaml"), out=tmp_path / "dp")
    g = hevsim.gap(tmp_path / "rb", tmp_path / "dp")
    subprocess.run([HEVSIM, "gap", str(tmp_path / "rb"), str(tmp_path / "dp"), "--out", str(tmp_path / "g"), "-q"],
                   check=True)
    with open(tmp_path / "g" / "gap.json") as f:
        assert g == json.load(f)
    total = sum(t["fuel_kwh"] for t in g["terms"]) + g["residual_kwh"]
    assert total == pytest.approx(g["soc_corrected_difference_kwh"], abs=1e-9)
    hevsim.run(os.path.join(os.path.dirname(PAPER), "examples", "parallel_hev_jn1015_rule_based.yaml"),
               out=tmp_path / "par")
    with pytest.raises(hevsim.InputError, match="not the same trip"):
        hevsim.gap(tmp_path / "rb", tmp_path / "par")


TUNING = {
    "hevsim_tune": 1,
    "base": BASE,
    "parameters": [{"key": "strategy.operating_point_kw", "min": 15, "max": 27.5},
                   {"key": "strategy.soc_high_pct", "min": 14.5, "max": 17}],
    "objective": "soc_corrected_fuel_wh_per_km",
    "correction_efficiency": 0.25,
    "constraints": ["soc.max_pct <= 16.5"],
    "algorithm": {"global_evaluations": 200, "local_evaluations": 60},
}


def test_tune_dict_equals_the_cli_on_its_file(hevsim, tmp_path):
    import yaml
    f = tmp_path / "t.tune.yaml"
    f.write_text(yaml.safe_dump(TUNING))
    subprocess.run([HEVSIM, "tune", str(f), "--out", str(tmp_path / "cli"), "--jobs", "2", "-q", "--no-plot"],
                   check=True)
    with open(tmp_path / "cli" / "tune.json") as fh:
        cli = json.load(fh)
    r = hevsim.tune(TUNING, out=tmp_path / "py", jobs=2)
    assert r["best"] == cli["best"]
    assert [c["tuned"] for c in r["cases"]] == [c["tuned"] for c in cli["cases"]]
    assert r["best"]["feasible"]
    assert os.path.exists(tmp_path / "py" / "tuned.yaml")
    assert hevsim.tune(f, check=True)["checked"]


def test_tune_bad_dict_is_a_located_config_error(hevsim, tmp_path):
    bad = dict(TUNING, parameters=[{"key": "strategy.soc_hihg_pct", "min": 17, "max": 14}])
    with pytest.raises(hevsim.ConfigError) as e:
        hevsim.tune(bad, out=tmp_path / "bad")
    paths = [d.path for d in e.value.diagnostics]
    assert "parameters[0].key" in paths
    assert not os.path.exists(tmp_path / "bad")

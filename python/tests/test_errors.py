"""Configuration errors: from a dict they carry key paths, from a file file:line:col, with the
CLI's text; the opt-in for code named by scenarios; plugin errors have their own class."""
import os
import subprocess

import pytest

from conftest import BUILD, HEVSIM, PAPER

BASE = os.path.join(PAPER, "eec_1lap_cs_rule_based.yaml")


def test_dict_errors_carry_key_paths(hevsim, monkeypatch):
    monkeypatch.chdir(PAPER)
    bad = {
        "hevsim": 1,
        "extends": "eec_1lap_cs_rule_based.yaml",
        "battery": {"capacity_kwh": -3, "initial_soc_pct": "14"},
        "strategy": {"soc_hihg_pct": 17},
        "vehicle": {"mass_kg": {1, 2}},
    }
    with pytest.raises(hevsim.ConfigError) as e:
        hevsim.run(bad)
    diags = {d.path: d for d in e.value.diagnostics}
    assert "vehicle.mass_kg" in diags and "Python set" in diags["vehicle.mass_kg"].message
    assert len(e.value.diagnostics) == 1  # a value Python cannot express in a scenario stops at the conversion
    del bad["vehicle"]
    with pytest.raises(hevsim.ConfigError) as e:
        hevsim.run(bad)
    diags = {d.path: d for d in e.value.diagnostics}
    assert set(diags) == {"battery.capacity_kwh", "battery.initial_soc_pct", "strategy.soc_hihg_pct"}
    cap = diags["battery.capacity_kwh"]
    assert (cap.file, cap.line, cap.column) == ("<dict:battery.capacity_kwh>", None, None)
    assert cap.message.endswith("(got -3)")
    # A string is a string, as quoted YAML is: "14" is not a number.
    assert diags["battery.initial_soc_pct"].message.startswith("expected a number") and '(got "14")' in diags["battery.initial_soc_pct"].message
    assert "did you mean 'soc_high_pct'" in diags["strategy.soc_hihg_pct"].message
    assert str(cap) == "<dict:battery.capacity_kwh>: error: battery.capacity_kwh: " + cap.message
    assert str(e.value).endswith("3 errors; nothing was run")


def test_file_errors_carry_file_line_column_as_the_cli(hevsim, tmp_path):
    f = tmp_path / "bad.yaml"
    text = (f"hevsim: 1\nextends: {BASE}\nbattery:\n  capacity_kwh: -3\nstrategy:\n  operating_point_kw: lots\n"
            "  soc_hihg_pct: 17\n")
    f.write_text(text)
    with pytest.raises(hevsim.ConfigError) as e:
        hevsim.validate(f)
    lines = text.split("\n")
    where = {}
    for d in e.value.diagnostics:
        where[d.path] = (d.file, d.line, d.column)
    # 1-based line and column of the value (or of the key, for an unknown key), found in the text here.
    def at(token, line_no):
        return (str(f), line_no, lines[line_no - 1].index(token) + 1)
    assert where == {"battery.capacity_kwh": at("-3", 4), "strategy.operating_point_kw": at("lots", 6),
                     "strategy.soc_hihg_pct": at("soc_hihg_pct", 7)}
    cli = subprocess.run([HEVSIM, "validate", str(f)], capture_output=True, text=True)
    assert cli.returncode == 2
    assert cli.stderr.strip().split("\n") == str(e.value).split("\n")


def test_set_errors_point_at_the_override(hevsim):
    with pytest.raises(hevsim.ConfigError) as e:
        hevsim.run(BASE, set={"battery.capacity_kwh": -3})
    (d,) = e.value.diagnostics
    assert d.path == "battery.capacity_kwh" and d.file == "<--set battery.capacity_kwh=-3>"
    assert (d.line, d.column) == (1, len("battery.capacity_kwh=") + 1)
    with pytest.raises(hevsim.InputError, match="^set: "):
        hevsim.run(BASE, set="battery.capacity_kwh=3")


def test_plugin_paths_need_the_opt_in(hevsim, tmp_path, monkeypatch):
    monkeypatch.delenv("HEVSIM_ALLOW_SCENARIO_PLUGINS", raising=False)
    bad_dir = os.path.join(BUILD, "tests", "bad_plugins", "no_manifest")
    f = tmp_path / "s.yaml"
    f.write_text(f"hevsim: 1\nextends: {BASE}\nplugin_paths: [{bad_dir}]\n")
    with pytest.raises(hevsim.ConfigError) as e:
        hevsim.run(f)
    (d,) = e.value.diagnostics
    assert (d.path, d.line, d.column) == ("plugin_paths", 3, 15) and "opt-in" in d.message
    # Allowed: the folder is loaded, and its library without a manifest is a plugin error.
    with pytest.raises(hevsim.PluginError, match="no hevsim manifest"):
        hevsim.run(f, allow_scenario_code=True)


def test_unknown_type_lists_the_known_ones(hevsim):
    with pytest.raises(hevsim.ConfigError) as e:
        hevsim.validate(BASE, set={"strategy.type": "strategy.rule_basd"})
    (d,) = e.value.diagnostics
    assert d.path == "strategy.type" and "did you mean 'strategy.rule_based'" in d.message and "strategy.python" in d.message


def test_bad_scenario_argument(hevsim):
    with pytest.raises(hevsim.InputError, match="^scenario: a file path or a dict"):
        hevsim.run(42)
    with pytest.raises(hevsim.ConfigError) as e:
        hevsim.run("/no/such/file.yaml")
    assert e.value.diagnostics[0].file == "/no/such/file.yaml"

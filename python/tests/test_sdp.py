"""hevsim.sdp.train and describe against the CLI: the same policy as `hevsim sdp train` (but for
its solve time and thread count), the report's figures as the file records them, the policy runs
from Python, and broken inputs raise located ConfigErrors."""
import json
import os
import subprocess

import pytest

import hevsim
from conftest import HEVSIM, SRC, scenario

PARALLEL = scenario("sdp", "parallel_cs.sdp.yaml")


def _parts(path):
    """A policy file's header without its solve time and thread count, and its arrays' bytes (each
    array starts at the next multiple of 8 bytes, so the header's length moves them)."""
    with open(path, "rb") as f:
        b = f.read()
    i = b.index(b"\nend\n") + 5
    head = [line for line in b[:i].split(b"\n") if not line.startswith((b"solve_time_s ", b"threads "))]
    size = {b"u8": 1, b"u16": 2, b"u32": 4, b"u64": 8, b"f64": 8}
    arrays, at = [], i
    for line in head:
        if line.startswith(b"array "):
            _, name, kind, count = line.split(b" ")
            at = (at + 7) // 8 * 8
            n = size[kind] * int(count)
            arrays.append((name, b[at:at + n]))
            at += n
    return head, arrays, at == len(b)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    d = tmp_path_factory.mktemp("sdp")
    report = hevsim.sdp.train(PARALLEL, out=d / "py.policy", threads=2)
    subprocess.run([HEVSIM, "sdp", "train", PARALLEL, "--out", str(d / "cli.policy"), "-j", "1", "-q"], check=True)
    return d, report


def test_train_equals_the_cli(trained):
    d, _ = trained
    assert _parts(d / "py.policy") == _parts(d / "cli.policy")


def test_report_and_describe_agree(trained):
    d, report = trained
    header = hevsim.sdp.describe(d / "py.policy")
    assert report["converged"] is True and header["converged"] is True
    assert report["iterations"] == header["iterations"] > 0
    assert report["residual_kwh"] <= 1e-6  # the training file's default tolerance_kwh
    assert report["driving_states"] == header["states"] <= report["bins"]
    # 3 training cycles: UDDS 1370, HWFET 766 and the 10-15 mode 661 samples, one interval fewer each.
    assert [t["intervals"] for t in report["training"]] == [1369, 765, 660]
    assert header["training"] == [[1369, "udds"], [765, "hwfet"], [660, "jn1015_with_gears.csv"]]
    assert header["powertrain_type"] == "powertrain.parallel" and header["soc_grid_pct"] == [45, 65, 200]
    assert report["threads"] == 2 and report["solve_seconds"] > 0
    assert os.path.getsize(d / "py.policy") == report["policy_bytes"]


def test_the_policy_runs_from_python(trained, tmp_path):
    d, _ = trained
    r = hevsim.run(scenario("sdp", "parallel_cs_sdp.yaml"), set={"strategy.policy": str(d / "py.policy")})
    rb = hevsim.run(scenario("sdp", "parallel_cs_rule_based.yaml"))
    fuel = lambda res: res.summary["ec"]["paper_trip_level"]["cs_fuel_corrected_kwh"]
    assert r.summary["strategy"]["policy_name"] == "parallel_cs"
    assert fuel(r) < fuel(rb)  # UDDS is a training cycle


def test_without_out_nothing_is_written(tmp_path):
    report = hevsim.sdp.train(PARALLEL, threads=1)
    assert report["converged"] and report["policy"] == "" and not os.listdir(tmp_path)


def test_a_broken_training_file_is_a_located_config_error(tmp_path):
    bad = tmp_path / "bad.sdp.yaml"
    bad.write_text(f"hevsim_sdp: 1\nscenario: {scenario('sdp', 'parallel_schedule.yaml')}\n"
                   "training: [{type: cycle.standard, name: udds}]\n"
                   "soc_min_pct: 45\nsoc_max_pct: 65\nwindow_low_pct: 50\nwindow_high_pct: 60\nsoc_points: 2\n")
    with pytest.raises(hevsim.ConfigError) as e:
        hevsim.sdp.train(bad, out=tmp_path / "bad.policy")
    d = e.value.diagnostics[0]
    assert (d.file, d.line, d.column, d.path) == (str(bad), 8, 13, "soc_points")
    assert not (tmp_path / "bad.policy").exists()


def test_a_truncated_policy_is_a_located_config_error(trained, tmp_path):
    d, _ = trained
    cut = tmp_path / "cut.policy"
    cut.write_bytes((d / "py.policy").read_bytes()[:2000])
    with pytest.raises(hevsim.ConfigError) as e:
        hevsim.sdp.describe(cut)
    diag = e.value.diagnostics[0]
    assert diag.file == str(cut) and diag.line is not None and "truncated" in diag.message

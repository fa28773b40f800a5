"""The examples in examples/python run (small settings) and print what they promise."""
import os
import subprocess
import sys

import pytest

from conftest import SRC

EX = os.path.join(SRC, "examples", "python")


def run(script, *args):
    p = subprocess.run([sys.executable, os.path.join(EX, script), *args], capture_output=True, text=True, env=os.environ.copy())
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_sweep_writes_its_figure(tmp_path):
    pytest.importorskip("matplotlib")
    out = run("sweep.py", "--points", "20,27", "--out", str(tmp_path / "f.png"))
    assert (tmp_path / "f.png").stat().st_size > 10_000 and "27.0" in out


def test_python_strategy_example():
    out = run("python_strategy.py")
    assert len(out.strip().split("\n")) == 4 and "Python ECMS" in out and "C++ dp" in out


def test_train_env_example():
    out = run("train_env.py", "--episodes", "5")
    assert "Q-learning (greedy)" in out and "C++ DP" in out

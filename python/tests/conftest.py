"""Shared helpers: where the source tree and the CLI are, CLI runs, timeseries.csv as arrays."""
import json
import os
import subprocess

import numpy as np
import pytest

SRC = os.environ.get("SRC") or os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.path.abspath(os.environ.get("BUILD") or os.path.join(SRC, "build"))
HEVSIM = os.path.abspath(os.environ.get("HEVSIM") or os.path.join(BUILD, "bin", "hevsim"))
PAPER = os.path.join(SRC, "scenarios", "paper")


def scenario(*parts):
    return os.path.join(SRC, "scenarios", *parts)


def cli_run(scen, out, *sets, env=None):
    """`hevsim run SCEN --out OUT [--set ...]`; returns (summary dict, {column: array})."""
    cmd = [HEVSIM, "run", scen, "--out", str(out), "-q"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, env=env)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    series = os.path.join(out, "timeseries.csv")
    if not os.path.exists(series):  # a procedure: one file per run; Python keeps the last run's series
        series = os.path.join(out, sorted(f for f in os.listdir(out) if f.startswith("timeseries_"))[-1])
    return summary, read_csv(series)


def read_csv(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {n: data[:, i] for i, n in enumerate(names)}


@pytest.fixture(scope="session")
def hevsim():
    import hevsim as h
    return h

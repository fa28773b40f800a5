"""The study's fourth step from Python (docs/tuning.md): where one run loses against another
(``gap``), and tuning a strategy's parameters against the DP (``tune``), as ``hevsim gap`` and
``hevsim tune`` do."""
import json
import os

from . import _core


def gap(base, other, *, correction_efficiency=None, bin_kw=5.0):
    """Splits the fuel difference between two run folders of the same trip (``hevsim run --out`` or
    ``hevsim.run(..., out=)``) into named terms; returns gap.json as a dict: ``terms`` (key, name,
    fuel_kwh), ``residual_kwh``, ``raw_difference_kwh``, ``stored_energy_kwh``,
    ``soc_corrected_difference_kwh``, the correction efficiency used and each run's operating-point
    table. Runs of different trips raise InputError.

    correction_efficiency: fuel-to-stored-energy efficiency of the SOC correction (default: the
        base run's average fuel-converter efficiency); bin_kw: engine-output bin width (kW).
    """
    eta = 0.0 if correction_efficiency is None else float(correction_efficiency)
    return json.loads(_core.gap(os.fspath(base), os.fspath(other), eta, float(bin_kw)))


def tune(tuning, out=None, *, jobs=0, resume=False, check=False, allow_scenario_code=None):
    """Runs a tuning file (a path, or a dict in the same format whose relative paths are relative to
    the current folder) as ``hevsim tune`` does and returns tune.json as a dict: ``best`` (x,
    objective, feasible), ``cases`` (baseline, tuned, reference and the share of the DP gap closed,
    per training and held-out case), ``summary``, ``evaluations``.

    out: the output folder (tuned.yaml, tune.json, table.txt, journal.jsonl); jobs: cases run at
        once (0: every core); resume: replay the journal of a killed tune in ``out``; check: validate
        everything and run the first baseline case only, writing nothing.
    Raises ConfigError (every problem, nothing run), InputError, PluginError, RunError. The GIL is
    released while it runs.
    """
    from . import _allowed
    t = tuning if isinstance(tuning, dict) else os.fspath(tuning)
    o = "" if out is None else os.fspath(out)
    return json.loads(_core.tune(t, os.getcwd(), o, jobs, bool(resume), _allowed(allow_scenario_code),
                                 bool(check)))

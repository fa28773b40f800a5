"""Stochastic dynamic programming from Python: ``hevsim sdp train`` and ``hevsim sdp show``
(docs/sdp.md). The policy a training writes is what ``strategy.sdp`` runs.

    import hevsim
    report = hevsim.sdp.train("scenarios/sdp/paper_cs.sdp.yaml", out="out/sdp/paper_cs.policy")
    report["iterations"], report["solve_seconds"], hevsim.sdp.describe("out/sdp/paper_cs.policy")["states"]
"""
import json
import os

from . import _core


def _allowed(allow_scenario_code):
    if allow_scenario_code is None:
        return _core.scenario_code_allowed_by_env()
    return bool(allow_scenario_code)


def train(sdp_file, out=None, *, threads=0, allow_scenario_code=None):
    """Trains a policy from a training file (``hevsim_sdp: 1``) and writes it to `out` (atomically;
    None: the policy is solved and reported, not written). Returns the report as a dict (training
    cycles, driving states, transitions, iterations, residual_kwh, bound_kwh, gain_kwh_per_step,
    converged, solve_seconds, ...). `threads`: 0 = the file's `threads`.

    Raises ConfigError (every problem of the file or its scenario, located), RunError (a solve that
    does not meet its stopping rule; nothing is written). The GIL is released while it trains."""
    out_s = os.fspath(out) if out is not None else ""
    return json.loads(_core.sdp_train(os.fspath(sdp_file), out_s, int(threads), _allowed(allow_scenario_code)))


def describe(policy):
    """Reads and checks a policy file and returns its header as a dict: every key of the file's
    self-description (name, trained_from, scenario, powertrain_type, digests, grids, bins, costs,
    controls, training cycles, the solver's report) and its arrays' counts. Numbers are floats or
    ints; repeated keys (digest, training, control, array) are lists. Raises ConfigError located in
    the file when it is broken (truncated, corrupted, over the size limit)."""
    out = {}
    for line in _core.sdp_describe(os.fspath(policy)).splitlines():
        key, _, rest = line.partition(" ")
        if key in ("", "end"):
            continue
        if key in _TEXT:
            value = rest.replace("\\n", "\n").replace("\\\\", "\\")
        elif key == "converged":
            value = rest == "true"
        else:
            value = [_number(w) for w in rest.split(" ")] if rest else []
            if key not in ("training", "control", "digest", "array") and len(value) == 1:
                value = value[0]
        if key in ("digest", "training", "control", "control_variable", "array"):
            out.setdefault(key if key == "training" else key + "s", []).append(value)
        else:
            out[key] = value
    return out


_TEXT = ("name", "trained_from", "scenario", "powertrain_type", "battery_type", "criterion", "chain_variable",
         "control_variable")


def _number(word):
    for kind in (int, float):
        try:
            return kind(word)
        except ValueError:
            pass
    return word

"""hevsim from Python: run scenarios, get NumPy arrays, write strategies in Python, step the loop.

    import hevsim
    r = hevsim.run("scenarios/paper/eec_3lap_rule_based.yaml", set={"strategy.operating_point_kw": 25})
    r.summary["energy"]["fuel_kwh"], r.timeseries["soc_pct"]

See docs/python.md. The plugins and data come from the prefix this package was built or installed
in (build/ for PYTHONPATH=build/python; <prefix> for <prefix>/lib/python3/dist-packages), plus
HEVSIM_PLUGIN_PATH, as for the CLI.
"""
import os as _os

from . import _config
from .errors import ConfigError, Diagnostic, HevsimError, InputError, PluginError, RunError
from .result import Result
from .strategy import Strategy

__version__ = _config.VERSION

#: The prefix whose lib/hevsim/plugins and share/hevsim/data this package uses.
prefix = _os.path.normpath(_os.path.join(_os.path.dirname(_os.path.abspath(__file__)), _config.PREFIX_FROM_PACKAGE))

from . import _core  # noqa: E402

_core._set_classes(ConfigError, PluginError, RunError, InputError, Diagnostic)
if not _os.path.isdir(_os.path.join(prefix, "lib", "hevsim", "plugins")):
    raise ImportError(f"hevsim: no plugin folder at {_os.path.join(prefix, 'lib', 'hevsim', 'plugins')} "
                      "(the package must stay inside the build tree or the install prefix it was made for)")
_core._init(prefix)

Input = _core.Input
Output = _core.Output
ControlVariable = _core.ControlVariable

#: Engine states in ``Input.engine`` and ``Flows.engine``.
ENGINE_OFF, ENGINE_FIRED, ENGINE_DELIVERING = 0, 1, 2


def set_log_level(verbosity):
    """Plugin and kernel messages on stderr: -1 errors only, 0 warnings (default), 1 info, 2 debug
    (the CLI's -q, default, -v, -vv)."""
    _core.set_log_level(int(verbosity))


def _allowed(allow_scenario_code):
    if allow_scenario_code is None:
        return _core.scenario_code_allowed_by_env()
    return bool(allow_scenario_code)


def run(scenario, set=None, out=None, *, force=False, strategy=None, allow_scenario_code=None):
    """Runs a scenario and returns a :class:`Result`.

    scenario: a file path, or a dict in the scenario format (file names in it relative to the
        current folder; `extends:` allowed).
    set: overrides as with ``--set``: ``{"battery.initial_soc_pct": 30}`` or ``["key.path=value", ...]``.
    out: also write the usual folder (summary.json, timeseries.csv, scenario.resolved.yaml),
        refused when it exists and is not empty unless ``force=True``.
    strategy: a :class:`Strategy` object used in place of the scenario's strategy section.
    allow_scenario_code: allow what makes a scenario run code (``plugin_paths:``,
        ``strategy.python``); default: the environment variable HEVSIM_ALLOW_SCENARIO_PLUGINS=1.

    Raises ConfigError (nothing ran), PluginError, RunError, FileExistsError (out).
    The GIL is released while the scenario is read and the run goes on.
    """
    out_s = _os.fspath(out) if out is not None else ""
    raw = _core.run(scenario, set, out_s, bool(force), strategy, _allowed(allow_scenario_code))
    return Result(raw, out=out_s or None)


def validate(scenario, set=None, *, fragment=False, allow_scenario_code=None):
    """Checks a scenario as ``hevsim validate`` does (plugins built, data files read, nothing run)
    and returns it resolved, as a dict. Raises ConfigError with every problem."""
    return _core.validate(scenario, set, _allowed(allow_scenario_code), bool(fragment))


def plugins(role=None):
    """The plugin types: a list of {type, role, help, library}, in role order (as ``hevsim plugins``)."""
    return [p for p in _core.plugins() if role is None or p["role"] == role]


def describe(type):
    """The parameters of a plugin type as data (``hevsim plugins describe TYPE --json``)."""
    import json
    return json.loads(_core.describe(type))


from . import env, matrix, sdp  # noqa: E402,F401
from .study import gap, tune  # noqa: E402,F401

__all__ = ["run", "validate", "plugins", "describe", "set_log_level", "Result", "Strategy", "Input", "Output", "ControlVariable",
           "ConfigError", "PluginError", "RunError", "InputError", "HevsimError", "Diagnostic", "env", "matrix", "sdp",
           "prefix", "gap", "tune"]

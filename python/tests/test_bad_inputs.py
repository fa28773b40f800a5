"""The Python bad-input catalogue: hostile and careless values given to the Python API.

Each case runs in a child process of its own, under an address-space limit of 512 MiB and 10 s of
CPU time, so that a crash (a signal), a runaway allocation (MemoryError) or a hang is a failure of
that case, not a lost test run. Each case states the error it must raise: the hevsim exception
class and a text its message must contain. The limits are those of docs/reliability.md: value
trees nested at most 64 deep, 100 000 values, 10 000 items per list or map, 64 KiB per string;
--jobs 1 to 4096; --shard K/N with 0 <= K < N.
"""
import os
import resource
import subprocess
import sys
import textwrap

import pytest

from conftest import BUILD, SRC

MEMORY_BYTES = 512 << 20
CPU_SECONDS = 10

SCEN = os.path.join(SRC, "scenarios", "paper", "eec_1lap_cs_rule_based.yaml")
MATRIX = os.path.join(SRC, "tests", "fixtures", "matrix", "small.yaml")
UDDS = {"hevsim": 1, "vehicle": {"type": "vehicle.road_load", "mass_kg": 2800, "cd_a_m2": 0.75, "crr": 0.009},
        "cycle": {"type": "cycle.standard", "name": "udds"}}

# (name, code run with `hevsim`, `np`, SCEN, MATRIX, UDDS and `out` (a fresh folder) defined,
#  the hevsim exception it must raise, a text of the message)
CASES = [
    # Value trees from Python: one set of limits, checked while converting.
    ("list_contains_itself", "l = [1]; l.append(l); hevsim.run({'hevsim': 1, 'description': l})",
     "ConfigError", "nested more than 64 levels deep (a list or dict that contains itself nests forever)"),
    ("dict_contains_itself", "d = {}; d['x'] = d; hevsim.run({'hevsim': 1, 'description': d})",
     "ConfigError", "nested more than 64 levels deep"),
    ("dict_contains_itself_validate", "d = dict(UDDS); d['vehicle'] = dict(d); d['vehicle']['me'] = d['vehicle']; "
     "hevsim.validate(d)", "ConfigError", "nested more than 64 levels deep"),
    ("nested_100000_lists", "x = 0\nfor _ in range(100000): x = [x]\nhevsim.run({'hevsim': 1, 'description': x})",
     "ConfigError", "nested more than 64 levels deep"),
    ("nested_10000_dicts", "x = 0\nfor _ in range(10000): x = {'a': x}\nhevsim.run({'hevsim': 1, 'description': x})",
     "ConfigError", "nested more than 64 levels deep"),
    ("nested_65_lists", "x = 0\nfor _ in range(65): x = [x]\nhevsim.validate({'hevsim': 1, 'description': x})",
     "ConfigError", "nested more than 64 levels deep"),
    ("list_of_two_million", "hevsim.run({'hevsim': 1, 'description': [0] * 2000000})",
     "ConfigError", "a list of 2000000 items, more than the limit of 10000"),
    ("list_of_10001", "hevsim.validate({'hevsim': 1, 'description': [0] * 10001})",
     "ConfigError", "a list of 10001 items, more than the limit of 10000"),
    ("tuple_of_10001", "hevsim.validate({'hevsim': 1, 'description': tuple(range(10001))})",
     "ConfigError", "a list of 10001 items, more than the limit of 10000"),
    ("dict_of_10001_keys", "hevsim.validate({'hevsim': 1, 'description': {str(i): i for i in range(10001)}})",
     "ConfigError", "a map of 10001 keys, more than the limit of 10000"),
    ("values_past_100000", "hevsim.validate({'hevsim': 1, 'description': [[0] * 9000 for _ in range(12)]})",
     "ConfigError", "more than 100000 values"),
    ("string_of_one_mib", "hevsim.validate({'hevsim': 1, 'description': 'x' * (1 << 20)})",
     "ConfigError", "a string of at least 1 MiB, more than the limit of 64 KiB"),
    ("key_of_one_mib", "hevsim.validate({'hevsim': 1, ('k' * (1 << 20)): 1})",
     "ConfigError", "a key of at least 1 MiB, more than the limit of 64 KiB"),
    ("same_long_string_many_times", "s = 'x' * 60000\nhevsim.validate({'hevsim': 1, 'description': [s] * 1000})",
     "ConfigError", "more than 32 MiB of text (scalars, keys and their source names) in one tree"),
    ("numpy_array_of_two_million", "hevsim.validate({'hevsim': 1, 'description': np.zeros(2000000)})",
     "ConfigError", "a list of 2000000 items, more than the limit of 10000"),
    ("a_set_value", "hevsim.validate({'hevsim': 1, 'description': {1, 2}})", "ConfigError", "Python set"),
    ("bytes_value", "hevsim.validate({'hevsim': 1, 'description': b'\\x00\\xff'})", "ConfigError", "Python bytes"),
    ("lone_surrogate", "hevsim.validate({'hevsim': 1, 'description': 'ab\\udcff'})",
     "ConfigError", "description: a string that is not Unicode text: it holds a lone surrogate"),
    ("lone_surrogate_key", "hevsim.validate({'hevsim': 1, 'vehicle': {'\\udcff': 1}})",
     "ConfigError", "a key that is not Unicode text"),
    ("non_string_key", "hevsim.validate({'hevsim': 1, 1: 2})", "ConfigError", "Python int"),
    # set=: the same limits and forms as --set.
    ("set_not_a_mapping", "hevsim.run(SCEN, set=42)", "InputError", "set: takes a dict {key.path: value} or a list"),
    ("set_a_string", "hevsim.run(SCEN, set='battery.initial_soc_pct=30')", "InputError", "set: takes a dict"),
    ("set_list_of_ints", "hevsim.run(SCEN, set=[1, 2])", "InputError", "set: list items are 'key.path=value' strings"),
    ("set_value_contains_itself", "l = [1]; l.append(l); hevsim.run(SCEN, set={'description': l})",
     "ConfigError", "nested more than 64 levels deep"),
    ("set_value_two_million", "hevsim.run(SCEN, set={'description': [0] * 2000000})",
     "ConfigError", "a list of 2000000 items, more than the limit of 10000"),
    ("set_extends", "hevsim.run(SCEN, set={'extends': SCEN})", "ConfigError", "extends: cannot be set by an override"),
    ("set_path_65_parts", "hevsim.validate(SCEN, set={'.'.join(['a'] * 65): 1})",
     "ConfigError", "a key path of 65 parts, more than the nesting limit of 64"),
    # Matrix options: one definition with the CLI's --jobs and --shard.
    ("matrix_shard_3_of_2", "hevsim.matrix.run(MATRIX, out, shard='3/2')",
     "InputError", "shard: K/N, whole numbers with 0 <= K < N <= 4096 (got '3/2')"),
    ("matrix_shard_letters", "hevsim.matrix.run(MATRIX, out, shard='a/b')", "InputError", "shard: K/N"),
    ("matrix_shard_no_slash", "hevsim.matrix.run(MATRIX, out, shard='2')", "InputError", "(got '2')"),
    ("matrix_shard_negative_tuple", "hevsim.matrix.run(MATRIX, out, shard=(-1, 2))", "InputError", "(got '-1/2')"),
    ("matrix_shard_float", "hevsim.matrix.run(MATRIX, out, shard=0.5)", "InputError", "shard: 'K/N' or (K, N)"),
    ("matrix_jobs_zero", "hevsim.matrix.run(MATRIX, out, jobs=0)",
     "InputError", "jobs: cases run at once, a whole number from 1 to 4096 (got 0)"),
    ("matrix_jobs_negative", "hevsim.matrix.run(MATRIX, out, jobs=-3)", "InputError", "(got -3)"),
    ("matrix_jobs_huge", "hevsim.matrix.run(MATRIX, out, jobs=10**30)", "InputError", "jobs: a whole number"),
    ("matrix_jobs_float", "hevsim.matrix.run(MATRIX, out, jobs=2.5)", "InputError", "jobs: a whole number (got 2.5"),
    ("matrix_jobs_bool", "hevsim.matrix.run(MATRIX, out, jobs=True)", "InputError", "jobs: a whole number (got True"),
    # The environment: arguments and call order named.
    ("env_step_before_reset",
     "e = hevsim.env.EnergyManagementEnv(SCEN); e.step([0.0])",
     "RunError", "step(): no episode has started; call reset() first"),
    ("env_step_after_end",
     "e = hevsim.env.EnergyManagementEnv(SCEN, decision_period_s=10, max_decisions=1); e.reset(); e.step([0.0]); "
     "e.step([0.0])", "RunError", "step(): the episode has ended"),
    ("env_period_nan", "hevsim.env.EnergyManagementEnv(SCEN, decision_period_s=float('nan'))",
     "InputError", "decision_period_s: a finite number > 0.0 (got nan)"),
    ("env_period_negative", "hevsim.env.EnergyManagementEnv(SCEN, decision_period_s=-1)",
     "InputError", "decision_period_s: a finite number > 0.0 (got -1)"),
    ("env_period_string", "hevsim.env.EnergyManagementEnv(SCEN, decision_period_s='10')",
     "InputError", "decision_period_s: a number (got '10', a Python str)"),
    ("env_max_decisions_negative", "hevsim.env.EnergyManagementEnv(SCEN, max_decisions=-1)",
     "InputError", "max_decisions: a whole number >= 1 (got -1)"),
    ("env_max_decisions_float", "hevsim.env.EnergyManagementEnv(SCEN, max_decisions=2.5)",
     "InputError", "max_decisions: a whole number (got 2.5, a Python float)"),
    ("env_soc_window_inf", "hevsim.env.EnergyManagementEnv(SCEN, soc_high_pct=float('inf'))",
     "InputError", "soc_high_pct: a finite number >= 0.0 and <= 100.0 (got inf)"),
    ("env_set_42", "hevsim.env.EnergyManagementEnv(SCEN, set=42)", "InputError", "set: takes a dict"),
    ("env_scenario_contains_itself", "d = dict(UDDS); d['description'] = [d]; hevsim.env.EnergyManagementEnv(d)",
     "ConfigError", "nested more than 64 levels deep"),
    # Checks that belong before the run: a steppable simulation refuses what validate refuses.
    ("env_every_n_without_mode", "hevsim.validate(dict(UDDS, output={'every_n': 10}))",
     "ConfigError", "output.every_n: has no effect unless timeseries is every_n (got timeseries: full)"),
]

CHILD = """
import sys
import numpy as np
import hevsim
SCEN, MATRIX, UDDS, out = {scen!r}, {matrix!r}, {udds!r}, {out!r}
try:
{code}
except hevsim.HevsimError as e:
    print("RAISED " + type(e).__name__)
    print(str(e))
    sys.exit(0)
except BaseException as e:
    print("FOREIGN " + type(e).__name__)
    print(str(e)[:2000])
    sys.exit(3)
print("NOTHING RAISED")
sys.exit(4)
"""


def limited():
    """In the child, before it runs: the address-space and CPU limits of each case."""
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_BYTES, MEMORY_BYTES))
    resource.setrlimit(resource.RLIMIT_CPU, (CPU_SECONDS, CPU_SECONDS))


def run_child(code, tmp_path):
    script = CHILD.format(scen=SCEN, matrix=MATRIX, udds=UDDS, out=str(tmp_path / "out"),
                          code=textwrap.indent(code, "    "))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.join(BUILD, "python") + os.pathsep + env.get("PYTHONPATH", "")
    # Why: the address-space limit counts reservations; one BLAS thread and few malloc arenas keep
    # what numpy and the thread pool reserve (not use) from being counted as the case's memory.
    env.update(OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MALLOC_ARENA_MAX="2")
    return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, preexec_fn=limited,
                          timeout=120)


@pytest.mark.parametrize("name,code,error,text", CASES, ids=[c[0] for c in CASES])
def test_bad_input(name, code, error, text, tmp_path):
    p = run_child(code, tmp_path)
    assert p.returncode >= 0, f"{name}: the child died of signal {-p.returncode}\n{p.stderr[-3000:]}"
    first, _, message = p.stdout.partition("\n")
    assert p.returncode == 0, f"{name}: {first} (exit {p.returncode})\n{message}\n{p.stderr[-3000:]}"
    assert first == "RAISED " + error, f"{name}: {first}\n{message}"
    assert text in message, f"{name}: {text!r} not in\n{message}"
    assert not os.path.exists(tmp_path / "out"), f"{name}: an output folder was left behind"


def test_the_limits_hold_a_child_to_them(tmp_path):
    """The catalogue's limits fail a case that needs more: 1 GiB in the child is a MemoryError."""
    p = run_child("b = bytearray(1 << 30)", tmp_path)
    assert p.returncode == 3 and p.stdout.startswith("FOREIGN MemoryError"), p.stdout + p.stderr

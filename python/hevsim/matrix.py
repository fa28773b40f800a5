"""Scenario matrices from Python: the CLI's matrix runner (docs/matrix.md), results as a table."""
import json
import os
import shutil
import tempfile

from . import _core


class MatrixResults:
    """The results table of a matrix run (results.json of ``hevsim matrix run``).

    - ``rows``: one dict per case (results.json's "cases"): id, status ("ok"/"failed"), metrics {key: value}, overrides, error, seconds;
    - ``metrics``: the metric key paths; ``counts``, ``wall_seconds``, ``tolerances`` as in results.json;
    - ``summaries``: {case id: summary.json as a dict} of the cases that ran;
    - ``out``: the folder with cases/<id>/ (None when the run went to a temporary folder);
    - ``to_pandas()``: a DataFrame indexed by case id, one column per metric, plus status/error/seconds.
    """

    def __init__(self, results, summaries, out):
        self.raw = results
        self.rows = results["cases"]
        self.metrics = results.get("metrics", [])
        self.counts = results.get("counts", {})
        self.wall_seconds = results.get("wall_seconds")
        self.tolerances = results.get("tolerances")
        self.summaries = summaries
        self.out = out

    def __len__(self):
        return len(self.rows)

    def __iter__(self):
        return iter(self.rows)

    def __getitem__(self, case_id):
        for r in self.rows:
            if r["id"] == case_id:
                return r
        raise KeyError(case_id)

    def column(self, metric):
        """One metric for every case, in row order (None where missing)."""
        return [r["metrics"].get(metric) for r in self.rows]

    def to_pandas(self):
        try:
            import pandas
        except ImportError as e:
            raise ImportError("MatrixResults.to_pandas() needs pandas (Debian: apt-get install python3-pandas; "
                              "elsewhere: pip install pandas); .rows holds the same table") from e
        recs = []
        for r in self.rows:
            rec = {"id": r["id"], "status": r["status"]}
            rec.update(r["metrics"])
            rec["error"] = r.get("error", "")
            rec["seconds"] = r.get("seconds")
            recs.append(rec)
        return pandas.DataFrame.from_records(recs, index="id")

    def __repr__(self):
        return f"<hevsim.matrix.MatrixResults {len(self.rows)} cases, {self.counts}>"


def _run(matrix, folder, jobs, resume, shard, allowed):
    """The one use of the kernel's matrix API (besides the check): what ``hevsim matrix run`` calls."""
    return _core.matrix_run(matrix, folder, jobs, bool(resume), shard, bool(allowed))


def run(matrix, out=None, *, jobs=1, resume=False, shard=None, allow_scenario_code=None):
    """Validates every case (raising ConfigError with every problem, at its place in the matrix
    file), then runs the matrix as ``hevsim matrix run`` does and returns a :class:`MatrixResults`.

    out: the output folder (cases/<id>/, results.csv, results.json); None runs into a temporary
        folder that is removed afterwards (the summaries are kept in memory).
    jobs, resume, shard: as the CLI's --jobs (1 to 4096), --resume, --shard K/N ("K/N" or (K, N));
        a value the CLI refuses raises InputError naming the option, before anything runs.
    Failed cases are rows with status "failed" (no exception). The GIL is released while it runs.
    """
    matrix = os.fspath(matrix)
    from . import _allowed
    allowed = _allowed(allow_scenario_code)
    _core.matrix_check(matrix, allowed)
    tmp = None
    if out is None:
        tmp = tempfile.mkdtemp(prefix="hevsim-matrix-")
        folder = os.path.join(tmp, "out")
    else:
        folder = os.fspath(out)
    try:
        code = _run(matrix, folder, jobs, resume, shard, allowed)
        results_file = os.path.join(folder, "results.json")
        if code not in (0, 1) or not os.path.exists(results_file):
            from .errors import ConfigError, PluginError
            if code == 3:
                raise PluginError(f"hevsim matrix run {matrix}: plugin error (exit 3; see stderr)")
            raise ConfigError([], f"hevsim matrix run {matrix}: exit {code} (see stderr)")
        with open(results_file) as f:
            results = json.load(f)
        summaries = {}
        for r in results["cases"]:
            p = os.path.join(folder, "cases", r["id"], "summary.json")
            if r["status"] == "ok" and os.path.exists(p):
                with open(p) as f:
                    summaries[r["id"]] = json.load(f)
        return MatrixResults(results, summaries, None if tmp else folder)
    finally:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)

"""The result of a run: summary, time series (NumPy views of the kernel's columns), resolved scenario."""
import json


class Result:
    """What ``hevsim.run`` returns.

    - ``summary``: summary.json as a dict (equal to the CLI's file);
    - ``timeseries``: {column name: read-only float64 NumPy array}, one row per interval; the arrays
      share memory with the run (no copy) and keep it alive; ``np.array(a)`` makes a writable copy;
    - ``resolved``: the resolved scenario as a dict (every default filled in, paths absolute);
    - ``to_pandas()``: the time series as a pandas DataFrame (as ``pandas.read_csv`` of timeseries.csv).
    """

    __slots__ = ("_raw", "_summary", "_timeseries", "_resolved", "out")

    def __init__(self, raw, out=None):
        self._raw = raw
        self._summary = None
        self._timeseries = None
        self._resolved = None
        self.out = out  #: the output folder when one was written

    @property
    def summary(self):
        if self._summary is None:
            self._summary = json.loads(self._raw.summary_json)
        return self._summary

    @property
    def timeseries(self):
        if self._timeseries is None:
            self._timeseries = {n: self._raw.column(n) for n in self._raw.column_names}
        return self._timeseries

    @property
    def columns(self):
        return list(self._raw.column_names)

    def __getitem__(self, column):
        """``result["soc_pct"]``: one time-series column."""
        return self.timeseries[column]

    @property
    def resolved(self):
        if self._resolved is None:
            self._resolved = self._raw.resolved()
        return self._resolved

    @property
    def resolved_yaml(self):
        """The resolved scenario as YAML text (scenario.resolved.yaml without its header)."""
        return self._raw.resolved_yaml()

    def to_pandas(self):
        try:
            import pandas
        except ImportError as e:
            raise ImportError("Result.to_pandas() needs pandas, which is not installed "
                              "(Debian: apt-get install python3-pandas; elsewhere: pip install pandas); "
                              "Result.timeseries gives the same columns as NumPy arrays") from e
        return pandas.DataFrame({n: a.copy() for n, a in self.timeseries.items()})

    def __repr__(self):
        s = self.summary.get("scenario", {})
        return f"<hevsim.Result {s.get('name', '?')}: {self._raw.rows} rows, {len(self._raw.column_names)} columns>"

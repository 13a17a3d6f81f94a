"""The flights of a sweep as a table (``SweepResult``)."""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from quadarc._files import atomic_write
from quadarc.outcome import OUTCOMES
from quadarc.result import FlightResult

__all__ = ["SweepResult"]


class SweepResult:
    """The flights of a sweep in a table: one row per flight, in the order of the sweep.

    ``params`` holds the swept values (one array per grid key; or ``index`` and ``name`` for a
    list of scenarios), ``metrics`` one array per metric, flattened from the metrics dict of
    ``quadarc.simulate`` (``rms_error_z``, ``event0_max_drop``, ...; NaN where a flight had no
    such event). ``logs`` is a list of FlightResult when the sweep ran with ``log=True``.

    Each row's ``outcome`` says how its flight ended, and ``outcome_<name>`` (one boolean
    column per name of ``quadarc.OUTCOMES``) says it again so that counts are sums;
    :meth:`outcome_counts` counts them per cell of the grid. A sweep does not warn per flight.
    """

    def __init__(self, params: Mapping[str, np.ndarray], metrics: Mapping[str, np.ndarray], logs: list[FlightResult] | None = None):
        self.params = dict(params)
        self.metrics = dict(metrics)
        self.logs = logs

    def __len__(self) -> int:
        for a in itertools.chain(self.params.values(), self.metrics.values()):
            return len(a)
        return 0

    def _table(self) -> dict[str, np.ndarray]:
        # A metric named like a swept parameter (``duration``: flown vs asked for) is renamed.
        cols = dict(self.params)
        for k, a in self.metrics.items():
            cols[f"metric_{k}" if k in self.params else k] = a
        return cols

    @property
    def columns(self) -> list[str]:
        """Names of the table's columns: the parameters, then the metrics (a metric named like
        a parameter is prefixed with ``metric_``)."""
        return list(self._table())

    def __getitem__(self, name: str) -> np.ndarray:
        cols = self._table()
        if name in cols:
            return cols[name]
        raise KeyError(f"no column {name!r}; columns: {', '.join(cols)}")

    def to_numpy(self) -> np.ndarray:
        """The table as a numpy structured array."""
        cols = self._table()
        dtype = [(k, a.dtype) for k, a in cols.items()]
        out = np.empty(len(self), dtype=dtype)
        for k, a in cols.items():
            out[k] = a
        return out

    def to_pandas(self) -> Any:
        """The table as a pandas DataFrame (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError('to_pandas() needs pandas: pip install "quadarc[pandas]"') from e
        return pd.DataFrame(self._table())

    def to_parquet(self, path: str | Path) -> Path:
        """The table as a Parquet file (columnar, for large sweeps; needs pyarrow:
        ``pip install "quadarc[parquet]"``), one column per swept key and metric, written
        atomically. Returns the path."""
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError('to_parquet() needs pyarrow: pip install "quadarc[parquet]"') from e
        table = pa.table(self._table())
        return atomic_write(Path(path), lambda fh: pq.write_table(table, fh))

    def to_csv(self, path: str | Path) -> Path:
        """The table as CSV (needs pandas), written atomically. Returns the path."""
        frame = self.to_pandas()
        return atomic_write(Path(path), lambda fh: frame.to_csv(fh, index=False, float_format="%.17g"))

    def outcome_counts(self, over: Sequence[str] = ("seed",)) -> dict[str, np.ndarray]:
        """Outcomes counted per cell: the rows grouped by every swept parameter except those in
        ``over`` (by default the seeds are the repeats of a cell), in order of first appearance.
        Returns the cell's parameter values, ``flights`` and one ``n_<outcome>`` column per name
        of ``quadarc.OUTCOMES``."""
        if isinstance(over, str):
            over = (over,)
        keys = [k for k in self.params if k not in over and k != "index"]
        cells: dict[tuple[Any, ...], list[int]] = {}
        for i in range(len(self)):
            cells.setdefault(tuple(self.params[k][i] for k in keys), []).append(i)
        first = [rows[0] for rows in cells.values()]
        out: dict[str, np.ndarray] = {k: self.params[k][first] for k in keys}
        out["flights"] = np.array([len(rows) for rows in cells.values()], dtype=np.int64)
        outcome = self.metrics["outcome"]
        for o in OUTCOMES:
            out[f"n_{o}"] = np.array([int(np.sum(outcome[rows] == o)) for rows in cells.values()], dtype=np.int64)
        return out

    def __repr__(self) -> str:
        return f"SweepResult(flights={len(self)}, params={list(self.params)}, metrics={len(self.metrics)})"

"""Many flights at once: ``sweep(base, grid)`` or ``sweep([scenario, ...])``.

The flights run in Rust, in parallel on a thread pool with the GIL released; each returns the
metrics the core computed during its flight, gathered here into one table (a column of numbers
per metric), so a sweep of 10⁵ flights needs no logs and its memory stays bounded: scenarios are
built lazily and flown in batches. Logs come back only when asked for (``log=True``, decimated
by ``record_every``).

Given an ``executor`` (a ``dask.distributed.Client`` or any ``concurrent.futures`` executor),
the same flights run as tasks of ``task_size`` flights each; what crosses to the workers is
plain data (the scenario's spec dict with the vehicle as numbers), and the results come back as
arrays. The results are the same bits whatever the number of threads, workers or tasks.

Ctrl-C stops a local sweep within a fraction of a second (the Rust side checks for signals
while the flights run); with an executor, the pending tasks are cancelled.
"""

from __future__ import annotations

import dataclasses
import inspect
import itertools
import math
import sys
import time
from typing import Any, Callable, Iterable, Iterator, Mapping, Sequence, Union

import numpy as np

from quadarc import _core, catalog
from quadarc.result import FlightResult
from quadarc.scenario import Scenario

__all__ = ["SweepResult", "sweep"]

#: Flights per call into Rust in a local sweep (bounds the memory of parsed flights).
BATCH = 1024
#: Flights per task when an executor is given, unless ``task_size`` says otherwise.
TASK_SIZE = 256
#: Tasks submitted to an executor and not yet collected, at most.
MAX_PENDING = 32

Progress = Union[bool, None, Callable[[int, int], Any]]


# Grid keys ------------------------------------------------------------------------------------


def _scenario_fields() -> set[str]:
    return {f.name for f in dataclasses.fields(Scenario)}


def _builder_params(name: str) -> tuple[set[str], bool]:
    """Named keyword arguments of a built-in scenario's builder, and whether it takes **kwargs."""
    fn = catalog.builder(name)
    named: set[str] = set()
    var_kw = False
    for p in inspect.signature(fn).parameters.values():
        if p.kind is inspect.Parameter.VAR_KEYWORD:
            var_kw = True
        elif p.kind in (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD):
            named.add(p.name)
    return named, var_kw


class _Grid:
    """Turns a grid point {key: value} into a Scenario: builder kwargs of a named scenario,
    controller parameters, or Scenario fields, in that order of precedence."""

    def __init__(self, base: Union[str, Scenario], keys: Sequence[str]):
        self.base = base
        self.builder_keys: list[str] = []
        self.param_keys: list[str] = []
        self.field_keys: list[str] = []
        self.passthrough: list[str] = []  # to an opaque builder's **kwargs, checked when built
        self.known = {"arc": set(_core.arc_defaults()), "pid": set(_core.pid_defaults())}
        all_params = self.known["arc"] | self.known["pid"]
        fields = _scenario_fields() - {"controller_params"}
        named, var_kw = _builder_params(base) if isinstance(base, str) else (set(), False)
        for k in keys:
            if not isinstance(k, str):
                raise ValueError(f"grid keys must be strings, got {k!r}")
            if k in named:
                self.builder_keys.append(k)
            elif k in all_params:
                self.param_keys.append(k)
            elif k in fields:
                self.field_keys.append(k)
            elif var_kw and not named:
                self.passthrough.append(k)
            else:
                accepted = sorted(named) + sorted(all_params) + sorted(fields - named)
                raise ValueError(
                    f"unknown grid key {k!r}: not a builder argument of the base scenario, a controller "
                    f"parameter or a Scenario field; accepted: {', '.join(accepted)}"
                )
        self._build = catalog.builder(base) if isinstance(base, str) else None

    def scenario(self, point: Mapping[str, Any]) -> Scenario:
        if self._build is not None:
            kw = {k: point[k] for k in self.builder_keys + self.passthrough}
            try:
                sc = self._build(**kw)
            except TypeError as e:
                raise ValueError(f"grid keys {sorted(kw)} do not fit the scenario {self.base!r}: {e}") from None
        else:
            assert isinstance(self.base, Scenario)
            sc = self.base
        if self.field_keys:
            sc = sc.replace(**{k: point[k] for k in self.field_keys})
        if self.param_keys:
            sc = sc.with_params(**{k: point[k] for k in self.param_keys})
        known = self.known.get(sc.controller, set())
        for k in self.param_keys + self.passthrough:
            if k in sc.controller_params and k not in known:
                raise ValueError(f"grid key {k!r} is not a parameter of the {sc.controller!r} controller")
        return sc


def _values(key: str, v: Any) -> list[Any]:
    if isinstance(v, (str, bytes)) or not isinstance(v, Iterable):
        return [v]
    # numpy scalars become Python numbers (a seed must be an int, not an np.int64).
    out = [x.item() if isinstance(x, np.generic) else x for x in v]
    if not out:
        raise ValueError(f"grid key {key!r} has no values")
    return out


def _column(vals: list[Any]) -> np.ndarray:
    """A parameter column: numbers and strings as such, anything else (dicts, vectors) as objects."""
    if all(isinstance(v, (bool, int, float, str)) for v in vals):
        return np.array(vals)
    out = np.empty(len(vals), dtype=object)
    out[:] = vals
    return out


# Flattening the metrics dicts the core returns -----------------------------------------------


def _flatten(m: Mapping[str, Any], prefix: str = "") -> Iterator[tuple[str, Any]]:
    # The core's metrics are plain dicts and lists (isinstance against the ABCs is slow).
    for k, v in m.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            yield from _flatten(v, f"{name}_")
        elif isinstance(v, list):
            # Per-event metrics: event0_max_drop, ... and their count.
            if name == "events":
                yield "n_events", len(v)
                for i, ev in enumerate(v):
                    yield from _flatten(ev, f"event{i}_")
            else:
                for i, x in enumerate(v):
                    yield f"{name}_{i}", x
        else:
            yield name, v


class _Columns:
    """Columns of equal length built batch by batch; a column missing from some rows (an event
    that did not happen) holds NaN there."""

    def __init__(self) -> None:
        self.parts: dict[str, list[np.ndarray]] = {}
        self.n = 0

    def add(self, cols: Mapping[str, np.ndarray], n: int) -> None:
        for k, a in cols.items():
            if k not in self.parts:
                self.parts[k] = [np.full(self.n, np.nan)] if self.n else []
            self.parts[k].append(a)
        for k, parts in self.parts.items():
            if k not in cols:
                parts.append(np.full(n, np.nan))
        self.n += n

    def arrays(self) -> dict[str, np.ndarray]:
        out = {}
        for k, parts in self.parts.items():
            out[k] = np.concatenate(parts) if parts else np.empty(0)
        return out


def _metric_columns(flights: Sequence[Mapping[str, Any]]) -> dict[str, np.ndarray]:
    rows = [dict(_flatten(f["metrics"])) for f in flights]
    names: dict[str, None] = {}
    for r in rows:
        names.update(dict.fromkeys(r))
    cols: dict[str, np.ndarray] = {}
    for k in names:
        vals = [r.get(k, math.nan) for r in rows]
        if all(isinstance(v, bool) for v in vals):
            cols[k] = np.array(vals, dtype=bool)
        elif all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
            cols[k] = np.array(vals, dtype=np.int64)
        else:
            cols[k] = np.array(vals, dtype=np.float64)
    return cols


# Running batches, here or on workers ----------------------------------------------------------


def _plain_vehicle(v: _core.Vehicle) -> dict[str, Any]:
    return {"mass": v.mass, "inertia": v.inertia.tolist(), "ct": v.ct, "cq": v.cq, "arm": v.arm, "g": v.g}


def _plain_spec(spec: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(spec)
    out["vehicle"] = _plain_vehicle(spec["vehicle"])
    return out


def _run_batch(specs: list[dict[str, Any]], log: bool, threads: int | None, progress: Callable[[int], Any] | None) -> dict[str, Any]:
    flights = _core.sweep(specs, log=log, threads=threads, progress=progress)
    logs = None
    if log:
        logs = [
            {"metrics": f["metrics"], "log": f["log"], "info": {"controller": s["controller"]["kind"], "dt": s["dt"]}}
            for f, s in zip(flights, specs)
        ]
    return {"n": len(flights), "columns": _metric_columns(flights), "logs": logs}


def _run_task(task: Mapping[str, Any]) -> dict[str, Any]:
    """One task on a worker: plain spec dicts in, metric columns (and logs) out."""
    specs = []
    for s in task["specs"]:
        s = dict(s)
        s["vehicle"] = _core.Vehicle(**s["vehicle"])
        specs.append(s)
    return _run_batch(specs, task["log"], task["threads"], None)


# Progress ------------------------------------------------------------------------------------


class _Bar:
    """A one-line text progress bar on stderr, redrawn at most five times a second."""

    def __init__(self, total: int, stream: Any = None):
        self.total = total
        self.stream = stream if stream is not None else sys.stderr
        self.t0 = time.monotonic()
        self.last = 0.0

    def __call__(self, done: int, total: int) -> None:
        now = time.monotonic()
        if done < total and now - self.last < 0.2:
            return
        self.last = now
        frac = done / total if total else 1.0
        width = 30
        bar = "#" * int(frac * width)
        elapsed = now - self.t0
        eta = f", ~{elapsed / frac - elapsed:.0f} s left" if 0 < frac < 1 else ""
        self.stream.write(f"\rsweep [{bar:<{width}}] {done}/{total} flights, {elapsed:.1f} s{eta}")
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()


def _progress(progress: Progress, total: int) -> Callable[[int, int], Any] | None:
    if callable(progress):
        return progress
    if progress is None:
        progress = total >= 1000 and hasattr(sys.stderr, "isatty") and sys.stderr.isatty()
    return _Bar(total) if progress else None


# The result ----------------------------------------------------------------------------------


class SweepResult:
    """The flights of a sweep in a table: one row per flight, in the order of the sweep.

    ``params`` holds the swept values (one array per grid key; or ``index`` and ``name`` for a
    list of scenarios), ``metrics`` one array per metric, flattened from the metrics dict of
    ``quadarc.simulate`` (``rms_error_z``, ``event0_max_drop``, ...; NaN where a flight had no
    such event). ``logs`` is a list of FlightResult when the sweep ran with ``log=True``.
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
            raise ImportError("to_pandas() needs pandas: pip install pandas") from e
        return pd.DataFrame(self._table())

    def __repr__(self) -> str:
        return f"SweepResult(flights={len(self)}, params={list(self.params)}, metrics={len(self.metrics)})"


# The sweep -----------------------------------------------------------------------------------


def sweep(
    base: Union[str, Scenario, Sequence[Scenario]] = "paper-simulation",
    grid: Mapping[str, Any] | None = None,
    *,
    log: bool = False,
    record_every: int = 1,
    threads: int | None = None,
    executor: Any = None,
    task_size: int | None = None,
    progress: Progress = None,
) -> SweepResult:
    """Fly many flights in parallel and gather their metrics in a table.

    ``base`` is a built-in scenario's name, a Scenario, or a list of Scenarios (then ``grid``
    must be None). ``grid`` maps keys to lists of values; every combination is flown (the first
    key varies slowest). A key is, in this order of precedence, a keyword argument of the named
    scenario's builder (``payload``, ``event_time`` for "paper-simulation"), a controller
    parameter (``quadarc.arc_defaults()``, ``quadarc.pid_defaults()``), or a Scenario field
    (``controller``, ``seed``, ``duration``, ...); any other key is a ValueError.

    ``log=True`` keeps every flight's log, decimated by ``record_every`` (mind the memory: a
    30 s log is about 14 MB). ``threads``: threads of the local pool (default one per core);
    with an ``executor``, threads per task (default 1, one thread per worker). ``executor``: a
    ``dask.distributed.Client`` or a ``concurrent.futures`` executor; each task flies
    ``task_size`` flights (default 256). ``progress``: None (a bar on stderr for long sweeps
    when it is a terminal), True, False, or a callable ``progress(done, total)``.
    """
    if not isinstance(base, (str, Scenario, list, tuple)):
        raise TypeError(f"base must be a scenario name, a quadarc.Scenario or a list of them, got {type(base).__name__}")
    if grid is not None and not isinstance(grid, Mapping):
        raise TypeError(f"grid must be a dict of key -> values, got {type(grid).__name__}")
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise TypeError(
            f"executor must be a dask.distributed.Client or a concurrent.futures executor, got {type(executor).__name__}"
        )
    if not isinstance(log, bool):
        raise TypeError(f"log must be a bool, got {type(log).__name__}")
    if threads is not None and (not isinstance(threads, int) or isinstance(threads, bool) or threads < 1):
        raise ValueError(f"threads must be an integer >= 1, got {threads!r}")
    if task_size is not None and (not isinstance(task_size, int) or isinstance(task_size, bool) or task_size < 1):
        raise ValueError(f"task_size must be an integer >= 1, got {task_size!r}")

    params: dict[str, np.ndarray]
    if isinstance(base, (str, Scenario)):
        grid = dict(grid or {})
        keys = list(grid)
        g = _Grid(base, keys)
        values = [_values(k, grid[k]) for k in keys]
        total = math.prod(len(v) for v in values)
        params = {k: _column([p[i] for p in itertools.product(*values)]) for i, k in enumerate(keys)}
        scenarios: Iterable[Scenario] = (g.scenario(dict(zip(keys, p))) for p in itertools.product(*values))
        names = [base if isinstance(base, str) else base.name] * total
    else:
        if grid:
            raise ValueError("a grid needs a single base scenario (a name or a Scenario), not a list")
        items = list(base)
        for i, sc in enumerate(items):
            if not isinstance(sc, Scenario):
                raise TypeError(f"base[{i}] must be a quadarc.Scenario, got {type(sc).__name__}")
        total = len(items)
        params = {"index": np.arange(total), "name": np.array([sc.name for sc in items], dtype=str)}
        scenarios = iter(items)
        names = [sc.name for sc in items]

    specs = (sc.to_spec(record_every=record_every) for sc in scenarios)
    report = _progress(progress, total)
    cols = _Columns()
    logs: list[dict[str, Any]] | None = [] if log else None

    def take(out: Mapping[str, Any]) -> None:
        cols.add(out["columns"], out["n"])
        if logs is not None:
            logs.extend(out["logs"])

    if executor is None:
        done = 0
        while done < total:
            batch = list(itertools.islice(specs, BATCH))
            offset = done
            cb = (lambda n: report(offset + n, total)) if report is not None else None
            take(_run_batch(batch, log, threads, cb))
            done += len(batch)
    else:
        _run_on(executor, specs, total, task_size or TASK_SIZE, log, threads or 1, report, take)
    if report is not None and total == 0:
        report(0, 0)

    results = None
    if logs is not None:
        results = [FlightResult(n, f["metrics"], f["log"], f["info"]) for n, f in zip(names, logs)]
    return SweepResult(params, cols.arrays(), results)


def _run_on(executor: Any, specs: Iterator[dict[str, Any]], total: int, task_size: int, log: bool, threads: int, report: Callable[[int, int], Any] | None, take: Callable[[Mapping[str, Any]], None]) -> None:
    """Submit tasks of ``task_size`` flights, at most MAX_PENDING at a time, and collect them in
    order; on any error or Ctrl-C the tasks not yet collected are cancelled."""
    pending: list[Any] = []
    done = 0
    try:
        while True:
            while len(pending) < MAX_PENDING:
                chunk = [_plain_spec(s) for s in itertools.islice(specs, task_size)]
                if not chunk:
                    break
                pending.append(executor.submit(_run_task, {"specs": chunk, "log": log, "threads": threads}))
            if not pending:
                break
            out = pending.pop(0).result()
            take(out)
            done += out["n"]
            if report is not None:
                report(done, total)
    except BaseException:
        for f in pending:
            f.cancel()
        raise

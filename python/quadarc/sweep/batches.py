"""Flying batches of flight specs in Rust, here or as tasks on an executor's workers (plain
data across, metric columns and logs back)."""

from __future__ import annotations

import itertools
from typing import Any, Callable, Iterator, Mapping

from quadarc import _core
from quadarc.sweep.columns import metric_columns

__all__ = ["MAX_PENDING", "run_batch", "run_on", "run_task"]

#: Tasks submitted to an executor and not yet collected, at most.
MAX_PENDING = 32


def _plain_vehicle(v: _core.Vehicle) -> dict[str, Any]:
    return {"mass": v.mass, "inertia": v.inertia.tolist(), "ct": v.ct, "cq": v.cq, "arm": v.arm, "g": v.g}


def _plain_spec(spec: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(spec)
    out["vehicle"] = _plain_vehicle(spec["vehicle"])
    if spec.get("model") is not None:
        out["model"] = _plain_vehicle(spec["model"])
    return out


def run_batch(specs: list[dict[str, Any]], log: bool, threads: int | None, progress: Callable[[int], Any] | None) -> dict[str, Any]:
    flights = _core.sweep(specs, log=log, threads=threads, progress=progress)
    logs = None
    if log:
        logs = [
            {"metrics": f["metrics"], "log": f["log"]} for f in flights
        ]
    return {"n": len(flights), "columns": metric_columns(flights), "logs": logs}


def run_task(task: Mapping[str, Any]) -> dict[str, Any]:
    """One task on a worker: plain spec dicts in, metric columns (and logs) out."""
    specs = []
    for s in task["specs"]:
        s = dict(s)
        s["vehicle"] = _core.Vehicle(**s["vehicle"])
        if s.get("model") is not None:
            s["model"] = _core.Vehicle(**s["model"])
        specs.append(s)
    return run_batch(specs, task["log"], task["threads"], None)


def run_on(executor: Any, specs: Iterator[dict[str, Any]], total: int, task_size: int, log: bool, threads: int, report: Callable[[int, int], Any] | None, take: Callable[[Mapping[str, Any]], None]) -> None:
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
                pending.append(executor.submit(run_task, {"specs": chunk, "log": log, "threads": threads}))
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

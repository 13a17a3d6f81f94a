"""The metrics dicts the core returns, flattened into one column of numbers per metric."""

from __future__ import annotations

import math
from typing import Any, Iterator, Mapping, Sequence

import numpy as np

from quadarc.outcome import OUTCOMES

__all__ = ["Columns", "metric_columns"]


def flatten(m: Mapping[str, Any], prefix: str = "") -> Iterator[tuple[str, Any]]:
    # The core's metrics are plain dicts and lists (isinstance against the ABCs is slow).
    for k, v in m.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            yield from flatten(v, f"{name}_")
        elif isinstance(v, list):
            # Per-event metrics: event0_max_drop, ... and their count.
            if name == "events":
                yield "n_events", len(v)
                for i, ev in enumerate(v):
                    yield from flatten(ev, f"event{i}_")
            else:
                for i, x in enumerate(v):
                    yield f"{name}_{i}", x
        else:
            yield name, v


class Columns:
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


def metric_columns(flights: Sequence[Mapping[str, Any]]) -> dict[str, np.ndarray]:
    rows = [dict(flatten(f["metrics"])) for f in flights]
    names: dict[str, None] = {}
    for r in rows:
        names.update(dict.fromkeys(r))
    cols: dict[str, np.ndarray] = {}
    for k in names:
        vals = [r.get(k, math.nan) for r in rows]
        if k == "outcome":
            cols[k] = np.array(vals, dtype=f"<U{max(len(o) for o in OUTCOMES)}")
            # One column per outcome, so that counts per cell are sums.
            for o in OUTCOMES:
                cols[f"outcome_{o}"] = cols[k] == o
        elif all(isinstance(v, bool) for v in vals):
            cols[k] = np.array(vals, dtype=bool)
        elif all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
            cols[k] = np.array(vals, dtype=np.int64)
        else:
            cols[k] = np.array(vals, dtype=np.float64)
    return cols

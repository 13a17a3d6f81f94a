"""A sweep's progress: a text bar on stderr, or the caller's callable."""

from __future__ import annotations

import sys
import time
from typing import Any, Callable, Union

__all__ = ["Bar", "Progress", "reporter"]

Progress = Union[bool, None, Callable[[int, int], Any]]


class Bar:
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


def reporter(progress: Progress, total: int) -> Callable[[int, int], Any] | None:
    if callable(progress):
        return progress
    if progress is None:
        progress = total >= 1000 and hasattr(sys.stderr, "isatty") and sys.stderr.isatty()
    return Bar(total) if progress else None

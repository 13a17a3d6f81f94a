"""Fly a scenario in Rust (GIL released) and wrap the result."""

from __future__ import annotations

import functools
import os

from quadarc import _core
from quadarc.outcome import warn_if_failed
from quadarc.result import FlightResult
from quadarc.scenario import Scenario

__all__ = ["simulate"]


def simulate(scenario: Scenario, *, log: bool = True, record_every: int = 1, warn: bool = True) -> FlightResult:
    """Fly ``scenario``. With ``log`` the result holds every ``record_every``-th control
    sample as numpy arrays; the metrics are computed during the flight either way.

    A scenario with a bad field is a TypeError or ValueError naming it (see quadarc.scenario);
    so is a log that could not fit in this machine's memory (fly it with ``log=False`` or a
    larger ``record_every``).

    A flight whose ``metrics["outcome"]`` is not ``"ok"`` (or whose true Θ left the box its
    controller was designed for, ``metrics["theta_outside_box"]``) issues a
    ``quadarc.FlightWarning`` naming the outcome and its time, unless ``warn=False`` (for a
    caller that reports outcomes itself); to fly many and count failures, use
    ``quadarc.sweep``, which does not warn."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a quadarc.Scenario, got {type(scenario).__name__}")
    if not isinstance(log, bool):
        raise TypeError(f"log must be a bool, got {type(log).__name__}")
    if not isinstance(warn, bool):
        raise TypeError(f"warn must be a bool, got {type(warn).__name__}")
    spec = scenario.to_spec(record_every=record_every)
    if log:
        _check_log_fits(spec)
    out = _core.fly(spec, log=log)
    info = {"controller": scenario.controller, "description": scenario.description, "dt": scenario.dt}
    if warn:
        warn_if_failed(scenario.name, out["metrics"])
    return FlightResult(scenario.name, out["metrics"], out["log"], info)


@functools.cache
def _log_bytes_per_sample() -> int:
    """Bytes of one logged sample, measured on a one-sample flight (so it follows the log's
    layout, whatever the core records)."""
    out = _core.fly(Scenario(duration=1e-3, dt=1e-3).to_spec(), log=True)
    return sum(a.nbytes // max(len(a), 1) for a in out["log"].values())


def _physical_memory() -> int | None:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):  # pragma: no cover - not POSIX
        return None


def _check_log_fits(spec: dict) -> None:
    """The core reserves the whole log before the flight; one larger than the machine's memory
    would abort the process, so it is refused here."""
    memory = _physical_memory()
    if memory is None:  # pragma: no cover - not POSIX
        return
    # The core's count: round(duration / dt) periods, every record_every-th one logged.
    steps = round(spec["duration"] / spec["dt"])
    samples = steps // spec["record_every"] + 1
    need = samples * _log_bytes_per_sample()
    if need > memory:
        raise _core.ParameterError(
            f"duration, dt, record_every: a log of {samples} samples would need {need / 2**30:.1f} GiB, more "
            f"than this machine's {memory / 2**30:.1f} GiB; fly with log=False or a larger record_every"
        )

"""How a flight ended, as the Rust core judged it during the flight (crates/arc-core/src/sim/outcome.rs).

``metrics["outcome"]`` is one of :data:`OUTCOMES`; ``metrics["outcome_time"]`` is when it was
decided (None for ``"ok"``; NaN in a sweep's table). The limits that decide it are scenario parameters
(``Scenario(limits={...})``, defaults in ``quadarc.outcome_limits()``). ``simulate`` warns with a
:class:`FlightWarning` when a flight did not end ``ok`` or asked its controller for a Θ outside
the box it was designed for; a sweep counts outcomes in its table instead.
"""

from __future__ import annotations

import warnings
from typing import Any, Mapping

from quadarc._core import OUTCOMES

__all__ = ["OUTCOMES", "FlightWarning", "describe", "failed", "warn_if_failed"]


class FlightWarning(UserWarning):
    """A flight ended in an outcome other than ``ok``, or the plant's true Θ left the box its
    controller was designed for."""


def failed(metrics: Mapping[str, Any]) -> bool:
    """True when the flight's outcome is not ``ok``."""
    return metrics["outcome"] != "ok"


def describe(metrics: Mapping[str, Any]) -> str:
    """``"ok"``, or the outcome and its time, e.g. ``"flyaway at 12.345 s"``."""
    if not failed(metrics):
        return "ok"
    return f"{metrics['outcome']} at {metrics['outcome_time']:.3f} s"


def _problems(metrics: Mapping[str, Any]) -> list[str]:
    out = []
    if failed(metrics):
        out.append(f"outcome {describe(metrics)}")
    t = metrics.get("theta_outside_box_time")
    if metrics.get("theta_outside_box") and t is not None:
        out.append(f"the true Θ left the controller's design box at {t:.3f} s")
    return out


def warn_if_failed(name: str, metrics: Mapping[str, Any], stacklevel: int = 2) -> None:
    """Issue a FlightWarning naming the flight's outcome when it is not ``ok`` (or Θ left the box)."""
    problems = _problems(metrics)
    if problems:
        warnings.warn(FlightWarning(f"flight {name!r}: " + "; ".join(problems)), stacklevel=stacklevel + 1)

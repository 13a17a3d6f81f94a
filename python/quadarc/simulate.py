"""Fly a scenario in Rust (GIL released) and wrap the result."""

from __future__ import annotations

from quadarc import _core
from quadarc.result import FlightResult
from quadarc.scenario import Scenario

__all__ = ["simulate"]


def simulate(scenario: Scenario, *, log: bool = True, record_every: int = 1) -> FlightResult:
    """Fly ``scenario``. With ``log`` the result holds every ``record_every``-th control
    sample as numpy arrays; the metrics are computed during the flight either way."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a quadarc.Scenario, got {type(scenario).__name__}")
    if not isinstance(log, bool):
        raise TypeError(f"log must be a bool, got {type(log).__name__}")
    out = _core.fly(scenario.to_spec(record_every=record_every), log=log)
    info = {"controller": scenario.controller, "description": scenario.description, "dt": scenario.dt}
    return FlightResult(scenario.name, out["metrics"], out["log"], info)

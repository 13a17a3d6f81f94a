"""Scenarios: what a flight is made of, as frozen dataclasses that turn into the plain dict the
Rust core flies (``Scenario.to_spec``).

Times in seconds, positions in metres, angles in radians, masses in kilograms. Setpoints pass
through the 8th-order prefilter (``filter_bandwidth``, rad/s) before the controller sees them.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence, Union

from quadarc._core import Vehicle

__all__ = [
    "AltitudeAbove",
    "AltitudeBelow",
    "At",
    "AttachPayload",
    "Channel",
    "Disturb",
    "Event",
    "Ramp",
    "ReleasePayload",
    "RotorEfficiency",
    "Scenario",
    "Step",
    "Taut",
    "XAbove",
    "XBelow",
]


@dataclass(frozen=True)
class Step:
    """Jump to ``to`` at time ``at``."""

    at: float
    to: float

    def _spec(self) -> tuple[str, float, float, float]:
        return ("step", float(self.at), float(self.to), 0.0)


@dataclass(frozen=True)
class Ramp:
    """From time ``at``, move towards ``to`` at ``rate`` units per second, then hold."""

    at: float
    to: float
    rate: float

    def _spec(self) -> tuple[str, float, float, float]:
        return ("ramp", float(self.at), float(self.to), float(self.rate))


@dataclass(frozen=True)
class Channel:
    """A setpoint signal: an initial value and a time-ordered sequence of steps and ramps."""

    initial: float = 0.0
    changes: tuple[Union[Step, Ramp], ...] = ()

    def _spec(self) -> tuple[float, list[tuple[str, float, float, float]]]:
        return (float(self.initial), [c._spec() for c in self.changes])


# Triggers -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class At:
    """Fire at time ``t``."""

    t: float

    def _spec(self) -> tuple[Any, ...]:
        return ("time", float(self.t))


@dataclass(frozen=True)
class AltitudeAbove:
    """Fire when z rises to ``z``."""

    z: float

    def _spec(self) -> tuple[Any, ...]:
        return ("altitude_above", float(self.z))


@dataclass(frozen=True)
class AltitudeBelow:
    """Fire when z falls to ``z``."""

    z: float

    def _spec(self) -> tuple[Any, ...]:
        return ("altitude_below", float(self.z))


@dataclass(frozen=True)
class XAbove:
    """Fire when x rises to ``x``."""

    x: float

    def _spec(self) -> tuple[Any, ...]:
        return ("x_above", float(self.x))


@dataclass(frozen=True)
class XBelow:
    """Fire when x falls to ``x``."""

    x: float

    def _spec(self) -> tuple[Any, ...]:
        return ("x_below", float(self.x))


@dataclass(frozen=True)
class Taut:
    """Fire when a wire of ``length`` from the body point ``offset`` to ``anchor`` goes taut."""

    offset: tuple[float, float, float]
    anchor: tuple[float, float, float]
    length: float

    def _spec(self) -> tuple[Any, ...]:
        return ("taut", tuple(self.offset), tuple(self.anchor), float(self.length))


# Actions --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class AttachPayload:
    """Attach a point mass ``mass`` at body offset ``offset`` (the controller is not told)."""

    mass: float
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def _spec(self) -> tuple[Any, ...]:
        return ("attach", float(self.mass), tuple(self.offset))


@dataclass(frozen=True)
class ReleasePayload:
    """Release the payload."""

    def _spec(self) -> tuple[Any, ...]:
        return ("release",)


@dataclass(frozen=True)
class Disturb:
    """Set a constant external force (inertial, N) and torque (body, N m)."""

    force: tuple[float, float, float] = (0.0, 0.0, 0.0)
    torque: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def _spec(self) -> tuple[Any, ...]:
        return ("disturb", tuple(self.force), tuple(self.torque))


@dataclass(frozen=True)
class RotorEfficiency:
    """Scale each rotor's thrust and torque (1 healthy, 0 lost)."""

    efficiency: tuple[float, float, float, float]

    def _spec(self) -> tuple[Any, ...]:
        return ("rotor_efficiency", tuple(self.efficiency))


Trigger = Union[At, AltitudeAbove, AltitudeBelow, XAbove, XBelow, Taut]
Action = Union[AttachPayload, ReleasePayload, Disturb, RotorEfficiency]


@dataclass(frozen=True)
class Event:
    """An action on the plant when ``trigger`` first holds, not before ``not_before``."""

    trigger: Trigger
    action: Action
    not_before: float = 0.0

    def _spec(self) -> dict[str, Any]:
        return {"trigger": self.trigger._spec(), "action": self.action._spec(), "not_before": float(self.not_before)}


CONTROLLERS = ("arc", "pid")


@dataclass(frozen=True)
class Scenario:
    """A whole flight: vehicle, setpoints, events, controller and its parameters.

    ``controller_params`` overrides the controller's defaults by name (see
    ``quadarc.arc_defaults()``, ``quadarc.pid_defaults()``); ``initial_state`` is in the plant
    layout. ``sensing`` is None for ideal measurements, or a dict of overrides of the QBall2-like
    sensing chain (``{}`` for its defaults, see ``quadarc.sensing_defaults()``); ``rotor_lag``
    is None (the paper neglects motor dynamics) or overrides of ``quadarc.rotor_lag_defaults()``.
    ``wind`` is None or a dict: ``mean`` (3,) m/s, ``dryden`` {``w20``, ``altitude``} (MIL-F-8785C
    turbulence), ``gusts`` [{``start``, ``duration``, ``peak`` (3,)}] (1-cosine), ``drag`` N s/m,
    ``centre_of_pressure`` (3,) m. ``seed`` seeds the sensor noise and the turbulence.
    """

    name: str = "custom"
    description: str = ""
    vehicle: Vehicle = field(default_factory=Vehicle.qball2)
    duration: float = 30.0
    dt: float = 1e-3
    substeps: int = 1
    ground: bool = True
    initial_state: tuple[float, ...] = (0.0,) * 12
    filter_bandwidth: float = 4.0
    x: Channel = Channel()
    y: Channel = Channel()
    z: Channel = Channel()
    psi: Channel = Channel()
    events: tuple[Event, ...] = ()
    controller: str = "arc"
    controller_params: Mapping[str, Any] = field(default_factory=dict)
    z_band: float = 0.02
    theta_band: float = 0.02
    sensing: Mapping[str, Any] | None = None
    rotor_lag: Mapping[str, Any] | None = None
    wind: Mapping[str, Any] | None = None
    seed: int = 0

    def replace(self, **changes: Any) -> "Scenario":
        """A copy with some fields changed."""
        return dataclasses.replace(self, **changes)

    def with_params(self, **params: Any) -> "Scenario":
        """A copy with controller parameters overridden."""
        merged = dict(self.controller_params)
        merged.update(params)
        return dataclasses.replace(self, controller_params=merged)

    def to_spec(self, record_every: int = 1) -> dict[str, Any]:
        """The plain dict the Rust core flies."""
        if self.controller not in CONTROLLERS:
            raise ValueError(f"controller must be one of {CONTROLLERS}, got {self.controller!r}")
        if not isinstance(record_every, int) or isinstance(record_every, bool) or record_every < 1:
            raise ValueError(f"record_every must be an integer >= 1, got {record_every!r}")
        for ev in self.events:
            if isinstance(ev.trigger, At) and not (0.0 <= ev.trigger.t <= self.duration):
                raise ValueError(
                    f"event at t = {ev.trigger.t} s lies outside the flight [0, {self.duration}] s"
                )
        return {
            "vehicle": self.vehicle,
            "dt": float(self.dt),
            "duration": float(self.duration),
            "substeps": int(self.substeps),
            "ground": bool(self.ground),
            "initial_state": [float(v) for v in _seq(self.initial_state, 12, "initial_state")],
            "filter_bandwidth": float(self.filter_bandwidth),
            "setpoints": {"x": self.x._spec(), "y": self.y._spec(), "z": self.z._spec(), "psi": self.psi._spec()},
            "events": [e._spec() for e in self.events],
            "controller": {"kind": self.controller, "params": dict(self.controller_params)},
            "metrics": {"z_band": float(self.z_band), "theta_band": float(self.theta_band)},
            "record_every": record_every,
            "sensing": None if self.sensing is None else dict(self.sensing),
            "rotor_lag": None if self.rotor_lag is None else dict(self.rotor_lag),
            "wind": None if self.wind is None else dict(self.wind),
            "seed": _seed(self.seed),
        }


def _seed(seed: Any) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int) or not (0 <= seed < 2**64):
        raise ValueError(f"seed must be an integer in [0, 2**64), got {seed!r}")
    return seed


def _seq(v: Sequence[float], n: int, name: str) -> Sequence[float]:
    if len(v) != n:
        raise ValueError(f"{name} must have {n} elements, got {len(v)}")
    return v

"""Scenarios: what a flight is made of, as frozen dataclasses that turn into the plain dict the
Rust core flies (``Scenario.to_spec``).

Times in seconds, positions in metres, angles in radians, masses in kilograms. Setpoints pass
through the 8th-order prefilter (``filter_bandwidth``, rad/s) before the controller sees them.

The dataclasses take any values; ``to_spec`` (so ``quadarc.simulate``) checks every field and
raises a TypeError (a wrong type) or a ValueError (a wrong value: quadarc.ParameterError for
numbers out of range, quadarc.ShapeError for sequences of the wrong length) whose message names
the field, e.g. ``events[0].action.mass``. Ranges the core knows (gains, sensing, wind, ...) are
checked there, with the same kind of message.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence, Union

import numpy as np

from quadarc._core import ParameterError, ShapeError, Vehicle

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

    def _spec(self, where: str = "step") -> tuple[str, float, float, float]:
        return ("step", _real(self.at, f"{where}.at"), _real(self.to, f"{where}.to"), 0.0)


@dataclass(frozen=True)
class Ramp:
    """From time ``at``, move towards ``to`` at ``rate`` units per second, then hold."""

    at: float
    to: float
    rate: float

    def _spec(self, where: str = "ramp") -> tuple[str, float, float, float]:
        return ("ramp", _real(self.at, f"{where}.at"), _real(self.to, f"{where}.to"), _real(self.rate, f"{where}.rate"))


@dataclass(frozen=True)
class Channel:
    """A setpoint signal: an initial value and a time-ordered sequence of steps and ramps."""

    initial: float = 0.0
    changes: tuple[Union[Step, Ramp], ...] = ()

    def _spec(self, where: str = "channel") -> tuple[float, list[tuple[str, float, float, float]]]:
        changes = _items(self.changes, f"{where}.changes")
        for i, c in enumerate(changes):
            if not isinstance(c, (Step, Ramp)):
                raise TypeError(f"{where}.changes[{i}] must be a Step or a Ramp, got {type(c).__name__}")
        return (_real(self.initial, f"{where}.initial"), [c._spec(f"{where}.changes[{i}]") for i, c in enumerate(changes)])


# Triggers -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class At:
    """Fire at time ``t``."""

    t: float

    def _spec(self, where: str = "trigger") -> tuple[Any, ...]:
        return ("time", _real(self.t, f"{where}.t"))


@dataclass(frozen=True)
class AltitudeAbove:
    """Fire when z rises to ``z``."""

    z: float

    def _spec(self, where: str = "trigger") -> tuple[Any, ...]:
        return ("altitude_above", _real(self.z, f"{where}.z"))


@dataclass(frozen=True)
class AltitudeBelow:
    """Fire when z falls to ``z``."""

    z: float

    def _spec(self, where: str = "trigger") -> tuple[Any, ...]:
        return ("altitude_below", _real(self.z, f"{where}.z"))


@dataclass(frozen=True)
class XAbove:
    """Fire when x rises to ``x``."""

    x: float

    def _spec(self, where: str = "trigger") -> tuple[Any, ...]:
        return ("x_above", _real(self.x, f"{where}.x"))


@dataclass(frozen=True)
class XBelow:
    """Fire when x falls to ``x``."""

    x: float

    def _spec(self, where: str = "trigger") -> tuple[Any, ...]:
        return ("x_below", _real(self.x, f"{where}.x"))


@dataclass(frozen=True)
class Taut:
    """Fire when a wire of ``length`` from the body point ``offset`` to ``anchor`` goes taut."""

    offset: tuple[float, float, float]
    anchor: tuple[float, float, float]
    length: float

    def _spec(self, where: str = "trigger") -> tuple[Any, ...]:
        return ("taut", _vec(self.offset, 3, f"{where}.offset"), _vec(self.anchor, 3, f"{where}.anchor"),
                _real(self.length, f"{where}.length"))


# Actions --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class AttachPayload:
    """Attach a point mass ``mass`` at body offset ``offset`` (the controller is not told)."""

    mass: float
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def _spec(self, where: str = "action") -> tuple[Any, ...]:
        return ("attach", _real(self.mass, f"{where}.mass"), _vec(self.offset, 3, f"{where}.offset"))


@dataclass(frozen=True)
class ReleasePayload:
    """Release the payload."""

    def _spec(self, where: str = "action") -> tuple[Any, ...]:
        return ("release",)


@dataclass(frozen=True)
class Disturb:
    """Set a constant external force (inertial, N) and torque (body, N m)."""

    force: tuple[float, float, float] = (0.0, 0.0, 0.0)
    torque: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def _spec(self, where: str = "action") -> tuple[Any, ...]:
        return ("disturb", _vec(self.force, 3, f"{where}.force"), _vec(self.torque, 3, f"{where}.torque"))


@dataclass(frozen=True)
class RotorEfficiency:
    """Scale each rotor's thrust and torque (1 healthy, 0 lost)."""

    efficiency: tuple[float, float, float, float]

    def _spec(self, where: str = "action") -> tuple[Any, ...]:
        return ("rotor_efficiency", _vec(self.efficiency, 4, f"{where}.efficiency"))


Trigger = Union[At, AltitudeAbove, AltitudeBelow, XAbove, XBelow, Taut]
Action = Union[AttachPayload, ReleasePayload, Disturb, RotorEfficiency]
_TRIGGERS = (At, AltitudeAbove, AltitudeBelow, XAbove, XBelow, Taut)
_ACTIONS = (AttachPayload, ReleasePayload, Disturb, RotorEfficiency)


@dataclass(frozen=True)
class Event:
    """An action on the plant when ``trigger`` first holds, not before ``not_before``."""

    trigger: Trigger
    action: Action
    not_before: float = 0.0

    def _spec(self, where: str = "event") -> dict[str, Any]:
        if not isinstance(self.trigger, _TRIGGERS):
            raise TypeError(f"{where}.trigger must be one of {', '.join(t.__name__ for t in _TRIGGERS)}, "
                            f"got {type(self.trigger).__name__}")
        if not isinstance(self.action, _ACTIONS):
            raise TypeError(f"{where}.action must be one of {', '.join(a.__name__ for a in _ACTIONS)}, "
                            f"got {type(self.action).__name__}")
        return {"trigger": self.trigger._spec(f"{where}.trigger"), "action": self.action._spec(f"{where}.action"),
                "not_before": _real(self.not_before, f"{where}.not_before")}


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
        """The plain dict the Rust core flies; every field checked (see the module's doc)."""
        if not isinstance(self.name, str):
            raise TypeError(f"name must be a str, got {type(self.name).__name__}")
        if not isinstance(self.description, str):
            raise TypeError(f"description must be a str, got {type(self.description).__name__}")
        if not isinstance(self.vehicle, Vehicle):
            raise TypeError(f"vehicle must be a quadarc.Vehicle, got {type(self.vehicle).__name__}")
        if not isinstance(self.controller, str) or self.controller not in CONTROLLERS:
            raise ValueError(f"controller must be one of {CONTROLLERS}, got {self.controller!r}")
        record_every = _int(record_every, "record_every", 1, 2**63 - 1)
        duration = _positive(self.duration, "duration")
        dt = _positive(self.dt, "dt")
        if dt > duration:
            raise ParameterError(f"dt must not exceed duration, got dt = {dt} s > duration = {duration} s")
        events = _items(self.events, "events")
        for i, ev in enumerate(events):
            if not isinstance(ev, Event):
                raise TypeError(f"events[{i}] must be a quadarc.Event, got {type(ev).__name__}")
        event_specs = [ev._spec(f"events[{i}]") for i, ev in enumerate(events)]
        for i, ev in enumerate(events):
            if isinstance(ev.trigger, At) and not (0.0 <= ev.trigger.t <= duration):
                raise ParameterError(
                    f"events[{i}].trigger.t: event at t = {ev.trigger.t} s lies outside the flight [0, {duration}] s"
                )
        channels = {}
        for ch in ("x", "y", "z", "psi"):
            c = getattr(self, ch)
            if not isinstance(c, Channel):
                raise TypeError(f"{ch} must be a quadarc.Channel, got {type(c).__name__}")
            channels[ch] = c._spec(ch)
        return {
            "vehicle": self.vehicle,
            "dt": dt,
            "duration": duration,
            "substeps": _int(self.substeps, "substeps", 1, 2**32 - 1),
            "ground": _flag(self.ground, "ground"),
            "initial_state": _vec(self.initial_state, 12, "initial_state"),
            "filter_bandwidth": _real(self.filter_bandwidth, "filter_bandwidth"),
            "setpoints": channels,
            "events": event_specs,
            "controller": {"kind": self.controller, "params": _table(self.controller_params, "controller_params")},
            "metrics": {"z_band": _real(self.z_band, "z_band"), "theta_band": _real(self.theta_band, "theta_band")},
            "record_every": record_every,
            "sensing": None if self.sensing is None else _table(self.sensing, "sensing"),
            "rotor_lag": None if self.rotor_lag is None else _table(self.rotor_lag, "rotor_lag"),
            "wind": None if self.wind is None else _table(self.wind, "wind"),
            "seed": _seed(self.seed),
        }


# Checks of the fields, each naming the field ------------------------------------------------


def _is_bool(v: Any) -> bool:
    return isinstance(v, (bool, np.bool_))


def _real(v: Any, name: str) -> float:
    """A real number (int or float, numpy's included; not bool) as a float."""
    if _is_bool(v) or not isinstance(v, numbers.Real):
        raise TypeError(f"{name} must be a number, got {type(v).__name__}")
    try:
        return float(v)
    except OverflowError:
        raise ParameterError(f"{name} must be a finite number, got an integer too large for a float") from None


def _positive(v: Any, name: str) -> float:
    x = _real(v, name)
    if not (math.isfinite(x) and x > 0):
        raise ParameterError(f"{name} must be finite and > 0, got {x}")
    return x


def _int(v: Any, name: str, lo: int, hi: int) -> int:
    if _is_bool(v) or not isinstance(v, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {type(v).__name__}")
    if not lo <= int(v) <= hi:
        raise ParameterError(f"{name} must be an integer in [{lo}, {hi}], got {v!r}")
    return int(v)


def _flag(v: Any, name: str) -> bool:
    if not _is_bool(v):
        raise TypeError(f"{name} must be a bool, got {type(v).__name__}")
    return bool(v)


def _items(v: Any, name: str) -> Sequence[Any]:
    """A tuple or list (not a str, a dict or a lone object)."""
    if not isinstance(v, (tuple, list)):
        raise TypeError(f"{name} must be a tuple or a list, got {type(v).__name__}")
    return v


def _vec(v: Any, n: int, name: str) -> list[float]:
    """n real numbers from a sequence or a 1-d array."""
    if isinstance(v, np.ndarray):
        if v.ndim != 1:
            raise ShapeError(f"{name} must have {n} elements, got an array of shape {v.shape}")
        v = list(v)
    if isinstance(v, (str, bytes, Mapping)) or not isinstance(v, Sequence):
        raise TypeError(f"{name} must be a sequence of {n} numbers, got {type(v).__name__}")
    if len(v) != n:
        raise ShapeError(f"{name} must have {n} elements, got {len(v)}")
    return [_real(x, f"{name}[{i}]") for i, x in enumerate(v)]


def _table(v: Any, name: str) -> dict[str, Any]:
    """A mapping with str keys, as a dict (its values are checked by the core, by name)."""
    if not isinstance(v, Mapping):
        raise TypeError(f"{name} must be a dict, got {type(v).__name__}")
    for k in v:
        if not isinstance(k, str):
            raise TypeError(f"{name} keys must be strings, got {k!r}")
    return dict(v)


def _seed(seed: Any) -> int:
    if _is_bool(seed) or not isinstance(seed, numbers.Integral) or not (0 <= int(seed) < 2**64):
        raise ValueError(f"seed must be an integer in [0, 2**64), got {seed!r}")
    return int(seed)

"""Scenarios from TOML files (parsed with the standard library's tomllib).

Either start from a built-in scenario and change it::

    base = "paper-experiment"          # a name from `quadarc list`
    [base_args]                        # keyword arguments of its builder
    payload = 0.3
    wire_length = 0.5

or describe one from scratch (every key optional; these are the defaults of quadarc.Scenario)::

    name = "hop"
    duration = 20.0
    dt = 0.001
    substeps = 1
    controller = "arc"                 # or "pid"
    seed = 0
    filter_bandwidth = 4.0
    initial_state = [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    [vehicle]                          # omitted: the QBall2
    mass = 1.73
    inertia = [0.3, 0.3, 0.4]          # diagonal, or a 3×3 list
    ct = 12.0
    cq = 0.4
    arm = 0.2
    [setpoints.z]
    initial = 0.0
    changes = [{ kind = "step", at = 1.0, to = 1.0 }, { kind = "ramp", at = 10.0, to = 0.5, rate = 0.1 }]
    [[events]]
    trigger = { kind = "time", t = 8.0 }        # or altitude_above/altitude_below (z), x_above/x_below (x)
    action = { kind = "attach", mass = 0.4, offset = [0.0, 0.0, -0.1] }   # or release, disturb, rotor_efficiency
    [controller_params]
    k2 = 3.0
    [sensing]                          # present: QBall2-like sensing with these overrides
    mocap_rate = 120.0
    [rotor_lag]                        # present: rotor dynamics with these overrides
    time_constant = 0.03

Unknown keys are errors naming the key. Top-level keys given next to ``base`` override the
built-in scenario's fields.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any, Mapping

from quadarc._core import Vehicle
from quadarc import scenarios
from quadarc.scenario import (
    AltitudeAbove,
    AltitudeBelow,
    At,
    AttachPayload,
    Channel,
    Disturb,
    Event,
    Ramp,
    ReleasePayload,
    RotorEfficiency,
    Scenario,
    Step,
    XAbove,
    XBelow,
)

__all__ = ["ScenarioFileError", "load_scenario", "scenario_from_dict"]


class ScenarioFileError(ValueError):
    """A scenario file is malformed; the message names the key."""


_TOP = {"base", "base_args", "name", "description", "duration", "dt", "substeps", "ground", "controller", "seed",
        "filter_bandwidth", "initial_state", "vehicle", "setpoints", "events", "controller_params", "sensing",
        "rotor_lag", "wind", "z_band", "theta_band"}
_SCALARS = {"name", "description", "duration", "dt", "substeps", "ground", "controller", "seed", "filter_bandwidth",
            "z_band", "theta_band"}


def _check(d: Mapping[str, Any], allowed: set[str], where: str) -> None:
    if not isinstance(d, Mapping):
        raise ScenarioFileError(f"{where} must be a table")
    for k in d:
        if k not in allowed:
            raise ScenarioFileError(f"unknown key {k!r} in {where}; expected one of: {', '.join(sorted(allowed))}")


def _need(d: Mapping[str, Any], key: str, where: str) -> Any:
    if key not in d:
        raise ScenarioFileError(f"{where} needs {key!r}")
    return d[key]


def _channel(d: Mapping[str, Any], where: str) -> Channel:
    _check(d, {"initial", "changes"}, where)
    changes = []
    for i, c in enumerate(d.get("changes", [])):
        w = f"{where}.changes[{i}]"
        kind = _need(c, "kind", w)
        if kind == "step":
            _check(c, {"kind", "at", "to"}, w)
            changes.append(Step(float(_need(c, "at", w)), float(_need(c, "to", w))))
        elif kind == "ramp":
            _check(c, {"kind", "at", "to", "rate"}, w)
            changes.append(Ramp(float(_need(c, "at", w)), float(_need(c, "to", w)), float(_need(c, "rate", w))))
        else:
            raise ScenarioFileError(f"{w}.kind must be 'step' or 'ramp', got {kind!r}")
    return Channel(float(d.get("initial", 0.0)), tuple(changes))


def _trigger(d: Mapping[str, Any], where: str) -> Any:
    kind = _need(d, "kind", where)
    forms = {"time": ("t", At), "altitude_above": ("z", AltitudeAbove), "altitude_below": ("z", AltitudeBelow),
             "x_above": ("x", XAbove), "x_below": ("x", XBelow)}
    if kind not in forms:
        raise ScenarioFileError(f"{where}.kind must be one of {', '.join(forms)}, got {kind!r}")
    key, cls = forms[kind]
    _check(d, {"kind", key}, where)
    return cls(float(_need(d, key, where)))


def _action(d: Mapping[str, Any], where: str) -> Any:
    kind = _need(d, "kind", where)
    if kind == "attach":
        _check(d, {"kind", "mass", "offset"}, where)
        return AttachPayload(float(_need(d, "mass", where)), tuple(float(v) for v in d.get("offset", (0.0, 0.0, 0.0))))
    if kind == "release":
        _check(d, {"kind"}, where)
        return ReleasePayload()
    if kind == "disturb":
        _check(d, {"kind", "force", "torque"}, where)
        return Disturb(tuple(d.get("force", (0.0, 0.0, 0.0))), tuple(d.get("torque", (0.0, 0.0, 0.0))))
    if kind == "rotor_efficiency":
        _check(d, {"kind", "efficiency"}, where)
        return RotorEfficiency(tuple(float(v) for v in _need(d, "efficiency", where)))
    raise ScenarioFileError(f"{where}.kind must be attach, release, disturb or rotor_efficiency, got {kind!r}")


def scenario_from_dict(d: Mapping[str, Any]) -> Scenario:
    """A Scenario from the parsed TOML (see the module docstring for the schema)."""
    _check(d, _TOP, "the scenario file")
    if "base" in d:
        base_args = d.get("base_args", {})
        _check(base_args, set(base_args), "base_args")
        sc = scenarios.get(d["base"], **base_args)
    else:
        if "base_args" in d:
            raise ScenarioFileError("base_args needs base")
        sc = Scenario()
    changes: dict[str, Any] = {k: d[k] for k in _SCALARS if k in d}
    if "initial_state" in d:
        changes["initial_state"] = tuple(float(v) for v in d["initial_state"])
    if "vehicle" in d:
        v = d["vehicle"]
        _check(v, {"mass", "inertia", "ct", "cq", "arm", "g"}, "vehicle")
        q = Vehicle.qball2()
        changes["vehicle"] = q.replace(**{k: v[k] for k in v})
    if "setpoints" in d:
        _check(d["setpoints"], {"x", "y", "z", "psi"}, "setpoints")
        for ch, spec in d["setpoints"].items():
            changes[ch] = _channel(spec, f"setpoints.{ch}")
    if "events" in d:
        evs = []
        for i, e in enumerate(d["events"]):
            w = f"events[{i}]"
            _check(e, {"trigger", "action", "not_before"}, w)
            evs.append(Event(_trigger(_need(e, "trigger", w), f"{w}.trigger"), _action(_need(e, "action", w), f"{w}.action"),
                             float(e.get("not_before", 0.0))))
        changes["events"] = tuple(evs)
    if "controller_params" in d:
        changes["controller_params"] = {**sc.controller_params, **d["controller_params"]}
    for k in ("sensing", "rotor_lag", "wind"):
        if k in d:
            changes[k] = dict(d[k])
    return sc.replace(**changes)


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario TOML file."""
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as e:
        raise ScenarioFileError(f"{p}: not valid TOML: {e}") from None
    try:
        return scenario_from_dict(data)
    except ScenarioFileError as e:
        raise ScenarioFileError(f"{p}: {e}") from None

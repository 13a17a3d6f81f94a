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
    controller = "arc"                 # or "pid", "px4"
    seed = 0
    filter_bandwidth = 4.0
    initial_state = [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    [vehicle]                          # omitted: the QBall2
    mass = 1.73
    inertia = [0.3, 0.3, 0.4]          # diagonal, or a 3×3 list
    ct = 12.0
    cq = 0.4
    arm = 0.2
    [model]                            # the vehicle the controller believes; omitted: the vehicle's own
    mass = 1.6                         # keys as [vehicle], each missing one taken from [vehicle]
    [setpoints.z]
    initial = 0.0
    changes = [{ kind = "step", at = 1.0, to = 1.0 }, { kind = "ramp", at = 10.0, to = 0.5, rate = 0.1 }]
    [[events]]
    trigger = { kind = "time", t = 8.0 }        # or altitude_above/altitude_below (z), x_above/x_below (x)
    action = { kind = "attach", mass = 0.4, offset = [0.0, 0.0, -0.1] }   # or attach_cable, release, disturb, rotor_efficiency
    # attach_cable: { kind = "attach_cable", mass = 0.4, attachment = [0.03, 0, -0.05], length = 0.6,
    #                 stiffness = 3000.0, damping = 3.3, position = [0.03, 0, -0.15], omega_h = 0.1 }
    #                 (stiffness, damping, position, omega_h optional; see quadarc.AttachCable)
    [controller_params]
    k2 = 3.0
    [sensing]                          # present: QBall2-like sensing with these overrides
    mocap_rate = 120.0
    dropouts = [[5.0, 5.5]]            # (start, end) pairs in seconds, no frames in between
    [rotor_lag]                        # present: rotor dynamics with these overrides
    time_constant = 0.03
    [limits]                           # overrides of the outcome limits (quadarc.outcome_limits())
    flyaway_distance = 5.0

Unknown keys are errors naming the key. Top-level keys given next to ``base`` override the
built-in scenario's fields. ``load_scenario`` checks every value as the flight would; its errors
name the file and the key path (``my.toml: wind.gusts[1]: gust needs 'peak'``; docs/files.md).
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path
from typing import Any, Mapping

from quadarc import _core, catalog
from quadarc._core import Vehicle
from quadarc.scenario import (
    AltitudeAbove,
    AltitudeBelow,
    At,
    AttachCable,
    AttachPayload,
    Channel,
    Disturb,
    Event,
    Ramp,
    ReleasePayload,
    RotorEfficiency,
    Scenario,
    Step,
    Taut,
    XAbove,
    XBelow,
)

__all__ = ["ScenarioFileError", "load_scenario", "scenario_from_dict", "scenario_to_dict"]


class ScenarioFileError(ValueError):
    """A scenario file is malformed; the message names the key."""


_TOP = {"base", "base_args", "name", "description", "duration", "dt", "substeps", "ground", "floor_depth", "controller",
        "seed",
        "filter_bandwidth", "initial_state", "vehicle", "model", "setpoints", "events", "controller_params", "sensing",
        "rotor_lag", "wind", "z_band", "theta_band", "limits"}
_SCALARS = {"name", "description", "duration", "dt", "substeps", "ground", "floor_depth", "controller", "seed",
            "filter_bandwidth",
            "z_band", "theta_band"}


def _check(d: Any, allowed: set[str], where: str) -> None:
    if not isinstance(d, Mapping):
        raise ScenarioFileError(f"{where} must be a table, got {_kind(d)}")
    for k in d:
        if k not in allowed:
            raise ScenarioFileError(f"unknown key {k!r} in {where}; expected one of: {', '.join(sorted(allowed))}")


def _kind(v: Any) -> str:
    """What a TOML value is, for messages."""
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, (int, float)):
        return f"the number {v!r}"
    if isinstance(v, str):
        return f"the string {v!r}"
    if isinstance(v, list):
        return "an array"
    if isinstance(v, Mapping):
        return "a table"
    return f"a {type(v).__name__}"


def _need(d: Mapping[str, Any], key: str, where: str) -> Any:
    if key not in d:
        raise ScenarioFileError(f"{where} needs {key!r}")
    return d[key]


def _num(v: Any, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ScenarioFileError(f"{where} must be a number, got {_kind(v)}")
    try:
        return float(v)
    except OverflowError:
        raise ScenarioFileError(f"{where} must be a finite number, got an integer too large for a float") from None


def _array(v: Any, where: str) -> list[Any]:
    if not isinstance(v, list):
        raise ScenarioFileError(f"{where} must be an array, got {_kind(v)}")
    return v


def _nums(v: Any, n: int, where: str) -> tuple[float, ...]:
    v = _array(v, where)
    if len(v) != n:
        raise ScenarioFileError(f"{where} must have {n} numbers, got {len(v)}")
    return tuple(_num(x, f"{where}[{i}]") for i, x in enumerate(v))


def _table(v: Any, where: str) -> dict[str, Any]:
    if not isinstance(v, Mapping):
        raise ScenarioFileError(f"{where} must be a table, got {_kind(v)}")
    return dict(v)


def _channel(d: Any, where: str) -> Channel:
    _check(d, {"initial", "changes"}, where)
    changes = []
    for i, c in enumerate(_array(d.get("changes", []), f"{where}.changes")):
        w = f"{where}.changes[{i}]"
        if not isinstance(c, Mapping):
            raise ScenarioFileError(f"{w} must be a table, got {_kind(c)}")
        kind = _need(c, "kind", w)
        if kind == "step":
            _check(c, {"kind", "at", "to"}, w)
            changes.append(Step(_num(_need(c, "at", w), f"{w}.at"), _num(_need(c, "to", w), f"{w}.to")))
        elif kind == "ramp":
            _check(c, {"kind", "at", "to", "rate"}, w)
            changes.append(Ramp(_num(_need(c, "at", w), f"{w}.at"), _num(_need(c, "to", w), f"{w}.to"),
                                _num(_need(c, "rate", w), f"{w}.rate")))
        else:
            raise ScenarioFileError(f"{w}.kind must be 'step' or 'ramp', got {kind!r}")
    return Channel(_num(d.get("initial", 0.0), f"{where}.initial"), tuple(changes))


def _trigger(d: Any, where: str) -> Any:
    if not isinstance(d, Mapping):
        raise ScenarioFileError(f"{where} must be a table, got {_kind(d)}")
    kind = _need(d, "kind", where)
    if kind == "taut":
        _check(d, {"kind", "offset", "anchor", "length"}, where)
        return Taut(_nums(_need(d, "offset", where), 3, f"{where}.offset"),
                    _nums(_need(d, "anchor", where), 3, f"{where}.anchor"),
                    _num(_need(d, "length", where), f"{where}.length"))
    forms = {"time": ("t", At), "altitude_above": ("z", AltitudeAbove), "altitude_below": ("z", AltitudeBelow),
             "x_above": ("x", XAbove), "x_below": ("x", XBelow)}
    if not isinstance(kind, str) or kind not in forms:
        raise ScenarioFileError(f"{where}.kind must be one of {', '.join(forms)}, taut, got {kind!r}")
    key, cls = forms[kind]
    _check(d, {"kind", key}, where)
    return cls(_num(_need(d, key, where), f"{where}.{key}"))


def _action(d: Any, where: str) -> Any:
    if not isinstance(d, Mapping):
        raise ScenarioFileError(f"{where} must be a table, got {_kind(d)}")
    kind = _need(d, "kind", where)
    if kind == "attach":
        _check(d, {"kind", "mass", "offset"}, where)
        return AttachPayload(_num(_need(d, "mass", where), f"{where}.mass"),
                             _nums(d.get("offset", [0.0, 0.0, 0.0]), 3, f"{where}.offset"))
    if kind == "attach_cable":
        _check(d, {"kind", "mass", "attachment", "length", "stiffness", "damping", "position", "omega_h"}, where)

        def opt(key: str) -> float | None:
            return None if key not in d else _num(d[key], f"{where}.{key}")

        return AttachCable(_num(_need(d, "mass", where), f"{where}.mass"),
                           _nums(_need(d, "attachment", where), 3, f"{where}.attachment"),
                           _num(_need(d, "length", where), f"{where}.length"), stiffness=opt("stiffness"),
                           damping=opt("damping"),
                           position=None if "position" not in d else _nums(d["position"], 3, f"{where}.position"),
                           omega_h=opt("omega_h"))
    if kind == "release":
        _check(d, {"kind"}, where)
        return ReleasePayload()
    if kind == "disturb":
        _check(d, {"kind", "force", "torque"}, where)
        return Disturb(_nums(d.get("force", [0.0, 0.0, 0.0]), 3, f"{where}.force"),
                       _nums(d.get("torque", [0.0, 0.0, 0.0]), 3, f"{where}.torque"))
    if kind == "rotor_efficiency":
        _check(d, {"kind", "efficiency"}, where)
        return RotorEfficiency(_nums(_need(d, "efficiency", where), 4, f"{where}.efficiency"))
    raise ScenarioFileError(f"{where}.kind must be attach, attach_cable, release, disturb or rotor_efficiency, got {kind!r}")


def scenario_from_dict(d: Mapping[str, Any]) -> Scenario:
    """A Scenario from the parsed TOML (see the module docstring for the schema). A malformed
    table is a ScenarioFileError naming the key; the values of the scalar fields are checked
    when the scenario is flown (quadarc.Scenario.to_spec), with the same names, or by
    ``load_scenario``, which checks them all."""
    _check(d, _TOP, "the scenario file")
    if "base" in d:
        base = d["base"]
        if not isinstance(base, str):
            raise ScenarioFileError(f"base must be the name of a built-in scenario, got {_kind(base)}")
        base_args = _table(d.get("base_args", {}), "base_args")
        try:
            catalog.builder(base)
        except ValueError as e:
            raise ScenarioFileError(f"base: {e}") from None
        try:
            sc = catalog.get(base, **base_args)
        except (TypeError, ValueError, KeyError) as e:
            raise ScenarioFileError(f"base_args do not fit the scenario {base!r}: {type(e).__name__}: {e}") from None
    else:
        if "base_args" in d:
            raise ScenarioFileError("base_args needs base")
        sc = Scenario()
    changes: dict[str, Any] = {k: d[k] for k in _SCALARS if k in d}
    if "initial_state" in d:
        changes["initial_state"] = _nums(d["initial_state"], 12, "initial_state")
    if "vehicle" in d:
        v = d["vehicle"]
        _check(v, {"mass", "inertia", "ct", "cq", "arm", "g"}, "vehicle")
        try:
            changes["vehicle"] = Vehicle.qball2().replace(**{k: v[k] for k in v})
        except (TypeError, ValueError) as e:
            raise ScenarioFileError(f"vehicle: {e}") from None
    if "model" in d:
        v = d["model"]
        _check(v, {"mass", "inertia", "ct", "cq", "arm", "g"}, "model")
        try:
            changes["model"] = changes.get("vehicle", sc.vehicle).replace(**{k: v[k] for k in v})
        except (TypeError, ValueError) as e:
            raise ScenarioFileError(f"model: {e}") from None
    if "setpoints" in d:
        _check(d["setpoints"], {"x", "y", "z", "psi"}, "setpoints")
        for ch, spec in d["setpoints"].items():
            changes[ch] = _channel(spec, f"setpoints.{ch}")
    if "events" in d:
        evs = []
        for i, e in enumerate(_array(d["events"], "events")):
            w = f"events[{i}]"
            _check(e, {"trigger", "action", "not_before"}, w)
            evs.append(Event(_trigger(_need(e, "trigger", w), f"{w}.trigger"), _action(_need(e, "action", w), f"{w}.action"),
                             _num(e.get("not_before", 0.0), f"{w}.not_before")))
        changes["events"] = tuple(evs)
    if "controller_params" in d:
        changes["controller_params"] = {**sc.controller_params, **_table(d["controller_params"], "controller_params")}
    if "limits" in d:
        changes["limits"] = {**sc.limits, **_table(d["limits"], "limits")}
    for k in ("sensing", "rotor_lag", "wind"):
        if k in d:
            changes[k] = _table(d[k], k)
    return sc.replace(**changes)


_TRIGGER_FORMS = {At: ("time", "t"), AltitudeAbove: ("altitude_above", "z"), AltitudeBelow: ("altitude_below", "z"),
                  XAbove: ("x_above", "x"), XBelow: ("x_below", "x")}


def _plain(v: Any) -> Any:
    """Tuples as lists, numpy numbers and arrays as Python ones: what TOML and JSON hold."""
    if isinstance(v, Mapping):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if hasattr(v, "tolist"):
        return v.tolist()
    return v


def _vehicle_dict(v: Vehicle) -> dict[str, Any]:
    return {"mass": v.mass, "inertia": v.inertia.tolist(), "ct": v.ct, "cq": v.cq, "arm": v.arm, "g": v.g}


def _trigger_dict(t: Any) -> dict[str, Any]:
    if isinstance(t, Taut):
        return {"kind": "taut", "offset": list(t.offset), "anchor": list(t.anchor), "length": t.length}
    kind, key = _TRIGGER_FORMS[type(t)]
    return {"kind": kind, key: getattr(t, key)}


def _action_dict(a: Any) -> dict[str, Any]:
    if isinstance(a, AttachPayload):
        return {"kind": "attach", "mass": a.mass, "offset": list(a.offset)}
    if isinstance(a, AttachCable):
        d = {"kind": "attach_cable", "mass": a.mass, "attachment": list(a.attachment), "length": a.length}
        for k in ("stiffness", "damping", "omega_h"):
            if getattr(a, k) is not None:
                d[k] = getattr(a, k)
        if a.position is not None:
            d["position"] = list(a.position)
        return d
    if isinstance(a, ReleasePayload):
        return {"kind": "release"}
    if isinstance(a, Disturb):
        return {"kind": "disturb", "force": list(a.force), "torque": list(a.torque)}
    return {"kind": "rotor_efficiency", "efficiency": list(a.efficiency)}


def scenario_to_dict(sc: Scenario) -> dict[str, Any]:
    """The scenario as the tables of a scenario file, every field given (no ``base``): the
    inverse of ``scenario_from_dict``, so that ``scenario_from_dict(scenario_to_dict(sc))``
    flies the same bits. Plain numbers, strings, lists and dicts, for JSON (a saved run) or TOML
    (where no value is None: a ``sensing`` override ``estimator = None`` has no TOML form)."""
    if not isinstance(sc, Scenario):
        raise TypeError(f"scenario must be a quadarc.Scenario, got {type(sc).__name__}")
    sc.to_spec()  # every field checked, so that what is written loads
    d: dict[str, Any] = {k: getattr(sc, k) for k in sorted(_SCALARS)}
    d["initial_state"] = list(sc.initial_state)
    d["vehicle"] = _vehicle_dict(sc.vehicle)
    if sc.model is not None:
        d["model"] = _vehicle_dict(sc.model)
    d["setpoints"] = {ch: {"initial": getattr(sc, ch).initial,
                           "changes": [{"kind": "step", "at": c.at, "to": c.to} if isinstance(c, Step)
                                       else {"kind": "ramp", "at": c.at, "to": c.to, "rate": c.rate}
                                       for c in getattr(sc, ch).changes]}
                      for ch in ("x", "y", "z", "psi")}
    d["events"] = [{"trigger": _trigger_dict(e.trigger), "action": _action_dict(e.action), "not_before": e.not_before}
                   for e in sc.events]
    d["controller_params"] = _plain(sc.controller_params)
    d["limits"] = _plain(sc.limits)
    for k in ("sensing", "rotor_lag", "wind"):
        v = getattr(sc, k)
        if v is not None:
            d[k] = _plain(v)
    return _plain(d)


def _in_file(p: Path, e: Exception) -> Exception:
    """``e`` with its message prefixed by the file, of the same type where the type allows it
    (ParameterError, ShapeError, TypeError, ...), else a ScenarioFileError or a TypeError."""
    msg = f"{p}: {e}"
    try:
        named = type(e)(msg)
    except Exception:  # an exception type that wants more than a message
        named = TypeError(msg) if isinstance(e, TypeError) else ScenarioFileError(msg)
    if str(named) != msg:  # pragma: no cover - a type that rewrites its message
        named = TypeError(msg) if isinstance(e, TypeError) else ScenarioFileError(msg)
    return named


def _too_deep(p: Path) -> ScenarioFileError:
    return ScenarioFileError(f"{p}: nested too deeply (arrays or tables inside one another beyond Python's "
                             "recursion limit)")


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario TOML file (UTF-8) and check every value of its scenario as a flight would
    (quadarc.Scenario.to_spec and the core's checks), so that a file that loads also flies.

    Every error names the file and the key path (``my.toml: wind.gusts[1]: gust needs 'peak'``,
    ``my.toml: controller_params: k2 must be a real number, got str``): a malformed table, an
    unknown key or TOML that does not parse (or nests too deeply) is a ScenarioFileError; a value
    the flight refuses is the error the flight raises (quadarc.ParameterError, ShapeError,
    TypeError: ValueErrors and TypeErrors as documented by quadarc.scenario), its message
    prefixed by the file. A file that cannot be read is the OSError of the system."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or a path, got {type(path).__name__}")
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as e:
        raise ScenarioFileError(f"{p}: not valid TOML: {e}") from None
    except UnicodeDecodeError as e:
        raise ScenarioFileError(f"{p}: not UTF-8 text: {e}") from None
    except RecursionError:
        raise _too_deep(p) from None
    try:
        sc = scenario_from_dict(data)
        _core.check_spec(sc.to_spec())
    except ScenarioFileError as e:
        raise ScenarioFileError(f"{p}: {e}") from None
    except RecursionError:
        raise _too_deep(p) from None
    except (TypeError, ValueError) as e:
        raise _in_file(p, e) from None
    return sc

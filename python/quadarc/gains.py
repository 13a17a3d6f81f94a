"""Tuned gains per vehicle: where the results of the fair tuning (quadarc.tuning) are kept, how
they are found again, and the warning for a flight whose gains were tuned for another vehicle or
not at all.

A result belongs to the vehicle its controllers were tuned on, named by :func:`fingerprint` (a
hash of the vehicle's parameters: mass, inertia, cT, cQ, arm, g; the same numbers give the same
fingerprint on every machine). The QBall2's result is built in (python/quadarc/data/
tuned_gains.json, name ``"qball2"``). Others live in a store, a JSON file of results keyed by
fingerprint, each with a name: :func:`save` adds one, :func:`load` finds one by name, by
fingerprint or by vehicle. The store is the file given as ``path`` or, by default,
:func:`default_store` (``$QUADARC_TUNED_GAINS``, else ``$XDG_DATA_HOME/quadarc/tuned_gains.json``,
else ``~/.local/share/quadarc/tuned_gains.json``).

``quadarc.simulate`` warns with a :class:`TuningWarning` (a FlightWarning) when the controller's
tuned gains (the names its parametrisation gives, quadarc.parametrisation) are, on the vehicle
the controller believes (``Scenario.believed``: the model, else the plant):

- those of a result for another vehicle (built in or in the default store), or
- left at their defaults on a vehicle other than the QBall2: the defaults are the QBall2's
  (the paper's Table I and the baseline of docs/derivation.md §13), tuned for nothing else.

Gains set by hand that match no result are the user's own and do not warn.

**Presets** (``Vehicle.crazyflie()``, ``Vehicle.hummingbird()``) have built-in results too, from a
stated rule rather than a search (:func:`transferred`): ARC flies the QBall2's closed-loop
bandwidths on the preset's Θ — Table I's k and ε (rates in 1/s and bounds in their units do not
depend on Θ), the QBall2's tuned outer-loop pole, the paper's ±20 % box around the preset's own
Θ (``Vehicle.theta_bounds``), and each adaptation rate scaled by (θ_i / θ_i,QBall2)², so that
each estimate moves the same fraction of itself per unit of tracking error
(θ̂̇ = Γ u e with u ≈ a/θ: θ̂̇/θ = Γ a e/θ²; docs/derivation.md §21). Only ARC's; the baselines'
gains on a preset are the user's to tune (``quadarc.tune``).
"""

from __future__ import annotations

import copy
import functools
import hashlib
import json
import math
import os
import warnings
from pathlib import Path
from typing import Any, Mapping

from quadarc._core import Vehicle
from quadarc._files import check_writable, write_text
from quadarc._tuned import tuned_gains
from quadarc.outcome import FlightWarning
from quadarc.parametrisation import PARAMETRISATIONS

__all__ = ["BUILT_IN", "TuningWarning", "check_name", "default_store", "entries", "fingerprint", "load", "save",
           "tuned_params", "tuning_problem", "vehicle_record", "warn_if_untuned"]

#: The name of the built-in result (the QBall2's).
BUILT_IN = "qball2"

#: The store's format tag.
FORMAT = "quadarc tuned gains 1"


class TuningWarning(FlightWarning):
    """A flight's controller gains were tuned for another vehicle than the one it believes, or
    were never tuned for it (quadarc.gains)."""


def vehicle_record(v: Vehicle) -> dict[str, Any]:
    """The vehicle's parameters as plain numbers (what the fingerprint hashes): mass, inertia,
    cT, cQ, arm, g, and its layout when not the plus or its rotors when given one by one. The
    rotors' radii and hub heights are left out: no controller sees them (only the plant's
    ground effect and drag do), so gains tuned for a vehicle hold whatever they are."""
    if not isinstance(v, Vehicle):
        raise TypeError(f"vehicle must be a quadarc.Vehicle, got {type(v).__name__}")
    rec: dict[str, Any] = {"mass": v.mass, "inertia": [[float(x) for x in row] for row in v.inertia], "ct": v.ct,
                           "cq": v.cq, "arm": v.arm, "g": v.g}
    if v.layout is None:
        rec["rotors"] = [{k: r[k] for k in ("x", "y", "ccw", "ct", "cq")} for r in v.rotors]
    elif v.layout != "plus":
        rec["layout"] = v.layout
    return rec


def fingerprint(v: Vehicle) -> str:
    """16 hex digits naming the vehicle's parameters exactly (their float.hex, hashed). A
    plus-layout vehicle's is what it was before layouts existed."""
    rec = vehicle_record(v)
    numbers = [rec["mass"], *[x for row in rec["inertia"] for x in row], rec["ct"], rec["cq"], rec["arm"], rec["g"]]
    text = ",".join(float(x).hex() for x in numbers)
    if "layout" in rec:
        text += ";" + rec["layout"]
    for r in rec.get("rotors", []):
        text += ";" + ",".join(float(r[k]).hex() for k in ("x", "y", "ct", "cq")) + ("ccw" if r["ccw"] else "cw")
    return hashlib.sha256(text.encode()).hexdigest()[:16]


#: The presets whose built-in results come from :func:`transferred`.
PRESETS = ("crazyflie", "hummingbird")


def transferred(vehicle: Vehicle, controller: str = "arc") -> dict[str, float]:
    """ARC's gains for ``vehicle`` by the rule of the module's doc: the QBall2's closed-loop
    bandwidths (its tuned outer pole, Table I's k and ε) with each Γ_i scaled by
    (θ_i/θ_i,QBall2)². The box is the vehicle's own (the controller's default). Only ARC has a
    rule; another ``controller`` is a ValueError."""
    if controller != "arc":
        raise ValueError(f"controller: only 'arc' has a rule for carrying its gains to another vehicle, "
                         f"got {controller!r}; tune the others with quadarc.tune")
    if not isinstance(vehicle, Vehicle):
        raise TypeError(f"vehicle must be a quadarc.Vehicle, got {type(vehicle).__name__}")
    from quadarc import _core
    from quadarc.parametrisation import arc_outer_params

    base = _core.arc_defaults(Vehicle.qball2())
    q, t = Vehicle.qball2().theta, vehicle.theta
    out = {f"gamma{i + 1}": float(base[f"gamma{i + 1}"]) * (t[i] / q[i]) ** 2  # type: ignore[arg-type]
           for i in range(4)}
    out.update(arc_outer_params(tuned_gains()["arc"]["poles"][0], vehicle))
    return out


def _describe(v: Vehicle) -> str:
    return f"m = {v.mass:g} kg, cT = {v.ct:g} N, Ixx = {v.inertia[0][0]:g} kg m² (fingerprint {fingerprint(v)})"


def default_store() -> Path:
    """The default store file (see the module's doc); it need not exist."""
    env = os.environ.get("QUADARC_TUNED_GAINS")
    if env:
        return Path(env)
    base = os.environ.get("XDG_DATA_HOME") or os.path.join(os.path.expanduser("~"), ".local", "share")
    return Path(base) / "quadarc" / "tuned_gains.json"


def _path(path: str | os.PathLike[str] | None) -> Path:
    if path is None:
        return default_store()
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str, a path or None, got {type(path).__name__}")
    return Path(path)


_cache: dict[Path, tuple[tuple[int, int], dict[str, Any]]] = {}


def _read(p: Path) -> dict[str, Any]:
    """The store's entries by fingerprint ({} when the file does not exist); a ValueError naming
    the file when it is not a store."""
    try:
        st = p.stat()
    except FileNotFoundError:
        return {}
    key = (st.st_mtime_ns, st.st_size)
    hit = _cache.get(p)
    if hit is not None and hit[0] == key:
        return hit[1]
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"{p}: not a store of tuned gains ({e})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT or not isinstance(data.get("vehicles"), dict):
        raise ValueError(f"{p}: not a store of tuned gains (expected a JSON object with format {FORMAT!r})")
    _cache[p] = (key, data["vehicles"])
    return data["vehicles"]


def _built_in() -> dict[str, dict[str, Any]]:
    # A deep copy: what load() returns is the caller's to change.
    return copy.deepcopy(_built_in_once())


@functools.lru_cache(maxsize=1)
def _built_in_once() -> dict[str, dict[str, Any]]:
    q = Vehicle.qball2()
    out = {fingerprint(q): {"name": BUILT_IN, "vehicle": vehicle_record(q), "result": tuned_gains()}}
    for name in PRESETS:
        v = Vehicle.preset(name)
        result = {"procedure": "transferred from the QBall2 by quadarc.gains.transferred (not tuned)",
                  "arc": {"params": transferred(v)}}
        out[fingerprint(v)] = {"name": name, "vehicle": vehicle_record(v), "result": result}
    return out


def entries(path: str | os.PathLike[str] | None = None) -> dict[str, dict[str, Any]]:
    """Every known result by fingerprint: the built-in QBall2's, then the store's (``path``, or
    the default store), each ``{"name", "vehicle", "result"}``."""
    out = _built_in()
    out.update(_read(_path(path)))
    return out


def check_name(name: str, fp: str, path: str | os.PathLike[str] | None = None) -> Path:
    """That ``name`` may name the vehicle of fingerprint ``fp`` in the store ``path`` (default:
    the default store), and that the store can be written: a ValueError otherwise. Returns the
    store's path."""
    if not isinstance(name, str) or not name.strip():
        raise ValueError(f"name must be a non-empty str, got {name!r}")
    if name == BUILT_IN or name in PRESETS:
        raise ValueError(f"name {name!r} is a built-in result's (the {name}'s); choose another")
    p = _path(path)
    if p.is_dir():
        raise ValueError(f"path must name a file, got the folder {str(p)!r}")
    check_writable(p.parent)
    for other, e in _read(p).items():
        if e.get("name") == name and other != fp:
            raise ValueError(f"name {name!r} already names another vehicle in {p} (fingerprint {other}); "
                             "choose another name")
    return p


def save(result: Mapping[str, Any], name: str, path: str | os.PathLike[str] | None = None) -> Path:
    """Add ``result`` (what ``quadarc.tune`` returns) to the store ``path`` (default: the default
    store) under its vehicle's fingerprint and ``name``, replacing that vehicle's earlier result;
    written atomically. A name already given to another vehicle is a ValueError. Returns the
    store's path."""
    if not isinstance(result, Mapping) or not isinstance(result.get("vehicle"), Mapping):
        raise ValueError("result must be what quadarc.tune returns (with its 'vehicle')")
    fp = result["vehicle"]["fingerprint"]
    p = check_name(name, fp, path)
    vehicles = dict(_read(p))
    vehicles[fp] = {"name": name, "vehicle": dict(result["vehicle"]["parameters"]), "result": dict(result)}
    text = json.dumps({"format": FORMAT, "vehicles": vehicles}, indent=2, sort_keys=True) + "\n"
    return write_text(p, text)


def load(key: str | Vehicle, path: str | os.PathLike[str] | None = None) -> dict[str, Any]:
    """The result for ``key``: a Vehicle (by its fingerprint), a name, or a fingerprint; looked
    up in the built-in result and the store ``path`` (default: the default store). A ValueError
    listing the known names when there is none."""
    known = entries(path)
    if isinstance(key, Vehicle):
        fp = fingerprint(key)
        if fp in known:
            return known[fp]["result"]
        what = f"vehicle {_describe(key)}"
    elif isinstance(key, str):
        for fp, e in known.items():
            if key in (e["name"], fp):
                return e["result"]
        what = f"name {key!r}"
    else:
        raise TypeError(f"key must be a quadarc.Vehicle or a name, got {type(key).__name__}")
    names = ", ".join(sorted(e["name"] for e in known.values()))
    raise ValueError(f"no tuned gains for {what} in {_path(path)} or built in; known: {names}")


def tuned_params(key: str | Vehicle, controller: str, path: str | os.PathLike[str] | None = None) -> dict[str, float]:
    """The tuned gains of ``controller`` for ``key`` (see :func:`load`), to pass as
    ``controller_params`` (``Scenario.with_params(**...)``)."""
    result = load(key, path)
    if controller not in result:
        have = ", ".join(k for k in result if isinstance(result[k], Mapping) and "params" in result[k])
        raise ValueError(f"the tuning for {key!r} has no controller {controller!r}; it has: {have}")
    return dict(result[controller]["params"])


def _same(a: Any, b: Any) -> bool:
    try:
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=0.0)
    except (TypeError, ValueError):
        return False


def tuning_problem(scenario: Any) -> str | None:
    """What the warning says about ``scenario``'s gains (see the module's doc), or None."""
    p = PARAMETRISATIONS.get(scenario.controller)
    if p is None:
        return None
    believed = scenario.believed
    fp = fingerprint(believed)
    names = p.names(believed)
    params = scenario.controller_params
    flown = {k: params[k] for k in names if k in params}
    c = scenario.controller
    if not flown:
        if fp == fingerprint(Vehicle.qball2()):
            return None
        return (f"controller {c!r} flies its default gains, designed for the QBall2, on a vehicle it believes to be "
                f"{_describe(believed)}; tune them for it (quadarc.tune, quadarc tune --scenario)")
    try:
        known = entries()
    except (ValueError, OSError):
        known = _built_in()  # a broken default store does not stop a flight; load() says why
    other = None
    for efp, e in known.items():
        res = e["result"].get(c)
        tuned = res.get("params") if isinstance(res, Mapping) else None
        if not tuned:
            continue
        # Every gain the result holds must be flown: a preset's result holds its Γ besides the
        # tuned names (which the presets share), and flying the outer loop without them is the
        # QBall2's result, not the preset's.
        if set(names) <= set(tuned) and all(_same(params.get(k), v) for k, v in tuned.items()):
            if efp == fp:
                return None
            other = other or (efp, e)
    if other is not None:
        efp, e = other
        return (f"controller {c!r} flies the gains tuned for {e['name']!r} (fingerprint {efp}) on a vehicle it "
                f"believes to be {_describe(believed)}; tune them for it (quadarc.tune, quadarc tune --scenario)")
    return None


def warn_if_untuned(scenario: Any, stacklevel: int = 2) -> None:
    """Issue a TuningWarning when :func:`tuning_problem` finds one."""
    problem = tuning_problem(scenario)
    if problem:
        warnings.warn(TuningWarning(f"flight {scenario.name!r}: {problem}"), stacklevel=stacklevel + 1)

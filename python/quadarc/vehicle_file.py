"""A vehicle as a TOML file: ``Vehicle.from_file`` and ``Vehicle.to_file``.

The keys are ``quadarc.Vehicle``'s arguments, at the top level or in a ``[vehicle]`` table (so a
scenario file's ``[vehicle]`` table is a vehicle file too): ``mass``, ``inertia`` (its diagonal
or 3×3), ``g`` and either ``ct``, ``cq``, ``arm`` with ``layout`` ("plus" or "x") and optionally
``rotor_radius`` and ``rotor_height``, or ``rotors`` (four tables ``x``, ``y``, ``ccw``, ``ct``,
``cq`` and optionally ``z`` and ``radius``). docs/vehicles.md has an example. What
``to_file`` writes loads back as the same vehicle, bit for bit (floats are written as Python's
``repr``, which round-trips).
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from ._core import Vehicle
from .scenario_file import VEHICLE_KEYS, ScenarioFileError, _toml_key, _toml_value, _vehicle_dict

__all__ = ["load", "save", "VehicleFileError"]


class VehicleFileError(ScenarioFileError):
    """A vehicle file that cannot be read as a vehicle (a ValueError naming the key)."""


def load(path: str | Path) -> Vehicle:
    """The vehicle in the TOML file at ``path``."""
    p = Path(path)
    try:
        d: Any = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as e:
        raise VehicleFileError(f"{p}: not TOML: {e}") from None
    where = "vehicle" if "vehicle" in d else ""
    if where:
        if set(d) != {"vehicle"}:
            raise VehicleFileError(f"{p}: a vehicle file with a [vehicle] table holds nothing else, "
                                   f"got {sorted(set(d) - {'vehicle'})}")
        d = d["vehicle"]
    if not isinstance(d, dict):
        raise VehicleFileError(f"{p}: [vehicle] must be a table")
    known = {k.name for k in VEHICLE_KEYS}
    unknown = sorted(set(d) - known)
    if unknown:
        raise VehicleFileError(f"{p}: unknown key {unknown[0]!r}; the keys are {', '.join(sorted(known))}")
    for k in ("mass", "inertia"):
        if k not in d:
            raise VehicleFileError(f"{p}: {where + '.' if where else ''}{k} is missing")
    try:
        return Vehicle(**d)
    except (TypeError, ValueError) as e:
        prefix = f"{where}." if where else ""
        raise VehicleFileError(f"{p}: {prefix}{e}") from None


def save(vehicle: Vehicle, path: str | Path) -> None:
    """Write ``vehicle`` to ``path`` as TOML (top-level keys)."""
    if not isinstance(vehicle, Vehicle):
        raise TypeError(f"vehicle must be a quadarc.Vehicle, got {type(vehicle).__name__}")
    d = _vehicle_dict(vehicle)
    lines = ["# A quadarc vehicle (quadarc.Vehicle.from_file reads it; docs/vehicles.md)."]
    rotors = d.pop("rotors", None)
    lines += [f"{_toml_key(k)} = {_toml_value(v, k)}" for k, v in d.items()]
    for i, r in enumerate(rotors or []):
        lines += ["", "[[rotors]]"]
        lines += [f"{_toml_key(k)} = {_toml_value(v, f'rotors[{i}].{k}')}" for k, v in r.items()]
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")

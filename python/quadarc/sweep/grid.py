"""Grid keys: a sweep's grid point into a Scenario, and the swept values into parameter columns."""

from __future__ import annotations

import dataclasses
import inspect
from typing import Any, Iterable, Mapping, Sequence, Union

import numpy as np

from quadarc import _core, catalog
from quadarc.scenario import Scenario

__all__ = ["Grid", "key_values", "param_column"]


def _scenario_fields() -> set[str]:
    return {f.name for f in dataclasses.fields(Scenario)}


def _builder_params(name: str) -> tuple[set[str], bool]:
    """Named keyword arguments of a built-in scenario's builder, and whether it takes **kwargs."""
    fn = catalog.builder(name)
    named: set[str] = set()
    var_kw = False
    for p in inspect.signature(fn).parameters.values():
        if p.kind is inspect.Parameter.VAR_KEYWORD:
            var_kw = True
        elif p.kind in (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD):
            named.add(p.name)
    return named, var_kw


class Grid:
    """Turns a grid point {key: value} into a Scenario: builder kwargs of a named scenario,
    controller parameters, or Scenario fields, in that order of precedence."""

    def __init__(self, base: Union[str, Scenario], keys: Sequence[str]):
        self.base = base
        self.builder_keys: list[str] = []
        self.param_keys: list[str] = []
        self.field_keys: list[str] = []
        self.passthrough: list[str] = []  # to an opaque builder's **kwargs, checked when built
        self.known = {"arc": set(_core.arc_defaults()), "pid": set(_core.pid_defaults()),
                      "px4": set(_core.px4_defaults())}
        all_params = set().union(*self.known.values())
        fields = _scenario_fields() - {"controller_params"}
        named, var_kw = _builder_params(base) if isinstance(base, str) else (set(), False)
        for k in keys:
            if not isinstance(k, str):
                raise ValueError(f"grid keys must be strings, got {k!r}")
            if k in named:
                self.builder_keys.append(k)
            elif k in all_params:
                self.param_keys.append(k)
            elif k in fields:
                self.field_keys.append(k)
            elif var_kw and not named:
                self.passthrough.append(k)
            else:
                accepted = sorted(named) + sorted(all_params) + sorted(fields - named)
                raise ValueError(
                    f"unknown grid key {k!r}: not a builder argument of the base scenario, a controller "
                    f"parameter or a Scenario field; accepted: {', '.join(accepted)}"
                )
        self._build = catalog.builder(base) if isinstance(base, str) else None

    def scenario(self, point: Mapping[str, Any]) -> Scenario:
        if self._build is not None:
            kw = {k: point[k] for k in self.builder_keys + self.passthrough}
            try:
                sc = self._build(**kw)
            except TypeError as e:
                raise ValueError(f"grid keys {sorted(kw)} do not fit the scenario {self.base!r}: {e}") from None
        else:
            assert isinstance(self.base, Scenario)
            sc = self.base
        if self.field_keys:
            sc = sc.replace(**{k: point[k] for k in self.field_keys})
        if self.param_keys:
            sc = sc.with_params(**{k: point[k] for k in self.param_keys})
        known = self.known.get(sc.controller, set())
        for k in self.param_keys + self.passthrough:
            if k in sc.controller_params and k not in known:
                raise ValueError(f"grid key {k!r} is not a parameter of the {sc.controller!r} controller")
        return sc


def key_values(key: str, v: Any) -> list[Any]:
    if isinstance(v, (str, bytes)) or not isinstance(v, Iterable):
        return [v]
    # numpy scalars become Python numbers (a seed must be an int, not an np.int64).
    out = [x.item() if isinstance(x, np.generic) else x for x in v]
    if not out:
        raise ValueError(f"grid key {key!r} has no values")
    return out


def param_column(vals: list[Any]) -> np.ndarray:
    """A parameter column: numbers and strings as such, anything else (dicts, vectors) as objects."""
    if all(isinstance(v, (bool, int, float, str)) for v in vals):
        return np.array(vals)
    out = np.empty(len(vals), dtype=object)
    out[:] = vals
    return out

"""Checks of argument values, each raising an error that names the argument: a TypeError for a
wrong type, quadarc.ParameterError for a number out of range, quadarc.ShapeError for a sequence
of the wrong length (both ValueErrors). A leaf: every module of the package may import it, it
imports nothing of the package but the extension's error types."""

from __future__ import annotations

import math
import numbers
import operator
from typing import Any, Mapping, Sequence

import numpy as np

from quadarc._core import ParameterError, ShapeError

__all__ = ["flag", "integer", "is_bool", "items", "noise_seed", "positive", "real", "table", "vector"]


def is_bool(v: Any) -> bool:
    """Python's bool or numpy's bool_ (which is not a subclass of bool)."""
    return isinstance(v, (bool, np.bool_))


def real(v: Any, name: str) -> float:
    """A real number as a float, by the core's rule (quadarc._core's converters): an int or a
    float, numpy's scalars and 0-d arrays of real dtype included, or any other object with
    ``__float__`` (Fraction, Decimal); not a bool, a str, bytes, a complex or an array of one or
    more dimensions (a TypeError). A value too large for a float is a ParameterError. An
    exception that the object's ``__float__`` raises other than a TypeError, ValueError or
    ArithmeticError (KeyboardInterrupt above all) propagates unchanged."""
    if (is_bool(v) or isinstance(v, (str, bytes, complex, np.complexfloating))
            or (isinstance(v, np.ndarray) and (v.ndim != 0 or v.dtype.kind not in "fiu"))
            or not hasattr(type(v), "__float__")):
        raise TypeError(f"{name} must be a number, got {type(v).__name__}")
    try:
        return float(v)
    except OverflowError:
        raise ParameterError(f"{name} must be a finite number, got a number too large for a float") from None
    except (TypeError, ValueError, ArithmeticError) as e:
        raise TypeError(f"{name} must be a number, got {type(v).__name__} ({type(e).__name__}: {e})") from None


def positive(v: Any, name: str) -> float:
    """A finite real number > 0, as a float."""
    x = real(v, name)
    if not (math.isfinite(x) and x > 0):
        raise ParameterError(f"{name} must be finite and > 0, got {x}")
    return x


def integer(v: Any, name: str, lo: int, hi: int) -> int:
    """An integer in [lo, hi], by the core's rule: anything with ``__index__`` (int, numpy's
    integers; not bool, not float, not an array of one or more dimensions). An exception that
    the object's ``__index__`` raises other than a TypeError (KeyboardInterrupt above all)
    propagates unchanged."""
    if is_bool(v) or (isinstance(v, np.ndarray) and v.ndim != 0):
        raise TypeError(f"{name} must be an integer, got {type(v).__name__}")
    try:
        n = operator.index(v)
    except TypeError:
        raise TypeError(f"{name} must be an integer, got {type(v).__name__}") from None
    if not lo <= n <= hi:
        raise ParameterError(f"{name} must be an integer in [{lo}, {hi}], got {v!r}")
    return n


def flag(v: Any, name: str) -> bool:
    """A bool (numpy's included)."""
    if not is_bool(v):
        raise TypeError(f"{name} must be a bool, got {type(v).__name__}")
    return bool(v)


def items(v: Any, name: str) -> Sequence[Any]:
    """A tuple or list (not a str, a dict or a lone object)."""
    if not isinstance(v, (tuple, list)):
        raise TypeError(f"{name} must be a tuple or a list, got {type(v).__name__}")
    return v


def vector(v: Any, n: int, name: str) -> list[float]:
    """n real numbers from a sequence or a 1-d array."""
    if isinstance(v, np.ndarray):
        if v.ndim != 1:
            raise ShapeError(f"{name} must have {n} elements, got an array of shape {v.shape}")
        v = list(v)
    if isinstance(v, (str, bytes, Mapping)) or not isinstance(v, Sequence):
        raise TypeError(f"{name} must be a sequence of {n} numbers, got {type(v).__name__}")
    if len(v) != n:
        raise ShapeError(f"{name} must have {n} elements, got {len(v)}")
    return [real(x, f"{name}[{i}]") for i, x in enumerate(v)]


def table(v: Any, name: str) -> dict[str, Any]:
    """A mapping with str keys, as a dict (its values are checked by the core, by name)."""
    if not isinstance(v, Mapping):
        raise TypeError(f"{name} must be a dict, got {type(v).__name__}")
    for k in v:
        if not isinstance(k, str):
            raise TypeError(f"{name} keys must be strings, got {k!r}")
    return dict(v)


def noise_seed(v: Any, name: str = "seed") -> int:
    """A noise seed: an integer in [0, 2**64) (a ValueError otherwise, whatever the type)."""
    if is_bool(v) or not isinstance(v, numbers.Integral) or not (0 <= int(v) < 2**64):
        raise ValueError(f"{name} must be an integer in [0, 2**64), got {v!r}")
    return int(v)

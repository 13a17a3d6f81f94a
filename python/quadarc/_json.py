"""Metrics as JSON and back: JSON has no inf or NaN, so non-finite floats travel as the strings
"inf", "-inf" and "nan". A leaf: quadarc.result (save/load) and quadarc.report (the .json
tables) both write this form."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["from_json", "to_json"]


def to_json(v: Any) -> Any:
    """``v`` (numbers, strings, lists and dicts) with non-finite floats as strings."""
    if isinstance(v, float) and not math.isfinite(v):
        return "inf" if v > 0 else ("-inf" if v < 0 else "nan")
    if isinstance(v, dict):
        return {k: to_json(x) for k, x in v.items()}
    if isinstance(v, list):
        return [to_json(x) for x in v]
    return v


def from_json(v: Any) -> Any:
    """The inverse of ``to_json``."""
    if v in ("inf", "-inf", "nan"):
        return float(v)
    if isinstance(v, dict):
        return {k: from_json(x) for k, x in v.items()}
    if isinstance(v, list):
        return [from_json(x) for x in v]
    return v

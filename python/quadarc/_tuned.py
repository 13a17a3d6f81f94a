"""The committed result of the fair tuning (data/tuned_gains.json), as data: a leaf that the
built-in scenarios and the fault flights read without importing the tuning procedure
(quadarc.tuning, which flies those scenarios)."""

from __future__ import annotations

import json
import math
from importlib import resources
from typing import Any

__all__ = ["tuned_gains"]


def tuned_gains() -> dict[str, Any]:
    """The committed tuning result (python/quadarc/data/tuned_gains.json)."""
    text = resources.files("quadarc").joinpath("data/tuned_gains.json").read_text()
    data = json.loads(text)
    for k in ("arc", "pid", "px4"):
        if not all(math.isfinite(v) for v in data[k]["params"].values()):
            raise ValueError(f"tuned_gains.json: non-finite {k} gains")
    return data

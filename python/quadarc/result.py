"""The result of one flight: logs as numpy arrays (time along the first axis) and the metrics
the Rust core computed during the flight. ``to_pandas()``, ``plot()``, ``save()``/``load()``."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from quadarc import STATE_NAMES

__all__ = ["FlightResult"]

#: Log arrays and what they hold (shape after the time axis).
LOG_FIELDS = {
    "t": "time (s)",
    "state": "plant state (12,) [x, y, z, vx, vy, vz, phi, theta, psi, p, q, r]",
    "reference": "filtered reference (4, 4): rows x, y, z, psi; columns value, 1st, 2nd, 3rd derivative",
    "setpoint": "unfiltered setpoints (4,) [x, y, z, psi]",
    "w": "rotor commands (4,) held over [t, t + dt)",
    "theta_hat": "parameter estimates (4,) after the period's update",
    "theta_true": "the plant's true Θ (4,)",
    "errors": "error variables (8,) [e1, e2, e5, e6, e9, e10, e11, e12]",
    "desired_tilt": "desired roll and pitch (2,) from the outer loop (rad)",
    "u": "virtual inputs asked for (4,), w² units",
    "flags": "status flag bits",
    "payload_mass": "payload carried (kg)",
    "measurement": "what the controller saw (12,), plant layout (the state itself with ideal sensing)",
    "w_applied": "mean rotor speeds the plant received (4,) (= w without rotor lag)",
}


def _to_json(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return "inf" if v > 0 else ("-inf" if v < 0 else "nan")
    if isinstance(v, dict):
        return {k: _to_json(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_to_json(x) for x in v]
    return v


def _from_json(v: Any) -> Any:
    if v in ("inf", "-inf", "nan"):
        return float(v)
    if isinstance(v, dict):
        return {k: _from_json(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_from_json(x) for x in v]
    return v


class FlightResult:
    """Logs and metrics of one flight.

    Attributes: ``name`` (scenario name), ``metrics`` (dict), ``log`` (dict of arrays or None
    when the flight ran without logs), ``info`` (scenario facts such as the controller).
    """

    def __init__(self, name: str, metrics: Mapping[str, Any], log: Mapping[str, np.ndarray] | None, info: Mapping[str, Any] | None = None):
        self.name = name
        self.metrics = dict(metrics)
        self.log = dict(log) if log is not None else None
        self.info = dict(info or {})

    def _need_log(self) -> Mapping[str, np.ndarray]:
        if self.log is None:
            raise ValueError("this flight ran without logs (log=False); fly it again with log=True")
        return self.log

    def __getattr__(self, name: str) -> np.ndarray:
        # Log arrays as attributes: result.t, result.state, ...
        if name in LOG_FIELDS and self.__dict__.get("log") is not None:
            return self.__dict__["log"][name]
        raise AttributeError(name)

    def series(self, name: str) -> np.ndarray:
        """One state component by name (e.g. ``"z"``), or ``"z_ref"``, ``"x_ref"``, ..."""
        log = self._need_log()
        if name in STATE_NAMES:
            return log["state"][:, STATE_NAMES.index(name)]
        refs = {"x_ref": 0, "y_ref": 1, "z_ref": 2, "psi_ref": 3}
        if name in refs:
            return log["reference"][:, refs[name], 0]
        raise ValueError(f"unknown series {name!r}; expected a state name {STATE_NAMES} or x_ref, y_ref, z_ref, psi_ref")

    def to_pandas(self) -> Any:
        """The logs as a pandas DataFrame indexed by time (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install pandas") from e
        log = self._need_log()
        cols: dict[str, np.ndarray] = {}
        for i, n in enumerate(STATE_NAMES):
            cols[n] = log["state"][:, i]
        for i, ch in enumerate(("x", "y", "z", "psi")):
            for k, suffix in enumerate(("ref", "ref_d1", "ref_d2", "ref_d3")):
                cols[f"{ch}_{suffix}"] = log["reference"][:, i, k]
            cols[f"{ch}_setpoint"] = log["setpoint"][:, i]
        for i in range(4):
            cols[f"w{i + 1}"] = log["w"][:, i]
            cols[f"theta_hat{i + 1}"] = log["theta_hat"][:, i]
            cols[f"theta_true{i + 1}"] = log["theta_true"][:, i]
            cols[f"u{i + 1}"] = log["u"][:, i]
        for i, n in enumerate(("e1", "e2", "e5", "e6", "e9", "e10", "e11", "e12")):
            cols[n] = log["errors"][:, i]
        cols["phi_d"] = log["desired_tilt"][:, 0]
        cols["theta_d"] = log["desired_tilt"][:, 1]
        cols["flags"] = log["flags"]
        cols["payload_mass"] = log["payload_mass"]
        return pd.DataFrame(cols, index=pd.Index(log["t"], name="t"))

    def plot(self, kind: str = "altitude", ax: Any = None) -> Any:
        """Plot with matplotlib (imported only now): ``kind`` is "altitude", "theta", "x" or
        "overview". Returns the figure."""
        from quadarc import plotting

        return plotting.plot_result(self, kind=kind, ax=ax)

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (.npz with the logs) and ``path`` with .json (metrics and info)."""
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        meta = {"name": self.name, "metrics": _to_json(self.metrics), "info": _to_json(self.info)}
        p.with_suffix(".json").write_text(json.dumps(meta, indent=2, sort_keys=True))
        if self.log is not None:
            np.savez_compressed(p.with_suffix(".npz"), **self.log)
        return p.with_suffix(".json")

    @classmethod
    def load(cls, path: str | Path) -> "FlightResult":
        """Read what ``save`` wrote."""
        p = Path(path)
        meta = json.loads(p.with_suffix(".json").read_text())
        npz = p.with_suffix(".npz")
        log = None
        if npz.exists():
            with np.load(npz) as f:
                log = {k: f[k] for k in f.files}
        return cls(meta["name"], _from_json(meta["metrics"]), log, _from_json(meta.get("info", {})))

    def __repr__(self) -> str:
        n = 0 if self.log is None else len(self.log["t"])
        return f"FlightResult(name={self.name!r}, samples={n}, duration={self.metrics.get('duration')})"

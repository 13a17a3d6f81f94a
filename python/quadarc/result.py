"""The result of one flight: logs as numpy arrays (time along the first axis) and the metrics
the Rust core computed during the flight. ``to_pandas()``, ``plot()``, ``save()``/``load()``."""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from quadarc import plotting
from quadarc._json import from_json, to_json

__all__ = ["STATE_NAMES", "FlightResult"]

#: Names of the plant state components, in order.
STATE_NAMES = ("x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r")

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


class FlightResult:
    """Logs and metrics of one flight.

    Attributes: ``name`` (scenario name), ``metrics`` (dict), ``log`` (dict of arrays or None
    when the flight ran without logs), ``info`` (scenario facts such as the controller).
    """

    def __init__(self, name: str, metrics: Mapping[str, Any], log: Mapping[str, np.ndarray] | None, info: Mapping[str, Any] | None = None):
        if not isinstance(name, str):
            raise TypeError(f"name must be a str, got {type(name).__name__}")
        if not isinstance(metrics, Mapping):
            raise TypeError(f"metrics must be a dict, got {type(metrics).__name__}")
        if log is not None:
            if not isinstance(log, Mapping):
                raise TypeError(f"log must be a dict of arrays or None, got {type(log).__name__}")
            for k, v in log.items():
                if not isinstance(k, str) or not isinstance(v, np.ndarray):
                    raise TypeError(f"log must map names to numpy arrays, got {k!r}: {type(v).__name__}")
        if info is not None and not isinstance(info, Mapping):
            raise TypeError(f"info must be a dict or None, got {type(info).__name__}")
        self.name = name
        self.metrics = dict(metrics)
        self.log = dict(log) if log is not None else None
        self.info = dict(info or {})

    def _need_log(self) -> Mapping[str, np.ndarray]:
        if self.log is None:
            raise ValueError("this flight ran without logs (log=False); fly it again with log=True")
        return self.log

    def _field(self, name: str) -> np.ndarray:
        log = self._need_log()
        if name not in log:
            raise ValueError(f"this result's log has no {name!r} array (it holds {', '.join(log) or 'nothing'})")
        return log[name]

    def __getattr__(self, name: str) -> np.ndarray:
        # Log arrays as attributes: result.t, result.state, ...
        log = self.__dict__.get("log")
        if name in LOG_FIELDS and log is not None and name in log:
            return log[name]
        raise AttributeError(name)

    def series(self, name: str) -> np.ndarray:
        """One state component by name (e.g. ``"z"``), or ``"z_ref"``, ``"x_ref"``, ..."""
        if not isinstance(name, str):
            raise TypeError(f"name must be a str, got {type(name).__name__}")
        self._need_log()
        if name in STATE_NAMES:
            return self._field("state")[:, STATE_NAMES.index(name)]
        refs = {"x_ref": 0, "y_ref": 1, "z_ref": 2, "psi_ref": 3}
        if name in refs:
            return self._field("reference")[:, refs[name], 0]
        raise ValueError(f"unknown series {name!r}; expected a state name {STATE_NAMES} or x_ref, y_ref, z_ref, psi_ref")

    def to_pandas(self) -> Any:
        """The logs as a pandas DataFrame indexed by time (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install pandas") from e
        log = self._need_log()
        for k in ("t", "state", "reference", "setpoint", "w", "theta_hat", "theta_true", "u", "errors",
                  "desired_tilt", "flags", "payload_mass"):
            self._field(k)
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
        if not isinstance(kind, str):
            raise TypeError(f"kind must be a str, got {type(kind).__name__}")
        if ax is not None and not (hasattr(ax, "plot") and hasattr(ax, "figure")):
            raise TypeError(f"ax must be a matplotlib Axes or None, got {type(ax).__name__}")
        for k in ("t", "state", "reference", "w", "theta_hat", "theta_true"):
            self._field(k)
        return plotting.plot_result(self, kind=kind, ax=ax)

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (.npz with the logs) and ``path`` with .json (metrics and info)."""
        p = _path(path)
        meta = {"name": self.name, "metrics": to_json(self.metrics), "info": to_json(self.info)}
        try:
            text = json.dumps(meta, indent=2, sort_keys=True)
        except (TypeError, ValueError) as e:
            raise TypeError(f"metrics and info must hold numbers, strings, lists and dicts only: {e}") from None
        p.parent.mkdir(parents=True, exist_ok=True)
        p.with_suffix(".json").write_text(text)
        if self.log is not None:
            np.savez_compressed(p.with_suffix(".npz"), **self.log)
        return p.with_suffix(".json")

    @classmethod
    def load(cls, path: str | Path) -> "FlightResult":
        """Read what ``save`` wrote."""
        p = _path(path)
        js = p.with_suffix(".json")
        try:
            meta = json.loads(js.read_text(encoding="utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as e:
            raise ValueError(f"{js}: not a saved FlightResult (not JSON: {e})") from None
        if not (isinstance(meta, dict) and isinstance(meta.get("name"), str) and isinstance(meta.get("metrics"), dict)
                and isinstance(meta.get("info", {}), dict)):
            raise ValueError(f"{js}: not a saved FlightResult (needs 'name', 'metrics' and 'info')")
        npz = p.with_suffix(".npz")
        log = None
        if npz.exists():
            try:
                # Opened here so that it is closed even when numpy fails to read it.
                with open(npz, "rb") as fh, np.load(fh) as f:
                    log = {k: f[k] for k in f.files}
            except (ValueError, OSError, zipfile.BadZipFile, EOFError) as e:
                raise ValueError(f"{npz}: not a saved FlightResult log: {e}") from None
        return cls(meta["name"], from_json(meta["metrics"]), log, from_json(meta.get("info", {})))

    def __repr__(self) -> str:
        n = 0 if self.log is None else len(self.log.get("t", ()))
        return f"FlightResult(name={self.name!r}, samples={n}, duration={self.metrics.get('duration')})"


def _path(path: Any) -> Path:
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or a path, got {type(path).__name__}")
    p = Path(path)
    if p.name in ("", ".", ".."):
        raise ValueError(f"path must name a file, got {str(path)!r}")
    return p

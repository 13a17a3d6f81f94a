"""Fair tuning of the free gains of both controllers, by one documented procedure.

The free gains are the PID baseline's (altitude, attitude and the outer position loop) and the
outer position PID that ARC shares (ARC's inner gains are the paper's Table I). Both are tuned
by the same procedure on the nominal vehicle without payload:

- flight: the paper's experiment (``scenarios.paper_experiment``) with ``payload=0``,
  QBall2-like sensing, noise seed 0;
- cost: RMS(x − x_d) + RMS(y − y_d) + RMS(z − z_d) over the flight (m), against the filtered
  reference;
- effort bound: the RMS command rate (metric ``command_rate_rms``, 1/s) may not exceed 1.2 times
  what ARC with its Table I gains and the default outer loop uses on the same flight, the same
  bound for both, so neither buys tracking with more actuator activity than the other allows;
  rotor saturation for at most 50 ms in all (a single control period at 0 during the landing
  must not make the cost jump); the bounds enter as the penalty 10·max(0, rate/bound − 1) +
  10·max(0, saturation_time − 0.05 s); a diverged flight costs 1000;
- parametrisation by pole locations, in log space: the outer loop by its triple pole λ_xy
  (kp = 3λ²/g, ki = λ³/g, kd = 3λ/g, the core's rule for its defaults, from
  ``quadarc._core.outer_triple_pole``); the PID's altitude loop by its triple pole λ_z
  (kpz = 3λ², kiz = λ³, kdz = 3λ) and its attitude loop by ω_a (kpa = ω², kda = 2ω, kia = 0.2ω²);
- optimiser: Nelder–Mead (scipy) from the defaults, at most 40 flights per free parameter.

``quadarc tune`` runs it and writes the result; the committed result is
python/quadarc/data/tuned_gains.json, which ``paper_experiment`` uses.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from quadarc import _core
from quadarc._tuned import tuned_gains
from quadarc.catalog import paper_experiment
from quadarc.simulate import simulate

__all__ = ["arc_outer_params", "pid_params", "tune", "tuned_gains"]


def arc_outer_params(lam_xy: float) -> dict[str, float]:
    """ARC's outer loop from its triple pole, on the nominal vehicle (the core's formula)."""
    return _core.outer_triple_pole(lam_xy)


def pid_params(lam_z: float, omega_a: float, lam_xy: float) -> dict[str, float]:
    """The PID baseline's gains from its pole locations."""
    return {
        "kpz": 3 * lam_z**2,
        "kiz": lam_z**3,
        "kdz": 3 * lam_z,
        "kpa": omega_a**2,
        "kda": 2 * omega_a,
        "kia": 0.2 * omega_a**2,
        **arc_outer_params(lam_xy),
    }


def _defaults() -> dict[str, list[float]]:
    # The defaults in pole form: λ_xy from the outer loop's kd = 3λ/g, λ_z from kdz, ω_a from kda.
    arc, pid = _core.arc_defaults(), _core.pid_defaults()
    lam_xy = float(arc["kd"]) * _core.Vehicle.qball2().g / 3
    return {"arc": [lam_xy], "pid": [float(pid["kdz"]) / 3, float(pid["kda"]) / 2, lam_xy]}


def _flight_metrics(controller: str, params: Mapping[str, float]) -> dict[str, Any]:
    sc = paper_experiment(controller=controller, payload=0.0, seed=0, tuned=False, **params)
    return simulate(sc, log=False, warn=False).metrics


#: Rotor saturation (s) the tuning flight may show without penalty.
SATURATION_ALLOWANCE = 0.05

#: The effort bound as a multiple of ARC's command rate with its default gains.
EFFORT_MARGIN = 1.2


def effort_bound() -> float:
    """1.2 × the RMS command rate of ARC (Table I, default outer loop) on the tuning flight."""
    return EFFORT_MARGIN * float(_flight_metrics("arc", {})["command_rate_rms"])


def cost(metrics: Mapping[str, Any], bound: float) -> float:
    """The tuning cost of one flight (see the module docstring)."""
    if metrics["diverged"]:
        return 1000.0
    rms = metrics["rms_error"]
    j = rms["x"] + rms["y"] + rms["z"]
    j += 10.0 * max(0.0, metrics["command_rate_rms"] / bound - 1.0)
    j += 10.0 * max(0.0, metrics["saturation_time"] - SATURATION_ALLOWANCE)
    return float(j)


def _optimise(controller: str, to_params: Callable[..., dict[str, float]], x0: list[float], bound: float) -> dict[str, Any]:
    from scipy.optimize import minimize

    def f(logx: np.ndarray) -> float:
        return cost(_flight_metrics(controller, to_params(*np.exp(logx))), bound)

    res = minimize(f, np.log(x0), method="Nelder-Mead",
                   options={"maxfev": 40 * len(x0), "xatol": 1e-3, "fatol": 1e-6})
    poles = [float(v) for v in np.exp(res.x)]
    params = to_params(*poles)
    m = _flight_metrics(controller, params)
    return {
        "poles": poles,
        "params": params,
        "cost": cost(m, bound),
        "cost_at_defaults": float(f(np.log(x0))),
        "rms_error": m["rms_error"],
        "command_rate_rms": m["command_rate_rms"],
        "flights": int(res.nfev),
    }


def tune() -> dict[str, Any]:
    """Run the procedure for both controllers; returns what ``tuned_gains()`` reads."""
    bound = effort_bound()
    x0 = _defaults()
    return {
        "procedure": __doc__.strip().splitlines()[0],
        "command": "quadarc tune --out python/quadarc/data/tuned_gains.json",
        "effort_bound_command_rate_rms": bound,
        "arc": _optimise("arc", arc_outer_params, x0["arc"], bound),
        "pid": _optimise("pid", pid_params, x0["pid"], bound),
    }


def write(result: Mapping[str, Any], path: str | Path) -> Path:
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(json.dumps(result, indent=2, sort_keys=True) + "\n")
    return p

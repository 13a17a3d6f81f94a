"""Fair tuning of the free gains of both controllers, by one documented procedure.

The free gains are the PID baseline's (altitude, attitude and the outer position loop) and the
outer position PID that ARC shares (ARC's inner gains are the paper's Table I). Both are tuned
by the same procedure on the nominal vehicle without payload:

- flights: the paper's experiment (``scenarios.paper_experiment``) with ``payload=0`` and its
  QBall2-like sensing with the translational estimator on (``TUNING_SENSING``), once per noise
  seed of ``SEEDS``;
- cost of such a flight: RMS(x − x_d) + RMS(y − y_d) + RMS(z − z_d) over the flight (m), against
  the filtered reference, plus the penalties below;
- effort bound: the RMS command rate (metric ``command_rate_rms``, 1/s) may not exceed 1.2 times
  what ARC with its Table I gains and the default outer loop uses on the same flights, the same
  bound for both, so neither buys tracking with more actuator activity than the other allows;
  rotor saturation for at most 50 ms in all (a single control period at 0 during the landing
  must not make the cost jump); the bounds enter as the penalty 10·max(0, rate/bound − 1) +
  10·max(0, saturation_time − 0.05 s); a flight whose outcome is not ``ok`` costs 1000;
- robustness flights: the experiment as flown, with its 0.4 kg payload, at harsher frames than
  the comparison claims to cover, with a margin of 1.5 (``ROBUSTNESS_SENSING``: 3 mm of noise at
  10 ms and 1.5 mm at 50 ms, against the claims' 2 mm and 1 mm), on the seeds
  ``ROBUSTNESS_SEEDS``. Their tracking does not count; the effort bound (ARC's rate × 1.2 in each
  condition), the saturation allowance and the outcome do, with the same penalties. Without them
  the search, seeing 0.2 mm filtered, drives the PID to gains that fly away at 1 mm; without
  the margin, to gains that hold on the seeds tried and fail on others (docs/experiment.md);
- an evaluation: the mean cost of the tuning flights plus the robustness flights' penalties
  summed and divided by ``len(SEEDS)``;
- parametrisation by pole locations, in log space: the outer loop by its triple pole λ_xy
  (kp = 3λ²/g, ki = λ³/g, kd = 3λ/g, the core's rule for its defaults, from
  ``quadarc._core.outer_triple_pole``); the PID's altitude loop by its triple pole λ_z
  (kpz = 3λ², kiz = λ³, kdz = 3λ) and its attitude loop by ω_a (kpa = ω², kda = 2ω, kia = 0.2ω²);
- optimiser: Nelder–Mead (scipy) from the defaults, its first simplex a factor 1.5 in every
  pole, at most 40 evaluations per free parameter, restarted from its result while a restart
  gains more than 0.1 % (at most 4 restarts).

``quadarc tune`` runs it and writes the result; the committed result is
python/quadarc/data/tuned_gains.json, which ``paper_experiment`` uses.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from quadarc import _core
from quadarc._files import check_writable, write_text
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


#: Noise seeds of the tuning flights: the cost is their mean, so no gain is fitted to one draw.
SEEDS = (0, 1, 2)

#: The tuning flights' sensing over the QBall2-like defaults: the translational estimator on.
TUNING_SENSING: dict[str, Any] = {"estimator": "kalman"}

#: Motion-capture (noise m, latency s) of the robustness flights: 1.5 × the harshest frames the
#: comparison claims to cover (2 mm at 10 ms, 1 mm at 50 ms; docs/experiment.md).
ROBUSTNESS_SENSING = ((3e-3, 0.01), (1.5e-3, 0.05))

#: Noise seeds of the robustness flights.
ROBUSTNESS_SEEDS = tuple(range(6))

#: The robustness flights' payload (kg): the experiment's.
ROBUSTNESS_PAYLOAD = 0.4


def _fly(controller: str, params: Mapping[str, float], seed: int, payload: float = 0.0,
         **sensing: float) -> dict[str, Any]:
    sc = paper_experiment(controller=controller, payload=payload, seed=seed, tuned=False,
                          sensing={**TUNING_SENSING, **sensing}, **params)
    return simulate(sc, log=False, warn=False).metrics


def _flight_metrics(controller: str, params: Mapping[str, float]) -> list[dict[str, Any]]:
    """The metrics of the tuning flights, one per seed of ``SEEDS``."""
    return [_fly(controller, params, s) for s in SEEDS]


def _robustness_metrics(controller: str, params: Mapping[str, float]) -> list[list[dict[str, Any]]]:
    """The metrics of the robustness flights, per condition of ``ROBUSTNESS_SENSING`` one per
    seed of ``ROBUSTNESS_SEEDS``."""
    return [[_fly(controller, params, s, ROBUSTNESS_PAYLOAD, mocap_position_noise=n, mocap_latency=lat)
             for s in ROBUSTNESS_SEEDS] for n, lat in ROBUSTNESS_SENSING]


def robustness_failures(controller: str, params: Mapping[str, float]) -> float:
    """The fraction of the robustness flights whose outcome is not ``ok``."""
    outcomes = [m["outcome"] for ms in _robustness_metrics(controller, params) for m in ms]
    return sum(o != "ok" for o in outcomes) / len(outcomes)


def _mean(xs: list[float]) -> float:
    return float(np.mean(xs))


#: Rotor saturation (s) the tuning flight may show without penalty.
SATURATION_ALLOWANCE = 0.05

#: The cost of a flight whose outcome is not ok.
FAILED_FLIGHT = 1000.0

#: Nelder–Mead's evaluations per free parameter and run, at most.
MAX_EVALUATIONS = 40

#: Each pole of the first simplex is the start's times this.
SIMPLEX_STEP = 1.5

#: Restarts of Nelder–Mead from its last result, at most, and the relative gain in cost below
#: which another is not tried.
MAX_RESTARTS = 4
RESTART_GAIN = 1e-3

#: The effort bound as a multiple of ARC's command rate with its default gains.
EFFORT_MARGIN = 1.2


def effort_bounds() -> tuple[float, list[float]]:
    """1.2 × the mean RMS command rate of ARC (Table I, default outer loop): on the tuning
    flights, and in each robustness condition."""
    nominal = EFFORT_MARGIN * _mean([m["command_rate_rms"] for m in _flight_metrics("arc", {})])
    robust = [EFFORT_MARGIN * _mean([m["command_rate_rms"] for m in ms]) for ms in _robustness_metrics("arc", {})]
    return nominal, robust


def penalty(metrics: Mapping[str, Any], bound: float) -> float:
    """The effort and saturation penalties of one flight, or FAILED_FLIGHT if its outcome is not
    ok (see the module docstring)."""
    if metrics["outcome"] != "ok":
        return FAILED_FLIGHT
    j = 10.0 * max(0.0, metrics["command_rate_rms"] / bound - 1.0)
    j += 10.0 * max(0.0, metrics["saturation_time"] - SATURATION_ALLOWANCE)
    return float(j)


def cost(metrics: Mapping[str, Any], bound: float) -> float:
    """The cost of one tuning flight: its tracking error plus its penalties."""
    if metrics["outcome"] != "ok":
        return FAILED_FLIGHT
    rms = metrics["rms_error"]
    return float(rms["x"] + rms["y"] + rms["z"] + penalty(metrics, bound))


def evaluate(controller: str, params: Mapping[str, float], bounds: tuple[float, list[float]]) -> float:
    """One evaluation of the search: the mean cost of the tuning flights plus the robustness
    flights' penalties, summed and divided by len(SEEDS)."""
    nominal, robust = bounds
    j = _mean([cost(m, nominal) for m in _flight_metrics(controller, params)])
    pen = sum(penalty(m, b) for ms, b in zip(_robustness_metrics(controller, params), robust) for m in ms)
    return j + pen / len(SEEDS)


def _optimise(controller: str, to_params: Callable[..., dict[str, float]], x0: list[float],
              bounds: tuple[float, list[float]]) -> dict[str, Any]:
    from scipy.optimize import minimize

    def f(logx: np.ndarray) -> float:
        return evaluate(controller, to_params(*np.exp(logx)), bounds)

    # The first simplex spans a factor SIMPLEX_STEP in every pole: scipy's default (5 % of each
    # coordinate) is a factor 1.002 for a log-pole near 0, λ near 1, and the search then stalls
    # where it starts. It restarts from its result with a fresh simplex until a restart gains
    # less than RESTART_GAIN (a simplex also collapses early in a flat valley).
    x, fx, evaluations = np.log(x0), np.inf, 0
    for _ in range(MAX_RESTARTS + 1):
        simplex = np.vstack([x, x + np.log(SIMPLEX_STEP) * np.eye(len(x))])
        res = minimize(f, x, method="Nelder-Mead",
                       options={"maxfev": MAX_EVALUATIONS * len(x0), "xatol": 1e-3, "fatol": 1e-7,
                                "initial_simplex": simplex})
        evaluations += int(res.nfev)
        better = float(res.fun) < fx * (1 - RESTART_GAIN)
        if float(res.fun) < fx:
            x, fx = res.x, float(res.fun)
        if not better:
            break
    poles = [float(v) for v in np.exp(x)]
    params = to_params(*poles)
    ms = _flight_metrics(controller, params)
    return {
        "poles": poles,
        "params": params,
        "cost": fx,
        "cost_at_defaults": float(f(np.log(x0))),
        "rms_error": {k: _mean([m["rms_error"][k] for m in ms]) for k in ms[0]["rms_error"]},
        "command_rate_rms": _mean([m["command_rate_rms"] for m in ms]),
        "saturation_time": _mean([m["saturation_time"] for m in ms]),
        "robustness_failures": robustness_failures(controller, params),
        "evaluations": evaluations,
        "flights": evaluations * (len(SEEDS) + len(ROBUSTNESS_SENSING) * len(ROBUSTNESS_SEEDS)),
    }


def tune() -> dict[str, Any]:
    """Run the procedure for both controllers; returns what ``tuned_gains()`` reads."""
    bounds = effort_bounds()
    x0 = _defaults()
    return {
        "procedure": __doc__.strip().splitlines()[0],
        "command": "quadarc tune --out python/quadarc/data/tuned_gains.json",
        "effort_bound_command_rate_rms": bounds[0],
        "robustness_effort_bounds": bounds[1],
        "seeds": list(SEEDS),
        "robustness_sensing": [list(c) for c in ROBUSTNESS_SENSING],
        "robustness_seeds": list(ROBUSTNESS_SEEDS),
        "robustness_payload": ROBUSTNESS_PAYLOAD,
        "arc": _optimise("arc", arc_outer_params, x0["arc"], bounds),
        "pid": _optimise("pid", pid_params, x0["pid"], bounds),
    }


def check_out(path: str | Path) -> Path:
    """The output file of ``quadarc tune --out``, checked before the (long) tuning runs: a path
    naming a file, not a folder, whose folder exists (created if need be) and takes a new file
    (a ValueError or the system's OSError otherwise). Returns it as a Path."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or a path, got {type(path).__name__}")
    p = Path(path)
    if p.name in ("", ".", "..") or str(path).endswith(("/", os.sep)) or p.is_dir():
        raise ValueError(f"--out must name a file, got {str(path)!r}")
    check_writable(p.parent)
    return p


def write(result: Mapping[str, Any], path: str | Path) -> Path:
    """``result`` as JSON into ``path`` (checked by ``check_out``), atomically
    (quadarc._files.write_text): the whole file or, after any failure, the file as it was."""
    p = check_out(path)
    text = json.dumps(result, indent=2, sort_keys=True) + "\n"
    return write_text(p, text)

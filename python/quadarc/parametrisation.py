"""Each controller's free gains as functions of a few pole locations: the registry that the fair
tuning (quadarc.tuning) searches over and that the untuned-gains warning (quadarc.gains) reads.

One entry per controller, in :data:`PARAMETRISATIONS`:

- ``poles``: the names of the free poles (rad/s), the coordinates of the search;
- ``gains(poles, vehicle)``: the controller parameters (names of ``quadarc.arc_defaults()``,
  ``quadarc.pid_defaults()``, ...) the poles give on the vehicle the controller believes;
- ``start(vehicle)``: the poles of the controller's default gains, where the search starts.

The keys of ``gains`` are the controller's tuned gains: every other parameter keeps its default
(ARC's inner gains are the paper's Table I). Adding a controller to the tuning is one call,
``register("name", Parametrisation(...))``, next to its other Python pieces; the tuning then
treats it exactly as the others (same flights, cost, effort bound and budget).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

from quadarc import _core
from quadarc._core import Vehicle

__all__ = ["PARAMETRISATIONS", "Parametrisation", "arc_outer_params", "parametrisation", "pid_params", "px4_params",
           "register"]


@dataclass(frozen=True)
class Parametrisation:
    """A controller's free gains from its poles (see the module's doc)."""

    poles: tuple[str, ...]
    gains: Callable[[Sequence[float], Vehicle], dict[str, float]]
    start: Callable[[Vehicle], list[float]]

    def params(self, poles: Sequence[float], vehicle: Vehicle) -> dict[str, float]:
        """The controller parameters at ``poles`` on ``vehicle`` (one pole per name)."""
        if len(poles) != len(self.poles):
            raise ValueError(f"poles must hold {len(self.poles)} values ({', '.join(self.poles)}), got {len(poles)}")
        return {k: float(v) for k, v in self.gains(poles, vehicle).items()}

    def names(self, vehicle: Vehicle | None = None) -> list[str]:
        """The names of the tuned gains."""
        v = Vehicle.qball2() if vehicle is None else vehicle
        return list(self.gains(self.start(v), v))


def arc_outer_params(lam_xy: float, vehicle: Vehicle | None = None) -> dict[str, float]:
    """The outer position loop from its triple pole (the core's rule for its defaults:
    kp = 3λ²/g, ki = λ³/g, kd = 3λ/g with the vehicle's g; default the QBall2)."""
    return _core.outer_triple_pole(lam_xy, vehicle)


def pid_params(lam_z: float, omega_a: float, lam_xy: float, vehicle: Vehicle | None = None) -> dict[str, float]:
    """The PID baseline's gains from its poles: the altitude loop's triple pole λ_z (kpz = 3λ²,
    kiz = λ³, kdz = 3λ), the attitude loop's ω_a (kpa = ω², kda = 2ω, kia = 0.2ω²) and the
    outer loop's λ_xy."""
    return {
        "kpz": 3 * lam_z**2,
        "kiz": lam_z**3,
        "kdz": 3 * lam_z,
        "kpa": omega_a**2,
        "kda": 2 * omega_a,
        "kia": 0.2 * omega_a**2,
        **arc_outer_params(lam_xy, vehicle),
    }


def _outer_pole(defaults: dict[str, object], vehicle: Vehicle) -> float:
    # The outer loop's pole from its kd = 3λ/g.
    return float(defaults["kd"]) * vehicle.g / 3  # type: ignore[arg-type]


def _arc_start(v: Vehicle) -> list[float]:
    return [_outer_pole(_core.arc_defaults(v), v)]


def _pid_start(v: Vehicle) -> list[float]:
    d = _core.pid_defaults(v)
    return [float(d["kdz"]) / 3, float(d["kda"]) / 2, _outer_pole(d, v)]  # type: ignore[arg-type]


#: The PX4 baseline's tuned gains: its position P and velocity PID, per plane.
_PX4_XY = ("mpc_xy_p", "mpc_xy_vel_p_acc", "mpc_xy_vel_i_acc", "mpc_xy_vel_d_acc")
_PX4_Z = ("mpc_z_p", "mpc_z_vel_p_acc", "mpc_z_vel_i_acc", "mpc_z_vel_d_acc")


def px4_params(s_xy: float, s_z: float, vehicle: Vehicle | None = None) -> dict[str, float]:
    """The PX4 baseline's position and velocity gains from PX4's defaults with their time axis
    scaled by s (the loop's bandwidth × s): position P and velocity P scale with s, the
    velocity I with s², the velocity D (dimensionless, m/s² per m/s²) not at all, which moves
    every pole of the linear cascade by the factor s and keeps its damping. ``s_xy`` scales the
    horizontal loops, ``s_z`` the vertical one; s = 1 is PX4's defaults (the attitude and rate
    loops keep PX4's gains, converted by docs/derivation.md §18)."""
    d = _core.px4_defaults(vehicle)
    out = {}
    for names, s in ((_PX4_XY, s_xy), (_PX4_Z, s_z)):
        p, vp, vi, vd = names
        out.update({p: float(d[p]) * s, vp: float(d[vp]) * s, vi: float(d[vi]) * s**2, vd: float(d[vd])})  # type: ignore[arg-type]
    return out


def _px4_start(v: Vehicle) -> list[float]:
    return [1.0, 1.0]


#: Controller name -> its parametrisation. ARC tunes only the outer loop it shares with the PID.
PARAMETRISATIONS: dict[str, Parametrisation] = {
    "arc": Parametrisation(("lambda_xy",), lambda p, v: arc_outer_params(p[0], v), _arc_start),
    "pid": Parametrisation(("lambda_z", "omega_a", "lambda_xy"), lambda p, v: pid_params(p[0], p[1], p[2], v), _pid_start),
    "px4": Parametrisation(("s_xy", "s_z"), lambda p, v: px4_params(p[0], p[1], v), _px4_start),
}


def register(controller: str, p: Parametrisation) -> None:
    """Add (or replace) the parametrisation of ``controller``."""
    if not isinstance(controller, str) or not controller:
        raise TypeError(f"controller must be a non-empty str, got {controller!r}")
    if not isinstance(p, Parametrisation):
        raise TypeError(f"parametrisation must be a quadarc.tuning.Parametrisation, got {type(p).__name__}")
    PARAMETRISATIONS[controller] = p


def parametrisation(controller: str) -> Parametrisation:
    """The registered parametrisation of ``controller`` (a ValueError naming the known ones)."""
    try:
        return PARAMETRISATIONS[controller]
    except (KeyError, TypeError):
        raise ValueError(f"no tuning parametrisation for controller {controller!r}; "
                         f"registered: {', '.join(PARAMETRISATIONS)}") from None

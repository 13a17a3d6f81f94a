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


#: The roll and pitch attitude cascade: angle P, then rate P, I and D, per axis.
_PX4_ATT = (("mc_roll_p", "mc_rollrate_p", "mc_rollrate_i", "mc_rollrate_d"),
            ("mc_pitch_p", "mc_pitchrate_p", "mc_pitchrate_i", "mc_pitchrate_d"))


def _time_scaled(d: dict[str, object], names: Sequence[str], s: float) -> dict[str, float]:
    # P-then-PID cascade on a time axis scaled by s: the two P by s, I by s², D unchanged.
    p, vp, vi, vd = names
    return {p: float(d[p]) * s, vp: float(d[vp]) * s, vi: float(d[vi]) * s**2, vd: float(d[vd])}  # type: ignore[arg-type]


def px4_params(s_xy: float, s_z: float, s_att: float = 1.0, d_rate: float = 1.0,
               vehicle: Vehicle | None = None) -> dict[str, float]:
    """The PX4 baseline's gains from PX4's defaults with the time axis of a loop scaled by s (its
    bandwidth × s): in each cascade of a P loop around a PID loop the two P gains scale with s,
    the I gain with s², the D gain (dimensionless here) not at all, which moves every pole of the
    linear cascade by the factor s and keeps its damping; s = 1 is PX4's defaults. ``s_xy``
    scales the horizontal position and velocity loops, ``s_z`` the vertical ones, ``s_att`` the
    roll and pitch attitude and rate loops (PX4's gains converted by docs/derivation.md §18;
    yaw keeps PX4's), and ``d_rate`` the roll and pitch rate loops' D gain on its own: the time
    scaling leaves D alone, but the gyro's noise, differentiated, is what D passes to the
    rotors (with PX4's D the command rate is 17.9 s⁻¹ on the experiment, 4.1 s⁻¹ without D,
    against ARC's 10.3 s⁻¹). The factors are dimensionless (the search's coordinates, like the
    other controllers' poles)."""
    d = _core.px4_defaults(vehicle)
    out = {**_time_scaled(d, _PX4_XY, s_xy), **_time_scaled(d, _PX4_Z, s_z)}
    for axis in _PX4_ATT:
        out.update(_time_scaled(d, axis, s_att))
        out[axis[3]] *= d_rate
    return out


def _px4_start(v: Vehicle) -> list[float]:
    return [1.0, 1.0, 1.0, 1.0]


#: Controller name -> its parametrisation. ARC tunes only the outer loop it shares with the PID.
PARAMETRISATIONS: dict[str, Parametrisation] = {
    "arc": Parametrisation(("lambda_xy",), lambda p, v: arc_outer_params(p[0], v), _arc_start),
    "pid": Parametrisation(("lambda_z", "omega_a", "lambda_xy"), lambda p, v: pid_params(p[0], p[1], p[2], v), _pid_start),
    "px4": Parametrisation(("s_xy", "s_z", "s_att", "d_rate"), lambda p, v: px4_params(*p, vehicle=v), _px4_start),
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

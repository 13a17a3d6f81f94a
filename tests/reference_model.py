"""Independent numpy restatement of the quadarc plant, used as the test oracle.

Written from the mathematics of docs/derivation.md §§1-3 (paper eqs. 2-5, 9-12, with the
corrections of its §12) and the quadarc plant contract, not from the Rust code. It is
deliberately built differently from a hand-expanded implementation: the rotation is the
product of elementary rotations, the rotor wrench comes from the mixing matrix, the inertia
system is solved with numpy, so that a transcription error on either side shows up.

State layout (plant): s = [x, y, z, vx, vy, vz, phi, theta, psi, p, q, r]
    position / velocity of the vehicle's centre of mass in the inertial frame {A},
    Z-X-Y Euler angles with R = Rz(psi) Rx(phi) Ry(theta) ({B} -> {A}, paper eq. 2),
    body rates omega = [p, q, r] in {B}.
Rotor commands w in [0, 1] (normalised rotor speed, note §1); values outside are clipped.

Airborne dynamics, with a payload of mass m_p rigidly fixed at body offset r_p:
    M       = m + m_p
    I_tot   = I + m_p (|r_p|^2 I3 - r_p r_p^T)
    [F, tau_rotor] = mixing matrix (eq. 12, tau_x row corrected) @ w^2
    tau     = tau_rotor + r_p x R^T(-m_p g e3)        (moment of the payload's weight)
    M r''   = -M g e3 + R e3 F                         (eq. 3)
    I_tot w' = tau - w x I_tot w                       (eq. 4)
    eta'    = W(phi, theta)^-1 omega                   (eq. 9 as corrected in the note)

The ground model (z = 0) is not part of this module: the truth tests that use it are
closed-form. Everything here is the airborne vector field.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

E3 = np.array([0.0, 0.0, 1.0])

@dataclass(frozen=True)
class Params:
    """Vehicle parameters plus an optional rigidly attached point-mass payload."""

    mass: float
    inertia: np.ndarray
    ct: float
    cq: float
    arm: float
    g: float = 9.81
    payload_mass: float = 0.0
    payload_offset: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        object.__setattr__(self, "inertia", np.array(self.inertia, dtype=float).reshape(3, 3))
        object.__setattr__(
            self, "payload_offset", np.array(self.payload_offset, dtype=float).reshape(3)
        )

    def with_payload(self, mass: float, offset=(0.0, 0.0, 0.0)) -> "Params":
        return Params(self.mass, self.inertia, self.ct, self.cq, self.arm, self.g, mass, offset)

    def without_payload(self) -> "Params":
        return Params(self.mass, self.inertia, self.ct, self.cq, self.arm, self.g)

    @property
    def total_mass(self) -> float:
        return self.mass + self.payload_mass

    @property
    def total_inertia(self) -> np.ndarray:
        # Parallel-axis (Steiner) term of a point mass at r_p about the vehicle's CoM.
        r = self.payload_offset
        return self.inertia + self.payload_mass * (r @ r * np.eye(3) - np.outer(r, r))


# QBall2, paper Section IV / note §1.
QBALL2 = Params(
    mass=1.73, inertia=np.diag([0.3, 0.3, 0.4]), ct=12.0, cq=0.4, arm=0.2, g=9.81
)


def params_from(vehicle, payload=None) -> Params:
    """Read a quadarc.Vehicle (and optional quadarc.Payload) by attribute only."""
    p = Params(
        float(vehicle.mass),
        np.asarray(vehicle.inertia, dtype=float),
        float(vehicle.ct),
        float(vehicle.cq),
        float(vehicle.arm),
        float(vehicle.g),
    )
    if payload is not None:
        p = p.with_payload(float(payload.mass), np.asarray(payload.offset, dtype=float))
    return p


# ---------------------------------------------------------------------------- kinematics


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation(phi: float, theta: float, psi: float) -> np.ndarray:
    """R = Rz(psi) Rx(phi) Ry(theta), body to inertial (paper eq. 2)."""
    return rot_z(psi) @ rot_x(phi) @ rot_y(theta)


def euler_rate_matrix(phi: float, theta: float) -> np.ndarray:
    """W with omega = W [phidot, thetadot, psidot] (paper eq. 9, left side read as omega).

    Built from the composition omega = Ry^T Rx^T psidot e3 + Ry^T phidot e1 + thetadot e2,
    i.e. column by column, rather than typed in from the printed matrix.
    """
    ry_t = rot_y(theta).T
    rx_t = rot_x(phi).T
    col_phi = ry_t @ np.array([1.0, 0.0, 0.0])
    col_theta = np.array([0.0, 1.0, 0.0])
    col_psi = ry_t @ rx_t @ E3
    return np.column_stack([col_phi, col_theta, col_psi])


def euler_rates(phi: float, theta: float, omega: np.ndarray) -> np.ndarray:
    """[phidot, thetadot, psidot] = W^-1 omega, solved numerically (det W = cos(phi))."""
    return np.linalg.solve(euler_rate_matrix(phi, theta), np.asarray(omega, dtype=float))


# ---------------------------------------------------------------------------- rotors


def mixing_matrix(prm: Params) -> np.ndarray:
    """[F, tau_x, tau_y, tau_z] = Mix @ w^2 (paper eq. 12 with the tau_x row corrected)."""
    ct, cq, d = prm.ct, prm.cq, prm.arm
    return np.array(
        [
            [ct, ct, ct, ct],
            [0.0, 0.0, d * ct, -d * ct],
            [d * ct, -d * ct, 0.0, 0.0],
            [cq, cq, -cq, -cq],
        ]
    )


def rotor_wrench(prm: Params, w) -> tuple[float, np.ndarray]:
    """Total thrust F (N, along body z) and rotor torque (N m, body frame)."""
    w = np.clip(np.asarray(w, dtype=float), 0.0, 1.0)
    out = mixing_matrix(prm) @ (w * w)
    return float(out[0]), out[1:]


def payload_weight_moment(prm: Params, R: np.ndarray) -> np.ndarray:
    """r_p x R^T (-m_p g e3): the payload's weight, expressed in {B}, about the CoM."""
    weight_body = R.T @ (-prm.payload_mass * prm.g * E3)
    return np.cross(prm.payload_offset, weight_body)


# ---------------------------------------------------------------------------- dynamics


def derivative(prm: Params, state, w) -> np.ndarray:
    """ds/dt of the airborne plant (no ground)."""
    s = np.asarray(state, dtype=float)
    vel = s[3:6]
    phi, theta, psi = s[6:9]
    omega = s[9:12]

    R = rotation(phi, theta, psi)
    F, tau_rotor = rotor_wrench(prm, w)
    M = prm.total_mass
    J = prm.total_inertia

    acc = (R @ E3) * (F / M) - prm.g * E3
    tau = tau_rotor + payload_weight_moment(prm, R)
    omega_dot = np.linalg.solve(J, tau - np.cross(omega, J @ omega))
    eta_dot = euler_rates(phi, theta, omega)

    return np.concatenate([vel, acc, eta_dot, omega_dot])


def derivative_scale(prm: Params, state, w) -> np.ndarray:
    """Size of the terms that make up each derivative component (for relative comparisons).

    A derivative component can be a near-cancellation of large terms (vz' = F cphi ctheta/M - g
    at hover, thetadot = q - sphi psidot, ...), where two correct float64 codes legitimately
    differ by ~eps * (size of the terms) rather than eps * |result|. "Relative error" in the
    tests is measured against this scale.
    """
    s = np.asarray(state, dtype=float)
    phi = s[6]
    omega = s[9:12]
    F, tau_rotor = rotor_wrench(prm, w)
    J = prm.total_inertia
    J_inv_norm = np.linalg.norm(np.linalg.inv(J), 2)
    w_norm = np.linalg.norm(omega)
    tau_size = (
        np.linalg.norm(tau_rotor)
        + prm.payload_mass * prm.g * np.linalg.norm(prm.payload_offset)
        + w_norm * w_norm * np.linalg.norm(J, 2)
    )
    scale = np.empty(12)
    scale[0:3] = np.linalg.norm(s[3:6])
    scale[3:6] = F / prm.total_mass + prm.g
    scale[6:9] = 2.0 * w_norm / abs(np.cos(phi))
    scale[9:12] = J_inv_norm * tau_size
    return scale


def relative_error(actual, expected, scale, abs_floor=1e-300) -> float:
    """Largest |actual - expected| / (|expected| + scale) over the components.

    scale is derivative_scale(...); abs_floor absorbs differences at the subnormal level,
    where float64 has no relative precision left.
    """
    diff = np.maximum(np.abs(np.asarray(actual) - np.asarray(expected)) - abs_floor, 0.0)
    return float(np.max(diff / (np.abs(expected) + scale + abs_floor)))


def rk4_step(prm: Params, state, w, dt: float) -> np.ndarray:
    """One classic RK4 step with w held (used only to validate this module)."""
    s = np.asarray(state, dtype=float)
    k1 = derivative(prm, s, w)
    k2 = derivative(prm, s + 0.5 * dt * k1, w)
    k3 = derivative(prm, s + 0.5 * dt * k2, w)
    k4 = derivative(prm, s + dt * k3, w)
    return s + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


# ---------------------------------------------------------------------------- conversions


def to_paper_state(state) -> np.ndarray:
    """Plant state -> paper eq. (1): [z, zd, y, yd, phi, phid, x, xd, theta, thetad, psi, psid]."""
    s = np.asarray(state, dtype=float)
    if s.ndim == 2:
        return np.stack([to_paper_state(row) for row in s])
    x, y, z, vx, vy, vz, phi, theta, psi = s[:9]
    phid, thetad, psid = euler_rates(phi, theta, s[9:12])
    return np.array([z, vz, y, vy, phi, phid, x, vx, theta, thetad, psi, psid])

"""Independent numpy restatement of the plant's air (arc-core plant/aero.rs, docs/derivation.md
§20), added to reference_model.derivative: ground effect after Cheeseman & Bennett (1955) and
drag in RotorPy's form (rotorpy/vehicles/multirotor.py), written from those sources and the
derivation, not from the Rust code. Each rotor is handled one at a time here (its thrust at its
hub, its H-force at its hub, their moments r_i × F_i), where the core folds the sums.
"""

from __future__ import annotations

import numpy as np

from reference_model import Params, derivative, rotation

RHO = 1.225  # ISA sea level, kg/m³


def hubs(arm: float, height=0.0) -> np.ndarray:
    """Rotor hubs (4, 3) in the body frame: 1 at (−d, 0), 2 at (+d, 0), 3 at (0, +d), 4 at (0, −d),
    each at its height (one for all, or four)."""
    h = np.broadcast_to(np.asarray(height, float), (4,))
    return np.array([[-arm, 0.0, h[0]], [arm, 0.0, h[1]], [0.0, arm, h[2]], [0.0, -arm, h[3]]])


def ge_ratio(height: float, radius: float, min_height: float) -> float:
    """T_IGE/T_OGE = 1/(1 − (R/4z)²) at z = max(height, min_height·R)."""
    z = max(height, min_height * radius)
    return 1.0 / (1.0 - (radius / (4.0 * z)) ** 2)


def drag_wrench(drag: dict, va: np.ndarray, omega: np.ndarray, w: np.ndarray, r: np.ndarray):
    """Body force and moment: parasitic −|v_a| C v_a at the centre of mass, H_i = −w_i K (v_a + ω × r_i)
    at each hub."""
    C = np.diag([drag["parasitic_xy"], drag["parasitic_xy"], drag["parasitic_z"]])
    K = np.diag([drag["rotor_xy"], drag["rotor_xy"], drag["rotor_z"]])
    f = -np.linalg.norm(va) * C @ va
    m = np.zeros(3)
    for wi, ri in zip(w, r):
        h = -wi * K @ (va + np.cross(omega, ri))
        f = f + h
        m = m + np.cross(ri, h)
    return f, m


def aero_derivative(prm: Params, s, w, *, ge: dict | None = None, drag: dict | None = None,
                    air=(0.0, 0.0, 0.0), floor_depth: float = 0.15, radius=0.127,
                    height=0.0) -> np.ndarray:
    """The vehicle's airborne field with ground effect and drag (each None: off), its rotors of
    ``radius`` with their hubs ``height`` above the centre of mass along body z (each one number
    for the four, or four)."""
    s = np.asarray(s, float)
    w = np.clip(np.asarray(w, float), 0.0, 1.0)
    d = derivative(prm, s, w)
    R = rotation(*s[6:9])
    J = prm.total_inertia
    M = prm.total_mass
    r = hubs(prm.arm, height)
    if ge is not None:
        # Each rotor's thrust k_i cT w_i² along body z at its hub, k_i at that hub's height above
        # the floor, instead of cT w_i²: the extra (k_i − 1) part as a force and its moment.
        radii = np.broadcast_to(np.asarray(radius, float), (4,))
        k = [ge_ratio(s[2] + floor_depth + (R @ ri)[2], ri_r, ge["min_height"]) for ri, ri_r in zip(r, radii)]
        extra = [(ki - 1.0) * prm.ct * wi**2 * np.array([0.0, 0.0, 1.0]) for ki, wi in zip(k, w)]
        d[3:6] += R @ sum(extra) / M
        d[9:12] += np.linalg.solve(J, sum(np.cross(ri, e) for ri, e in zip(r, extra)))
    if drag is not None:
        va = R.T @ (s[3:6] - np.asarray(air, float))
        f, m = drag_wrench(drag, va, s[9:12], w, r)
        d[3:6] += R @ f / M
        d[9:12] += np.linalg.solve(J, m)
    return d


def load_drag(cd: float, area: float, v_rel) -> np.ndarray:
    """−½ρC_dA|v|v."""
    v = np.asarray(v_rel, float)
    return -0.5 * RHO * cd * area * np.linalg.norm(v) * v

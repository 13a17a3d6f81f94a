"""quadarc against the same closed loop written in Python, in one run.

The flight is the paper's simulation (QBall2, 1 m altitude step at 1 s through the 8th-order
prefilter, +0.4 kg at the centre of mass at 15 s, ideal sensing, ARC with Table I gains, RK4
with one substep at 1 kHz, 30 s). It is flown three ways:

  numpy   the closed loop the way a Python user writes it with numpy arrays per step
  floats  the same with plain Python floats and the math module
  quadarc quadarc.simulate(scenario) (Rust, one call for the whole flight)

The two Python versions are written from docs/derivation.md and the documented behaviour
(prefilter by first-order-hold discretisation with scipy's expm, the outer PID with its C²
tilt saturation and anti-windup, the prioritised mixer, projection by clipping, the land
detector that freezes adaptation on the ground, the floor),
with the gains read from quadarc.arc_defaults(). Before timing anything, each one's trajectory
is checked against quadarc's: z and θ̂1 must agree to within 1e-9 m and 1e-8 (the prefilter
discretisations differ in rounding, nothing else).

Also measured: one quadarc.ArcController.step called from Python (the per-call overhead of
crossing the FFI with numpy arrays), and a Python loop of ArcController.step + Plant.step.

Run:  .venv/bin/python benches/python_bench.py [--duration 30] [--repeat 3]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time

import numpy as np
from scipy.linalg import expm

import quadarc
from quadarc import scenarios

DT = 1e-3
OMEGA = 4.0  # prefilter bandwidth (rad/s)
PAYLOAD, EVENT_TIME = 0.4, 15.0
KNEE = 0.8
Z_TOL, THETA_TOL = 1e-9, 1e-8


def parameters():
    """Everything both Python versions need, read from quadarc's public API."""
    v = quadarc.Vehicle.qball2()
    d = quadarc.arc_defaults(v)
    return v, d


def prefilter_matrices(omega: float, h: float):
    """Φ, Γu, Γv of (ω/(s+ω))⁸ with a first-order hold, from one matrix exponential."""
    n = 8
    a = np.zeros((n, n))
    a[np.arange(n - 1), np.arange(1, n)] = 1.0
    a[-1, :] = [-math.comb(8, j) * omega ** (8 - j) for j in range(n)]
    m = np.zeros((n + 2, n + 2))
    m[:n, :n] = a
    m[n - 1, n] = omega**8
    m[n, n + 1] = 1.0
    e = expm(m * h)
    return e[:n, :n], e[:n, n], e[:n, n + 1]


class LandDetector:
    """Landed once the vehicle and the reference have both been down (below ``land_height``,
    vertical speed under ``land_speed``) for ``land_time``; while landed, adaptation and the
    outer integrals are frozen; take-off when the reference leaves the ground."""

    def __init__(self, d):
        self.height, self.speed, self.time = d["land_height"], d["land_speed"], d["land_time"]
        self.ground, self.on = d["ground_z"], d["land_detector"]
        self.landed, self.candidate = False, 0.0

    def update(self, z, vz, zr, zr_dot):
        if not self.on:
            return False
        ref_down = zr - self.ground < self.height and zr_dot <= self.speed
        if self.landed:
            if not ref_down:
                self.landed, self.candidate = False, 0.0
            return self.landed
        if z - self.ground < self.height and abs(vz) < self.speed and ref_down:
            self.candidate += DT
            if self.candidate >= self.time:
                self.landed = True
        else:
            self.candidate = 0.0
        return self.landed


def z_setpoint(t: float, right: bool) -> float:
    return 1.0 if (t >= 1.0 if right else t > 1.0) else 0.0


# --------------------------------------------------------------------------------------------
# numpy per step
# --------------------------------------------------------------------------------------------


def fly_numpy(duration: float):
    v, d = parameters()
    g = v.g
    inertia = v.inertia.copy()
    inertia_inv = np.linalg.inv(inertia)
    ct, cq, arm = v.ct, v.cq, v.arm
    phi_m, gu, gv = prefilter_matrices(OMEGA, DT)
    xi = np.zeros((8, 4))  # one prefilter per column: x, y, z, psi
    k = np.array([d[n] for n in ("k1", "k2", "k5", "k6", "k9", "k10", "k11", "k12")])
    eps = np.array([d["eps1"], d["eps2"], d["eps3"], d["eps4"]])
    gamma = np.array([d["gamma1"], d["gamma2"], d["gamma3"], d["gamma4"]])
    lo, hi = np.array(d["theta_min"]), np.array(d["theta_max"])
    span = np.abs(hi - lo)
    th = np.array(d["theta0"], dtype=float)
    kp, ki, kd, tilt_max, ilim = d["kp"], d["ki"], d["kd"], d["tilt_max"], d["integral_limit"]
    sigma = np.zeros(2)
    land = LandDetector(d)
    mass = v.mass
    s = np.zeros(12)
    steps = int(round(duration / DT))
    zs, th1 = np.empty(steps), np.empty(steps)

    def saturate(x):
        a = KNEE * tilt_max
        m = abs(x)
        if m <= a:
            return x, 1.0, 0.0
        b = tilt_max - a
        t = np.tanh((m - a) / b)
        sign = -1.0 if x < 0 else 1.0
        d1 = 1.0 - t * t
        return sign * (a + b * t), d1, sign * (-2.0 * t * d1 / b)

    def axis(e, sig, sign):
        vv = sign * (kp * e[0] + ki * sig + kd * e[1])
        past_knee = abs(vv) > KNEE * tilt_max
        push = sign * ki * e[0]
        pushes_out = (push > 0 and vv > 0) or (push < 0 and vv < 0)
        at_limit = abs(ki * sig) >= ilim and ((sig > 0 and e[0] > 0) or (sig < 0 and e[0] < 0))
        integrating = ki > 0 and not (past_knee and pushes_out) and not at_limit
        sd, sdd = (e[0], e[1]) if integrating else (0.0, 0.0)
        v1 = sign * (kp * e[1] + ki * sd + kd * e[2])
        v2 = sign * (kp * e[2] + ki * sdd + kd * e[3])
        s0, s1, s2 = saturate(vv)
        return np.array([s0, s1 * v1, s2 * v1 * v1 + s1 * v2]), sd

    def mix(u):
        w2 = np.array([(u[0] + u[3]) / 4 + u[2] / 2, (u[0] + u[3]) / 4 - u[2] / 2,
                       (u[0] - u[3]) / 4 + u[1] / 2, (u[0] - u[3]) / 4 - u[1] / 2])
        if np.all((w2 >= 0) & (w2 <= 1)):
            return np.sqrt(w2)
        u1, u2, u3, u4 = u
        sp = max(abs(u2), abs(u3))
        if sp > 1:
            u2, u3 = u2 / sp, u3 / sp
        m = max(abs(u2), abs(u3)) / 2
        t = min(max(u1 / 4, m), 1 - m)
        base = np.array([t + u3 / 2, t - u3 / 2, t + u2 / 2, t - u2 / 2])
        yaw = np.array([u4, u4, -u4, -u4]) / 4
        lam = 1.0
        for b_, y_ in zip(base, yaw):
            if y_ > 0:
                lam = min(lam, (1 - b_) / y_)
            elif y_ < 0:
                lam = min(lam, b_ / -y_)
        lam = min(max(lam, 0.0), 1.0)
        return np.sqrt(np.clip(base + lam * yaw, 0.0, 1.0))

    def field(x, thrust, torque, m_tot):
        sf, cf = np.sin(x[6]), np.cos(x[6])
        st, cth = np.sin(x[7]), np.cos(x[7])
        sp, cp = np.sin(x[8]), np.cos(x[8])
        col3 = np.array([st * cp + sf * cth * sp, st * sp - sf * cth * cp, cf * cth])
        acc = col3 * (thrust / m_tot)
        w = x[9:12]
        w_dot = inertia_inv @ (torque - np.cross(w, inertia @ w))
        phi_dot = cth * w[0] + st * w[2]
        psi_dot = (-st * w[0] + cth * w[2]) / cf
        theta_dot = w[1] - sf * psi_dot
        return np.concatenate((x[3:6], acc - np.array([0.0, 0.0, g]), [phi_dot, theta_dot, psi_dot], w_dot))

    for n in range(steps):
        t = n * DT
        if n == int(round(EVENT_TIME / DT)):
            mass = v.mass + PAYLOAD
        r = xi[:4, :]  # rows: value, 1st, 2nd, 3rd derivative; columns x, y, z, psi
        # --- controller ---
        phi, theta, psi = s[6:9]
        sf, cf = np.sin(phi), np.cos(phi)
        st, cth = np.sin(theta), np.cos(theta)
        p, q, rr = s[9:12]
        phi_dot = cth * p + st * rr
        psi_dot = (-st * p + cth * rr) / cf
        theta_dot = q - sf * psi_dot
        e1 = s[2] - r[0, 2]
        a2 = r[1, 2] - k[0] * e1
        e2 = s[5] - a2
        a2_dot = r[2, 2] - k[0] * (s[5] - r[1, 2])
        spsi, cpsi = np.sin(psi), np.cos(psi)
        rot = np.array([[cpsi, spsi], [-spsi, cpsi]])
        ep = rot @ (s[0:2] - r[0, 0:2])
        ev = rot @ (s[3:5] - r[1, 0:2])
        ea = rot @ r[2, 0:2]
        ej = rot @ r[3, 0:2]
        pitch, sdx = axis(np.array([ep[0], ev[0], g * theta - ea[0], g * theta_dot - ej[0]]), sigma[0], -1.0)
        roll, sdy = axis(np.array([ep[1], ev[1], -g * phi - ea[1], -g * phi_dot - ej[1]]), sigma[1], 1.0)
        e5 = phi - roll[0]
        a6 = roll[1] - k[2] * e5
        e6 = phi_dot - a6
        a6_dot = roll[2] - k[2] * (phi_dot - roll[1])
        e9 = theta - pitch[0]
        a10 = pitch[1] - k[4] * e9
        e10 = theta_dot - a10
        a10_dot = pitch[2] - k[4] * (theta_dot - pitch[1])
        e11 = (psi - r[0, 3] + math.pi) % (2 * math.pi) - math.pi
        a12 = r[1, 3] - k[6] * e11
        e12 = psi_dot - a12
        a12_dot = r[2, 3] - k[6] * (psi_dot - r[1, 3])
        known = np.array([g + a2_dot, a6_dot, a10_dot, a12_dot])
        e = np.array([e2, e6, e10, e12])
        kk = k[1::2]
        model = known / th
        h = span * np.abs(model)
        u = model - kk * e / th - h * h / (4 * eps) * e / th
        w = mix(u)
        if not land.update(s[2], s[5], r[0, 2], r[1, 2]):
            th = np.clip(th + DT * (gamma * model * e), lo, hi)
            sigma = sigma + DT * np.array([sdx, sdy])
            lim = ilim / ki
            sigma = np.clip(sigma, -lim, lim)
        zs[n], th1[n] = s[2], th[0]
        # --- plant ---
        w2 = np.clip(w, 0, 1) ** 2
        thrust = ct * w2.sum()
        torque = np.array([arm * ct * (w2[2] - w2[3]), arm * ct * (w2[0] - w2[1]), cq * (w2[0] + w2[1] - w2[2] - w2[3])])
        if s[2] <= 0 and s[5] <= 0 and thrust <= mass * g:
            s = np.concatenate(([s[0], s[1]], np.zeros(6), [s[8]], np.zeros(3)))
        else:
            k1_ = field(s, thrust, torque, mass)
            k2_ = field(s + 0.5 * DT * k1_, thrust, torque, mass)
            k3_ = field(s + 0.5 * DT * k2_, thrust, torque, mass)
            k4_ = field(s + DT * k3_, thrust, torque, mass)
            s = s + DT / 6 * (k1_ + 2 * k2_ + 2 * k3_ + k4_)
            if s[2] < 0:
                s = np.concatenate(([s[0], s[1]], np.zeros(6), [s[8]], np.zeros(3)))
        # --- reference ---
        r0 = np.array([0.0, 0.0, z_setpoint(t, True), 0.0])
        r1 = np.array([0.0, 0.0, z_setpoint(t + DT, False), 0.0])
        xi = phi_m @ xi + np.outer(gu, r0) + np.outer(gv, (r1 - r0) / DT)
    return zs, th1


# --------------------------------------------------------------------------------------------
# plain floats per step
# --------------------------------------------------------------------------------------------


def fly_floats(duration: float):
    v, d = parameters()
    g = v.g
    ixx, iyy, izz = (float(v.inertia[i][i]) for i in range(3))
    ct, cq, arm = v.ct, v.cq, v.arm
    pm, pu, pv = prefilter_matrices(OMEGA, DT)
    phi_m = [[float(x) for x in row] for row in pm]
    gu = [float(x) for x in pu]
    gv = [float(x) for x in pv]
    xi = [[0.0] * 8 for _ in range(4)]  # x, y, z, psi
    k1, k2, k5, k6, k9, k10, k11, k12 = (d[n] for n in ("k1", "k2", "k5", "k6", "k9", "k10", "k11", "k12"))
    eps = [d["eps1"], d["eps2"], d["eps3"], d["eps4"]]
    gamma = [d["gamma1"], d["gamma2"], d["gamma3"], d["gamma4"]]
    lo, hi = list(d["theta_min"]), list(d["theta_max"])
    span = [abs(b - a) for a, b in zip(lo, hi)]
    th = list(d["theta0"])
    kp, ki, kd, tilt_max, ilim = d["kp"], d["ki"], d["kd"], d["tilt_max"], d["integral_limit"]
    sx = sy = 0.0
    land = LandDetector(d)
    mass = v.mass
    s = [0.0] * 12
    steps = int(round(duration / DT))
    zs, th1 = [0.0] * steps, [0.0] * steps
    sin, cos, tanh, sqrt = math.sin, math.cos, math.tanh, math.sqrt

    def saturate(x):
        a = KNEE * tilt_max
        m = abs(x)
        if m <= a:
            return x, 1.0, 0.0
        b = tilt_max - a
        t = tanh((m - a) / b)
        sign = -1.0 if x < 0 else 1.0
        d1 = 1.0 - t * t
        return sign * (a + b * t), d1, sign * (-2.0 * t * d1 / b)

    def axis(e0, e1, e2, e3, sig, sign):
        vv = sign * (kp * e0 + ki * sig + kd * e1)
        past_knee = abs(vv) > KNEE * tilt_max
        push = sign * ki * e0
        pushes_out = (push > 0 and vv > 0) or (push < 0 and vv < 0)
        at_limit = abs(ki * sig) >= ilim and ((sig > 0 and e0 > 0) or (sig < 0 and e0 < 0))
        if ki > 0 and not (past_knee and pushes_out) and not at_limit:
            sd, sdd = e0, e1
        else:
            sd = sdd = 0.0
        v1 = sign * (kp * e1 + ki * sd + kd * e2)
        v2 = sign * (kp * e2 + ki * sdd + kd * e3)
        s0, s1, s2 = saturate(vv)
        return s0, s1 * v1, s2 * v1 * v1 + s1 * v2, sd

    def mix(u1, u2, u3, u4):
        w2 = [(u1 + u4) / 4 + u3 / 2, (u1 + u4) / 4 - u3 / 2, (u1 - u4) / 4 + u2 / 2, (u1 - u4) / 4 - u2 / 2]
        if all(0.0 <= x <= 1.0 for x in w2):
            return [sqrt(x) for x in w2]
        sp = max(abs(u2), abs(u3))
        if sp > 1:
            u2, u3 = u2 / sp, u3 / sp
        m = max(abs(u2), abs(u3)) / 2
        t = min(max(u1 / 4, m), 1 - m)
        base = [t + u3 / 2, t - u3 / 2, t + u2 / 2, t - u2 / 2]
        yaw = [u4 / 4, u4 / 4, -u4 / 4, -u4 / 4]
        lam = 1.0
        for b_, y_ in zip(base, yaw):
            if y_ > 0:
                lam = min(lam, (1 - b_) / y_)
            elif y_ < 0:
                lam = min(lam, b_ / -y_)
        lam = min(max(lam, 0.0), 1.0)
        return [sqrt(min(max(b_ + lam * y_, 0.0), 1.0)) for b_, y_ in zip(base, yaw)]

    def field(x, thrust, tx, ty, tz, m_tot):
        sf, cf = sin(x[6]), cos(x[6])
        st, cth = sin(x[7]), cos(x[7])
        sp, cp = sin(x[8]), cos(x[8])
        a = thrust / m_tot
        p, q, r = x[9], x[10], x[11]
        phi_dot = cth * p + st * r
        psi_dot = (-st * p + cth * r) / cf
        return [
            x[3], x[4], x[5],
            (st * cp + sf * cth * sp) * a, (st * sp - sf * cth * cp) * a, cf * cth * a - g,
            phi_dot, q - sf * psi_dot, psi_dot,
            (tx - (q * izz * r - r * iyy * q)) / ixx,
            (ty - (r * ixx * p - p * izz * r)) / iyy,
            (tz - (p * iyy * q - q * ixx * p)) / izz,
        ]

    def rest(x):
        return [x[0], x[1], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, x[8], 0.0, 0.0, 0.0]

    event_step = int(round(EVENT_TIME / DT))
    for n in range(steps):
        t = n * DT
        if n == event_step:
            mass = v.mass + PAYLOAD
        rx, ry, rz, rpsi = xi
        # --- controller ---
        phi, theta, psi = s[6], s[7], s[8]
        sf, cf = sin(phi), cos(phi)
        st, cth = sin(theta), cos(theta)
        p, q, rr = s[9], s[10], s[11]
        phi_dot = cth * p + st * rr
        psi_dot = (-st * p + cth * rr) / cf
        theta_dot = q - sf * psi_dot
        e1 = s[2] - rz[0]
        a2 = rz[1] - k1 * e1
        e2 = s[5] - a2
        a2_dot = rz[2] - k1 * (s[5] - rz[1])
        spsi, cpsi = sin(psi), cos(psi)
        dx, dy = s[0] - rx[0], s[1] - ry[0]
        ex, ey = cpsi * dx + spsi * dy, -spsi * dx + cpsi * dy
        dvx, dvy = s[3] - rx[1], s[4] - ry[1]
        evx, evy = cpsi * dvx + spsi * dvy, -spsi * dvx + cpsi * dvy
        ax, ay = cpsi * rx[2] + spsi * ry[2], -spsi * rx[2] + cpsi * ry[2]
        jx, jy = cpsi * rx[3] + spsi * ry[3], -spsi * rx[3] + cpsi * ry[3]
        pd0, pd1, pd2, sdx = axis(ex, evx, g * theta - ax, g * theta_dot - jx, sx, -1.0)
        rd0, rd1, rd2, sdy = axis(ey, evy, -g * phi - ay, -g * phi_dot - jy, sy, 1.0)
        e5 = phi - rd0
        a6 = rd1 - k5 * e5
        e6 = phi_dot - a6
        a6_dot = rd2 - k5 * (phi_dot - rd1)
        e9 = theta - pd0
        a10 = pd1 - k9 * e9
        e10 = theta_dot - a10
        a10_dot = pd2 - k9 * (theta_dot - pd1)
        e11 = (psi - rpsi[0] + math.pi) % (2 * math.pi) - math.pi
        a12 = rpsi[1] - k11 * e11
        e12 = psi_dot - a12
        a12_dot = rpsi[2] - k11 * (psi_dot - rpsi[1])
        u = []
        models = []
        for known, e, kk, ep, thi, spn in (
            (g + a2_dot, e2, k2, eps[0], th[0], span[0]),
            (a6_dot, e6, k6, eps[1], th[1], span[1]),
            (a10_dot, e10, k10, eps[2], th[2], span[2]),
            (a12_dot, e12, k12, eps[3], th[3], span[3]),
        ):
            model = known / thi
            h = spn * abs(model)
            u.append(model - kk * e / thi - h * h / (4 * ep) * e / thi)
            models.append(model)
        w = mix(*u)
        if not land.update(s[2], s[5], rz[0], rz[1]):
            for i, e in enumerate((e2, e6, e10, e12)):
                th[i] = min(max(th[i] + DT * (gamma[i] * models[i] * e), lo[i]), hi[i])
            lim = ilim / ki
            sx = min(max(sx + DT * sdx, -lim), lim)
            sy = min(max(sy + DT * sdy, -lim), lim)
        zs[n], th1[n] = s[2], th[0]
        # --- plant ---
        a, b, c, dd = (min(max(x, 0.0), 1.0) ** 2 for x in w)
        thrust = ct * (a + b + c + dd)
        tx, ty, tz = arm * ct * (c - dd), arm * ct * (a - b), cq * (a + b - c - dd)
        if s[2] <= 0 and s[5] <= 0 and thrust <= mass * g:
            s = rest(s)
        else:
            f1 = field(s, thrust, tx, ty, tz, mass)
            f2 = field([x + 0.5 * DT * y for x, y in zip(s, f1)], thrust, tx, ty, tz, mass)
            f3 = field([x + 0.5 * DT * y for x, y in zip(s, f2)], thrust, tx, ty, tz, mass)
            f4 = field([x + DT * y for x, y in zip(s, f3)], thrust, tx, ty, tz, mass)
            s = [x + DT / 6 * (y1 + 2 * y2 + 2 * y3 + y4) for x, y1, y2, y3, y4 in zip(s, f1, f2, f3, f4)]
            if s[2] < 0:
                s = rest(s)
        # --- reference: four prefilters ---
        for ch, (r0, r1) in enumerate(((0.0, 0.0), (0.0, 0.0), (z_setpoint(t, True), z_setpoint(t + DT, False)), (0.0, 0.0))):
            x_old = xi[ch]
            slope = (r1 - r0) / DT
            xi[ch] = [sum(pr[j] * x_old[j] for j in range(8)) + gu[i] * r0 + gv[i] * slope for i, pr in enumerate(phi_m)]
    return np.array(zs), np.array(th1)


# --------------------------------------------------------------------------------------------


def best_of(fn, repeat: int):
    times = []
    out = None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), min(times), out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=30.0, help="flight duration (s), default 30")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each version (median reported)")
    args = ap.parse_args()
    if args.duration <= EVENT_TIME:
        ap.error(f"--duration must exceed the payload time {EVENT_TIME} s")
    steps = int(round(args.duration / DT))
    sc = scenarios.get("paper-simulation", duration=args.duration)

    # The same trajectory first.
    ref = quadarc.simulate(sc)
    z_q = ref.state[:, 2]
    th_q = ref.theta_hat[:, 0]
    print(f"flight: paper-simulation, {args.duration:g} s at 1 kHz ({steps} closed-loop steps)")
    print("same trajectory as quadarc (max |difference| over the flight):")
    ok = True
    results = {}
    for name, fn in (("numpy", fly_numpy), ("floats", fly_floats)):
        t_med, t_min, (z, th1) = best_of(lambda fn=fn: fn(args.duration), 1)
        dz = float(np.max(np.abs(z - z_q)))
        dth = float(np.max(np.abs(th1 - th_q)))
        good = dz <= Z_TOL and dth <= THETA_TOL
        ok &= good
        print(f"  {name:7s} z {dz:.2e} m, theta1_hat {dth:.2e}  (tolerance {Z_TOL:g} m, {THETA_TOL:g})  {'ok' if good else 'MISMATCH'}")
        results[name] = t_med
    if not ok:
        print("the Python versions do not fly the same flight; timings would compare different work", file=sys.stderr)
        return 1

    print(f"\nwall-clock, median of {args.repeat} runs (one core):")
    rows = []
    for name, fn in (("numpy", lambda: fly_numpy(args.duration)), ("floats", lambda: fly_floats(args.duration))):
        t_med, t_min, _ = best_of(fn, args.repeat)
        rows.append((f"Python, {name} per step", t_med))
    t_q, _, _ = best_of(lambda: quadarc.simulate(sc, log=False), max(args.repeat, 5))
    t_ql, _, _ = best_of(lambda: quadarc.simulate(sc, log=True), max(args.repeat, 5))
    rows.append(("quadarc.simulate, no log", t_q))
    rows.append(("quadarc.simulate, full log", t_ql))

    # Stepping quadarc from Python: the controller alone, and controller + plant.
    v = quadarc.Vehicle.qball2()
    ctrl = quadarc.ArcController(v)
    s_hover = np.zeros(12)
    s_hover[2] = 1.0
    r_hold = np.zeros((4, 4))
    r_hold[2, 0] = 1.0
    n_calls = 100_000
    for _ in range(1000):
        ctrl.step(s_hover, r_hold, DT)

    def calls():
        for _ in range(n_calls):
            ctrl.step(s_hover, r_hold, DT)

    t_call = best_of(calls, 5)[0] / n_calls
    plant = quadarc.Plant(v, substeps=1)

    def python_loop():
        c = quadarc.ArcController(v)
        s = np.zeros(12)
        s[2] = 1.0
        for _ in range(steps):
            w = c.step(s, r_hold, DT)
            s = plant.step(s, w, DT)

    t_loop, _, _ = best_of(python_loop, args.repeat)
    rows.append(("Python loop of ArcController.step + Plant.step", t_loop))

    print(f"  {'version':48s} {'time (s)':>9s} {'steps/s':>12s} {'vs quadarc':>11s}")
    for name, t in rows:
        print(f"  {name:48s} {t:9.3f} {steps / t:12,.0f} {t / t_q:10.1f}x")
    print(f"\nratios: numpy / quadarc = {rows[0][1] / t_q:,.0f}, floats / quadarc = {rows[1][1] / t_q:,.0f}, "
          f"numpy / floats = {rows[0][1] / rows[1][1]:.1f}")
    print(f"one quadarc.ArcController.step from Python (state (12,), reference (4, 4) numpy arrays): "
          f"{t_call * 1e6:.2f} us a call (median of 5 x {n_calls:,} calls)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Truth tests of quadarc.Plant: against an independent integrator, closed forms, the
linear design model of the paper, and the input-validation contract.

Model: docs/derivation.md §§1-3 (paper eqs. 2-5, 9-12); the numpy oracle is
tests/reference_model.py. State s = [x, y, z, vx, vy, vz, phi, theta, psi, p, q, r].
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import quadarc
import reference_model as rm

G = 9.81
DT = 1e-3  # the plant's nominal step (note §9: RK4 with h = 1 ms)

# Paper Section IV / note §1.
QBALL2 = rm.QBALL2
# An asymmetric vehicle with products of inertia (symmetric positive definite), so that the
# gyroscopic term w x I w does not vanish for a spin about a body axis.
ASYM_INERTIA = np.array([[0.2, 0.01, -0.005], [0.01, 0.3, 0.008], [-0.005, 0.008, 0.4]])
ASYM = rm.Params(mass=1.73, inertia=ASYM_INERTIA, ct=12.0, cq=0.4, arm=0.2, g=G)

# The paper's payload step is +0.4 kg (Section III.C); the offset makes its weight moment and
# its products of inertia nonzero about every axis.
PAYLOAD_MASS = 0.4
PAYLOAD_OFFSET = (0.05, -0.03, -0.1)

HOVER_W = np.sqrt(QBALL2.mass * G / (4 * QBALL2.ct))  # note §1: mg/(4 cT) = 0.3535 -> 0.5946


def qball2():
    return quadarc.Vehicle.qball2()


def asym_vehicle():
    return quadarc.Vehicle(mass=1.73, inertia=ASYM_INERTIA, ct=12.0, cq=0.4, arm=0.2, g=G)


def hover_w(vehicle):
    """hover_command as the (4,) command (it may be given as one value for all four rotors)."""
    return np.full(4, quadarc.hover_command(vehicle), dtype=float)


def state(x=0.0, y=0.0, z=0.0, v=(0.0, 0.0, 0.0), att=(0.0, 0.0, 0.0), rates=(0.0, 0.0, 0.0)):
    return np.array([x, y, z, *v, *att, *rates], dtype=float)


# ============================================================================ RK4 vs DOP853


def command_schedule(seed, t_end_ms=2000, tick_ms=2, spread=0.05):
    """Random piecewise-constant rotor commands around hover.

    Returns (bounds_ms, cmds): cmds[k] is held on [bounds_ms[k], bounds_ms[k+1]). Holds are
    50-200 ms and multiples of 2 ms, so on both the 1 ms and the 2 ms grid every command
    change falls on a step boundary (the last hold is cut at t_end_ms).
    """
    rng = np.random.default_rng(seed)
    bounds = [0]
    while bounds[-1] < t_end_ms:
        bounds.append(bounds[-1] + tick_ms * int(rng.integers(25, 101)))
    bounds[-1] = t_end_ms
    cmds = HOVER_W + rng.uniform(-spread, spread, size=(len(bounds) - 1, 4))
    return np.array(bounds), cmds


def commands_on_grid(bounds_ms, cmds, dt_ms, t_end_ms=2000):
    """The command row held during each step [k dt, (k+1) dt)."""
    t_ms = np.arange(0, t_end_ms, dt_ms)
    return cmds[np.searchsorted(bounds_ms, t_ms, side="right") - 1]


def dop853_truth(s0, bounds_ms, cmds, t_event_ms, before, after, t_end_ms=2000):
    """The reference derivative integrated by DOP853, sampled on the 1 ms grid.

    The integration is restarted at every command change and at the payload event, so the
    integrator never steps across a discontinuity of the vector field.
    """
    events = sorted(set(bounds_ms.tolist()) | {t_event_ms, t_end_ms})
    out = [np.asarray(s0, dtype=float)]
    s = out[0]
    for a, b in zip(events[:-1], events[1:]):
        w = cmds[np.searchsorted(bounds_ms, a, side="right") - 1]
        prm = after if a >= t_event_ms else before
        sol = solve_ivp(
            lambda t, y: rm.derivative(prm, y, w),
            (a / 1000.0, b / 1000.0),
            s,
            method="DOP853",
            rtol=1e-12,
            atol=1e-13,
            t_eval=np.arange(a, b + 1) / 1000.0,
        )
        assert sol.success, sol.message
        out.extend(sol.y.T[1:])
        s = sol.y[:, -1]
    return np.array(out)


def plant_run(vehicle, s0, w_grid, dt, n_before, payload):
    """simulate the first n_before steps, attach the payload, simulate the rest."""
    plant = quadarc.Plant(vehicle, ground=False)
    first = plant.simulate(s0, w_grid[:n_before], dt)
    plant.attach(payload)
    second = plant.simulate(first[-1], w_grid[n_before:], dt)
    assert first.shape == (n_before + 1, 12)
    assert second.shape == (len(w_grid) - n_before + 1, 12)
    np.testing.assert_array_equal(second[0], first[-1])
    return np.vstack([first, second[1:]])


def trajectory_errors(s0, seed):
    """Largest (position, attitude) error of the plant against DOP853, at dt = 1 ms and 2 ms."""
    bounds, cmds = command_schedule(seed)
    payload = quadarc.Payload(PAYLOAD_MASS, offset=PAYLOAD_OFFSET)
    loaded = QBALL2.with_payload(PAYLOAD_MASS, PAYLOAD_OFFSET)
    truth = dop853_truth(s0, bounds, cmds, 1000, QBALL2, loaded)
    errors = {}
    for dt_ms in (1, 2):
        w_grid = commands_on_grid(bounds, cmds, dt_ms)
        sim = plant_run(qball2(), s0, w_grid, dt_ms / 1000.0, 1000 // dt_ms, payload)
        diff = np.abs(sim - truth[::dt_ms])
        errors[dt_ms] = (diff[:, 0:3].max(), diff[:, 6:9].max())
    return errors, truth


# Airborne start with small nonzero velocities, angles and rates (z = 5 m, ground off).
GENTLE_START = state(
    0.3, -0.2, 5.0, v=(0.1, -0.05, 0.08), att=(0.05, -0.04, 0.1), rates=(0.2, -0.15, 0.1)
)


@pytest.mark.parametrize("seed", [0, 1])
def test_rk4_matches_dop853_with_payload_event(seed):
    errors, truth = trajectory_errors(GENTLE_START, seed)
    # The vehicle stays in the domain: airborne, well away from the phi = 90 deg singularity.
    assert truth[:, 2].min() > 1.0
    assert np.abs(truth[:, 6:8]).max() < 1.2
    pos_err, att_err = errors[1]
    assert pos_err < 1e-9, pos_err
    assert att_err < 1e-9, att_err


@pytest.mark.parametrize("seed", [0, 1])
def test_rk4_error_is_fourth_order(seed):
    # Classic RK4 has global error O(dt^4): doubling dt multiplies it by 2^4 = 16.
    #
    # The gentle start above cannot show this: there the RK4 error at 1 ms is ~1e-13, below
    # the DOP853 reference's own error at rtol = 1e-12 (~1e-11 in position), so the ratio
    # would measure the reference. Here the same kind of schedule is flown from a fast spin
    # (r = 20 rad/s with some nutation), which makes the RK4 truncation error ~1e-8 m, three
    # orders of magnitude above the reference error, while phi and theta stay small.
    spin_start = state(
        0.3, -0.2, 5.0, v=(0.1, -0.05, 0.08), att=(0.05, -0.04, 0.1), rates=(1.0, -0.8, 20.0)
    )
    errors, _ = trajectory_errors(spin_start, seed)
    for which, e1, e2 in zip(("position", "attitude"), errors[1], errors[2]):
        assert e1 > 1e-10, f"{which}: RK4 error {e1} too small to measure an order"
        ratio = e2 / e1
        assert 12.0 <= ratio <= 20.0, f"{which}: error ratio 2 ms / 1 ms = {ratio}"


def test_substeps_split_the_step():
    # step() with substeps = k is k RK4 steps of dt/k (contract).
    s0 = state(0.1, 0.2, 3.0, v=(0.3, -0.2, 0.1), att=(0.2, -0.1, 0.5), rates=(0.5, -0.4, 0.8))
    w = np.array([0.62, 0.57, 0.6, 0.55])
    fine = quadarc.Plant(qball2(), ground=False)
    s = s0
    for _ in range(4):
        s = fine.step(s, w, 0.5e-3)
    coarse = quadarc.Plant(qball2(), substeps=4, ground=False).step(s0, w, 2e-3)
    np.testing.assert_allclose(coarse, s, rtol=0, atol=1e-14)
    # And one substep is the reference RK4 step.
    np.testing.assert_allclose(
        fine.step(s0, w, DT), rm.rk4_step(QBALL2, s0, w, DT), rtol=0, atol=1e-14
    )


def test_simulate_is_repeated_step():
    rng = np.random.default_rng(7)
    w_seq = HOVER_W + rng.uniform(-0.05, 0.05, size=(50, 4))
    s0 = GENTLE_START
    plant = quadarc.Plant(qball2(), ground=False)
    traj = plant.simulate(s0, w_seq, DT)
    assert traj.shape == (51, 12) and traj.dtype == np.float64
    np.testing.assert_array_equal(traj[0], s0)
    s = s0
    for k, w in enumerate(w_seq):
        s = plant.step(s, w, DT)
        np.testing.assert_allclose(traj[k + 1], s, rtol=0, atol=1e-13)


# ============================================================================ closed forms


@pytest.mark.parametrize("with_payload", [False, True])
def test_hover_stays_put(with_payload):
    # Level, at rest, thrust = weight: every derivative is zero, so the state must not move.
    plant = quadarc.Plant(qball2(), ground=False)
    if with_payload:
        # An on-axis payload below the CoM adds weight but, level, no moment
        # (r_p x (0, 0, -m_p g) = 0 for r_p on the z axis); hover then needs
        # w^2 = (m + m_p) g / (4 cT).
        plant.attach(quadarc.Payload(PAYLOAD_MASS, offset=(0.0, 0.0, -0.1)))
        w = np.full(4, np.sqrt((QBALL2.mass + PAYLOAD_MASS) * G / (4 * QBALL2.ct)))
    else:
        w = hover_w(qball2())
    s0 = state(1.0, -2.0, 5.0, att=(0.0, 0.0, 0.3))
    traj = plant.simulate(s0, np.tile(w, (1000, 1)), DT)
    np.testing.assert_allclose(traj - s0, 0.0, rtol=0, atol=1e-12)


def test_hover_command_value():
    w = hover_w(qball2())
    # Note §1: w_i^2 = m g / (4 cT) = 0.3535, PWM 0.5946.
    np.testing.assert_allclose(w, np.sqrt(1.73 * 9.81 / 48.0), rtol=1e-15)
    np.testing.assert_allclose(w, 0.5946, atol=1e-4)


def test_free_fall_is_a_parabola():
    # w = 0: no thrust, no torque, so r'' = -g e3 and omega stays 0 (attitude frozen).
    # The trajectory is a quadratic in t, which RK4 integrates exactly (up to round-off).
    # ground=False, so the vehicle falls through z = 0.
    z0, v0 = 1.0, np.array([0.4, -0.3, 0.2])
    s0 = state(0.5, -0.5, z0, v=v0, att=(0.2, -0.1, 0.7))
    n = 1000
    traj = quadarc.Plant(qball2(), ground=False).simulate(s0, np.zeros((n, 4)), DT)
    t = np.arange(n + 1) * DT
    np.testing.assert_allclose(traj[:, 2], z0 + v0[2] * t - 0.5 * G * t**2, rtol=0, atol=1e-9)
    np.testing.assert_allclose(traj[:, 5], v0[2] - G * t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(traj[:, 0], 0.5 + v0[0] * t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(traj[:, 1], -0.5 + v0[1] * t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(traj[:, 3:5] - v0[:2], 0.0, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(traj[:, 6:12], np.tile(s0[6:12], (n + 1, 1)))
    assert traj[-1, 2] < 0.0  # no floor


def test_pure_yaw_torque_spins_up_linearly():
    # w1 = w2 = a, w3 = w4 = b with a^2 = h + delta, b^2 = h - delta, h = m g / (4 cT):
    #   F     = cT (2a^2 + 2b^2) = 4 cT h = m g        -> hovers
    #   tau_x = d cT (w3^2 - w4^2) = 0, tau_y = d cT (w1^2 - w2^2) = 0
    #   tau_z = cQ (2a^2 - 2b^2) = 4 cQ delta          -> r' = 4 cQ delta / Izz
    # With omega = r e3 and diagonal I, omega x I omega = 0, and phi = theta = 0 gives
    # psi' = r, so r(t) = r' t and psi(t) = psi0 + r' t^2 / 2, exactly integrated by RK4.
    h, delta = QBALL2.mass * G / (4 * QBALL2.ct), 0.05
    a, b = np.sqrt(h + delta), np.sqrt(h - delta)
    r_dot = QBALL2.cq * (2 * a**2 - 2 * b**2) / 0.4  # = 0.2 rad/s^2
    s0 = state(0.0, 0.0, 5.0, att=(0.0, 0.0, 0.1))
    n = 1000
    traj = quadarc.Plant(qball2(), ground=False).simulate(s0, np.tile([a, a, b, b], (n, 1)), DT)
    t = np.arange(n + 1) * DT
    np.testing.assert_allclose(traj[:, 11], r_dot * t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(traj[:, 8], 0.1 + 0.5 * r_dot * t**2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(traj[:, 9:11], 0.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(traj[:, 6:8], 0.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(traj[:, 0:6] - s0[0:6], 0.0, rtol=0, atol=1e-11)


def test_torque_free_rotation_conserves_momentum_and_energy():
    # Equal commands give tau = 0 (the thrust only moves the CoM). Then, for any inertia,
    # d/dt (I omega) = -omega x I omega in {B}: |I omega| and (1/2) omega^T I omega are
    # conserved, and so is the inertial angular momentum R I omega (which ties the Euler
    # kinematics to the body dynamics). The asymmetric inertia makes omega wander.
    w0 = np.array([1.0, -0.7, 0.5])
    s0 = state(0.0, 0.0, 5.0, att=(0.1, -0.2, 0.3), rates=w0)
    n = 1000
    traj = quadarc.Plant(asym_vehicle(), ground=False).simulate(s0, np.full((n, 4), 0.6), DT)
    omegas = traj[:, 9:12]
    assert np.abs(omegas - w0).max() > 0.1  # the test is not trivial
    L0 = ASYM_INERTIA @ w0
    E0 = 0.5 * w0 @ L0
    L = omegas @ ASYM_INERTIA  # rows: (I omega)^T (I symmetric)
    E = 0.5 * np.einsum("ij,ij->i", omegas, L)
    np.testing.assert_allclose(np.linalg.norm(L, axis=1), np.linalg.norm(L0), rtol=1e-9)
    np.testing.assert_allclose(E, E0, rtol=1e-9)
    L_inertial = np.array([rm.rotation(*row[6:9]) @ ASYM_INERTIA @ row[9:12] for row in traj])
    L_inertial0 = rm.rotation(*s0[6:9]) @ L0
    np.testing.assert_allclose(
        L_inertial - L_inertial0, 0.0, rtol=0, atol=1e-9 * np.linalg.norm(L0)
    )


# ============================================================================ ground


@pytest.mark.parametrize(
    "w",
    [
        [0.5, 0.5, 0.5, 0.5],  # F = 4 * 12 * 0.25 = 12 N < m g = 16.97 N
        [0.5, 0.3, 0.55, 0.2],  # F = 8.19 N < m g, with unbalanced torques
    ],
)
def test_ground_holds_a_vehicle_with_too_little_thrust(w):
    # Contract: z <= 0, vz <= 0 and F <= M g -> stays put (z = 0, v = 0, phi = theta = 0,
    # rates 0, psi kept). Exactly at rest, not approximately.
    s0 = state(1.0, -2.0, 0.0, att=(0.0, 0.0, 0.3))
    traj = quadarc.Plant(qball2()).simulate(s0, np.tile(w, (500, 1)), DT)
    np.testing.assert_array_equal(traj, np.tile(s0, (501, 1)))
    np.testing.assert_array_equal(quadarc.Plant(qball2()).step(s0, w, DT), s0)


def test_ground_holds_the_payload_weight():
    # Thrust F = (m + m_p/2) g: enough to lift the bare vehicle, not the loaded one. The
    # ground compares F with M g, M = m + m_p, so the loaded vehicle stays put. A yaw torque
    # (w1 = w2 > w3 = w4) makes "held" differ from "flown for a step, then touched down",
    # which would turn psi a little.
    plant = quadarc.Plant(qball2())
    plant.attach(quadarc.Payload(PAYLOAD_MASS, offset=(0.0, 0.0, -0.1)))
    s0 = state(0.0, 0.0, 0.0, att=(0.0, 0.0, -1.0))
    h = (QBALL2.mass + PAYLOAD_MASS / 2) * G / (4 * QBALL2.ct)
    w = np.sqrt([h + 0.05, h + 0.05, h - 0.05, h - 0.05])
    traj = plant.simulate(s0, np.tile(w, (200, 1)), DT)
    np.testing.assert_array_equal(traj, np.tile(s0, (201, 1)))


def test_thrust_above_weight_leaves_the_floor():
    # w = 0.65: F = 4 * 12 * 0.65^2 = 20.28 N > m g = 16.97 N. Level with equal commands the
    # motion is purely vertical with constant a = F/m - g, so z = a t^2 / 2 (RK4 is exact).
    w = 0.65
    a = 4 * QBALL2.ct * w**2 / QBALL2.mass - G
    s0 = state(0.0, 0.0, 0.0, att=(0.0, 0.0, 0.2))
    n = 300
    traj = quadarc.Plant(qball2()).simulate(s0, np.full((n, 4), w), DT)
    t = np.arange(n + 1) * DT
    assert traj[1, 2] > 0.0 and traj[1, 5] > 0.0
    np.testing.assert_allclose(traj[:, 2], 0.5 * a * t**2, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(traj[:, 5], a * t, rtol=1e-9, atol=1e-15)


def test_touchdown_zeroes_the_velocity():
    # Falling with w = 0 and omega = 0 (so the attitude, psi included, is frozen in the air):
    # while z > 0 the motion is free fall; the first step that would end below z = 0 ends
    # at touchdown (z = 0, v = 0, phi = theta = 0, rates = 0, psi kept); after that the
    # vehicle is held (z <= 0, vz <= 0, F = 0 <= M g).
    z0, vz0 = 0.05, -2.0
    s0 = state(0.2, 0.1, z0, v=(0.5, -0.3, vz0), att=(0.1, -0.05, 0.4))
    n = 100
    traj = quadarc.Plant(qball2()).simulate(s0, np.zeros((n, 4)), DT)
    t = np.arange(n + 1) * DT
    z_free = z0 + vz0 * t - 0.5 * G * t**2
    k = int(np.argmax(z_free < 0))  # first step whose end lies below the floor (k = 24)
    assert 0 < k < n
    np.testing.assert_allclose(traj[:k, 2], z_free[:k], rtol=0, atol=1e-12)
    landed = traj[k:]
    np.testing.assert_array_equal(landed[:, 2:8], 0.0)  # z, v, phi, theta
    np.testing.assert_array_equal(landed[:, 9:12], 0.0)  # rates
    np.testing.assert_array_equal(landed[:, 8], 0.4)  # psi kept
    # x, y at touchdown are within one step of where the vehicle was; then they stay.
    assert np.all(np.abs(landed[0, 0:2] - traj[k - 1, 0:2]) <= np.abs(s0[3:5]) * DT + 1e-15)
    np.testing.assert_array_equal(landed[:, 0:2], np.tile(landed[0, 0:2], (len(landed), 1)))


def test_touchdown_while_tumbling_zeroes_attitude_and_rates():
    s0 = state(0.0, 0.0, 0.01, v=(0.2, 0.1, -1.5), att=(0.3, -0.2, 0.4), rates=(1.0, -2.0, 0.5))
    s1 = quadarc.Plant(qball2()).step(s0, np.zeros(4), 0.02)  # ends well below the floor
    np.testing.assert_array_equal(s1[2:8], 0.0)
    np.testing.assert_array_equal(s1[9:12], 0.0)
    assert np.all(np.isfinite(s1))


def test_ground_false_has_no_floor():
    s0 = state(0.0, 0.0, 0.0, att=(0.0, 0.0, 0.3))
    traj = quadarc.Plant(qball2(), ground=False).simulate(s0, np.full((100, 4), 0.5), DT)
    a = 4 * QBALL2.ct * 0.25 / QBALL2.mass - G  # < 0: it sinks
    t = np.arange(101) * DT
    np.testing.assert_allclose(traj[:, 2], 0.5 * a * t**2, rtol=1e-9)


# ============================================================================ payload


def printed_rotation(phi, theta, psi):
    """Eq. (2) of the paper as printed (multiplied out), typed in independently."""
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    return np.array(
        [
            [ct * cp - sf * st * sp, -cf * sp, st * cp + sf * ct * sp],
            [ct * sp + sf * st * cp, cf * cp, st * sp - sf * ct * cp],
            [-cf * st, sf, cf * ct],
        ]
    )


@pytest.mark.parametrize("w", [[HOVER_W] * 4, [0.62, 0.55, 0.6, 0.58]])
def test_payload_weight_moment(w):
    # With omega = 0 the gyroscopic term vanishes, so
    #   I_tot omega'_with - I omega'_without = tau_rotor + tau_p - tau_rotor = tau_p,
    #   tau_p = r_p x R^T (-m_p g e3)                       (contract / note §2)
    # and the translation sees the total mass: v' = R e3 F / (m + m_p) - g e3.
    att = (0.3, -0.25, 0.8)
    r_p = np.array(PAYLOAD_OFFSET)
    s0 = state(0.0, 0.0, 5.0, v=(0.2, 0.1, -0.1), att=att)
    plant = quadarc.Plant(qball2(), ground=False)
    d_without = plant.derivative(s0, w)
    plant.attach(quadarc.Payload(PAYLOAD_MASS, offset=PAYLOAD_OFFSET))
    d_with = plant.derivative(s0, w)

    R = printed_rotation(*att)
    tau_p = np.cross(r_p, R.T @ np.array([0.0, 0.0, -PAYLOAD_MASS * G]))
    I = np.diag([0.3, 0.3, 0.4])
    I_tot = I + PAYLOAD_MASS * (r_p @ r_p * np.eye(3) - np.outer(r_p, r_p))
    np.testing.assert_allclose(
        I_tot @ d_with[9:12] - I @ d_without[9:12], tau_p, rtol=1e-12, atol=1e-14
    )

    F = QBALL2.ct * np.sum(np.square(w))
    acc = R[:, 2] * F / (QBALL2.mass + PAYLOAD_MASS) - [0.0, 0.0, G]
    np.testing.assert_allclose(d_with[3:6], acc, rtol=1e-13, atol=1e-14)
    # Position and Euler-angle rates do not depend on the payload.
    np.testing.assert_array_equal(d_with[0:3], d_without[0:3])
    np.testing.assert_allclose(d_with[6:9], d_without[6:9], rtol=0, atol=1e-15)


def test_payload_weight_moment_signs():
    # Level, a payload on the +x arm pulls the +x side down: tau = (d,0,0) x (0,0,-m_p g)
    # = (0, d m_p g, 0), q' > 0, and a positive theta lowers the +x axis (R e1 = (c, 0, -s)).
    # On the +y arm: tau = (0,d,0) x (0,0,-m_p g) = (-d m_p g, 0, 0), p' < 0, and a negative
    # phi lowers the +y axis (R e2 = (0, c, s)).
    s0 = state(0.0, 0.0, 5.0)
    w = np.full(4, HOVER_W)
    for offset, axis, sign in [((0.1, 0, 0), 10, +1), ((0, 0.1, 0), 9, -1)]:
        plant = quadarc.Plant(qball2(), ground=False)
        plant.attach(quadarc.Payload(0.2, offset=offset))
        d = plant.derivative(s0, w)
        I_tot_axis = 0.3 + 0.2 * 0.1**2  # I + m_p (|r|^2 - r_i^2) about the tilting axis
        np.testing.assert_allclose(d[axis], sign * 0.1 * 0.2 * G / I_tot_axis, rtol=1e-13)
        others = [i for i in (9, 10, 11) if i != axis]
        np.testing.assert_allclose(d[others], 0.0, atol=1e-15)


def test_attach_and_release():
    plant = quadarc.Plant(qball2(), ground=False)
    assert plant.payload is None
    s0 = state(0.0, 0.0, 5.0, v=(0.1, 0.0, 0.0), att=(0.1, 0.2, 0.3), rates=(0.3, -0.2, 0.1))
    w = [0.6, 0.58, 0.61, 0.57]
    bare = plant.derivative(s0, w)
    plant.attach(quadarc.Payload(PAYLOAD_MASS, offset=PAYLOAD_OFFSET))
    assert plant.payload is not None
    loaded = plant.derivative(s0, w)
    assert not np.array_equal(bare, loaded)
    plant.release()
    assert plant.payload is None
    np.testing.assert_array_equal(plant.derivative(s0, w), bare)


# ============================================================================ vs reference


def random_cases(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        s = np.concatenate(
            [
                rng.uniform(-10, 10, 2),
                rng.uniform(0.5, 20, 1),  # airborne
                rng.uniform(-10, 10, 3),
                rng.uniform(-1.3, 1.3, 2),  # |phi| < 75 deg
                rng.uniform(-np.pi, np.pi, 1),
                rng.uniform(-5, 5, 3),
            ]
        )
        w = rng.uniform(0.0, 1.0, 4)
        if rng.random() < 0.5:
            payload = None
        else:
            payload = (rng.uniform(0.05, 1.0), tuple(rng.uniform(-0.15, 0.15, 3)))
        yield s, w, payload


@pytest.mark.parametrize("which", ["qball2", "asym"])
def test_derivative_matches_reference(which):
    vehicle, prm = (qball2(), QBALL2) if which == "qball2" else (asym_vehicle(), ASYM)
    worst = 0.0
    for s, w, payload in random_cases(200, seed=11 if which == "qball2" else 12):
        plant = quadarc.Plant(vehicle, ground=False)
        ref_prm = prm
        if payload is not None:
            plant.attach(quadarc.Payload(payload[0], offset=payload[1]))
            ref_prm = prm.with_payload(*payload)
        d = plant.derivative(s, w)
        assert d.shape == (12,) and d.dtype == np.float64
        expected = rm.derivative(ref_prm, s, w)
        # "relative" is against the size of the terms in each component
        # (reference_model.derivative_scale), not only the result, which may cancel.
        err = rm.relative_error(d, expected, rm.derivative_scale(ref_prm, s, w))
        worst = max(worst, err)
    assert worst < 1e-12, worst


def test_vehicle_parameters():
    v = qball2()
    # Paper Section IV.
    assert (v.mass, v.ct, v.cq, v.arm, v.g) == (1.73, 12.0, 0.4, 0.2, 9.81)
    assert isinstance(v.inertia, np.ndarray) and v.inertia.dtype == np.float64
    np.testing.assert_array_equal(v.inertia, np.diag([0.3, 0.3, 0.4]))
    u = asym_vehicle()
    np.testing.assert_array_equal(u.inertia, ASYM_INERTIA)


def test_vehicle_attributes_are_read_only():
    v = qball2()
    for name in ("mass", "inertia", "ct", "cq", "arm", "g"):
        with pytest.raises(AttributeError):
            setattr(v, name, 1.0)
    # Writing into the returned inertia array must not change the vehicle
    # (whether it is a copy or a read-only view).
    try:
        v.inertia[0, 0] = 99.0
    except ValueError:
        pass
    np.testing.assert_array_equal(v.inertia, np.diag([0.3, 0.3, 0.4]))


# ============================================================================ linearisation


# Plant index of each entry of the paper's state X (eq. 1): [z, zd, y, yd, phi, phid, x, xd,
# theta, thetad, psi, psid]. At hover the Euler rates equal the body rates to first order
# (W = I at phi = theta = 0, and dW^-1/d(angles) * omega = 0 at omega = 0), so the map
# plant -> paper is this permutation to first order.
PAPER_FROM_PLANT = [2, 5, 1, 4, 6, 9, 0, 3, 7, 10, 8, 11]


def design_model_eq13(prm):
    """A (12x12) and B (12x4, in w_i^2) of eq. (13) in the paper's ordering (note §3)."""
    g = prm.g
    A = np.zeros((12, 12))
    for i in (0, 2, 4, 6, 8, 10):  # x1' = x2, x3' = x4, x5' = x6, x7' = x8, x9' = x10, x11' = x12
        A[i, i + 1] = 1.0
    A[3, 4] = -g  # x4' = -g x5   (y'' = -g phi)
    A[7, 8] = g  # x8' =  g x9   (x'' =  g theta)
    Ixx, Iyy, Izz = np.diag(prm.inertia)
    theta = [prm.ct / prm.mass, prm.ct * prm.arm / Ixx, prm.ct * prm.arm / Iyy, prm.cq / Izz]
    M0 = np.array([[1, 1, 1, 1], [0, 0, 1, -1], [1, -1, 0, 0], [1, 1, -1, -1]], dtype=float)
    B_u = np.zeros((12, 4))
    for row, k in ((1, 0), (5, 1), (9, 2), (11, 3)):  # x2' = th1 u1, x6' = th2 u2, ...
        B_u[row, k] = theta[k]
    return A, B_u @ M0  # u = M0 w^2


def test_linearisation_at_hover_is_the_design_model():
    plant = quadarc.Plant(qball2(), ground=False)
    s_star = state(0.0, 0.0, 5.0)
    w_star = hover_w(qball2())
    f = plant.derivative

    # Central differences, error = truncation h^2/6 |f'''| + round-off ~ eps |terms| / h.
    # State: the largest third derivative is that of g sin(theta) (~ g), so truncation is
    # 1.6 h^2; the terms are at most ~ g, so round-off is ~ 2e-15 / h. h = 1e-5 gives
    # 1.6e-10 + 2e-10, well below 1e-8 (h = 1e-3 would already give 1.6e-6).
    h = 1e-5
    J_s = np.column_stack(
        [(f(s_star + h * e, w_star) - f(s_star - h * e, w_star)) / (2 * h) for e in np.eye(12)]
    )
    # Rotor inputs: the field is exactly linear in w_i^2 (no truncation error), so a larger
    # step only lowers round-off: h = 1e-3 keeps w^2 = 0.3535 +- 0.001 inside [0, 1].
    hw = 1e-3
    w2 = w_star**2
    J_w = np.column_stack(
        [
            (f(s_star, np.sqrt(w2 + hw * e)) - f(s_star, np.sqrt(w2 - hw * e))) / (2 * hw)
            for e in np.eye(4)
        ]
    )

    A, B = design_model_eq13(QBALL2)
    P = np.eye(12)[PAPER_FROM_PLANT]  # X = P s (to first order)
    np.testing.assert_allclose(P @ J_s @ P.T, A, rtol=0, atol=1e-8)
    np.testing.assert_allclose(P @ J_w, B, rtol=0, atol=1e-8)
    # The headline entries, by name (plant indices):
    assert abs(J_s[3, 7] - G) < 1e-8  # d xdd / d theta = g
    assert abs(J_s[4, 6] + G) < 1e-8  # d ydd / d phi = -g
    np.testing.assert_allclose(J_w[5], 12 / 1.73, atol=1e-8)  # d vz' / d w_i^2 = cT/m
    np.testing.assert_allclose(J_w[9], [0, 0, 8, -8], atol=1e-8)  # d p' / d w^2 = +-d cT/Ixx
    np.testing.assert_allclose(J_w[10], [8, -8, 0, 0], atol=1e-8)  # d q' / d w^2 = +-d cT/Iyy
    np.testing.assert_allclose(J_w[11], [1, 1, -1, -1], atol=1e-8)  # d r' / d w^2 = +-cQ/Izz


# ============================================================================ to_paper_state


def test_to_paper_state_ordering_level():
    # Level (phi = theta = 0): W = I, so the Euler rates are the body rates.
    s = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 0.0, 0.0, 0.7, 0.1, 0.2, 0.3])
    expected = [3.0, 6.0, 2.0, 5.0, 0.0, 0.1, 1.0, 4.0, 0.0, 0.2, 0.7, 0.3]
    np.testing.assert_allclose(quadarc.to_paper_state(s), expected, rtol=0, atol=1e-15)


def test_to_paper_state_euler_rates_tilted():
    s = state(1.0, 2.0, 3.0, v=(4.0, 5.0, 6.0), att=(0.4, -0.6, 1.1), rates=(0.7, -0.3, 1.2))
    X = quadarc.to_paper_state(s)
    assert X.shape == (12,) and X.dtype == np.float64
    np.testing.assert_allclose(X, rm.to_paper_state(s), rtol=1e-13, atol=1e-15)
    # The rates satisfy omega = W eta' (eq. 9 as corrected in the note).
    eta_dot = X[[5, 9, 11]]
    np.testing.assert_allclose(rm.euler_rate_matrix(0.4, -0.6) @ eta_dot, s[9:12], rtol=1e-13)
    # Explicit inverse (note §2):
    #   phid = ctheta p + stheta r, psid = (-stheta p + ctheta r)/cphi, thetad = q - sphi psid.
    cf, sf, ct, st = np.cos(0.4), np.sin(0.4), np.cos(-0.6), np.sin(-0.6)
    p, q, r = s[9:12]
    psid = (-st * p + ct * r) / cf
    np.testing.assert_allclose(eta_dot, [ct * p + st * r, q - sf * psid, psid], rtol=1e-13)


def test_to_paper_state_batch():
    rng = np.random.default_rng(3)
    S = rng.uniform(-1.0, 1.0, size=(7, 12))
    X = quadarc.to_paper_state(S)
    assert X.shape == (7, 12) and X.dtype == np.float64
    for s, x in zip(S, X):
        np.testing.assert_array_equal(x, quadarc.to_paper_state(s))
        np.testing.assert_allclose(x, rm.to_paper_state(s), rtol=1e-13, atol=1e-15)


# ============================================================================ validation


def vehicle_kwargs(**changes):
    kw = dict(mass=1.73, inertia=np.diag([0.3, 0.3, 0.4]), ct=12.0, cq=0.4, arm=0.2, g=9.81)
    kw.update(changes)
    return kw


def test_error_hierarchy():
    assert issubclass(quadarc.ParameterError, ValueError)
    assert issubclass(quadarc.ShapeError, ValueError)


def test_valid_vehicle_constructs():
    v = quadarc.Vehicle(**vehicle_kwargs())
    assert v.mass == 1.73
    quadarc.Vehicle(**vehicle_kwargs(inertia=ASYM_INERTIA.tolist()))  # array-like


@pytest.mark.parametrize(
    "field, value, shown",
    [
        ("mass", -1.0, "-1"),
        ("mass", 0.0, "0"),
        ("mass", float("nan"), "nan"),
        ("mass", float("inf"), "inf"),
        ("ct", -12.0, "-12"),
        ("ct", float("nan"), "nan"),
        ("cq", -0.4, "-0.4"),
        ("cq", float("inf"), "inf"),
        ("arm", -0.2, "-0.2"),
        ("arm", float("nan"), "nan"),
        ("g", float("nan"), "nan"),
        ("g", float("inf"), "inf"),
    ],
)
def test_bad_scalar_parameter(field, value, shown):
    with pytest.raises(quadarc.ParameterError) as info:
        quadarc.Vehicle(**vehicle_kwargs(**{field: value}))
    message = str(info.value).lower()
    assert field.lower() in message
    assert shown in message


@pytest.mark.parametrize(
    "inertia",
    [
        np.diag([0.3, 0.3, -0.4]),  # negative principal moment
        np.diag([0.3, 0.0, 0.4]),  # singular
        np.array([[0.3, 0.4, 0.0], [0.4, 0.3, 0.0], [0.0, 0.0, 0.4]]),  # symmetric, indefinite
        np.array([[0.3, 0.1, 0.0], [0.0, 0.3, 0.0], [0.0, 0.0, 0.4]]),  # asymmetric
        np.diag([0.3, np.nan, 0.4]),
        np.diag([0.3, np.inf, 0.4]),
    ],
)
def test_bad_inertia(inertia):
    with pytest.raises(quadarc.ParameterError) as info:
        quadarc.Vehicle(**vehicle_kwargs(inertia=inertia))
    assert "inertia" in str(info.value).lower()


@pytest.mark.parametrize("inertia", [np.eye(2), np.zeros((3, 4)), [0.3, 0.3, 0.4, 0.1]])
def test_inertia_of_wrong_shape(inertia):
    with pytest.raises(ValueError) as info:
        quadarc.Vehicle(**vehicle_kwargs(inertia=inertia))
    assert "inertia" in str(info.value).lower()


GOOD_S = state(0.0, 0.0, 5.0, att=(0.1, 0.0, 0.0))
GOOD_W = np.full(4, 0.6)


@pytest.mark.parametrize(
    "call, expected",
    [
        (lambda p: p.derivative(np.zeros(11), GOOD_W), "(12,)"),
        (lambda p: p.derivative(np.zeros((12, 1)), GOOD_W), "(12,)"),
        (lambda p: p.derivative(GOOD_S, np.zeros(3)), "(4,)"),
        (lambda p: p.derivative(GOOD_S, np.zeros((1, 4))), "(4,)"),
        (lambda p: p.step(np.zeros(13), GOOD_W, DT), "(12,)"),
        (lambda p: p.step(GOOD_S, np.zeros(5), DT), "(4,)"),
        (lambda p: p.simulate(np.zeros(11), np.zeros((3, 4)), DT), "(12,)"),
        (lambda p: p.simulate(GOOD_S, np.zeros((3, 3)), DT), "4)"),
        (lambda p: p.simulate(GOOD_S, np.zeros(4), DT), "4)"),
        (lambda p: quadarc.to_paper_state(np.zeros(11)), "12"),
    ],
)
def test_wrong_shapes(call, expected):
    plant = quadarc.Plant(quadarc.Vehicle.qball2())
    with pytest.raises(quadarc.ShapeError) as info:
        call(plant)
    assert expected in str(info.value)


@pytest.mark.parametrize(
    "bad",
    [
        np.array(["a"] * 12),
        np.array(["1.0"] * 12),  # numeric-looking strings are still strings
        np.array([1.0] * 12, dtype=object),
        np.zeros(12, dtype=complex),
    ],
    ids=["str", "numeric-str", "object", "complex"],
)
def test_non_numeric_state_is_a_type_error(bad):
    plant = quadarc.Plant(quadarc.Vehicle.qball2())
    with pytest.raises(TypeError):
        plant.derivative(bad, GOOD_W)
    with pytest.raises(TypeError):
        plant.step(bad, GOOD_W, DT)
    with pytest.raises(TypeError):
        plant.simulate(bad, np.tile(GOOD_W, (2, 1)), DT)
    with pytest.raises(TypeError):
        quadarc.to_paper_state(bad)


@pytest.mark.parametrize(
    "bad",
    [np.array(["a"] * 4), np.array([0.5] * 4, dtype=object), np.zeros(4, dtype=complex)],
    ids=["str", "object", "complex"],
)
def test_non_numeric_command_is_a_type_error(bad):
    plant = quadarc.Plant(quadarc.Vehicle.qball2())
    with pytest.raises(TypeError):
        plant.derivative(GOOD_S, bad)
    with pytest.raises(TypeError):
        plant.step(GOOD_S, bad, DT)
    with pytest.raises(TypeError):
        plant.simulate(GOOD_S, np.stack([bad, bad]), DT)


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite_command_is_rejected(value):
    plant = quadarc.Plant(quadarc.Vehicle.qball2())
    w = np.array([0.6, value, 0.6, 0.6])
    with pytest.raises(ValueError):
        plant.derivative(GOOD_S, w)
    with pytest.raises(ValueError):
        plant.step(GOOD_S, w, DT)
    with pytest.raises(ValueError):
        plant.simulate(GOOD_S, np.stack([GOOD_W, w]), DT)


def test_commands_are_clipped_to_unit_interval():
    plant = quadarc.Plant(quadarc.Vehicle.qball2(), ground=False)
    raw = np.array([1.5, -0.2, 0.3, 7.0])
    clipped = np.array([1.0, 0.0, 0.3, 1.0])
    np.testing.assert_array_equal(plant.derivative(GOOD_S, raw), plant.derivative(GOOD_S, clipped))
    np.testing.assert_array_equal(plant.step(GOOD_S, raw, DT), plant.step(GOOD_S, clipped, DT))
    np.testing.assert_array_equal(
        plant.simulate(GOOD_S, np.stack([raw, raw]), DT),
        plant.simulate(GOOD_S, np.stack([clipped, clipped]), DT),
    )


def test_lists_are_accepted_and_inputs_not_modified():
    plant = quadarc.Plant(quadarc.Vehicle.qball2(), ground=False)
    s = GOOD_S.copy()
    w = np.array([0.61, 0.59, 0.6, 0.58])
    np.testing.assert_array_equal(plant.derivative(s.tolist(), w.tolist()), plant.derivative(s, w))
    np.testing.assert_array_equal(plant.step(s.tolist(), w.tolist(), DT), plant.step(s, w, DT))
    np.testing.assert_array_equal(
        plant.simulate(s.tolist(), [w.tolist()] * 3, DT), plant.simulate(s, np.tile(w, (3, 1)), DT)
    )
    np.testing.assert_array_equal(s, GOOD_S)
    np.testing.assert_array_equal(w, [0.61, 0.59, 0.6, 0.58])

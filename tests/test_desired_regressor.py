"""Desired-compensation ARC (``regressor="desired"``, docs/derivation.md §16): what the derivation
promises, checked against independent truth. The paper simulation's dip and recovery stay near
ARC's; θ̂ stays in its box; on the design model eq. (13) itself, flown exactly between samples,
each channel's V_s = ½ k_p² e_1² + ½ e² obeys the transient bound
V_s(t) ≤ e^{−λt} V_s(0) + ε'/λ (1 − e^{−λt}) with the λ and ε' of §16."""

import math

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, strategies as st

import quadarc
from quadarc import scenarios

DIP, RECOVERY = 0.1462, 2.386  # ARC on the paper simulation (docs/derivation.md §13)
G = 9.81


def event(**params):
    return quadarc.simulate(scenarios.get("paper-simulation", **params), log=False).metrics["events"][0]


def test_paper_simulation_dip_and_recovery_stay_near_arcs():
    measured = event()
    assert measured["max_drop"] == pytest.approx(DIP, rel=1e-3)
    assert measured["recovery_time"] == pytest.approx(RECOVERY, abs=1e-3)
    desired = event(regressor="desired")
    assert abs(desired["max_drop"] - DIP) <= 0.2 * DIP
    assert abs(desired["recovery_time"] - RECOVERY) <= 0.5
    # The estimate converges to the loaded vehicle's θ1 = cT/(m + 0.4) as well.
    assert math.isfinite(desired["theta1_settle_time"])


def test_the_selector_reaches_the_controller_and_the_scenario():
    assert quadarc.arc_defaults()["regressor"] == "measured"
    c = quadarc.ArcController(regressor="desired")
    assert c.config["regressor"] == "desired"
    assert quadarc.ArcController(**c.config).config == c.config
    sc = scenarios.get("paper-simulation", duration=1.0, event_time=0.5).with_params(regressor="desired")
    assert sc.to_spec()["controller"]["params"]["regressor"] == "desired"
    for bad, exc in (("Desired", quadarc.ParameterError), ("", quadarc.ParameterError),
                     (1.0, TypeError), (None, TypeError), (True, TypeError)):
        with pytest.raises(exc, match="regressor"):
            quadarc.ArcController(regressor=bad)
        with pytest.raises(exc, match="regressor"):
            quadarc.simulate(sc.with_params(regressor=bad))


THETA = np.array(quadarc.Vehicle.qball2().theta)


@given(
    steps=st.lists(st.tuples(st.lists(st.floats(-20, 20), min_size=12, max_size=12),
                             st.lists(st.floats(-5, 5), min_size=16, max_size=16)),
                   min_size=1, max_size=30),
    box=st.tuples(st.floats(0.3, 0.99), st.floats(1.01, 3.0)),
    gamma=st.floats(0.0, 1e4),
)
def test_estimates_stay_in_their_box(steps, box, gamma):
    lo, hi = THETA * box[0], THETA * box[1]
    c = quadarc.ArcController(regressor="desired", theta_min=list(lo), theta_max=list(hi), theta0=list(THETA),
                              gamma1=gamma, gamma2=gamma, gamma3=gamma, gamma4=gamma)
    for state, ref in steps:
        state = np.array(state)
        state[6] = np.clip(state[6], -1.4, 1.4)  # away from the Euler singularity
        w = c.step(state, np.array(ref).reshape(4, 4), 1e-3)
        assert np.all(np.isfinite(w)) and np.all((w >= 0) & (w <= 1))
        th = np.array(c.theta_hat)
        assert np.all(th >= lo) and np.all(th <= hi)


# The design model eq. (13), flown exactly ------------------------------------------------------

# X = [z, ż, y, ẏ, φ, φ̇, x, ẋ, θ, θ̇, ψ, ψ̇]; inputs [u1, u2, u3, u4, 1] (the 1 carries −g).
M0 = np.array([[1, 1, 1, 1], [0, 0, 1, -1], [1, -1, 0, 0], [1, 1, -1, -1]], dtype=float)


def design_model_step(theta, h):
    """Φ, Γ of X_{k+1} = Φ X_k + Γ [u; 1] for eq. (13) with the input held over h: the exact
    zero-order-hold discretisation (one matrix exponential of the augmented system)."""
    a = np.zeros((12, 12))
    for i in (0, 2, 4, 6, 8, 10):
        a[i, i + 1] = 1.0
    a[3, 4], a[7, 8] = -G, G
    b = np.zeros((12, 5))
    b[1, 0], b[5, 1], b[9, 2], b[11, 3] = theta
    b[1, 4] = -G
    m = np.zeros((17, 17))
    m[:12, :12], m[:12, 12:] = a, b
    e = scipy.linalg.expm(m * h)
    return e[:12, :12], e[:12, 12:]


def plant_state(x):
    """The plant-layout state the controller reads, with body rates ω = W(φ, θ) Φ̇ so that the
    controller's Euler rates are the design model's."""
    z, vz, y, vy, phi, dphi, xx, vx, th, dth, psi, dpsi = x
    w = np.array([[math.cos(th), 0, -math.cos(phi) * math.sin(th)], [0, 1, math.sin(phi)],
                  [math.sin(th), 0, math.cos(phi) * math.cos(th)]])
    p, q, r = w @ np.array([dphi, dth, dpsi])
    return np.array([xx, y, z, vx, vy, vz, phi, th, psi, p, q, r])


def reference(t):
    """z_d = 1 + 0.3 sin 0.8t and ψ_d = 0.2 sin 0.5t with three derivatives; x_d = y_d = 0."""
    r = np.zeros((4, 4))
    r[2] = [1 + 0.3 * math.sin(0.8 * t), 0.24 * math.cos(0.8 * t), -0.192 * math.sin(0.8 * t),
            -0.1536 * math.cos(0.8 * t)]
    r[3] = [0.2 * math.sin(0.5 * t), 0.1 * math.cos(0.5 * t), -0.05 * math.sin(0.5 * t), -0.025 * math.cos(0.5 * t)]
    return r


# (first error, last error, k_p, k, k_s, k_n, ε) by channel, as the gains table names them.
CHANNELS = {
    "altitude": ("e1", "e2", "k1", "k2", "ks1", "kn1", "eps1"),
    "roll": ("e5", "e6", "k5", "k6", "ks2", "kn2", "eps2"),
    "pitch": ("e9", "e10", "k9", "k10", "ks3", "kn3", "eps3"),
    "yaw": ("e11", "e12", "k11", "k12", "ks4", "kn4", "eps4"),
}


def rates(cfg, i, names):
    """The (λ, ε') pairs of §16 that hold for channel i: with the nonlinear damping (any gains,
    k_n > 0) and, when ρ (k + k_s) > k_p, without it."""
    _, _, kp, k, ks, kn, eps = (cfg[n] if n in cfg else None for n in names)
    rho = cfg["theta_min"][i] / cfg["theta_max"][i]
    out = []
    if kn > 0:
        out.append((2 * min(kp, rho * (k + ks)), eps / rho + 4 * kp**3 / (27 * rho**2 * kn**2)))
    margin = rho * (k + ks) - kp
    if margin > 0:
        out.append((2 * min(kp, margin), eps / rho))
    assert out, "no bound of §16 applies"
    return out


def fly_design_model(theta_true, duration=6.0, h=1e-3, **params):
    c = quadarc.ArcController(regressor="desired", **params)
    phi, gam = design_model_step(theta_true, h)
    x = np.array([0.9, 0.0, 0.005, 0.0, 0.005, 0.02, -0.005, 0.0, -0.005, -0.02, -0.02, 0.18])
    v, flags = {ch: [] for ch in CHANNELS}, set()
    cfg = c.config
    for k in range(int(round(duration / h))):
        w = c.step(plant_state(x), reference(k * h), h)
        st_ = c.status
        flags.update(st_["flags"])
        e = st_["errors"]
        for ch, names in CHANNELS.items():
            v[ch].append(0.5 * cfg[names[2]] ** 2 * e[names[0]] ** 2 + 0.5 * e[names[1]] ** 2)
        x = phi @ x + gam @ np.append(M0 @ (w * w), 1.0)
    return cfg, {ch: np.array(vs) for ch, vs in v.items()}, flags


@pytest.mark.parametrize("case", ["worst-case ratio, no adaptation", "loaded, adapting"])
def test_lyapunov_transient_bound_on_the_design_model(case):
    v0 = quadarc.Vehicle.qball2()
    lo, hi = np.array(v0.theta_bounds[0]), np.array(v0.theta_bounds[1])
    if case.startswith("worst"):
        # θ̂ held at θ_max while the truth is θ_min: θ/θ̂ = ρ, the ratio the bound is built for.
        params = dict(theta0=list(hi), gamma1=0.0, gamma2=0.0, gamma3=0.0, gamma4=0.0)
        truth = lo
    else:
        params = {}
        truth = np.array([v0.ct / (v0.mass + 0.4), 0.8 * THETA[1], 1.2 * THETA[2], 0.9 * THETA[3]])
    # Small ε (and a stronger k_n1) make ε'/λ small against V_s(0), so that the transient part
    # of the bound, the part the derivation's λ sets, is what the flight is held to.
    params.update(eps1=1.0, kn1=10.0, eps2=2e-3, eps3=2e-3, eps4=1e-4)
    cfg, v, flags = fly_design_model(truth, **params)
    # The laws ran unsaturated and unclipped, so the design model is what they controlled.
    assert not flags & {"rotor_saturated", "attitude_limited", "thrust_limited", "yaw_limited", "tilt_limited"}, flags
    t = np.arange(len(v["altitude"])) * 1e-3
    for i, (ch, names) in enumerate(CHANNELS.items()):
        vs = v[ch]
        assert vs[0] > 0
        bound = np.min([np.exp(-lam * t) * vs[0] + eps / lam * (1 - np.exp(-lam * t))
                        for lam, eps in rates(cfg, i, names)], axis=0)
        worst = np.max(vs[1:] / bound[1:])
        assert worst <= 1.0, f"{ch}: V_s exceeds its bound by {worst}"
        # V_s falls from its initial value (the bound's transient part is what is tested).
        if case.startswith("worst"):
            # At θ/θ̂ = ρ the flight comes within a factor 10 of its bound after 0.1 s (0.2 to
            # 0.84 of it): a λ or ε' too optimistic by more than that would have failed above.
            assert np.max(vs[100:] / bound[100:]) > 0.1, ch


def test_default_gains_meet_the_conditions_of_the_derivation():
    # docs/derivation.md §16 at the default box (ρ = 4/9): altitude relies on the nonlinear
    # damping (ρ k2 = 0.89 < k1 = 2), roll and pitch meet ρ (k + k_s) > k_p with Table I alone,
    # yaw through k_s4.
    d = quadarc.arc_defaults()
    rho = d["theta_min"][0] / d["theta_max"][0]
    assert rho == pytest.approx(4 / 9)
    assert d["kn1"] > 0 and rho * (d["k2"] + d["ks1"]) < d["k1"]
    assert rho * (d["k6"] + d["ks2"]) > d["k5"] and rho * (d["k10"] + d["ks3"]) > d["k9"]
    assert rho * (d["k12"] + d["ks4"]) > d["k11"]

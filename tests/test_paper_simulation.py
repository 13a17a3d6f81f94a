"""The paper's simulation (Section III-C, Figs 4-5) flown through the public API, against the
cross-check numbers of docs/derivation.md §13 and closed forms."""

import math

import numpy as np
import pytest

import quadarc
from quadarc import scenarios

# Cross-check numbers (docs/derivation.md §13, an independent implementation of the same laws).
DIP, RECOVERY, THETA_SETTLE = 0.1462, 2.386, 1.280


@pytest.fixture(scope="module")
def arc():
    return quadarc.simulate(scenarios.get("paper-simulation"))


@pytest.fixture(scope="module")
def no_adapt():
    return quadarc.simulate(scenarios.get("paper-simulation-no-adaptation"))


def test_dip_recovery_and_convergence_match_the_cross_check(arc):
    ev = arc.metrics["events"][0]
    assert ev["time"] == pytest.approx(15.0)
    assert ev["max_drop"] == pytest.approx(DIP, rel=0.01)
    assert ev["recovery_time"] == pytest.approx(RECOVERY, rel=0.01)
    assert ev["theta1_settle_time"] == pytest.approx(THETA_SETTLE, rel=0.01)
    # The paper: recovery in under 2 s is not what these laws give to ±2 cm (see docs); the
    # estimate does converge in "about 1 s".
    assert not arc.metrics["diverged"]


def test_theta1_converges_to_its_new_true_value(arc):
    v = quadarc.Vehicle.qball2()
    true_after = v.ct / (v.mass + 0.4)  # cT / (m + 0.4) = 5.6338
    assert true_after == pytest.approx(5.6338, abs=1e-4)
    assert arc.theta_hat[-1, 0] == pytest.approx(true_after, rel=1e-6)
    assert np.all(arc.theta_true[arc.t >= 15.0, 0] == pytest.approx(true_after))


def test_without_adaptation_the_offset_is_the_closed_form(no_adapt):
    # Steady state of the altitude law with θ̂1 frozen at cT/m (derivation §6):
    # θ1 (g − K e2)/θ̂1 = g, K = k2 + h1²/(4 ε1), h1 = (θmax − θmin) g/θ̂1, e1 = e2/k1.
    v = quadarc.Vehicle.qball2()
    lo, hi = v.theta_bounds
    th_hat, th = v.theta[0], v.ct / (v.mass + 0.4)
    h1 = (hi[0] - lo[0]) * v.g / th_hat
    K = 2.0 + h1**2 / (4 * 12.0)
    e1 = v.g * (1 - th_hat / th) / K / 2.0
    assert e1 == pytest.approx(-0.3343, abs=1e-4)
    ev = no_adapt.metrics["events"][0]
    assert ev["z_error_end"] == pytest.approx(e1, rel=1e-6)
    assert math.isinf(ev["recovery_time"])
    assert math.isinf(ev["theta1_settle_time"])


@pytest.mark.parametrize("which", ["arc", "no_adapt"])
def test_estimates_stay_in_their_box(which, request):
    r = request.getfixturevalue(which)
    lo, hi = quadarc.Vehicle.qball2().theta_bounds
    assert np.all(r.theta_hat >= np.array(lo)) and np.all(r.theta_hat <= np.array(hi))


def test_reference_is_the_filtered_step(arc):
    # (ω/(s+ω))⁸ step response from t = 1 s: 1 − e^{−ωτ} Σ_{j<8} (ωτ)^j/j!, ω = 4 rad/s, and
    # its derivative ω⁸ τ⁷ e^{−ωτ}/7!.
    w = 4.0
    tau = np.clip(arc.t - 1.0, 0.0, None)
    x = w * tau
    step = 1 - np.exp(-x) * sum(x**j / math.factorial(j) for j in range(8))
    rate = w**8 * tau**7 * np.exp(-x) / math.factorial(7)
    np.testing.assert_allclose(arc.reference[:, 2, 0], step, atol=1e-11)
    np.testing.assert_allclose(arc.reference[:, 2, 1], rate, atol=1e-10)
    assert np.all(arc.setpoint[arc.t >= 1.0, 2] == 1.0) and np.all(arc.setpoint[arc.t < 1.0, 2] == 0.0)


def test_payload_event_in_the_logs(arc):
    assert np.all(arc.payload_mass[arc.t < 15.0] == 0.0)
    assert np.all(arc.payload_mass[arc.t >= 15.0 - 1e-12] == 0.4)


def test_logs_have_time_along_the_first_axis(arc):
    n = 30000
    assert arc.t.shape == (n,)
    assert arc.t[1] - arc.t[0] == pytest.approx(1e-3)
    for name, shape in [("state", (12,)), ("reference", (4, 4)), ("w", (4,)), ("theta_hat", (4,)),
                        ("errors", (8,)), ("desired_tilt", (2,)), ("u", (4,))]:
        arr = getattr(arc, name)
        assert arr.shape == (n, *shape) and arr.dtype == np.float64, name
    assert np.all(np.isfinite(arc.state))


def test_metrics_without_logs_and_decimation_are_the_same():
    sc = scenarios.get("paper-simulation", duration=20.0)
    full = quadarc.simulate(sc)
    bare = quadarc.simulate(sc, log=False)
    every10 = quadarc.simulate(sc, record_every=10)
    assert bare.log is None
    assert bare.metrics == full.metrics == every10.metrics
    np.testing.assert_array_equal(every10.state, full.state[::10])


def test_stepping_the_controller_from_python_gives_the_same_bits(arc):
    # The controller used on its own with quadarc.Plant, fed the logged reference, reproduces
    # the simulator's flight exactly (same laws, same RK4, same order of operations).
    ctrl = quadarc.ArcController(quadarc.Vehicle.qball2())
    plant = quadarc.Plant(quadarc.Vehicle.qball2())
    s = arc.state[0].copy()
    for k in range(16000):
        if k == 15000:
            plant.attach(quadarc.Payload(0.4))
        w = ctrl.step(s, arc.reference[k], 1e-3)
        assert np.array_equal(w, arc.w[k]), k
        s = plant.step(s, w, 1e-3)
    assert np.array_equal(s, arc.state[16000])
    assert ctrl.theta_hat == list(arc.theta_hat[15999])


def test_save_and_load_round_trip(arc, tmp_path):
    path = arc.save(tmp_path / "flight")
    back = quadarc.FlightResult.load(path)
    assert back.metrics == arc.metrics
    np.testing.assert_array_equal(back.state, arc.state)
    assert back.name == "paper-simulation"


def test_pid_baseline_matches_its_cross_check():
    # docs/derivation.md §13: cascaded PID, altitude poles at (−2)³: dip 0.1580 m, 3.085 s.
    r = quadarc.simulate(scenarios.get("paper-simulation").replace(controller="pid"), log=False)
    ev = r.metrics["events"][0]
    assert ev["max_drop"] == pytest.approx(0.1580, rel=0.01)
    assert ev["recovery_time"] == pytest.approx(3.085, rel=0.01)
    assert math.isnan(ev["theta1_settle_time"])

"""Issue 7: the land detector on a long wait, and θ̂ in its box under any input sequence."""

import os

import numpy as np
from hypothesis import given, settings, strategies as st

import quadarc
from quadarc.scenario import Channel, Step

DEEP = os.environ.get("QUADARC_HYPOTHESIS_PROFILE") == "deep"


def wait_then_take_off(land_detector: bool):
    # 60 s on the floor with the altitude reference 1 cm below it (a motion-capture origin 1 cm
    # off, say), QBall2-like sensing, then a 1 m climb.
    sc = quadarc.Scenario(duration=70.0, z=Channel(-0.01, (Step(60.0, 1.0),)), sensing={},
                          controller_params={"land_detector": land_detector})
    return quadarc.simulate(sc, record_every=10)


def test_a_long_wait_on_the_ground_leaves_the_estimate_sane():
    nominal = quadarc.Vehicle.qball2().theta[0]
    on, off = wait_then_take_off(True), wait_then_take_off(False)
    k = int(np.searchsorted(on.t, 59.9))
    landed = (on.flags & (1 << 10)) != 0
    assert np.all(landed[(on.t > 1.0) & (on.t < 59.9)])
    assert not np.any(landed[on.t > 62.0])
    # With the detector θ̂1 moves only in the 0.5 s before it declares landed (< 1 %); without it,
    # it winds up by more than 30 % and the take-off overshoots by decimetres.
    assert abs(on.theta_hat[k, 0] / nominal - 1) < 0.01
    assert off.theta_hat[k, 0] / nominal - 1 > 0.3
    assert on.metrics["max_abs_error"]["z"] < 0.03 < 0.2 < off.metrics["max_abs_error"]["z"]


finite = st.floats(-1e6, 1e6, allow_nan=False)
wild = st.one_of(finite, st.sampled_from([np.nan, np.inf, -np.inf, 0.0, 1e300, -1e300]))


@settings(max_examples=20 if not DEEP else 200)
@given(seed=st.integers(0, 2**32 - 1), scale=st.sampled_from([1e-2, 1.0, 1e3, 1e8]), bad=wild)
def test_estimates_stay_in_their_box_over_long_random_sequences(seed, scale, bad):
    # 10⁴ steps per example in CI, 10⁶ in the deep profile, of random measurements and
    # references (with a wild value injected now and then) and random dt.
    n = 1_000_000 if DEEP else 10_000
    rng = np.random.default_rng(seed)
    c = quadarc.ArcController()
    lo, hi = (np.array(b) for b in quadarc.Vehicle.qball2().theta_bounds)
    states = rng.normal(0, scale, size=(n, 12))
    refs = rng.normal(0, scale, size=(n, 4, 4))
    dts = rng.uniform(-1e-4, 5e-3, size=n)
    inject = rng.random(n) < 0.01
    states[inject, rng.integers(0, 12, size=inject.sum())] = bad
    for k in range(n):
        w = c.step(states[k], refs[k], float(dts[k]))
        assert np.all(np.isfinite(w)) and np.all((w >= 0) & (w <= 1))
        th = c.theta_hat
        assert all(a <= t <= b for a, t, b in zip(lo, th, hi)), (k, th)

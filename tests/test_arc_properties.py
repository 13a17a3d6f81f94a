"""Hypothesis: ARC with every Table I gain in 0.5-2× its value holds the altitude through a
payload step of 0-0.8 kg (issue 3's robustness property)."""

import numpy as np
from hypothesis import given, strategies as st

import quadarc
from quadarc import scenarios
from test_controller_api import TABLE_I

factor = st.floats(0.5, 2.0)


@given(
    factors=st.fixed_dictionaries({k: factor for k in TABLE_I}),
    payload=st.floats(0.0, 0.8),
    event_time=st.floats(5.0, 15.0),
)
def test_gains_within_half_to_double_hold_the_track(factors, payload, event_time):
    params = {k: TABLE_I[k] * f for k, f in factors.items()}
    sc = scenarios.get("paper-simulation", payload=payload, event_time=event_time, duration=event_time + 20.0, **params)
    r = quadarc.simulate(sc)
    ez = r.series("z") - r.series("z_ref")
    airborne = r.t >= 1.0
    assert np.max(np.abs(ez[airborne])) < 1.0
    assert abs(r.metrics["final_error"]["z"]) < 0.01
    assert r.metrics["saturation_time"] < 0.01 * r.metrics["duration"]
    lo, hi = quadarc.Vehicle.qball2().theta_bounds
    assert np.all(r.theta_hat >= lo) and np.all(r.theta_hat <= hi)
    assert not r.metrics["diverged"]

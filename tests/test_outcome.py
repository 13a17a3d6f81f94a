"""Flights that say when they failed: each outcome from a flight built to produce it, the outcome
recomputed from the logged arrays (written here again from the definitions in
crates/arc-core/src/sim/outcome.rs, not from its code), and the metrics fixes that came with it."""

from __future__ import annotations

import math
import os
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import quadarc
from quadarc import (
    OUTCOMES,
    At,
    AttachPayload,
    Channel,
    Disturb,
    Event,
    FlightWarning,
    RotorEfficiency,
    Scenario,
    Step,
    scenarios,
    simulate,
    sweep,
)

INPUT_REJECTED = 1 << 0
AIRBORNE_REFERENCE = 0.05


def recompute(r: quadarc.FlightResult, limits: dict, ground: bool, steps: int) -> tuple[str, float]:
    """The outcome of a flight logged at every period, from its definitions."""
    lim = {**quadarc.outcome_limits(), **limits}
    t, s, ref, flags = r.t, r.state, r.log["reference"], r.log["flags"]
    allowed = int(lim["max_rejected_fraction"] * steps)
    rejected, low_since, touchdown = 0, None, None
    for k in range(len(t)):
        p_ref = ref[k, :3, 0]
        d2 = float(np.sum((s[k, :3] - p_ref) ** 2))
        tilt = max(abs(s[k, 6]), abs(s[k, 7]))
        z_ref = p_ref[2]
        if z_ref >= lim["grounded_height"] and s[k, 2] <= 0.5 * z_ref:
            low_since = t[k] if low_since is None else low_since
        else:
            low_since = None
        rejected += bool(flags[k] & INPUT_REJECTED)
        crashed = touchdown is not None and touchdown[2] and (touchdown[0] > lim["crash_speed"] or touchdown[1] > lim["crash_tilt"])
        touchdown = None
        if not d2 <= lim["flyaway_distance"] ** 2:
            return "flyaway", t[k]
        if not tilt <= lim["max_tilt"]:
            return "lost_attitude", t[k]
        if crashed:
            return "crashed", t[k]
        if low_since is not None and t[k] - low_since > lim["grounded_time"]:
            return "grounded", t[k]
        if rejected > allowed:
            return "rejected", t[k]
        if ground and k + 1 < len(t) and s[k, 2] > 0 and s[k + 1, 2] <= 0:
            touchdown = (-s[k, 5], max(abs(s[k, 6]), abs(s[k, 7])), ref[k, 2, 0] > AIRBORNE_REFERENCE)
    if len(t) < steps:
        return "numerical", r.metrics["duration"]
    return "ok", math.nan


def fly(sc: Scenario, expect: str) -> quadarc.FlightResult:
    """Fly with logs; a failure must warn, naming its outcome; an ok flight warns only of Θ
    outside its controller's box, and only when the metrics say so."""
    if expect == "ok":
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            r = simulate(sc)
        msgs = [str(w.message) for w in caught if issubclass(w.category, FlightWarning)]
        assert all("outcome" not in m for m in msgs), msgs
        assert bool(msgs) == r.metrics["theta_outside_box"], msgs
    else:
        with pytest.warns(FlightWarning, match=f"outcome {expect} at"):
            r = simulate(sc)
    steps = round(sc.duration / sc.dt)
    got = recompute(r, dict(sc.limits), sc.ground, steps)
    m = r.metrics
    assert m["outcome"] == expect, (m["outcome"], m["outcome_time"], got)
    assert got[0] == m["outcome"]
    if expect == "ok":
        assert m["outcome_time"] is None and not m["diverged"]
    else:
        assert got[1] == pytest.approx(m["outcome_time"], abs=1e-12) and m["diverged"]
    return r


def hover_flight(**kw) -> Scenario:
    """Climb to 1 m at 0.5 s and hold; ideal sensing."""
    base = dict(duration=6.0, z=Channel(0.0, (Step(0.5, 1.0),)))
    base.update(kw)
    return Scenario(**base)


def test_names_and_limits_come_from_the_core():
    assert OUTCOMES == ("ok", "flyaway", "lost_attitude", "crashed", "grounded", "numerical", "rejected")
    assert quadarc.outcome_limits() == {
        "flyaway_distance": 2.0, "max_tilt": 1.0, "crash_speed": 1.0, "crash_tilt": 0.5,
        "grounded_height": 0.3, "grounded_time": 2.0, "max_rejected_fraction": 0.01,
    }
    assert issubclass(FlightWarning, UserWarning)


@pytest.mark.parametrize("name", ["paper-simulation", "paper-simulation-no-adaptation"])
def test_paper_simulation_is_ok(name):
    fly(scenarios.get(name), "ok")


@pytest.mark.parametrize("controller", ["arc", "pid"])
def test_paper_experiment_is_ok(controller):
    fly(scenarios.get("paper-experiment", controller=controller, seed=1), "ok")


def test_flyaway_under_a_push_it_cannot_resist():
    # 30 N sideways on a 1.73 kg vehicle: more than its tilt limit lets it answer.
    sc = hover_flight(events=(Event(At(3.0), Disturb(force=(30.0, 0.0, 0.0))),))
    r = fly(sc, "flyaway")
    assert r.metrics["outcome_time"] > 3.0


def test_thrust_limited_climb_falls_behind():
    sc = Scenario(duration=8.0, z=Channel(0.0, (Step(0.5, 30.0),)), filter_bandwidth=8.0)
    fly(sc, "flyaway")


@pytest.mark.parametrize("controller", ["arc", "pid"])
def test_a_roll_torque_beyond_the_rotors_authority_loses_attitude(controller):
    # The rotors' largest roll torque is cT d = 2.4 N m; 5 N m rolls the vehicle over.
    sc = hover_flight(z=Channel(0.0, (Step(0.5, 1.5),)), controller=controller,
                      events=(Event(At(4.0), Disturb(torque=(5.0, 0.0, 0.0))),))
    r = fly(sc, "lost_attitude")
    assert 4.0 < r.metrics["outcome_time"] < 4.5


@pytest.mark.parametrize("controller", ["arc", "pid"])
def test_a_rotor_lost_completely_crashes(controller):
    # Holding attitude on three rotors costs the opposite one its thrust: the vehicle comes
    # down hard, level enough, and hits the floor under a 1.5 m reference.
    sc = hover_flight(z=Channel(0.0, (Step(0.5, 1.5),)), controller=controller,
                      events=(Event(At(4.0), RotorEfficiency((0.0, 1.0, 1.0, 1.0))),))
    r = fly(sc, "crashed")
    assert 4.5 < r.metrics["outcome_time"] < 5.5


def test_all_rotors_lost_at_altitude_crashes():
    sc = hover_flight(z=Channel(0.0, (Step(0.5, 1.5),)), events=(Event(At(4.0), RotorEfficiency((0.0,) * 4)),))
    r = fly(sc, "crashed")
    # Free fall from 1.5 m takes 0.55 s.
    assert r.metrics["outcome_time"] == pytest.approx(4.0 + math.sqrt(2 * 1.5 / 9.81), abs=0.02)


def test_the_same_fall_is_not_a_crash_under_a_generous_limit():
    sc = hover_flight(z=Channel(0.0, (Step(0.5, 1.5),)), events=(Event(At(4.0), RotorEfficiency((0.0,) * 4)),),
                      limits={"crash_speed": 10.0}, duration=8.0)
    # It then sits on the floor under a 1.5 m reference: grounded 2 s (and a period) after it
    # fell below half of it.
    r = fly(sc, "grounded")
    low = r.t[np.argmax((r.t > 4.0) & (r.state[:, 2] <= 0.5 * r.log["reference"][:, 2, 0]))]
    # The first period whose t − low exceeds 2 s (the float difference decides which).
    assert r.metrics["outcome_time"] - low == pytest.approx(2.0005, abs=0.0011)


def test_an_unliftable_payload_is_grounded():
    sc = hover_flight(events=(Event(At(0.0), AttachPayload(5.0)),))
    r = fly(sc, "grounded")
    # 2 s (and one period) after the filtered reference passes 0.3 m: grounded.
    up = r.t[np.argmax(r.log["reference"][:, 2, 0] >= 0.3)]
    assert r.metrics["outcome_time"] - up == pytest.approx(2.0005, abs=0.0011)


#: A yaw setpoint of 1e300 rad at 2 s: a reference far outside the flight box of
#: docs/derivation.md §17 (its filtered derivatives overflow the law), so the controller rejects
#: every period from then on. (k1 = k2 = 1e160, which these tests used to reject with, is now
#: refused where it enters: tests/test_finite_commands.py.)
YAW_AWAY = Channel(0.0, (Step(2.0, 1e300),))


def test_a_controller_that_rejects_its_input():
    sc = hover_flight(psi=YAW_AWAY)
    r = fly(sc, "rejected")
    # More than 1 % of 6000 periods: the 61st rejected one.
    rejected = np.flatnonzero(r.log["flags"] & INPUT_REJECTED)
    assert r.metrics["outcome_time"] == r.t[rejected[60]]


def test_a_plant_step_that_fails_is_numerical():
    # A 1e308 N disturbance is refused where it enters now (tests/test_bad_input_overflow.py);
    # 1.7e6 N, within the plant's 1e6 m/s² bound for the 1.73 kg vehicle, takes the velocity
    # past the flight's envelope (1e3 m/s) in the second period after it starts.
    sc = hover_flight(events=(Event(At(2.0), Disturb(force=(1.7e6, 0.0, 0.0))),))
    r = fly(sc, "numerical")
    assert r.metrics["outcome_time"] == pytest.approx(2.002, abs=1e-9)


def test_limits_are_scenario_parameters_validated_where_they_enter():
    with pytest.raises(ValueError, match="max_tilt"):
        simulate(hover_flight(limits={"max_tilt": -1.0}))
    with pytest.raises(ValueError, match="flyaway_distance"):
        simulate(hover_flight(limits={"flyaway_distance": math.nan}))
    with pytest.raises(ValueError, match="max_rejected_fraction"):
        simulate(hover_flight(limits={"max_rejected_fraction": 2.0}))
    with pytest.raises(ValueError, match="unknown key 'tilt'"):
        simulate(hover_flight(limits={"tilt": 1.0}))
    with pytest.raises(TypeError, match="limits"):
        simulate(hover_flight(limits=[1.0]))
    # A tighter limit turns the paper's flight into a failure, at the time the logs say.
    sc = scenarios.get("paper-simulation").replace(limits={"flyaway_distance": 0.1})
    r = fly(sc, "flyaway")
    k = int(np.argmax(np.linalg.norm(r.state[:, :3] - r.log["reference"][:, :3, 0], axis=1) > 0.1))
    assert r.metrics["outcome_time"] == r.t[k]


def test_theta_outside_the_box_is_flagged_with_its_time():
    # 2 kg more: the true θ1 = cT/M falls below ARC's box (and the PID's nominal box).
    for controller in ("arc", "pid"):
        sc = hover_flight(controller=controller, events=(Event(At(3.0), AttachPayload(2.0)),), duration=4.0,
                          limits={"grounded_time": 10.0})
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            r = simulate(sc)
        m = r.metrics
        assert m["theta_outside_box"] and m["theta_outside_box_time"] == 3.0
        assert any(issubclass(w.category, FlightWarning) and "box" in str(w.message) for w in caught)
    m = simulate(scenarios.get("paper-simulation"), log=False).metrics
    assert not m["theta_outside_box"] and m["theta_outside_box_time"] is None


def test_warn_false_is_quiet():
    sc = hover_flight(psi=YAW_AWAY)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert simulate(sc, warn=False, log=False).metrics["outcome"] == "rejected"
    with pytest.raises(TypeError, match="warn"):
        simulate(sc, warn=1)


def test_sweep_counts_outcomes_per_cell_without_warning():
    base = hover_flight(duration=4.0, sensing={})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = sweep(base, {"psi": [Channel(0.0), YAW_AWAY], "k2": [2.0, 3.0], "seed": [0, 1, 2]})
    for o in OUTCOMES:
        assert res[f"outcome_{o}"].dtype == bool
        assert np.array_equal(res[f"outcome_{o}"], res["outcome"] == o)
    cells = res.outcome_counts()
    assert list(zip(cells["psi"], cells["k2"])) == [(Channel(0.0), 2.0), (Channel(0.0), 3.0), (YAW_AWAY, 2.0), (YAW_AWAY, 3.0)]
    assert list(cells["flights"]) == [3] * 4
    assert cells["n_ok"][0] == 3 and cells["n_rejected"][3] == 3
    for i in range(4):
        rows = np.array([p == cells["psi"][i] for p in res["psi"]]) & (res["k2"] == cells["k2"][i])
        for o in OUTCOMES:
            assert cells[f"n_{o}"][i] == np.sum(res["outcome"][rows] == o)
    assert sum(int(cells[f"n_{o}"].sum()) for o in OUTCOMES) == len(res)


# Properties ------------------------------------------------------------------------------------

DEEP = os.environ.get("QUADARC_DEEP") == "1"


@settings(max_examples=60 if DEEP else 12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    push=st.floats(0.0, 40.0),
    roll_torque=st.floats(-0.6, 0.6),
    payload=st.floats(0.0, 4.0),
    efficiency=st.floats(0.0, 1.0),
    climb=st.floats(0.2, 3.0),
)
def test_ok_never_coexists_with_a_logged_state_beyond_a_limit(push, roll_torque, payload, efficiency, climb):
    sc = Scenario(
        duration=4.0,
        z=Channel(0.0, (Step(0.3, climb),)),
        events=(
            Event(At(1.5), AttachPayload(payload)),
            Event(At(2.0), Disturb(force=(push, 0.0, 0.0), torque=(roll_torque, 0.0, 0.0))),
            Event(At(2.5), RotorEfficiency((efficiency, 1.0, 1.0, 1.0))),
        ),
    )
    r = simulate(sc, warn=False)
    m, lim = r.metrics, quadarc.outcome_limits()
    assert recompute(r, {}, True, 4000)[0] == m["outcome"]
    if m["outcome"] == "ok":
        dist = np.linalg.norm(r.state[:, :3] - r.log["reference"][:, :3, 0], axis=1)
        tilt = np.maximum(np.abs(r.state[:, 6]), np.abs(r.state[:, 7]))
        assert np.all(dist <= lim["flyaway_distance"]) and np.all(tilt <= lim["max_tilt"])
        assert np.all(np.isfinite(r.state))


# The metrics that now say what their names say ---------------------------------------------


def test_simultaneous_events_share_one_window():
    sc = hover_flight(events=tuple(Event(At(3.0), AttachPayload(0.1 * (i + 1))) for i in range(3)))
    m = simulate(sc, log=False).metrics
    assert len(m["events"]) == 1
    ev = m["events"][0]
    assert ev["count"] == 3 and ev["time"] == 3.0 and ev["window"] == pytest.approx(3.0)
    assert ev["max_drop"] > 0 and math.isfinite(ev["theta1_settle_time"])


def test_experiment_windows_are_lift_off_and_release():
    m = simulate(scenarios.get("paper-experiment", seed=1), log=False).metrics
    assert [e["count"] for e in m["events"]] == [1] * len(m["events"])
    assert all(e["window"] > 1.0 for e in m["events"])


def test_overshoot_ends_at_the_next_event():
    # The paper simulation: the step at 1 s is the move; the payload at 15 s is an event whose
    # response (the recovery above z_d) is not overshoot of the step.
    r = simulate(scenarios.get("paper-simulation"))
    z, sp, t = r.state[:, 2], r.log["setpoint"][:, 2], r.t
    before = (t >= 1.0) & (t < 15.0)
    assert r.metrics["overshoot"]["z"] == pytest.approx(max(0.0, float(np.max(z[before] - sp[before]))), abs=1e-15)


def steady_error(t, x, sp, window=1.0, bins=10, min_hold=3.0):
    """The steady-state error as docs/metrics.md defines it: per hold of at least ``min_hold``
    s that follows a move, the mean |x - sp| over the samples of the hold's last ``bins`` whole
    bins of ``window / bins`` s and the bin being filled; the largest over the holds."""
    best, direction, prev, t0, held = 0.0, 0.0, None, None, []

    def close(t_end):
        nonlocal best
        if t0 is not None and t_end - t0 >= min_hold and direction != 0.0 and held:
            last = held[-1][0]
            vals = [v for i, v in held if i >= last - bins]
            best = max(best, sum(vals) / len(vals))

    for k in range(len(t)):
        if prev is not None and sp[k] != prev:
            close(t[k])
            direction, t0, held = (1.0 if sp[k] > prev else -1.0), None, []
        elif prev is not None and t0 is None:
            t0 = t[k]
        prev = sp[k]
        if t0 is not None:
            held.append((math.floor((t[k] - t0) / (window / bins)), abs(x[k] - sp[k])))
    close(t[-1] + (t[1] - t[0]))
    return best


def test_steady_error_is_the_mean_over_the_final_second():
    r = simulate(scenarios.get("paper-experiment", seed=1))
    for i, axis in enumerate("xyz"):
        want = steady_error(r.t, r.state[:, i], r.log["setpoint"][:, i])
        assert r.metrics["steady_error"][axis] == pytest.approx(want, rel=1e-9, abs=1e-15), axis
    assert r.metrics["steady_error"]["x"] > 0


def test_limits_in_a_scenario_file(tmp_path):
    from quadarc.scenario_file import load_scenario

    p = tmp_path / "tight.toml"
    # The payload at 15 s makes ARC dip 0.146 m: more than this file allows.
    p.write_text('base = "paper-simulation"\nduration = 20.0\n[limits]\nflyaway_distance = 0.1\n')
    sc = load_scenario(p)
    assert sc.limits == {"flyaway_distance": 0.1}
    r = fly(sc, "flyaway")
    assert 15.0 < r.metrics["outcome_time"] < 16.0
    p.write_text('base = "paper-simulation"\n[limits]\nmax_tilt = "steep"\n')
    with pytest.raises(TypeError, match="max_tilt"):
        simulate(load_scenario(p))

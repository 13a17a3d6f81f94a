"""The paper's experiment in simulation: event logic on the logs, both controllers flying it,
sensing and actuation options, the committed tuning, and scenario files."""

import numpy as np
import pytest

import quadarc
from quadarc import scenarios
from quadarc.scenario_file import ScenarioFileError, load_scenario
from quadarc.tuning import arc_outer_params, pid_params, tuned_gains

ATTACH = np.array([0.03, 0.0, -0.05])  # paper_experiment's default attachment point (body)
ANCHOR = np.array([0.03, 0.0, -0.15])  # where the object rests (floor_depth 0.15 below)
WIRE = 0.6


def rotation(phi, theta, psi):
    # R = Rz(ψ) Rx(φ) Ry(θ), eq. (2).
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    rz = np.array([[cp, -sp, 0], [sp, cp, 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, cf, -sf], [0, sf, cf]])
    ry = np.array([[ct, 0, st], [0, 1, 0], [-st, 0, ct]])
    return rz @ rx @ ry


@pytest.fixture(scope="module", params=["arc", "pid"])
def flight(request):
    return quadarc.simulate(scenarios.get("paper-experiment", controller=request.param))


def test_lift_off_when_the_wire_goes_taut(flight):
    s = flight.state
    k = int(np.argmax(flight.payload_mass > 0))
    assert k > 0
    dist = [np.linalg.norm(s[i, :3] + rotation(*s[i, 6:9]) @ ATTACH - ANCHOR) for i in (k - 1, k)]
    assert dist[0] < WIRE <= dist[1]
    assert flight.payload_mass[k] == 0.4
    # Midway up the 1 m climb, as the defaults are chosen for.
    assert 0.4 < s[k, 2] < 0.6
    assert flight.metrics["events"][0]["time"] == pytest.approx(flight.t[k])


def test_release_at_the_midpoint_of_the_return(flight):
    s, t = flight.state, flight.t
    k = int(np.argmax((t >= 18.0) & (flight.payload_mass == 0) & (np.arange(len(t)) > np.argmax(flight.payload_mass > 0))))
    assert s[k, 0] <= 0.5 < s[k - 1, 0]
    assert t[k] > 18.0
    assert np.all(flight.payload_mass[k:] == 0)
    assert len(flight.metrics["events"]) == 2


def test_both_controllers_fly_it_and_land(flight):
    m = flight.metrics
    assert not m["diverged"]
    assert m["max_tilt"] < 0.3
    s = flight.state
    assert s[-1, 2] == pytest.approx(0.0, abs=0.02)
    assert abs(s[-1, 0]) < 0.05 and abs(s[-1, 1]) < 0.05
    # Tracking through the move: within 5 cm of the filtered reference in x while airborne.
    air = (flight.t > 5) & (flight.t < 27)
    assert np.max(np.abs(flight.series("x") - flight.series("x_ref"))[air]) < 0.05


def test_the_controller_sees_the_estimates():
    flight = quadarc.simulate(scenarios.get("paper-experiment", controller="arc"))
    meas, state = flight.measurement, flight.state
    assert not np.array_equal(meas, state)
    # ARC's e1 = (measured z) − z_d, not the true z.
    np.testing.assert_allclose(flight.errors[:, 0], meas[:, 2] - flight.reference[:, 2, 0], atol=1e-12)
    # Motion capture lags by its latency plus up to one frame period less one control step,
    # so |p̂ − p| ≤ max|v|·(latency + 1/rate) + 5σ.
    d = quadarc.sensing_defaults()
    lag = d["mocap_latency"] + 1.0 / d["mocap_rate"]
    bound = np.max(np.abs(state[:, 3:6]), axis=0) * lag + 5 * d["mocap_position_noise"]
    assert np.all(np.max(np.abs(meas[:, :3] - state[:, :3]), axis=0) <= bound)
    # Attitude from the Kalman filter: within 0.02 rad once initialised.
    assert np.max(np.abs(meas[1000:, 6:9] - state[1000:, 6:9])) < 0.02


def test_noise_is_seeded():
    sc = scenarios.get("paper-experiment", duration=5.0)
    a, b = quadarc.simulate(sc), quadarc.simulate(sc)
    c = quadarc.simulate(sc.replace(seed=1))
    assert np.array_equal(a.state, b.state) and np.array_equal(a.measurement, b.measurement)
    assert not np.array_equal(a.measurement, c.measurement)


def test_rotor_lag_variant_delays_the_rotors():
    r = quadarc.simulate(scenarios.get("paper-experiment-rotor-lag", duration=5.0))
    assert not np.array_equal(r.w, r.w_applied)
    assert np.all(r.w_applied >= quadarc.rotor_lag_defaults()["idle"] - 1e-15)
    ideal = quadarc.simulate(scenarios.get("paper-experiment", duration=5.0))
    np.testing.assert_array_equal(ideal.w, ideal.w_applied)


def test_committed_tuning_is_consistent():
    tg = tuned_gains()
    assert tg["arc"]["params"] == pytest.approx(arc_outer_params(*tg["arc"]["poles"]))
    assert tg["pid"]["params"] == pytest.approx(pid_params(*tg["pid"]["poles"]))
    # Both respect the same effort bound on the tuning flight, and the optimiser improved on (or
    # kept) the defaults.
    for k in ("arc", "pid"):
        assert tg[k]["command_rate_rms"] <= tg["effort_bound_command_rate_rms"]
        assert tg[k]["cost"] <= tg[k]["cost_at_defaults"]
    sc = scenarios.get("paper-experiment", controller="pid")
    assert dict(sc.controller_params) == pytest.approx(tg["pid"]["params"])


def test_the_outer_pole_rule_is_the_cores():
    # tuning's outer-loop rule is the core's: at the default pole (1.5 rad/s) it gives both
    # controllers' default outer gains, bit for bit; another vehicle's g enters it.
    for d in (quadarc.arc_defaults(), quadarc.pid_defaults()):
        assert arc_outer_params(1.5) == {k: d[k] for k in ("kp", "ki", "kd")}
    light = quadarc.Vehicle.qball2().replace(g=1.62)
    d = quadarc.arc_defaults(light)
    assert quadarc._core.outer_triple_pole(1.5, light) == {k: d[k] for k in ("kp", "ki", "kd")}


def test_scenario_file_from_scratch(tmp_path):
    f = tmp_path / "hop.toml"
    f.write_text('''
name = "hop"
duration = 12.0
controller = "pid"
[setpoints.z]
initial = 0.0
changes = [{ kind = "step", at = 1.0, to = 0.5 }]
[[events]]
trigger = { kind = "time", t = 6.0 }
action = { kind = "attach", mass = 0.2 }
[controller_params]
kpz = 10.0
''')
    sc = load_scenario(f)
    assert sc.name == "hop" and sc.controller == "pid" and sc.controller_params == {"kpz": 10.0}
    r = quadarc.simulate(sc)
    assert r.metrics["events"][0]["time"] == pytest.approx(6.0)
    assert r.state[5000, 2] == pytest.approx(0.5, abs=0.01)


def test_scenario_file_with_a_base_and_unknown_keys(tmp_path):
    f = tmp_path / "base.toml"
    f.write_text('base = "paper-simulation"\nduration = 20.0\n[base_args]\npayload = 0.2\n')
    sc = load_scenario(f)
    assert sc.duration == 20.0 and sc.events[0].action.mass == 0.2
    bad = tmp_path / "bad.toml"
    bad.write_text('duration = 5.0\nwibble = 1\n')
    with pytest.raises(ScenarioFileError, match="wibble"):
        load_scenario(bad)
    bad.write_text('[[events]]\ntrigger = { kind = "time", t = 1.0, extra = 2 }\naction = { kind = "release" }\n')
    with pytest.raises(ValueError, match="extra"):
        load_scenario(bad)

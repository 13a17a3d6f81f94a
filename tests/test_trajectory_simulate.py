"""A trajectory of one's own flown by quadarc.simulate (Scenario(trajectory=...)): RotorPy's
own trajectories against the closed-form error of ARC's outer loop, the Rust loop against the
same loop stepped from Python, an object against the arrays sampled from it, the prefilter's own
output against the setpoint flight, logs and metrics, run files, and bad input."""

import json
import math
import pickle
import zipfile

import numpy as np
import pytest
from scipy import signal

import quadarc
from quadarc._json import to_json
from quadarc import At, AttachPayload, Channel, Event, Scenario, Step, reference
from quadarc.scenario_file import ScenarioFileError, scenario_from_dict, scenario_to_toml, with_key
from test_reference import Circle  # a minimal trajectory with RotorPy's interface, yawing at 0.1 rad/s

DT = 1e-3
#: The outer loop's design (crates/arc-core/src/control/outer.rs): s³ + g kd s² + g kp s + g ki
#: = (s + λ)³, so on the design model a reference r is tracked with the error s³/(s + λ)³ · r.
LAMBDA = 1.5


def at_start(traj, yaw=0.0):
    """An initial state at rest where the trajectory starts."""
    s = np.zeros(12)
    s[0:3] = traj.update(0.0)["x"]
    s[8] = yaw
    return tuple(s)


def rotorpy_circle(**kw):
    from rotorpy.trajectories.circular_traj import ThreeDCircularTraj

    return ThreeDCircularTraj(center=np.array([0.0, 0.0, 1.0]), radius=np.array([0.5, 0.5, 0.0]),
                              freq=np.array([0.1, 0.1, 0.0]), **kw)


def position_error(r):
    return np.linalg.norm(r.state[:, 0:3] - r.reference[:, 0:3, 0], axis=1)


def same_metrics(a, b, skip=()):
    """The same metrics, NaN equal to NaN (as JSON writes them)."""
    def plain(m):
        return json.dumps(to_json({k: v for k, v in m.items() if k not in skip}), sort_keys=True)
    assert plain(a) == plain(b)


def same_logs(a, b, skip=()):
    assert set(a.log) == set(b.log)
    for k in a.log:
        if k not in skip:
            assert np.array_equal(a.log[k], b.log[k], equal_nan=True), k


# RotorPy's own trajectories -------------------------------------------------------------------

def test_rotorpys_circle_is_tracked_with_the_outer_loops_closed_form_error():
    # r ω³/(ω² + λ²)^{3/2}: the gain of s³/(s + λ)³ at ω on a circle of radius r, the same for x
    # and y, a quarter turn apart, so the error vector has that constant length once the start
    # from rest has died out (e^{−λt}: 10 s is 15 time constants). Measured within 0.1 %
    # (2.88 cm; the same 2.9 cm as step by step in test_reference.py: it is the same flight).
    traj = rotorpy_circle()
    r = quadarc.simulate(Scenario(duration=20.0, trajectory=traj, initial_state=at_start(traj)))
    assert r.metrics["outcome"] == "ok"
    w = 2 * math.pi * 0.1
    want = 0.5 * w**3 / (w * w + LAMBDA**2) ** 1.5
    e = position_error(r)[10_000:]
    assert want == pytest.approx(0.028835, abs=1e-6)
    assert e.min() == pytest.approx(want, rel=5e-3) and e.max() == pytest.approx(want, rel=5e-3)


def test_the_flight_in_rust_is_the_loop_stepped_from_python():
    # The same samples, ArcController and Plant stepped by hand: the same bits.
    traj = rotorpy_circle()
    n = 3000
    s = np.array(at_start(traj))
    r = quadarc.simulate(Scenario(duration=n * DT, trajectory=traj, initial_state=tuple(s)))
    ctrl, plant = quadarc.ArcController(), quadarc.Plant(quadarc.Vehicle.qball2(), substeps=1)
    refs = reference.sample(traj, np.arange(n) * DT)
    states, ws = [], []
    for k in range(n):
        states.append(s)
        w = ctrl.step(s, refs[k], DT)
        ws.append(w)
        s = plant.step(s, w, DT)
    assert np.array_equal(r.state, np.array(states)) and np.array_equal(r.w, np.array(ws))
    assert np.array_equal(r.reference, refs)


def test_a_yaw_that_faces_forward_is_followed_counter_clockwise_about_z_up():
    # RotorPy's ForwardYaw: ψ = atan2(ẏ, ẋ), wrapped to (−π, π], turning at +ω on this
    # counter-clockwise circle, z up as the controllers' world: the vehicle turns the same way
    # (unwrapped yaw rate +ω) and follows the wrapped reference through its jumps of 2π.
    traj = rotorpy_circle(yaw_traj="forward")
    r = quadarc.simulate(Scenario(duration=20.0, trajectory=traj, initial_state=at_start(traj, yaw=math.pi / 2)))
    assert r.metrics["outcome"] == "ok"
    yaw_error = (r.state[:, 8] - r.reference[:, 3, 0] + math.pi) % (2 * math.pi) - math.pi
    assert np.abs(yaw_error[2000:]).max() < 0.01  # measured 1.8 mrad
    assert r.state[10_000:, 11].mean() == pytest.approx(2 * math.pi * 0.1, rel=1e-3)
    # In the heading frame the circle is a constant lateral acceleration, which the outer
    # loop's integral takes out: the error decays towards 0 instead of the 2.9 cm of a fixed
    # heading (measured 0.6 mm over the last 2 s).
    assert position_error(r)[18_000:].max() < 0.002


def test_a_minimum_snap_trajectory_is_tracked_as_the_outer_loops_design_predicts():
    # RotorPy's MinSnap from rest to rest, heading fixed: the error of each horizontal axis is
    # the reference through s³/(s + λ)³ (scipy's lsim), within 4 % of its peak (measured 2.2 %
    # and 0.7 %: the inner loops are not infinitely fast); the peak is 14 cm on this 1.1 m move
    # in 2.3 s, ARC's outer PID having no acceleration feed-forward.
    from rotorpy.trajectories.minsnap import MinSnap

    points = np.array([[0.0, 0.0, 1.0], [1.0, 0.5, 1.0]])
    traj = MinSnap(points, yaw_angles=np.zeros(2), v_avg=0.5, verbose=False)
    r = quadarc.simulate(Scenario(duration=8.0, trajectory=traj, initial_state=at_start(traj)))
    assert r.metrics["outcome"] == "ok"
    design = signal.lti([1.0, 0.0, 0.0, 0.0], np.poly([-LAMBDA] * 3))
    for axis in (0, 1):
        _, want, _ = signal.lsim(design, r.reference[:, axis, 0], r.t)
        got = r.reference[:, axis, 0] - r.state[:, axis]
        assert np.abs(got - want).max() < 0.04 * np.abs(want).max(), axis
    assert np.abs(r.reference[:, 0, 0] - r.state[:, 0]).max() == pytest.approx(0.143, abs=0.005)
    # After its end the trajectory holds its last point (RotorPy's update clips t): at rest there.
    np.testing.assert_allclose(r.reference[-1, :3, 0], points[1], atol=1e-12)
    np.testing.assert_allclose(r.reference[-1, :3, 1:], 0.0, atol=1e-12)


@pytest.mark.parametrize("controller, bound", [("pid", 0.04), ("px4", 0.04)])
def test_the_baselines_fly_a_trajectory_in_simulate_too(controller, bound):
    # The same circle: the PID shares ARC's outer loop (measured 2.8 cm), the PX4 baseline's
    # position P and velocity PID lag it a little more (3.0 cm); the step-by-step bound of ARC.
    traj = rotorpy_circle()
    r = quadarc.simulate(Scenario(duration=12.0, trajectory=traj, initial_state=at_start(traj), controller=controller))
    assert r.metrics["outcome"] == "ok"
    assert position_error(r)[5000:].max() < bound


# The same bits by every road ------------------------------------------------------------------

def arrays_of(traj, n, times=None):
    """The trajectory's flat outputs as arrays, sampled here by hand (not by quadarc)."""
    times = np.arange(n) * DT if times is None else times
    outs = [traj.update(float(t)) for t in np.arange(n) * DT]
    return {"t": times, **{k: np.array([o[k] for o in outs]) for k in outs[0]}}


def test_an_object_and_the_arrays_sampled_from_it_fly_the_same_bits():
    traj = Circle()
    sc = Scenario(duration=5.0, trajectory=traj, initial_state=at_start(traj), events=(Event(At(2.0), AttachPayload(0.3)),))
    a = quadarc.simulate(sc)
    n = 5000
    b = quadarc.simulate(sc.replace(trajectory=arrays_of(traj, n)))
    same_logs(a, b)
    same_metrics(a.metrics, b.metrics)
    # Times from linspace (within rounding of the grid), arrays longer than the flight (the rest
    # not read), plain lists: the same flight.
    longer = arrays_of(traj, n + 700, np.linspace(0.0, (n + 699) * DT, n + 700))
    same_logs(a, quadarc.simulate(sc.replace(trajectory=longer)))
    lists = {k: v.tolist() for k, v in arrays_of(traj, n).items()}
    same_logs(a, quadarc.simulate(sc.replace(trajectory=lists)))


@pytest.fixture(scope="module")
def paper():
    """The paper's simulation and the reference its prefilter gives, stepped from Python with
    quadarc.ReferenceFilter (the setpoint held over each step: the step lies on the grid)."""
    sc = quadarc.scenarios.get("paper-simulation")
    (step,) = sc.z.changes
    n = reference.periods(sc.duration, sc.dt)
    f = quadarc.ReferenceFilter(sc.filter_bandwidth, sc.dt, initial=[sc.x.initial, sc.y.initial, sc.z.initial, 0.0])
    k_step = round(step.at / sc.dt)
    refs = np.empty((n, 4, 4))
    for k in range(n):
        refs[k] = f.reference
        f.step([0.0, 0.0, step.to if k >= k_step else sc.z.initial, 0.0])
    return sc, refs


@pytest.mark.parametrize("controller", ["arc", "pid", "px4"])
def test_the_prefilters_own_output_as_a_trajectory_flies_the_setpoint_flight(paper, controller):
    sc, refs = paper
    sc = sc.replace(controller=controller)
    want = quadarc.simulate(sc)
    np.testing.assert_array_equal(want.reference, refs)  # ReferenceFilter is the scenarios' prefilter
    got = quadarc.simulate(sc.replace(z=Channel(), trajectory=reference.flat_arrays(refs, sc.dt)))
    # Every log array the same bits but the setpoints: the step for the one, the filtered
    # reference for the other (a trajectory is its own setpoint).
    same_logs(want, got, skip=("setpoint",))
    np.testing.assert_array_equal(got.setpoint, refs[:, :, 0])
    # So are the metrics, but overshoot and steady-state error, measured against the setpoints.
    same_metrics(got.metrics, want.metrics, skip=("overshoot", "steady_error"))
    if controller == "arc":
        assert got.metrics["events"][0]["max_drop"] == pytest.approx(0.1462, rel=0.01)


# Logs, metrics, files, sweeps -----------------------------------------------------------------

def test_the_log_and_the_metrics_are_the_trajectorys():
    traj = Circle()
    sc = Scenario(duration=16.0, trajectory=traj, initial_state=at_start(traj),
                  events=(Event(At(10.0), AttachPayload(0.4)),))
    r = quadarc.simulate(sc)
    for k in (0, 1, 4321, 15_999):
        flat = traj.update(k * DT)
        for j, key in enumerate(("x", "x_dot", "x_ddot", "x_dddot")):
            np.testing.assert_array_equal(r.reference[k, :3, j], flat[key])
        np.testing.assert_array_equal(r.reference[k, 3], [flat["yaw"], flat["yaw_dot"], 0.0, 0.0])
    np.testing.assert_array_equal(r.setpoint, r.reference[:, :, 0])
    # The metrics the core accumulated, again from the log.
    e = r.state[:, [0, 1, 2, 8]] - r.reference[:, :, 0]
    for i, ch in enumerate(("x", "y", "z", "psi")):
        assert r.metrics["rms_error"][ch] == pytest.approx(np.sqrt(np.mean(e[:, i] ** 2)), rel=1e-12)
        assert r.metrics["max_abs_error"][ch] == np.abs(e[:, i]).max()
    after = r.t >= 10.0
    (ev,) = r.metrics["events"]
    assert ev["max_drop"] == (r.reference[after, 2, 0] - r.state[after, 2]).max() > 0.0
    assert math.isfinite(ev["theta1_settle_time"]) and r.metrics["outcome"] == "ok"


def test_a_run_stores_its_trajectory_sampled_and_flies_the_same_bits_again(tmp_path):
    traj = Circle()
    sc = Scenario(duration=3.0, trajectory=traj, initial_state=at_start(traj))
    r = quadarc.simulate(sc, record_every=7)
    p = r.save(tmp_path / "circle")
    with zipfile.ZipFile(p) as zf:
        meta = json.loads(zf.read("run.json"))
        assert meta["version"] == 4 and "trajectory" not in meta["scenario"]
        assert {e["key"] for e in meta["trajectory"]} == {"t", "x", "x_dot", "x_ddot", "x_dddot", "yaw", "yaw_dot",
                                                          "yaw_ddot"}
    back = quadarc.FlightResult.load(p)
    assert back.scenario.replace(trajectory=None) == sc.replace(trajectory=None)
    np.testing.assert_array_equal(back.scenario.trajectory["x"][1234], traj.update(1.234)["x"])
    again = quadarc.simulate(back.scenario, record_every=back.info["log_every"])
    same_logs(r, again)
    same_metrics(again.metrics, r.metrics)
    from quadarc.cli import replay_differences
    assert replay_differences(back) == []
    # A run without a trajectory has no trajectory members; its vehicle's rotor radius makes it
    # version 4 (the lowest that holds it) all the same.
    q = quadarc.simulate(Scenario(duration=0.1)).save(tmp_path / "plain")
    with zipfile.ZipFile(q) as zf:
        meta = json.loads(zf.read("run.json"))
        assert meta["version"] == 4 and "trajectory" not in meta


class Drifting:
    """A trajectory object with state: each call moves it 1 µm further (a user's object may
    hold state; sampling it twice would not give the same samples)."""

    def __init__(self):
        self.calls = 0

    def update(self, t):
        self.calls += 1
        return Circle().update(t) | {"x": Circle().update(t)["x"] + 1e-6 * self.calls}


def test_a_run_stores_the_samples_its_flight_read(tmp_path):
    traj = Drifting()
    sc = Scenario(duration=1.0, trajectory=traj, initial_state=at_start(Circle()))
    r = quadarc.simulate(sc)
    assert traj.calls == 1000
    back = quadarc.FlightResult.load(r.save(tmp_path / "drift"))
    assert traj.calls == 1000, "saving did not sample the object again"
    np.testing.assert_array_equal(back.scenario.trajectory["x"], r.reference[:, :3, 0])
    same_logs(r, quadarc.simulate(back.scenario))
    assert r.decimated(10).flown_trajectory is r.flown_trajectory
    with pytest.raises(ValueError, match="flown_trajectory needs a scenario with a trajectory"):
        quadarc.FlightResult("x", {}, None, None, Scenario(), flown_trajectory=np.zeros((3, 4, 4)))


def test_a_scenario_file_cannot_hold_a_trajectory_and_says_so():
    sc = Scenario(duration=1.0, trajectory=Circle())
    with pytest.raises(ValueError, match="^trajectory: a scenario file cannot hold"):
        scenario_to_toml(sc)
    with pytest.raises(ScenarioFileError, match="^trajectory: a scenario file cannot give"):
        scenario_from_dict({"duration": 1.0, "trajectory": [1.0]})
    # A key path changes the rest and keeps the trajectory.
    changed = with_key(sc, "vehicle.mass", 1.0)
    assert changed.trajectory is sc.trajectory and changed.vehicle.mass == 1.0


def test_scenarios_with_trajectories_compare_pickle_and_sweep():
    traj = Circle()
    arrays = arrays_of(traj, 2000)
    sc = Scenario(duration=2.0, trajectory=arrays, initial_state=at_start(traj))
    assert sc == sc.replace(trajectory={k: v.copy() for k, v in arrays.items()})
    assert sc != sc.replace(trajectory={**arrays, "yaw": arrays["yaw"] + 1e-9})
    assert sc != sc.replace(trajectory=traj) and sc.replace(trajectory=traj) == sc.replace(trajectory=traj)
    assert pickle.loads(pickle.dumps(sc)) == sc
    # Other fields as the dataclass compared them: the same object is equal to itself.
    state = np.zeros(12)
    assert Scenario(initial_state=state) == Scenario(initial_state=state)
    table = quadarc.sweep(sc, {"controller": ["arc", "pid"]})
    for i, c in enumerate(["arc", "pid"]):
        m = quadarc.simulate(sc.replace(controller=c), log=False).metrics
        assert table["rms_error_x"][i] == m["rms_error"]["x"] and table["outcome"][i] == m["outcome"]


# Bad input ------------------------------------------------------------------------------------

class Returns:
    """update(t) returning the circle's flat output changed by ``change(t, flat)``."""

    def __init__(self, change):
        self.change = change

    def update(self, t):
        return self.change(t, Circle().update(t))


def flies(trajectory, duration=0.05, **kw):
    return quadarc.simulate(Scenario(duration=duration, trajectory=trajectory, **kw), log=False)


@pytest.mark.parametrize("trajectory, exc, pattern", [
    (object(), TypeError, r"trajectory must be an object with update\(t\).*or a mapping of arrays"),
    (np.zeros((50, 4, 4)), TypeError, "trajectory must be an object with update"),
    (Returns(lambda t, f: [1.0]), TypeError, r"trajectory.update\(t\) at sample 0 \(t = 0.0 s\): flat output must be a dict"),
    (Returns(lambda t, f: {k: v for k, v in f.items() if k != "x_dot"}), ValueError, r"sample 0 .*no 'x_dot'"),
    (Returns(lambda t, f: f | {"yaw": math.nan} if t >= 0.012 else f), ValueError,
     r"sample 12 \(t = 0.012 s\): flat output must be finite; not finite: yaw"),
    (Returns(lambda t, f: f | {"x": np.zeros(2)} if t > 0.0 else f), ValueError, r"sample 1 .*'x' must have shape \(3,\)"),
    (Returns(lambda t, f: f | {"x_ddot": "fast"}), TypeError, r"sample 0 .*'x_ddot' must be numbers, got str"),
])
def test_a_bad_trajectory_object_is_refused_naming_the_sample(trajectory, exc, pattern):
    with pytest.raises(exc, match=pattern):
        flies(trajectory)


def good_arrays(n=50):
    return arrays_of(Circle(), n)


@pytest.mark.parametrize("change, exc, pattern", [
    (lambda a: {k: v for k, v in a.items() if k != "t"}, ValueError, "trajectory has no 't'"),
    (lambda a: {k: v for k, v in a.items() if k != "yaw_dot"}, ValueError, "trajectory has no 'yaw_dot'"),
    (lambda a: a | {"xdot": a["x_dot"]}, ValueError, "trajectory has keys it does not know: xdot"),
    (lambda a: a | {"x": a["x"][:, :2]}, ValueError, r"trajectory\['x'\] must have shape \(50, 3\), got \(50, 2\)"),
    (lambda a: a | {"x_dot": a["x_dot"][:40]}, ValueError, r"trajectory\['x_dot'\] must have shape \(50, 3\), got \(40, 3\)"),
    (lambda a: a | {"yaw": np.where(np.arange(50) == 17, np.inf, a["yaw"])}, ValueError,
     r"trajectory\['yaw'\]\[17\] must be finite, got inf"),
    (lambda a: a | {"x_ddot": np.where(np.arange(50)[:, None] == 3, np.nan, a["x_ddot"])}, ValueError,
     r"trajectory\['x_ddot'\]\[3\] must be finite"),
    (lambda a: a | {"x_ddddot": np.full((50, 3), np.nan)}, ValueError, r"trajectory\['x_ddddot'\]\[0\] must be finite"),
    (lambda a: a | {"t": a["t"] * 1.01}, ValueError, r"trajectory\['t'\] must be the control grid .*t\[1\] = 0.00101"),
    (lambda a: a | {"t": a["t"] + 0.5}, ValueError, r"t\[0\] = 0.5, not 0.0"),
    (lambda a: {k: v[:30] for k, v in a.items()}, ValueError, r"trajectory ends at t = 0.029 s \(30 samples\): the flight "
                                                               r"needs one sample per control period, 50"),
    (lambda a: a | {"t": []}, ValueError, "trajectory is empty"),
    (lambda a: a | {"t": a["t"].reshape(5, 10)}, ValueError, r"trajectory\['t'\] must have shape \(n,\)"),
    (lambda a: a | {"yaw": a["yaw"].astype(complex)}, TypeError, r"trajectory\['yaw'\] must be numbers, got ndarray of dtype complex"),
    (lambda a: a | {"x": [[1.0, 2.0]] * 49 + [[1.0]]}, TypeError, r"trajectory\['x'\] must be numbers, got list"),
])
def test_bad_trajectory_arrays_are_refused_naming_the_key_and_the_index(change, exc, pattern):
    with pytest.raises(exc, match=pattern):
        flies(change(good_arrays()))


def test_a_trajectory_beside_setpoint_channels_is_refused_naming_the_channel():
    with pytest.raises(ValueError, match=r"^z: a scenario with a trajectory flies it instead of the setpoints"):
        flies(Circle(), z=Channel(0.0, (Step(1.0, 1.0),)))
    with pytest.raises(ValueError, match="^psi: "):
        quadarc.scenarios.get("paper-simulation").replace(z=Channel(), psi=Channel(0.3), trajectory=Circle()).to_spec()


def test_the_core_checks_what_it_is_given_too():
    # The spec quadarc._core flies, as Scenario.to_spec makes it: (n, 16) rows, each finite.
    spec = Scenario(duration=0.05, trajectory=Circle()).to_spec()
    bad = spec["trajectory"].copy()
    bad[7, 9] = math.nan
    with pytest.raises(quadarc.ParameterError, match=r"trajectory\[7\] \(z, derivative 1\) must be finite, got NaN"):
        quadarc._core.fly(spec | {"trajectory": bad})
    with pytest.raises(quadarc.ShapeError, match=r"trajectory must have shape \(n, 16\)"):
        quadarc._core.fly(spec | {"trajectory": np.zeros((50, 4, 4))})
    with pytest.raises(quadarc.ParameterError, match=r"trajectory samples \(one per control period of the flight\) "
                                                     r"must lie in \[50, inf\], got 49"):
        quadarc._core.fly(spec | {"trajectory": spec["trajectory"][:49]})
    assert quadarc._core.fly(spec | {"trajectory": spec["trajectory"][:50]})["metrics"]["steps"] == 50

"""Bad input at quadarc._core's classes and functions (Vehicle, Payload, Plant, ArcController,
the defaults, outer_triple_pole); the contract is in tests/bad_input.py."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import quadarc
from bad_input import (QBALL2, FailingFloat, FloatLike, InterruptingFloat, InterruptingIndex, arc_params, junk, mostly, number,
                       outcome, raises_naming, rows, vector)

HOVER = quadarc.hover_command(QBALL2)


def check_vector_result(v, n):
    assert isinstance(v, np.ndarray) and v.dtype == np.float64 and v.shape == (n,)


# Vehicle, Payload ---------------------------------------------------------------------------

VEHICLE_KW = dict(mass=1.73, inertia=[0.3, 0.3, 0.4], ct=12.0, cq=0.4, arm=0.2, g=9.81)


def inertia():
    spd = st.lists(st.floats(0.01, 2.0), min_size=3, max_size=3).flatmap(
        lambda d: st.floats(-0.3, 0.3).map(lambda r: (np.diag(d) + r * min(d) * (np.ones((3, 3)) - np.eye(3)) / 2).tolist()))
    return mostly(st.one_of(st.lists(st.floats(0.01, 2.0), min_size=3, max_size=3), spd),
                  vector(3, -1.0, 2.0), rows(3, -1.0, 1.0),
                  st.lists(st.lists(st.floats(-1, 1), min_size=3, max_size=3), min_size=3, max_size=3),
                  st.just([[0.3, 0.1, 0.0], [0.0, 0.3, 0.0], [0.0, 0.0, 0.4]]))


@given(mass=number(0.01, 10), inertia=inertia(), ct=number(0.01, 50), cq=number(0.01, 5), arm=number(0.01, 1),
       g=number(0.01, 20), drop=mostly(st.none(), st.sampled_from(["mass", "ct", "g"])))
def test_vehicle_constructor(mass, inertia, ct, cq, arm, g, drop):
    kw = dict(mass=mass, inertia=inertia, ct=ct, cq=cq, arm=arm, g=g)
    if drop:
        del kw[drop]
    v, err = outcome(quadarc.Vehicle, **kw)
    if err is None:
        assert drop in (None, "g")
        assert all(math.isfinite(x) and x > 0 for x in (v.mass, v.ct, v.cq, v.arm, v.g))
        assert np.all(np.isfinite(v.inertia)) and np.all(np.linalg.eigvalsh(v.inertia) > 0)
        assert all(math.isfinite(t) for t in v.theta)


@given(kw=st.dictionaries(mostly(st.sampled_from(["mass", "ct", "cq", "arm", "g"]), st.just("bogus")),
                          number(0.01, 10), max_size=3).flatmap(
           lambda d: st.fixed_dictionaries({}, optional={"inertia": inertia()}).map(lambda i: {**d, **i})),
       positional=mostly(st.just(False), st.just(True)))
def test_vehicle_replace(kw, positional):
    v, err = outcome(QBALL2.replace, *([1.0] if positional else []), **kw)
    if err is None:
        assert isinstance(v, quadarc.Vehicle) and not positional and "bogus" not in kw


@given(mass=number(0, 5), offset=mostly(vector(3, -1, 1), st.none()))
def test_payload_constructor(mass, offset):
    p, err = outcome(quadarc.Payload, mass, offset=offset)
    if err is None:
        assert math.isfinite(p.mass) and p.mass >= 0 and all(math.isfinite(o) for o in p.offset)


# Plant --------------------------------------------------------------------------------------

@given(vehicle=mostly(st.just(QBALL2), junk),
       substeps=mostly(st.integers(1, 8), st.integers(-3, 0), st.sampled_from([2**32 - 1, 2**32, 2**70, 1.0, 1.5, True, "2", None])),
       ground=mostly(st.booleans(), st.sampled_from([np.bool_(False), 0, 1, "yes", None])))
def test_plant_constructor(vehicle, substeps, ground):
    p, err = outcome(quadarc.Plant, vehicle, substeps=substeps, ground=ground)
    if err is None:
        assert 1 <= p.substeps < 2**32 and p.ground == bool(ground) and p.payload is None


def plant_calls():
    state = vector(12, -10, 10)
    w = vector(4, -0.5, 1.5)
    dt = st.one_of(st.floats(1e-4, 0.02), number(-1, 1))
    payload = st.one_of(st.builds(quadarc.Payload, st.floats(0, 2), st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3)),
                        st.just(quadarc.Payload(1e300)), junk)
    return st.one_of(
        st.tuples(st.just("derivative"), st.tuples(state, w)),
        st.tuples(st.just("step"), st.tuples(state, w, dt)),
        st.tuples(st.just("simulate"), st.tuples(state, rows(4, -0.5, 1.5), dt)),
        st.tuples(st.just("attach"), st.tuples(payload)),
        st.tuples(st.just("release"), st.tuples()),
        st.tuples(st.just("set_disturbance"), st.tuples(st.one_of(st.none(), vector(3)), st.one_of(st.none(), vector(3)))),
    )


@given(substeps=st.integers(1, 3), ground=st.booleans(), calls=st.lists(plant_calls(), min_size=1, max_size=6))
def test_plant_methods(substeps, ground, calls):
    p = quadarc.Plant(QBALL2, substeps=substeps, ground=ground)
    for name, args in calls:
        r, err = outcome(getattr(p, name), *args)
        if err is None and name in ("derivative", "step"):
            check_vector_result(r, 12)
        if err is None and name == "simulate":
            assert r.shape == (len(np.asarray(args[1])) + 1, 12)
        # The plant stays consistent whatever was refused.
        assert math.isfinite(p.total_mass) and all(math.isfinite(t) for t in p.theta_true)


@given(state=st.one_of(vector(12, -10, 10), rows(12, -10, 10)))
def test_to_paper_state(state):
    r, err = outcome(quadarc.to_paper_state, state)
    if err is None:
        assert r.dtype == np.float64 and r.shape[-1] == 12


@given(arg=st.one_of(st.just(QBALL2), junk), fn=st.sampled_from(
    [quadarc.hover_command, quadarc.arc_defaults, quadarc.pid_defaults]))
def test_functions_of_a_vehicle(arg, fn):
    r, err = outcome(fn, arg)
    if err is None:
        assert arg is QBALL2 or (arg is None and fn is not quadarc.hover_command)


@given(args=st.lists(junk, max_size=2), fn=st.sampled_from(
    [quadarc.sensing_defaults, quadarc.rotor_lag_defaults, quadarc.arc_defaults, quadarc.pid_defaults]))
def test_defaults_take_no_junk(args, fn):
    r, err = outcome(fn, *args)
    if err is None:
        assert isinstance(r, dict) and r


@given(pole=number(0.01, 10), vehicle=mostly(st.sampled_from([None, QBALL2]), junk))
def test_outer_triple_pole(pole, vehicle):
    r, err = outcome(quadarc._core.outer_triple_pole, pole, vehicle)
    if err is None:
        assert sorted(r) == ["kd", "ki", "kp"] and all(math.isfinite(v) for v in r.values())
        assert r["kp"] > 0 and r["kd"] > 0 and r["ki"] >= 0


# ArcController ------------------------------------------------------------------------------

@given(vehicle=mostly(st.sampled_from([None, QBALL2]), junk), params=arc_params())
def test_arc_controller_constructor(vehicle, params):
    c, err = outcome(quadarc.ArcController, vehicle, **params)
    if err is None:
        cfg = c.config
        lo, hi = np.array(cfg["theta_min"]), np.array(cfg["theta_max"])
        assert np.all(lo > 0) and np.all(lo < hi)
        assert all(cfg[f"gamma{i}"] >= 0 for i in range(1, 5))


def reference():
    return st.one_of(
        st.lists(st.lists(st.floats(-5, 5), min_size=4, max_size=4), min_size=4, max_size=4),
        rows(4, -5, 5), vector(16, -5, 5), st.just(np.full((4, 4), np.nan)))


@given(steps=st.lists(st.tuples(vector(12, -5, 5), reference(), st.one_of(st.floats(1e-4, 0.05), number(-1, 1))),
                      min_size=1, max_size=8))
def test_arc_controller_step(steps):
    c = quadarc.ArcController()
    lo, hi = QBALL2.theta_bounds
    for state, ref, dt in steps:
        w, err = outcome(c.step, state, ref, dt)
        if err is None:
            check_vector_result(w, 4)
            assert np.all(np.isfinite(w)) and np.all((w >= 0) & (w <= 1))
        assert all(a <= t <= b for a, t, b in zip(lo, c.theta_hat, hi))
        st_ = c.status
        assert isinstance(st_["flags"], list) and all(np.isfinite(st_["w"]))
    c.reset()
    assert c.theta_hat == QBALL2.theta


# Example tests: each listed case, and the message names the argument -------------------------

@pytest.mark.parametrize("field, value, exc", [
    ("mass", 0.0, ValueError), ("mass", -1.73, ValueError), ("mass", math.nan, ValueError), ("mass", "1.73", TypeError),
    ("mass", None, TypeError), ("mass", True, TypeError), ("mass", 10**400, ValueError), ("ct", -12.0, ValueError),
    ("cq", 0.0, ValueError), ("arm", math.inf, ValueError), ("g", -9.81, ValueError), ("g", object(), TypeError),
    ("inertia", [0.3, -0.3, 0.4], ValueError), ("inertia", [[0.3, 0.1, 0], [0, 0.3, 0], [0, 0, 0.4]], ValueError),
    ("inertia", np.zeros((2, 2)), quadarc.ShapeError), ("inertia", np.zeros((1,) * 32), quadarc.ShapeError),
    ("inertia", np.ones(3, dtype=complex), TypeError), ("inertia", "0.3", TypeError), ("inertia", None, TypeError),
])
def test_vehicle_errors_name_the_parameter(field, value, exc):
    raises_naming(exc, quadarc.Vehicle, **{**VEHICLE_KW, field: value}, names=field)
    if value is not None:  # replace(x=None) keeps x
        raises_naming(exc, QBALL2.replace, **{field: value}, names=field)


def test_payload_errors_name_the_parameter():
    raises_naming(ValueError, quadarc.Payload, -0.1, names="mass")
    raises_naming(TypeError, quadarc.Payload, "0.4", names="mass")
    raises_naming(quadarc.ShapeError, quadarc.Payload, 0.4, offset=[0, 0], names="offset")
    raises_naming(ValueError, quadarc.Payload, 0.4, offset=[0, 0, math.inf], names="offset")
    raises_naming(ValueError, quadarc.Payload, 1e300, offset=[1e300, 0, 0], names="offset")


def test_plant_errors_name_the_argument():
    p = quadarc.Plant(QBALL2)
    s = np.zeros(12)
    raises_naming(TypeError, quadarc.Plant, "qball2", names="vehicle")
    raises_naming(ValueError, quadarc.Plant, QBALL2, substeps=0, names="substeps")
    raises_naming(ValueError, quadarc.Plant, QBALL2, substeps=2**70, names="substeps")
    raises_naming(TypeError, quadarc.Plant, QBALL2, substeps=1.5, names="substeps")
    raises_naming(TypeError, quadarc.Plant, QBALL2, ground="no", names="ground")
    raises_naming(TypeError, p.attach, 0.4, names="payload")
    raises_naming(ValueError, p.set_disturbance, force=[math.nan, 0, 0], names="force")
    raises_naming(quadarc.ShapeError, p.set_disturbance, torque=[0, 0], names="torque")
    for dt in (0.0, -1e-3, math.nan, math.inf):
        raises_naming(ValueError, p.step, s, [HOVER] * 4, dt, names="dt")
        raises_naming(ValueError, p.simulate, s, np.full((3, 4), HOVER), dt, names="dt")
    raises_naming(TypeError, p.step, s, [HOVER] * 4, "1e-3", names="dt")
    raises_naming(quadarc.ShapeError, p.step, np.zeros(11), [HOVER] * 4, 1e-3, names="state")
    raises_naming(quadarc.ShapeError, p.step, s, [HOVER] * 3, 1e-3, names="w")
    raises_naming(ValueError, p.step, s, [math.nan] * 4, 1e-3, names="w")
    raises_naming(ValueError, p.derivative, np.full(12, math.inf), [HOVER] * 4, names="state")
    raises_naming(TypeError, p.derivative, ["a"] * 12, [HOVER] * 4, names="state")
    raises_naming(ValueError, p.simulate, np.full(12, math.nan), np.full((3, 4), HOVER), 1e-3, names="state0")
    raises_naming(quadarc.ShapeError, p.simulate, s, np.zeros((3, 3)), 1e-3, names="w_sequence")
    raises_naming(ValueError, p.simulate, s, [[HOVER] * 4, [math.nan] * 4], 1e-3, names="w_sequence[1]")
    # Huge arrays: a broadcast view of 10^12 rows is refused, not copied (nor a crash).
    raises_naming(quadarc.ShapeError, p.simulate, s, np.broadcast_to(HOVER, (2**40, 4)), 1e-3, names="w_sequence")
    raises_naming(quadarc.ShapeError, quadarc.to_paper_state, np.broadcast_to(0.0, (2**40, 12)), names="state")
    raises_naming(quadarc.ShapeError, quadarc.to_paper_state, np.broadcast_to(1, (2**40, 12)), names="state")
    raises_naming(quadarc.ShapeError, quadarc.to_paper_state, np.zeros((2, 2, 12)), names="state")
    raises_naming(TypeError, quadarc.hover_command, None, names="vehicle")
    raises_naming(TypeError, quadarc.arc_defaults, "qball2", names="vehicle")
    raises_naming(TypeError, quadarc.pid_defaults, 1, names="vehicle")
    # A payload that overflows with this vehicle is refused and the plant left as it was.
    p.attach(quadarc.Payload(0.4))
    raises_naming(ValueError, p.attach, quadarc.Payload(1e308, offset=[0.5, 0, 0]), names="payload")
    assert p.payload == quadarc.Payload(0.4)


@pytest.mark.parametrize("params, names, exc", [
    ({"theta_min": [8, 9, 9, 1.2], "theta_max": [5, 6, 6, 0.8]}, ["theta_min", "theta_max"], ValueError),
    ({"theta_min": [7, 8, 8, 1], "theta_max": [7, 8, 8, 1], "theta0": [7, 8, 8, 1]}, ["theta_min", "theta_max"], ValueError),
    ({"gamma1": -1.0}, "gamma1", ValueError), ({"gamma4": -1e-9}, "gamma4", ValueError),
    ({"k1": 0.0}, "k1", ValueError), ({"eps2": math.nan}, "eps2", ValueError), ({"k2": "2"}, "k2", TypeError),
    ({"k2": None}, "k2", TypeError), ({"k2": [2.0]}, "k2", TypeError), ({"k2": True}, "k2", TypeError),
    ({"k2": 10**400}, "k2", ValueError), ({"theta0": [1, 2, 3]}, "theta0", quadarc.ShapeError),
    ({"theta_min": "low"}, "theta_min", TypeError), ({"k3": 1.0}, "k3", TypeError),
    ({"land_detector": 1}, "land_detector", TypeError), ({"tilt_max": 2.0}, "tilt_max", ValueError),
])
def test_arc_controller_errors_name_the_parameter(params, names, exc):
    raises_naming(exc, quadarc.ArcController, **params, names=names)


def test_arc_controller_step_errors_name_the_argument():
    c = quadarc.ArcController()
    r = np.zeros((4, 4))
    raises_naming(TypeError, quadarc.ArcController, "qball2", names="vehicle")
    raises_naming(quadarc.ShapeError, c.step, np.zeros(11), r, 1e-3, names="state")
    raises_naming(quadarc.ShapeError, c.step, np.zeros(12), np.zeros(16), 1e-3, names=["reference", "(4, 4)"])
    raises_naming(quadarc.ShapeError, c.step, np.zeros(12), np.broadcast_to(0.0, (2**40, 4)), 1e-3, names="reference")
    raises_naming(TypeError, c.step, np.zeros(12), r, "1e-3", names="dt")
    raises_naming(TypeError, c.step, np.zeros(12), r, None, names="dt")
    raises_naming(TypeError, c.step, ["x"] * 12, r, 1e-3, names="state")


@pytest.mark.parametrize("dt", [0.0, -1e-3, math.nan, math.inf, -math.inf])
def test_arc_controller_step_with_a_bad_dt_holds_the_command(dt):
    # A bad sample interval is a run-time fault, not a programming error: documented safe
    # behaviour (core: control/supervisor.rs), nothing updated, the previous command held.
    c = quadarc.ArcController()
    s = np.zeros(12)
    s[2] = 0.9
    ref = np.zeros((4, 4))
    ref[2, 0] = 1.0
    w0 = c.step(s, ref, 1e-3)
    th = c.theta_hat
    w = c.step(s, ref, dt)
    np.testing.assert_array_equal(w, w0)
    assert "input_rejected" in c.status["flags"] and c.theta_hat == th


def test_outer_triple_pole_errors_name_the_argument():
    f = quadarc._core.outer_triple_pole
    for pole in (0.0, -1.5, math.nan, math.inf, 1e-200, 1e200):
        raises_naming(quadarc.ParameterError, f, pole, names="pole")
    for pole in ("1.5", None, True, [1.5]):
        raises_naming(TypeError, f, pole, names="pole")
    raises_naming(TypeError, f, 1.5, "qball2", names="vehicle")


# Issue 17, the second pass: an interrupted conversion is an interrupt -------------------------

@pytest.mark.parametrize("call", [
    lambda: quadarc.ArcController(QBALL2, k1=InterruptingFloat()),
    lambda: quadarc.Vehicle(**{**VEHICLE_KW, "mass": InterruptingFloat()}),
    lambda: QBALL2.replace(arm=InterruptingFloat()),
    lambda: quadarc.Payload(InterruptingFloat()),
    lambda: quadarc.Plant(QBALL2).step(np.zeros(12), [HOVER] * 4, InterruptingFloat()),
    lambda: quadarc.Plant(QBALL2, substeps=InterruptingIndex()),
], ids=["gain", "vehicle", "replace", "payload", "dt", "substeps"])
def test_a_keyboard_interrupt_in_a_conversion_propagates(call):
    with pytest.raises(KeyboardInterrupt):
        call()


def test_objects_with_float_are_numbers_and_failing_ones_type_errors():
    assert quadarc.ArcController(QBALL2, k1=FloatLike(2.0)).config["k1"] == 2.0
    raises_naming(TypeError, quadarc.ArcController, QBALL2, k1=FailingFloat(), names="k1")
    raises_naming(TypeError, quadarc.Plant, QBALL2, substeps=FailingFloat(), names="substeps")

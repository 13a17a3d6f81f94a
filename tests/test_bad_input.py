"""Issue 7: bad input at every public Python entry point.

The contract, checked by `outcome` for every call below: a call either succeeds, or raises a
ValueError or a TypeError (subclasses included: quadarc.ParameterError, quadarc.ShapeError,
ScenarioFileError) with a message. Never a PanicException (pyo3_runtime.PanicException derives
from BaseException), never a crash, never another exception type. Two documented exceptions to
the form of an outcome: ``load_scenario`` of a path that cannot be read raises the system's
OSError (FileNotFoundError, IsADirectoryError), and ``cli.main`` exits through argparse
(SystemExit 2 with the usage on stderr) for a malformed command line and returns 2 after
"quadarc: error: ..." for a bad value.

Bad *values* in a control step (a non-finite measurement or reference, dt not finite and > 0)
are not input errors: a flight controller meets them at run time, and ArcController.step gives
its documented safe behaviour instead (finite commands in [0, 1], the previous command held,
`input_rejected` in the status's flags). Tested below too.

The hypothesis tests throw generated inputs (right and wrong types, shapes and dtypes, NaN and
inf, zero, negative, huge and tiny values, huge integers, arrays of many dimensions and broadcast
views of 10¹² rows, unknown names and keys) at each function; the example tests check that the
message names the argument. Known bugs whose fix lies outside the Python layer and the binding
(scenarios.py, sweep, arc-core) are xfail(strict) tests at the end, with the inputs they need
left out of the generated ones.
"""

from __future__ import annotations

import contextlib
import io
import math
import numbers
import os
import subprocess
import sys
import tempfile
import warnings
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import quadarc
from quadarc import (
    AltitudeAbove,
    At,
    AttachPayload,
    Channel,
    Disturb,
    Event,
    FlightResult,
    Ramp,
    ReleasePayload,
    RotorEfficiency,
    Scenario,
    Step,
    Taut,
    XBelow,
    scenarios,
)
from quadarc import cli
from quadarc.scenario_file import ScenarioFileError, load_scenario, scenario_from_dict

QBALL2 = quadarc.Vehicle.qball2()
HOVER = quadarc.hover_command(QBALL2)
# Examples per test: the profile's (60 in ci, 2000 deep), a quarter of it for the slow ones.
FEW = max(10, settings.default.max_examples // 4)


def outcome(fn, *args, **kwargs):
    """Call fn; return (result, None) or (None, the ValueError/TypeError it raised). Anything
    else fails the test: another exception type, a PanicException, a message-less error."""
    return _outcome((ValueError, TypeError), fn, *args, **kwargs)


def _outcome(allowed, fn, *args, **kwargs):
    try:
        return fn(*args, **kwargs), None
    except allowed as e:
        assert str(e).strip(), f"{type(e).__name__} without a message from {fn.__qualname__}"
        return None, e
    except KeyboardInterrupt:  # pragma: no cover
        raise
    except BaseException as e:  # PanicException is a BaseException
        pytest.fail(f"{fn.__qualname__}{_short(args, kwargs)} raised {type(e).__module__}.{type(e).__qualname__}: {e}")


def _short(args, kwargs):
    text = ", ".join([repr(a) for a in args] + [f"{k}={v!r}" for k, v in kwargs.items()])
    return f"({text[:300]})"


def raises_naming(exc, fn, *args, names, **kwargs):
    """fn(*args, **kwargs) raises exc (or a subclass) and its message names each of `names`."""
    with pytest.raises(exc) as info:
        fn(*args, **kwargs)
    for n in [names] if isinstance(names, str) else names:
        assert n in str(info.value), f"{n!r} not in {str(info.value)!r}"
    return info.value


# Strategies ---------------------------------------------------------------------------------

SPECIAL_FLOATS = [math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, 5e-324, 1e-300, 1e300, -1e300,
                  sys.float_info.max, -sys.float_info.max]
ODD_NUMBERS = [True, False, 2**64, -(2**63) - 1, 10**400, np.float32(0.5), np.int64(3), np.uint8(7),
               np.float64("nan"), np.bool_(True), np.array(2.0), Fraction(1, 3), Decimal("1.5"), Decimal("nan"),
               1 + 2j, np.complex128(1.0)]
JUNK = [None, "1.0", "", b"1", object(), [], {}, [1.0, "a"], {"a": 1}, (1.0,), np.array(["x"]),
        np.zeros((2, 2), dtype=complex), np.array([1, "a"], dtype=object), np.datetime64("2020-01-01"),
        np.zeros(3), np.zeros((1,) * 32), slice(1), Ellipsis, print]

junk = st.sampled_from(JUNK)
any_float = st.floats(allow_nan=True, allow_infinity=True)


def mostly(good, *bad):
    """`good` three times in four, else one of `bad`: every argument of a call is bad now and
    then, and all of them are good often enough to reach deep paths."""
    return st.sampled_from([good, good, good, st.one_of(*bad)]).flatmap(lambda strategy: strategy)


def number(lo=-1e3, hi=1e3):
    """Mostly good numbers in [lo, hi], also special and odd ones and junk."""
    return mostly(st.one_of(st.floats(lo, hi), st.integers(max(-10, math.ceil(lo)), min(10, math.floor(hi)))),
                  st.sampled_from(SPECIAL_FLOATS), any_float, st.integers(), st.sampled_from(ODD_NUMBERS), junk)


def huge_rows(c):
    # A broadcast view: 10^12 rows that take no memory until someone copies them.
    return st.sampled_from([np.broadcast_to(0.5, (2**40, c)), np.broadcast_to(np.int64(1), (2**40, c))])


def _as(values, dtype):
    """values as an array of dtype, whatever the cast does to NaN and inf."""
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return np.array(values, dtype=object) if dtype is np.object_ else np.array(values).astype(dtype)


def vector(n, lo=-1e3, hi=1e3):
    """Length-n vectors, right and wrong: lists, arrays of many dtypes, wrong lengths and
    shapes, non-finite elements, junk."""
    good = st.lists(st.floats(lo, hi), min_size=n, max_size=n)
    wild = st.lists(st.one_of(st.floats(lo, hi), st.sampled_from(SPECIAL_FLOATS)), min_size=n, max_size=n)
    dtype = st.sampled_from([np.float64, np.float32, np.float16, np.int64, np.uint8, np.bool_, np.complex128,
                             np.object_, ">f8"])
    arr = st.tuples(wild, dtype).map(lambda t: _as(*t))
    shapes = st.sampled_from([(), (0,), (n - 1,), (n + 1,), (n, 1), (1, n), (2, n), (1,) * 32, (n,) + (1,) * 30])
    wrong_shape = shapes.map(lambda s: np.zeros(s))
    wrong_len = st.lists(st.floats(lo, hi), max_size=n + 3)
    return mostly(st.one_of(good, good.map(np.array), good.map(tuple)),
                  wild, arr, wrong_shape, wrong_len, junk, st.lists(junk, min_size=n, max_size=n),
                  huge_rows(n).map(lambda a: a[0]), huge_rows(n))


def rows(c, lo=-1e3, hi=1e3):
    """(n, c) arrays, right and wrong."""
    good = st.lists(st.lists(st.floats(lo, hi), min_size=c, max_size=c), min_size=0, max_size=20)
    ragged = st.lists(st.lists(st.floats(lo, hi), min_size=0, max_size=c + 1), min_size=1, max_size=4)
    return mostly(st.one_of(good, good.map(np.array)),
                  ragged, vector(c, lo, hi), huge_rows(c), junk,
                  st.sampled_from([np.zeros((3, c, 1)), np.zeros((3, c + 1)), np.zeros((0, c)),
                                   np.full((3, c), np.nan), np.zeros((3, c), dtype=complex)]))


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


# ArcController ------------------------------------------------------------------------------

ARC_KEYS = sorted(quadarc.arc_defaults())


def arc_params():
    """Controller parameters by name: mostly known names with plausible values, and a box
    around the nominal Θ; also unknown names, bad values and disordered boxes."""
    scalar_keys = [k for k in ARC_KEYS if k not in ("theta_min", "theta_max", "theta0", "land_detector")]
    theta = np.array(QBALL2.theta)
    box = st.tuples(st.floats(0.3, 0.99), st.floats(1.01, 3.0)).map(
        lambda f: {"theta_min": list(theta * f[0]), "theta_max": list(theta * f[1]), "theta0": list(theta)})
    bad_box = st.fixed_dictionaries({}, optional={k: vector(4, 0.1, 20) for k in ("theta_min", "theta_max", "theta0")})
    scalars = st.dictionaries(mostly(st.sampled_from(scalar_keys), st.sampled_from(["k3", "gamma", "Gamma1", "kpz"])),
                              number(0.01, 1.0), max_size=3)
    extra = mostly(st.just({}), box, bad_box, st.fixed_dictionaries({"land_detector": mostly(st.booleans(), junk)}))
    return st.tuples(scalars, extra).map(lambda t: {**t[0], **t[1]})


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


# Scenarios and simulate --------------------------------------------------------------------

SHORT = 0.05  # seconds flown by the generated scenarios (50 periods)


def triggers():
    t = st.one_of(st.floats(0, SHORT), number(-1, 1))
    return mostly(st.one_of(st.builds(At, t), st.builds(AltitudeAbove, number(-1, 2)), st.builds(XBelow, number(-1, 1)),
                            st.builds(Taut, vector(3, -1, 1), vector(3, -1, 1), number(0, 2))), junk)


def actions():
    return mostly(st.one_of(st.builds(AttachPayload, number(0, 2), vector(3, -0.5, 0.5)), st.just(ReleasePayload()),
                            st.builds(Disturb, vector(3, -5, 5), vector(3, -1, 1)), st.builds(RotorEfficiency, vector(4, 0, 1))),
                  junk)


def channels():
    change = mostly(st.one_of(st.builds(Step, number(0, SHORT), number(-2, 2)),
                              st.builds(Ramp, number(0, SHORT), number(-2, 2), number(0, 5))), junk)
    return mostly(st.builds(Channel, number(-2, 2), st.lists(change, max_size=3).map(tuple)),
                  st.builds(Channel, st.just(0.0), st.one_of(junk, st.just([Step(0.01, 1.0)]))), junk)


def scenario_fields():
    """A few Scenario fields (the rest left at their defaults), each mostly set to a good value."""
    mapping = st.one_of(st.dictionaries(st.one_of(st.text(max_size=8), st.integers()), number(-1, 200), max_size=2), junk)
    fields = {
        "name": mostly(st.text(max_size=10), junk),
        "description": mostly(st.text(max_size=10), junk),
        "vehicle": mostly(st.just(QBALL2), junk),
        "duration": mostly(st.just(SHORT), st.sampled_from([0.0, -1.0, math.nan, math.inf, 1e-6, 1e-3]), junk),
        "dt": mostly(st.sampled_from([1e-3, 5e-3]), st.sampled_from([0.0, -1e-3, math.nan, math.inf, 1.0, 10**400]), junk),
        "substeps": mostly(st.integers(1, 3), st.integers(-1, 0), st.sampled_from([2**32, 1.5, True]), junk),
        "ground": mostly(st.booleans(), junk),
        "initial_state": vector(12, -2, 2),
        "filter_bandwidth": number(-1, 20),
        "x": channels(), "z": channels(), "psi": channels(),
        "events": mostly(st.lists(st.builds(Event, triggers(), actions(), mostly(st.just(0.0), number(-1, 1))),
                                  max_size=3).map(tuple), st.lists(junk, max_size=2), junk),
        "controller": mostly(st.sampled_from(["arc", "pid"]), st.sampled_from(["lqr", "ARC", ""]), junk),
        "controller_params": mostly(arc_params(), st.dictionaries(st.sampled_from(["kpz", "kp", "k1", "bogus"]),
                                                                  number(-1, 50), max_size=2), junk),
        "z_band": number(0, 1),
        "theta_band": number(0, 1),
        "sensing": mostly(st.one_of(st.none(), st.just({}), st.dictionaries(
            st.sampled_from(["mocap_rate", "gyro_bias", "gyro_noise", "dropouts", "max_frame_age"]),
            st.one_of(number(0, 200), vector(3), st.just([(0.01, 0.02)])), max_size=2)), mapping),
        "rotor_lag": mostly(st.one_of(st.none(), st.just({}), st.dictionaries(st.sampled_from(["time_constant", "idle"]),
                                                                               number(0, 1), max_size=2)), mapping),
        "wind": mostly(st.one_of(st.none(), st.dictionaries(st.sampled_from(["mean", "drag", "gusts", "dryden"]),
                                                            st.one_of(vector(3), number(0, 10), st.just({"w20": 5.0, "altitude": 1.0}),
                                                                      st.just([{"start": 0.0, "duration": 0.01, "peak": [1, 0, 0]}])),
                                                            max_size=2)), mapping),
        "seed": mostly(st.integers(0, 2**64 - 1), st.sampled_from([-1, 2**64, 1.5, True, np.int64(3)]), junk),
    }
    names = st.lists(st.sampled_from(sorted(fields)), max_size=5, unique=True)
    return names.flatmap(lambda ns: st.fixed_dictionaries({n: fields[n] for n in ns}))


@settings(suppress_health_check=[HealthCheck.too_slow])
@given(fields=scenario_fields(), log=mostly(st.booleans(), junk),
       record_every=mostly(st.integers(1, 20), st.sampled_from([0, -1, 2**63, 10**30, 1.0, True]), junk))
def test_simulate_scenarios_with_bad_fields(fields, log, record_every):
    fields.setdefault("duration", SHORT)
    sc = Scenario(**fields)
    r, err = outcome(quadarc.simulate, sc, log=log, record_every=record_every)
    if err is None:
        assert isinstance(r, FlightResult) and isinstance(r.metrics, dict)
        if log:
            n = len(r.t)
            assert n >= 1 and all(len(a) == n for a in r.log.values())


@given(sc=st.one_of(junk, st.just(Scenario(duration=SHORT))), log=st.booleans())
def test_simulate_needs_a_scenario(sc, log):
    r, err = outcome(quadarc.simulate, sc, log=log)
    assert (err is None) == isinstance(sc, Scenario)


# Known bugs of scenarios.py (see the xfail tests below): its builders convert or look up some
# overrides without checking them. Those overrides are drawn only with values that pass.
BUILDER_OVERRIDES = {
    "payload": number(0, 2), "event_time": number(0, 30), "duration": st.one_of(st.just(SHORT), number(-1, 1)),
    "adaptation": st.one_of(st.booleans(), junk), "k2": number(-1, 5), "gamma1": number(-1, 5),
    "wire_length": st.floats(0.1, 1.0), "floor_depth": st.floats(0, 0.3), "ramp_rate": st.floats(-1, 1),
    "seed": st.one_of(st.integers(0, 10), st.sampled_from([-1, 1.5])), "ideal_sensing": st.booleans(),
    "tuned": st.booleans(), "bogus": number(),
}


@settings(suppress_health_check=[HealthCheck.too_slow])
@given(name=st.one_of(st.sampled_from(scenarios.names()), st.sampled_from(["nope", "", "PAPER-SIMULATION"]), st.none(),
                      st.integers(), st.text(max_size=5)),
       overrides=st.fixed_dictionaries({}, optional=BUILDER_OVERRIDES))
def test_builtin_scenarios_by_name(name, overrides):
    sc, err = outcome(scenarios.get, name, **overrides)
    if err is None:
        assert isinstance(sc, Scenario)
        fly_if_short(sc, shorten=True)
    else:
        assert name not in scenarios.names() or overrides


# Scenario files -----------------------------------------------------------------------------

TOML_SCALAR = st.one_of(st.integers(-5, 5), st.floats(-5, 5), st.sampled_from([math.nan, math.inf, 0.0, 1e300, 10**30]),
                        st.booleans(), st.text("abc-_", max_size=5))
TOML_VALUE = st.recursive(TOML_SCALAR, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text("abcdefghijklmnopqrstuvwxyz_", min_size=1, max_size=8), inner, max_size=3)),
    max_leaves=8)


def scenario_dicts():
    """Scenario tables as a TOML file holds them: a few keys, mostly with good values."""
    num = mostly(st.floats(0, 1), TOML_SCALAR, TOML_VALUE)

    def channel():
        change = mostly(st.fixed_dictionaries({"kind": mostly(st.sampled_from(["step", "ramp"]), st.sampled_from(["jump", 3])),
                                               "at": num, "to": num, "rate": num},
                                              optional={"extra": TOML_SCALAR}), TOML_VALUE)
        return mostly(st.fixed_dictionaries({}, optional={"initial": num, "changes": mostly(st.lists(change, max_size=3), TOML_VALUE)}),
                      st.just({"bogus": 1}), TOML_VALUE)

    trigger = mostly(st.one_of(st.fixed_dictionaries({"kind": st.just("time"), "t": mostly(st.floats(0, 0.5), TOML_SCALAR)}),
                               st.fixed_dictionaries({"kind": st.sampled_from(["altitude_above", "x_below"])},
                                                     optional={"z": num, "x": num})),
                     st.just({"kind": "taut"}), st.just({"kind": 7}), TOML_VALUE)
    vec = mostly(st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3), st.lists(TOML_SCALAR, max_size=4), TOML_VALUE)
    action = mostly(st.one_of(st.fixed_dictionaries({"kind": st.just("attach"), "mass": num}, optional={"offset": vec}),
                              st.just({"kind": "release"}),
                              st.fixed_dictionaries({"kind": st.just("disturb")}, optional={"force": vec, "torque": vec}),
                              st.fixed_dictionaries({"kind": st.just("rotor_efficiency"),
                                                     "efficiency": mostly(st.lists(st.floats(0, 1), min_size=4, max_size=4),
                                                                          st.lists(TOML_SCALAR, max_size=5))})),
                    st.just({"kind": "boom"}), TOML_VALUE)
    event = mostly(st.fixed_dictionaries({"trigger": trigger, "action": action}, optional={"not_before": num}),
                   st.just({"trigger": {"kind": "time", "t": 0.1}, "action": {"kind": "release"}, "when": 1}), TOML_VALUE)
    vehicle = mostly(st.dictionaries(st.sampled_from(["mass", "ct", "cq", "arm", "g"]), st.floats(0.1, 20), max_size=2),
                     st.dictionaries(st.sampled_from(["mass", "inertia", "span"]), st.one_of(TOML_SCALAR, st.lists(TOML_SCALAR, max_size=4)),
                                     max_size=2), TOML_VALUE)
    top = {
        "base": mostly(st.sampled_from(["paper-simulation", "paper-simulation-no-adaptation", "paper-experiment"]),
                       st.just("nope"), TOML_VALUE),
        "base_args": mostly(st.dictionaries(st.sampled_from(["payload", "event_time", "k2", "adaptation"]), st.floats(0.1, 1.0), max_size=2),
                            st.dictionaries(st.sampled_from(["payload", "bogus"]), TOML_SCALAR, max_size=2), TOML_VALUE),
        "name": mostly(st.text("abc", max_size=5), TOML_SCALAR), "description": mostly(st.text("abc", max_size=5), TOML_SCALAR),
        "controller": mostly(st.sampled_from(["arc", "pid"]), st.just("lqr"), TOML_SCALAR),
        "duration": mostly(st.sampled_from([0.5, 1.0]), TOML_SCALAR), "dt": mostly(st.sampled_from([0.001, 0.002]), TOML_SCALAR),
        "substeps": mostly(st.integers(1, 3), TOML_SCALAR), "ground": mostly(st.booleans(), TOML_SCALAR),
        "seed": mostly(st.integers(0, 9), TOML_SCALAR), "filter_bandwidth": mostly(st.floats(1, 8), TOML_SCALAR),
        "initial_state": mostly(st.lists(st.floats(-1, 1), min_size=12, max_size=12), st.lists(TOML_SCALAR, max_size=13), TOML_VALUE),
        "vehicle": vehicle,
        "setpoints": mostly(st.dictionaries(st.sampled_from(["x", "z", "psi"]), channel(), max_size=2), st.just({"w": {}}), TOML_VALUE),
        "events": mostly(st.lists(event, max_size=3), TOML_VALUE),
        "controller_params": mostly(st.dictionaries(st.sampled_from(["k1", "k2", "gamma1"]), st.floats(0.1, 5), max_size=2),
                                    st.dictionaries(st.sampled_from(["kpz", "theta0", "k3"]), TOML_VALUE, max_size=2), TOML_VALUE),
        "sensing": mostly(st.sampled_from([{}, {"mocap_rate": 50.0}]), TOML_VALUE),
        "rotor_lag": mostly(st.sampled_from([{}, {"time_constant": 0.02}]), TOML_VALUE),
        "wind": mostly(st.sampled_from([{}, {"mean": [1.0, 0.0, 0.0]}]), TOML_VALUE),
        "z_band": mostly(st.floats(0.01, 0.1), TOML_SCALAR),
        "wibble": TOML_SCALAR,
    }
    names = st.lists(mostly(st.sampled_from(sorted(set(top) - {"wibble"})), st.just("wibble")), max_size=4, unique=True)
    return names.flatmap(lambda ns: st.fixed_dictionaries({n: top[n] for n in ns}))


def toml_text(d):
    """A small TOML emitter for the generated dicts (inline tables and arrays)."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float):
            return "nan" if math.isnan(v) else ("inf" if v == math.inf else ("-inf" if v == -math.inf else repr(v)))
        if isinstance(v, int):
            return str(v)
        if isinstance(v, str):
            return '"' + v + '"'
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return "{" + ", ".join(f'"{k}" = {value(x)}' for k, x in v.items()) + "}"
    return "".join(f'"{k}" = {value(v)}\n' for k, v in d.items())


def _real(v):
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_)) and math.isfinite(float(v))


def fly_if_short(sc, shorten=False):
    """Fly a scenario that came out of a file or a builder, unless it asks for more than 10⁴
    periods (a file may ask for anything); its fields are checked either way. With `shorten`,
    a long one is cut to 2 s first."""
    d, dt = sc.duration, sc.dt
    if shorten and _real(d) and float(d) > 2.0:
        sc = sc.replace(duration=2.0)
        d = sc.duration
    if _real(d) and _real(dt) and 0 < float(d) <= 2.0 and float(dt) >= 2e-4:
        return outcome(quadarc.simulate, sc, log=False)
    return outcome(sc.to_spec)


@settings(suppress_health_check=[HealthCheck.too_slow])
@given(d=mostly(scenario_dicts(), TOML_VALUE))
def test_scenario_from_dict(d):
    if isinstance(d, dict) and "base" in d:
        d["duration"] = 0.5
    sc, err = outcome(scenario_from_dict, d)
    if err is None:
        assert isinstance(sc, Scenario)
        fly_if_short(sc)
    else:
        assert isinstance(err, ScenarioFileError) or isinstance(err, (TypeError, ValueError))


@settings(suppress_health_check=[HealthCheck.too_slow])
@given(content=mostly(scenario_dicts().map(toml_text), st.binary(max_size=40), st.text(max_size=40).map(str.encode)))
def test_load_scenario(content):
    with tempfile.TemporaryDirectory() as tmp:
        if isinstance(content, str):
            content = content.encode()
        p = Path(tmp) / "s.toml"
        p.write_bytes(content)
        sc, err = outcome(load_scenario, p)
        if err is None:
            assert isinstance(sc, Scenario)
            fly_if_short(sc)
        else:
            assert str(p) in str(err) or isinstance(err, TypeError)


@given(path=st.one_of(junk, st.sampled_from(["", "\0", "no/such/file.toml", Path("no/such/file.toml")])))
def test_load_scenario_paths(path):
    # A str or a path that names no readable file: the system's OSError (documented).
    sc, err = _outcome((ValueError, TypeError, OSError), load_scenario, path)
    assert sc is None and err is not None
    assert not isinstance(err, OSError) or isinstance(path, (str, Path))


def test_load_scenario_of_a_missing_file_is_the_system_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_scenario(tmp_path / "missing.toml")
    with pytest.raises(IsADirectoryError):
        load_scenario(tmp_path)


# FlightResult -------------------------------------------------------------------------------

_RESULTS = {}


def flown(log=True):
    if log not in _RESULTS:
        _RESULTS[log] = quadarc.simulate(Scenario(duration=0.2, z=Channel(0.0, (Step(0.05, 0.5),))), log=log)
    return _RESULTS[log]


@given(name=st.one_of(st.sampled_from(list(quadarc.STATE_NAMES) + ["z_ref", "psi_ref", "Z", "zz", ""]), junk),
       log=st.booleans())
def test_flight_result_series(name, log):
    r = flown(log)
    s, err = outcome(r.series, name)
    if err is None:
        assert log and s.shape == (len(r.t),)


@settings(max_examples=FEW)
@given(kind=st.one_of(st.sampled_from(["altitude", "theta", "x", "overview", "bogus"]), junk),
       ax=st.one_of(st.none(), junk), log=st.booleans())
def test_flight_result_plot(kind, ax, log):
    import matplotlib.pyplot as plt

    try:
        fig, err = outcome(flown(log).plot, kind, ax)
        if err is None:
            assert log and fig is not None
    finally:
        plt.close("all")


@settings(max_examples=FEW)
@given(path=st.one_of(st.sampled_from(["r", "sub/r.npz", "", ".", "a\0b"]), junk), log=st.booleans(),
       corrupt=st.sampled_from([None, b"", b"{", b"[1, 2]", b'{"name": 1}', b"\xff\xfe", b'{"name": "x", "metrics": {}}']),
       npz=st.sampled_from([None, b"", b"PK\x03\x04junk"]))
def test_flight_result_save_load(path, log, corrupt, npz):
    r = flown(log)
    with tempfile.TemporaryDirectory() as tmp:
        p = os.path.join(tmp, "d", path) if isinstance(path, str) else path
        out, err = outcome(r.save, p)
        if err is None:
            back, err = outcome(FlightResult.load, out)
            assert err is None and back.name == r.name and (back.log is None) == (r.log is None)
            if corrupt is not None:
                out.write_bytes(corrupt)
            if npz is not None:
                out.with_suffix(".npz").write_bytes(npz)
            back, err = outcome(FlightResult.load, out)
            if corrupt not in (None, b'{"name": "x", "metrics": {}}') or npz is not None:
                assert err is not None and isinstance(err, ValueError)


@given(name=mostly(st.text(max_size=4), junk), metrics=mostly(st.just({"duration": 1.0}), junk),
       log=mostly(st.sampled_from([None, {}, {"t": np.zeros(3)}, flown(True).log]), st.just({"t": [1, 2]}), st.just({1: np.zeros(2)}), junk),
       info=mostly(st.sampled_from([None, {}, {"controller": "arc"}]), junk))
def test_flight_result_constructor(name, metrics, log, info):
    r, err = outcome(FlightResult, name, metrics, log, info)
    if err is None:
        assert isinstance(repr(r), str)
        outcome(r.series, "z")
        outcome(r.to_pandas)
        assert hasattr(r, "t") == (isinstance(log, dict) and "t" in log)


def test_flight_result_methods_without_a_log_name_the_cause():
    r = flown(False)
    raises_naming(ValueError, r.series, "z", names="log=False")
    raises_naming(ValueError, r.to_pandas, names="log=False")
    raises_naming(ValueError, r.plot, names="log=False")
    raises_naming(TypeError, r.series, 3, names="name")
    raises_naming(ValueError, flown(True).series, "zz", names="zz")
    raises_naming(TypeError, r.save, None, names="path")
    raises_naming(TypeError, r.plot, 5, names="kind")
    raises_naming(TypeError, flown(True).plot, "altitude", "axes", names="ax")
    with pytest.raises(AttributeError):
        r.t


def test_a_corrupt_saved_result_is_a_value_error_naming_the_file(tmp_path):
    p = flown(True).save(tmp_path / "r")
    p.write_text("{ not json")
    raises_naming(ValueError, FlightResult.load, p, names=str(p))
    p.write_text('{"metrics": {}}')
    raises_naming(ValueError, FlightResult.load, p, names=[str(p), "name"])


# The command line ---------------------------------------------------------------------------

def run_cli(argv):
    """main(argv) with stdout and stderr captured: (return code, TypeError/ValueError, stderr);
    argparse's SystemExit propagates."""
    err = io.StringIO()

    def main():
        try:
            return cli.main(argv)
        except SystemExit as e:
            return ("exit", e.code)

    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code, exc = outcome(main)
    if isinstance(code, tuple):
        raise SystemExit(code[1])
    return code, exc, err.getvalue()


def cli_argv(out):
    value = st.sampled_from(["nan", "-1", "0.2", "x", "", "1e400", "--", "-", "5", "paper-simulation"])
    run = st.tuples(st.sampled_from(["paper-simulation", "paper-simulation-no-adaptation", "nope", "", "x.toml", "-x", "nan"]),
                    st.lists(st.tuples(st.sampled_from(["--payload", "--controller", "--seed", "--out", "--bogus"]), value),
                             max_size=2)).map(lambda t: ["run", t[0], *[a for kv in t[1] for a in kv], "--out", out])
    # The slow commands only with a malformed option (argparse refuses it before any work).
    slow = st.sampled_from([["reproduce", "--bogus"], ["tune", "--out"], ["faults", "--seed", "x"], ["reproduce", "extra"]])
    other = st.lists(st.sampled_from(["list", "frobnicate", "", "-h", "--payload", "run", "nope"]), max_size=3)
    # Not None: main(None) would parse pytest's own command line.
    return st.one_of(run, slow, other, junk.filter(lambda v: v is not None), st.just("run"),
                     st.lists(st.integers(), min_size=1, max_size=2))


@settings(max_examples=FEW, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_cli_main(data, tmp_path_factory):
    out = str(tmp_path_factory.mktemp("cli"))
    argv = data.draw(cli_argv(out))
    try:
        code, exc, err = run_cli(argv)
    except SystemExit as e:  # argparse: usage or help
        assert e.code in (0, 2)
        return
    if exc is not None:
        assert isinstance(exc, TypeError) and "argv" in str(exc)
    elif code != 0:
        assert code == 2 and "quadarc: error:" in err


def test_cli_bad_values_name_them(tmp_path):
    code, exc, err = run_cli(["run", "no-such-scenario", "--out", str(tmp_path)])
    assert code == 2 and "no-such-scenario" in err
    code, exc, err = run_cli(["run", "paper-simulation", "--payload", "nan", "--out", str(tmp_path)])
    assert code == 2 and "mass" in err
    f = tmp_path / "bad.toml"
    f.write_text('duration = 1.0\nwibble = 3\n')
    code, exc, err = run_cli(["run", str(f), "--out", str(tmp_path)])
    assert code == 2 and "wibble" in err and str(f) in err
    with pytest.raises(SystemExit) as info:
        run_cli(["run"])
    assert info.value.code == 2
    raises_naming(TypeError, cli.main, "run", names="argv")


# Sweeps (quadarc.sweep, when it exists) ------------------------------------------------------

needs_sweep = pytest.mark.skipif(not hasattr(quadarc, "sweep"), reason="quadarc.sweep does not exist")
# Grid values: short durations only (a sweep flies every one of them).
SMALL = st.one_of(st.floats(0, 0.1), st.sampled_from([0.0, -1.0, math.nan, math.inf, True, None, "x", 2]))


@needs_sweep
@settings(max_examples=FEW, suppress_health_check=[HealthCheck.too_slow])
@given(base=mostly(st.sampled_from(["paper-simulation", Scenario(duration=SHORT)]),
                    st.just("nope"), st.lists(mostly(st.just(Scenario(duration=SHORT)), st.just(Scenario(duration=SHORT, dt=0.0)),
                                                     junk), max_size=2)),
       grid=mostly(st.dictionaries(mostly(st.sampled_from(["payload", "k2", "seed", "controller"]), st.just("bogus")),
                                   mostly(st.lists(st.floats(0.1, 1), min_size=1, max_size=2), st.lists(SMALL, max_size=2), SMALL),
                                   max_size=2), st.none()),
       log=mostly(st.booleans(), junk), record_every=mostly(st.integers(1, 5), st.sampled_from([0, 1.5])),
       threads=mostly(st.sampled_from([None, 1, 2]), st.integers(-1, 0), st.sampled_from([1.5, True])),
       task_size=mostly(st.sampled_from([None, 1]), st.integers(-1, 0)))
def test_sweep(base, grid, log, record_every, threads, task_size):
    if isinstance(base, str):  # the named scenario, shortened (its payload event at 0.01 s)
        grid = {**(grid or {}), "duration": [SHORT], "event_time": [0.01]}
    r, err = outcome(quadarc.sweep, base, grid, log=log, record_every=record_every, threads=threads,
                     task_size=task_size, progress=False)
    if err is None:
        assert isinstance(r, quadarc.SweepResult)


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


def short(**kw):
    return Scenario(**{"duration": SHORT, **kw})


@pytest.mark.parametrize("fields, names, exc", [
    ({"dt": 0.0}, "dt", ValueError), ({"dt": -1e-3}, "dt", ValueError), ({"dt": math.nan}, "dt", ValueError),
    ({"dt": "1e-3"}, "dt", TypeError), ({"dt": 1.0}, ["dt", "duration"], ValueError),
    ({"duration": 0.0}, "duration", ValueError), ({"duration": None}, "duration", TypeError),
    ({"substeps": 0}, "substeps", ValueError), ({"substeps": 1.5}, "substeps", TypeError),
    ({"substeps": True}, "substeps", TypeError), ({"ground": "no"}, "ground", TypeError),
    ({"initial_state": (0.0,) * 11}, "initial_state", quadarc.ShapeError),
    ({"initial_state": (math.nan,) * 12}, "initial_state", ValueError),
    ({"initial_state": ("0",) * 12}, "initial_state[0]", TypeError), ({"initial_state": None}, "initial_state", TypeError),
    ({"filter_bandwidth": -4.0}, "filter_bandwidth", ValueError), ({"filter_bandwidth": "4"}, "filter_bandwidth", TypeError),
    ({"controller": "lqr"}, ["controller", "lqr"], ValueError), ({"controller": None}, "controller", ValueError),
    ({"controller_params": {"k3": 1.0}}, "k3", TypeError), ({"controller_params": {"gamma2": -5.0}}, "gamma2", ValueError),
    ({"controller": "pid", "controller_params": {"k1": 1.0}}, "k1", TypeError),
    ({"controller_params": None}, "controller_params", TypeError),
    ({"controller_params": {"theta_min": [9, 9, 9, 9], "theta_max": [1, 1, 1, 1]}}, "theta_min", ValueError),
    ({"vehicle": "qball2"}, "vehicle", TypeError), ({"name": None}, "name", TypeError),
    ({"z": Channel(0.0, (Step("1", 1.0),))}, "z.changes[0].at", TypeError),
    ({"z": Channel(0.0, (Ramp(0.01, 1.0, -1.0),))}, "rate", ValueError),
    ({"z": Channel(0.0, [1.0])}, "z.changes[0]", TypeError), ({"x": None}, "x", TypeError),
    ({"events": (Event(At(1.0), ReleasePayload()),)}, ["events[0]", "outside the flight"], ValueError),
    ({"events": (Event(At(-0.5), ReleasePayload()),)}, ["events[0]", "outside the flight"], ValueError),
    ({"events": (Event(At(0.01), AttachPayload(-1.0)),)}, "mass", ValueError),
    ({"events": (Event(At(0.01), AttachPayload("1")),)}, "events[0].action.mass", TypeError),
    ({"events": (Event(At(0.01), AttachPayload(0.4, (0, 0))),)}, "events[0].action.offset", quadarc.ShapeError),
    ({"events": (Event(At(0.01), RotorEfficiency((1, 1, 1, 1.5))),)}, ["events[0]", "rotor_efficiency"], ValueError),
    ({"events": (Event(XBelow(None), ReleasePayload()),)}, "events[0].trigger.x", TypeError),
    ({"events": (Event("now", ReleasePayload()),)}, "events[0].trigger", TypeError),
    ({"events": (Event(At(0.01), Disturb((math.inf, 0, 0))),)}, ["events[0]", "disturbance"], ValueError),
    ({"events": (Event(Taut((0, 0, 0), (0, 0, -1), 0.0), ReleasePayload()),)}, ["events[0]", "length"], ValueError),
    ({"events": "none"}, "events", TypeError), ({"events": (None,)}, "events[0]", TypeError),
    ({"sensing": {"mocap_rte": 100.0}}, ["mocap_rte", "sensing"], ValueError),
    ({"sensing": {"mocap_rate": -1.0}}, "mocap_rate", ValueError), ({"sensing": 1}, "sensing", TypeError),
    ({"rotor_lag": {"tau": 0.03}}, ["tau", "rotor_lag"], ValueError), ({"rotor_lag": []}, "rotor_lag", TypeError),
    ({"wind": {"speed": 3.0}}, ["speed", "wind"], ValueError),
    ({"z_band": 0.0}, "z_band", ValueError), ({"theta_band": "x"}, "theta_band", TypeError),
    ({"seed": -1}, "seed", ValueError), ({"seed": 1.5}, "seed", ValueError),
])
def test_scenario_errors_name_the_field(fields, names, exc):
    raises_naming(exc, quadarc.simulate, short(**fields), names=names)


def test_simulate_arguments_and_huge_logs():
    raises_naming(TypeError, quadarc.simulate, {"duration": 1.0}, names="scenario")
    raises_naming(TypeError, quadarc.simulate, short(), log="yes", names="log")
    for every in (0, -1, 2**63, 10**30):
        raises_naming(ValueError, quadarc.simulate, short(), record_every=every, names="record_every")
    raises_naming(TypeError, quadarc.simulate, short(), record_every=1.0, names="record_every")
    # A log that could never fit in memory is refused before the flight (the core would abort).
    raises_naming(ValueError, quadarc.simulate, Scenario(duration=1e9), names=["duration", "log=False"])
    raises_naming(ValueError, quadarc.simulate, Scenario(duration=1e7, dt=1e-4), record_every=2, names="record_every")


def test_scenario_names_and_keys():
    raises_naming(ValueError, scenarios.get, "no-such-scenario", names="no-such-scenario")
    raises_naming(TypeError, scenarios.get, None, names="name")
    raises_naming(TypeError, short().replace, bogus=1, names="bogus")
    raises_naming(TypeError, quadarc.simulate, short().with_params(k3=1.0), names="k3")
    raises_naming(ScenarioFileError, scenario_from_dict, {"wibble": 1}, names="wibble")
    raises_naming(ScenarioFileError, scenario_from_dict, {"base": "nope"}, names=["base", "nope"])
    raises_naming(ScenarioFileError, scenario_from_dict, {"base": 3}, names="base")
    raises_naming(ScenarioFileError, scenario_from_dict, {"base": "paper-simulation", "base_args": 3}, names="base_args")
    raises_naming(ScenarioFileError, scenario_from_dict, {"base_args": {}}, names="base_args")
    raises_naming(ScenarioFileError, scenario_from_dict, {"vehicle": {"mass": "x"}}, names=["vehicle", "mass"])
    raises_naming(ScenarioFileError, scenario_from_dict, {"vehicle": {"span": 1.0}}, names="span")
    raises_naming(ScenarioFileError, scenario_from_dict, {"setpoints": {"w": {}}}, names="'w'")
    raises_naming(ScenarioFileError, scenario_from_dict, {"setpoints": {"z": {"changes": [{"kind": "step", "at": "1", "to": 1}]}}},
                  names="setpoints.z.changes[0].at")
    raises_naming(ScenarioFileError, scenario_from_dict, {"setpoints": {"z": {"changes": [3]}}}, names="setpoints.z.changes[0]")
    raises_naming(ScenarioFileError, scenario_from_dict, {"setpoints": {"z": {"changes": [{"kind": "step", "at": 1, "to": 1, "by": 2}]}}},
                  names="by")
    raises_naming(ScenarioFileError, scenario_from_dict,
                  {"events": [{"trigger": {"kind": "time", "t": 1.0}, "action": {"kind": "release"}, "when": 3}]}, names="when")
    raises_naming(ScenarioFileError, scenario_from_dict,
                  {"events": [{"trigger": {"kind": "time", "t": 1.0}, "action": {"kind": "attach", "mass": 1, "offset": [0, "a", 0]}}]},
                  names="events[0].action.offset[1]")
    raises_naming(ScenarioFileError, scenario_from_dict, {"events": [{"trigger": 5, "action": {"kind": "release"}}]},
                  names="events[0].trigger")
    raises_naming(ScenarioFileError, scenario_from_dict, {"events": 5}, names="events")
    raises_naming(ScenarioFileError, scenario_from_dict, {"initial_state": [0] * 11}, names="initial_state")
    raises_naming(ScenarioFileError, scenario_from_dict, {"controller_params": 5}, names="controller_params")
    raises_naming(ScenarioFileError, scenario_from_dict, {"sensing": [1]}, names="sensing")
    raises_naming(ScenarioFileError, scenario_from_dict, [1], names="table")
    # Events after the end of the flight, from a file: refused when flown, naming the event.
    sc = scenario_from_dict({"duration": 1.0, "events": [{"trigger": {"kind": "time", "t": 5.0}, "action": {"kind": "release"}}]})
    raises_naming(ValueError, quadarc.simulate, sc, names=["events[0]", "outside the flight"])


def test_scenario_files_name_the_file_and_the_key(tmp_path):
    p = tmp_path / "s.toml"
    p.write_bytes(b"duration = \xff\n")
    raises_naming(ScenarioFileError, load_scenario, p, names=[str(p), "UTF-8"])
    p.write_text("duration = = 1\n")
    raises_naming(ScenarioFileError, load_scenario, p, names=[str(p), "TOML"])
    p.write_text('duration = 1.0\n[sensing]\nmocap_rate = 100.0\n[wibble]\nx = 1\n')
    raises_naming(ScenarioFileError, load_scenario, p, names=[str(p), "wibble"])
    p.write_text('[vehicle]\nmass = -1.0\n')
    raises_naming(ScenarioFileError, load_scenario, p, names=[str(p), "mass"])
    raises_naming(TypeError, load_scenario, None, names="path")


# Known bugs outside the Python layer and the binding (reported; strict: they fail loudly once
# fixed, so that the xfail is removed and the generated inputs above widened) ----------------

@pytest.mark.parametrize("controller", ["lqr", 5])
def test_experiment_with_an_unknown_controller(controller):
    with pytest.raises(ValueError, match="controller"):
        scenarios.get("paper-experiment", controller=controller)


@pytest.mark.parametrize("override, name", [({"attach_offset": (0.1, 0.0)}, "attach_offset"),
                                            ({"x_move": "1"}, "x_move"),
                                            ({"sensing": 5}, "sensing"),
                                            ({"wire_length": "0.6"}, "wire_length")])
def test_experiment_overrides_are_named(override, name):
    with pytest.raises((ValueError, TypeError)) as info:
        scenarios.get("paper-experiment", **override)
    assert name in str(info.value)


def test_scenario_name_of_a_wrong_type():
    with pytest.raises(TypeError) as info:
        scenarios.get(["paper-simulation"])
    assert "name" in str(info.value)


@needs_sweep
def test_sweep_with_a_junk_executor():
    with pytest.raises(TypeError, match="executor"):
        quadarc.sweep("paper-simulation", {"duration": [SHORT], "event_time": [0.01]}, executor="dask", progress=False)


@needs_sweep
@pytest.mark.parametrize("kw, name", [({"base": 5}, "base"), ({"base": "paper-simulation", "grid": 5}, "grid")])
def test_sweep_arguments_are_named(kw, name):
    with pytest.raises(TypeError) as info:
        quadarc.sweep(progress=False, **kw)
    assert name in str(info.value)


@needs_sweep
def test_sweep_with_a_log_larger_than_memory():
    code = ("import quadarc\n"
            "try:\n    quadarc.sweep([quadarc.Scenario(duration=1e9)], log=True, progress=False)\n"
            "except ValueError as e:\n    print('ValueError', e)\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and "ValueError" in p.stdout, p.stderr[-500:]

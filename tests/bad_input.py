"""Bad input at every public Python entry point: the contract, and what the tests of it share
(tests/test_bad_input_<module>.py, one file per module of quadarc they call).

The contract, checked by `outcome` for every call: a call either succeeds, or raises a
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
`input_rejected` in the status's flags). Tested too (test_bad_input_core.py).

The hypothesis tests throw generated inputs (right and wrong types, shapes and dtypes, NaN and
inf, zero, negative, huge and tiny values, huge integers, arrays of many dimensions and broadcast
views of 10¹² rows, unknown names and keys) at each function; the example tests check that the
message names the argument. None of them is an xfail (pyproject.toml makes any xfail strict):
every input they make meets the contract today.
"""

import math
import numbers
import sys
import warnings
from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import settings
from hypothesis import strategies as st

import quadarc

QBALL2 = quadarc.Vehicle.qball2()
# Examples per test: the profile's (60 in ci, 2000 deep), a quarter of it for the slow ones.
FEW = max(10, settings.default.max_examples // 4)
SHORT = 0.05  # seconds flown by the generated scenarios (50 periods)


def outcome(fn, *args, **kwargs):
    """Call fn; return (result, None) or (None, the ValueError/TypeError it raised). Anything
    else fails the test: another exception type, a PanicException, a message-less error."""
    return outcome_allowing((ValueError, TypeError), fn, *args, **kwargs)


def outcome_allowing(allowed, fn, *args, **kwargs):
    """Like `outcome`, with the exception types `allowed`."""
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


# Controller parameters (the ArcController's, and a Scenario's controller_params) ----------

ARC_KEYS = sorted(quadarc.arc_defaults())


def arc_params():
    """Controller parameters by name: mostly known names with plausible values, and a box
    around the nominal Θ; also unknown names, bad values and disordered boxes."""
    scalar_keys = [k for k in ARC_KEYS if k not in ("theta_min", "theta_max", "theta0", "land_detector", "regressor")]
    theta = np.array(QBALL2.theta)
    box = st.tuples(st.floats(0.3, 0.99), st.floats(1.01, 3.0)).map(
        lambda f: {"theta_min": list(theta * f[0]), "theta_max": list(theta * f[1]), "theta0": list(theta)})
    bad_box = st.fixed_dictionaries({}, optional={k: vector(4, 0.1, 20) for k in ("theta_min", "theta_max", "theta0")})
    scalars = st.dictionaries(mostly(st.sampled_from(scalar_keys), st.sampled_from(["k3", "gamma", "Gamma1", "kpz"])),
                              number(0.01, 1.0), max_size=3)
    extra = mostly(st.just({}), box, bad_box, st.fixed_dictionaries({"land_detector": mostly(st.booleans(), junk)}),
                   st.fixed_dictionaries({"regressor": mostly(st.sampled_from(["measured", "desired"]),
                                                              st.sampled_from(["Desired", "", "measured "]), junk)}))
    return st.tuples(scalars, extra).map(lambda t: {**t[0], **t[1]})


# Scenarios that came out of a builder or a file --------------------------------------------

def finite_real(v):
    if not isinstance(v, numbers.Real) or isinstance(v, (bool, np.bool_)):
        return False
    try:
        return math.isfinite(float(v))
    except OverflowError:  # an int beyond the largest float
        return False


def fly_if_short(sc, shorten=False):
    """Fly a scenario that came out of a file or a builder, unless it asks for more than 10⁴
    periods (a file may ask for anything); its fields are checked either way. With `shorten`,
    a long one is cut to 2 s first."""
    d, dt = sc.duration, sc.dt
    if shorten and finite_real(d) and float(d) > 2.0:
        sc = sc.replace(duration=2.0)
        d = sc.duration
    if finite_real(d) and finite_real(dt) and 0 < float(d) <= 2.0 and float(dt) >= 2e-4:
        return outcome(quadarc.simulate, sc, log=False)
    return outcome(sc.to_spec)


# Numbers that are user objects ----------------------------------------------------------------

class InterruptingFloat:
    """A number whose ``__float__`` is interrupted (Ctrl-C while converting): the
    KeyboardInterrupt must reach the caller, not become a TypeError."""

    def __float__(self):
        raise KeyboardInterrupt


class InterruptingIndex:
    """An integer whose ``__index__`` is interrupted."""

    def __index__(self):
        raise KeyboardInterrupt


class FailingFloat:
    """A number whose ``__float__`` fails: a conversion failure, so a TypeError naming the argument."""

    def __float__(self):
        raise ValueError("no float here")


class FloatLike:
    """Any object with ``__float__`` is a real number (the rule of quadarc._core and quadarc._checks)."""

    def __init__(self, x):
        self.x = x

    def __float__(self):
        return float(self.x)

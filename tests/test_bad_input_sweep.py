"""Bad input at quadarc.sweep; the contract is in tests/bad_input.py."""

import math
import subprocess
import sys

import numpy as np

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import quadarc
from bad_input import FEW, SHORT, junk, mostly, outcome, raises_naming
from quadarc import Scenario


# Grid values: short durations only (a sweep flies every one of them).
SMALL = st.one_of(st.floats(0, 0.1), st.sampled_from([0.0, -1.0, math.nan, math.inf, True, None, "x", 2]))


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

def test_sweep_with_a_junk_executor():
    with pytest.raises(TypeError, match="executor"):
        quadarc.sweep("paper-simulation", {"duration": [SHORT], "event_time": [0.01]}, executor="dask", progress=False)


@pytest.mark.parametrize("kw, name", [({"base": 5}, "base"), ({"base": "paper-simulation", "grid": 5}, "grid")])
def test_sweep_arguments_are_named(kw, name):
    with pytest.raises(TypeError) as info:
        quadarc.sweep(progress=False, **kw)
    assert name in str(info.value)


def test_sweep_with_a_log_larger_than_memory():
    code = ("import quadarc\n"
            "try:\n    quadarc.sweep([quadarc.Scenario(duration=1e9)], log=True, progress=False)\n"
            "except ValueError as e:\n    print('ValueError', e)\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and "ValueError" in p.stdout, p.stderr[-500:]


# Issue 17, the second pass: numpy integers and huge ones for threads -------------------------

@pytest.mark.parametrize("threads", [np.int64(2), np.int32(1), np.uint8(2), np.array(1)])
def test_threads_may_be_numpy_integers(threads):
    r = quadarc.sweep(Scenario(duration=SHORT), {"seed": [0, 1]}, threads=threads, progress=False)
    assert len(r) == 2
    spec = Scenario(duration=SHORT).to_spec()
    assert len(quadarc._core.sweep([spec], threads=threads)) == 1


@pytest.mark.parametrize("threads", [2**70, -(2**70), np.uint64(2**63), quadarc._core.MAX_THREADS + 1, 0, -1])
def test_threads_beyond_the_bound_say_it(threads):
    bound = str(quadarc._core.MAX_THREADS)
    raises_naming(ValueError, quadarc.sweep, Scenario(duration=SHORT), {"seed": [0]}, threads=threads, progress=False,
                  names=["threads", bound])
    if threads != 0:  # 0 is one thread per core in the core
        raises_naming(ValueError, quadarc._core.sweep, [Scenario(duration=SHORT).to_spec()], threads=threads,
                      names=["threads", bound])


@pytest.mark.parametrize("threads", [1.0, "2", True, np.float64(2.0), np.zeros(2, dtype=int)])
def test_threads_that_are_not_integers_are_refused(threads):
    raises_naming(ValueError, quadarc.sweep, Scenario(duration=SHORT), {"seed": [0]}, threads=threads, progress=False,
                  names="threads")
    with pytest.raises(TypeError, match="threads"):
        quadarc._core.sweep([Scenario(duration=SHORT).to_spec()], threads=threads)


def test_task_size_may_be_a_numpy_integer():
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(1) as ex:
        r = quadarc.sweep(Scenario(duration=SHORT), {"seed": [0, 1]}, executor=ex, task_size=np.int64(1), progress=False)
    assert len(r) == 2

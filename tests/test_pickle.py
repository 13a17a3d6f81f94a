"""Issue 17: Vehicle, Payload and Scenario pickle (users send scenarios to process pools), by
every protocol, and come back equal; a process pool flies a scenario as this process does."""

import copy
import multiprocessing
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import quadarc
from quadarc import At, AttachPayload, Channel, Disturb, Event, Scenario, Step

ODD = quadarc.Vehicle.qball2().replace(mass=1.0 / 3.0, inertia=[[0.3, 0.01, 0.0], [0.01, 0.3, 0.0], [0.0, 0.0, 0.4]],
                                       ct=12.000000000000002, g=9.80665)
SCENARIO = Scenario(name="pickled", vehicle=ODD, duration=0.3, seed=7, z=Channel(0.0, (Step(0.05, 0.5),)),
                    events=(Event(At(0.1), AttachPayload(0.2, (0.0, 0.0, -0.05))), Event(At(0.2), Disturb((0.1, 0, 0)))),
                    controller_params={"k2": 3.0}, sensing={"dropouts": [[0.15, 0.2]]}, wind={"mean": [0.5, 0, 0]})


@pytest.mark.parametrize("protocol", range(pickle.HIGHEST_PROTOCOL + 1))
@pytest.mark.parametrize("obj", [quadarc.Vehicle.qball2(), ODD, quadarc.Payload(0.3, [0.0, 0.01, -0.1]), Scenario(), SCENARIO],
                         ids=["qball2", "vehicle", "payload", "default-scenario", "scenario"])
def test_round_trip_is_equal(obj, protocol):
    back = pickle.loads(pickle.dumps(obj, protocol))
    assert type(back) is type(obj) and back == obj
    assert copy.copy(obj) == obj and copy.deepcopy(obj) == obj


def test_a_vehicle_pickles_as_plain_numbers():
    # What the pickle holds: the constructor's arguments as floats, so the copy is validated
    # like any new Vehicle and carries no Rust memory.
    fn, (cls, args, kwargs) = ODD.__reduce__()
    assert cls is quadarc.Vehicle and args == ()
    assert set(kwargs) == {"mass", "inertia", "ct", "cq", "arm", "g", "layout", "rotor_radius", "rotor_height"}
    assert kwargs["layout"] == "plus"
    assert all(type(v) is float for k, v in kwargs.items() if k not in ("inertia", "layout"))
    assert all(type(x) is float for row in kwargs["inertia"] for x in row)
    back = fn(cls, args, kwargs)
    assert back == ODD and np.array_equal(back.inertia, ODD.inertia) and back.theta == ODD.theta


def _fly(sc):
    return quadarc.simulate(sc, log=False, warn=False).metrics


@pytest.mark.parametrize("method", ["fork", "spawn"])
def test_a_process_pool_flies_a_scenario(method):
    if method not in multiprocessing.get_all_start_methods():
        pytest.skip(f"no {method} here")
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context(method)) as pool:
        there = pool.submit(_fly, SCENARIO).result(timeout=120)
    assert there == _fly(SCENARIO)

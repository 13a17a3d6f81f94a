"""Issue 17, "accepted, then never flies, silently": a controller configuration whose laws would
overflow somewhere in the flight box of docs/derivation.md §17 is refused where it enters, with
a quadarc.ParameterError naming the field, and every realistic one is still accepted."""

import json
from importlib import resources

import numpy as np
import pytest

import quadarc
from bad_input import raises_naming

QBALL2 = quadarc.Vehicle.qball2()


@pytest.mark.parametrize("params, field", [
    ({"k1": 1e160, "k2": 1e160}, "k1"),
    ({"theta_min": [5e-324] * 4, "theta0": [5e-324] * 4}, "theta_min[0]"),
    ({"k6": 1e300}, "k6"), ({"eps1": 1e-300}, "eps1"), ({"gamma4": 1e300}, "gamma4"),
    ({"theta_max": [1e300, 20, 20, 2]}, "theta_max[0]"),
    ({"kd": 1e300}, "outer.kd"), ({"tilt_max": 1e-300}, "outer.tilt_max"),
    ({"regressor": "desired", "kn1": 1e300}, "kn1"),
])
def test_arc_configurations_that_would_overflow_are_refused_naming_the_field(params, field):
    err = raises_naming(quadarc.ParameterError, quadarc.ArcController, QBALL2, **params,
                        names=[f"{field} must", "got", "flight box"])
    assert isinstance(err, ValueError)


def test_the_measured_regressor_does_not_prove_rows_it_does_not_read():
    quadarc.ArcController(QBALL2, kn1=1e300)


def test_a_vehicle_with_an_overflowing_gravity_cannot_be_flown():
    # g reaches the laws through the vehicle; one with g = 1e300 is refused there or here.
    try:
        v = QBALL2.replace(g=1e300)
    except ValueError:
        return
    raises_naming(ValueError, quadarc.ArcController, v, names="g")


def test_pid_configurations_that_would_overflow_are_refused_naming_the_field():
    for params, field in [({"kpz": 1e160, "kdz": 1e160}, "kpz"), ({"kda": 1e300}, "kda")]:
        s = quadarc.Scenario(duration=0.01, controller="pid", controller_params=params)
        raises_naming(ValueError, quadarc.simulate, s, names=field)


def tuned():
    path = resources.files("quadarc") / "data" / "tuned_gains.json"
    return json.loads(path.read_text())


@pytest.mark.parametrize("regressor", ["measured", "desired"])
@pytest.mark.parametrize("factor", [0.5, 1.0, 2.0])
def test_realistic_arc_configurations_are_accepted_and_fly(regressor, factor):
    d = quadarc.arc_defaults(QBALL2)
    scaled = {k: d[k] * factor for k in ("k1", "k2", "k5", "k6", "k9", "k10", "k11", "k12",
                                         "gamma1", "gamma2", "gamma3", "gamma4")}
    rows = {"ks1": 3.0 * factor, "kn1": 3.0 * factor, "ks4": 10.0 * factor, "kn2": factor}
    for params in ({}, tuned()["arc"]["params"], scaled, rows):
        c = quadarc.ArcController(QBALL2, regressor=regressor, **params)
        s = np.zeros(12)
        s[2] = 0.8
        ref = np.zeros((4, 4))
        ref[2, 0] = 1.0
        w = c.step(s, ref, 1e-3)
        assert np.all(np.isfinite(w)) and "input_rejected" not in c.status["flags"]


def test_the_tuned_pid_is_accepted():
    s = quadarc.Scenario(duration=0.05, controller="pid", controller_params=tuned()["pid"]["params"])
    quadarc.simulate(s)

"""The ARC controller used one step at a time from Python, and its parameter contract."""

import math

import numpy as np
import pytest

import quadarc

# Table I of the paper ("ε_{1,2}" read as ε2, ε3 and "ε_5" as ε4; docs/derivation.md §12).
TABLE_I = dict(k1=2, k2=2, eps1=12, gamma1=2, k5=3.5, k9=3.5, k6=30, k10=30, eps2=2, eps3=2,
               gamma2=500, gamma3=500, k11=5, k12=5, eps4=0.05, gamma4=20)


def hold(z=1.0):
    r = np.zeros((4, 4))
    r[2, 0] = z
    return r


def test_defaults_are_table_i_and_the_documented_outer_rule():
    d = quadarc.arc_defaults()
    for k, v in TABLE_I.items():
        assert d[k] == v, k
    g, lam = 9.81, 1.5  # triple pole at −1.5 rad/s
    assert d["kp"] == pytest.approx(3 * lam**2 / g)
    assert d["ki"] == pytest.approx(lam**3 / g)
    assert d["kd"] == pytest.approx(3 * lam / g)
    v = quadarc.Vehicle.qball2()
    assert d["theta0"] == v.theta
    np.testing.assert_allclose(d["theta_min"], np.array(v.theta) * 0.8 / 1.2)
    np.testing.assert_allclose(d["theta_max"], np.array(v.theta) * 1.2 / 0.8)
    assert quadarc.ArcController().config == d


def test_hover_on_target():
    c = quadarc.ArcController()
    s = np.zeros(12)
    s[2] = 1.0
    w = c.step(s, hold(1.0), 1e-3)
    np.testing.assert_allclose(w, quadarc.hover_command(quadarc.Vehicle.qball2()), rtol=1e-12)
    st = c.status
    assert st["flags"] == []
    assert st["errors"]["e1"] == 0.0


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_measurement_is_rejected_and_reported(bad):
    c = quadarc.ArcController()
    s = np.zeros(12)
    s[2] = 0.9
    w0 = c.step(s, hold(), 1e-3)
    th = c.theta_hat
    s[7] = bad
    w = c.step(s, hold(), 1e-3)
    np.testing.assert_array_equal(w, w0)
    assert "input_rejected" in c.status["flags"]
    assert c.theta_hat == th
    assert np.all(np.isfinite(w))


@pytest.mark.parametrize(
    "params, field",
    [({"k1": -1.0}, "k1"), ({"gamma2": -0.5}, "gamma2"), ({"eps4": 0.0}, "eps4"), ({"kp": math.nan}, "kp"),
     ({"theta_min": [5, 5, 5, 0.5], "theta_max": [4, 12, 12, 1.5]}, "theta_bounds[0]"),
     ({"theta0": [20, 8, 8, 1]}, "theta0[0]"), ({"tilt_max": 2.0}, "tilt_max")],
)
def test_invalid_parameters_name_the_field(params, field):
    with pytest.raises(quadarc.ParameterError, match=field.replace("[", r"\[").replace("]", r"\]")):
        quadarc.ArcController(**params)


def test_unknown_parameter_is_a_type_error():
    with pytest.raises(TypeError, match="unknown ARC parameter 'k3'"):
        quadarc.ArcController(k3=1.0)


def test_reference_shape_is_checked():
    c = quadarc.ArcController()
    with pytest.raises(quadarc.ShapeError, match=r"\(4, 4\)"):
        c.step(np.zeros(12), np.zeros((3, 4)), 1e-3)
    with pytest.raises(quadarc.ShapeError, match=r"\(12,\)"):
        c.step(np.zeros(11), hold(), 1e-3)


def test_reset_restores_initial_estimates():
    c = quadarc.ArcController()
    s = np.zeros(12)
    for _ in range(100):
        c.step(s, hold(1.0), 1e-3)
    assert c.theta_hat != quadarc.Vehicle.qball2().theta
    c.reset()
    assert c.theta_hat == quadarc.Vehicle.qball2().theta


def test_status_terms_add_up_to_u():
    c = quadarc.ArcController()
    s = np.zeros(12)
    s[2] = 0.7
    s[1] = 0.2
    c.step(s, hold(1.0), 1e-3)
    st = c.status
    for (ua, us1, us2), u in zip(st["terms"], st["u"]):
        assert ua + us1 + us2 == pytest.approx(u)

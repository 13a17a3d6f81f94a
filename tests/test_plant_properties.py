"""Property tests of quadarc.Plant (hypothesis).

Domain (the plant's intended envelope): |phi|, |theta| < 80 deg (Z-X-Y Euler angles are
singular at phi = +-90 deg, det W = cos(phi), note §2), |omega| < 50 rad/s, |v| < 50 m/s,
rotor commands in [0, 1], no payload or a payload of 0-1 kg at |offset| < 0.3 m.
Profiles: tests/conftest.py (QUADARC_HYPOTHESIS_PROFILE=ci|deep).
"""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import quadarc
import reference_model as rm

MAX_TILT = np.deg2rad(80.0)

# Vehicles: the paper's QBall2; an asymmetric one with products of inertia; and the
# 10x smaller inertia that the note (§11, item 25) thinks closer to the real QBall2.
ASYM_INERTIA = np.array([[0.2, 0.01, -0.005], [0.01, 0.3, 0.008], [-0.005, 0.008, 0.4]])
SMALL_INERTIA = np.diag([0.03, 0.03, 0.04])
VEHICLES = [
    ("qball2", rm.QBALL2),
    ("asym", rm.Params(1.73, ASYM_INERTIA, 12.0, 0.4, 0.2, 9.81)),
    ("small-inertia", rm.Params(1.73, SMALL_INERTIA, 12.0, 0.4, 0.2, 9.81)),
]


def make_vehicle(name, prm):
    if name == "qball2":
        return quadarc.Vehicle.qball2()
    return quadarc.Vehicle(
        mass=prm.mass, inertia=prm.inertia, ct=prm.ct, cq=prm.cq, arm=prm.arm, g=prm.g
    )


def floats(lo, hi, **kw):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False, **kw)


def ball(radius):
    """3-vectors with Euclidean norm < radius."""
    return st.tuples(*[floats(-radius, radius)] * 3).filter(
        lambda v: float(np.linalg.norm(v)) < radius
    )


@st.composite
def states(draw, z_min=-5.0):
    pos = [draw(floats(-1e3, 1e3)), draw(floats(-1e3, 1e3)), draw(floats(z_min, 1e3))]
    vel = draw(ball(50.0))
    att = [
        draw(floats(-MAX_TILT, MAX_TILT, exclude_min=True, exclude_max=True)),
        draw(floats(-MAX_TILT, MAX_TILT, exclude_min=True, exclude_max=True)),
        draw(floats(-10.0, 10.0)),  # psi: any heading, also unwrapped
    ]
    rates = draw(ball(50.0))
    return np.array([*pos, *vel, *att, *rates], dtype=float)


commands = st.tuples(*[floats(0.0, 1.0)] * 4).map(lambda w: np.array(w, dtype=float))

payloads = st.one_of(
    st.none(),
    st.tuples(floats(0.0, 1.0, exclude_min=True), ball(0.3)),
)

vehicles = st.sampled_from(VEHICLES)


def build(vehicle_entry, payload, ground=False, substeps=1):
    """The quadarc plant and the reference parameters for the same configuration."""
    name, prm = vehicle_entry
    plant = quadarc.Plant(make_vehicle(name, prm), substeps=substeps, ground=ground)
    if payload is not None:
        mass, offset = payload
        plant.attach(quadarc.Payload(mass, offset=offset))
        prm = prm.with_payload(mass, offset)
    return plant, prm


@given(
    vehicle=vehicles,
    payload=payloads,
    s=states(),
    w=commands,
    ground=st.booleans(),
    substeps=st.integers(1, 3),
    dt=floats(1e-4, 2e-3),
)
def test_finite_inputs_give_finite_outputs(vehicle, payload, s, w, ground, substeps, dt):
    # dt <= 2 ms keeps every RK4 stage inside |phi| < 86 deg: |phi'| <= |omega| < 50 rad/s.
    plant, _ = build(vehicle, payload, ground=ground, substeps=substeps)
    d = plant.derivative(s, w)
    assert d.shape == (12,) and d.dtype == np.float64
    assert np.all(np.isfinite(d)), d
    s1 = plant.step(s, w, dt)
    assert s1.shape == (12,) and s1.dtype == np.float64
    assert np.all(np.isfinite(s1)), s1


@given(
    vehicle=vehicles,
    payload=payloads,
    s=states(),
    w=commands,
    ground=st.booleans(),
    substeps=st.integers(1, 3),
    dt=floats(1e-4, 2e-3),
)
def test_same_inputs_give_the_same_bits(vehicle, payload, s, w, ground, substeps, dt):
    plant, _ = build(vehicle, payload, ground=ground, substeps=substeps)
    other, _ = build(vehicle, payload, ground=ground, substeps=substeps)
    s_before, w_before = s.tobytes(), w.tobytes()
    d = plant.derivative(s, w).tobytes()
    assert plant.derivative(s, w).tobytes() == d
    assert other.derivative(s, w).tobytes() == d
    s1 = plant.step(s, w, dt).tobytes()
    assert plant.step(s, w, dt).tobytes() == s1
    assert other.step(s, w, dt).tobytes() == s1
    # ... and the inputs are left alone.
    assert s.tobytes() == s_before and w.tobytes() == w_before


@given(vehicle=vehicles, payload=payloads, s=states(), w=commands)
def test_derivative_equals_reference(vehicle, payload, s, w):
    # ground=False: the airborne vector field everywhere (the reference has no floor).
    plant, prm = build(vehicle, payload, ground=False)
    d = plant.derivative(s, w)
    expected = rm.derivative(prm, s, w)
    # Relative to the size of the terms of each component (reference_model.derivative_scale).
    err = rm.relative_error(d, expected, rm.derivative_scale(prm, s, w))
    assert err < 1e-10, (err, d, expected)

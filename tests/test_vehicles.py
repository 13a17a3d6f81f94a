"""Rotor geometry from data and the vehicle presets (issue 15, items 1 and 2).

Independent truth: the allocation written out by hand from the rotors' positions and turns
(τ = r × T e3 ∓ cQ), RotorPy's own parameter files (rotorpy 3.0, the source the presets cite),
RotorPy's own wrench code, and N N⁻¹ = I.
"""

from __future__ import annotations

import math
import pickle
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import quadarc
from quadarc import Vehicle, gains
from quadarc.scenario_file import load_scenario, scenario_to_toml

QB = Vehicle.qball2()


def hand_allocation(rotors):
    """A = [cT; y cT; −x cT; ±cQ] per rotor, scaled by each row's largest entry."""
    a = np.array([[r["ct"], r["y"] * r["ct"], -r["x"] * r["ct"], (-1.0 if r["ccw"] else 1.0) * r["cq"]]
                  for r in rotors]).T
    k = np.abs(a).max(axis=1)
    # A row of zeros (no rotor gives that torque) stays zero, as in the core.
    return a / np.where(k > 0, k, 1.0)[:, None], k


def test_plus_and_x_allocations_are_the_hand_written_ones():
    m0 = np.array([[1, 1, 1, 1], [0, 0, 1, -1], [1, -1, 0, 0], [1, 1, -1, -1]], dtype=float)
    np.testing.assert_array_equal(QB.allocation, m0)
    assert QB.allocation_scale == [12.0, 0.2 * 12.0, 0.2 * 12.0, 0.4]
    x = QB.replace(layout="x")
    # PX4's quad X order: 1 front right CCW, 2 back left CCW, 3 front left CW, 4 back right CW.
    nx = np.array([[1, 1, 1, 1], [-1, 1, 1, -1], [-1, 1, -1, 1], [-1, -1, 1, 1]], dtype=float)
    np.testing.assert_array_equal(x.allocation, nx)
    assert x.allocation_scale[1] == pytest.approx(12.0 * 0.2 / math.sqrt(2), rel=1e-15)
    assert x.theta[1] == pytest.approx(12.0 * 0.2 / math.sqrt(2) / 0.3, rel=1e-15)


ODD = [
    {"x": 0.21, "y": -0.13, "ccw": True, "ct": 11.0, "cq": 0.35},
    {"x": -0.18, "y": 0.16, "ccw": True, "ct": 12.5, "cq": 0.41},
    {"x": 0.15, "y": 0.19, "ccw": False, "ct": 10.2, "cq": 0.38},
    {"x": -0.2, "y": -0.17, "ccw": False, "ct": 12.0, "cq": 0.4},
]
VEHICLES = {"plus": QB, "x": QB.replace(layout="x"), "odd": Vehicle(mass=1.5, inertia=[0.3, 0.3, 0.4], rotors=ODD),
            **{name: Vehicle.preset(name) for name in Vehicle.presets()}}


@pytest.mark.parametrize("name", list(VEHICLES))
def test_the_inverse_within_1e_12_and_the_hover_has_no_torque(name):
    v = VEHICLES[name]
    n, inv = v.allocation, v.allocation_inverse
    assert np.abs(n @ inv - np.eye(4)).max() < 1e-12
    assert np.abs(inv @ n - np.eye(4)).max() < 1e-12
    hand, k = hand_allocation(v.rotors)
    np.testing.assert_allclose(n, hand, rtol=0, atol=1e-15)
    np.testing.assert_allclose(v.allocation_scale, k, rtol=1e-15)
    # Hover: the wrench of the hover commands is the weight along z and nothing else.
    w2 = np.array(v.hover_w2)
    wrench = np.diag(k) @ hand @ w2
    assert wrench[0] == pytest.approx(v.mass * v.g, rel=1e-12)
    assert np.abs(wrench[1:]).max() < 1e-12 * v.mass * v.g * v.arm


rotor = st.fixed_dictionaries({
    "x": st.floats(-0.4, 0.4), "y": st.floats(-0.4, 0.4), "ccw": st.booleans(),
    "ct": st.floats(1.0, 20.0), "cq": st.floats(0.05, 1.0)})


@given(st.lists(rotor, min_size=4, max_size=4))
def test_any_geometry_is_inverted_or_refused_naming_the_cause(rotors):
    """The cause, found independently (numpy): one turn for all four; an allocation singular or
    conditioned past 10⁶ (∞-norm); a torque-free hover that needs a rotor to pull down."""
    n, _ = hand_allocation(rotors)
    with np.errstate(all="ignore"):
        cond = np.linalg.cond(n, np.inf)
    if len({r["ccw"] for r in rotors}) == 1:
        want = "all four rotors turn the same way"
    elif not np.isfinite(cond) or cond > 1e6:
        want = "singular or nearly so"
    else:
        share = np.linalg.solve(n, [1.0, 0, 0, 0])
        want = "pull downwards" if share.min() <= 1e-9 * share.max() else None
    try:
        v = Vehicle(mass=1.5, inertia=[0.3, 0.3, 0.4], rotors=rotors)
    except ValueError as e:
        # At the 10⁶ edge the two conditioning estimates may disagree by rounding: not drawn here.
        assert want is not None and want in str(e), (want, str(e))
        return
    assert want is None
    inv = v.allocation_inverse
    np.testing.assert_allclose(v.allocation, n, rtol=0, atol=1e-14)
    assert np.abs(n @ inv - np.eye(4)).max() < 1e-9 * max(1.0, np.abs(inv).max())
    assert min(v.hover_w2) > 0


def test_bad_geometries_name_their_cause():
    rotors = QB.replace(layout="x").rotors
    same = [{**r, "ccw": True} for r in rotors]
    with pytest.raises(ValueError, match="all four rotors turn the same way"):
        Vehicle(mass=1.73, inertia=[0.3, 0.3, 0.4], rotors=same)
    line = [{**r, "y": 0.0} for r in rotors]
    with pytest.raises(ValueError, match="one line"):
        Vehicle(mass=1.73, inertia=[0.3, 0.3, 0.4], rotors=line)
    ahead = [{**r, "x": r["x"] + 0.5} for r in rotors]
    with pytest.raises(ValueError, match="outside the rotors' polygon"):
        Vehicle(mass=1.73, inertia=[0.3, 0.3, 0.4], rotors=ahead)
    bad = [dict(r) for r in rotors]
    bad[2]["ct"] = -1.0
    with pytest.raises(ValueError, match=r"rotors\[2\]\.ct must be > 0"):
        Vehicle(mass=1.73, inertia=[0.3, 0.3, 0.4], rotors=bad)
    with pytest.raises(ValueError, match="4 rotors"):
        Vehicle(mass=1.73, inertia=[0.3, 0.3, 0.4], rotors=rotors[:3])
    with pytest.raises(TypeError, match=r'rotors\[0\] needs "cq"'):
        Vehicle(mass=1.73, inertia=[0.3, 0.3, 0.4], rotors=[{k: v for k, v in r.items() if k != "cq"} for r in rotors])
    with pytest.raises(TypeError, match="unknown key 'height'"):
        Vehicle(mass=1.73, inertia=[0.3, 0.3, 0.4], rotors=[{**r, "height": 0.0} for r in rotors])
    with pytest.raises(TypeError, match="not both"):
        Vehicle(mass=1.73, inertia=[0.3, 0.3, 0.4], ct=12, cq=0.4, arm=0.2, rotors=rotors)
    with pytest.raises(ValueError, match="layout must be one of 'plus', 'x'"):
        QB.replace(layout="hexa")
    with pytest.raises(ValueError, match='unknown vehicle preset "bebop"; the presets are: qball2, crazyflie, hummingbird'):
        Vehicle.preset("bebop")


def test_any_vehicle_pickles_and_reprs_to_the_bit():
    for v in [*VEHICLES.values(), QB.replace(mass=0.8, inertia=[[0.01, 0.001, 0], [0.001, 0.012, 0], [0, 0, 0.02]])]:
        assert pickle.loads(pickle.dumps(v)) == v
        assert eval(repr(v), {"Vehicle": Vehicle}) == v


def test_scenario_files_carry_any_vehicle(tmp_path):
    for v in [VEHICLES["x"], VEHICLES["odd"]]:
        sc = quadarc.scenarios.get("paper-simulation", vehicle=v)
        text = scenario_to_toml(sc)
        f = tmp_path / "s.toml"
        f.write_text(text)
        back = load_scenario(f)
        assert back.vehicle == v
    f.write_text("[vehicle]\nrotors = [{x = 0.1, y = 0.0, ccw = false, ct = 1.0, cq = -0.1}]\n")
    with pytest.raises(ValueError, match=r"vehicle\.rotors must hold 4 rotors"):
        load_scenario(f)


def test_the_motor_order_follows_the_vehicles_rotors():
    x = QB.replace(layout="x")
    assert quadarc.autopilot.motor_order("quad_x", vehicle=x) == (0, 1, 2, 3)
    # RotorPy's r1 front left CW, r2 front right CCW, r3 back right CW, r4 back left CCW; PX4's
    # motor 1 is front right CCW, 2 back left CCW, 3 front left CW, 4 back right CW.
    assert quadarc.autopilot.motor_order("quad_x", vehicle=Vehicle.crazyflie()) == (1, 3, 0, 2)
    assert quadarc.autopilot.motor_order("ardupilot_quad_plus") == (3, 2, 1, 0)
    with pytest.raises(ValueError, match="no rotor turning this motor.s way within 30°"):
        quadarc.autopilot.motor_order("ardupilot_quad_plus", vehicle=x)


@pytest.mark.parametrize("controller", ["arc", "pid", "px4"])
def test_an_x_flies_the_experiment_as_the_plus_and_an_odd_vehicle_flies_it_ok(controller):
    """The same closed loop on any geometry. An X with the plus's constants has θ2, θ3 smaller
    by √2 (each rotor's roll arm is d/√2) and twice the differential range: through its own
    allocation it flies the experiment's track (climb, 1 m in x, back, land: roll and pitch in
    use, sensing noise on) as the plus does, to rounding (measured: 1.4e-14 m). ARC needs the
    transferred Γ for it (θ̂2 moves at Γ2 a e/θ2²: Table I's Γ2 on the X adapts twice as fast
    relative to θ2, and the track differs by 2.4e-4 m). The odd layout (unequal rotors,
    off-centre) flies it ok."""
    sc = quadarc.scenarios.get("paper-experiment-rigid", controller=controller)
    plus = quadarc.simulate(sc, warn=False)
    on_x = sc.replace(vehicle=VEHICLES["x"])
    if controller == "arc":
        on_x = on_x.with_params(**gains.transferred(VEHICLES["x"]))
    x = quadarc.simulate(on_x, warn=False)
    assert plus.metrics["max_tilt"] > 0.01
    np.testing.assert_allclose(x.state[:, :3], plus.state[:, :3], rtol=0, atol=1e-12)
    odd = quadarc.simulate(sc.replace(vehicle=VEHICLES["odd"]), warn=False)
    assert odd.metrics["outcome"] == "ok" and max(abs(e) for e in odd.metrics["final_error"].values()) < 0.01


def rotorpy_params(name):
    mod = pytest.importorskip(f"rotorpy.vehicles.{name}_params")
    return mod.quad_params


@pytest.mark.parametrize("name", ["crazyflie", "hummingbird"])
def test_presets_are_rotorpys_numbers(name):
    """Against rotorpy's own parameter files (the source each preset cites)."""
    p = rotorpy_params(name)
    v = Vehicle.preset(name)
    assert v.mass == p["mass"]
    np.testing.assert_array_equal(v.inertia, np.diag([p["Ixx"], p["Iyy"], p["Izz"]]))
    assert (p["Ixy"], p["Iyz"], p["Ixz"]) == (0.0, 0.0, 0.0)
    wmax = p["rotor_speed_max"]
    for r, (key, pos), d in zip(v.rotors, p["rotor_pos"].items(), p["rotor_directions"]):
        assert (r["x"], r["y"]) == (pos[0], pos[1]), key
        assert pos[2] == 0.0
        # RotorPy's direction +1 puts a +z reaction on the body: the rotor turns clockwise.
        assert r["ccw"] == (d < 0), key
        assert r["ct"] == pytest.approx(p["k_eta"] * wmax**2, rel=1e-15)
        assert r["cq"] == pytest.approx(p["k_m"] * wmax**2, rel=1e-15)
        assert r["z"] == pos[2]
        # The Crazyflie's file gives no radius (the preset takes RotorS's).
        assert r["radius"] == p.get("rotor_radius", 0.0225)


def test_each_vehicle_carries_its_rotors_radius_and_height():
    # The cited numbers: the QBall2's 10-inch propellers (docs/derivation.md §20), RotorS's
    # crazyflie2.xacro radius_rotor, RotorPy's hummingbird_params rotor_radius; every rotor
    # plane through the centre of mass.
    for v, radius in [(QB, 0.127), (Vehicle.crazyflie(), 0.0225), (Vehicle.hummingbird(), 0.10)]:
        assert v.rotor_radius == radius and v.rotor_height == 0.0
        assert [(r["radius"], r["z"]) for r in v.rotors] == [(radius, 0.0)] * 4
    # A vehicle of one's own has none unless given; equal rotors take it as one number.
    own = dict(mass=0.8, inertia=[0.01, 0.01, 0.02], ct=6.0, cq=0.1, arm=0.12, layout="x")
    assert Vehicle(**own).rotor_radius is None and Vehicle(**own).rotors[0]["radius"] is None
    v = Vehicle(**own, rotor_radius=0.06, rotor_height=0.02)
    assert (v.rotor_radius, v.rotor_height) == (0.06, 0.02) and v != Vehicle(**own)
    assert all((r["radius"], r["z"]) == (0.06, 0.02) for r in v.rotors)
    # Neither enters the allocation, Θ or the gains' fingerprint.
    assert v.theta == Vehicle(**own).theta and gains.fingerprint(v) == gains.fingerprint(Vehicle(**own))
    np.testing.assert_array_equal(v.allocation, Vehicle(**own).allocation)
    # replace keeps them unless told, and sets every rotor's.
    assert QB.replace(arm=0.25, layout="x").rotor_radius == 0.127
    assert QB.replace(rotor_radius=0.1).rotor_radius == 0.1
    odd = Vehicle(mass=1.5, inertia=[0.3, 0.3, 0.4], rotors=[{**r, "radius": 0.1 + 0.01 * i, "z": 0.03}
                                                               for i, r in enumerate(ODD)])
    assert odd.rotor_radius is None and odd.rotor_height == 0.03
    assert [r["radius"] for r in odd.rotors] == [0.1 + 0.01 * i for i in range(4)]
    assert odd.replace(mass=1.6).rotors[3]["radius"] == 0.13
    assert odd.replace(rotor_radius=0.1).rotor_radius == 0.1
    # Refused, named: out of range, not finite, or given both ways.
    with pytest.raises(ValueError, match="rotor_radius must be >= 0"):
        Vehicle(**own, rotor_radius=-0.1)
    with pytest.raises(ValueError, match="rotor_height must lie in"):
        Vehicle(**own, rotor_height=2e3)
    with pytest.raises(ValueError, match=r"rotors\[1\]\.z must be finite"):
        Vehicle(mass=1.5, inertia=[0.3, 0.3, 0.4], rotors=[{**r, "z": math.nan if i == 1 else 0.0}
                                                          for i, r in enumerate(ODD)])
    with pytest.raises(ValueError, match=r"rotors\[2\]\.radius must lie in"):
        Vehicle(mass=1.5, inertia=[0.3, 0.3, 0.4], rotors=[{**r, "radius": 5e3 if i == 2 else None}
                                                          for i, r in enumerate(ODD)])
    with pytest.raises(TypeError, match="give each rotor's radius and z"):
        Vehicle(mass=1.5, inertia=[0.3, 0.3, 0.4], rotors=ODD, rotor_radius=0.1)
    # They cross pickles, reprs and files to the bit.
    for w in (v, odd):
        assert pickle.loads(pickle.dumps(w)) == w and eval(repr(w), {"Vehicle": Vehicle}) == w


@pytest.mark.parametrize("name", ["crazyflie", "hummingbird"])
def test_presets_wrench_matches_rotorpys_own_code(name):
    """RotorPy's Multirotor.compute_body_wrench, at rest in still air, for rotor speeds
    ω = w ω_max, against A w²."""
    p = rotorpy_params(name)
    multirotor = pytest.importorskip("rotorpy.vehicles.multirotor")
    quad = multirotor.Multirotor(p)
    v = Vehicle.preset(name)
    hand, k = hand_allocation(v.rotors)
    rng = np.random.default_rng(3)
    for _ in range(5):
        w = rng.uniform(0.2, 1.0, 4)
        omega = w * p["rotor_speed_max"]
        f, m = quad.compute_body_wrench(np.zeros(3), omega, np.zeros(3))
        ours = np.diag(k) @ hand @ (w**2)
        assert ours[0] == pytest.approx(f[2], rel=1e-12)
        np.testing.assert_allclose(ours[1:], m, rtol=1e-12, atol=1e-15)


def test_vehicle_files_round_trip_to_the_bit(tmp_path):
    odd = Vehicle(mass=1.5, inertia=[0.3, 0.3, 0.4], rotors=[{**r, "radius": 0.1 + 0.01 * i, "z": 0.03 * (i == 3)}
                                                               for i, r in enumerate(ODD)])
    for v in [QB, QB.replace(layout="x"), Vehicle.crazyflie(), Vehicle.hummingbird(), odd, VEHICLES["odd"],
              QB.replace(rotor_height=-0.02, rotor_radius=0.0),
              QB.replace(mass=0.8, inertia=[[0.01, 0.001, 0], [0.001, 0.012, 0], [0, 0, 0.02]])]:
        f = tmp_path / "v.toml"
        v.to_file(f)
        assert Vehicle.from_file(f) == v
    # A [vehicle] table (a scenario file's) reads the same.
    f = tmp_path / "t.toml"
    f.write_text('[vehicle]\nmass = 0.8\ninertia = [0.01, 0.01, 0.02]\nct = 6.0\ncq = 0.1\narm = 0.12\nlayout = "x"\n')
    v = Vehicle.from_file(f)
    assert (v.mass, v.layout, v.arm) == (0.8, "x", 0.12)
    f.write_text('mass = 0.8\ninertia = [0.01, 0.01, 0.02]\nct = 6.0\ncq = 0.1\narm = -0.12\n')
    with pytest.raises(ValueError, match="arm must be > 0"):
        Vehicle.from_file(f)
    f.write_text('mass = 0.8\ninertia = [0.01, 0.01, 0.02]\nct = 6.0\ncq = 0.1\narm = 0.1\nspan = 3\n')
    with pytest.raises(ValueError, match="unknown key 'span'"):
        Vehicle.from_file(f)


def test_transferred_gains_follow_the_stated_rule():
    base = quadarc.arc_defaults(QB)
    for name in ["crazyflie", "hummingbird"]:
        v = Vehicle.preset(name)
        g = gains.transferred(v)
        for i in range(4):
            assert g[f"gamma{i + 1}"] == pytest.approx(base[f"gamma{i + 1}"] * (v.theta[i] / QB.theta[i]) ** 2,
                                                       rel=1e-15)
        # The outer loop at the QBall2's tuned pole; the same result is built in for the preset.
        assert {k: g[k] for k in ("kp", "ki", "kd")} == gains.tuned_params("qball2", "arc")
        assert gains.tuned_params(name, "arc") == g
    # On the QBall2 the rule gives back Table I and the tuned outer loop, to the bit.
    g = gains.transferred(QB)
    assert all(g[f"gamma{i}"] == base[f"gamma{i}"] for i in range(1, 5))
    with pytest.raises(ValueError, match="only 'arc' has a rule"):
        gains.transferred(QB, "pid")


@pytest.mark.parametrize("name", ["crazyflie", "hummingbird"])
@pytest.mark.parametrize("scenario", ["paper-simulation", "paper-experiment"])
def test_each_preset_flies_the_papers_flights_ok(name, scenario):
    """ARC with the transferred gains flies the paper's simulation and experiment (the cable, its
    rig and payload scaled to the vehicle) with outcome ok, no warning, and the track the paper's
    figures show on the QBall2: within 1 cm at the end, never tilted past 0.1 rad (the
    experiment's largest tilt on the QBall2 is 0.03 rad; the Crazyflie's measured 0.081)."""
    v = Vehicle.preset(name)
    sc = quadarc.scenarios.for_vehicle(scenario, v)
    assert sc.vehicle == v
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = quadarc.simulate(sc).metrics
    assert m["outcome"] == "ok"
    assert max(abs(e) for e in m["final_error"].values()) < 0.01
    assert m["max_tilt"] < 0.1


def test_the_command_line_flies_a_scenario_on_a_preset_or_a_vehicle_file(tmp_path, capsys):
    from quadarc import FlightResult, cli

    assert cli.main(["run", "paper-simulation", "--vehicle", "crazyflie", "--out", str(tmp_path)]) == 0
    r = FlightResult.load(tmp_path / "paper-simulation-crazyflie")
    assert r.scenario.vehicle == Vehicle.crazyflie() and r.metrics["outcome"] == "ok"
    # The payload at the QBall2's fraction of the mass.
    assert r.scenario.events[0].action.mass == pytest.approx(0.4 / 1.73 * 0.03, rel=1e-15)
    f = tmp_path / "mine.toml"
    VEHICLES["odd"].to_file(f)
    assert cli.main(["run", "paper-simulation", "--vehicle", str(f), "--out", str(tmp_path)]) == 0
    assert FlightResult.load(tmp_path / "paper-simulation-own-vehicle").scenario.vehicle == VEHICLES["odd"]
    assert cli.main(["run", "paper-simulation", "--vehicle", "bebop", "--out", str(tmp_path)]) != 0
    assert 'unknown vehicle preset "bebop"' in capsys.readouterr().err


def test_a_preset_flown_with_another_vehicles_gains_warns():
    """The presets share the QBall2's outer loop: only their Γ tell the results apart, and
    flying a preset without them (or with another preset's) is another vehicle's result."""
    for name, other in [("crazyflie", "hummingbird"), ("hummingbird", "crazyflie")]:
        v = Vehicle.preset(name)
        base = quadarc.scenarios.get("paper-simulation", vehicle=v)
        assert gains.tuning_problem(base.with_params(**gains.tuned_params(name, "arc"))) is None
        for wrong in (gains.tuned_params("qball2", "arc"), gains.tuned_params(other, "arc")):
            problem = gains.tuning_problem(base.with_params(**wrong))
            assert problem is not None and "tuned for" in problem


def test_transferred_gains_make_a_scaled_vehicle_fly_the_qball2s_flight():
    """Independent check of the rule: a QBall2 with twice the thrust and torque constants has Θ
    doubled and, flown with the transferred gains, the same closed loop (u halves, θ̂ doubles),
    so the same trajectory to rounding; with Table I's Γ unscaled it does not."""
    twice = QB.replace(ct=24.0, cq=0.8)
    sc = quadarc.scenarios.get("paper-experiment-rigid")
    ref = quadarc.simulate(sc, warn=False)
    same = quadarc.simulate(sc.replace(vehicle=twice).with_params(**gains.transferred(twice)), warn=False)
    plain = quadarc.simulate(sc.replace(vehicle=twice), warn=False)
    np.testing.assert_allclose(same.state[:, :3], ref.state[:, :3], rtol=0, atol=1e-12)
    np.testing.assert_allclose(same.theta_hat, 2 * ref.theta_hat, rtol=1e-12)
    assert np.abs(plain.state[:, 2] - ref.state[:, 2]).max() > 1e-3


def test_rotors_may_be_any_mapping_and_hover_command_refuses_unequal_shares():
    from types import MappingProxyType

    v = Vehicle(mass=1.5, inertia=[0.3, 0.3, 0.4], rotors=[MappingProxyType(r) for r in ODD])
    assert v == VEHICLES["odd"]
    with pytest.raises(TypeError, match=r"rotors\[0\]: unknown key 1"):
        Vehicle(mass=1.5, inertia=[0.3, 0.3, 0.4], rotors=[{**ODD[0], 1: 2}, *ODD[1:]])
    assert quadarc.hover_command(VEHICLES["x"]) == quadarc.hover_command(QB)
    with pytest.raises(ValueError, match="hover at different commands"):
        quadarc.hover_command(VEHICLES["odd"])

"""The air near the floor and around the vehicle, and the load's floor (arc-core plant/aero.rs,
plant/mod.rs; docs/derivation.md §20), against independent truth: Cheeseman–Bennett's formula,
drag written again in numpy from RotorPy's form (aero_model.py), Coulomb's law, and the
closed-form fall of a body with quadratic drag."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import quadarc
import quadarc.scenario_file
from aero_model import aero_derivative, ge_ratio
from reference_model import params_from, rotation

G = 9.81
V = quadarc.Vehicle.qball2()
PRM = params_from(V)
GE = quadarc.ground_effect_defaults()
DRAG = quadarc.drag_defaults()
DEF = quadarc.cable_defaults()
FLOOR = -DEF["floor_depth"]


def state(z=1.0, **kw):
    s = np.zeros(12)
    s[2] = z
    for i, name in enumerate(quadarc.STATE_NAMES):
        if name in kw:
            s[i] = kw[name]
    return s


# ---------------------------------------------------------------------------- ground effect


def test_the_defaults_are_the_documented_ones():
    # R = 5 in (10-inch propellers), clip at R/2; RotorPy's Hummingbird drag; wood on wood;
    # ArduPilot's C_d; no payload area unless asked.
    assert GE == {"min_height": 0.5}
    assert (V.rotor_radius, V.rotor_height) == (0.127, 0.0)
    assert DRAG == pytest.approx({"parasitic_xy": 0.5e-2, "parasitic_z": 1e-2, "rotor_xy": 1.19e-4 * 1500,
                                  "rotor_z": 2.32e-4 * 1500}, rel=1e-15)
    assert (DEF["friction"], DEF["drag_coefficient"], DEF["drag_area"], DEF["air_density"]) == (0.5, 1.0, 0.0, 1.225)


@pytest.mark.parametrize("z", [0.0, 0.25, 1.2])
def test_ground_effect_equals_cheeseman_bennett_at_three_heights(z):
    # Level, the rotor plane 0.15 + z m above the floor: z̈ + g = k F/M with
    # k = 1/(1 − (R/(4h))²), written out here from the formula.
    w = np.array([0.6, 0.61, 0.59, 0.6])
    s = state(z)
    h = z + 0.15
    k = 1.0 / (1.0 - (0.127 / (4.0 * h)) ** 2)
    thrust = float(V.ct) * np.sum(w**2)
    d = quadarc.Plant(V, ground_effect={}).derivative(s, w)
    assert d[5] + G == pytest.approx(k * thrust / float(V.mass), rel=1e-13)
    np.testing.assert_allclose(d, aero_derivative(PRM, s, w, ge=GE), rtol=1e-12, atol=1e-14)


@given(z=st.floats(0.0, 1.0), att=st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5), st.floats(-3.0, 3.0)),
       w=st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4), height=st.floats(-0.05, 0.1),
       radius=st.floats(0.05, 0.25))
def test_ground_effect_takes_each_rotor_at_its_own_hub(z, att, w, height, radius):
    # Tilted near the floor each hub has its own height and ratio (its radius the vehicle's):
    # against the numpy restatement, rotor by rotor.
    v = V.replace(rotor_radius=radius, rotor_height=height)
    s = state(z, phi=att[0], theta=att[1], psi=att[2], p=0.3, q=-0.2, r=0.1)
    d = quadarc.Plant(v, ground_effect={}).derivative(s, w)
    want = aero_derivative(PRM, s, w, ge=GE, radius=radius, height=height)
    np.testing.assert_allclose(d, want, rtol=1e-12, atol=1e-13)


@given(z=st.floats(0.0, 0.6), att=st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5), st.floats(-3.0, 3.0)),
       w=st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4),
       heights=st.lists(st.floats(-0.05, 0.1), min_size=4, max_size=4),
       radii=st.lists(st.floats(0.05, 0.25), min_size=4, max_size=4))
def test_rotors_of_their_own_radius_and_height_each_take_their_own_ratio(z, att, w, heights, radii):
    # The plus layout given rotor by rotor, each with its own hub height and radius, with drag:
    # against the restatement.
    rotors = [{**r, "z": h, "radius": rr} for r, h, rr in zip(V.rotors, heights, radii)]
    v = quadarc.Vehicle(mass=V.mass, inertia=V.inertia, rotors=rotors)
    s = state(z, phi=att[0], theta=att[1], psi=att[2], vx=0.5, p=0.3, q=-0.2, r=0.1)
    d = quadarc.Plant(v, ground_effect={}, drag={}).derivative(s, w)
    want = aero_derivative(PRM, s, w, ge=GE, drag=DRAG, radius=radii, height=heights)
    np.testing.assert_allclose(d, want, rtol=1e-12, atol=1e-13)


def test_a_tilt_near_the_floor_is_pushed_back_level():
    # Rolled 0.2 rad just above the floor, the lower rotor (4, on the right) is nearer the
    # floor than rotor 3 and pulls harder: the roll acceleration is more negative than without
    # the floor (the restoring moment a single ratio for the four did not give). Up high it
    # vanishes.
    w = np.full(4, 0.6)
    bare = quadarc.Plant(V)
    ge = quadarc.Plant(V, ground_effect={})
    low = state(0.0, phi=0.2)
    assert ge.derivative(low, w)[9] < bare.derivative(low, w)[9] - 0.05
    high = state(20.0, phi=0.2)
    assert ge.derivative(high, w)[9] == pytest.approx(bare.derivative(high, w)[9], abs=1e-4)


def test_ground_effect_is_clipped_at_half_a_rotor_radius():
    # With the floor 0 m under the rotor plane (floor_depth 0, at rest height) the ratio would
    # be infinite at R/4; it is held at 1/(1 − (1/2)²) = 4/3.
    p = quadarc.Plant(V, floor_depth=0.0, ground_effect={})
    w = np.full(4, 0.6)
    d = p.derivative(state(0.01), w)
    assert d[5] + G == pytest.approx(4.0 / 3.0 * float(V.ct) * 4 * 0.36 / float(V.mass), rel=1e-13)
    assert ge_ratio(0.01, 0.127, 0.5) == pytest.approx(4.0 / 3.0)


# ---------------------------------------------------------------------------- drag

angles = st.floats(-0.6, 0.6)
speeds = st.lists(st.floats(-8.0, 8.0), min_size=3, max_size=3)
rates = st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3)


@given(v=speeds, wind=speeds, att=st.tuples(angles, angles, st.floats(-3.0, 3.0)), om=rates,
       w=st.floats(0.0, 1.0))
def test_drag_opposes_the_air_velocity(v, wind, att, om, w):
    # Equal rotor speeds: the force's part from the drag, R(D + Σ H_i), has a negative
    # component along v − v_wind (zero only in still air), and the whole field equals the
    # numpy restatement.
    s = state(3.0, vx=v[0], vy=v[1], vz=v[2], phi=att[0], theta=att[1], psi=att[2], p=om[0], q=om[1], r=om[2])
    p = quadarc.Plant(V, drag={})
    p.set_air_velocity(wind)
    ws = np.full(4, w)
    d = p.derivative(s, ws)
    d0 = quadarc.Plant(V).derivative(s, ws)
    acc = d[3:6] - d0[3:6]
    air = np.asarray(v) - np.asarray(wind)
    if np.linalg.norm(air) > 1e-6:
        assert acc @ air < 0.0
    np.testing.assert_allclose(d, aero_derivative(PRM, s, ws, drag=DRAG, air=wind), rtol=1e-10, atol=1e-12)


def test_rotor_drag_resists_rotation_and_parasitic_drag_is_quadratic():
    # Still air, rolling at p: the hubs at ±y move along ±z; their H-forces give a moment
    # against p. Doubling the airspeed of the parasitic part alone quadruples it.
    p = quadarc.Plant(V, drag={"rotor_xy": 0.0, "rotor_z": 0.3})
    d = p.derivative(state(3.0, p=1.0), np.full(4, 0.6))
    d0 = quadarc.Plant(V).derivative(state(3.0, p=1.0), np.full(4, 0.6))
    assert d[9] - d0[9] < 0.0
    only = quadarc.Plant(V, drag={"rotor_xy": 0.0, "rotor_z": 0.0})
    a1 = only.derivative(state(3.0, vx=1.0), np.zeros(4))[3]
    a2 = only.derivative(state(3.0, vx=2.0), np.zeros(4))[3]
    assert a1 == pytest.approx(-0.5e-2 / float(V.mass)) and a2 == pytest.approx(4.0 * a1)


def test_off_the_plant_is_the_paper_plant_bit_for_bit():
    s = state(2.0, vx=1.0, p=0.2)
    w = np.array([0.6, 0.55, 0.62, 0.58])
    a = quadarc.Plant(V).simulate(s, np.tile(w, (200, 1)), 1e-3)
    b = quadarc.Plant(V, ground_effect=None, drag=None).simulate(s, np.tile(w, (200, 1)), 1e-3)
    assert a.tobytes() == b.tobytes()


# ---------------------------------------------------------------------------- the load's floor and drag


def slanted(tension, friction=None):
    """Held vehicle (r_a = 0), the load on the floor 45° out, the undamped cable pulling `tension`."""
    p = quadarc.Plant(V, hold="still")
    ell = 0.6 + tension / DEF["stiffness"]
    side = ell / math.sqrt(2.0)
    s = state(FLOOR + side)
    p.attach_cable(0.4, (0, 0, 0), 0.6, damping=0.0, friction=friction, state=s, position=(side, 0.0, FLOOR))
    p.set_load((side, 0.0, FLOOR), (0.0, 0.0, 0.0))
    return p, s, side


def test_a_pull_below_mu_n_does_not_move_the_load_and_above_it_slides_it_at_the_coulomb_rate():
    # At 45°, T_h = T_v = T/√2; N = m g − T_v. Below: T = 1 N (T_h = 0.71 N ≤ μN = 1.61 N).
    p, s, side = slanted(1.0)
    _, loads, _ = p.simulate_load(s, np.zeros((500, 4)), 1e-3)
    assert np.all(loads[:, :3] == [side, 0.0, FLOOR]) and np.all(loads[:, 3:] == 0.0)
    # Above: T = 2.5 N, a = (T_h − μ(m g − T_v))/m = 1.724 m/s² towards the vehicle at first;
    # over 2 ms at 10 µs steps the velocity is the integral of the law along the way.
    p, s, side = slanted(2.5)
    _, loads, tension = p.simulate_load(s, np.zeros((200, 4)), 1e-5)
    x = loads[:, 0]
    ell = np.hypot(x, s[2] - FLOOR)
    t_h, t_v = tension * x / ell, tension * (s[2] - FLOOR) / ell
    a = (t_h - 0.5 * (0.4 * G - t_v)) / 0.4
    assert a[0] == pytest.approx((2.5 / math.sqrt(2) * 1.5 - 0.5 * 0.4 * G) / 0.4, rel=1e-12)
    v = -loads[:, 3]
    v_law = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * 1e-5)])
    np.testing.assert_allclose(v, v_law, rtol=1e-6, atol=1e-12)
    assert np.all(loads[:, 2] == FLOOR) and np.all(loads[:, 1] == 0.0)
    # Frictionless, the smaller pull slides it too.
    p, s, side = slanted(1.0, friction=0.0)
    _, loads, _ = p.simulate_load(s, np.zeros((10, 4)), 1e-3)
    assert loads[-1, 0] < side


def test_a_falling_load_reaches_the_terminal_speed():
    # Slack on a 1 km line under a held vehicle, no floor, ArduPilot's C_d = 1 and A = 0.07 m²:
    # v(t) = v_t tanh(g t / v_t), v_t = √(2 m g/(ρ C_d A)) = 9.57 m/s.
    p = quadarc.Plant(V, hold="still", ground=False)
    p.attach_cable(0.4, (0, 0, 0), 1000.0, damping=0.0, drag_coefficient=1.0, drag_area=0.07,
                   state=np.zeros(12), position=(0.0, 0.0, -0.1))
    _, loads, tension = p.simulate_load(np.zeros(12), np.zeros((8000, 4)), 1e-3)
    vt = math.sqrt(2 * 0.4 * G / (1.225 * 1.0 * 0.07))
    t = np.arange(8001) * 1e-3
    np.testing.assert_allclose(-loads[:, 5], vt * np.tanh(G * t / vt), rtol=0, atol=1e-9)
    assert -loads[-1, 5] == pytest.approx(vt, rel=1e-6) and np.all(tension == 0.0)
    # In a wind, the drag is taken against the air: falling with a 3 m/s wind along x the
    # load is blown along +x.
    p.set_air_velocity((3.0, 0.0, 0.0))
    _, loads, _ = p.simulate_load(np.zeros(12), np.zeros((500, 4)), 1e-3)
    assert loads[-1, 3] > 0.0


# ---------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("kw, field", [
    (dict(ground_effect={"min_height": 0.2}), "ground_effect.min_height"),
    (dict(drag={"parasitic_xy": -1.0}), "drag.parasitic_xy"),
    (dict(drag={"rotor_z": float("inf")}), "drag.rotor_z"),
    (dict(drag={"bogus": 1.0}), "bogus"),
])
def test_bad_air_is_refused_naming_the_field(kw, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        quadarc.Plant(V, **kw)
    with pytest.raises(ValueError, match=field.split(".")[-1]):
        quadarc.simulate(quadarc.Scenario(duration=0.01, **kw))


@pytest.mark.parametrize("old", ["rotor_radius", "rotor_height"])
def test_ground_effects_old_rotor_keys_name_where_they_went(old):
    # The radius and the hub height are each rotor's now (the vehicle's): the old key is
    # refused with the new one named, in Python and in scenario files alike.
    new = {"rotor_radius": "radius", "rotor_height": "z"}[old]
    msg = rf"ground_effect\.{old}: .*vehicle.*{old}=.*each rotor's {new}"
    with pytest.raises(ValueError, match=msg):
        quadarc.Plant(V, ground_effect={old: 0.1})
    with pytest.raises(ValueError, match=msg):
        quadarc.simulate(quadarc.Scenario(duration=0.01, ground_effect={old: 0.1}))


def test_ground_effect_on_a_vehicle_without_rotor_radii_is_refused():
    own = quadarc.Vehicle(mass=0.8, inertia=[0.01, 0.01, 0.02], ct=6.0, cq=0.1, arm=0.12, layout="x")
    with pytest.raises(ValueError, match=r"rotors\[0\]\.radius \(ground effect needs each rotor's radius"):
        quadarc.Plant(own, ground_effect={})
    rotors = [{**r, "radius": None if i == 2 else 0.05} for i, r in enumerate(own.rotors)]
    odd = quadarc.Vehicle(mass=0.8, inertia=[0.01, 0.01, 0.02], rotors=rotors)
    with pytest.raises(ValueError, match=r"rotors\[2\]\.radius"):
        quadarc.simulate(quadarc.Scenario(duration=0.01, vehicle=odd, ground_effect={}), warn=False)
    # Drag alone does not need them, nor ground effect once given.
    quadarc.Plant(own, drag={})
    quadarc.Plant(own.replace(rotor_radius=0.06), ground_effect={})


@pytest.mark.parametrize("kw, field", [
    (dict(friction=-0.1), "cable.friction"),
    (dict(friction=20.0), "cable.friction"),
    (dict(drag_coefficient=float("nan")), "cable.drag_coefficient"),
    (dict(drag_area=-0.07), "cable.drag_area"),
])
def test_bad_load_friction_and_drag_are_refused_naming_the_field(kw, field):
    p = quadarc.Plant(V)
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        p.attach_cable(0.4, (0, 0, 0), 0.6, **kw)
    assert p.load is None
    sc = quadarc.Scenario(duration=0.01, events=(quadarc.Event(quadarc.At(0.0), quadarc.AttachCable(0.4, (0, 0, 0), 0.6, **kw)),))
    with pytest.raises(ValueError, match=field.split(".")[-1]):
        quadarc.simulate(sc)
    with pytest.raises(ValueError):
        quadarc.Plant(V).set_air_velocity((float("nan"), 0.0, 0.0))


# ---------------------------------------------------------------------------- the named variant


def test_paper_experiment_aero_flies_and_the_paper_scenarios_stay_off():
    for name in ("paper-experiment", "paper-experiment-rigid", "paper-simulation"):
        sc = quadarc.scenarios.get(name)
        assert sc.ground_effect is None and sc.drag is None
    sc = quadarc.scenarios.get("paper-experiment-aero", ideal_sensing=True, duration=12.0)
    assert sc.name == "paper-experiment-aero-arc" and sc.ground_effect == {} and sc.drag == {}
    assert sc.events[0].action.drag_area == 0.07
    r = quadarc.simulate(sc)
    base = quadarc.simulate(quadarc.scenarios.get("paper-experiment", ideal_sensing=True, duration=12.0))
    assert r.metrics["outcome"] == "ok" == base.metrics["outcome"]
    # Ground effect: on the floor with the same controller the vehicle leaves it earlier.
    up = lambda res: res.t[np.argmax(res.state[:, 2] > 0.01)]  # noqa: E731
    assert up(r) < up(base)


def test_scenario_files_take_the_air(tmp_path):
    f = tmp_path / "aero.toml"
    f.write_text('base = "paper-experiment"\nduration = 2.0\n[vehicle]\nrotor_radius = 0.1\n'
                 '[ground_effect]\nmin_height = 0.6\n[drag]\nparasitic_xy = 0.02\n')
    sc = quadarc.scenario_file.load_scenario(f)
    assert sc.ground_effect == {"min_height": 0.6} and sc.drag == {"parasitic_xy": 0.02}
    assert sc.vehicle.rotor_radius == 0.1 and sc.vehicle == V.replace(rotor_radius=0.1)
    a = dict(quadarc.scenario_file.scenario_to_dict(sc.replace(events=(quadarc.Event(
        quadarc.At(0.0), quadarc.AttachCable(0.4, (0, 0, 0), 0.6, friction=0.3, drag_area=0.07)),))))
    assert a["vehicle"]["rotor_radius"] == 0.1
    back = quadarc.scenario_file.scenario_from_dict(a)
    assert back.ground_effect == {"min_height": 0.6} and back.events[0].action.friction == 0.3
    assert back.events[0].action.drag_area == 0.07 and back.vehicle == sc.vehicle
    # A table that gives its own rotors (ct, cq or arm) has their radius only if it says so; one
    # that keeps the QBall2's rotors keeps their radius.
    f.write_text('base = "paper-experiment"\n[vehicle]\nmass = 0.8\nct = 6.0\ncq = 0.1\narm = 0.12\n'
                 '[ground_effect]\n')
    with pytest.raises(ValueError, match=r"aero\.toml: .*rotors\[0\]\.radius \(ground effect needs"):
        quadarc.scenario_file.load_scenario(f)
    f.write_text('base = "paper-experiment"\n[vehicle]\nmass = 2.0\n[ground_effect]\n')
    assert quadarc.scenario_file.load_scenario(f).vehicle.rotor_radius == 0.127
    # The old spelling names the new one.
    f.write_text('base = "paper-experiment"\n[ground_effect]\nrotor_radius = 0.1\n')
    with pytest.raises(ValueError, match=r"aero\.toml: ground_effect\.rotor_radius: .*\[vehicle\] rotor_radius"):
        quadarc.scenario_file.load_scenario(f)


def test_a_scenarios_vehicle_keeps_its_rotors_radius_or_its_lack_of_one():
    # A [vehicle] table reads as the QBall2 with its keys changed: what is written gives the
    # radius (0: not known) and the height, so a vehicle without a radius does not come back
    # with the QBall2's.
    own = quadarc.Vehicle(mass=0.8, inertia=[0.01, 0.01, 0.02], ct=6.0, cq=0.1, arm=0.12, layout="x")
    for v in (own, own.replace(rotor_radius=0.05, rotor_height=-0.01), V):
        d = quadarc.scenario_file.scenario_to_dict(quadarc.Scenario(vehicle=v, model=V))
        assert d["vehicle"]["rotor_radius"] == (v.rotor_radius or 0.0)
        back = quadarc.scenario_file.scenario_from_dict(d)
        assert back.vehicle == v and back.vehicle.rotor_radius == v.rotor_radius


def _as_version_3(path, change):
    """The run file at ``path`` rewritten as a version-3 run with ``change`` applied to its
    scenario (what quadarc wrote before the rotors' radius and height were the vehicle's)."""
    import json
    import zipfile

    with zipfile.ZipFile(path) as zf:
        members = {n: zf.read(n) for n in zf.namelist()}
    meta = json.loads(members["run.json"])
    meta["version"] = 3
    change(meta["scenario"])
    members["run.json"] = json.dumps(meta).encode()
    with zipfile.ZipFile(path, "w") as zf:
        for n, b in members.items():
            zf.writestr(n, b)


def test_runs_saved_before_version_4_load_with_their_rotor_keys_moved(tmp_path):
    # A run of version 3 gave the radius in ground_effect (default 0.127 m, the QBall2's,
    # whatever the vehicle): it loads with it on the vehicle's rotors, the vehicle it was flown
    # with (flown again under each rotor's own ratio: the same bits as the same scenario now).
    own = quadarc.Vehicle(mass=1.5, inertia=[0.3, 0.3, 0.4], rotors=[
        {k: v for k, v in r.items() if k not in ("radius", "z")} for r in V.replace(layout="x").rotors])
    for vehicle, ge, radius, height in [(V, {"rotor_radius": 0.1, "rotor_height": 0.02}, 0.1, 0.02),
                                        (own, {}, 0.127, 0.0)]:
        sc = quadarc.Scenario(duration=0.05, vehicle=vehicle.replace(rotor_radius=radius, rotor_height=height),
                              ground_effect={})
        r = quadarc.simulate(sc, warn=False)
        path = r.save(tmp_path / "run")

        def old(d, ge=ge):
            d["ground_effect"] = dict(ge)
            for key in ("rotor_radius", "rotor_height"):
                d["vehicle"].pop(key, None)
            for rotor in d["vehicle"].get("rotors", []):
                rotor.pop("radius", None)
                rotor.pop("z", None)

        _as_version_3(path, old)
        back = quadarc.FlightResult.load(path)
        assert back.scenario.ground_effect == {} and back.scenario.vehicle == sc.vehicle
        again = quadarc.simulate(back.scenario, warn=False)
        assert again.state.tobytes() == r.state.tobytes()

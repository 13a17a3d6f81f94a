"""Flights as PX4 ULog files, read back by pyulog (an independent reader) and compared value by
value; CSV and Parquet exports read back by pandas and pyarrow."""

from __future__ import annotations

import json

import numpy as np
import pytest

import quadarc
from quadarc import scenarios
from quadarc._json import to_json

pyulog = pytest.importorskip("pyulog")
Rotation = pytest.importorskip("scipy.spatial.transform").Rotation

D = np.array([1.0, -1.0, -1.0])
PX4_TOPICS = {"vehicle_local_position", "vehicle_attitude", "vehicle_angular_velocity",
              "vehicle_local_position_setpoint", "actuator_motors"}


@pytest.fixture(scope="module")
def flight():
    # Every tenth sample of the experiment: both events, all of its signals, a small file.
    return quadarc.simulate(scenarios.get("paper-experiment"), record_every=10, warn=False)


@pytest.fixture(scope="module")
def read(flight, tmp_path_factory):
    p = flight.to_ulog(tmp_path_factory.mktemp("ulog") / "exp.ulg")
    return pyulog.ULog(str(p))


def _field(u, topic, name):
    return u.get_dataset(topic).data[name]


def test_every_topic_is_there_with_every_sample(flight, read):
    names = {d.name for d in read.data_list}
    assert names == PX4_TOPICS | {f"quadarc_{k}" for k in flight.log if k != "t"}
    stamps = np.rint(flight.t * 1e6).astype(np.uint64)
    for d in read.data_list:
        np.testing.assert_array_equal(d.data["timestamp"], stamps, err_msg=d.name)


def test_quadarcs_own_topics_hold_the_log_bit_for_bit(flight, read):
    for k, a in flight.log.items():
        if k == "t":
            continue
        flat = a.reshape(len(a), -1)
        d = read.get_dataset(f"quadarc_{k}").data
        cols = [k] if flat.shape[1] == 1 else [f"{k}[{i}]" for i in range(flat.shape[1])]
        got = np.stack([d[c] for c in cols], axis=1)
        np.testing.assert_array_equal(got, flat.astype(got.dtype), err_msg=k)
        if a.dtype.kind == "f":
            assert got.dtype == np.float64


def test_px4_topics_are_in_ned_and_frd(flight, read):
    s = flight.state
    f32 = lambda a: np.asarray(a, dtype=np.float32)  # noqa: E731 - PX4 logs float
    for i, c in enumerate("xyz"):
        np.testing.assert_array_equal(_field(read, "vehicle_local_position", c), f32(s[:, i] * D[i]))
        np.testing.assert_array_equal(_field(read, "vehicle_local_position", f"v{c}"), f32(s[:, 3 + i] * D[i]))
        np.testing.assert_array_equal(_field(read, "vehicle_angular_velocity", f"xyz[{i}]"), f32(s[:, 9 + i] * D[i]))
    ref = flight.log["reference"]
    sp = read.get_dataset("vehicle_local_position_setpoint").data
    np.testing.assert_array_equal(sp["z"], f32(-ref[:, 2, 0]))
    np.testing.assert_array_equal(sp["yaw"], f32(-ref[:, 3, 0]))
    np.testing.assert_array_equal(sp["acceleration[1]"], f32(-ref[:, 1, 2]))
    # The QBall2's plus fits no quad X: the thrusts w² in its own rotor order, and so it says.
    for i in range(4):
        np.testing.assert_array_equal(_field(read, "actuator_motors", f"control[{i}]"), f32(flight.w[:, i] ** 2))
    assert np.isnan(_field(read, "actuator_motors", "control[4]")).all()
    assert "rotor order" in read.msg_info_dict["quadarc_actuator_motors"]


def test_actuator_motors_are_in_px4s_motor_order(tmp_path):
    # The Hummingbird in RotorPy's order (r1 front left CW, r2 front right CCW, r3 back right CW,
    # r4 back left CCW) on PX4's quad X (1 front right CCW, 2 back left CCW, 3 front left CW,
    # 4 back right CW): motor 1 is rotor 2, motor 2 rotor 4, motor 3 rotor 1, motor 4 rotor 3.
    v = quadarc.Vehicle.hummingbird()
    sc = scenarios.for_vehicle("paper-simulation", v).replace(duration=0.5, events=())
    r = quadarc.simulate(sc, record_every=10, warn=False)
    u = pyulog.ULog(str(r.to_ulog(tmp_path / "hb.ulg")))
    for motor, rotor in enumerate((1, 3, 0, 2)):
        np.testing.assert_array_equal(_field(u, "actuator_motors", f"control[{motor}]"),
                                      np.asarray(r.w[:, rotor] ** 2, dtype=np.float32))
    assert u.msg_info_dict["quadarc_actuator_motors"] == (
        "normalised thrust w² per motor, in PX4's quad X: motors 1..4 are the vehicle's rotors [2, 4, 1, 3]")
    # PX4's own mapping of the same commands, sample by sample.
    w = r.w[-1]
    np.testing.assert_allclose(quadarc.autopilot.px4_actuator_motors(w, (1, 3, 0, 2)),
                               [_field(u, "actuator_motors", f"control[{m}]")[-1] for m in range(4)], rtol=1e-7)


def test_the_attitude_quaternion_is_scipys(flight, read):
    """q maps FRD to NED: scipy's rotation of R = Rz(ψ)Rx(φ)Ry(θ), conjugated by D."""
    s = flight.state
    r = Rotation.from_euler("ZXY", np.stack([s[:, 8], s[:, 6], s[:, 7]], axis=1)).as_matrix()
    want = Rotation.from_matrix(D[None, :, None] * r * D[None, None, :]).as_quat()  # x, y, z, w
    q = np.stack([_field(read, "vehicle_attitude", f"q[{i}]") for i in range(4)], axis=1)
    want = np.concatenate([want[:, 3:], want[:, :3]], axis=1)
    want *= np.where(want[:, :1] < 0, -1.0, 1.0)
    np.testing.assert_allclose(q, want, atol=2e-7)
    np.testing.assert_allclose(np.linalg.norm(q.astype(np.float64), axis=1), 1.0, atol=1e-6)


def test_info_and_events(flight, read):
    info = read.msg_info_dict
    assert info["sys_name"] == "quadarc" and info["ver_sw"] == quadarc.__version__
    assert info["quadarc_scenario"] == flight.name and info["quadarc_controller"] == "arc"
    assert float(info["quadarc_dt"]) == flight.info["dt"]
    assert json.loads(info["quadarc_metrics"]) == json.loads(json.dumps(to_json(flight.metrics), sort_keys=True))
    stamps = [m.timestamp for m in read.logged_messages]
    want = [int(round(e["time"] * 1e6)) for e in flight.metrics["events"]]
    assert stamps == want and all("event" in m.message for m in read.logged_messages)


def test_the_40_s_experiment_at_full_rate_opens(tmp_path):
    r = quadarc.simulate(scenarios.get("paper-experiment"), warn=False)
    u = pyulog.ULog(str(r.to_ulog(tmp_path / "full.ulg")))
    assert {d.name for d in u.data_list} >= PX4_TOPICS
    assert len(u.get_dataset("vehicle_attitude").data["timestamp"]) == 40_000


def test_a_log_without_samples_is_refused(flight, tmp_path):
    empty = quadarc.FlightResult("e", flight.metrics, {k: v[:0] for k, v in flight.log.items()}, flight.info)
    with pytest.raises(ValueError, match="no samples"):
        empty.to_ulog(tmp_path / "e.ulg")
    assert not (tmp_path / "e.ulg").exists()
    with pytest.raises(ValueError, match="without logs"):
        quadarc.FlightResult("n", flight.metrics, None).to_ulog(tmp_path / "n.ulg")


def test_decimated_keeps_the_metrics(flight):
    d = flight.decimated(4)
    assert d.metrics == flight.metrics
    np.testing.assert_array_equal(d.t, flight.t[::4])
    with pytest.raises(ValueError, match="every"):
        flight.decimated(0)


def test_csv_reads_back(flight, tmp_path):
    pd = pytest.importorskip("pandas")
    p = flight.to_csv(tmp_path / "f.csv")
    back = pd.read_csv(p, index_col="t")
    frame = flight.to_pandas()
    assert list(back.columns) == list(frame.columns)
    np.testing.assert_array_equal(back["z"].to_numpy(), frame["z"].to_numpy())
    np.testing.assert_array_equal(back["flag_landed"].to_numpy(), frame["flag_landed"].to_numpy())


def test_a_sweep_as_parquet_and_csv(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    res = quadarc.sweep("paper-simulation", {"payload": [0.2, 0.4], "duration": [16.0]})
    t = pq.read_table(res.to_parquet(tmp_path / "s.parquet"))
    assert t.column("payload").to_pylist() == [0.2, 0.4]
    np.testing.assert_array_equal(t.column("event0_max_drop").to_numpy(), res["event0_max_drop"])
    pd = pytest.importorskip("pandas")
    back = pd.read_csv(res.to_csv(tmp_path / "s.csv"))
    np.testing.assert_array_equal(back["event0_max_drop"].to_numpy(), res["event0_max_drop"])


@pytest.mark.parametrize("kw", [{"logs": "csv"}, {"logs": None}, {"log_every": 0}, {"log_every": 2.5}, {"log_every": True}])
def test_reproduce_refuses_bad_log_options_before_flying(kw, tmp_path):
    from quadarc.experiment import reproduce

    with pytest.raises(ValueError, match="logs must be|log_every must be"):
        reproduce(tmp_path / "out", **kw)
    assert not (tmp_path / "out").exists()

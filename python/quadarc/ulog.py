"""A flight as a PX4 ULog file (PX4 docs, "ULog File Format", version 1), so that pyulog,
PlotJuggler and PX4 Flight Review open quadarc flights.

Topics named and laid out like PX4's own where one fits, in PX4's frames and float32 as PX4 logs
them: ``vehicle_local_position`` (x, y, z, vx, vy, vz in NED), ``vehicle_attitude`` (the
quaternion q = [w, x, y, z] from the FRD body frame to NED), ``vehicle_angular_velocity`` (body
rates in FRD), ``vehicle_local_position_setpoint`` (the filtered reference in NED: position,
velocity, acceleration, yaw) and ``actuator_motors`` (PX4's normalised thrust per motor, w² of the
rotor behind it, in ``control[0..3]``: in PX4's quad X motor order when the vehicle's rotors fit
it (quadarc.autopilot.motor_order), else in quadarc's rotor order, which the info message
``quadarc_actuator_motors`` says; the rest NaN as PX4 leaves unused motors); for the PX4 baseline also ``hover_thrust_estimate``
(hover_thrust, hover_thrust_var, accel_innov_test_ratio, valid). quadarc's world is z up with the body's z up; the
world is read as x north, y west, so NED = (x, −y, −z) and FRD = (x, −y, −z) in the body, and
the attitude is D·R·D with D = diag(1, −1, −1).

Besides those, every logged array as it is, in float64 and quadarc's own frames: a topic
``quadarc_<name>`` per log array (``quadarc_state``, ``quadarc_theta_hat``, ``quadarc_flags``,
...), one field of the array's name holding the sample flattened in C order. Info messages carry
the scenario's name, the controller, the quadarc version, ``dt`` and the metrics as JSON
(``quadarc_metrics``); each event of the metrics (attach, release, ...) is a logged message at
its time. Timestamps are the flight's time in microseconds (rounded), as PX4's are since boot.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from quadarc import autopilot
from quadarc._core import Vehicle
from quadarc._files import atomic_write
from quadarc._json import to_json

__all__ = ["write_ulog", "px4_topics", "motor_order", "MAGIC"]

#: The file magic: "ULog", 0x01, 0x12, 0x35, then the format version.
MAGIC = b"ULog\x01\x12\x35"
VERSION = 1
_TYPES = {"float": "<f4", "double": "<f8", "uint8_t": "u1", "uint16_t": "<u2", "uint32_t": "<u4", "uint64_t": "<u8",
          "int32_t": "<i4", "bool": "u1"}
_INFO_LEVEL = ord("6")  # PX4's log levels are ASCII digits; '6' is info
_D = np.array([1.0, -1.0, -1.0])


def _msg(kind: str, payload: bytes) -> bytes:
    if len(payload) > 0xFFFF:
        raise ValueError(f"a ULog {kind!r} message holds at most 65535 bytes, got {len(payload)}")
    return struct.pack("<HB", len(payload), ord(kind)) + payload


def _info(key: str, value: str) -> bytes:
    v = value.encode()
    k = f"char[{len(v)}] {key}".encode()
    return _msg("I", struct.pack("<B", len(k)) + k + v)


def _quaternion(r: np.ndarray) -> np.ndarray:
    """Unit quaternions [w, x, y, z] of rotation matrices r (n, 3, 3), w ≥ 0 (Shepperd's method:
    the largest of the four candidates, so no division by a small number)."""
    t = np.trace(r, axis1=1, axis2=2)
    cand = np.stack([1 + t, 1 + 2 * r[:, 0, 0] - t, 1 + 2 * r[:, 1, 1] - t, 1 + 2 * r[:, 2, 2] - t], axis=1)
    k = np.argmax(cand, axis=1)
    s = np.sqrt(np.maximum(cand[np.arange(len(r)), k], 0.0)) * 2.0  # 4·|component k|
    q = np.empty((len(r), 4))
    d = (r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1])
    o = (r[:, 0, 1] + r[:, 1, 0], r[:, 0, 2] + r[:, 2, 0], r[:, 1, 2] + r[:, 2, 1])
    rows = {
        0: (s / 4, d[0] / s, d[1] / s, d[2] / s),
        1: (d[0] / s, s / 4, o[0] / s, o[1] / s),
        2: (d[1] / s, o[0] / s, s / 4, o[2] / s),
        3: (d[2] / s, o[1] / s, o[2] / s, s / 4),
    }
    for i, comps in rows.items():
        sel = k == i
        for j in range(4):
            q[sel, j] = comps[j][sel]
    return q * np.where(q[:, :1] < 0, -1.0, 1.0)


def rotation(euler: np.ndarray) -> np.ndarray:
    """R = Rz(ψ) Rx(φ) Ry(θ) (body to world, z up; crates/arc-core/src/kinematics.rs) for rows
    [φ, θ, ψ]."""
    f, t, p = euler[:, 0], euler[:, 1], euler[:, 2]
    sf, cf, st, ct, sp, cp = np.sin(f), np.cos(f), np.sin(t), np.cos(t), np.sin(p), np.cos(p)
    return np.stack([
        np.stack([ct * cp - sf * st * sp, -cf * sp, st * cp + sf * ct * sp], axis=1),
        np.stack([ct * sp + sf * st * cp, cf * cp, st * sp - sf * ct * cp], axis=1),
        np.stack([-cf * st, sf, cf * ct], axis=1),
    ], axis=1)


Field = tuple[str, str, int]  # (C type, name, count: 1 for a scalar)


def motor_order(vehicle: Vehicle | None) -> tuple[tuple[int, int, int, int], str]:
    """The rotor behind each of ``actuator_motors``' first four motors, and the order in words:
    PX4's quad X when ``vehicle``'s rotors fit it, else quadarc's rotor order (a plus layout, an
    odd geometry, or no vehicle known)."""
    if vehicle is not None:
        try:
            order = autopilot.motor_order("quad_x", vehicle=vehicle)
        except ValueError:
            return (0, 1, 2, 3), "quadarc's rotor order: the vehicle's rotors fit no PX4 quad X"
        return order, f"PX4's quad X: motors 1..4 are the vehicle's rotors {[i + 1 for i in order]}"
    return (0, 1, 2, 3), "quadarc's rotor order: no vehicle known"


def px4_topics(log: Mapping[str, np.ndarray], vehicle: Vehicle | None = None
               ) -> list[tuple[str, list[Field], dict[str, np.ndarray]]]:
    """PX4's topics from a quadarc log: (name, fields after the timestamp, values by field);
    ``vehicle`` (the flight's) for the motor order of ``actuator_motors``."""
    s = log["state"]
    ned = lambda a: a * _D  # noqa: E731 - world or body vectors, z up → NED / FRD
    r = rotation(s[:, 6:9])
    q = _quaternion(_D[None, :, None] * r * _D[None, None, :])
    ref = log["reference"]
    motors = np.full((len(s), 12), np.nan)
    # PX4's control allocation gives each motor its thrust over the most it makes, cT w²/cT.
    motors[:, :4] = np.asarray(log["w"], dtype=np.float64)[:, list(motor_order(vehicle)[0])] ** 2
    return [
        ("vehicle_local_position", [("float", "x", 1), ("float", "y", 1), ("float", "z", 1), ("float", "vx", 1),
                                    ("float", "vy", 1), ("float", "vz", 1)],
         dict(zip(("x", "y", "z", "vx", "vy", "vz"), np.hstack([ned(s[:, 0:3]), ned(s[:, 3:6])]).T))),
        ("vehicle_attitude", [("float", "q", 4)], {"q": q}),
        ("vehicle_angular_velocity", [("float", "xyz", 3)], {"xyz": ned(s[:, 9:12])}),
        ("vehicle_local_position_setpoint",
         [("float", "x", 1), ("float", "y", 1), ("float", "z", 1), ("float", "yaw", 1), ("float", "vx", 1),
          ("float", "vy", 1), ("float", "vz", 1), ("float", "acceleration", 3)],
         {"x": ref[:, 0, 0], "y": -ref[:, 1, 0], "z": -ref[:, 2, 0], "yaw": -ref[:, 3, 0], "vx": ref[:, 0, 1],
          "vy": -ref[:, 1, 1], "vz": -ref[:, 2, 1], "acceleration": ned(ref[:, 0:3, 2])}),
        ("actuator_motors", [("float", "control", 12)], {"control": motors}),
    ] + _hover_thrust_topic(log)


def _hover_thrust_topic(log: Mapping[str, np.ndarray]) -> list[tuple[str, list[Field], dict[str, np.ndarray]]]:
    """PX4's ``hover_thrust_estimate`` (the fields quadarc has) for a flight of the PX4 baseline:
    one whose log holds a hover-thrust estimate at all (ARC's and the PID's are NaN)."""
    h = log.get("hover_thrust")
    if h is None or not np.isfinite(h[:, 0]).any():
        return []
    return [("hover_thrust_estimate",
             [("float", "hover_thrust", 1), ("float", "hover_thrust_var", 1), ("float", "accel_innov_test_ratio", 1),
              ("bool", "valid", 1)],
             {"hover_thrust": h[:, 0], "hover_thrust_var": h[:, 1], "accel_innov_test_ratio": h[:, 2],
              "valid": h[:, 3] == 1.0})]


def _own_topics(log: Mapping[str, np.ndarray]) -> list[tuple[str, list[Field], dict[str, np.ndarray]]]:
    out = []
    for name, a in log.items():
        if name == "t":
            continue
        n = int(np.prod(a.shape[1:], dtype=np.int64))
        flat = a.reshape(len(a), n)
        if a.dtype == np.bool_:
            ctype = "bool"
        elif a.dtype.kind == "u" and a.dtype.itemsize <= 4:
            ctype = "uint32_t"
        else:
            ctype, flat = "double", flat.astype(np.float64)
        out.append((f"quadarc_{name}", [(ctype, name, n)], {name: flat if n > 1 else flat[:, 0]}))
    return out


def _format(name: str, fields: Sequence[Field]) -> str:
    parts = ["uint64_t timestamp"] + [f"{c}[{n}] {f}" if n > 1 else f"{c} {f}" for c, f, n in fields]
    return f"{name}:" + ";".join(parts) + ";"


def write_ulog(path: str | Path, log: Mapping[str, np.ndarray], *, info: Mapping[str, Any],
               metrics: Mapping[str, Any], name: str, vehicle: Vehicle | None = None) -> Path:
    """Write ``log`` (a FlightResult's arrays) as a ULog file at ``path``, atomically (a
    temporary file renamed over it); ``vehicle``, the flight's, orders ``actuator_motors``.
    Returns the path."""
    t = np.asarray(log["t"], dtype=np.float64)
    if t.ndim != 1 or len(t) == 0:
        raise ValueError("the log has no samples to write")
    if not np.all(np.isfinite(t)) or np.any(t < 0) or np.any(np.diff(t) <= 0):
        raise ValueError("the log's times must be finite, non-negative and increasing")
    stamps = np.rint(t * 1e6).astype(np.uint64)
    topics = px4_topics(log, vehicle) + _own_topics(log)
    n = len(t)

    head = [MAGIC + bytes([VERSION]) + struct.pack("<Q", 0)]
    # Flag bits: no compatible or incompatible flags, nothing appended.
    head.append(_msg("B", bytes(16) + bytes(24)))
    for key, value in (("sys_name", "quadarc"), ("ver_sw", str(info.get("version", ""))),
                       ("quadarc_scenario", name), ("quadarc_controller", str(info.get("controller", ""))),
                       ("quadarc_description", str(info.get("description", ""))),
                       ("quadarc_dt", repr(float(info.get("dt", float("nan"))))),
                       ("quadarc_metrics", json.dumps(to_json(metrics), sort_keys=True)),
                       ("quadarc_actuator_motors", "normalised thrust w² per motor, in "
                        + motor_order(vehicle)[1])):
        head.append(_info(key, value))
    for topic, fields, _ in topics:
        head.append(_msg("F", _format(topic, fields).encode()))
    for msg_id, (topic, _, _) in enumerate(topics):
        head.append(_msg("A", struct.pack("<BH", 0, msg_id) + topic.encode()))

    # One record per sample: every topic's data message back to back, so messages are in time
    # order and the whole data section is one numpy buffer.
    rec: list[tuple[str, Any]] = []
    for i, (_, fields, _) in enumerate(topics):
        body = [("timestamp", "<u8")] + [(f, _TYPES[c], (k,)) if k > 1 else (f, _TYPES[c]) for c, f, k in fields]
        rec.append((f"m{i}", np.dtype([("size", "<u2"), ("type", "u1"), ("msg_id", "<u2"), *body])))
    data = np.zeros(n, dtype=np.dtype(rec))
    for i, (_, fields, values) in enumerate(topics):
        m = data[f"m{i}"]
        m["size"] = m.dtype.itemsize - 3  # the payload counts the msg_id, not the 3-byte header
        m["type"] = ord("D")
        m["msg_id"] = i
        m["timestamp"] = stamps
        for _, f, _ in fields:
            m[f] = values[f]

    # Logged messages (the flight's events) between the samples they follow.
    notes = sorted((float(e["time"]), f"event {k}: at t = {float(e['time']):.3f} s")
                   for k, e in enumerate(metrics.get("events", []) or []) if isinstance(e, Mapping) and "time" in e)
    if metrics.get("outcome") not in (None, "ok"):
        notes.append((float(metrics.get("outcome_time") or t[-1]), f"outcome: {metrics['outcome']}"))
        notes.sort()

    def fill(fh: Any) -> None:
        for h in head:
            fh.write(h)
        start = 0
        for when, text in notes:
            k = int(np.searchsorted(t, when, side="right"))
            fh.write(data[start:k].tobytes())
            start = max(start, k)
            stamp = int(np.rint(max(when, 0.0) * 1e6))
            fh.write(_msg("L", struct.pack("<BQ", _INFO_LEVEL, stamp) + text.encode()))
        fh.write(data[start:].tobytes())

    return atomic_write(Path(path), fill)


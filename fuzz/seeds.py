"""Writes the committed seed corpus fuzz/corpus/<target>/ (run from anywhere: python3 fuzz/seeds.py).

The seeds are byte strings in the format the targets decode (fuzz/src/lib.rs): per number, a
control byte (c % 8 < 6: a value in the range from the next two bytes; 6: special value
number c // 8; 7: raw f64 from the next eight bytes). They start the fuzzer on the paths that
matter: hover, a climb that moves θ̂, non-finite and zero dt, a roll at the Euler singularity,
custom gains and bounds, resets; for the PX4 baseline, hover, a heavier vehicle that moves the
hover-thrust estimate, NaN accelerations, custom tables; for the plant, rest on the floor, flight with a payload, a
disturbance and a rotor fault, bad states, substeps = 0.
"""

from __future__ import annotations

import math
import struct
from pathlib import Path

HERE = Path(__file__).resolve().parent
SPECIAL = {"nan": 0, "inf": 1, "-inf": 2, "0": 3, "-0": 4, "max": 5, "min": 6, "min_positive": 7,
           "subnormal": 8, "1e300": 10, "pi/2": 12, "-pi/2": 13, "pi/2-1e-9": 14, "pi": 15}


def sane(x: float, lo: float, hi: float) -> bytes:
    u = round((x - lo) / (hi - lo) * 65535)
    return bytes([0]) + struct.pack("<H", max(0, min(65535, u)))


def special(name: str) -> bytes:
    return bytes([6 + 8 * SPECIAL[name]])


def raw(x: float) -> bytes:
    return bytes([7]) + struct.pack("<d", x)


def flag(b: bool) -> bytes:
    return bytes([1 if b else 0])


def op(code: int, high: int = 0) -> bytes:
    return bytes([code + 16 * high])


# arc_step ------------------------------------------------------------------------------------

def measurement(pos=(0.0, 0.0, 0.0), vel=(0.0, 0.0, 0.0), euler=(0.0, 0.0, 0.0), rates=(0.0, 0.0, 0.0)) -> bytes:
    out = b"".join(sane(v, -5, 5) for v in pos) + b"".join(sane(v, -5, 5) for v in vel)
    out += sane(euler[0], -1.6, 1.6) + sane(euler[1], -1.6, 1.6) + sane(euler[2], -7, 7)
    return out + b"".join(sane(v, -10, 10) for v in rates)


def reference(x=0.0, y=0.0, z=0.0, psi=0.0) -> bytes:
    def derivs(v, lo, hi):
        return sane(v, lo, hi) + b"".join(sane(0.0, lo, hi) for _ in range(3))
    return derivs(x, -5, 5) + derivs(y, -5, 5) + derivs(z, -5, 5) + derivs(psi, -7, 7)


def arc_step(meas: bytes, ref: bytes, dt: bytes, reps_high: int = 0) -> bytes:
    return op(4, reps_high) + meas + ref + dt


def arc_seeds() -> dict[str, bytes]:
    qball = flag(False) + bytes([0])  # QBall2, default configuration
    dt = sane(1e-3, 1e-4, 0.05)
    hover = arc_step(measurement(pos=(0, 0, 1)), reference(z=1), dt, 15)
    climb = b"".join(arc_step(measurement(pos=(0, 0, 0.1 * k)), reference(z=1), dt, 15) for k in range(8))
    seeds = {
        "hover": qball + hover * 4,
        "climb_adapts": qball + climb,
        "lateral_and_yaw": qball + arc_step(measurement(pos=(1, -1, 1), euler=(0.1, -0.1, 3)), reference(x=-1, y=1, z=1.5, psi=-3), dt, 15) * 4,
        "nan_measurement": qball + hover + op(4) + special("nan") + measurement()[3:] + reference(z=1) + dt + hover,
        "bad_dt": qball + hover + arc_step(measurement(pos=(0, 0, 1)), reference(z=1), special("0")) + arc_step(measurement(pos=(0, 0, 1)), reference(z=1), special("nan")) + arc_step(measurement(pos=(0, 0, 1)), reference(z=1), special("-inf")) + hover,
        "euler_singularity": qball + hover + op(4, 3) + measurement(pos=(0, 0, 1))[:18] + special("pi/2-1e-9") + measurement()[21:] + reference(z=1) + dt + hover,
        "inf_reference": qball + hover + op(4) + measurement(pos=(0, 0, 1)) + special("inf") + reference(z=1)[3:] + dt + hover,
        "huge_state": qball + op(4, 2) + b"".join(raw(1e300) for _ in range(12)) + reference(z=1) + dt + hover,
        # Setup 7: gains, outer gains and bounds from the input (flags 0: keep each default,
        # except k2 and gamma1 changed), then set_bounds, reset, set_gains in flight.
        "custom_config": flag(False) + bytes([7])
        + flag(False) + flag(True) + sane(50.0, 0, 1000) + flag(False) + flag(True) + sane(900.0, 0, 1000) + flag(False) * 12
        + flag(False) * 5
        + b"".join(sane(0.5, 0.01, 1.0) + sane(2.0, 1.0, 100.0) + sane(0.5, 0.0, 1.0) for _ in range(4))
        + climb + op(2) + b"".join(sane(0.9, 0.01, 1.0) + sane(1.1, 1.0, 100.0) + sane(0.1, 0.0, 1.0) for _ in range(4))
        + climb + op(3) + hover + op(0) + flag(True) + special("nan") + flag(False) * 15 + hover,
        "custom_vehicle": flag(True) + sane(0.5, 0.01, 2.0) * 3 + sane(0.0, -0.05, 0.05) * 3 + sane(3.0, 0.1, 20.0)
        + sane(20.0, 1.0, 100.0) + sane(0.5, 0.01, 5.0) + sane(0.25, 0.05, 1.0) + sane(9.81, 1.0, 20.0) + bytes([0]) + climb,
    }
    return seeds


# px4_step ------------------------------------------------------------------------------------

def px4_step(meas: bytes, acc=(0.0, 0.0, 0.0), ref: bytes = b"", dt: bytes = b"", reps_high: int = 0) -> bytes:
    return op(4, reps_high) + meas + b"".join(sane(v, -30, 30) for v in acc) + ref + dt


def px4_seeds() -> dict[str, bytes]:
    qball = flag(False) + flag(False)  # QBall2, PX4's defaults
    dt = sane(1e-3, 1e-4, 0.05)
    hover = px4_step(measurement(pos=(0, 0, 1)), (0, 0, 0), reference(z=1), dt, 15)
    # Heavier than the model: a_z = g·0.354/0.435 − g while hovering, so the estimate moves.
    heavy = px4_step(measurement(pos=(0, 0, 1)), (0, 0, 9.81 * 0.354 / 0.435 - 9.81), reference(z=1), dt, 15)
    climb = b"".join(px4_step(measurement(pos=(0, 0, 0.1 * k), vel=(0, 0, 0.5)), (0, 0, 0.5), reference(z=1), dt, 15)
                     for k in range(8))
    return {
        "hover": qball + hover * 4,
        "heavy_hover_estimates": qball + heavy * 64,
        "climb": qball + climb,
        "lateral_and_yaw": qball + px4_step(measurement(pos=(1, -1, 1), euler=(0.1, -0.1, 3)), (0.5, -0.5, 0),
                                            reference(x=-1, y=1, z=1.5, psi=-3), dt, 15) * 4,
        "nan_acceleration": qball + hover + op(4, 15) + measurement(pos=(0, 0, 1)) + special("nan") * 3
        + reference(z=1) + dt + hover,
        "bad_dt": qball + hover + px4_step(measurement(pos=(0, 0, 1)), (0, 0, 0), reference(z=1), special("0"))
        + px4_step(measurement(pos=(0, 0, 1)), (0, 0, 0), reference(z=1), special("nan")) + hover,
        "huge_state": qball + op(4, 2) + b"".join(raw(1e300) for _ in range(15)) + reference(z=1) + dt + hover,
        "reset": qball + heavy * 16 + op(0) + hover,
        # Setup: each of the 46 + 9 table rows from the input (flag 1, then a value), the hover
        # thrust too.
        "custom_config": flag(False) + flag(True) + (flag(True) + sane(0.5, 0.0, 2.0)) * (46 + 9)
        + flag(True) + sane(0.5, 0.0, 1.0) + heavy * 8,
    }


# plant_step ----------------------------------------------------------------------------------

def state(pos=(0.0, 0.0, 0.0), vel=(0.0, 0.0, 0.0), euler=(0.0, 0.0, 0.0), rates=(0.0, 0.0, 0.0)) -> bytes:
    out = b"".join(sane(v, -1000, 1000) for v in pos) + b"".join(sane(v, -50, 50) for v in vel)
    out += sane(euler[0], -1, 1) + sane(euler[1], -3.14, 3.14) + sane(euler[2], -10, 10)
    return out + b"".join(sane(v, -10, 10) for v in rates)


def plant_step(w, dt=1e-3) -> bytes:
    return op(6) + b"".join(sane(v, -1, 2) for v in w) + sane(dt, 1e-4, 0.01)


def plant_seeds() -> dict[str, bytes]:
    hover = math.sqrt(1.73 * 9.81 / (4 * 12.0))
    qball = flag(False)
    seeds = {
        "rest_on_floor": qball + bytes([1]) + flag(True) + state() + plant_step([0.3] * 4) * 32,
        "take_off": qball + bytes([1]) + flag(True) + state() + plant_step([0.8] * 4) * 64,
        "hover_substeps": qball + bytes([4]) + flag(False) + state(pos=(0, 0, 1)) + plant_step([hover] * 4, 0.01) * 32,
        "payload_disturbance_fault": qball + bytes([2]) + flag(True) + state(pos=(0, 0, 1), rates=(1, -1, 0.5))
        + op(0) + sane(0.4, 0, 2) + sane(0.03, -0.5, 0.5) + sane(0.0, -0.5, 0.5) + sane(-0.4, -0.5, 0.5)
        + plant_step([0.7] * 4) * 8
        + op(2) + sane(3, -20, 20) + sane(-2, -20, 20) + sane(0, -20, 20) + sane(0.1, -2, 2) * 3
        + plant_step([0.6, 0.7, 0.8, 0.5]) * 8
        + op(3) + sane(0.7, 0, 1) + sane(1, 0, 1) * 3 + plant_step([0.7] * 4) * 8
        + op(1) + op(5) + sane(0.5, -1, 2) * 4 + plant_step([0.7] * 4) * 8,
        "tumbling": qball + bytes([1]) + flag(False) + state(pos=(0, 0, 5), vel=(3, -2, 1), euler=(0.9, 3.0, -9), rates=(9, -9, 9))
        + plant_step([1.5, -0.5, 0.2, 0.9], 0.01) * 32,
        "bad_inputs": qball + bytes([1]) + flag(True) + state(pos=(0, 0, 1))
        + op(6) + special("nan") + sane(0.5, -1, 2) * 3 + sane(1e-3, 1e-4, 0.01)
        + plant_step([0.5] * 4) + op(6) + sane(0.5, -1, 2) * 4 + special("0")
        + op(4) + special("inf") + state()[3:] + plant_step([0.5] * 4)
        + op(4) + b"".join(raw(1e300) for _ in range(12)) + plant_step([0.5] * 4) * 4
        + op(0) + raw(1e300) + raw(1e300) * 3 + plant_step([0.5] * 4),
        "custom_vehicle": flag(True) + sane(0.05, 0.01, 1) * 3 + sane(0.0, -0.0005, 0.0005) * 3 + sane(1.0, 0.5, 5)
        + sane(10, 1, 50) + sane(0.1, 0.01, 2) + sane(0.2, 0.05, 0.5) + sane(9.81, 1, 20)
        + bytes([3]) + flag(True) + state(pos=(0, 0, 2)) + plant_step([0.6, 0.65, 0.7, 0.55], 0.005) * 32,
        "zero_substeps": qball + bytes([0]),
        "bad_vehicle": flag(True) + special("-inf") + sane(0.1, 0.01, 1) * 2 + sane(0, -0.0005, 0.0005) * 3 + sane(1, 0.5, 5) * 5,
    }
    return seeds


def main() -> None:
    for target, seeds in (("arc_step", arc_seeds()), ("px4_step", px4_seeds()), ("plant_step", plant_seeds())):
        d = HERE / "corpus" / target
        d.mkdir(parents=True, exist_ok=True)
        for name, data in seeds.items():
            (d / name).write_bytes(data)
        print(f"{target}: {len(seeds)} seeds in {d}")


if __name__ == "__main__":
    main()

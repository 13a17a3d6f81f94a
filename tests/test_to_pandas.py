"""FlightResult.to_pandas (issue 16, item 3): every logged signal is a column, the flags are
named boolean columns, and the package's extras install what it and the plots need."""

from pathlib import Path

import numpy as np
import pytest

import quadarc
from quadarc.result import STATE_NAMES

pd = pytest.importorskip("pandas")
tomllib = pytest.importorskip("tomllib")  # Python ≥ 3.11

# The status flags in bit order, written out here as docs/metrics.md lists them.
FLAG_NAMES = ["input_rejected", "rotor_saturated", "attitude_limited", "thrust_limited", "yaw_limited",
              "tilt_limited", "theta_at_bound", "adaptation_rejected", "measurement_held", "failsafe_descent",
              "landed"]


@pytest.fixture(scope="module")
def flight():
    # Sensing with a dropout, so that stale measurements (NaN) and held/descent flags are logged.
    sc = quadarc.scenarios.get("paper-experiment", duration=12.0, seed=2,
                               sensing={"dropouts": [(6.0, 7.0)]})
    return quadarc.simulate(sc, warn=False)


def test_every_logged_array_is_in_the_frame(flight):
    df = flight.to_pandas()
    log = flight.log
    np.testing.assert_array_equal(df.index.to_numpy(), log["t"])
    by_name = {
        "state": list(STATE_NAMES),
        "measurement": [f"meas_{n}" for n in STATE_NAMES],
        "setpoint": [f"{c}_setpoint" for c in ("x", "y", "z", "psi")],
        "w": [f"w{i}" for i in range(1, 5)],
        "w_applied": [f"w_applied{i}" for i in range(1, 5)],
        "theta_hat": [f"theta_hat{i}" for i in range(1, 5)],
        "theta_true": [f"theta_true{i}" for i in range(1, 5)],
        "u": [f"u{i}" for i in range(1, 5)],
        "errors": ["e1", "e2", "e5", "e6", "e9", "e10", "e11", "e12"],
        "desired_tilt": ["phi_d", "theta_d"],
        "load_position": ["load_x", "load_y", "load_z"],
    }
    for key, cols in by_name.items():
        np.testing.assert_array_equal(df[cols].to_numpy(), log[key], err_msg=key)
    for i, c in enumerate(("x", "y", "z", "psi")):
        got = df[[f"{c}_ref", f"{c}_ref_d1", f"{c}_ref_d2", f"{c}_ref_d3"]].to_numpy()
        np.testing.assert_array_equal(got, log["reference"][:, i, :])
    np.testing.assert_array_equal(df["payload_mass"].to_numpy(), log["payload_mass"])
    np.testing.assert_array_equal(df["flags"].to_numpy(), log["flags"])
    for key in ("cable_tension", "swing_angle"):
        np.testing.assert_array_equal(df[key].to_numpy(), log[key])
    hte = df[["hover_thrust", "hover_thrust_var", "hover_thrust_test_ratio"]].to_numpy()
    np.testing.assert_array_equal(hte, log["hover_thrust"][:, :3])
    np.testing.assert_array_equal(df["hover_thrust_valid"].to_numpy(), log["hover_thrust"][:, 3] == 1.0)
    np.testing.assert_array_equal(df["hte_state"].to_numpy(), log["hte_state"])
    covered = set(by_name) | {"t", "reference", "payload_mass", "flags", "cable_tension", "swing_angle",
                              "hover_thrust", "hte_state"}
    assert covered == set(log), f"log arrays without columns: {set(log) - covered}"
    assert np.isnan(df["meas_x"]).any(), "the dropout's stale positions are NaN in the frame"


def test_flags_are_named_boolean_columns(flight):
    assert list(quadarc._core.FLAG_BITS) == FLAG_NAMES
    assert list(quadarc._core.FLAG_BITS.values()) == [1 << i for i in range(len(FLAG_NAMES))]
    df = flight.to_pandas()
    for i, name in enumerate(FLAG_NAMES):
        col = df[f"flag_{name}"]
        assert col.dtype == bool
        np.testing.assert_array_equal(col.to_numpy(), (flight.log["flags"] >> i) & 1 == 1)
    # The dropout holds the measurement, then descends: both appear, and only inside it.
    held = df["flag_measurement_held"]
    assert held.any() and not held[df.index < 6.0].any()
    assert df["flag_failsafe_descent"].any()


def test_the_extras_install_what_plots_and_frames_need():
    meta = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())
    extras = meta["project"]["optional-dependencies"]
    names = {k: {d.split(">")[0].split("=")[0].strip() for d in v} for k, v in extras.items()}
    assert "matplotlib" in names["plot"] and "pandas" in names["pandas"]
    assert "pyulog" in names["ulog"] and "pyarrow" in names["parquet"]
    assert names["all"] >= names["plot"] | names["pandas"] | names["ulog"] | names["parquet"]
    # The README's setup (requirements-dev.txt) installs every extra the examples use.
    dev = (Path(__file__).parents[1] / "requirements-dev.txt").read_text()
    for pkg in names["all"]:
        assert any(line.split(">")[0].split("[")[0].strip() == pkg for line in dev.splitlines()), pkg

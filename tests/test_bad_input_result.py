"""Bad input at quadarc.FlightResult (quadarc/result.py: series, plot, save/load, the
constructor); the contract is in tests/bad_input.py."""

import os
import tempfile

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import quadarc
from bad_input import FEW, junk, mostly, outcome, raises_naming
from quadarc import Channel, FlightResult, Scenario, Step


_RESULTS = {}


def flown(log=True):
    if log not in _RESULTS:
        _RESULTS[log] = quadarc.simulate(Scenario(duration=0.2, z=Channel(0.0, (Step(0.05, 0.5),))), log=log)
    return _RESULTS[log]


@given(name=st.one_of(st.sampled_from(list(quadarc.STATE_NAMES) + ["z_ref", "psi_ref", "Z", "zz", ""]), junk),
       log=st.booleans())
def test_flight_result_series(name, log):
    r = flown(log)
    s, err = outcome(r.series, name)
    if err is None:
        assert log and s.shape == (len(r.t),)


@settings(max_examples=FEW)
@given(kind=st.one_of(st.sampled_from(["altitude", "theta", "x", "overview", "bogus"]), junk),
       ax=st.one_of(st.none(), junk), log=st.booleans())
def test_flight_result_plot(kind, ax, log):
    import matplotlib.pyplot as plt

    try:
        fig, err = outcome(flown(log).plot, kind, ax)
        if err is None:
            assert log and fig is not None
    finally:
        plt.close("all")


@settings(max_examples=FEW)
@given(path=st.one_of(st.sampled_from(["r", "sub/r.npz", "r.v1", "", ".", "a\0b"]), junk), log=st.booleans(),
       corrupt=st.sampled_from([None, b"", b"{", b"[1, 2]", b'{"name": 1}', b"\xff\xfe", b'{"name": "x", "metrics": {}}',
                                b"PK\x03\x04junk"]))
def test_flight_result_save_load(path, log, corrupt):
    r = flown(log)
    with tempfile.TemporaryDirectory() as tmp:
        p = os.path.join(tmp, "d", path) if isinstance(path, str) else path
        out, err = outcome(r.save, p)
        if err is None:
            back, err = outcome(FlightResult.load, out)
            assert err is None and back.name == r.name and (back.log is None) == (r.log is None)
            if corrupt is not None:
                out.write_bytes(corrupt)
                back, err = outcome(FlightResult.load, p)
                assert isinstance(err, ValueError) and str(out) in str(err)


@given(name=mostly(st.text(max_size=4), junk), metrics=mostly(st.just({"duration": 1.0}), junk),
       log=mostly(st.sampled_from([None, {}, {"t": np.zeros(3)}, flown(True).log]), st.just({"t": [1, 2]}), st.just({1: np.zeros(2)}), junk),
       info=mostly(st.sampled_from([None, {}, {"controller": "arc"}]), junk))
def test_flight_result_constructor(name, metrics, log, info):
    r, err = outcome(FlightResult, name, metrics, log, info)
    if err is None:
        assert isinstance(repr(r), str)
        outcome(r.series, "z")
        outcome(r.to_pandas)
        assert hasattr(r, "t") == (isinstance(log, dict) and "t" in log)


def test_flight_result_methods_without_a_log_name_the_cause():
    r = flown(False)
    raises_naming(ValueError, r.series, "z", names="log=False")
    raises_naming(ValueError, r.to_pandas, names="log=False")
    raises_naming(ValueError, r.plot, names="log=False")
    raises_naming(TypeError, r.series, 3, names="name")
    raises_naming(ValueError, flown(True).series, "zz", names="zz")
    raises_naming(TypeError, r.save, None, names="path")
    raises_naming(TypeError, r.plot, 5, names="kind")
    raises_naming(TypeError, flown(True).plot, "altitude", "axes", names="ax")
    with pytest.raises(AttributeError):
        r.t


def test_a_corrupt_saved_result_is_a_value_error_naming_the_file(tmp_path):
    p = flown(True).save(tmp_path / "r")
    p.write_text("{ not json")
    raises_naming(ValueError, FlightResult.load, p, names=str(p))
    # A run of the two-file format before the run file (r.json beside r.npz), without a name.
    p.unlink()
    js = tmp_path / "r.json"
    js.write_text("{ not json")
    raises_naming(ValueError, FlightResult.load, tmp_path / "r", names=str(js))
    js.write_text('{"metrics": {}}')
    raises_naming(ValueError, FlightResult.load, js, names=[str(js), "name"])

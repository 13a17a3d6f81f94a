"""Issue 17, the run file: FlightResult.save writes one self-contained file atomically, load
reads it back or raises a RunFileError (a ValueError) naming the file; runs of the earlier
two-file format still load."""

import errno
import io
import json
import os
import tracemalloc
import warnings
import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import quadarc
from quadarc import Channel, FlightResult, Scenario, Step
from quadarc import result
from quadarc._json import to_json
from quadarc.result import RUN_MEMBER, VERSION, RunFileError, run_file

_FLOWN = {}


def flown(duration=0.2, log=True):
    key = (duration, log)
    if key not in _FLOWN:
        sc = Scenario(name=f"hop-{duration}", duration=duration, z=Channel(0.0, (Step(0.05, 0.5),)))
        _FLOWN[key] = quadarc.simulate(sc, log=log)
    return _FLOWN[key]


def same(a, b):
    """a and b hold the same run: name, metrics and info (NaN equal to NaN), logs bit for bit."""
    if (a.name, json.dumps(to_json(a.metrics), sort_keys=True), json.dumps(to_json(a.info), sort_keys=True)) != \
            (b.name, json.dumps(to_json(b.metrics), sort_keys=True), json.dumps(to_json(b.info), sort_keys=True)):
        return False
    if a.log is None or b.log is None:
        return a.log is None and b.log is None
    return list(a.log) == list(b.log) and all(
        a.log[k].dtype == b.log[k].dtype and a.log[k].shape == b.log[k].shape
        and a.log[k].tobytes() == b.log[k].tobytes() for k in a.log)


def members(path):
    with zipfile.ZipFile(path) as zf:
        return {n: zf.read(n) for n in zf.namelist()}


def write_zip(path, items):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # zipfile warns of a duplicate name, which some tests want
        with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            for n, data in items:
                zf.writestr(n, data)


def legacy_save(r, stem):
    """What FlightResult.save wrote before the run file: stem.json and stem.npz."""
    meta = {"name": r.name, "metrics": to_json(r.metrics), "info": to_json(r.info)}
    stem.with_suffix(".json").write_text(json.dumps(meta, indent=2, sort_keys=True))
    if r.log is not None:
        np.savez_compressed(stem.with_suffix(".npz"), **r.log)
    return stem.with_suffix(".json")


def npy(shape_text, payload=b"", descr="<f8"):
    header = f"{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape_text}, }}".encode()
    header += b" " * (63 - (10 + len(header)) % 64) + b"\n"
    return b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header + payload


def no_temporaries(d):
    return [p.name for p in d.iterdir() if p.name.startswith(".")] == []


# Names ---------------------------------------------------------------------------------------

def test_names_with_dots_are_two_runs_not_one(tmp_path):
    # Before: both wrote d/run.json and d/run.npz, and load("d/run.v1") returned flight 2.
    a, b = flown(0.2), flown(0.3)
    assert a.save(tmp_path / "d" / "run.v1") == tmp_path / "d" / "run.v1.npz"
    assert b.save(tmp_path / "d" / "run.v2") == tmp_path / "d" / "run.v2.npz"
    assert same(FlightResult.load(tmp_path / "d" / "run.v1"), a)
    assert same(FlightResult.load(tmp_path / "d" / "run.v2"), b)
    assert same(FlightResult.load(tmp_path / "d" / "run.v1.npz"), a)
    assert sorted(os.listdir(tmp_path / "d")) == ["run.v1.npz", "run.v2.npz"]


@pytest.mark.parametrize("given, written", [("r", "r.npz"), ("r.npz", "r.npz"), ("r.v1", "r.v1.npz"),
                                            ("r.json", "r.json.npz"), ("r.tar.gz", "r.tar.gz.npz")])
def test_the_run_file_is_the_path_with_npz_appended(given, written):
    assert run_file(given).name == written


def test_saving_without_logs_over_a_run_with_logs_leaves_no_old_logs(tmp_path):
    # Before: the old .npz stayed and load paired it with the new metrics.
    flown(0.2, log=True).save(tmp_path / "r")
    flown(0.3, log=False).save(tmp_path / "r")
    back = FlightResult.load(tmp_path / "r")
    assert back.log is None and same(back, flown(0.3, log=False))
    assert os.listdir(tmp_path) == ["r.npz"]


def test_any_log_key_is_saved_even_one_named_like_a_savez_argument(tmp_path):
    # Before: a key "file" made np.savez_compressed raise after the JSON was written.
    r = FlightResult("odd", {"duration": 1.0}, {"file": np.arange(3.0), "a/b": np.zeros((2, 2), order="F"),
                                                "": np.array(True), "flags": np.arange(4, dtype=">u4")})
    back = FlightResult.load(r.save(tmp_path / "odd"))
    assert same(back, r) and back.log["a/b"].flags.f_contiguous


@pytest.mark.parametrize("path", ["", ".", "..", "d/", "d/.", "d/.."])
def test_a_path_that_names_no_file_is_refused(tmp_path, path):
    with pytest.raises(ValueError, match="name a file"):
        flown().save(os.path.join(tmp_path, path))


# Atomic save ---------------------------------------------------------------------------------

@pytest.mark.parametrize("exc", [OSError(errno.ENOSPC, "No space left on device"), KeyboardInterrupt()])
@pytest.mark.parametrize("where", ["array", "fsync", "replace"])
def test_a_save_that_fails_half_way_leaves_the_earlier_run(tmp_path, monkeypatch, exc, where):
    # Before: the JSON was rewritten first, so a failure in the logs left a mixed run.
    earlier = flown(0.2)
    p = earlier.save(tmp_path / "run")
    before = p.read_bytes()
    if where == "array":  # the disk fills up after the third log array
        real, calls = np.lib.format.write_array, [0]

        def write_array(*a, **k):
            calls[0] += 1
            if calls[0] > 3:
                raise exc
            return real(*a, **k)
        monkeypatch.setattr(np.lib.format, "write_array", write_array)
    elif where == "fsync":
        def fsync(fd):
            raise exc
        monkeypatch.setattr(os, "fsync", fsync)
    else:
        def replace(a, b):
            raise exc
        monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(type(exc)):
        flown(0.3).save(tmp_path / "run")
    monkeypatch.undo()
    assert p.read_bytes() == before
    assert same(FlightResult.load(tmp_path / "run"), earlier)
    assert os.listdir(tmp_path) == ["run.npz"]


def test_the_run_file_keeps_the_permissions_a_plain_write_gives(tmp_path):
    p = flown().save(tmp_path / "r")
    plain = tmp_path / "plain"
    plain.write_bytes(b"")
    assert p.stat().st_mode == plain.stat().st_mode


def test_object_arrays_are_refused_at_save_and_nothing_is_written(tmp_path):
    # Before: save pickled them and load refused them.
    r = FlightResult("o", {}, {"t": np.arange(2.0), "junk": np.array([1, "a"], dtype=object)})
    with pytest.raises(TypeError, match="junk"):
        r.save(tmp_path / "o")
    assert os.listdir(tmp_path) == []


def test_save_refuses_what_load_would_refuse(tmp_path, monkeypatch):
    deep = {"a": 1.0}
    for _ in range(80):
        deep = {"a": deep}
    with pytest.raises(ValueError, match="nest"):
        FlightResult("deep", deep, None).save(tmp_path / "deep")
    monkeypatch.setattr(result, "MAX_LOG_BYTES", 1000)
    with pytest.raises(ValueError, match="exceeds"):
        flown().save(tmp_path / "big")
    assert os.listdir(tmp_path) == []


# Load: every failure a RunFileError naming the file ------------------------------------------

def _deep_json(n):
    return ("[" * n + "]" * n).encode()


def test_deeply_nested_json_is_a_value_error_not_a_recursion_error(tmp_path):
    # Before: RecursionError.
    p = tmp_path / "r.npz"
    write_zip(p, [(RUN_MEMBER, b'{"format": "quadarc-run", "version": 1, "name": "x", "metrics": {"a": '
                   + _deep_json(100_000) + b'}, "info": {}, "log": null}')])
    with pytest.raises(RunFileError, match="nested deeper") as info:
        FlightResult.load(p)
    assert str(p) in str(info.value)
    legacy = tmp_path / "old.json"
    legacy.write_bytes(b'{"name": "x", "metrics": ' + _deep_json(100_000) + b'}')
    with pytest.raises(RunFileError, match="nested deeper"):
        FlightResult.load(tmp_path / "old")


def test_an_npy_renamed_npz_is_a_value_error(tmp_path):
    # Before: TypeError.
    p = tmp_path / "r.npz"
    np.save(tmp_path / "r.npy", np.arange(5.0))
    os.replace(tmp_path / "r.npy", p)
    with pytest.raises(RunFileError, match=str(p)):
        FlightResult.load(p)


@pytest.mark.parametrize("legacy", [False, True])
def test_a_corrupt_member_is_a_value_error(tmp_path, legacy):
    # Before: zlib.error from the corrupt deflate stream of a log array.
    r = flown()
    p = legacy_save(r, tmp_path / "r").with_suffix(".npz") if legacy else r.save(tmp_path / "r")
    with zipfile.ZipFile(p) as zf:
        info = zf.infolist()[1]
        start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    data = bytearray(p.read_bytes())
    for k in range(start + 20, start + 40):
        data[k] ^= 0x5A
    p.write_bytes(bytes(data))
    with pytest.raises(RunFileError, match=str(p)):
        FlightResult.load(tmp_path / "r")


@pytest.mark.parametrize("legacy", [False, True])
def test_a_small_zip_declaring_two_billion_values_is_refused_before_allocating(tmp_path, legacy):
    # Before: np.load tried to allocate 15 GiB for it.
    member = npy("(2000000000,)", b"\0" * 64)
    p = tmp_path / "r.npz"
    if legacy:
        (tmp_path / "r.json").write_text('{"name": "x", "metrics": {}, "info": {}}')
        write_zip(p, [("t.npy", member)])
    else:
        digest = __import__("hashlib").sha256(member).hexdigest()
        meta = {"format": "quadarc-run", "version": 1, "name": "x", "metrics": {}, "info": {},
                "log": [{"key": "t", "member": "log/0.npy", "sha256": digest}]}
        write_zip(p, [("log/0.npy", member), (RUN_MEMBER, json.dumps(meta))])
    assert p.stat().st_size < 2000
    tracemalloc.start()
    try:
        with pytest.raises(RunFileError, match="declares shape") as info:
            FlightResult.load(tmp_path / "r")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 10 * 2**20 and str(p) in str(info.value)


def _raw_npy(header, version=b"\x01\x00"):
    return b"\x93NUMPY" + version + len(header).to_bytes(2, "little") + header


@pytest.mark.parametrize("member", [
    _raw_npy(b"\x93'descr': '<f8', 'fortran_order': False, 'shape': (2,), }\n" + b"\0" * 16),  # SyntaxError
    _raw_npy(b"{'descr': '<f8', 'fortran_order': False, 'shape': (2,\n"),  # tokenize.TokenError
    _raw_npy(b"{'descr': '<f8'}\n"),  # keys missing
    _raw_npy(b"{'descr': 'xyz', 'fortran_order': False, 'shape': (1,), }\n"),  # no such dtype
    _raw_npy(b"{'descr': '<f8', 'fortran_order': False, 'shape': (-1,), }\n"),  # negative dimension
    _raw_npy(b"{}", version=b"\x09\x09"),  # unknown version
    b"\x93NUMPY",  # cut short
])
def test_a_malformed_npy_header_with_a_valid_crc_is_a_value_error(tmp_path, member):
    # Found by the corruption test: a byte flipped where the zip still reads, numpy's header
    # parser raising SyntaxError or tokenize.TokenError.
    (tmp_path / "r.json").write_text('{"name": "x", "metrics": {}, "info": {}}')
    write_zip(tmp_path / "r.npz", [("t.npy", member)])
    with pytest.raises(RunFileError, match="r.npz"):
        FlightResult.load(tmp_path / "r")


def test_declared_sizes_beyond_the_bound_are_refused_from_the_headers(tmp_path, monkeypatch):
    p = flown().save(tmp_path / "r")
    monkeypatch.setattr(result, "MAX_LOG_BYTES", 1000)

    def no_reading(*a, **k):
        raise AssertionError("read a member before checking the declared sizes")
    monkeypatch.setattr(result, "_read_array", no_reading)
    with pytest.raises(RunFileError, match="1000 bytes"):
        FlightResult.load(p)
    monkeypatch.setattr(result, "MAX_JSON_BYTES", 100)
    with pytest.raises(RunFileError, match=f"{RUN_MEMBER} declares"):
        FlightResult.load(p)


def test_object_arrays_in_a_file_are_refused(tmp_path):
    (tmp_path / "r.json").write_text('{"name": "x", "metrics": {}, "info": {}}')
    buf = io.BytesIO()
    np.save(buf, np.array([1, "a"], dtype=object), allow_pickle=True)
    write_zip(tmp_path / "r.npz", [("t.npy", buf.getvalue())])
    with pytest.raises(RunFileError, match="dtype object"):
        FlightResult.load(tmp_path / "r")


def test_no_run_at_the_path_is_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match="r.npz"):
        FlightResult.load(tmp_path / "r")


def test_a_run_of_a_newer_format_says_so(tmp_path):
    p = tmp_path / "r.npz"
    write_zip(p, [(RUN_MEMBER, json.dumps({"format": "quadarc-run", "version": VERSION + 1, "name": "x", "metrics": {},
                                           "info": {}, "log": None}))])
    with pytest.raises(RunFileError, match="newer"):
        FlightResult.load(p)


# The format before: stem.json + stem.npz ----------------------------------------------------

@pytest.mark.parametrize("log", [True, False])
def test_runs_saved_in_the_two_file_format_still_load(tmp_path, log):
    r = flown(log=log)
    js = legacy_save(r, tmp_path / "old")
    for p in (tmp_path / "old", js, tmp_path / "old.npz"):
        if p.suffix == ".npz" and not log:
            continue
        assert same(FlightResult.load(p), r)


def test_a_two_file_run_whose_npz_was_overwritten_by_a_new_run_says_so(tmp_path):
    js = legacy_save(flown(0.2), tmp_path / "r")
    flown(0.3).save(tmp_path / "r")  # r.npz is now a run file; r.json is the older run's
    assert same(FlightResult.load(tmp_path / "r"), flown(0.3))
    with pytest.raises(RunFileError, match="predates the run format"):
        FlightResult.load(js)


# Corruption: the original run or a ValueError, nothing else ---------------------------------

def _truncate(data, k):
    return data[: k % max(len(data), 1)]


def _flip(data, flips):
    b = bytearray(data)
    for pos, x in flips:
        b[pos % len(b)] ^= x
    return bytes(b)


corruption = st.one_of(
    st.tuples(st.just("truncate"), st.integers(0, 2**20)),
    st.tuples(st.just("flip"), st.lists(st.tuples(st.integers(0, 2**20), st.integers(1, 255)), min_size=1, max_size=3)),
    st.tuples(st.just("swap"), st.sampled_from(["metrics", "logs", "one log", "log order"])),
    st.tuples(st.just("members"), st.sampled_from(["drop", "duplicate", "extra", "rename"])),
    st.tuples(st.just("replace"), st.sampled_from(["npy", "legacy npz", "json", "empty", "text"])),
)


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(how=corruption, log=st.booleans())
def test_a_corrupted_run_loads_as_it_was_or_raises_a_value_error(tmp_path, how, log):
    a, other = flown(0.2, log), flown(0.3, True)
    d = tmp_path / f"c{os.getpid()}-{np.random.default_rng().integers(1 << 62)}"
    p, q = a.save(d / "a"), other.save(d / "b")
    data, kind = p.read_bytes(), how[0]
    mine, theirs = members(p), members(q)
    if kind == "truncate":
        p.write_bytes(_truncate(data, how[1]))
    elif kind == "flip":
        p.write_bytes(_flip(data, how[1]))
    elif kind == "swap":  # parts of another run's file in this one
        logs_a = [n for n in mine if n != RUN_MEMBER]
        logs_b = [n for n in theirs if n != RUN_MEMBER]
        if how[1] == "metrics":
            items = [(n, mine[n]) for n in logs_a] + [(RUN_MEMBER, theirs[RUN_MEMBER])]
        elif how[1] == "logs":
            items = [(n, theirs[n]) for n in logs_b] + [(RUN_MEMBER, mine[RUN_MEMBER])]
        elif how[1] == "one log":
            items = [(n, theirs[n] if i == 0 else mine[n]) for i, n in enumerate(logs_a)] + [(RUN_MEMBER, mine[RUN_MEMBER])]
        else:
            items = [(n, mine[m]) for n, m in zip(logs_a, logs_a[1:] + logs_a[:1])] + [(RUN_MEMBER, mine[RUN_MEMBER])]
        write_zip(p, items)
    elif kind == "members":
        items = list(mine.items())
        if how[1] == "drop":
            items = items[1:] if len(items) > 1 else []
        elif how[1] == "duplicate":
            items = items + items[:1]
        elif how[1] == "extra":
            items = items + [("log/99.npy", npy("(1,)", b"\0" * 8))]
        else:
            items = [(n + ".x", v) for n, v in items]
        write_zip(p, items)
    else:
        if how[1] == "npy":
            buf = io.BytesIO()
            np.save(buf, np.arange(4.0))
            p.write_bytes(buf.getvalue())
        elif how[1] == "legacy npz":
            np.savez_compressed(p, **other.log)
        elif how[1] == "json":
            p.write_text(json.dumps({"name": a.name, "metrics": to_json(a.metrics), "info": {}}))
        elif how[1] == "empty":
            p.write_bytes(b"")
        else:
            p.write_text("not a run at all")
    changed = p.read_bytes() != data
    try:
        back = FlightResult.load(d / "a")
    except ValueError as e:
        assert isinstance(e, RunFileError) and str(p) in str(e)
        assert changed
        return
    assert same(back, a), how

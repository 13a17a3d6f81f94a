"""Issue 17, the command line's files: `quadarc run` writes only inside --out, under names that
are never paths and never collide; run and reproduce check their arguments before any flight."""

import contextlib
import io
import json
import os
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from quadarc import FlightResult, cli, experiment
from quadarc._files import MAX_STEM, safe_stem


def run_cli(*argv):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = cli.main([str(a) for a in argv])
    return code, err.getvalue()


def scenario_file(tmp_path, name, file="s.toml", duration=0.3):
    f = tmp_path / file
    f.write_text(f"duration = {duration}\nname = {json.dumps(name)}\n")
    return f


def tree(root):
    return sorted(str(p.relative_to(root)) for p in Path(root).rglob("*"))


@given(name=st.text())
def test_a_safe_stem_is_one_file_name_inside_the_folder(name):
    stem = safe_stem(name)
    assert 0 < len(stem) <= MAX_STEM and not stem.startswith(".")
    assert all(c.isascii() and (c.isalnum() or c in "._-") for c in stem)
    assert os.path.basename(stem) == stem and os.path.normpath(os.path.join("out", stem)) == os.path.join("out", stem)


@pytest.mark.parametrize("name, stem", [
    ("../../../../elsewhere/escaped", "_.._.._.._elsewhere_escaped"),
    ("", "run"), ("..", "run"), ("/", "_"), ("a/b/c", "a_b_c"), ("/etc/passwd", "_etc_passwd"), ("a\\b", "a_b"),
    (".hidden", "hidden"), ("Höhe 2 m", "H_he_2_m"), ("hop.v2", "hop.v2"), ("x" * 300, "x" * MAX_STEM),
])
def test_run_writes_only_inside_out_under_the_safe_stem(tmp_path, name, stem):
    # Before: "../../../../elsewhere/escaped" wrote outside --out, "" beside it, "/" made folders.
    work = tmp_path / "a" / "b" / "c" / "d"
    work.mkdir(parents=True)
    f = scenario_file(work, name)
    before = tree(tmp_path)
    out = work / "out"
    assert run_cli("run", f, "--out", out)[0] == 0
    written = sorted(set(tree(tmp_path)) - set(before))
    expected = [stem + s for s in (".npz", ".png", "_metrics.csv", "_metrics.json", "_metrics.md")]
    assert written == sorted(["a/b/c/d/out"] + [f"a/b/c/d/out/{e}" for e in expected])
    r = FlightResult.load(out / stem)
    assert r.name == name
    assert set(json.loads((out / f"{stem}_metrics.json").read_text())) == {name}


def test_a_dotted_name_keeps_the_run_and_its_table_apart(tmp_path):
    # Before: name "hop.v2": the table's hop.json overwrote the run's hop.json; load failed.
    out = tmp_path / "out"
    assert run_cli("run", scenario_file(tmp_path, "hop.v2"), "--out", out)[0] == 0
    assert run_cli("run", scenario_file(tmp_path, "hop.v3", "t.toml"), "--out", out)[0] == 0
    assert FlightResult.load(out / "hop.v2").name == "hop.v2"
    assert FlightResult.load(out / "hop.v3.npz").name == "hop.v3"
    assert json.loads((out / "hop.v2_metrics.json").read_text()).keys() == {"hop.v2"}


@pytest.fixture
def no_flight(monkeypatch):
    def simulate(*a, **k):
        raise AssertionError("flew before checking the arguments")
    monkeypatch.setattr(cli, "simulate", simulate)
    monkeypatch.setattr(experiment, "simulate", simulate)


COMMANDS = {"run": ["run", "paper-simulation"], "reproduce": ["reproduce"]}


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("seed", ["-1", str(2**64)])
def test_the_seed_is_checked_before_flying_or_writing(tmp_path, no_flight, command, seed):
    # Before: reproduce --seed -1 failed only after all the flights ran.
    code, err = run_cli(*COMMANDS[command], "--seed", seed, "--out", tmp_path / "new")
    assert code == 2 and "seed" in err and not (tmp_path / "new").exists()


@pytest.mark.parametrize("command", COMMANDS)
def test_the_output_folder_is_checked_before_flying(tmp_path, no_flight, command):
    # Before: an --out that cannot be written failed only after all the flights ran.
    blocker = tmp_path / "file"
    blocker.write_text("")
    for out in (blocker, blocker / "sub"):
        code, err = run_cli(*COMMANDS[command], "--out", out)
        assert code == 2 and str(blocker) in err
    assert tree(tmp_path) == ["file"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
@pytest.mark.parametrize("command", COMMANDS)
def test_the_output_folder_is_checked_writable_before_flying(tmp_path, no_flight, command):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        code, err = run_cli(*COMMANDS[command], "--out", ro)
        assert code == 2 and str(ro) in err
    finally:
        ro.chmod(0o700)


def test_reproduce_takes_a_path_for_out():
    with pytest.raises(TypeError, match="out"):
        experiment.reproduce(3)


def test_a_failed_run_leaves_out_as_it_was(tmp_path, monkeypatch):
    out = tmp_path / "out"
    f = scenario_file(tmp_path, "hop")
    assert run_cli("run", f, "--out", out)[0] == 0
    before = {p: (out / p).read_bytes() for p in tree(out)}

    def fail(*a, **k):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(cli, "write_tables", fail)
    code, err = run_cli("run", scenario_file(tmp_path, "hop", "longer.toml", duration=0.4), "--out", out)
    assert code == 2 and "No space" in err
    assert {p: (out / p).read_bytes() for p in tree(out)} == before


def test_faults_checks_its_arguments_before_flying(tmp_path, monkeypatch):
    from quadarc import faults

    def fault_table(*a, **k):
        raise AssertionError("flew before checking the arguments")
    monkeypatch.setattr(faults, "fault_table", fault_table)
    assert run_cli("faults", "--seed", "-1", "--out", tmp_path / "f.md")[0] == 2
    assert run_cli("faults", "--out", tmp_path)[0] == 2
    (tmp_path / "file").write_text("")
    assert run_cli("faults", "--out", tmp_path / "file" / "f.md")[0] == 2


# quadarc tune --out: checked before tuning, written atomically ------------------------------

TUNED = {"arc": {"poles": [1.0], "cost": 0.1, "cost_at_defaults": 0.2, "flights": 3},
         "pid": {"poles": [1.0, 2.0, 3.0], "cost": 0.1, "cost_at_defaults": 0.2, "flights": 3},
         "px4": {"poles": [1.0, 1.0, 1.0, 1.0], "cost": 0.1, "cost_at_defaults": 0.2, "flights": 3}}


@pytest.fixture
def quick_tune(monkeypatch):
    from quadarc import tuning

    calls = []
    monkeypatch.setattr(tuning, "tune", lambda *a, **k: calls.append(1) or TUNED)
    return calls


def test_tune_writes_its_file(tmp_path, quick_tune):
    out = tmp_path / "new" / "gains.json"
    assert run_cli("tune", "--out", out)[0] == 0
    assert json.loads(out.read_text()) == TUNED and quick_tune == [1]
    assert sorted(p.name for p in out.parent.iterdir()) == ["gains.json"]  # no temporary file left


def test_tune_checks_out_before_tuning(tmp_path, quick_tune):
    (tmp_path / "file").write_text("")
    for out in (tmp_path, f"{tmp_path}/", tmp_path / "file" / "gains.json", tmp_path / ".."):
        code, err = run_cli("tune", "--out", out)
        assert code == 2 and "quadarc: error" in err, (out, err)
    assert quick_tune == []  # refused before the tuning's flights


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_tune_checks_that_out_is_writable_before_tuning(tmp_path, quick_tune):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        assert run_cli("tune", "--out", ro / "gains.json")[0] == 2
    finally:
        ro.chmod(0o700)
    assert quick_tune == []


@pytest.mark.parametrize("exc", [OSError(28, "No space left on device"), KeyboardInterrupt()])
def test_a_failed_tune_write_leaves_the_old_file(tmp_path, quick_tune, monkeypatch, exc):
    from quadarc import _files

    out = tmp_path / "gains.json"
    out.write_text('{"old": true}\n')

    def fsync(fd):
        raise exc
    monkeypatch.setattr(_files.os, "fsync", fsync)
    with pytest.raises(type(exc)):
        if isinstance(exc, KeyboardInterrupt):
            cli.main(["tune", "--out", str(out)])
        else:
            from quadarc import tuning
            tuning.write(TUNED, out)
    monkeypatch.undo()
    assert out.read_text() == '{"old": true}\n'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["gains.json"]

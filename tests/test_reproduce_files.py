"""Issue 17, reproduce's folder: an interrupted or failed run, first or over a finished folder,
leaves the folder as it was; a Ctrl-C while the files move in is held until the folder is
complete (its arguments checked before any flight: tests/test_cli_files.py). The flights are the real ones, flown once per test
session and handed out again (experiment.simulate and the comparison's compare.run memoised)."""

import contextlib
import io
import json
import os
import shutil
import signal
from pathlib import Path

import numpy as np
import pytest

from quadarc import FlightResult, cli, experiment
from quadarc._files import Staged

_FLOWN = {}
_real_simulate = experiment.simulate


def _memo(sc, **kwargs):
    key = json.dumps([sc.to_spec(), kwargs], sort_keys=True, default=repr)
    if key not in _FLOWN:
        _FLOWN[key] = _real_simulate(sc, **kwargs)
    return _FLOWN[key]


_COMPARED = {}
_real_compare = experiment.compare.run


def _memo_compare(*args, **kwargs):
    # The verdict with error bars: 200 flights per controller, flown once per seed.
    key = repr((args, sorted(kwargs.items())))
    if key not in _COMPARED:
        _COMPARED[key] = _real_compare(*args, **kwargs)
    return _COMPARED[key]


@pytest.fixture
def flights(monkeypatch):
    monkeypatch.setattr(experiment, "simulate", _memo)
    monkeypatch.setattr(experiment.compare, "run", _memo_compare)


def reproduce(out, seed=0):
    with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
        return cli.main(["reproduce", "--out", str(out), "--seed", str(seed)])


def snapshot(root):
    root = Path(root)
    return {str(p.relative_to(root)): (p.read_bytes() if p.is_file() else None) for p in sorted(root.rglob("*"))}


@pytest.fixture(scope="module")
def complete(tmp_path_factory):
    """Folders holding a complete reproduction, by seed (0 and 1), written once."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(experiment, "simulate", _memo)
        mp.setattr(experiment.compare, "run", _memo_compare)
        folders = {seed: tmp_path_factory.mktemp(f"seed{seed}") / "out" for seed in (0, 1)}
        for seed, out in folders.items():
            assert reproduce(out, seed) == 0
    return folders


@pytest.fixture
def finished(complete, tmp_path, flights):
    """A folder of this test holding a complete reproduction with seed 0, and its snapshot."""
    out = tmp_path / "out"
    shutil.copytree(complete[0], out)
    return out, snapshot(out)


def count_calls(monkeypatch, owner, name, n, action):
    """owner.name runs as before for n calls, then `action(real, *args)` is called instead."""
    real, calls = getattr(owner, name), [0]

    def fake(*args, **kwargs):
        calls[0] += 1
        if calls[0] > n:
            return action(real, *args, **kwargs)
        return real(*args, **kwargs)
    monkeypatch.setattr(owner, name, fake)
    return calls


def interrupt(real, *args, **kwargs):
    raise KeyboardInterrupt


def into_out(real, *args, **kwargs):
    return Staged.PREFIX not in str(args[1])


# Interrupted and failed runs ----------------------------------------------------------------

def test_ctrl_c_while_a_run_file_is_written_leaves_no_corrupt_file(tmp_path, flights, monkeypatch):
    # Before: a valid zip with a corrupt member, which load could not read (zlib.error).
    count_calls(monkeypatch, np.lib.format, "write_array", 40, interrupt)
    with pytest.raises(KeyboardInterrupt):
        reproduce(tmp_path / "out")
    assert snapshot(tmp_path / "out") == {}


@pytest.mark.parametrize("where", ["flights", "run files", "figures"])
def test_an_interrupted_rerun_leaves_the_finished_folder_as_it_was(finished, monkeypatch, where):
    # Before: a re-run with another seed, interrupted, left the old report.md beside new tables.
    out, before = finished
    if where == "flights":
        count_calls(monkeypatch, experiment, "simulate", 5, interrupt)
    elif where == "run files":
        count_calls(monkeypatch, np.lib.format, "write_array", 100, interrupt)
    else:
        count_calls(monkeypatch, experiment.plotting, "experiment_figure", 1, interrupt)
    with pytest.raises(KeyboardInterrupt):
        reproduce(out, seed=1)
    assert snapshot(out) == before


def test_a_failure_while_moving_in_leaves_no_report(finished, monkeypatch):
    # The moves are renames, one file at a time: a folder without report.md is incomplete.
    out, before = finished

    moved = [0]

    def fail_on_the_fifth(real, *args, **kwargs):
        if into_out(real, *args):
            moved[0] += 1
            if moved[0] == 5:
                raise OSError(5, "Input/output error")
        return real(*args, **kwargs)
    count_calls(monkeypatch, os, "replace", 0, fail_on_the_fifth)
    assert reproduce(out, seed=1) == 2
    assert "report.md" in before and "report.md" not in snapshot(out)
    assert not [p for p in os.listdir(out) if p.startswith(".")]


def test_ctrl_c_while_moving_in_is_held_until_the_folder_is_complete(finished, complete, monkeypatch):
    out, _ = finished
    fresh = complete[1]
    moved = [0]

    def sigint_on_the_fifth(real, *args, **kwargs):
        if into_out(real, *args):
            moved[0] += 1
            if moved[0] == 5:
                signal.raise_signal(signal.SIGINT)
        return real(*args, **kwargs)
    count_calls(monkeypatch, os, "replace", 0, sigint_on_the_fifth)
    with pytest.raises(KeyboardInterrupt):
        reproduce(out, seed=1)
    monkeypatch.undo()
    after, want = snapshot(out), snapshot(fresh)
    assert moved[0] == len([k for k, v in want.items() if v is not None])
    for name in ("report.md", "experiment_metrics.json", "sensitivity.md", "paper_simulation_metrics.csv"):
        assert after[name] == want[name], name
    assert "seed 1" in after["report.md"].decode()


def test_a_finished_rerun_replaces_every_file_and_its_runs_load(finished, complete):
    out, before = finished
    assert reproduce(out, seed=1) == 0
    fresh = complete[1]
    after, want = snapshot(out), snapshot(fresh)
    assert set(after) == set(want) == set(before)
    for name, data in want.items():
        if name.endswith((".md", ".csv", ".json")):
            assert after[name] == data, name
    for name in after:
        if name.endswith(".npz"):
            r = FlightResult.load(out / name)
            assert json.dumps(r.info, sort_keys=True, default=repr) == json.dumps(
                FlightResult.load(fresh / name).info, sort_keys=True, default=repr)

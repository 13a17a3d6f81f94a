"""Runs that describe themselves: a saved run carries the scenario flown (round-trippable: flown
again it gives the same bits), the controller's resolved configuration, the model and the
plant, the seed, the quadarc version and the git revision; `quadarc run --replay` checks it."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import quadarc
from quadarc import FlightResult, RunFileError, Vehicle, scenarios
from quadarc.cli import main, replay_differences
from quadarc.scenario_file import scenario_from_dict, scenario_to_dict

QB = Vehicle.qball2()


def _same_bits(a: FlightResult, b: FlightResult) -> None:
    assert set(a.log) == set(b.log)
    for k in a.log:
        assert a.log[k].tobytes() == b.log[k].tobytes(), k


@pytest.mark.parametrize("name", scenarios.names())
def test_every_built_in_scenario_round_trips_through_json(name):
    sc = scenarios.get(name)
    back = scenario_from_dict(json.loads(json.dumps(scenario_to_dict(sc))))
    assert back == sc


@given(payload=st.floats(0.0, 1.0), seed=st.integers(0, 2**64 - 1), controller=st.sampled_from(["arc", "pid"]),
       mass=st.floats(0.8, 1.2), wind=st.booleans(), model=st.booleans())
def test_scenarios_round_trip(payload, seed, controller, mass, wind, model):
    sc = scenarios.get("paper-experiment", payload=payload, seed=seed, controller=controller)
    sc = sc.replace(vehicle=QB.replace(mass=mass * QB.mass), model=QB if model else None,
                    wind={"mean": [1.0, 0.0, 0.0], "gusts": [{"start": 3.0, "duration": 1.0, "peak": [0, 2.0, 0]}]}
                    if wind else None, sensing={"estimator": None, "mocap_latency": 0.02})
    assert scenario_from_dict(json.loads(json.dumps(scenario_to_dict(sc)))) == sc


def test_a_saved_run_flies_again_to_the_same_bits(tmp_path):
    sc = scenarios.get("paper-experiment", seed=3).replace(vehicle=QB.replace(mass=1.1 * QB.mass), model=QB)
    r = quadarc.simulate(sc, record_every=7, warn=False)
    back = FlightResult.load(r.decimated(3).save(tmp_path / "run"))
    assert back.scenario == sc
    info = back.info
    assert info["log_every"] == 21 and info["seed"] == 3 and info["controller"] == "arc"
    assert info["quadarc_version"] == quadarc.__version__
    assert info["controller_config"]["theta0"] == quadarc.arc_defaults(QB)["theta0"]  # the model's, not the plant's
    assert back.metrics["model_is_plant"] is False
    again = quadarc.simulate(back.scenario, record_every=info["log_every"], warn=False)
    _same_bits(again, back)
    assert replay_differences(back) == []


def test_the_run_file_records_the_version_and_the_revision(tmp_path):
    r = quadarc.simulate(scenarios.get("paper-simulation").replace(duration=16.0), record_every=100, warn=False)
    with zipfile.ZipFile(r.save(tmp_path / "run")) as zf:
        meta = json.loads(zf.read("run.json"))
    # Version 4: the vehicle gives its rotors' radius and height (version 2 had neither).
    assert meta["version"] == 4 and meta["quadarc_version"] == quadarc.__version__
    assert meta["scenario"]["vehicle"]["rotor_radius"] == QB.rotor_radius
    assert meta["scenario"]["vehicle"]["mass"] == QB.mass
    rev = meta["info"]["git_revision"]
    assert rev is None or len(rev.split("-")[0]) == 40


def _rewrite(path, change):
    with zipfile.ZipFile(path) as zf:
        members = {n: zf.read(n) for n in zf.namelist()}
    meta = json.loads(members["run.json"])
    change(meta)
    members["run.json"] = json.dumps(meta).encode()
    with zipfile.ZipFile(path, "w") as zf:
        for n, b in members.items():
            zf.writestr(n, b)


def test_a_run_from_before_versioned_runs_loads_without_a_scenario(tmp_path):
    r = quadarc.simulate(scenarios.get("paper-simulation").replace(duration=16.0), record_every=100, warn=False)
    p = r.save(tmp_path / "old")

    def to_v1(meta):
        meta["version"] = 1
        del meta["scenario"], meta["quadarc_version"]

    _rewrite(p, to_v1)
    old = FlightResult.load(p)
    assert old.scenario is None and old.metrics == r.metrics
    with pytest.raises(ValueError, match="predates runs that carry their scenario"):
        replay_differences(old)


def test_a_newer_run_says_which_quadarc_wrote_it(tmp_path):
    p = quadarc.simulate(scenarios.get("paper-simulation").replace(duration=16.0), log=False, warn=False).save(tmp_path / "new")

    def to_v9(meta):
        meta["version"] = 9
        meta["quadarc_version"] = "7.3.0"

    _rewrite(p, to_v9)
    with pytest.raises(RunFileError, match=r"format version 9, written by quadarc 7\.3\.0"):
        FlightResult.load(p)


def test_a_run_whose_scenario_does_not_load_is_a_run_file_error(tmp_path):
    p = quadarc.simulate(scenarios.get("paper-simulation").replace(duration=16.0), log=False, warn=False).save(tmp_path / "r")
    _rewrite(p, lambda meta: meta["scenario"].update(bogus=1))
    with pytest.raises(RunFileError, match="its scenario does not load.*bogus"):
        FlightResult.load(p)


def test_replay_on_the_command_line(tmp_path, capsys):
    r = quadarc.simulate(scenarios.get("paper-simulation").replace(duration=16.0), record_every=50, warn=False)
    p = r.save(tmp_path / "run")
    assert main(["run", "--replay", str(p)]) == 0
    assert "the same bits" in capsys.readouterr().out
    # A run whose log was changed after the flight is not what its scenario flies.
    tampered = FlightResult(r.name, r.metrics, {**r.log, "w": r.log["w"] + 1e-12}, r.info, r.scenario)
    q = tampered.save(tmp_path / "tampered")
    assert main(["run", "--replay", str(q)]) == 1
    assert "log 'w' differs" in capsys.readouterr().out
    assert main(["run", "--replay", str(p), "--seed", "1"]) == 2
    assert "--replay flies the run's own scenario" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["run", "paper-simulation", "--replay", str(p)])


def test_sweep_results_with_logs_carry_their_scenarios():
    res = quadarc.sweep("paper-simulation", {"payload": [0.2, 0.3], "duration": [16.0]}, log=True, record_every=100)
    for r, payload in zip(res.logs, (0.2, 0.3)):
        assert r.scenario is not None and r.scenario.events[0].action.mass == payload
        _same_bits(r, quadarc.simulate(r.scenario, record_every=r.info["log_every"], warn=False))

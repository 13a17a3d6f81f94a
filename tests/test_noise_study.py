"""The noise study of `quadarc reproduce` (issue 12): its flights are the experiment with only the
frames' noise and latency changed and the estimator on, and each cell's figures are those of
the same flights flown one by one with `simulate`."""

import numpy as np
import pytest

import quadarc
from quadarc import noise_study


def test_the_flights_cover_every_cell_with_the_estimator_told_the_truth():
    seeds = [0, 1]
    cells, flights = noise_study.scenarios(seeds)
    n = len(noise_study.NOISES) * len(noise_study.LATENCIES) * len(noise_study.CONTROLLERS) * len(seeds)
    assert len(cells) == len(flights) == n
    assert len(set(cells)) == n // len(seeds)
    for (noise, lat, label), sc in zip(cells, flights):
        assert sc.sensing["mocap_position_noise"] == noise and sc.sensing["mocap_latency"] == lat
        assert sc.sensing["estimator"] == "kalman"
        controller, params = noise_study.CONTROLLERS[label]
        assert sc.controller == controller
        assert all(sc.controller_params[k] == v for k, v in params.items())
    assert len({sc.name for sc in flights}) == n


def test_each_cell_summarises_its_flights_flown_one_by_one(monkeypatch):
    monkeypatch.setattr(noise_study, "NOISES", (0.0, 2e-3))
    monkeypatch.setattr(noise_study, "LATENCIES", (0.05,))
    monkeypatch.setattr(noise_study, "N_SEEDS", 3)
    study = noise_study.run(seed=4)
    assert study.seeds == [4, 5, 6]
    cells, flights = noise_study.scenarios(study.seeds)
    ms = [quadarc.simulate(sc, log=False, warn=False).metrics for sc in flights]
    assert len(study.rows) == len(set(cells))
    for row in study.rows:
        mine = [m for c, m in zip(cells, ms) if (f"{c[0] * 1e3:g}", f"{c[1] * 1e3:g}", c[2]) == tuple(row[:3])]
        ok = [m for m in mine if m["outcome"] == "ok"]
        assert row[3] == f"{len(ok)}/{len(mine)}"
        rise = np.array([m["events"][1]["max_rise"] for m in ok]) * 100
        assert row[5] == f"{np.median(rise):.2f}"
        sat = np.array([m["saturation_time"] for m in ok])
        assert row[8] == f"{sat.max():.3f}"
        bias = [m["events"][0]["theta1_bias_before"] for m in ok]
        if row[2] == "PID":
            assert row[4] == "—"
        else:
            assert row[4] == f"{np.median(bias) * 100:+.2f} %"
    assert study.csv().count("\n") == len(study.rows) + 1

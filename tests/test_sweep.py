"""quadarc.sweep: many flights in parallel, each the same bits as quadarc.simulate flies it,
whatever the number of threads, tasks or worker processes; the grid's keys; Ctrl-C."""

import concurrent.futures
import math
import multiprocessing
import os

import numpy as np
import pytest

import quadarc
from quadarc import scenarios

# Short flights keep the suite fast: the payload arrives at event_time, the flight ends 1.5 s on.
SHORT = {"duration": [2.5], "event_time": [1.0]}


def bits(x):
    """A float's bits (NaN == NaN, 0.0 != -0.0); other values as they are."""
    if isinstance(x, (float, np.floating)):
        return np.float64(x).tobytes()
    if isinstance(x, (np.integer, np.bool_)):
        return x.item()
    return x


def flat(metrics):
    """The simulate() metrics dict, flattened independently of quadarc.sweep's own code."""
    out = {}
    for k, v in metrics.items():
        if k == "events":
            out["n_events"] = len(v)
            for i, ev in enumerate(v):
                for ek, ev_v in ev.items():
                    out[f"event{i}_{ek}"] = ev_v
        elif isinstance(v, dict):
            for a, x in v.items():
                out[f"{k}_{a}"] = x
        else:
            # "Never" is None in simulate()'s dict and NaN in the table's float column.
            out[k] = math.nan if v is None else v
    return out


def assert_row_is(result, i, metrics):
    want = flat(metrics)
    assert set(want) <= set(result.metrics), set(want) - set(result.metrics)
    for k, v in want.items():
        assert bits(result.metrics[k][i]) == bits(v), (i, k, result.metrics[k][i], v)
    # The outcome again, one boolean column per name.
    for o in quadarc.OUTCOMES:
        assert result.metrics[f"outcome_{o}"][i] == (want["outcome"] == o)
    # Columns of events this flight did not have hold NaN.
    for k in set(result.metrics) - set(want) - {f"outcome_{o}" for o in quadarc.OUTCOMES}:
        assert k.startswith("event") and math.isnan(result.metrics[k][i]), k


def table_bytes(result):
    return result.to_numpy().tobytes()


@pytest.fixture(scope="module")
def grid_sweep():
    grid = {"payload": [0.2, 0.6], "k2": [2.0, 3.5], **SHORT, "seed": [3, 4], "sensing": [{}]}
    return grid, quadarc.sweep("paper-simulation", grid, threads=2, progress=False)


def test_each_flight_is_the_same_bits_as_simulate(grid_sweep):
    grid, res = grid_sweep
    assert len(res) == 8
    # The first key varies slowest.
    assert list(res["payload"]) == [0.2] * 4 + [0.6] * 4
    assert list(res["seed"]) == [3, 4] * 4
    for i in range(len(res)):
        sc = scenarios.get("paper-simulation", payload=float(res["payload"][i]), duration=2.5, event_time=1.0)
        sc = sc.replace(seed=int(res["seed"][i]), sensing={}).with_params(k2=float(res["k2"][i]))
        assert_row_is(res, i, quadarc.simulate(sc, log=False).metrics)
    # The seed reached the sensing chain: two seeds, two different flights.
    assert res["rms_error_z"][0] != res["rms_error_z"][1]


def test_results_do_not_depend_on_the_number_of_threads(grid_sweep):
    grid, res = grid_sweep
    for threads in (1, 3, None):
        again = quadarc.sweep("paper-simulation", grid, threads=threads, progress=False)
        assert table_bytes(again) == table_bytes(res), threads


def test_controllers_and_a_list_of_scenarios():
    scs = [
        scenarios.get("paper-simulation", duration=2.0, event_time=1.0, payload=0.3),
        scenarios.get("paper-simulation", duration=2.0, event_time=1.0).replace(controller="pid", name="pid"),
        scenarios.get("paper-simulation-no-adaptation", duration=1.5, event_time=0.5),
    ]
    res = quadarc.sweep(scs, progress=False)
    assert list(res["index"]) == [0, 1, 2]
    assert list(res["name"]) == [sc.name for sc in scs]
    for i, sc in enumerate(scs):
        assert_row_is(res, i, quadarc.simulate(sc, log=False).metrics)
    by_name = quadarc.sweep("paper-simulation", {"controller": ["arc", "pid"], "duration": [2.0], "event_time": [1.0]}, progress=False)
    assert list(by_name["controller"]) == ["arc", "pid"]
    assert bits(by_name["rms_error_z"][1]) == bits(res["rms_error_z"][1])


def test_logs_only_when_asked_for_and_decimated():
    grid = {"payload": [0.2, 0.5], **SHORT}
    assert quadarc.sweep("paper-simulation", grid, progress=False).logs is None
    res = quadarc.sweep("paper-simulation", grid, log=True, record_every=7, progress=False)
    assert len(res.logs) == 2
    for i, p in enumerate((0.2, 0.5)):
        want = quadarc.simulate(scenarios.get("paper-simulation", payload=p, duration=2.5, event_time=1.0), record_every=7)
        got = res.logs[i]
        assert len(got.t) == math.ceil(2500 / 7)
        for k in want.log:
            assert got.log[k].tobytes() == want.log[k].tobytes(), k
        assert flat(got.metrics) == pytest.approx(flat(want.metrics), nan_ok=True)


def test_table_as_numpy_and_pandas(grid_sweep):
    pd = pytest.importorskip("pandas")
    _, res = grid_sweep
    arr = res.to_numpy()
    assert arr.shape == (8,) and arr.dtype.names == tuple(res.columns)
    # "duration" is both a swept parameter and a metric (the time flown).
    assert "duration" in res.params and "metric_duration" in res.columns
    assert np.all(arr["metric_duration"] == 2.5)
    df = res.to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == res.columns and len(df) == 8
    assert df["event0_max_drop"].to_numpy().tobytes() == res["event0_max_drop"].tobytes()


@pytest.mark.parametrize(
    "base, grid, key",
    [
        ("paper-simulation", {"bogus": [1.0]}, "bogus"),
        ("paper-simulation", {"payload": [0.2], "k22": [1.0]}, "k22"),
        ("paper-simulation-no-adaptation", {"payload_mass": [0.2]}, "payload_mass"),
        ("paper-simulation", {"controller": ["pid"], "k2": [3.0], **SHORT}, "k2"),
        (quadarc.Scenario(), {"event_time": [1.0]}, "event_time"),
    ],
)
def test_a_bad_grid_key_is_a_value_error_naming_it(base, grid, key):
    with pytest.raises(ValueError, match=repr(key)):
        quadarc.sweep(base, grid, progress=False)


def test_bad_arguments():
    with pytest.raises(ValueError, match="single base"):
        quadarc.sweep([quadarc.Scenario()], {"payload": [0.1]})
    with pytest.raises(ValueError, match="unknown scenario"):
        quadarc.sweep("no-such-scenario", {"payload": [0.1]})
    with pytest.raises(ValueError, match="threads"):
        quadarc.sweep("paper-simulation", SHORT, threads=0)
    with pytest.raises(TypeError, match="base"):
        quadarc.sweep([quadarc.Scenario(), "paper-simulation"])
    with pytest.raises(TypeError, match="grid"):
        quadarc.sweep("paper-simulation", [("payload", [0.1])])
    with pytest.raises(TypeError, match="executor"):
        quadarc.sweep("paper-simulation", SHORT, executor=object())
    # A value the core rejects names the flight.
    with pytest.raises(quadarc.ParameterError, match=r"specs\[1\]"):
        quadarc.sweep("paper-simulation", {"k2": [2.0, -1.0], **SHORT}, progress=False)


def test_progress_reaches_the_total():
    seen = []
    grid = {"payload": list(np.linspace(0.1, 0.5, 5)), **SHORT}
    res = quadarc.sweep("paper-simulation", grid, progress=lambda done, total: seen.append((done, total)))
    assert len(res) == 5 and seen and seen[-1] == (5, 5)
    assert all(t == 5 for _, t in seen) and [d for d, _ in seen] == sorted(d for d, _ in seen)


def test_an_executor_gives_the_same_bits():
    grid = {"payload": [0.1, 0.3, 0.5], "k2": [2.0, 3.0], **SHORT}
    local = quadarc.sweep("paper-simulation", grid, progress=False)
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as ex:
        threaded = quadarc.sweep("paper-simulation", grid, executor=ex, task_size=2, progress=False)
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=2, mp_context=ctx) as ex:
        processes = quadarc.sweep("paper-simulation", grid, executor=ex, task_size=4, progress=False)
    assert table_bytes(threaded) == table_bytes(local)
    assert table_bytes(processes) == table_bytes(local)


def test_a_dask_cluster_with_worker_processes_gives_the_same_bits():
    distributed = pytest.importorskip("distributed")
    grid = {"payload": [0.1, 0.4, 0.7], "event_time": [0.8, 1.2], "controller": ["arc", "pid"], "duration": [2.0]}
    local = quadarc.sweep("paper-simulation", grid, progress=False)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        # Two worker processes, neither of them this one.
        pids = set(client.run(os.getpid).values())
        assert len(pids) == 2 and os.getpid() not in pids
        remote = quadarc.sweep("paper-simulation", grid, executor=client, task_size=5, threads=1, progress=False)
        logged = quadarc.sweep("paper-simulation", {"payload": [0.3]} | SHORT, executor=client, log=True, record_every=50, progress=False)
    assert len(remote) == 12
    assert table_bytes(remote) == table_bytes(local)
    want = quadarc.simulate(scenarios.get("paper-simulation", payload=0.3, duration=2.5, event_time=1.0), record_every=50)
    assert logged.logs[0].log["state"].tobytes() == want.log["state"].tobytes()

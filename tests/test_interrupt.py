"""Ctrl-C reaches a long single flight and a long sweep; substeps and threads are bounded."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import quadarc
from quadarc import scenarios

SIMULATE = textwrap.dedent(
    """
    import sys
    import quadarc

    # 10^6 s of flight, 10^9 periods: minutes of work, far more than the parent waits.
    sc = quadarc.Scenario(duration=1e6)
    print("running", flush=True)
    try:
        quadarc.simulate(sc, log=False)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
        sys.exit(3)
    print("finished", flush=True)
    """
)


SWEEP = textwrap.dedent(
    """
    import sys
    import quadarc

    started = False

    def progress(done, total):
        global started
        if not started:
            started = True
            print("running", flush=True)

    try:
        # About a minute of flights on two cores: it cannot finish before the signal.
        quadarc.sweep("paper-simulation", {"payload": [0.1 + 1e-4 * i for i in range(10000)]},
                      threads=2, progress=progress)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
        sys.exit(3)
    print("finished", flush=True)
    """
)


def interrupted(code: str, wait: float = 0.0) -> None:
    """Run `code` in a child, send it SIGINT once it prints "running" (and `wait` s more), and
    check that it stopped with KeyboardInterrupt."""
    child = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    try:
        assert child.stdout.readline().strip() == "running"
        time.sleep(wait)
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60)
    finally:
        if child.poll() is None:
            child.kill()
    assert out.strip() == "interrupted", err
    assert child.returncode == 3


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child process")
def test_ctrl_c_stops_a_long_simulate():
    interrupted(SIMULATE, wait=0.5)  # inside the flight by then


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child process")
def test_ctrl_c_stops_a_long_sweep():
    interrupted(SWEEP)


def test_chunks_change_no_bit_of_a_flight():
    # 250 000 periods, more than two chunks of simulate's interruptible loop; a sweep flies the
    # same flight in slices of 1000 periods: the metrics agree to the bit, and so do the logs.
    sc = scenarios.get("paper-experiment", duration=250.0, seed=2)
    one = quadarc.simulate(sc, record_every=500, warn=False)
    row = quadarc.sweep([sc], log=True, record_every=500, progress=False)
    assert row.logs is not None
    assert one.metrics == row.logs[0].metrics
    for k, a in one.log.items():
        assert np.array_equal(a, row.logs[0].log[k], equal_nan=True), k


def test_substeps_and_threads_are_bounded_with_a_reason():
    assert quadarc._core.MAX_SUBSTEPS == 1024 and quadarc._core.MAX_THREADS == 256
    quadarc.Plant(quadarc.Vehicle.qball2(), substeps=1024)
    for n in (1025, 2**32 - 1):
        with pytest.raises(ValueError, match=r"substeps must lie in \[1, 1024\]"):
            quadarc.Plant(quadarc.Vehicle.qball2(), substeps=n)
    with pytest.raises(ValueError, match="substeps"):
        quadarc.simulate(quadarc.Scenario(duration=0.01, substeps=5000), log=False)
    for n in (257, 5000, 100_000):
        with pytest.raises(ValueError, match=r"threads must be an integer in \[1, 256\]"):
            quadarc.sweep("paper-simulation", {"seed": [0]}, threads=n)
        with pytest.raises(ValueError, match="threads must be at most 256"):
            quadarc._core.sweep([quadarc.Scenario(duration=0.01).to_spec()], threads=n)


def test_a_flight_of_absurdly_many_periods_is_refused():
    with pytest.raises(ValueError, match=r"duration / dt \(control periods\)"):
        quadarc.simulate(quadarc.Scenario(duration=10.0, dt=1e-300), log=False)
    # The sweep of the issue: a dt of 1e-300 once skipped the log check and grew without bound.
    with pytest.raises(ValueError, match=r"duration / dt \(control periods\)"):
        quadarc.sweep(quadarc.Scenario(duration=10.0, dt=1e-300), {"seed": [0]}, log=True)


LIMITED = textwrap.dedent(
    """
    import resource, sys
    import quadarc

    # 2 GiB of address space: the interpreter, numpy and the extension fit, a 4000 s log does not.
    resource.setrlimit(resource.RLIMIT_AS, (2 * 2**30, 2 * 2**30))
    for label, call in (
        ("simulate", lambda: quadarc.simulate(quadarc.Scenario(duration=4000.0), log=True)),
        ("sweep", lambda: quadarc.sweep(quadarc.Scenario(duration=100.0), {"seed": list(range(40))}, log=True)),
    ):
        try:
            call()
        except ValueError as e:
            print(label, "refused:", e, flush=True)
        else:
            print(label, "flew", flush=True)
    # What fits still flies under the same limit.
    r = quadarc.simulate(quadarc.Scenario(duration=2.0), log=True)
    print("small", len(r.t), flush=True)
    """
)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS and /proc are Linux's")
def test_logs_larger_than_the_address_space_limit_are_clean_errors():
    # 4000 s at 1 ms is 4·10⁶ samples of about 770 bytes: 3 GB; 40 flights of 100 s are 3 GB
    # together although each alone fits.
    out = subprocess.run([sys.executable, "-c", LIMITED], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0].startswith("simulate refused: duration, dt, record_every: a log of 4000001 samples would take"), lines
    assert "address-space" in lines[0]
    assert lines[1].startswith(
        "sweep refused: duration, dt, record_every: the logs of these 40 flights (4000040 samples) would take"), lines
    assert lines[2] == "small 2000"

"""Wall-clock of quadarc.sweep on this machine: the paper's 30 s simulation over a grid of
payload masses, on 1 thread and on every core, and the speed-up between them.

Run:  .venv/bin/python benches/sweep_bench.py [--flights 10000] [--single 1000] [--repeat 1]

``--single`` flights are flown on one thread and on all threads (the speed-up is measured on
the same flights); then ``--flights`` flights on all threads (the 10⁴-flight figure). Either
may be 0 to skip it. Each
timing includes building the scenarios and their spec dicts in Python and gathering the
metrics table.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

import quadarc


def timed(n: int, threads: int | None, repeat: int) -> tuple[float, quadarc.SweepResult]:
    grid = {"payload": list(np.linspace(0.0, 1.0, n))}
    times = []
    res = None
    for _ in range(repeat):
        t = time.perf_counter()
        res = quadarc.sweep("paper-simulation", grid, threads=threads, progress=False)
        times.append(time.perf_counter() - t)
    assert res is not None and len(res) == n and not res["diverged"].any()
    return statistics.median(times), res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--flights", type=int, default=10_000)
    ap.add_argument("--single", type=int, default=1_000)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--memory", type=int, default=0, metavar="N",
                    help="also fly N flights of 0.05 s and print the peak memory (bounded whatever N)")
    args = ap.parse_args()
    cores = os.cpu_count() or 1
    steps = 30_000
    if args.single:
        t1, r1 = timed(args.single, 1, args.repeat)
        tn, rn = timed(args.single, cores, args.repeat)
        assert r1.to_numpy().tobytes() == rn.to_numpy().tobytes(), "thread count changed the results"
        print(f"{args.single} flights of 30 s (paper-simulation, payload 0..1 kg):")
        print(f"  1 thread:   {t1:7.2f} s  {args.single / t1:7.1f} flights/s  {args.single * steps / t1 / 1e6:5.2f} M steps/s")
        print(f"  {cores} threads:  {tn:7.2f} s  {args.single / tn:7.1f} flights/s  {args.single * steps / tn / 1e6:5.2f} M steps/s")
        print(f"  speed-up on {cores} cores: {t1 / tn:.2f}x (same bits)")
    if args.flights:
        tf, _ = timed(args.flights, cores, 1)
        print(f"{args.flights} flights of 30 s on {cores} threads: {tf:.1f} s "
              f"({args.flights / tf:.1f} flights/s, {args.flights * steps / tf / 1e6:.2f} M steps/s)")
    if args.memory:
        memory(args.memory)


def memory(n: int) -> None:
    import resource

    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    t = time.perf_counter()
    grid = {"payload": list(np.linspace(0.0, 1.0, n)), "duration": [0.05], "event_time": [0.02]}
    res = quadarc.sweep("paper-simulation", grid, progress=False)
    dt = time.perf_counter() - t
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"{len(res)} flights of 0.05 s ({len(res.columns)} columns) in {dt:.1f} s: "
          f"peak RSS {peak:.0f} MiB (before the sweep {before:.0f} MiB)")


if __name__ == "__main__":
    main()

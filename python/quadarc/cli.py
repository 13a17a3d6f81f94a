"""The ``quadarc`` command line.

    quadarc reproduce [--out DIR]     the paper's simulation into figures and a metrics table
    quadarc run SCENARIO [options]    fly one built-in scenario and write its result
    quadarc list                      the built-in scenarios
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Sequence

from quadarc import scenarios
from quadarc.report import to_markdown, write_tables
from quadarc.result import FlightResult
from quadarc.simulate import simulate


def _progress(i: int, n: int, label: str, t0: float) -> None:
    width = 24
    done = int(width * i / n)
    bar = "#" * done + "-" * (width - done)
    sys.stderr.write(f"\r[{bar}] {i}/{n} {label:<40.40} {time.perf_counter() - t0:6.1f} s")
    if i == n:
        sys.stderr.write("\n")
    sys.stderr.flush()


def cmd_reproduce(args: argparse.Namespace) -> int:
    from quadarc import plotting

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    flights = {
        "ARC (Table I)": scenarios.get("paper-simulation"),
        "ARC, adaptation off (Γ = 0)": scenarios.get("paper-simulation-no-adaptation"),
    }
    results: dict[str, FlightResult] = {}
    t0 = time.perf_counter()
    for i, (label, sc) in enumerate(flights.items()):
        _progress(i, len(flights), label, t0)
        results[label] = simulate(sc)
    _progress(len(flights), len(flights), "done", t0)
    written = [
        plotting.paper_figure_altitude(
            results, out / "fig4_paper_simulation_altitude.png",
            "Paper simulation (Fig. 4): 1 m step, +0.4 kg at 15 s, ideal sensing"),
        plotting.paper_figure_theta(
            {k: v for k, v in results.items() if "off" not in k}, out / "fig5_paper_simulation_theta1.png",
            r"Paper simulation (Fig. 5): adaptation of $\theta_1$"),
    ]
    written += write_tables(results, out / "paper_simulation_metrics")
    for label, r in results.items():
        slug = "arc" if "off" not in label else "arc_no_adaptation"
        written.append(r.save(out / "runs" / f"paper_simulation_{slug}"))
    print(to_markdown(results))
    print("wrote:")
    for p in written:
        print(f"  {p}")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    overrides = {}
    if args.payload is not None:
        overrides["payload"] = args.payload
    sc = scenarios.get(args.scenario, **overrides)
    r = simulate(sc)
    out = Path(args.out)
    stem = out / sc.name
    paths = [r.save(stem), *write_tables({sc.name: r}, out / f"{sc.name}_metrics")]
    fig = r.plot("overview")
    fig.savefig(out / f"{sc.name}.png", dpi=120)
    paths.append(out / f"{sc.name}.png")
    print(to_markdown({sc.name: r}))
    print("wrote:")
    for p in paths:
        print(f"  {p}")
    return 0


def cmd_list(args: argparse.Namespace) -> int:
    for n in scenarios.names():
        print(f"{n:36} {scenarios.get(n).description}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="quadarc", description="Adaptive robust control of payload-carrying quadrotors.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    r = sub.add_parser("reproduce", help="fly the paper's scenarios and write figures and a metrics table")
    r.add_argument("--out", default="out", help="output directory (default: out)")
    r.set_defaults(func=cmd_reproduce)
    run = sub.add_parser("run", help="fly one built-in scenario (see 'quadarc list')")
    run.add_argument("scenario", help="a built-in scenario name")
    run.add_argument("--payload", type=float, help="payload mass in kg")
    run.add_argument("--out", default="out", help="output directory (default: out)")
    run.set_defaults(func=cmd_run)
    ls = sub.add_parser("list", help="list the built-in scenarios")
    ls.set_defaults(func=cmd_list)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (ValueError, TypeError) as e:
        print(f"quadarc: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""Metrics tables: the numbers the Rust core computed, formatted as Markdown, CSV and JSON."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

from quadarc._files import write_text
from quadarc._json import to_json
from quadarc.outcome import describe
from quadarc.result import FlightResult

__all__ = ["COLUMNS", "EXPERIMENT_COLUMNS", "event_metric", "markdown_table", "metrics_rows", "to_markdown", "to_csv",
           "write_tables"]

#: Columns of the paper-simulation table: (title, function of the metrics dict); times are
#: seconds after the (first) event.
COLUMNS: Sequence[tuple[str, Any]] = (
    ("outcome", describe),
    ("max dip after event (m)", lambda m: event_metric(m, 0, "max_drop")),
    ("dip at (s after)", lambda m: event_metric(m, 0, "t_max_drop")),
    ("max rise after event (m)", lambda m: event_metric(m, 0, "max_rise")),
    ("recovery to ±2 cm (s)", lambda m: event_metric(m, 0, "recovery_time")),
    ("θ̂1 within 2 % (s)", lambda m: event_metric(m, 0, "theta1_settle_time")),
    ("z error at end of window (m)", lambda m: event_metric(m, 0, "z_error_end")),
    ("max |z−z_d| before event (m)", lambda m: m["max_abs_z_error_before_events"]),
    ("RMS z error (m)", lambda m: m["rms_error"]["z"]),
    ("RMS x error (m)", lambda m: m["rms_error"]["x"]),
    ("rotor saturation (s)", lambda m: m["saturation_time"]),
    ("max rotor command", lambda m: m["max_command"]),
)


#: Columns of the experiment table: event 0 is the lift-off, event 1 the release.
EXPERIMENT_COLUMNS: Sequence[tuple[str, Any]] = (
    ("outcome", describe),
    ("largest z drop at lift-off (m)", lambda m: event_metric(m, 0, "max_drop")),
    ("largest upward drift at release (m)", lambda m: event_metric(m, 1, "max_rise")),
    ("lift-off recovery to ±2 cm (s)", lambda m: event_metric(m, 0, "recovery_time")),
    ("release recovery to ±2 cm (s)", lambda m: event_metric(m, 1, "recovery_time")),
    ("largest xy drift after lift-off (m)", lambda m: event_metric(m, 0, "max_xy_drift")),
    ("x overshoot (m)", lambda m: m["overshoot"]["x"]),
    ("x steady-state error (m)", lambda m: m["steady_error"]["x"]),
    ("RMS x error (m)", lambda m: m["rms_error"]["x"]),
    ("RMS y error (m)", lambda m: m["rms_error"]["y"]),
    ("RMS z error (m)", lambda m: m["rms_error"]["z"]),
    ("rotor saturation (s)", lambda m: m["saturation_time"]),
    ("RMS command rate (1/s)", lambda m: m["command_rate_rms"]),
    ("max tilt (rad)", lambda m: m["max_tilt"]),
)


def event_metric(m: Mapping[str, Any], i: int, key: str) -> float:
    """Metric ``key`` of the flight's ``i``-th event (metrics dict ``m``), NaN without one."""
    evs = m.get("events", [])
    return evs[i][key] if i < len(evs) else math.nan


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        if math.isinf(v):
            return "never"
        if math.isnan(v):
            return "–"
        if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e4):
            return f"{v:.3e}"
        return f"{v:.4f}"
    return str(v)


Columns = Sequence[tuple[str, Any]]


def metrics_rows(results: Mapping[str, FlightResult], columns: Columns = COLUMNS) -> list[list[Any]]:
    """One row per flight: label, then each column's value."""
    return [[label] + [f(r.metrics) for _, f in columns] for label, r in results.items()]


def markdown_table(head: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """A Markdown table of formatted values."""
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        lines.append("| " + " | ".join(_fmt(v) for v in row) + " |")
    return "\n".join(lines) + "\n"


def to_markdown(results: Mapping[str, FlightResult], columns: Columns = COLUMNS) -> str:
    return markdown_table(["flight"] + [c for c, _ in columns], metrics_rows(results, columns))


def to_csv(results: Mapping[str, FlightResult], columns: Columns = COLUMNS) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["flight"] + [c for c, _ in columns])
    for row in metrics_rows(results, columns):
        w.writerow(row)
    return buf.getvalue()


def write_tables(results: Mapping[str, FlightResult], stem: Path, columns: Columns = COLUMNS) -> list[Path]:
    """Write stem.md, stem.csv and stem.json (the full metrics of every flight), each
    atomically; the suffixes are appended (``hop.v2_metrics`` -> ``hop.v2_metrics.json``)."""
    stem.parent.mkdir(parents=True, exist_ok=True)
    md, cs, js = (stem.with_name(stem.name + s) for s in (".md", ".csv", ".json"))
    write_text(md, to_markdown(results, columns))
    write_text(cs, to_csv(results, columns))
    write_text(js, json.dumps({k: to_json(r.metrics) for k, r in results.items()}, indent=2, sort_keys=True))
    return [md, cs, js]

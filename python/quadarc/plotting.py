"""Figures with matplotlib, imported only when a plot is asked for (kept apart from the
numerics so that ``import quadarc`` never needs matplotlib).

The figures read a flight through the ``Flight`` protocol (what quadarc.FlightResult offers),
so this module imports nothing of the package and quadarc.result can import it."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Protocol

import numpy as np

from quadarc.outcome import describe, failed

__all__ = ["Flight", "plot_result", "paper_figure_altitude", "paper_figure_theta"]


class Flight(Protocol):
    """One flight's logs and metrics as the figures read them (quadarc.FlightResult)."""

    metrics: dict[str, Any]
    info: dict[str, Any]

    @property
    def t(self) -> np.ndarray: ...

    @property
    def w(self) -> np.ndarray: ...

    @property
    def theta_hat(self) -> np.ndarray: ...

    @property
    def theta_true(self) -> np.ndarray: ...

    def series(self, name: str) -> np.ndarray: ...


def _plt() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("plotting needs matplotlib: pip install 'quadarc[plot]'") from e
    return plt


def _event_times(r: Flight) -> list[float]:
    return [e["time"] for e in r.metrics.get("events", [])]


def _label(label: str, r: Flight) -> str:
    """The legend label, marked with the outcome when the flight failed."""
    return f"{label} [FAILED: {describe(r.metrics)}]" if failed(r.metrics) else label


def _mark_outcome(ax: Any, r: Flight, y: Any) -> None:
    """A cross where a failed flight's outcome was decided (y: the plotted series)."""
    if not failed(r.metrics) or len(r.t) == 0:
        return
    k = min(int(np.searchsorted(r.t, r.metrics["outcome_time"])), len(r.t) - 1)
    ax.plot([r.t[k]], [np.asarray(y)[k]], "rx", ms=9, mew=2, zorder=5)


def _mark_events(ax: Any, r: Flight) -> None:
    for t in _event_times(r):
        ax.axvline(t, color="0.6", lw=0.8, ls=":", zorder=0)


def plot_result(r: Flight, kind: str = "altitude", ax: Any = None) -> Any:
    """One quick figure of one flight."""
    plt = _plt()
    kinds = ("altitude", "theta", "x", "overview")
    if kind not in kinds:
        raise ValueError(f"kind must be one of {kinds}, got {kind!r}")
    if kind == "overview":
        fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
        for a, k in zip(axes[:3], ("altitude", "x", "theta")):
            plot_result(r, k, a)
        axes[3].plot(r.t, r.w)
        axes[3].set_ylabel("rotor command w (PWM)")
        axes[3].set_xlabel("time (s)")
        axes[3].legend([f"w{i}" for i in range(1, 5)], ncol=4, fontsize="small")
        fig.tight_layout()
        return fig
    if ax is None:
        fig, ax = plt.subplots(figsize=(8, 3.5))
    else:
        fig = ax.figure
    t = r.t
    if kind == "altitude":
        ax.plot(t, r.series("z_ref"), "k--", lw=1, label="reference $z_d$ (filtered)")
        ax.plot(t, r.series("z"), lw=1.5, label=_label(f"z ({r.info.get('controller', '')})", r))
        _mark_outcome(ax, r, r.series("z"))
        ax.set_ylabel("altitude z (m)")
    elif kind == "x":
        ax.plot(t, r.series("x_ref"), "k--", lw=1, label="reference $x_d$ (filtered)")
        ax.plot(t, r.series("x"), lw=1.5, label="x")
        ax.set_ylabel("x (m)")
    else:
        ax.plot(t, r.theta_true[:, 0], "k--", lw=1, label=r"true $\theta_1 = c_T/M$")
        ax.plot(t, r.theta_hat[:, 0], lw=1.5, label=r"estimate $\hat\theta_1$")
        ax.set_ylabel(r"$\theta_1$ (N/(kg·w²))")
    _mark_events(ax, r)
    ax.set_xlabel("time (s)")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return fig


def paper_figure_altitude(results: Mapping[str, Flight], path: Path, title: str) -> Path:
    """Fig. 4 of the paper: z and its reference, with a close-up of the payload event."""
    plt = _plt()
    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [2, 1]})
    first = next(iter(results.values()))
    for a in (ax, zoom):
        a.plot(first.t, first.series("z_ref"), "k--", lw=1, label="reference $z_d$ (8th-order filter)")
        for label, r in results.items():
            a.plot(r.t, r.series("z"), lw=1.4, label=_label(label, r))
            _mark_outcome(a, r, r.series("z"))
        _mark_events(a, first)
        a.grid(alpha=0.3)
        a.set_xlabel("time (s)")
    ax.set_ylabel("altitude z (m)")
    ax.set_title(title)
    ev = _event_times(first)
    if ev:
        t0 = ev[0]
        zoom.set_xlim(t0 - 1.0, t0 + 6.0)
        z_all = np.concatenate([r.series("z")[(r.t > t0 - 1) & (r.t < t0 + 6)] for r in results.values()])
        zoom.set_ylim(z_all.min() - 0.03, z_all.max() + 0.03)
        zoom.set_title(f"payload attached at t = {t0:g} s")
    ax.legend(loc="lower right", fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def paper_figure_theta(results: Mapping[str, Flight], path: Path, title: str) -> Path:
    """Fig. 5 of the paper: the estimate θ̂1 against the true cT/M."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4))
    first = next(iter(results.values()))
    ax.plot(first.t, first.theta_true[:, 0], "k--", lw=1, label=r"true $\theta_1 = c_T/M$")
    for label, r in results.items():
        ax.plot(r.t, r.theta_hat[:, 0], lw=1.4, label=_label(rf"$\hat\theta_1$, {label}", r))
    _mark_events(ax, first)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(r"$\theta_1$ (N per kg per unit $w^2$)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def experiment_figure(results: Mapping[str, Flight], channel: str, path: Path, title: str) -> Path:
    """Figs 6 and 8 of the paper: z or x of several controllers on one flight, with the filtered
    reference; lift-off and release marked."""
    plt = _plt()
    if channel not in ("z", "x"):
        raise ValueError(f"channel must be 'z' or 'x', got {channel!r}")
    fig, ax = plt.subplots(figsize=(9, 4))
    first = next(iter(results.values()))
    ax.plot(first.t, first.series(f"{channel}_ref"), "k--", lw=1, label=f"reference ${channel}_d$ (8th-order filter)")
    for label, r in results.items():
        ax.plot(r.t, r.series(channel), lw=1.3, label=_label(label, r))
        _mark_outcome(ax, r, r.series(channel))
    names = ["lift-off", "release"]
    for i, t in enumerate(_event_times(first)):
        ax.axvline(t, color="0.5", lw=0.8, ls=":")
        ax.text(t, ax.get_ylim()[1], f" {names[i] if i < 2 else 'event'}", va="top", fontsize="small", color="0.3")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"{channel} (m)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def sensitivity_figure(factors: Any, pid: Mapping[str, Any], arc: Mapping[str, float], path: Path, title: str,
                       pid_failed: Any = None) -> Path:
    """Drifts of the PID against its altitude-bandwidth factor, with ARC's as lines; flights
    whose outcome was not ok (``pid_failed``, one bool per factor) are crossed out."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4))
    bad = np.asarray(pid_failed if pid_failed is not None else [False] * len(factors), dtype=bool)
    for key, label, colour in (("lift", "z drop at lift-off", "C0"), ("release", "upward drift at release", "C1")):
        ax.plot(factors, pid[key], "o-", color=colour, label=f"PID: {label}")
        ax.axhline(arc[key], color=colour, ls="--", label=f"ARC: {label}")
        if bad.any():
            ax.plot(np.asarray(factors)[bad], np.asarray(pid[key])[bad], "rx", ms=10, mew=2,
                    label="flight failed (outcome not ok)" if key == "lift" else None)
    ax.set_xlabel("PID altitude bandwidth / tuned value")
    ax.set_ylabel("drift (m)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def noise_study_figure(curves: Mapping[tuple[float, str], Mapping[str, Any]], path: Path, title: str) -> Path:
    """The noise study: per latency, the fraction of flights whose outcome is ok and the upward
    drift at the release (median, interquartile range as a band) against the mocap noise."""
    plt = _plt()
    latencies = sorted({lat for lat, _ in curves})
    labels = list(dict.fromkeys(label for _, label in curves))
    fig, axes = plt.subplots(2, len(latencies), figsize=(5 * len(latencies), 6.5), sharex=True, squeeze=False)
    for j, lat in enumerate(latencies):
        top, bottom = axes[0][j], axes[1][j]
        for (la, label), c in curves.items():
            if la != lat:
                continue
            colour = f"C{labels.index(label)}"
            top.plot(c["noise"], c["ok"], "o-", color=colour, label=label)
            bottom.plot(c["noise"], c["median"], "o-", color=colour, label=label)
            bottom.fill_between(c["noise"], c["q1"], c["q3"], color=colour, alpha=0.2)
        top.set_title(f"latency {lat * 1e3:g} ms")
        top.set_ylabel("flights ok")
        top.set_ylim(-0.05, 1.05)
        bottom.set_ylabel("release drift (cm), ok flights")
        bottom.set_xlabel("mocap position noise, 1σ (mm)")
        bottom.set_xscale("symlog", linthresh=0.2)
        for ax in (top, bottom):
            ax.grid(alpha=0.3)
        top.legend(fontsize="small")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path

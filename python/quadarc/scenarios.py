"""Ready scenarios by name. ``get(name, **overrides)`` builds one; ``names()`` lists them."""

from __future__ import annotations

from typing import Any, Callable

from quadarc.scenario import At, AttachPayload, Channel, Event, Scenario, Step

__all__ = ["get", "names", "paper_simulation"]


def paper_simulation(
    *,
    payload: float = 0.4,
    event_time: float = 15.0,
    duration: float = 30.0,
    adaptation: bool = True,
    **params: Any,
) -> Scenario:
    """The paper's simulation (Section III-C, Figs 4-5).

    A 1 m altitude step at t = 1 s through the 8th-order prefilter; a ``payload`` kg point mass
    at the centre of mass attached at ``event_time`` s, the controller not told; ideal
    measurements; ``duration`` s in all. ``adaptation=False`` sets every Γ to 0.
    ``params`` override controller parameters (e.g. ``k2=3``).
    """
    ctrl = dict(params)
    if not adaptation:
        ctrl.update(gamma1=0.0, gamma2=0.0, gamma3=0.0, gamma4=0.0)
    return Scenario(
        name="paper-simulation" if adaptation else "paper-simulation-no-adaptation",
        description=(
            f"1 m altitude step at 1 s; +{payload} kg at the centre of mass at {event_time} s, "
            f"unknown to the controller; ideal sensing; adaptation {'on' if adaptation else 'off'}"
        ),
        duration=duration,
        z=Channel(0.0, (Step(1.0, 1.0),)),
        events=(Event(At(event_time), AttachPayload(payload)),),
        controller_params=ctrl,
    )


_REGISTRY: dict[str, Callable[..., Scenario]] = {
    "paper-simulation": paper_simulation,
    "paper-simulation-no-adaptation": lambda **kw: paper_simulation(adaptation=False, **kw),
}


def names() -> list[str]:
    """Names of the built-in scenarios."""
    return sorted(_REGISTRY)


def get(name: str, **overrides: Any) -> Scenario:
    """The built-in scenario ``name``; keyword arguments go to its builder."""
    try:
        builder = _REGISTRY[name]
    except KeyError:
        raise ValueError(f"unknown scenario {name!r}; built-in scenarios: {', '.join(names())}") from None
    return builder(**overrides)

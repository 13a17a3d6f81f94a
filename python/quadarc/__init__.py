"""quadarc: adaptive robust control of payload-carrying quadrotors.

The numerics live in Rust (crates/arc-core); this package is the user's face. State vectors use
the layout ``[x, y, z, vx, vy, vz, phi, theta, psi, p, q, r]`` (m, m/s, rad, rad/s; z up,
Z-X-Y Euler angles, body rates). Rotor commands ``w`` are normalised rotor speeds (PWM) in
[0, 1]. See docs/derivation.md for the model.
"""

from quadarc._core import (
    ParameterError,
    Payload,
    Plant,
    ShapeError,
    Vehicle,
    __version__,
    hover_command,
    to_paper_state,
)

#: Names of the plant state components, in order.
STATE_NAMES = ("x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r")

__all__ = [
    "STATE_NAMES",
    "ParameterError",
    "Payload",
    "Plant",
    "ShapeError",
    "Vehicle",
    "__version__",
    "hover_command",
    "to_paper_state",
]

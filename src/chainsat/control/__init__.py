"""Control of the chain: state space and controllability, LQR hold, optimal maneuvers, estimates.

The paper's two uses (Sec. I and VII): an initial estimate of control requirements in power
and energy, and optimal large-angle maneuvers with gravity torques included, using a torque on
the main body (G_E^0, reaction wheels or jets) and servo torques at the hinges (G_H^(n-1,n)).
"""

from .lqr import HoldResult, LQRDesign, hold, lqr, static_hold_torque
from .statespace import (
    Controllability,
    controllability,
    default_actuators,
    input_names,
    resolve_actuators,
    to_statespace,
)

__all__ = [
    "Controllability",
    "HoldResult",
    "LQRDesign",
    "controllability",
    "default_actuators",
    "hold",
    "input_names",
    "lqr",
    "resolve_actuators",
    "static_hold_torque",
    "to_statespace",
]

"""Control of the chain: state space and controllability, LQR hold, optimal maneuvers, estimates.

The paper's two uses (Sec. I and VII): an initial estimate of control requirements in power
and energy (:func:`estimate`), and optimal large-angle maneuvers with gravity torques included
(:func:`maneuver`), using a torque on the main body (G_E^0, reaction wheels or jets) and servo
torques at the hinges (G_H^(n-1,n)); in three dimensions the same transcription runs on the
articulated-body kernel evaluated on CasADi symbols (:func:`maneuver_spatial`). See
``docs/control.md``.
"""

from .estimate import Estimate, estimate
from .gramian import LinearSlew, gramian, min_energy_slew
from .lqr import HoldResult, LQRDesign, hold, lqr, static_hold_torque
from .maneuver import (
    ManeuverError,
    PlanarManeuverResult,
    Replay,
    SpatialManeuverResult,
    SpatialReplay,
    maneuver,
    maneuver_spatial,
)
from .maneuver_result import ManeuverReplay, ManeuverResult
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
    "Estimate",
    "HoldResult",
    "LQRDesign",
    "LinearSlew",
    "ManeuverError",
    "ManeuverReplay",
    "ManeuverResult",
    "PlanarManeuverResult",
    "Replay",
    "SpatialManeuverResult",
    "SpatialReplay",
    "controllability",
    "default_actuators",
    "estimate",
    "gramian",
    "hold",
    "input_names",
    "lqr",
    "maneuver",
    "maneuver_spatial",
    "min_energy_slew",
    "resolve_actuators",
    "static_hold_torque",
    "to_statespace",
]

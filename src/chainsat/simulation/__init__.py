"""Time simulation of the chain: :func:`simulate` and :class:`SimulationResult`.

See ``docs/simulation.md`` for the four models side by side, the inputs, the outputs and the
hinge loads. Every run returns a :class:`SimulationResult`: a :class:`PlanarSimulationResult`
(the paper's variables) or a :class:`SpatialSimulationResult`.
"""

from .base import SimulationResult
from .integrate import MODELS, initial_state, simulate
from .options import Inputs, OutputTimes, Solver
from .result import PlanarSimulationResult


def __getattr__(name: str):
    if name == "SpatialSimulationResult":  # lazy: it loads the compiled three-dimensional model
        from .spatial_result import SpatialSimulationResult

        return SpatialSimulationResult
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
           "MODELS",
           "Inputs",
           "OutputTimes",
           "PlanarSimulationResult",
           "SimulationResult",
           "Solver",
           "SpatialSimulationResult",
           "initial_state",
           "simulate",
]

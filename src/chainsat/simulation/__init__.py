"""Time simulation of the chain (issue 3): :func:`simulate` and :class:`SimulationResult`.

See ``docs/simulation.md`` for the four models side by side, the inputs, the outputs and the
hinge loads.
"""

from .integrate import MODELS, initial_state, simulate
from .options import Inputs, OutputTimes, Solver
from .result import SimulationResult

__all__ = ["MODELS", "Inputs", "OutputTimes", "SimulationResult", "Solver", "initial_state",
           "simulate"]

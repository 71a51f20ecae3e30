"""Time simulation of the chain: :func:`simulate` and :class:`SimulationResult`.

See ``docs/simulation.md`` for the four models side by side, the inputs, the outputs and the
hinge loads. Every run returns a :class:`SimulationResult`: a :class:`PlanarSimulationResult`
(the paper's variables) or a :class:`SpatialSimulationResult`.
"""

import importlib

# name -> submodule: loaded on first use, so that the option objects (``options``) and the
# command line's parsers do not import SciPy
_LAZY = {
    "SimulationResult": "base", "MODELS": "integrate", "initial_state": "integrate",
    "simulate": "integrate", "Inputs": "options", "OutputTimes": "options",
    "Solver": "options", "PlanarSimulationResult": "result",
    "SpatialSimulationResult": "spatial_result",  # it loads the compiled 3-D model
}


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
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

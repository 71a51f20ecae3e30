"""chainsat: attitude dynamics of a chain of rigid bodies in a circular orbit.

Quick start::

    import chainsat
    sc = chainsat.load("examples/table1.toml")
    lin = chainsat.linearize(sc)
    print(lin.modes().to_pandas())
"""

from .errors import (
    ChainsatWarning,
    ModelError,
    NonEquilibriumWarning,
    NonPhysicalInertiaWarning,
    NonPlanarWarning,
    SimulationError,
    UnstableConfigurationWarning,
)
from .io.model_file import dumps, load, loads, save
from .linear import LinearModel, equilibrium, linearize
from .modal import ModalResult, modes
from .model import Body, Hinge, InitialState, Orbit, Spacecraft
from .planets import EARTH, Planet
from .simulation import SimulationResult, simulate
from .sweep import sweep

__version__ = "0.1.0"

# Control pulls in python-control and CasADi (~1.5 s): loaded on first use.
_LAZY = {name: "control" for name in
         ("controllability", "estimate", "hold", "lqr", "maneuver", "to_statespace")}


def __getattr__(name: str):
    import importlib

    if name == "control":
        return importlib.import_module(".control", __name__)
    if name in _LAZY:
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = [
    "EARTH",
    "Body",
    "ChainsatWarning",
    "Hinge",
    "InitialState",
    "LinearModel",
    "ModalResult",
    "ModelError",
    "NonEquilibriumWarning",
    "NonPhysicalInertiaWarning",
    "NonPlanarWarning",
    "Orbit",
    "Planet",
    "SimulationError",
    "SimulationResult",
    "Spacecraft",
    "UnstableConfigurationWarning",
    "control",
    "controllability",
    "dumps",
    "equilibrium",
    "estimate",
    "hold",
    "linearize",
    "load",
    "loads",
    "lqr",
    "maneuver",
    "modes",
    "save",
    "simulate",
    "sweep",
    "to_statespace",
]

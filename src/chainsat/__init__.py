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

__version__ = "0.1.0"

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
    "dumps",
    "equilibrium",
    "linearize",
    "load",
    "loads",
    "modes",
    "save",
    "simulate",
]

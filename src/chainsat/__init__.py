"""chainsat: attitude dynamics of hinged rigid bodies (chains and trees) in orbit.

Quick start::

    import chainsat
    sc = chainsat.load("examples/table1.toml")
    lin = chainsat.linearize(sc)
    print(lin.modes().to_pandas())
"""

from . import _providers  # noqa: F401 (the view, modes... of low-level objects)
from ._version import __version__ as __version__
from .errors import (
    ChainsatWarning,
    ModelError,
    NonEquilibriumWarning,
    NonPhysicalInertiaWarning,
    NonPlanarWarning,
    SimulationError,
    UnstableConfigurationWarning,
)

# Everything else (numpy, scipy, xarray, python-control, CasADi, numba, Dask) loads on first
# use, so `import chainsat` and the CLI start fast: name -> submodule that defines it.
_LAZY = {
    **{name: "model" for name in
       ("Body", "Environment", "Hinge", "InitialState", "Orbit", "Spacecraft",
        "SpatialInitialState", "Surface")},
    "EARTH": "planets", "Planet": "planets",
    "dumps": "io.model_file", "load": "io.model_file", "loads": "io.model_file",
    "save": "io.model_file",
    "LinearModel": "linear", "equilibrium": "linear", "linearize": "linear",
    "ModalResult": "modal", "modes": "modal",
    "DisturbanceBudget": "disturbances",
    "SimulationResult": "simulation", "simulate": "simulation",
    "PlanarSimulationResult": "simulation", "SpatialSimulationResult": "simulation",
    "Dynamics": "dynamics.system", "dynamics_of": "dynamics.system",
    "Inputs": "simulation.options", "OutputTimes": "simulation.options",
    "Solver": "simulation.options",
    "EnvironmentSamples": "environment", "environment_samples": "environment",
    **{name: "control" for name in
       ("controllability", "estimate", "hold", "lqr", "maneuver", "to_statespace")},
}
# ``disturbances``, ``floquet`` and ``sweep`` are modules that are also called as their
# functions: chainsat.floquet(sc), chainsat.sweep(...), chainsat.disturbances(sc)
_SUBMODULES = ("batch", "control", "disturbances", "environment", "examples", "fast",
               "floquet", "plotting", "sweep")


def __getattr__(name: str):
    import importlib

    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value  # later look-ups skip this function
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


__all__ = [
    "EARTH",
    "Body",
    "ChainsatWarning",
    "DisturbanceBudget",
    "Dynamics",
    "Environment",
    "EnvironmentSamples",
    "Hinge",
    "InitialState",
    "Inputs",
    "LinearModel",
    "ModalResult",
    "ModelError",
    "NonEquilibriumWarning",
    "NonPhysicalInertiaWarning",
    "NonPlanarWarning",
    "Orbit",
    "OutputTimes",
    "PlanarSimulationResult",
    "Planet",
    "SimulationError",
    "SimulationResult",
    "Solver",
    "Spacecraft",
    "SpatialInitialState",
    "SpatialSimulationResult",
    "Surface",
    "UnstableConfigurationWarning",
    "control",
    "controllability",
    "disturbances",
    "dumps",
    "dynamics_of",
    "environment",
    "environment_samples",
    "equilibrium",
    "estimate",
    "examples",
    "floquet",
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

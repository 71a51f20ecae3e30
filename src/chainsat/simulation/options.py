"""The settings of a simulation as small option objects, shared by the planar and the
three-dimensional runs: :class:`Solver` (how to integrate), :class:`OutputTimes` (how long and
where to sample) and :class:`Inputs` (applied torques). The initial state is the model's own
:class:`~chainsat.model.InitialState` or :class:`~chainsat.model.SpatialInitialState` (or a
state vector in the layout of :mod:`chainsat.dynamics.coordinates`).

They are frozen dataclasses that check their fields once, when built, so a run can be
described, compared and reused without repeating a long keyword list; :func:`chainsat.simulate`
and :func:`chainsat.simulation.spatial.simulate_spatial` take them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ModelError, available_memory
from ..model import Spacecraft

#: The SciPy solvers a :class:`Solver` may name (DOP853 also runs compiled).
METHOD_NAMES: tuple[str, ...] = ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA")
BACKEND_NAMES: tuple[str, ...] = ("auto", "scipy", "compiled")
FORMULATION_NAMES: tuple[str, ...] = ("auto", "recursive", "dense")
#: Most output samples one simulation returns.
MAX_SAMPLES = 1e8


@dataclass(frozen=True)
class Solver:
    """ODE solver settings.

    Attributes
    ----------
    method : str
        A SciPy solver name: ``DOP853`` (default), ``RK45``, ``RK23``, ``Radau``, ``BDF`` or
        ``LSODA``.
    rtol, atol : float
        Relative and absolute tolerances; ``atol`` applies to angles and quaternion components
        (rad) and to rates in rad per radian of orbit (so ``atol * Omega`` in rad/s).
    max_steps : int
        Step budget; exceeding it ends the run as a failure with the partial result.
    backend : {"auto", "scipy", "compiled"}
        ``compiled`` runs the whole DOP853 loop in numba (:mod:`chainsat.fast`; constant
        torques; on an eccentric orbit or in the inverse-square field the three-dimensional
        run carries the true anomaly as one more state); ``scipy`` steps SciPy's solver;
        ``auto`` picks ``compiled`` where it applies
        (:func:`chainsat.simulation.integrate.choose_backend`).
    max_step : float
        Largest solver step, s (planar runs with the SciPy backend; a finite value selects it).
    formulation : {"auto", "recursive", "dense"}
        The planar compiled backend's right-hand side: O(N) articulated-body recursion, O(N^2)
        coefficient form, or by size (:data:`chainsat.fast.DENSE_MAX_BODIES`).
    """

    method: str = "DOP853"
    rtol: float = 1e-10
    atol: float = 1e-12
    max_steps: int = 10_000_000
    backend: str = "auto"
    max_step: float = math.inf
    formulation: str = "auto"

    def __post_init__(self) -> None:
        if self.method not in METHOD_NAMES:
            raise ModelError("method", self.method, f"must be one of {', '.join(METHOD_NAMES)}")
        if self.backend not in BACKEND_NAMES:
            raise ModelError("backend", self.backend,
                             f"must be one of {', '.join(BACKEND_NAMES)}")
        if self.formulation not in FORMULATION_NAMES:
            raise ModelError("formulation", self.formulation,
                             f"must be one of {', '.join(FORMULATION_NAMES)}")
        if self.backend == "compiled" and self.method != "DOP853":
            raise ModelError("method", self.method, "the compiled backend integrates with "
                             "DOP853 only; use --backend scipy (backend='scipy') for other "
                             "methods")
        for name in ("rtol", "atol"):
            value = getattr(self, name)
            if isinstance(value, bool) or not (isinstance(value, int | float)
                                               and math.isfinite(value) and value > 0):
                raise ModelError(name, value, "must be a finite number > 0")
        if isinstance(self.max_steps, bool) or not (
                isinstance(self.max_steps, int | np.integer) and self.max_steps >= 1):
            raise ModelError("max_steps", self.max_steps, "must be an integer >= 1")
        if not (isinstance(self.max_step, int | float) and self.max_step > 0):
            raise ModelError("max_step", self.max_step, "must be > 0 s")


@dataclass(frozen=True)
class OutputTimes:
    """Duration and output sampling: ``orbits`` long at ``samples_per_orbit`` (uniform in
    time), or the explicit times ``t`` (s, increasing, >= 0; the run goes from 0 to ``t[-1]``
    and ``orbits`` is then ignored)."""

    orbits: float = 10.0
    samples_per_orbit: int = 200
    t: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if self.t is not None and not isinstance(self.t, tuple):
            try:
                grid = tuple(float(x) for x in np.ravel(np.asarray(self.t, dtype=float)))
            except (TypeError, ValueError):
                raise ModelError("t", self.t, "must be an array of times in s") from None
            object.__setattr__(self, "t", grid)

    def grid(self, sc: Spacecraft) -> np.ndarray:
        """The output times for ``sc``, s (checked: a ModelError names the bad field)."""
        return time_grid(sc, self.orbits, self.samples_per_orbit, self.t)


TorqueLike = None | np.ndarray | Sequence[float] | Callable[..., Any]


@dataclass(frozen=True)
class Inputs:
    """Applied torques, N m, besides the hinge springs and dampers.

    Attributes
    ----------
    body_torque, hinge_torque : None, constants, or callables
        Planar chain: (n,) constants, ``f(t)`` or feedback ``f(t, phi, dphi)`` (relative
        angles in rad, rates in rad/s) per body, and per hinge O_1..O_N (N values, or n with
        entry 0 zero); see :mod:`chainsat.simulation.inputs`. Three-dimensional model: (n, 3)
        body components per body and one value per hinge degree of freedom, constants or
        ``f(t, y)`` of the state y.
    """

    body_torque: TorqueLike = None
    hinge_torque: TorqueLike = None


def time_grid(sc: Spacecraft, orbits: float, samples_per_orbit: int,
              t: Sequence[float] | np.ndarray | None) -> np.ndarray:
    """Output times, s: ``t`` checked, or ``orbits`` at ``samples_per_orbit`` (refusing a
    grid whose result would not fit in memory)."""
    if t is not None:
        try:
            grid = np.array(t, dtype=float).ravel()
        except (TypeError, ValueError):
            raise ModelError("t", t, "must be an array of times in s") from None
        shown = np.array2string(grid, threshold=6, precision=6)
        if grid.size < 1 or not np.all(np.isfinite(grid)) or grid[0] < 0.0:
            raise ModelError("t", shown, "must be finite times >= 0 s")
        if np.any(np.diff(grid) <= 0.0) or grid[-1] <= 0.0:
            raise ModelError("t", shown, "must be strictly increasing and end after 0 s")
        return grid
    if isinstance(orbits, bool) or not (isinstance(orbits, int | float | np.floating)
                                        and math.isfinite(orbits) and orbits > 0):
        raise ModelError("orbits", orbits, "must be a finite number > 0")
    if (isinstance(samples_per_orbit, bool) or not isinstance(samples_per_orbit, int | np.integer)
            or samples_per_orbit < 1):
        raise ModelError("samples_per_orbit", samples_per_orbit, "must be an integer >= 1")
    count = orbits * samples_per_orbit + 1.0
    # about 16 float arrays of (samples, bodies) make the result; refuse what cannot fit
    need = count * sc.n_bodies * 8.0 * 16
    if count > MAX_SAMPLES or need > memory_bytes():
        raise ModelError("orbits * samples_per_orbit", f"{orbits:g} * {samples_per_orbit}",
                         f"{count:.3g} output samples would need ~{need / 1e9:.3g} GB for the "
                         f"result (at most {MAX_SAMPLES:.0e} samples that fit in memory); "
                         "shorten the run or lower samples_per_orbit")
    return np.linspace(0.0, orbits * sc.orbit.period, max(2, math.ceil(count)))


def memory_bytes() -> float:
    """Memory available, bytes (:func:`chainsat.errors.available_memory`)."""
    return available_memory()

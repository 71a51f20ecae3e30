"""What every simulated trajectory offers, planar or three-dimensional: :class:`SimulationResult`.

A run keeps the :class:`~chainsat.dynamics.system.Dynamics` that made it, so its attitudes,
body rates, hinge coordinates, hinge loads and Jacobi integral come from one interface for
both kinds: the planar chain's states are mapped onto the three-dimensional layout
(:meth:`~chainsat.dynamics.system.Dynamics.spatial_states`), where they are an exact solution.
The subclasses add what is their own: the paper's variables and diagnostics
(:class:`~chainsat.simulation.result.PlanarSimulationResult`) or the raw three-dimensional
state (:class:`~chainsat.simulation.spatial_result.SpatialSimulationResult`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import rotations as rt
from ..model import Spacecraft

if TYPE_CHECKING:
    from ..dynamics.coordinates import StateLayout
    from ..dynamics.system import Dynamics, HingeLoads


@dataclass(frozen=True, eq=False, kw_only=True)
class SimulationResult:
    """A simulated trajectory of the spacecraft (either kind).

    Attributes
    ----------
    spacecraft : Spacecraft
        With the initial state actually used.
    t : (nt,) time, s.
    status : str
        ``complete``, ``failed`` or ``interrupted`` (the samples are those computed).
    message : str
        Why the run ended.
    settings : dict
        Model and solver settings, written as attributes on export.
    dynamics : Dynamics
        The equations that made the run (:func:`chainsat.dynamics.system.dynamics_of`).
    """

    spacecraft: Spacecraft
    t: np.ndarray
    status: str = "complete"
    message: str = ""
    settings: dict[str, Any] = field(default_factory=dict)
    dynamics: Dynamics | None = field(default=None, repr=False)

    # ---- the trajectory in the dynamics' own variables ------------------------------------
    @property
    def states(self) -> np.ndarray:
        """(nt, size) states in the layout of :attr:`dynamics` (``dynamics.state_names``)."""
        raise NotImplementedError

    @property
    def is_spatial(self) -> bool:
        """Whether the three-dimensional model made this run."""
        return self.dynamics is not None and self.dynamics.kind == "spatial"

    @property
    def complete(self) -> bool:
        """Whether the run reached its end time."""
        return self.status == "complete"

    @property
    def omega(self) -> float:
        """Orbital rate Omega, rad/s."""
        return self.spacecraft.orbit.rate

    @property
    def orbits(self) -> np.ndarray:
        """Orbital angle in orbits, Omega t / (2 pi)."""
        return self.omega * self.t / (2.0 * np.pi)

    @property
    def n(self) -> int:
        """Number of bodies."""
        return self.spacecraft.n_bodies

    @property
    def hinge_names(self) -> list[str]:
        """``parent-child`` names of the hinges O_1..O_N."""
        if self.dynamics is not None:
            return self.dynamics.hinge_names
        names = self.spacecraft.body_names
        return [f"{names[k - 1]}-{names[k]}" for k in range(1, len(names))]

    # ---- the three-dimensional view, the same for both kinds ------------------------------
    @property
    def layout(self) -> StateLayout:
        """The three-dimensional state layout (:mod:`chainsat.dynamics.coordinates`)."""
        return self._dynamics.layout

    @property
    def _dynamics(self) -> Dynamics:
        if self.dynamics is None:
            raise ValueError("this result was made without its dynamics")
        return self.dynamics

    @cached_property
    def spatial_states(self) -> np.ndarray:
        """(nt, nq + nv) states in the three-dimensional layout (the planar ones mapped)."""
        return np.atleast_2d(self._dynamics.spatial_states(self.states))

    @cached_property
    def quaternion(self) -> np.ndarray:
        """(nt, n, 4) body -> F_t quaternions (w, x, y, z), w >= 0 chosen per sample."""
        lay = self.layout
        q = np.array([lay.quaternions(y) for y in self.spatial_states]).reshape(-1, self.n, 4)
        return np.where(q[..., :1] < 0, -q, q)

    @cached_property
    def euler_deg(self) -> np.ndarray:
        """(nt, n, 3) 3-2-1 angles pitch, roll, yaw of each body from F_t, deg (see
        :mod:`chainsat.rotations`); pitch is the paper's phi_0p."""
        return np.degrees(rt.quat_to_euler321(self.quaternion))

    @cached_property
    def omega_body(self) -> np.ndarray:
        """(nt, n, 3) angular velocity relative to F_t, body components, rad/s."""
        lay = self.layout
        return np.array([lay.angular_velocities(y)
                         for y in self.spatial_states]).reshape(-1, self.n, 3)

    @cached_property
    def hinge_coordinates(self) -> np.ndarray:
        """(nt, nv - 3) hinge angles per degree of freedom, rad (spherical: rotation
        vector)."""
        lay = self.layout
        return np.array([lay.hinge_coordinates(y)
                         for y in self.spatial_states]).reshape(len(self.t), -1)

    def _applied_torques(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Applied body and hinge torques per sample in the dynamics' input layout."""
        return None, None

    def _applied_forces(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Applied forces per sample and their points (the dynamics' ``body_force``,
        ``force_point``), or None."""
        return None, None

    def hinge_loads(self) -> HingeLoads:
        """Force (N) and torque (N m) of B_(n-1) on B_n at every hinge along the run, B_n
        components (:meth:`chainsat.dynamics.system.Dynamics.hinge_loads`): constraint plus
        applied, springs and dampers."""
        if "hinge_loads" not in self._memo:
            bt, ht = self._applied_torques()
            force, point = self._applied_forces()
            self._memo["hinge_loads"] = self._dynamics.hinge_loads(
                self.states, bt, ht, t=self.t, body_force=force, force_point=point)
        return self._memo["hinge_loads"]

    @cached_property
    def _memo(self) -> dict:
        return {}

    # ---- energy ---------------------------------------------------------------------------
    def jacobi(self) -> np.ndarray:
        """(nt,) Jacobi integral h along the run, J (conserved on a circular orbit without
        inputs or dampers, except by the ``paper`` model)."""
        if "jacobi" not in self._memo:
            self._memo["jacobi"] = self._dynamics.energy(self.states)
        return self._memo["jacobi"]

    @property
    def excitation_energy(self) -> float:
        """h(0) - h_eq: the Jacobi integral of the initial state above rest in equilibrium, J."""
        return float(self.jacobi()[0] - self._dynamics.energy_reference())

    @property
    def energy_floor(self) -> float:
        """Energies at or below this (J) are round-off: 1e-12 of Omega^2 (sum of each body's
        largest moment of inertia + m L^2, L the sum of the hinge-vector lengths), the size of
        the terms of h for a 1 rad excitation."""
        bodies = self.spacecraft.bodies
        length = sum(float(np.linalg.norm(b.l)) + float(np.linalg.norm(b.c)) for b in bodies)
        inertia = sum(float(np.max(np.diag(np.asarray(b.inertia)))) for b in bodies)
        return 1e-12 * self.omega**2 * (inertia + self.spacecraft.total_mass * length**2)

    def jacobi_drift(self, relative: bool = True) -> float:
        """Largest |h(t) - h(0)| over the samples up to the first non-finite one.

        Parameters
        ----------
        relative : bool
            True (default): divided by the excitation energy h(0) - h_eq (h_eq at rest in
            equilibrium); NaN if that is not above :attr:`energy_floor` (the run starts at
            rest in equilibrium): use ``relative=False``. False: the change itself, J.
        """
        h = self.jacobi()
        finite = np.isfinite(h)
        h = h if finite.all() else h[:int(np.argmin(finite))]
        drift = float(np.max(np.abs(h - h[0]))) if h.size else float("nan")
        if not relative:
            return drift
        scale = self.excitation_energy
        return drift / scale if scale > self.energy_floor else float("nan")

    # ---- views and exporters --------------------------------------------------------------
    def to_xarray(self, hinge_loads: bool | None = None):
        """An xarray Dataset (CF conventions); see the subclass."""
        raise NotImplementedError

    def to_netcdf(self, path: str | os.PathLike, engine: str | None = None,
                  hinge_loads: bool | None = None) -> str:
        """Write :meth:`to_xarray` as NetCDF, completely or not at all (temporary name, then
        rename).

        Parameters
        ----------
        path : path
        engine : str, optional
            ``h5netcdf`` (NetCDF-4; needs h5py) or ``scipy`` (NetCDF-3 64-bit offset). By
            default h5netcdf when h5py is importable, else scipy.
        hinge_loads : bool or None
            As in :meth:`to_xarray`.

        Returns
        -------
        str
            The engine used.
        """
        from ..io.netcdf import write  # CF metadata, as every chainsat file

        return write(self.to_xarray(hinge_loads=hinge_loads), path, engine=engine)

    def to_html(self, path: str | os.PathLike | None = None) -> str:
        """Interactive report: the chain animated with a time slider beside linked plots of
        angles, rates, hinge loads and the Jacobi integral, with the model and its modes, as
        one self-contained HTML page, also written to ``path`` if given. Needs
        ``chainsat[view]``."""
        from ..hooks import call

        return call("to_html", self.spacecraft, path, simulation=self)

    def view(self, path: str | os.PathLike | None = None):
        """Open :meth:`to_html` in a web browser (written to ``path`` or a temporary file);
        returns the file's path."""
        from ..hooks import call

        return call("view", self.spacecraft, path, simulation=self)

"""One dynamics interface for every analysis: :func:`dynamics_of` and :class:`Dynamics`.

Modes, simulation, hinge loads, sweeps and control ask one object for the equations of a
spacecraft, whatever its hinges: its state layout, right-hand side, linearization, hinge loads
and energy (the Jacobi integral). Two implementations sit behind it:

:class:`SpatialDynamics`
    The general case: roll, pitch and yaw of every body, any hinge kinds, trees; the O(N)
    articulated-body recursion (:mod:`chainsat.dynamics.articulated`) on the state layout of
    :mod:`chainsat.dynamics.coordinates`.
:class:`PlanarDynamics`
    The paper's special case (revolute hinges about t3, the chain in the orbit plane), in
    the paper's variables y = [theta (absolute angles phi_0p, rad), dtheta/dt (rad/s)], with
    the paper's routes: ``exact`` (all rate terms), ``paper`` (Eq. 45), ``inverse-square``,
    ``linear`` (Eq. 57).

Every planar state maps onto the three-dimensional layout (:meth:`Dynamics.spatial_states`),
so attitudes, body rates and hinge loads in three dimensions are defined for every run; for
the planar chain they are those of the three-dimensional equations, of which planar motion is
an exact solution (the out-of-plane coordinates stay zero).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ..errors import ModelError
from ..model import Spacecraft

if TYPE_CHECKING:
    from .coordinates import StateLayout
    from .linearization import LinearModel
    from .spatial_model import SpatialModel

PLANAR_MODELS = ("paper", "exact", "inverse-square", "linear")
SPATIAL_MODELS = ("exact", "inverse-square", "linear")


@dataclass(frozen=True, eq=False)
class HingeLoads:
    """What B_(n-1) exerts on B_n at each hinge O_n (n = 1..N), B_n components.

    Attributes
    ----------
    force : (nt, N, 3) array
        Force, N.
    torque : (nt, N, 3) array
        Torque about the hinge point O_n, N m: along a revolute axis the applied torque plus
        spring and damper; about the locked axes the constraint torque.
    hinge_names : list of str
        ``parent-child`` names of the hinges.
    """

    force: np.ndarray
    torque: np.ndarray
    hinge_names: list[str]

    def __iter__(self):  # ``force, torque = dyn.hinge_loads(y)``
        return iter((self.force, self.torque))


@dataclass(frozen=True, eq=False)
class CompiledRHS:
    """A compiled right-hand side and what the compiled integrator needs to run it.

    ``rhs(args, y, out)`` writes dy/dt into ``out`` (the calling convention of
    :func:`chainsat.fast.integrator.run`); the integrated state is the dynamics' own state
    followed by ``extra_state`` (e.g. the true anomaly on an eccentric orbit), whose absolute
    tolerances are ``extra_atol``; the caller keeps only the first ``size`` entries.

    Attributes
    ----------
    rhs : numba dispatcher
    args : tuple
        Its packed model, scratch and constant inputs.
    size : int
        Length of the dynamics' state.
    extra_state, extra_atol : (k,) arrays
    first_budget : int
        Steps in the first chunk of the loop (from a cost model; later chunks are timed).
    """

    rhs: object
    args: tuple
    size: int
    extra_state: np.ndarray = field(default_factory=lambda: np.zeros(0))
    extra_atol: np.ndarray = field(default_factory=lambda: np.zeros(0))
    first_budget: int = 2_000


class Dynamics(ABC):
    """The equations of one spacecraft behind every analysis (see the module docstring).

    Attributes
    ----------
    spacecraft : Spacecraft
    model : str
        The equations: ``exact``, ``inverse-square`` (both kinds), ``paper``, ``linear``
        (planar only).
    kind : str
        ``planar`` or ``spatial``.
    """

    kind: ClassVar[str]
    spacecraft: Spacecraft
    model: str

    def __repr__(self) -> str:
        return (f"<{type(self).__name__} {self.spacecraft.name}: {self.spacecraft.n_bodies} "
                f"bodies, {self.model} model, {self.size} states>")

    # ---- layout ---------------------------------------------------------------------------
    @cached_property
    def layout(self) -> StateLayout:
        """The three-dimensional state layout of this spacecraft (the planar chain's too)."""
        from .coordinates import StateLayout

        return StateLayout.from_spacecraft(self.spacecraft)

    @cached_property
    def spatial_model(self) -> SpatialModel:
        """The packed three-dimensional model (:class:`~chainsat.dynamics.spatial_model.
        SpatialModel`) of this spacecraft."""
        from .spatial_model import SpatialModel

        return SpatialModel.from_spacecraft(self.spacecraft)

    @property
    @abstractmethod
    def state_names(self) -> list[str]:
        """Names of the entries of the state vector y."""

    @property
    def size(self) -> int:
        """Length of the state vector y."""
        return len(self.state_names)

    @property
    def hinge_names(self) -> list[str]:
        """``parent-child`` names of the hinges O_1..O_N."""
        return [self.layout.hinge_name(k) for k in range(1, self.spacecraft.n_bodies)]

    def states(self, y: np.ndarray) -> np.ndarray:
        """``y`` as a float array of one state (size,) or many (nt, size), checked."""
        arr = np.asarray(y, dtype=float)
        if arr.ndim not in (1, 2) or arr.shape[-1] != self.size:
            raise ModelError("y", f"shape {arr.shape}", f"must be {self.size} numbers per state "
                             f"({self.state_names[0]}, ...), one state or (nt, {self.size})")
        return arr

    @property
    def mu(self) -> float:
        """Gravitational parameter of the inverse-square field, m^3/s^2 (0: gravity
        gradient)."""
        return self.spacecraft.orbit.planet.mu if self.model == "inverse-square" else 0.0

    def frame(self, t: float) -> tuple | None:
        """The orbital frame and field at time t (s): (rate, accel, tidal, mu, radius) of
        :func:`chainsat.dynamics.articulated.rhs_field`, or None on a circular orbit in the
        gravity-gradient field (where they are constant)."""
        orbit = self.spacecraft.orbit
        if orbit.is_circular and self.mu == 0.0:
            return None
        nu = orbit.true_anomaly_scalar(t)
        rate, accel, tidal = orbit.frame(nu)
        return rate, accel, tidal, self.mu, orbit.radius_at(nu)

    @abstractmethod
    def initial_state(self) -> np.ndarray:
        """The state of the spacecraft's [initial] (rest at the vertical attitude if none)."""

    @abstractmethod
    def spatial_states(self, y: np.ndarray) -> np.ndarray:
        """States ``y`` (one, or (nt, size)) in the three-dimensional layout of
        :mod:`chainsat.dynamics.coordinates` (the identity for :class:`SpatialDynamics`)."""

    # ---- equations ------------------------------------------------------------------------
    @abstractmethod
    def rhs(self, t: float, y: np.ndarray, body_torque: np.ndarray | None = None,
            hinge_torque: np.ndarray | None = None, body_force: np.ndarray | None = None,
            force_point: np.ndarray | None = None) -> np.ndarray:
        """dy/dt at time t (s) and state y, with applied torques (N m) besides the model's
        springs and dampers, and applied forces: ``body_force`` (n, 3) on each body (body
        components, N) at ``force_point`` (n, 3) (body frame from the body's reference point:
        B0's mass centre, another body's inboard hinge, m; default each mass centre), the
        net force's mass-weighted share removed (:mod:`chainsat.dynamics.loads`); ``None``
        is none."""

    def compiled_rhs(self, body_torque: np.ndarray | None = None,
                     hinge_torque: np.ndarray | None = None, atol: float = 1e-12,
                     **options: str) -> CompiledRHS | None:
        """The compiled right-hand side for constant inputs, or None (no compiled kernel for
        this model, or numba missing); run by :func:`chainsat.simulation.driver.run_compiled`.
        ``atol`` is the tolerance of any state the run appends (as for the angles)."""
        return None

    @abstractmethod
    def linearize(self, warn: bool = True) -> LinearModel:
        """The linear model about the equilibrium (:func:`chainsat.linearize`)."""

    @abstractmethod
    def symbolic(self):
        """The equations as CasADi functions for optimal control
        (:class:`chainsat.dynamics.casadi_planar.NLPDynamics`; needs ``chainsat[control]``)."""

    @abstractmethod
    def energy(self, y: np.ndarray) -> np.ndarray:
        """Jacobi integral h (J) at each state of ``y`` ((nt, size) -> (nt,)): conserved on a
        circular orbit without inputs or dampers (the ``paper`` model does not conserve it).
        Each route defines h up to an additive constant (the planar equations leave out terms
        constant in the plane): compare changes of h, not values, across kinds."""

    @abstractmethod
    def energy_reference(self) -> float:
        """h at rest in equilibrium, J: the floor the excitation energy is measured from."""

    def hinge_loads(self, y: np.ndarray, body_torque: np.ndarray | None = None,
                    hinge_torque: np.ndarray | None = None,
                    t: np.ndarray | float | None = None, body_force: np.ndarray | None = None,
                    force_point: np.ndarray | None = None) -> HingeLoads:
        """Force and torque of B_(n-1) on B_n at every hinge, along states ``y`` (nt, size).

        From the three-dimensional articulated-body recursion: the spatial force across
        hinge n is what accelerates the outboard sub-chain, ``IA_n a_n + pA_n``, its moment
        taken about O_n (:func:`chainsat.dynamics.spatial_model.hinge_loads`). For the planar
        chain this uses the exact equations at the sampled states, so with ``paper`` and
        ``linear`` the loads are the exact ones along that model's trajectory.

        Parameters
        ----------
        y : (nt, size) array
        body_torque, hinge_torque : arrays, optional
            Applied torques per sample, in this dynamics' input layout ((nt, ...) or one
            value for all samples).
        t : float or (nt,) array, optional
            Times of the states, s: needed on an eccentric orbit and in the inverse-square
            field, where the frame and the field change along the orbit.
        body_force, force_point : arrays, optional
            Applied forces and their points, as in :meth:`rhs` ((nt, n, 3) or (n, 3)).

        Returns
        -------
        HingeLoads
        """
        from . import spatial_model as smod

        y3 = np.atleast_2d(self.spatial_states(np.atleast_2d(self.states(y))))
        nt, n = len(y3), self.spacecraft.n_bodies
        bt, ht = self._spatial_inputs(nt, body_torque, hinge_torque, body_force, force_point)
        moving = self.frame(0.0) is not None
        if moving and t is None:
            raise ModelError("t", None, "the times of the states are needed on an eccentric "
                             "orbit or in the inverse-square field")
        times = np.broadcast_to(np.asarray(0.0 if t is None else t, dtype=float), (nt,))
        F, T = np.zeros((nt, n - 1, 3)), np.zeros((nt, n - 1, 3))
        for i in range(nt):
            F[i], T[i] = smod.hinge_loads(self.spatial_model, y3[i], bt[i], ht[i],
                                          self.frame(times[i]) if moving else None)
        return HingeLoads(F, T, self.hinge_names)

    @abstractmethod
    def _spatial_inputs(self, nt: int, body_torque, hinge_torque, body_force=None,
                        force_point=None) -> tuple[np.ndarray, np.ndarray]:
        """Applied loads per sample in the three-dimensional layout: (nt, n, 3) torques, or
        (nt, n, 9) wrenches with forces; (nt, nh) hinge torques."""


@dataclass(frozen=True, eq=False, repr=False)
class SpatialDynamics(Dynamics):
    """The three-dimensional chain (any hinge kinds; trees): the general case.

    Parameters
    ----------
    spacecraft : Spacecraft
    model : {"exact", "inverse-square"}
        The paper's second-order gravity field (Eq. 4), or the exact point-mass field on
        every body at its true position.
    """

    kind: ClassVar[str] = "spatial"
    spacecraft: Spacecraft
    model: str = "exact"
    _cache: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if self.model not in ("exact", "inverse-square"):
            raise ModelError("model", self.model, "the three-dimensional nonlinear model is "
                             "'exact' or 'inverse-square' (the paper's Eq. 45 is planar; "
                             "'linear' is SpatialLinearDynamics)")

    @property
    def field(self) -> str:
        """``gravity-gradient`` or ``inverse-square``."""
        return "inverse-square" if self.model == "inverse-square" else "gravity-gradient"

    @property
    def state_names(self) -> list[str]:
        lay = self.layout
        return lay.position_names() + lay.speed_names()

    def initial_state(self) -> np.ndarray:
        from .coordinates import initial_state

        return initial_state(self.spacecraft, self.layout)

    def spatial_states(self, y: np.ndarray) -> np.ndarray:
        return self.states(y)

    def _data(self):
        if "data" not in self._cache:
            self._cache["data"] = self.spatial_model.create_data(float)
        return self._cache["data"]

    def rhs(self, t: float, y: np.ndarray, body_torque: np.ndarray | None = None,
            hinge_torque: np.ndarray | None = None, body_force: np.ndarray | None = None,
            force_point: np.ndarray | None = None) -> np.ndarray:
        """dy/dt of the three-dimensional chain (all terms, O(N)); torques (n, 3) in body
        components and one per hinge degree of freedom, N m; forces as in
        :meth:`Dynamics.rhs`. On an eccentric orbit or in the inverse-square field the
        orbital frame follows the true anomaly at t."""
        from . import articulated as ab

        model, data = self.spatial_model, self._data()
        y = np.ascontiguousarray(self.states(y))
        if y.ndim != 1:
            raise ModelError("y", f"shape {y.shape}", f"must be one state of {self.size} numbers")
        bt, ht = self._spatial_inputs(1, body_torque, hinge_torque, body_force, force_point)
        frame = self.frame(t)
        if frame is None and bt.shape[-1] == 3:
            data.body_torque[:] = bt[0]
            data.hinge_torque[:] = ht[0]
            return model.rhs(y, data).copy()
        w = model.omega
        rate, accel, tidal, mu, radius = (w, 0.0, w * w, 0.0, 1.0) if frame is None else frame
        ab.rhs_field(model.ints, model.props, rate, accel, tidal, mu, radius, y,
                     np.ascontiguousarray(bt[0]), np.ascontiguousarray(ht[0]), data.ws,
                     data.IA, data.tmp, data.out)
        return data.out.copy()

    def compiled_rhs(self, body_torque: np.ndarray | None = None,
                     hinge_torque: np.ndarray | None = None, atol: float = 1e-12,
                     **options: str) -> CompiledRHS:
        """The O(N) kernel (:mod:`chainsat.dynamics.articulated`): on a circular orbit in the
        gravity-gradient field the plain one, otherwise the true anomaly as one more state
        (its tolerance ``atol``, that of the angles). Torques as in :meth:`rhs`."""
        from . import articulated as ab

        model, sc = self.spatial_model, self.spacecraft
        bt, ht = self._spatial_inputs(1, body_torque, hinge_torque)
        bt, ht = np.ascontiguousarray(bt[0]), np.ascontiguousarray(ht[0])
        data = model.create_data(float)
        if sc.orbit.is_circular and self.mu == 0.0:
            return CompiledRHS(ab.rhs_args, (model.ints, model.props, float(model.omega), bt,
                                             ht, data.ws, data.IA, data.tmp), self.size)
        return CompiledRHS(ab.rhs_orbit_args, orbit_args(model, sc.orbit, self.mu, bt, ht, data),
                           self.size, np.array([sc.orbit.true_anomaly]), np.array([float(atol)]))

    def linearize(self, warn: bool = True) -> LinearModel:
        from .linearization import linearize_spatial

        return linearize_spatial(self.spacecraft, warn)

    def symbolic(self):
        """The exact three-dimensional equations in implicit form on CasADi symbols, from the
        compiled kernel's own code (:func:`chainsat.dynamics.casadi_spatial.spatial_dynamics`),
        in the coordinates of the state layout (quaternions for B0 and spherical hinges)."""
        if self.mu != 0.0:
            raise ModelError("model", self.model, "optimal control uses the gravity-gradient "
                             "field ('exact')")
        from .casadi_spatial import spatial_dynamics

        return spatial_dynamics(self.spatial_model)

    def energy(self, y: np.ndarray) -> np.ndarray:
        from . import spatial_model as smod

        radius = self.spacecraft.orbit.radius
        return np.array([smod.jacobi_integral(self.spatial_model, yy, self.mu, radius)
                         for yy in np.atleast_2d(self.states(y))])

    def energy_reference(self) -> float:
        from . import spatial_linear as sl
        from . import spatial_model as smod

        if "h_eq" not in self._cache:
            y_eq, _ = sl.equilibrium(self.spatial_model)
            self._cache["h_eq"] = smod.jacobi_integral(self.spatial_model, y_eq, self.mu,
                                                       self.spacecraft.orbit.radius)
        return self._cache["h_eq"]

    def _spatial_inputs(self, nt, body_torque, hinge_torque, body_force=None,
                        force_point=None):
        from .loads import mass_centres, pack_wrenches

        n, nh = self.spacecraft.n_bodies, self.layout.nv - 3
        bt = _broadcast("body_torque", body_torque, (nt, n, 3), "N m, body components")
        if body_force is not None:
            bt = pack_wrenches(
                bt, _broadcast("body_force", body_force, (nt, n, 3), "N, body components"),
                None if force_point is None else _broadcast(
                    "force_point", force_point, (nt, n, 3), "m, body frame"),
                mass_centres(self.spacecraft))
        elif force_point is not None:
            raise ModelError("force_point", "given", "needs body_force (the forces it places)")
        return bt, _broadcast("hinge_torque", hinge_torque, (nt, nh),
                              "N m, one per hinge degree of freedom")


@dataclass(frozen=True, eq=False, repr=False)
class SpatialLinearDynamics(Dynamics):
    """The three-dimensional linear model ``M x'' + (C + G) x' + K x = B u`` about the
    equilibrium, in its minimal coordinates (:func:`chainsat.linearize`).

    The state is z = [x, v]: x the minimal coordinates about the equilibrium (rotation
    vectors for B0 and spherical hinges, angle offsets for revolute and universal hinges,
    rad) and v the layout's speeds (rad/s), x' = v to first order. Inputs are those of
    :class:`SpatialDynamics`: (n, 3) body torques and one per hinge degree of freedom.
    :meth:`spatial_states` maps z onto the full layout by the exponential map, so results
    carry quaternions and Euler angles; the hinge loads are the exact equations' along the
    linear trajectory.
    """

    kind: ClassVar[str] = "spatial"
    spacecraft: Spacecraft
    model: str = "linear"

    @cached_property
    def lin(self) -> LinearModel:
        """The linear model (warnings were given by the caller's linearization)."""
        import warnings

        from ..errors import ChainsatWarning

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ChainsatWarning)
            return self.linearize(warn=False)

    @cached_property
    def _exact(self) -> SpatialDynamics:
        return SpatialDynamics(self.spacecraft)

    @cached_property
    def _first_order(self) -> tuple[np.ndarray, np.ndarray]:
        return self.lin.state_matrices()

    @property
    def state_names(self) -> list[str]:
        return list(self.lin.dof_names or []) + self.layout.speed_names()

    def initial_state(self) -> np.ndarray:
        from .coordinates import initial_state

        return self.from_spatial_state(initial_state(self.spacecraft, self.layout))

    def from_spatial_state(self, y: np.ndarray) -> np.ndarray:
        """z = [x, v] of a full state ``y`` about the equilibrium (the logarithmic map)."""
        from .spatial_linear import to_minimal

        return to_minimal(self.spatial_model, self.lin.state_eq, np.asarray(y, dtype=float))

    def spatial_states(self, y: np.ndarray) -> np.ndarray:
        from .spatial_linear import from_minimal

        z = self.states(y)
        nv = self.lin.n
        rows = [from_minimal(self.spatial_model, self.lin.state_eq, zz[:nv], zz[nv:])
                for zz in np.atleast_2d(z)]
        return np.array(rows) if z.ndim == 2 else rows[0]

    def inputs_vector(self, body_torque, hinge_torque) -> np.ndarray:
        """u (the columns of ``lin.B``) from (n, 3) body and per-dof hinge torques, N m."""
        bt, ht = self._spatial_inputs(1, body_torque, hinge_torque)
        return np.concatenate([bt[0].ravel(), ht[0]])

    def rhs(self, t: float, y: np.ndarray, body_torque: np.ndarray | None = None,
            hinge_torque: np.ndarray | None = None, body_force: np.ndarray | None = None,
            force_point: np.ndarray | None = None) -> np.ndarray:
        """z' = A z + B u (Eq. 57's form in three dimensions); applied forces enter to first
        order, as the accelerations they give the exact equations at the equilibrium."""
        A, B = self._first_order
        out = A @ self.states(y) + B @ self.inputs_vector(body_torque, hinge_torque)
        if body_force is not None:
            exact = self._exact
            y_eq = self.lin.state_eq
            nv = self.lin.n
            out[nv:] += (exact.rhs(t, y_eq, None, None, body_force, force_point)
                         - exact.rhs(t, y_eq))[-nv:]
        elif force_point is not None:
            raise ModelError("force_point", "given", "needs body_force (the forces it places)")
        return out

    def linearize(self, warn: bool = True) -> LinearModel:
        from .linearization import linearize_spatial

        return linearize_spatial(self.spacecraft, warn)

    def symbolic(self):
        raise ModelError("model", "linear", "optimal control uses the 'exact' model")

    def energy(self, y: np.ndarray) -> np.ndarray:
        """x' M x' / 2 + x K x / 2 (J): the linear model's Jacobi integral about the
        equilibrium (conserved without dampers and inputs; G does no work)."""
        z = np.atleast_2d(self.states(y))
        nv, lin = self.lin.n, self.lin
        x, v = z[:, :nv], z[:, nv:]
        return 0.5 * np.einsum("ti,ij,tj->t", v, lin.M, v) + 0.5 * np.einsum(
            "ti,ij,tj->t", x, lin.K, x)

    def energy_reference(self) -> float:
        return 0.0

    def _spatial_inputs(self, nt, body_torque, hinge_torque, body_force=None,
                        force_point=None):
        return SpatialDynamics._spatial_inputs(self, nt, body_torque, hinge_torque,
                                               body_force, force_point)


@dataclass(frozen=True, eq=False, repr=False)
class PlanarDynamics(Dynamics):
    """The paper's planar chain in its own variables (revolute hinges about t3).

    The state is y = [theta, dtheta/dt], theta the absolute angles phi_0p from the local
    vertical (rad); inputs are a torque per body about t3 and one per hinge O_1..O_N (N m).

    Parameters
    ----------
    spacecraft : Spacecraft
        A planar chain (:attr:`Spacecraft.needs_3d` False).
    model : {"exact", "paper", "inverse-square", "linear"}
        See :mod:`chainsat.simulation.integrate`.
    paper_route : {"lagrange", "literal"}
        For ``paper``: the O(N) Lagrange form (equal to Eq. 45 to round-off) or the literal
        Eq. (45) matrices.
    """

    kind: ClassVar[str] = "planar"
    spacecraft: Spacecraft
    model: str = "exact"
    paper_route: str = "lagrange"

    def __post_init__(self) -> None:
        if self.model not in PLANAR_MODELS:
            raise ModelError("model", self.model, f"must be one of {', '.join(PLANAR_MODELS)}")
        if self.paper_route not in ("lagrange", "literal"):
            raise ModelError("paper_route", self.paper_route, "must be 'lagrange' or 'literal'")

    @cached_property
    def system(self):
        """The model's accelerations and Jacobi integral in absolute angles
        (:func:`chainsat.dynamics.planar_equations.planar_equations`)."""
        from .planar_equations import planar_equations

        return planar_equations(self.spacecraft, self.model, self.paper_route)

    @property
    def n(self) -> int:
        return self.spacecraft.n_bodies

    @property
    def state_names(self) -> list[str]:
        names = self.spacecraft.body_names
        return [f"phi_0p[{b}]" for b in names] + [f"dphi_0p[{b}]" for b in names]

    def initial_state(self) -> np.ndarray:
        from ..model import SpatialInitialState

        sc = self.spacecraft
        if sc.initial is None:
            return np.zeros(2 * self.n)
        if isinstance(sc.initial, SpatialInitialState):  # in the plane: rotations about t3
            q = np.array(sc.initial.quaternion)
            theta = 2.0 * np.arctan2(q[:, 3], q[:, 0])
            return np.concatenate([theta, np.array(sc.initial.omega)[:, 2]])
        phi, rate = sc.initial.relative()
        return np.concatenate([np.cumsum(phi), np.cumsum(rate) * sc.orbit.rate])

    def spatial_states(self, y: np.ndarray) -> np.ndarray:
        """The three-dimensional states of planar ones: B0's quaternion about t3, the hinge
        angles phi_n, B0's rate about its axis 3 and the hinge rates (exact, vectorized)."""
        y = self.states(y)
        n = self.n
        theta, dtheta = y[..., :n], y[..., n:]
        phi = np.diff(theta, axis=-1)
        dphi = np.diff(dtheta, axis=-1)
        half = 0.5 * theta[..., :1]
        zero = np.zeros_like(half)
        return np.concatenate([np.cos(half), zero, zero, np.sin(half), phi,
                               zero, zero, dtheta[..., :1], dphi], axis=-1)

    def _torques(self, body_torque, hinge_torque) -> tuple[np.ndarray, np.ndarray]:
        n = self.n
        bt = np.zeros(n) if body_torque is None else np.asarray(body_torque, dtype=float)
        ht = np.zeros(n) if hinge_torque is None else np.asarray(hinge_torque, dtype=float)
        if ht.shape[-1:] == (n - 1,):  # one per hinge O_1..O_N: add B0's unused column
            ht = np.concatenate([np.zeros((*ht.shape[:-1], 1)), ht], axis=-1)
        if bt.shape[-1:] != (n,):
            raise ModelError("body_torque", f"shape {bt.shape}",
                             f"must end in {n}: one torque about t3 per body, N m")
        if ht.shape[-1:] != (n,):
            raise ModelError("hinge_torque", f"shape {ht.shape}",
                             f"must end in {n - 1}: one torque per hinge O_1..O_N, N m")
        if np.any(ht[..., 0] != 0.0):  # the simulator's n-column layout: B0 has no hinge
            raise ModelError("hinge_torque[0]", float(np.ravel(ht[..., 0])[0]),
                             "must be 0: B0 has no inboard hinge (give N values, one per "
                             "hinge O_1..O_N)")
        return bt, ht

    @cached_property
    def _compiled(self):
        """The compiled O(N) kernel and its scratch for ``exact`` and ``paper`` (Lagrange
        route), or None (other models, or numba missing)."""
        if self.model not in ("exact", "paper") or self.paper_route != "lagrange":
            return None
        try:
            from ..fast import FastModel, rhs
        except ImportError:
            return None
        fm = FastModel.from_arrays(self.spacecraft.arrays, "recursive")
        return fm, fm.create_data(), rhs

    def rhs(self, t: float, y: np.ndarray, body_torque: np.ndarray | None = None,
            hinge_torque: np.ndarray | None = None, body_force: np.ndarray | None = None,
            force_point: np.ndarray | None = None) -> np.ndarray:
        """[dtheta/dt, d2theta/dt2]; torques (n,) about t3 per body and (N,) per hinge;
        forces (n, 3) in body components at points (n, 3), their in-plane parts by Eqs. (37)
        and (39) (:func:`chainsat.dynamics.loads.planar_torques`)."""
        n = self.n
        y = self.states(y)
        if y.ndim != 1:
            raise ModelError("y", f"shape {y.shape}", f"must be one state of {self.size} numbers")
        bt, ht = self._torques(body_torque, hinge_torque)
        if body_force is not None:
            from .loads import planar_torques

            bt = bt + planar_torques(self.spacecraft.arrays, y[:n], body_force, force_point,
                                     self.spacecraft.body_names)
        elif force_point is not None:
            raise ModelError("force_point", "given", "needs body_force (the forces it places)")
        if self._compiled is not None:  # the same equations, O(N) compiled
            fm, data, kernel = self._compiled
            data.body_torque[:] = bt
            data.hinge_torque[:] = ht
            return kernel(fm, data, np.ascontiguousarray(y), quadratic=self.model == "exact"
                          ).copy()
        return np.concatenate([y[n:], self.system.accel(y[:n], y[n:], bt, ht)])

    def compiled_rhs(self, body_torque: np.ndarray | None = None,
                     hinge_torque: np.ndarray | None = None, atol: float = 1e-12,
                     formulation: str = "auto", **options: str) -> CompiledRHS | None:
        """The compiled planar kernel (:func:`chainsat.fast.integrator.planar_rhs`: the O(N)
        recursion or the O(N^2) coefficient form, ``formulation`` as in
        :func:`chainsat.fast.solve`) for ``exact`` and ``paper`` (Lagrange route); None for
        the other models or without numba. Torques as in :meth:`rhs`."""
        if self.model not in ("exact", "paper") or self.paper_route != "lagrange":
            return None
        try:
            from ..fast import FastModel
            from ..fast.integrator import planar_rhs
        except ImportError:
            return None
        n = self.n
        bt, ht = self._torques(body_torque, hinge_torque)
        fm = FastModel.from_arrays(self.spacecraft.arrays, formulation)
        data = fm.create_data()
        dense = fm.formulation == "dense"
        args = (dense, fm.props, fm.omega, data.ws, fm.a, fm.b, fm.W, data.Mw,
                np.ascontiguousarray(bt, dtype=float), np.ascontiguousarray(ht, dtype=float),
                self.model == "exact")
        # first chunk from a cost model (~40 ns per body per evaluation), later ones timed
        first = int(0.1 / (4e-8 * (n * n if dense else n) + 3e-7))
        return CompiledRHS(planar_rhs, args, 2 * n, first_budget=first)

    def linearize(self, warn: bool = True, phi: np.ndarray | None = None) -> LinearModel:
        """The planar linear model in relative angles (Eq. 57), about ``phi`` (rad) or the
        equilibrium; see :func:`chainsat.linearize`."""
        from .linearization import linearize_planar

        return linearize_planar(self.spacecraft, phi, warn)

    def symbolic(self):
        """The planar chain in relative angles on CasADi symbols
        (:func:`chainsat.dynamics.casadi_planar.planar_dynamics`): all rate terms for ``exact``,
        Eq. (45) for ``paper``."""
        if self.model not in ("exact", "paper"):
            raise ModelError("model", self.model, "optimal control uses the 'exact' or the "
                             "'paper' (Eq. 45) model")
        from .casadi_planar import planar_dynamics

        return planar_dynamics(self.spacecraft.arrays, quadratic=self.model == "exact")

    def energy(self, y: np.ndarray) -> np.ndarray:
        y = np.atleast_2d(self.states(y))
        n = self.n
        if self.model in ("exact", "paper"):
            from . import recursive

            # a failed run's last states may be huge: h is then inf or NaN, which the results
            # treat as the end of the valid samples, not as a warning
            with np.errstate(over="ignore", invalid="ignore"):
                return np.atleast_1d(np.asarray(
                    recursive.jacobi_integral(self.spacecraft.arrays, y[:, :n], y[:, n:]),
                    dtype=float))
        return np.array([self.system.jacobi(yy[:n], yy[n:]) for yy in y])

    def energy_reference(self) -> float:
        return float(self.system.jacobi_reference)

    def _spatial_inputs(self, nt, body_torque, hinge_torque, body_force=None,
                        force_point=None):
        n = self.n
        bt, ht = self._torques(body_torque, hinge_torque)
        b3 = np.zeros((nt, n, 3))
        b3[:, :, 2] = np.broadcast_to(bt, (nt, n))
        if body_force is not None:  # the in-plane parts, as the planar equations take them
            from .loads import mass_centres, pack_wrenches

            f = np.array(_broadcast("body_force", body_force, (nt, n, 3), "N, body components"))
            f[..., 2] = 0.0
            p = None if force_point is None else np.array(
                _broadcast("force_point", force_point, (nt, n, 3), "m, body frame"))
            if p is not None:
                p[..., 2] = 0.0
            b3 = pack_wrenches(b3, f, p, mass_centres(self.spacecraft))
        return b3, np.broadcast_to(ht, (nt, n))[:, 1:]


def orbit_args(model: SpatialModel, orbit, mu: float, body_torque: np.ndarray,
               hinge_torque: np.ndarray, data) -> tuple:
    """The ``args`` of :func:`chainsat.dynamics.articulated.rhs_orbit_args` (the chain on a
    Keplerian orbit, true anomaly as the last state) for constant torques."""
    return (model.ints, model.props, float(orbit.rate), float(orbit.eccentricity), float(mu),
            float(orbit.radius), np.ascontiguousarray(body_torque, dtype=float),
            np.ascontiguousarray(hinge_torque, dtype=float), data.ws, data.IA, data.tmp,
            int(model.layout.size))


def _broadcast(name: str, value, shape: tuple[int, ...], unit: str) -> np.ndarray:
    """``value`` (None: zero) as an array of ``shape``, one per sample or one for all."""
    if value is None:
        return np.zeros(shape)
    arr = np.asarray(value, dtype=float)
    if arr.shape not in (shape, shape[1:]):  # no other broadcasting: it would hide mistakes
        raise ModelError(name, f"shape {arr.shape}", f"must be {shape[1:]} ({unit}), or "
                         f"{shape} per sample")
    return np.broadcast_to(arr, shape)


def dynamics_of(sc: Spacecraft, model: str = "exact", spatial: bool | None = None,
                paper_route: str = "lagrange") -> Dynamics:
    """The dynamics every analysis of ``sc`` calls.

    Parameters
    ----------
    sc : Spacecraft
    model : str
        ``exact`` (default), ``inverse-square`` or ``linear`` (Eq. 57, in three dimensions
        about the equilibrium in minimal coordinates) for either kind; ``paper`` (Eq. 45) for
        the planar chain.
    spatial : bool, optional
        The three-dimensional model (True), the planar one (False: the chain's projection on
        the orbit plane, as the paper's equations take it), or (None, default) the
        three-dimensional one exactly when the spacecraft needs it
        (:attr:`Spacecraft.needs_3d`: hinges other than revolute about t3, out-of-plane
        geometry or initial state, trees, eccentric orbits).
    paper_route : str
        For the planar ``paper`` model: ``lagrange`` or ``literal``.

    Returns
    -------
    Dynamics
        :class:`SpatialDynamics`, :class:`SpatialLinearDynamics` or :class:`PlanarDynamics`.

    Examples
    --------
    >>> dyn = dynamics_of(sc)                        # doctest: +SKIP
    >>> dydt = dyn.rhs(0.0, dyn.initial_state())     # doctest: +SKIP
    >>> dyn.linearize().modes()                      # doctest: +SKIP
    """
    if spatial is None:
        spatial = sc.needs_3d
    if spatial:
        if model == "linear":
            return SpatialLinearDynamics(sc)
        if model not in SPATIAL_MODELS:
            raise ModelError("model", model, "the three-dimensional model is 'exact', "
                             "'inverse-square' or 'linear' (the paper's Eq. 45 is planar)")
        return SpatialDynamics(sc, model)
    why = _not_planar(sc)
    if why:
        raise ModelError("spatial", False, f"the planar model cannot represent {sc.name}: "
                         f"{why}; use the three-dimensional model (spatial=None or True)")
    return PlanarDynamics(sc, model, paper_route)


def _not_planar(sc: Spacecraft) -> str:
    """Why the paper's planar equations cannot take ``sc`` at all ('' if they can; products of
    inertia and out-of-plane offsets are dropped with a warning, as the model file says)."""
    from ..model import SpatialInitialState

    if not sc.is_chain:
        return "it is a tree"
    bad = [f"{sc.body_names[k]}" for k, h in enumerate(sc.hinges, start=1) if not h.is_planar]
    if bad:
        return f"the hinges of {', '.join(bad)} are not revolute about t3"
    if isinstance(sc.initial, SpatialInitialState) and sc.needs_3d:
        return "its initial state leaves the orbit plane"
    return ""

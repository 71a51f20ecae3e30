"""The planar chain's equations in the paper's variables, one set per model.

The state is y = [theta (absolute angles phi_0p, rad), dtheta/dt (rad/s)]. Models:

``exact``
    All rate terms, gravity-gradient field (:mod:`chainsat.dynamics.exact`, O(N)).
``paper``
    Eq. (45), without the terms quadratic in the relative rates: by default
    ``exact.accelerations(quadratic=False)``, equal to Eq. (45) to round-off;
    ``paper_route="literal"`` evaluates :func:`chainsat.dynamics.paper.eq45_matrices` itself.
``inverse-square``
    The exact point-mass field on every body at its true position
    (:mod:`chainsat.dynamics.inverse_square`).
``linear``
    Eq. (57) with the hinge springs, dampers and gyroscopic terms of
    :func:`chainsat.linearize`, about phi_eq.

:class:`chainsat.dynamics.system.PlanarDynamics` puts these behind the common interface.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache, cached_property
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ModelError
from ..model import ChainArrays, Spacecraft
from . import exact, inverse_square, paper, recursive

if TYPE_CHECKING:
    from .linearization import LinearModel

MODELS = ("paper", "exact", "inverse-square", "linear")
Accel = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class PlanarEquations:
    """One model's equations in absolute angles and its conserved Jacobi integral."""

    name: str
    accel: Accel  # (theta, dtheta, body_u, hinge_u) -> d2theta/dt2
    jacobi: Callable[[np.ndarray, np.ndarray], float]
    reference: Callable[[], float]  # h at rest in equilibrium, computed when first asked
    quadratic: bool
    lin: LinearModel | None = None
    batched: bool = False  # accel and jacobi also take (nt, n) arrays of states
    route: str = "lagrange"  # paper_route (exact/paper); "literal" keeps Eq. (45) itself

    @cached_property
    def jacobi_reference(self) -> float:
        """The Jacobi integral at rest in the equilibrium, J."""
        return float(self.reference())


def vertical_is_equilibrium(arrays: ChainArrays) -> bool:
    """Whether the chain rests at phi = 0 exactly: every l and c along the body's axis 1 and
    no product of inertia I12, so that no gravity-gradient torque (Eq. 8) acts there and the
    hinge springs are relaxed."""
    return not (np.any(arrays.l[:, 1]) or np.any(arrays.c[:, 1])
                or np.any(arrays.Ip[:, 0, 1]) or np.any(arrays.Ip[:, 1, 0]))


def rest_energy(sc: Spacecraft) -> float:
    """The Jacobi integral of the exact equations at rest in the equilibrium, J, by the O(N)
    recursion (:func:`chainsat.dynamics.recursive.jacobi_integral`, the integral the runs
    record); the equilibrium is the vertical when :func:`vertical_is_equilibrium`, otherwise
    the planar linear model's (an O(N^2) search)."""
    from .linearization import linearize_planar

    arrays = sc.arrays
    n = arrays.n
    if vertical_is_equilibrium(arrays):
        theta_eq = np.zeros(n)
    else:
        theta_eq = np.cumsum(linearize_planar(sc, None, warn=False).phi_eq)
    return float(recursive.jacobi_integral(arrays, theta_eq[None, :], np.zeros((1, n)))[0])


def _q_theta(arrays, theta, dtheta, body_u, hinge_u):
    """Generalized forces on theta from inputs plus the hinge springs and dampers."""
    phi = np.diff(theta, prepend=0.0)
    dphi = np.diff(dtheta, prepend=0.0)
    hinge = hinge_u + exact.spring_damper_torques(arrays, phi, dphi)
    return exact.generalized_forces(body_u, hinge)


def planar_equations(sc: Spacecraft, model: str, paper_route: str = "lagrange"
                     ) -> PlanarEquations:
    """The equations of ``model`` for ``sc`` in absolute angles (see the module docstring).

    ``linear`` and the equilibrium come from the planar linear model
    (:func:`chainsat.dynamics.linearization.linearize_planar`)."""
    from .linearization import linearize_planar, require_circular

    arrays = sc.arrays
    n = arrays.n
    require_circular(sc)

    @cache
    def dense() -> exact.PlanarModel:  # (n, n) coefficients: only the routes that use them
        return exact.PlanarModel.from_arrays(arrays)

    if model in ("exact", "paper"):
        quadratic = model == "exact"
        if model == "paper" and paper_route == "literal":
            def accel(theta, dtheta, body_u, hinge_u):
                phi = np.diff(theta, prepend=0.0)
                dphi = np.diff(dtheta, prepend=0.0)
                M, G, f = paper.eq45_matrices(arrays, phi)
                hinge = hinge_u + exact.spring_damper_torques(arrays, phi, dphi)
                rhs = paper.total_external_torques(body_u)  # G_ET, G_ET^m (Eqs. 37, 39)
                rhs[1:] += hinge[1:]                       # G_H^(m-1,m) (Eq. 56c)
                return np.cumsum(np.linalg.solve(M, rhs - G @ dphi - f))
        else:
            def accel(theta, dtheta, body_u, hinge_u):
                q = _q_theta(arrays, theta, dtheta, body_u, hinge_u)
                return exact.accelerations(dense(), theta, dtheta, q, quadratic=quadratic)

        # nothing N x N is built here: a compiled run needs only the O(N) recursion
        return PlanarEquations(model, accel, lambda a, b: exact.jacobi_integral(dense(), a, b),
                               lambda: rest_energy(sc), quadratic,
                               batched=paper_route != "literal" or model == "exact",
                               route=paper_route if model == "paper" else "lagrange")

    pm = dense()
    T = exact.relative_to_absolute(n)
    lin = linearize_planar(sc, None, warn=False)
    theta_eq = T @ lin.phi_eq

    if model == "inverse-square":
        field = inverse_square.InverseSquareField.build(arrays, sc.orbit.planet.mu,
                                                        sc.orbit.radius)

        def accel(theta, dtheta, body_u, hinge_u):
            q = _q_theta(arrays, theta, dtheta, body_u, hinge_u)
            t = exact.planar_terms(pm, theta, dtheta)
            rhs = (q - t.gyro @ dtheta - t.quadratic
                   - inverse_square.potential_gradient(field, theta))
            return np.linalg.solve(t.M, rhs)

        h_eq = inverse_square.jacobi_integral(field, pm, theta_eq, np.zeros(n))
        return PlanarEquations(model, accel,
                               lambda a, b: inverse_square.jacobi_integral(field, pm, a, b),
                               lambda: h_eq, True)

    if model == "linear":
        Minv = np.linalg.inv(lin.M)
        MK, MD, MB = Minv @ lin.K, Minv @ (lin.C + lin.G), Minv @ lin.B

        def accel(theta, dtheta, body_u, hinge_u):
            x = np.diff(theta, prepend=0.0) - lin.phi_eq
            dx = np.diff(dtheta, prepend=0.0)
            u = np.concatenate([body_u, hinge_u[1:]])
            return np.cumsum(MB @ u - MK @ x - MD @ dx)

        def jac(theta, dtheta):
            x = np.diff(theta, prepend=0.0) - lin.phi_eq
            dx = np.diff(dtheta, prepend=0.0)
            return float(0.5 * dx @ lin.M @ dx + 0.5 * x @ lin.K @ x)

        return PlanarEquations(model, accel, jac, lambda: 0.0, False, lin)
    raise ModelError("model", model, f"must be one of {', '.join(MODELS)}")

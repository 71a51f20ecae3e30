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
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ModelError
from ..model import Spacecraft
from . import exact, inverse_square, paper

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
    jacobi_reference: float
    quadratic: bool
    lin: LinearModel | None = None
    batched: bool = False  # accel and jacobi also take (nt, n) arrays of states
    route: str = "lagrange"  # paper_route (exact/paper); "literal" keeps Eq. (45) itself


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
    pm = exact.PlanarModel.from_arrays(arrays)
    T = exact.relative_to_absolute(n)
    require_circular(sc)
    lin = linearize_planar(sc, None, warn=False)
    theta_eq = T @ lin.phi_eq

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
                return exact.accelerations(pm, theta, dtheta, q, quadratic=quadratic)

        return PlanarEquations(model, accel, lambda a, b: exact.jacobi_integral(pm, a, b),
                       exact.jacobi_integral(pm, theta_eq, np.zeros(n)), quadratic,
                       batched=paper_route != "literal" or model == "exact",
                       route=paper_route if model == "paper" else "lagrange")

    if model == "inverse-square":
        field = inverse_square.InverseSquareField.build(arrays, sc.orbit.planet.mu,
                                                        sc.orbit.radius)

        def accel(theta, dtheta, body_u, hinge_u):
            q = _q_theta(arrays, theta, dtheta, body_u, hinge_u)
            t = exact.planar_terms(pm, theta, dtheta)
            rhs = (q - t.gyro @ dtheta - t.quadratic
                   - inverse_square.potential_gradient(field, theta))
            return np.linalg.solve(t.M, rhs)

        return PlanarEquations(model, accel,
                       lambda a, b: inverse_square.jacobi_integral(field, pm, a, b),
                       inverse_square.jacobi_integral(field, pm, theta_eq, np.zeros(n)), True)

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

        return PlanarEquations(model, accel, jac, 0.0, False, lin)
    raise ModelError("model", model, f"must be one of {', '.join(MODELS)}")

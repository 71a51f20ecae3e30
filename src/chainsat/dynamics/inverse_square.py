"""The ``inverse-square`` model: the exact point-mass field on every body at its true position.

Assumptions (see ``docs/simulation.md``):

* As in the paper, the composite mass centre is held on the circular orbit of radius R with
  rate Omega = sqrt(mu / R^3). The small residual of the true net gravity force (of relative
  order (e/R)^2) is taken up by a constraint force distributed like a uniform acceleration
  field, m_p a; it does no virtual work on the attitude coordinates because
  sum_p m_p delta e_p = 0 (Eq. 5).
* Body p's mass centre is at r_p = R t1 + e_p (e_p from the composite mass centre, Eqs. 13-14).
  Its potential is MacCullagh's formula at its true distance and direction,

      V_p = -mu m_p / |r_p| - mu / (2 |r_p|^3) (tr I_p - 3 u_p . I_p u_p),   u_p = r_p / |r_p|,

  i.e. the point-mass force on its mass centre plus its own gravity-gradient torque evaluated
  at r_p, not at R t1.
* The kinetic energy is the exact model's, so in the orbiting frame the effective potential is
  V = sum_p V_p - 1/2 Omega^2 sum_p m_p |e_p|^2 (centrifugal), and the equations are those of
  :mod:`chainsat.dynamics.exact` with dV/dtheta replaced by the gradient of this V.

Expanding V_p to second order in e_p / R gives the gravity-gradient potential of the exact model,
so the two agree to O(e/R) as R grows. Large constants (-mu m / R) are removed analytically with
``expm1``/``log1p`` so the Jacobi integral keeps its precision.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import ChainArrays
from . import exact

_J = np.array([[0.0, -1.0], [1.0, 0.0]])


@dataclass(frozen=True)
class InverseSquareField:
    """Constants of the inverse-square model.

    Attributes
    ----------
    arrays : ChainArrays
    mu : float
        Gravitational parameter of the planet, m^3/s^2.
    radius : float
        Orbit radius R of the composite mass centre, m.
    v : (n, n, 2) array
        Mass-centre vectors v_pk (e_p = sum_k R(theta_k) v_pk).
    trace : (n,) array
        tr I_p = I11 + I22 + I33, kg m^2.
    """

    arrays: ChainArrays
    mu: float
    radius: float
    v: np.ndarray
    trace: np.ndarray

    @classmethod
    def build(cls, arrays: ChainArrays, mu: float, radius: float) -> InverseSquareField:
        """Precompute the constants for a chain on an orbit of radius ``radius`` (m)."""
        v = exact.mass_centre_vectors(arrays.m, arrays.l, arrays.c)
        trace = arrays.I33 + arrays.Ip[:, 0, 0] + arrays.Ip[:, 1, 1]
        return cls(arrays, float(mu), float(radius), v, trace)


def _rot(theta: np.ndarray) -> np.ndarray:
    cs, sn = np.cos(theta), np.sin(theta)
    return np.stack([np.stack([cs, -sn], -1), np.stack([sn, cs], -1)], -2)


def _positions(field: InverseSquareField, theta: np.ndarray):
    """e_p, R(theta_k), q_p = (|r_p|^2 - R^2)/R^2 and |r_p| for each body."""
    R = field.radius
    rot = _rot(theta)
    e = np.einsum("kab,pkb->pa", rot, field.v)
    q = (2.0 * R * e[:, 0] + np.sum(e * e, axis=1)) / R**2
    dist = R * np.sqrt(1.0 + q)
    return e, rot, q, dist


def potential(field: InverseSquareField, theta: np.ndarray) -> float:
    """Effective potential in the orbiting frame, constants removed, J.

    V = sum_p [-mu m_p (1/|r_p| - 1/R + x_p/R^2) - mu (tr I_p - 3 u_p.I_p u_p) / (2|r_p|^3)]
        - 1/2 Omega^2 sum_p m_p |e_p|^2,  x_p = e_p . t1.
    The removed terms -mu m_p / R and mu m_p x_p / R^2 are constant or sum to zero (Eq. 5).
    """
    a = field.arrays
    R, mu = field.radius, field.mu
    e, rot, q, dist = _positions(field, theta)
    # 1/|r| - 1/R + x/R^2 without cancellation: (1 + q)^(-1/2) - 1 + x/R, over R.
    point = (np.expm1(-0.5 * np.log1p(q)) + e[:, 0] / R) / R
    A = np.einsum("pab,pbc,pdc->pad", rot, a.Ip, rot)
    r = e.copy()
    r[:, 0] += R
    rAr = np.einsum("pa,pab,pb->p", r, A, r)
    macc = -mu * field.trace / (2.0 * dist**3) + 1.5 * mu * rAr / dist**5
    omega2 = mu / R**3
    cent = -0.5 * omega2 * np.sum(a.m * np.sum(e * e, axis=1))
    return float(np.sum(-mu * a.m * point + macc) + cent)


def potential_gradient(field: InverseSquareField, theta: np.ndarray) -> np.ndarray:
    """dV/dtheta of :func:`potential` (minus the generalized gravity torques), N m.

    dV/dtheta_k = sum_p f_p . (J R(theta_k) v_pk) + dW_k/dtheta_k, where f_p = dV/dr_p is the
    negative of the net force on body p in the orbiting frame (point mass minus the uniform
    part mu m_p t1 / R^2, MacCullagh correction, centrifugal) and
    dW_p/dtheta_p = -3 mu (J r_p) . (A_p r_p) / |r_p|^5 is body p's own gravity-gradient torque
    at its true position.
    """
    a = field.arrays
    R, mu = field.radius, field.mu
    e, rot, q, dist = _positions(field, theta)
    r = e.copy()
    r[:, 0] += R
    # mu m (r/|r|^3 - t1/R^2) - Omega^2 m e, with the large uniform part cancelled analytically.
    c3 = np.expm1(-1.5 * np.log1p(q)) / R**2  # R/|r|^3 - 1/R^2
    d3 = 1.0 / dist**3 - 1.0 / R**3
    f = mu * a.m[:, None] * (c3[:, None] * np.array([1.0, 0.0]) + d3[:, None] * e)
    A = np.einsum("pab,pbc,pdc->pad", rot, a.Ip, rot)
    Ar = np.einsum("pab,pb->pa", A, r)
    rAr = np.einsum("pa,pa->p", r, Ar)
    f = f + mu * (1.5 * field.trace[:, None] * r / dist[:, None] ** 5
                  - 7.5 * rAr[:, None] * r / dist[:, None] ** 7
                  + 3.0 * Ar / dist[:, None] ** 5)
    de = np.einsum("ab,kbc,pkc->pka", _J, rot, field.v)  # d e_p / d theta_k
    grad = np.einsum("pa,pka->k", f, de)
    Jr = r @ _J.T
    grad += -3.0 * mu * np.einsum("pa,pa->p", Jr, Ar) / dist**5
    return grad


def jacobi_integral(field: InverseSquareField, model: exact.PlanarModel, theta: np.ndarray,
                    dtheta: np.ndarray) -> float:
    """h = 1/2 theta'^T M theta' + V + springs (J), conserved without dampers or inputs."""
    P, _ = exact.coupling(model, theta)
    M = P + np.diag(model.arrays.I33)
    phi = np.diff(theta, prepend=0.0)
    springs = 0.5 * float(np.sum(model.arrays.k * phi**2))
    return float(0.5 * dtheta @ M @ dtheta) + potential(field, theta) + springs

"""First-principles planar equations of the chain (route 2), exact in the rates.

Derivation (independent of the paper; see ``docs/derivation.md``). Let theta_k be the absolute
pitch angle of body k from the local vertical (the paper's phi_0k) and psi_k = Omega t + theta_k
its inertial angle. The mass centre of body p sits at e_p = sum_k R(theta_k) v_pk from the
composite mass centre, with the fixed body-frame vectors

    v_pk = (H[p > k] - mu_k/m) l_k + (delta_pk - m_k/m) c_k,    mu_k = sum_{q > k} m_q,

so the inertial kinetic energy is T = 1/2 psi'^T M(theta) psi' with

    M_kj = I33_k delta_kj + P_kj,
    P_kj = a_kj cos(theta_j - theta_k) + b_kj sin(theta_j - theta_k),

a_kj = tr W_kj, b_kj = W_kj[1,0] - W_kj[0,1], W_kj = sum_p m_p v_pk v_pj^T (closed form in
:func:`mass_geometry`). The gravity-gradient potential (second-order field, with the
centrifugal part of T folded in) is

    V(theta) = 3 Omega^2 / 2 [ sum_k (R_k Ip_k R_k^T)_11 - sum_p m_p (e_p . t1)^2 ].

Lagrange's equations then give, with P'_kj = dP_kj/dtheta_j (antisymmetric),

    M theta'' + 2 Omega P' theta' + P' (theta' o theta') + dV/dtheta = Q,

where the middle term is the gyroscopic (Coriolis) coupling and the third the centripetal terms
quadratic in the relative rates that the paper drops. Q are generalized torques on the absolute
angles. Everything is O(N^2) per call; :mod:`chainsat.dynamics.recursive` gives O(N).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import ChainArrays


def suffix_masses(m: np.ndarray) -> np.ndarray:
    """mu_k = sum_{q > k} m_q, the mass outboard of body k (the paper's mu_i, Eq. 23)."""
    return np.concatenate([np.cumsum(m[::-1])[::-1][1:], [0.0]])


def mass_geometry(m: np.ndarray, l: np.ndarray, c: np.ndarray) -> np.ndarray:
    """W_kj = sum_p m_p v_pk v_pj^T, shape (n, n, 2, 2), in closed form.

    The scalar sums over p of the coefficients of v_pk are
    S_ll[k, j] = mu_max(k,j) - mu_k mu_j / m, S_lc[k, j] = m_j (H[j > k] - mu_k / m),
    S_cc[k, j] = m_k delta_kj - m_k m_j / m.
    """
    n = m.shape[0]
    total = m.sum()
    mu = suffix_masses(m)
    idx = np.arange(n)
    s_ll = mu[np.maximum.outer(idx, idx)] - np.outer(mu, mu) / total
    s_lc = m[None, :] * ((idx[None, :] > idx[:, None]) - mu[:, None] / total)
    s_cc = np.diag(m) - np.outer(m, m) / total
    ll = np.einsum("ka,jb->kjab", l, l)
    lc = np.einsum("ka,jb->kjab", l, c)
    cl = np.einsum("ka,jb->kjab", c, l)
    cc = np.einsum("ka,jb->kjab", c, c)
    return (s_ll[..., None, None] * ll + s_lc[..., None, None] * lc
            + s_lc.T[..., None, None] * cl + s_cc[..., None, None] * cc)


@dataclass(frozen=True)
class PlanarModel:
    """Precomputed constant part of the planar equations (the 'model' of a model/data split).

    Build with :meth:`from_arrays`; the per-call functions below only read it.
    """

    arrays: ChainArrays
    W: np.ndarray  # (n, n, 2, 2)
    a: np.ndarray  # (n, n) symmetric
    b: np.ndarray  # (n, n) antisymmetric

    @classmethod
    def from_arrays(cls, arrays: ChainArrays) -> PlanarModel:
        """Precompute W, a, b for a chain."""
        W = mass_geometry(arrays.m, arrays.l, arrays.c)
        a = W[..., 0, 0] + W[..., 1, 1]
        b = W[..., 1, 0] - W[..., 0, 1]
        return cls(arrays, W, a, b)

    @property
    def n(self) -> int:
        """Number of bodies."""
        return self.arrays.n


@dataclass(frozen=True)
class PlanarTerms:
    """The terms of the equations of motion at one state, in absolute angles theta.

    ``M theta'' + gyro @ theta' + quadratic + gravity = Q`` where ``gyro = 2 Omega P'``.
    """

    M: np.ndarray
    gyro: np.ndarray
    quadratic: np.ndarray
    gravity: np.ndarray


def _rows(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First row r_k of R(theta_k) and its derivative r'_k."""
    cs, sn = np.cos(theta), np.sin(theta)
    return np.stack([cs, -sn], axis=-1), np.stack([-sn, -cs], axis=-1)


def coupling(model: PlanarModel, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """P(theta) and P'(theta) = dP_kj / dtheta_j."""
    delta = theta[None, :] - theta[:, None]
    cs, sn = np.cos(delta), np.sin(delta)
    return model.a * cs + model.b * sn, model.b * cs - model.a * sn


def gravity_torque_gradient(model: PlanarModel, theta: np.ndarray) -> np.ndarray:
    """dV/dtheta of the gravity-gradient potential (minus the gravity torques), N m."""
    r, dr = _rows(theta)
    w2 = 3.0 * model.arrays.omega**2
    trans = np.einsum("ka,kjab,jb->k", dr, model.W, r)
    rot = np.einsum("ka,kab,kb->k", dr, model.arrays.Ip, r)
    return w2 * (rot - trans)


def potential(model: PlanarModel, theta: np.ndarray) -> float:
    """Gravity-gradient potential V(theta) (constants dropped), J."""
    r, _ = _rows(theta)
    w2 = 1.5 * model.arrays.omega**2
    trans = np.einsum("ka,kjab,jb->", r, model.W, r)
    rot = np.einsum("ka,kab,kb->", r, model.arrays.Ip, r)
    return float(w2 * (rot - trans))


def potential_hessian(model: PlanarModel, theta: np.ndarray) -> np.ndarray:
    """d^2 V / dtheta^2, the stiffness in absolute angles, N m/rad."""
    r, dr = _rows(theta)
    w2 = 3.0 * model.arrays.omega**2
    H = -w2 * np.einsum("ka,kjab,jb->kj", dr, model.W, dr)
    # d r'_k / d theta_k = -r_k.
    diag_trans = -np.einsum("ka,kjab,jb->k", -r, model.W, r)
    diag_rot = np.einsum("ka,kab,kb->k", -r, model.arrays.Ip, r) + np.einsum(
        "ka,kab,kb->k", dr, model.arrays.Ip, dr)
    H[np.diag_indices_from(H)] += w2 * (diag_trans + diag_rot)
    return H


def planar_terms(model: PlanarModel, theta: np.ndarray, dtheta: np.ndarray) -> PlanarTerms:
    """All terms of the exact planar equations at (theta, dtheta/dt).

    Parameters
    ----------
    model : PlanarModel
    theta : (n,) absolute angles phi_0p, rad.
    dtheta : (n,) absolute rates, rad/s.
    """
    P, dP = coupling(model, theta)
    M = P + np.diag(model.arrays.I33)
    return PlanarTerms(
        M=M,
        gyro=2.0 * model.arrays.omega * dP,
        quadratic=dP @ (dtheta * dtheta),
        gravity=gravity_torque_gradient(model, theta),
    )


def relative_to_absolute(n: int) -> np.ndarray:
    """T with theta = T phi (Eq. 47): lower-triangular ones."""
    return np.tril(np.ones((n, n)))


def hinge_forces_to_absolute(q_phi: np.ndarray) -> np.ndarray:
    """Generalized forces on relative angles -> on absolute angles, Q_theta = T^-T Q_phi."""
    q = np.array(q_phi, dtype=float)
    q[..., :-1] -= q_phi[..., 1:]
    return q


def spring_damper_torques(arrays: ChainArrays, phi: np.ndarray, dphi: np.ndarray) -> np.ndarray:
    """Hinge spring and damper torques on the relative angles, -k phi - d dphi (N m)."""
    return -arrays.k * phi - arrays.d * dphi


def generalized_forces(body_torque: np.ndarray, hinge_torque: np.ndarray) -> np.ndarray:
    """Q_theta from external torques G_E^p on each body and hinge torques G_H^(n-1,n).

    ``hinge_torque[n]`` acts on B_n and its reaction on B_(n-1); ``hinge_torque[0]`` is ignored.
    """
    tau = np.array(hinge_torque, dtype=float)
    tau[..., 0] = 0.0
    return body_torque + hinge_forces_to_absolute(tau)


def accelerations(
    model: PlanarModel,
    theta: np.ndarray,
    dtheta: np.ndarray,
    q_theta: np.ndarray,
    quadratic: bool = True,
) -> np.ndarray:
    """Absolute angular accelerations d^2 theta/dt^2 (rad/s^2).

    ``quadratic=False`` drops the centripetal terms quadratic in the rates, which is the
    paper's Eq. (45); ``True`` is the exact model. Spring/damper torques must be in ``q_theta``.
    """
    t = planar_terms(model, theta, dtheta)
    rhs = q_theta - t.gyro @ dtheta - t.gravity
    if quadratic:
        rhs = rhs - t.quadratic
    return np.linalg.solve(t.M, rhs)


def jacobi_integral(model: PlanarModel, theta: np.ndarray, dtheta: np.ndarray) -> float:
    """Energy in the orbiting frame, h = 1/2 theta'^T M theta' + V + springs (J).

    Conserved by the exact model without dampers or inputs (the Lagrangian is autonomous).
    """
    P, _ = coupling(model, theta)
    M = P + np.diag(model.arrays.I33)
    phi = np.diff(theta, prepend=0.0)
    springs = 0.5 * float(np.sum(model.arrays.k * phi**2))
    return float(0.5 * dtheta @ M @ dtheta) + potential(model, theta) + springs


def mass_centre_vectors(m: np.ndarray, l: np.ndarray, c: np.ndarray) -> np.ndarray:
    """v_pk, shape (n, n, 2): e_p = sum_k R(theta_k) v_pk, body p's mass centre from the
    composite mass centre (the paper's e_p, Eqs. 13-14). O(N^2) memory; for diagnostics."""
    n = m.shape[0]
    total = m.sum()
    mu = suffix_masses(m)
    idx = np.arange(n)
    alpha = (idx[:, None] > idx[None, :]) - mu[None, :] / total
    beta = np.eye(n) - m[None, :] / total
    return alpha[..., None] * l[None, :, :] + beta[..., None] * c[None, :, :]


def mass_centres(m: np.ndarray, l: np.ndarray, c: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """e_p in the orbital frame (t1, t2 components), shape (..., n, 2), for angles theta."""
    v = mass_centre_vectors(m, l, c)
    cs, sn = np.cos(theta), np.sin(theta)
    x = np.einsum("...k,pk->...p", cs, v[..., 0]) - np.einsum("...k,pk->...p", sn, v[..., 1])
    y = np.einsum("...k,pk->...p", sn, v[..., 0]) + np.einsum("...k,pk->...p", cs, v[..., 1])
    return np.stack([x, y], axis=-1)

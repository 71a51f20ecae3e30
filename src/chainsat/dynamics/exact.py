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
The per-state functions also accept a batch of states, shape (..., n), e.g. a trajectory.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import check_memory
from ..model import ChainArrays


def suffix_masses(m: np.ndarray) -> np.ndarray:
    """mu_k = sum_{q > k} m_q, the mass outboard of body k (the paper's mu_i, Eq. 23).

    Parameters
    ----------
    m : (n,) array
        Body masses, kg.

    Returns
    -------
    (n,) array
        Outboard masses, kg; the last entry is 0.
    """
    return np.concatenate([np.cumsum(m[::-1])[::-1][1:], [0.0]])


#: Peak bytes of :func:`mass_geometry` per pair of bodies (measured: about 32 float arrays of
#: shape (n, n) alive at once).
DENSE_BYTES_PER_PAIR = 32 * 8


def mass_geometry(m: np.ndarray, l: np.ndarray, c: np.ndarray) -> np.ndarray:
    """W_kj = sum_p m_p v_pk v_pj^T, shape (n, n, 2, 2), in closed form.

    The scalar sums over p of the coefficients of v_pk are
    S_ll[k, j] = mu_max(k,j) - mu_k mu_j / m, S_lc[k, j] = m_j (H[j > k] - mu_k / m),
    S_cc[k, j] = m_k delta_kj - m_k m_j / m.
    """
    n = m.shape[0]
    # about 32 (n, n) float arrays at the peak (the four 2x2 blocks and their products)
    check_memory(DENSE_BYTES_PER_PAIR * n * n, "body", f"{n} bodies",
                 "the planar equations' dense N x N coefficients (Eq. 45)")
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
    """The translational part of the mass matrix and its angle derivative.

    Parameters
    ----------
    model : PlanarModel
    theta : (n,) array
        Absolute angles, rad.

    Returns
    -------
    P, dP : (n, n) arrays
        P_kj = a_kj cos(theta_j - theta_k) + b_kj sin(theta_j - theta_k) (kg m^2, symmetric)
        and P'_kj = dP_kj / dtheta_j (antisymmetric).
    """
    delta = theta[..., None, :] - theta[..., :, None]
    cs, sn = np.cos(delta), np.sin(delta)
    return model.a * cs + model.b * sn, model.b * cs - model.a * sn


def gravity_torque_gradient(model: PlanarModel, theta: np.ndarray) -> np.ndarray:
    """Gradient of the gravity-gradient potential: minus the gravity torques.

    Parameters
    ----------
    model : PlanarModel
    theta : (n,) array
        Absolute angles, rad.

    Returns
    -------
    (n,) array
        dV/dtheta_k, N m (translational tidal part and each body's own Eq. (8) torque).
    """
    r, dr = _rows(theta)
    w2 = 3.0 * model.arrays.omega**2
    trans = np.einsum("...ka,kjab,...jb->...k", dr, model.W, r)
    rot = np.einsum("...ka,kab,...kb->...k", dr, model.arrays.Ip, r)
    return w2 * (rot - trans)


def potential(model: PlanarModel, theta: np.ndarray) -> float:
    """Gravity-gradient potential with the centrifugal part folded in.

    Parameters
    ----------
    model : PlanarModel
    theta : (n,) array
        Absolute angles, rad.

    Returns
    -------
    float
        V(theta) = 3 Omega^2/2 [sum_k (R_k Ip_k R_k^T)_11 - sum_p m_p (e_p . t1)^2], J
        (constants dropped).
    """
    r, _ = _rows(theta)
    w2 = 1.5 * model.arrays.omega**2
    trans = np.einsum("...ka,kjab,...jb->...", r, model.W, r)
    rot = np.einsum("...ka,kab,...kb->...", r, model.arrays.Ip, r)
    value = w2 * (rot - trans)
    return float(value) if np.ndim(value) == 0 else value


def potential_hessian(model: PlanarModel, theta: np.ndarray) -> np.ndarray:
    """Hessian of the potential: the gravity-gradient stiffness in absolute angles.

    Parameters
    ----------
    model : PlanarModel
    theta : (n,) array
        Absolute angles, rad (need not be an equilibrium).

    Returns
    -------
    (n, n) array
        d^2 V / dtheta_k dtheta_j, N m/rad, symmetric. About phi = 0 on the vertical,
        T^T H T is the paper's 3 Omega^2 K (Eq. 55).
    """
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
    theta : (n,) array
        Absolute angles phi_0p, rad.
    dtheta : (n,) array
        Absolute rates relative to the orbital frame, rad/s.

    Returns
    -------
    PlanarTerms
        ``M theta'' + gyro @ theta' + quadratic + gravity = Q_theta``.
    """
    P, dP = coupling(model, theta)
    M = P + np.diag(model.arrays.I33)
    return PlanarTerms(
        M=M,
        gyro=2.0 * model.arrays.omega * dP,
        quadratic=_matvec(dP, dtheta * dtheta),
        gravity=gravity_torque_gradient(model, theta),
    )


def _matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """A @ x over any leading batch axes."""
    return (A @ x[..., None])[..., 0]


def relative_to_absolute(n: int) -> np.ndarray:
    """The matrix T of Eq. (47), theta = T phi (lower-triangular ones).

    Parameters
    ----------
    n : int
        Number of bodies.

    Returns
    -------
    (n, n) array
    """
    return np.tril(np.ones((n, n)))


def hinge_forces_to_absolute(q_phi: np.ndarray) -> np.ndarray:
    """Generalized forces on relative angles to absolute angles, Q_theta = T^-T Q_phi.

    Parameters
    ----------
    q_phi : (..., n) array
        Torques conjugate to the relative angles phi, N m.

    Returns
    -------
    (..., n) array
        Q_theta_k = Q_phi_k - Q_phi_(k+1): a hinge torque acts on B_k and reacts on B_(k-1).
    """
    q = np.array(q_phi, dtype=float)
    q[..., :-1] -= q_phi[..., 1:]
    return q


def spring_damper_torques(arrays: ChainArrays, phi: np.ndarray, dphi: np.ndarray) -> np.ndarray:
    """Hinge spring and damper torques on the relative angles.

    Parameters
    ----------
    arrays : ChainArrays
    phi, dphi : (n,) arrays
        Relative angles (rad) and rates (rad/s).

    Returns
    -------
    (n,) array
        -k phi - d dphi, N m (entry 0 is zero: B0 has no inboard hinge).
    """
    return -arrays.k * phi - arrays.d * dphi


def generalized_forces(body_torque: np.ndarray, hinge_torque: np.ndarray) -> np.ndarray:
    """Generalized forces on the absolute angles from body and hinge torques.

    Parameters
    ----------
    body_torque : (..., n) array
        External torques G_E^p . t3 on each body, N m (Eq. 37).
    hinge_torque : (..., n) array
        G_H^(n-1,n) . t3 (Eq. 56c): entry n acts on B_n, its reaction on B_(n-1); entry 0 is
        ignored.

    Returns
    -------
    (..., n) array
        Q_theta, N m. T^T Q_theta is the right side of Eq. (45)/(57b).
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
    """Absolute angular accelerations of the planar chain.

    Parameters
    ----------
    model : PlanarModel
    theta, dtheta : (n,) arrays
        Absolute angles (rad) and rates (rad/s).
    q_theta : (n,) array
        Generalized forces on the absolute angles, N m (include spring/damper torques).
    quadratic : bool
        Keep the centripetal terms quadratic in the rates (exact model); ``False`` gives the
        paper's Eq. (45).

    Returns
    -------
    (n,) array
        d^2 theta / dt^2, rad/s^2.
    """
    t = planar_terms(model, theta, dtheta)
    rhs = q_theta - _matvec(t.gyro, dtheta) - t.gravity
    if quadratic:
        rhs = rhs - t.quadratic
    return np.linalg.solve(t.M, rhs[..., None])[..., 0]


def jacobi_integral(model: PlanarModel, theta: np.ndarray, dtheta: np.ndarray) -> float:
    """The Jacobi integral: energy in the orbiting frame.

    Parameters
    ----------
    model : PlanarModel
    theta, dtheta : (n,) arrays
        Absolute angles (rad) and rates (rad/s).

    Returns
    -------
    float
        h = 1/2 theta'^T M theta' + V + 1/2 sum k_n phi_n^2, J. Conserved by the exact model
        without dampers or inputs (the Lagrangian is autonomous in the orbiting frame).
    """
    P, _ = coupling(model, theta)
    M = P + np.diag(model.arrays.I33)
    phi = np.diff(theta, prepend=0.0)
    springs = 0.5 * np.sum(model.arrays.k * phi**2, axis=-1)
    value = 0.5 * np.sum(dtheta * _matvec(M, dtheta), axis=-1) + potential(model, theta) + springs
    return float(value) if np.ndim(value) == 0 else value


def mass_centre_vectors(m: np.ndarray, l: np.ndarray, c: np.ndarray) -> np.ndarray:
    """v_pk, shape (n, n, 2): e_p = sum_k R(theta_k) v_pk, body p's mass centre from the
    composite mass centre (the paper's e_p, Eqs. 13-14). O(N^2) memory; for diagnostics."""
    n = m.shape[0]
    # about 32 (n, n) float arrays at the peak (the four 2x2 blocks and their products)
    check_memory(DENSE_BYTES_PER_PAIR * n * n, "body", f"{n} bodies",
                 "the planar equations' dense N x N coefficients (Eq. 45)")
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

"""In-plane hinge constraint forces along a trajectory, two independent ways.

Both functions return, for every hinge O_n (n = 1..N), the force F_H^(n-1,n) that the inboard
body B_(n-1) exerts on the outboard sub-chain B_n..B_N at O_n, as (t1, t2) components in the
orbital frame (t1 radial/local vertical, t2 along track), N. The paper writes the reaction,
F_H^(i+1,i) = -F_H^(i,i+1) with i = n - 1; no external forces act at the hinges (F_E^n = 0).

* :func:`eq31_forces` codes Eq. (31) with the paper's geometry (Eqs. 23, 29, 49, 50), its
  H1/H2 sums as index masks over all samples at once.
  Eq. (31) inherits the paper's neglect of the terms quadratic in the rates (Sec. II).
* :func:`newton_euler_forces` sums Newton's law over the outboard sub-chain in the orbiting
  frame from first principles: F = sum_(n>i) m_n [e_n'' + 2 Omega t3 x e_n' - 3 Omega^2
  (e_n . t1) t1] (the orbit's centripetal acceleration and the gravity-gradient (tidal)
  force combined, Eq. 4), with e_n'' including the centripetal terms -theta_k'^2 R_k v_nk unless
  ``quadratic=False``.
"""

from __future__ import annotations

import numpy as np

from ..dynamics import exact, recursive
from ..model import ChainArrays

_J = np.array([[0.0, -1.0], [1.0, 0.0]])


def eq31_forces(arrays: ChainArrays, phi: np.ndarray, dphi: np.ndarray,
                ddphi: np.ndarray) -> np.ndarray:
    """Hinge forces F_H^(i,i+1) = -F_H^(i+1,i) from Eq. (31), over all samples at once.

    -F_H^(i+1,i) = sum_p dOmega_p M'_ip x t3 + 2 Omega sum_p Omega_p M'_ip
                   - 3 Omega^2 (delta_i . t1) t1                                      (31)
    M'_ip = M_ip - mu_i M_0p / m (Eq. 29), with the geometry of Eqs. (23), (49), (50):
    l_pn = sum_i H1(i - p) H2(i - n) l_i (the l_i with p <= i < n), c_pn = l_pn + H1(n - p) c_n,
    M_ip = -sum_n H2(i - n) m_n c_pn (the n > i), mu_i = sum_n H2(i - n) m_n and
    delta_i = sum_n H2(i - n) m_n e_n. The selection-function sums are evaluated as prefix and
    suffix sums over the bodies, vectorized over time (O(N^2) per sample, time chunked so that
    memory stays bounded); the tests hold them against the per-sample transcription
    :func:`chainsat.dynamics.paper.geometry`.

    Parameters
    ----------
    arrays : ChainArrays
    phi, dphi, ddphi : (nt, n) arrays
        Relative angles phi_p (rad), Omega_p = dphi_p/dt (rad/s), dOmega_p/dt (rad/s^2).

    Returns
    -------
    (nt, n - 1, 2) array
        Row n - 1 is hinge O_n; components along t1, t2, N.
    """
    phi, dphi, ddphi = (np.atleast_2d(np.asarray(x, float)) for x in (phi, dphi, ddphi))
    nt, n = phi.shape
    out = np.zeros((nt, n - 1, 2))
    chunk = max(1, 2_000_000 // (n * n))
    for start in range(0, nt, chunk):
        k = slice(start, start + chunk)
        out[k] = _eq31_chunk(arrays, phi[k], dphi[k], ddphi[k])
    return out


def _eq31_chunk(arrays: ChainArrays, phi: np.ndarray, dphi: np.ndarray,
                ddphi: np.ndarray) -> np.ndarray:
    n = phi.shape[1]
    N = n - 1
    m_n = np.asarray(arrays.m, float)
    w = arrays.omega
    idx = np.arange(n)
    theta = np.cumsum(phi, axis=1)  # phi_0p (Eq. 47)
    cs, sn = np.cos(theta), np.sin(theta)
    l, c = np.asarray(arrays.l, float), np.asarray(arrays.c, float)
    l_t = np.stack([cs * l[:, 0] - sn * l[:, 1], sn * l[:, 0] + cs * l[:, 1]], axis=-1)
    c_t = np.stack([cs * c[:, 0] - sn * c[:, 1], sn * c[:, 0] + cs * c[:, 1]], axis=-1)
    # l_pn (Eq. 49) = P_n - P_p for p < n, with P_k = sum_(i < k) l_i
    P = np.concatenate([np.zeros_like(l_t[:, :1]), np.cumsum(l_t, axis=1)], axis=1)[:, :n]
    later = (idx[None, :] > idx[:, None])[None, :, :, None]  # [p, n]: n > p
    ell = np.where(later, P[:, None, :, :] - P[:, :, None, :], 0.0)
    # c_pn = l_pn + H1(n - p) c_n for n >= 1
    cpn = ell + ((idx[None, :] >= idx[:, None]) & (idx[None, :] >= 1))[None, :, :, None] \
        * c_t[:, None, :, :]
    # M_ip = -sum_(n > i) m_n c_pn (Eq. 50): a suffix sum over n, read at n = i + 1
    weighted = (m_n * (idx >= 1))[None, None, :, None] * cpn
    suffix = np.cumsum(weighted[:, :, ::-1], axis=2)[:, :, ::-1]  # [t, p, j] = sum_(n >= j)
    M = -np.swapaxes(suffix[:, :, 1:], 1, 2)  # [t, i, p], i = 0..N-1
    mu = np.cumsum(m_n[::-1])[::-1][1:]  # mu_i = sum_(n > i) m_n (Eq. 23), i = 0..N-1
    Mp = M - (mu[None, :, None, None] / m_n.sum()) * M[:, :1]  # M'_ip (Eq. 29)
    cross = np.stack([Mp[..., 1], -Mp[..., 0]], axis=-1)  # M'_ip x t3
    e = exact.mass_centres(arrays.m, arrays.l, arrays.c, theta)  # (nt, n, 2)
    em = m_n[None, :, None] * e
    delta = np.cumsum(em[:, ::-1], axis=1)[:, ::-1][:, 1:N + 1]  # sum_(n > i) m_n e_n
    out = np.einsum("tp,tipx->tix", ddphi, cross) + 2.0 * w * np.einsum("tp,tipx->tix", dphi, Mp)
    out[..., 0] -= 3.0 * w**2 * delta[..., 0]
    return out


def newton_euler_forces(arrays: ChainArrays, theta: np.ndarray, dtheta: np.ndarray,
                        ddtheta: np.ndarray, quadratic: bool = True) -> np.ndarray:
    """Hinge forces F_H^(i,i+1) from Newton's law for the outboard sub-chain (first principles).

    e_n = sum_k R(theta_k) v_nk, e_n' = sum_k theta_k' J R_k v_nk,
    e_n'' = sum_k (theta_k'' J R_k v_nk - theta_k'^2 R_k v_nk) (derivatives in the orbiting
    frame), and F_H^(i,i+1) = sum_(n>i) m_n [e_n'' + 2 Omega t3 x e_n' - 3 Omega^2 (e_n.t1) t1].
    O(N) per sample: e_n and its derivatives come from prefix sums over the bodies
    (:func:`chainsat.dynamics.recursive.mass_centre_kinematics`), the force from a suffix sum.

    Parameters
    ----------
    arrays : ChainArrays
    theta, dtheta, ddtheta : (nt, n) arrays
        Absolute angles phi_0p (rad), rates (rad/s), accelerations (rad/s^2).
    quadratic : bool
        Keep the centripetal terms -theta_k'^2 R_k v_nk (exact); ``False`` drops them as the
        paper does.

    Returns
    -------
    (nt, n - 1, 2) array, components along t1, t2, N.
    """
    theta, dtheta, ddtheta = (np.atleast_2d(np.asarray(x, float))
                              for x in (theta, dtheta, ddtheta))
    w = arrays.omega
    # O(N) per sample: e_n, e_n', e_n'' by prefix sums over the bodies (no (n, n) vectors v_nk)
    e, de, dde = recursive.mass_centre_kinematics(arrays, theta, dtheta, ddtheta, quadratic)
    acc = dde + 2.0 * w * de @ _J.T
    acc[..., 0] -= 3.0 * w**2 * e[..., 0]
    per_body = arrays.m[None, :, None] * acc
    # suffix sums over the outboard bodies n > i
    suffix = np.cumsum(per_body[:, ::-1], axis=1)[:, ::-1]
    return suffix[:, 1:]


def centripetal_forces(arrays: ChainArrays, theta: np.ndarray,
                       dtheta: np.ndarray) -> np.ndarray:
    """The part of the hinge force that Eq. (31) omits: -sum_(n>i) m_n sum_k theta_k'^2 R_k v_nk.

    Exact Newton-Euler force = Eq. (31) + this, at the same accelerations.
    """
    theta = np.atleast_2d(theta)
    zero = np.zeros_like(theta)
    return (newton_euler_forces(arrays, theta, dtheta, zero, quadratic=True)
            - newton_euler_forces(arrays, theta, dtheta, zero, quadratic=False))

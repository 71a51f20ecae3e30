"""In-plane hinge constraint forces along a trajectory, two independent ways.

Both functions return, for every hinge O_n (n = 1..N), the force F_H^(n-1,n) that the inboard
body B_(n-1) exerts on the outboard sub-chain B_n..B_N at O_n, as (t1, t2) components in the
orbital frame (t1 radial/local vertical, t2 along track), N. The paper writes the reaction,
F_H^(i+1,i) = -F_H^(i,i+1) with i = n - 1; no external forces act at the hinges (F_E^n = 0).

* :func:`eq31_forces` codes Eq. (31) literally with the paper's geometry (Eqs. 23, 29, 50).
  Eq. (31) inherits the paper's neglect of the terms quadratic in the rates (Sec. II).
* :func:`newton_euler_forces` sums Newton's law over the outboard sub-chain in the orbiting
  frame from first principles: F = sum_(n>i) m_n [e_n'' + 2 Omega t3 x e_n' - 3 Omega^2
  (e_n . t1) t1] (the orbit's centripetal acceleration and the gravity-gradient (tidal)
  force combined, Eq. 4), with e_n'' including the centripetal terms -theta_k'^2 R_k v_nk unless
  ``quadratic=False``.
"""

from __future__ import annotations

import numpy as np

from ..dynamics import exact, paper, recursive
from ..model import ChainArrays

_J = np.array([[0.0, -1.0], [1.0, 0.0]])


def eq31_forces(arrays: ChainArrays, phi: np.ndarray, dphi: np.ndarray,
                ddphi: np.ndarray) -> np.ndarray:
    """Hinge forces F_H^(i,i+1) = -F_H^(i+1,i) from Eq. (31), coded literally.

    -F_H^(i+1,i) = sum_p dOmega_p M'_ip x t3 + 2 Omega sum_p Omega_p M'_ip
                   - 3 Omega^2 (delta_i . t1) t1                                      (31)
    M'_ip = M_ip - mu_i M_0p / m (Eq. 29); M_ip, mu_i from Eq. (23)/(50) via
    :func:`chainsat.dynamics.paper.geometry`; delta_i = sum_n H2(i - n) m_n e_n (Eq. 23) with
    e_n from :func:`chainsat.dynamics.exact.mass_centres`.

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
    N = n - 1
    m = arrays.m.sum()
    w = arrays.omega
    theta = np.cumsum(phi, axis=1)
    e = exact.mass_centres(arrays.m, arrays.l, arrays.c, theta)  # (nt, n, 2)
    out = np.zeros((nt, N, 2))
    for k in range(nt):
        g = paper.geometry(arrays, phi[k])
        for i in range(N):
            Mp = g.M[i] - g.mu[i] * g.M[0] / m  # M'_ip (Eq. 29), (n, 3)
            delta = sum((paper.H2(i - q) * arrays.m[q] * e[k, q] for q in range(1, N + 1)),
                        np.zeros(2))
            cross = np.stack([Mp[:, 1], -Mp[:, 0]], axis=-1)  # M'_ip x t3
            f = ddphi[k] @ cross + 2.0 * w * dphi[k] @ Mp[:, :2]
            f[0] -= 3.0 * w**2 * delta[0]
            out[k, i] = f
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

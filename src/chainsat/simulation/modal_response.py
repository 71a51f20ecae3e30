"""Closed-form response of the linear model (Eq. 57) by modal superposition.

For ``M x'' + (C + G) x' + K x = B u`` with constant u:

* without dampers and gyroscopic terms (C = G = 0, the paper's Eq. 57) the classical normal
  modes: K phi_k = w_k^2 M phi_k, mass-normalised (Phi^T M Phi = I), q = Phi^T M x,
  f = Phi^T B u, and per mode
  q_k(t) = f_k / w_k^2 + (q_k(0) - f_k / w_k^2) cos w_k t + q_k'(0) / w_k sin w_k t
  (cosh/sinh for w_k^2 < 0, polynomial for w_k = 0);
* otherwise the complex modes of the first-order system z' = A z + b (z = [x, x']):
  z(t) = V [e^(lambda t) c + (e^(lambda t) - 1)/lambda d], c = V^-1 z(0), d = V^-1 b.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from ..linear import LinearModel


def _normal_modes(lin: LinearModel, t: np.ndarray, x0: np.ndarray, v0: np.ndarray,
                  u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    w2, Phi = sla.eigh(lin.K, lin.M)  # Phi^T M Phi = I
    q0, dq0 = Phi.T @ lin.M @ x0, Phi.T @ lin.M @ v0
    f = Phi.T @ (lin.B @ u)
    tt = t[:, None]
    q = np.empty((len(t), len(w2)))
    dq = np.empty_like(q)
    scale = np.max(np.abs(w2)) if np.any(w2) else 1.0
    for k, lam in enumerate(w2):
        if abs(lam) <= 1e-14 * scale:  # rigid-body mode: uniform acceleration f_k
            q[:, k] = q0[k] + dq0[k] * t + 0.5 * f[k] * t**2
            dq[:, k] = dq0[k] + f[k] * t
            continue
        static = f[k] / lam
        a = q0[k] - static
        if lam > 0:
            w = np.sqrt(lam)
            c, s = np.cos(w * tt[:, 0]), np.sin(w * tt[:, 0])
            q[:, k] = static + a * c + dq0[k] / w * s
            dq[:, k] = -a * w * s + dq0[k] * c
        else:
            g = np.sqrt(-lam)
            c, s = np.cosh(g * tt[:, 0]), np.sinh(g * tt[:, 0])
            q[:, k] = static + a * c + dq0[k] / g * s
            dq[:, k] = a * g * s + dq0[k] * c
    return q @ Phi.T, dq @ Phi.T


def _complex_modes(lin: LinearModel, t: np.ndarray, x0: np.ndarray, v0: np.ndarray,
                   u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    A, Bs = lin.state_matrices()
    lam, V = np.linalg.eig(A)
    Vinv = np.linalg.inv(V)
    c = Vinv @ np.concatenate([x0, v0])
    d = Vinv @ (Bs @ u)
    lt = np.outer(t, lam)
    small = np.abs(lam) < 1e-14 * max(1.0, float(np.max(np.abs(lam))))
    with np.errstate(divide="ignore", invalid="ignore"):
        growth = np.where(small[None, :], t[:, None], np.expm1(lt) / lam[None, :])
    z = (np.exp(lt) * c[None, :] + growth * d[None, :]) @ V.T
    n = lin.n
    return np.real(z[:, :n]), np.real(z[:, n:])


def modal_solution(lin: LinearModel, t: np.ndarray, x0: np.ndarray, v0: np.ndarray,
                   u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form x(t), x'(t) of the linear model for constant inputs u.

    Parameters
    ----------
    lin : LinearModel
    t : (nt,) times, s (from the initial time 0).
    x0, v0 : (n,) initial deviation from phi_eq (rad) and rate (rad/s), relative angles.
    u : (n + n - 1,) constant inputs [G_E^0..G_E^N, G_H^01..G_H^(N-1,N)], N m.

    Returns
    -------
    x, dx : (nt, n) arrays, rad and rad/s.
    """
    t = np.asarray(t, dtype=float)
    if np.allclose(lin.C, 0.0) and np.allclose(lin.G, 0.0):
        return _normal_modes(lin, t, np.asarray(x0, float), np.asarray(v0, float), u)
    return _complex_modes(lin, t, np.asarray(x0, float), np.asarray(v0, float), u)

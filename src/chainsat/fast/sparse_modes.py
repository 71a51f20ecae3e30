"""Lowest modes of long chains from a sparse, banded eigenproblem (no dense N x N matrix).

In maximal coordinates (each body's mass centre X_p, Y_p and angle theta_p) the chain is N free
planar bodies tied by the hinge constraints

    g_n = X_(n-1) + R(theta_(n-1)) (l_(n-1) - c_(n-1)) - X_n + R(theta_n) c_n = 0,

plus the two rows sum_p m_p X_p / m = 0 that keep the composite mass centre on the orbit
(Hablani Eq. 5). The potential is separable per body, V = sum_p [-3/2 Omega^2 m_p X_p^2
+ 3/2 Omega^2 (R_p Ip_p R_p^T)_11] plus hinge springs, and the kinetic energy is
diag(m, m, I33) per body. The stiffness of the constrained system is the Hessian of the
Lagrangian V + lambda . g with the hinge forces lambda_n = sum_(p >= n) dV/dX_p (a static
inward sum), which is exact at any attitude because theta is linear in the reduced coordinates.
Ordered body by body with each hinge's two multipliers in between, the KKT pencil

    [[H, C^T], [C, 0]] z = w^2 [[M, 0], [0, 0]] z

is banded (bandwidth ~7) apart from the two mass-centre rows, so a sparse LU of
(KKT - sigma M) costs O(N) and ``scipy.sparse.linalg.eigsh`` in shift-invert mode returns the
modes nearest sigma. The multiplier rows give only infinite eigenvalues, which shift-invert
never returns. Same eigenvalues as ``chainsat.linearize(sc, phi).modes()``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from ..model import ChainArrays


@dataclass(frozen=True)
class SparseModes:
    """The k modes nearest the shift, ascending.

    Attributes
    ----------
    eigenvalues : (k,) omega^2 / Omega^2.
    shapes_absolute : (n, k) absolute-angle mode shapes (largest entry +1).
    shapes : (n, k) relative-angle shapes phi_p (differences of the absolute ones).
    """

    eigenvalues: np.ndarray
    shapes_absolute: np.ndarray

    @property
    def cycles_per_orbit(self) -> np.ndarray:
        """sqrt(eigenvalues), NaN for divergent modes."""
        with np.errstate(invalid="ignore"):
            return np.where(self.eigenvalues >= 0, np.sqrt(np.abs(self.eigenvalues)), np.nan)

    @property
    def shapes(self) -> np.ndarray:
        """Relative-angle shapes."""
        return np.diff(self.shapes_absolute, axis=0, prepend=0.0)


def kkt_matrices(arrays: ChainArrays, theta: np.ndarray | None = None):
    """Sparse (A, B) of the maximal-coordinate pencil A z = w^2 B z (CSC, SI units).

    Variables: body p at 5p..5p+2 (X, Y, theta), hinge p+1's multipliers at 5p+3, 5p+4,
    mass-centre multipliers last.
    """
    import scipy.sparse as sp

    n = arrays.n
    th = np.zeros(n) if theta is None else np.asarray(theta, dtype=float)
    if th.shape != (n,):
        raise ModelError("theta", th.tolist(), f"must have shape ({n},) (absolute angles, rad)")
    w2 = 3.0 * arrays.omega**2
    m = arrays.m
    cs, sn = np.cos(th), np.sin(th)

    def rot(v: np.ndarray) -> np.ndarray:
        return np.stack([cs * v[:, 0] - sn * v[:, 1], sn * v[:, 0] + cs * v[:, 1]], axis=1)

    def drot(v: np.ndarray) -> np.ndarray:
        return np.stack([-sn * v[:, 0] - cs * v[:, 1], cs * v[:, 0] - sn * v[:, 1]], axis=1)

    a = arrays.l - arrays.c  # mass centre of body p to its outboard hinge, body frame
    # mass-centre positions from B0's, then from the composite mass centre (Eqs. 13-14)
    hinge_steps = rot(arrays.l)[:-1]
    P = np.vstack([np.zeros((1, 2)), np.cumsum(hinge_steps, axis=0)])
    X = P + rot(arrays.c)
    X -= m @ X / m.sum()
    F = np.zeros((n, 2))
    F[:, 0] = -w2 * m * X[:, 0]  # dV/dX_p
    lam = np.cumsum(F[::-1], axis=0)[::-1]  # lam[j] = sum_{p >= j} F_p, hinge j = 1..n-1
    Ra, Rc = rot(a), rot(arrays.c)
    Ip = arrays.Ip
    hdiag = w2 * ((cs**2 - sn**2) * (Ip[:, 1, 1] - Ip[:, 0, 0]) + 4.0 * sn * cs * Ip[:, 0, 1])
    hdiag[:-1] -= np.einsum("ja,ja->j", lam[1:], Ra[:-1])  # lambda_(p+1) . R''_p a_p
    hdiag[1:] -= np.einsum("ja,ja->j", lam[1:], Rc[1:])  # lambda_p . R''_p c_p
    hdiag[1:] += arrays.k[1:]
    hdiag[:-1] += arrays.k[1:]
    size = 5 * n
    body = 5 * np.arange(n)
    rows, cols, vals = [body, body + 2], [body, body + 2], [-w2 * m, hdiag]
    j = np.arange(1, n)  # hinges
    rows.append(body[j - 1] + 2)
    cols.append(body[j] + 2)
    vals.append(-arrays.k[1:])
    r0, r1 = body[j - 1] + 3, body[j - 1] + 4
    dRa, dRc = drot(a)[:-1], drot(arrays.c)[1:]
    for r, comp in ((r0, 0), (r1, 1)):
        rows += [r, r, r, r]
        cols += [body[j - 1] + comp, body[j - 1] + 2, body[j] + comp, body[j] + 2]
        vals += [np.ones(n - 1), dRa[:, comp], -np.ones(n - 1), dRc[:, comp]]
    for comp in (0, 1):
        rows.append(np.full(n, size - 2 + comp))
        cols.append(body + comp)
        vals.append(m / m.sum())
    r = np.concatenate(rows)
    c = np.concatenate(cols)
    v = np.concatenate(vals)
    upper = sp.coo_matrix((v, (r, c)), shape=(size, size))
    diag = r == c
    A = (upper + sp.coo_matrix((v[~diag], (c[~diag], r[~diag])), shape=(size, size))).tocsc()
    B = sp.diags(np.r_[np.stack([m, m, arrays.I33, np.zeros(n), np.zeros(n)], axis=1).ravel()],
                 format="csc")
    return A, B


def lowest_modes(arrays: ChainArrays, k: int = 6, theta: np.ndarray | None = None,
                 sigma: float | None = None, tol: float = 0.0) -> SparseModes:
    """The k modes nearest ``sigma`` (default -0.1 Omega^2: the lowest of a stable chain).

    Parameters
    ----------
    arrays : ChainArrays
    k : int
        Number of modes (< number of bodies).
    theta : (n,) array, optional
        Absolute angles to linearize about (rad), default the local vertical.
    sigma : float, optional
        Shift in (rad/s)^2.
    tol : float
        ARPACK tolerance (0: machine precision).
    """
    from scipy.sparse.linalg import eigsh

    n = arrays.n
    if not 1 <= k < n:
        raise ModelError("k", k, f"must be between 1 and {n - 1} for {n} bodies")
    A, B = kkt_matrices(arrays, theta)
    w2 = arrays.omega**2
    shift = -0.1 * w2 if sigma is None else float(sigma)
    vals, vecs = eigsh(A, k=k, M=B, sigma=shift, which="LM", tol=tol)
    order = np.argsort(vals)
    vals, vecs = vals[order], vecs[:, order]
    shapes = vecs[2::5][:n]
    idx = np.argmax(np.abs(shapes), axis=0)
    shapes = shapes / shapes[idx, np.arange(k)]
    return SparseModes(vals / w2, shapes)

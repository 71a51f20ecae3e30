"""Batched modal analysis: mass and stiffness matrices and modes of many chains at once.

For a batch of B chains with the same number of bodies n (different masses, inertias,
geometry, springs, orbits or linearization angles), this builds the relative-angle mass matrix
M (the paper's I'^33, Eq. 46) and stiffness K (gravity gradient, the paper's 3 Omega^2 K of
Eq. 55, plus hinge springs) with array operations over the batch, then solves the generalized
symmetric eigenproblems K x = w^2 M x by batched Cholesky factorization and ``eigvalsh``.

The closed forms are those of :mod:`chainsat.dynamics.exact`, written without the (n, n, 2, 2)
tensor W: with body-frame vectors rotated to the orbital frame, L_k = R(theta_k) l_k and
C_k = R(theta_k) c_k, and the mass sums S_ll, S_lc, S_cc of :func:`exact.mass_geometry`,

    G(x)_kj = S_ll L_kx L_jx + S_lc L_kx C_jx + S_lc^T C_kx L_jx + S_cc C_kx C_jx

(and G(y) likewise with y components) give M_abs = diag(I33) + G(x) + G(y) and the potential
Hessian H = 3 Omega^2 [-G(y) + diag(sum_j G(x)_kj + (R Ip R^T)_22 - (R Ip R^T)_11)]; in
relative angles M = T^T M_abs T and K = T^T H T + diag(k) (T of Eq. 47).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ModelError
from .model import ChainArrays


@dataclass(frozen=True)
class BatchArrays:
    """A batch of B chains of n bodies as stacked arrays (SI units).

    Attributes
    ----------
    m, I33, k : (B, n); Ip : (B, n, 2, 2); l, c : (B, n, 2); omega : (B,) rad/s.
    """

    m: np.ndarray
    I33: np.ndarray
    Ip: np.ndarray
    l: np.ndarray
    c: np.ndarray
    k: np.ndarray
    omega: np.ndarray

    @classmethod
    def stack(cls, chains: list[ChainArrays]) -> BatchArrays:
        """Stack chains with equal body counts."""
        if not chains:
            raise ModelError("chains", [], "need at least one chain")
        sizes = {a.n for a in chains}
        if len(sizes) != 1:
            raise ModelError("chains", sorted(sizes), "all chains need the same number of bodies")
        return cls(*(np.stack([getattr(a, f) for a in chains])
                     for f in ("m", "I33", "Ip", "l", "c", "k")),
                   omega=np.array([a.omega for a in chains], dtype=float))

    @classmethod
    def repeat(cls, arrays: ChainArrays, size: int) -> BatchArrays:
        """``size`` writable copies of one chain, to be varied in place."""
        return cls(*(np.repeat(np.asarray(getattr(arrays, f))[None], size, axis=0)
                     for f in ("m", "I33", "Ip", "l", "c", "k")),
                   omega=np.full(size, float(arrays.omega)))

    @property
    def size(self) -> int:
        """Number of chains B."""
        return int(self.m.shape[0])

    @property
    def n(self) -> int:
        """Bodies per chain."""
        return int(self.m.shape[1])

    def take(self, index: slice | np.ndarray) -> BatchArrays:
        """A sub-batch."""
        return BatchArrays(self.m[index], self.I33[index], self.Ip[index], self.l[index],
                           self.c[index], self.k[index], self.omega[index])


def _mass_sums(m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """S_ll, S_lc, S_cc of :func:`chainsat.dynamics.exact.mass_geometry`, batched."""
    total = m.sum(axis=-1)[..., None, None]
    mu = np.cumsum(m[..., ::-1], axis=-1)[..., ::-1] - m  # mu_k = sum_{q>k} m_q (Eq. 23)
    n = m.shape[-1]
    idx = np.arange(n)
    s_ll = mu[..., np.maximum.outer(idx, idx)] - mu[..., :, None] * mu[..., None, :] / total
    s_lc = m[..., None, :] * ((idx[None, :] > idx[:, None]) - mu[..., :, None] / total)
    s_cc = np.eye(n) * m[..., None, :] - m[..., :, None] * m[..., None, :] / total
    return s_ll, s_lc, s_cc


def _gram(s_ll, s_lc, s_cc, L: np.ndarray, C: np.ndarray) -> np.ndarray:
    """G_kj = sum_p m_p (v_pk)(v_pj) for one component of the rotated vectors."""
    return (s_ll * L[..., :, None] * L[..., None, :] + s_lc * L[..., :, None] * C[..., None, :]
            + np.swapaxes(s_lc, -1, -2) * C[..., :, None] * L[..., None, :]
            + s_cc * C[..., :, None] * C[..., None, :])


def _tt_x_t(A: np.ndarray) -> np.ndarray:
    """T^T A T for T the lower-triangular ones (Eq. 47): reverse cumulative sums."""
    A = np.cumsum(A[..., ::-1], axis=-1)[..., ::-1]
    return np.cumsum(A[..., ::-1, :], axis=-2)[..., ::-1, :]


def matrices(batch: BatchArrays, phi: np.ndarray | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
    """Relative-angle mass and stiffness matrices of every chain, (B, n, n) each.

    Parameters
    ----------
    batch : BatchArrays
    phi : (B, n) or (n,) array, optional
        Relative angles to linearize about (rad); default zero (the local vertical).

    Returns
    -------
    M : kg m^2 (Eq. 46); K : N m/rad (3 Omega^2 K of Eq. 55, plus hinge springs).
    """
    B, n = batch.size, batch.n
    theta = np.zeros((B, n)) if phi is None else np.cumsum(
        np.broadcast_to(np.asarray(phi, dtype=float), (B, n)), axis=-1)
    cs, sn = np.cos(theta), np.sin(theta)
    l, c = batch.l, batch.c
    Lx, Ly = cs * l[..., 0] - sn * l[..., 1], sn * l[..., 0] + cs * l[..., 1]
    Cx, Cy = cs * c[..., 0] - sn * c[..., 1], sn * c[..., 0] + cs * c[..., 1]
    sums = _mass_sums(batch.m)
    Gx = _gram(*sums, Lx, Cx)
    Gy = _gram(*sums, Ly, Cy)
    idx = np.arange(n)
    M = Gx + Gy
    M[..., idx, idx] += batch.I33
    Ip = batch.Ip
    # (R Ip R^T)_22 - (R Ip R^T)_11 = (cos^2 - sin^2)(I22 - I11) + 4 sin cos I12
    rot = (cs**2 - sn**2) * (Ip[..., 1, 1] - Ip[..., 0, 0]) + 4.0 * sn * cs * Ip[..., 0, 1]
    H = -Gy
    H[..., idx, idx] += Gx.sum(axis=-1) + rot
    H *= (3.0 * batch.omega**2)[:, None, None]
    K = _tt_x_t(H)
    K[..., idx, idx] += batch.k
    return _tt_x_t(M), K


@dataclass(frozen=True)
class BatchModes:
    """Undamped modes of a batch.

    Attributes
    ----------
    eigenvalues : (B, n) omega_k^2 / Omega^2, ascending (negative: divergent).
    stiffness_min : (B,) lowest eigenvalue of K itself, N m/rad (same sign as eigenvalues[:, 0]).
    """

    eigenvalues: np.ndarray
    stiffness_min: np.ndarray

    @property
    def cycles_per_orbit(self) -> np.ndarray:
        """sqrt(eigenvalues), NaN where unstable."""
        with np.errstate(invalid="ignore"):
            return np.where(self.eigenvalues >= 0, np.sqrt(np.abs(self.eigenvalues)), np.nan)

    @property
    def stable(self) -> np.ndarray:
        """K positive definite (every mode oscillates)."""
        return self.eigenvalues[:, 0] > 0.0


def modes(batch: BatchArrays, phi: np.ndarray | None = None, chunk: int = 20000,
          stiffness: bool = False) -> BatchModes:
    """Generalized eigenvalues of (K, M) for every chain in the batch.

    Batched Cholesky M = L L^T, then ``eigvalsh(L^-1 K L^-T)``; same numbers as
    ``chainsat.linearize(sc, phi).modes().eigenvalues`` for each chain.

    Parameters
    ----------
    batch : BatchArrays
    phi : (B, n) or (n,) array, optional
        Relative angles to linearize about (rad), default zero.
    chunk : int
        Chains per block (bounds the temporary memory, ~2 kB per chain at n = 5).
    stiffness : bool
        Also compute the lowest eigenvalue of K itself (else NaN).
    """
    B, n = batch.size, batch.n
    evals = np.empty((B, n))
    kmin = np.full(B, np.nan)
    phi_b = None if phi is None else np.broadcast_to(np.asarray(phi, dtype=float), (B, n))
    for start in range(0, B, chunk):
        sl = slice(start, min(B, start + chunk))
        M, K = matrices(batch.take(sl), None if phi_b is None else phi_b[sl])
        Linv = np.linalg.inv(np.linalg.cholesky(M))
        A = Linv @ K @ np.swapaxes(Linv, -1, -2)
        evals[sl] = np.linalg.eigvalsh(A) / (batch.omega[sl, None] ** 2)
        if stiffness:
            kmin[sl] = np.linalg.eigvalsh(K)[:, 0]
    return BatchModes(evals, kmin)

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

:func:`quadratic_modes` solves the whole linear model of :func:`chainsat.linearize`,
M x'' + (C + G) x' + K x = 0, with the hinge dampers C = diag(d) and the gyroscopic matrix
G = T^T (2 Omega P') T, P'_kj = G(yx)_kj - G(xy)_kj from the mixed-component sums like those
above; G vanishes on the vertical (all vectors along t1, Eq. 44) but not at an equilibrium off
it. Its damped frequencies, damping ratios, growth rates, kinds and verdict are those of
:func:`chainsat.modal.modes` chain by chain (the same pairing of roots with undamped modes),
from batched eigenvalues of the state matrices.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ModelError
from .model import ChainArrays


def _cycles(eigenvalues: np.ndarray) -> np.ndarray:
    """Natural frequencies in cycles per orbit from omega^2 / Omega^2, NaN where negative."""
    with np.errstate(invalid="ignore"):
        return np.where(eigenvalues >= 0, np.sqrt(np.abs(eigenvalues)), np.nan)


@dataclass(frozen=True)
class BatchArrays:
    """A batch of B chains of n bodies as stacked arrays (SI units).

    Attributes
    ----------
    m, I33, k : (B, n); Ip : (B, n, 2, 2); l, c : (B, n, 2); omega : (B,) rad/s;
    d : (B, n) hinge dampers, N m s/rad (index 0 unused; default zero).
    """

    m: np.ndarray
    I33: np.ndarray
    Ip: np.ndarray
    l: np.ndarray
    c: np.ndarray
    k: np.ndarray
    omega: np.ndarray
    d: np.ndarray = None  # type: ignore[assignment]

    def __post_init__(self) -> None:
        if self.d is None:
            object.__setattr__(self, "d", np.zeros_like(np.asarray(self.k, dtype=float)))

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
                   omega=np.array([a.omega for a in chains], dtype=float),
                   d=np.stack([a.d for a in chains]))

    @classmethod
    def repeat(cls, arrays: ChainArrays, size: int) -> BatchArrays:
        """``size`` writable copies of one chain, to be varied in place."""
        return cls(*(np.repeat(np.asarray(getattr(arrays, f))[None], size, axis=0)
                     for f in ("m", "I33", "Ip", "l", "c", "k")),
                   omega=np.full(size, float(arrays.omega)),
                   d=np.repeat(np.asarray(arrays.d)[None], size, axis=0))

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
                           self.c[index], self.k[index], self.omega[index], self.d[index])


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


def _gram(s_ll, s_lc, s_cc, L: np.ndarray, C: np.ndarray, L2: np.ndarray | None = None,
          C2: np.ndarray | None = None) -> np.ndarray:
    """G_kj = sum_p m_p a_pk b_pj of one component a (from L, C) of the rotated vectors of
    body k and one component b (from L2, C2; default the same) of those of body j."""
    L2 = L if L2 is None else L2
    C2 = C if C2 is None else C2
    return (s_ll * L[..., :, None] * L2[..., None, :] + s_lc * L[..., :, None] * C2[..., None, :]
            + np.swapaxes(s_lc, -1, -2) * C[..., :, None] * L2[..., None, :]
            + s_cc * C[..., :, None] * C2[..., None, :])


def _tt_x_t(A: np.ndarray) -> np.ndarray:
    """T^T A T for T the lower-triangular ones (Eq. 47): reverse cumulative sums."""
    A = np.cumsum(A[..., ::-1], axis=-1)[..., ::-1]
    return np.cumsum(A[..., ::-1, :], axis=-2)[..., ::-1, :]


def linear_matrices(batch: BatchArrays, phi: np.ndarray | None = None, gyroscopic: bool = True
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray]:
    """Relative-angle M, C, G and K of every chain, (B, n, n) each: the linear model
    ``M x'' + (C + G) x' + K x = 0`` of :func:`chainsat.linearize` about ``phi``.

    Parameters
    ----------
    batch : BatchArrays
    phi : (B, n) or (n,) array, optional
        Relative angles to linearize about (rad); default zero (the local vertical).
    gyroscopic : bool
        Compute G (else None: the undamped symmetric problem needs only M and K).

    Returns
    -------
    M : kg m^2 (Eq. 46); C : N m s/rad, the hinge dampers; G : N m s/rad, the gyroscopic
    matrix T^T (2 Omega P') T (antisymmetric; zero on the vertical, Eq. 44, but not at an
    equilibrium off it); K : N m/rad (3 Omega^2 K of Eq. 55, plus hinge springs).

    Notes
    -----
    With e_pk = R(theta_k) v_pk the rotated mass-centre vectors, P_kj = sum_p m_p e_pk . e_pj
    and its derivative P'_kj = dP_kj / dtheta_j = sum_p m_p e_pk . (J e_pj), J the rotation
    by +90 degrees: P' = G(yx) - G(xy) with G(xy)_kj = sum_p m_p (e_pk)_x (e_pj)_y.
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
    gyro = None
    if gyroscopic:
        Gxy = _gram(*sums, Lx, Cx, Ly, Cy)
        gyro = _tt_x_t((2.0 * batch.omega)[:, None, None] * (np.swapaxes(Gxy, -1, -2) - Gxy))
    C = np.zeros((B, n, n))
    C[..., idx, idx] = batch.d
    return _tt_x_t(M), C, gyro, K


def gravity_gradient(batch: BatchArrays, phi: np.ndarray | None = None) -> np.ndarray:
    """dV/dtheta of every chain, (B, n), N m: minus the gravity-gradient torques on the
    absolute angles, :func:`chainsat.dynamics.exact.gravity_torque_gradient` batched.

    Parameters
    ----------
    batch : BatchArrays
    phi : (B, n) or (n,) array, optional
        Relative angles (rad); default zero (the local vertical).

    Notes
    -----
    With r_k the first row of R(theta_k), r_k . v = (R v)_x and r'_k . v = -(R v)_y, so the
    tidal part is sum_j r'_k W_kj r_j = -sum_j G(xy)_jk and each body's own Eq. (8) torque
    r'_k Ip_k r_k = sin cos (I22 - I11) - (cos^2 - sin^2) I12.
    """
    B, n = batch.size, batch.n
    theta = np.zeros((B, n)) if phi is None else np.cumsum(
        np.broadcast_to(np.asarray(phi, dtype=float), (B, n)), axis=-1)
    cs, sn = np.cos(theta), np.sin(theta)
    l, c = batch.l, batch.c
    Lx, Ly = cs * l[..., 0] - sn * l[..., 1], sn * l[..., 0] + cs * l[..., 1]
    Cx, Cy = cs * c[..., 0] - sn * c[..., 1], sn * c[..., 0] + cs * c[..., 1]
    Gxy = _gram(*_mass_sums(batch.m), Lx, Cx, Ly, Cy)
    Ip = batch.Ip
    rot = sn * cs * (Ip[..., 1, 1] - Ip[..., 0, 0]) - (cs**2 - sn**2) * Ip[..., 0, 1]
    return (3.0 * batch.omega**2)[:, None] * (rot + Gxy.sum(axis=-2))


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
    M, _, _, K = linear_matrices(batch, phi, gyroscopic=False)
    return M, K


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
        return _cycles(self.eigenvalues)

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


@dataclass(frozen=True)
class BatchModalResult:
    """Modes of the full linear model ``M x'' + (C + G) x' + K x = 0`` of a batch: per chain,
    the fields of :class:`chainsat.modal.ModalResult` that describe frequencies and stability.

    Attributes
    ----------
    eigenvalues : (B, n) omega_k^2 / Omega^2 of K x = w^2 M x, ascending (negative: divergent).
    stiffness_min : (B,) lowest eigenvalue of K itself, N m/rad.
    damped_cycles_per_orbit, damping_ratio : (B, n) from the state matrix with C and G (NaN
        where ModalResult has NaN: a divergent mode; the damping ratio of a neutral one).
    growth : (B, n) real part of the mode's leading root per radian of orbit, as
        ``ModalResult.growth``.
    kinds : (B, n) "oscillatory", "overdamped", "divergent" or "neutral" per mode.
    verdict : (B,) "stable", "neutral", "gyroscopically stable" or "divergence" (the
        ``ModalResult.stability`` of each chain).
    """

    eigenvalues: np.ndarray
    stiffness_min: np.ndarray
    damped_cycles_per_orbit: np.ndarray
    damping_ratio: np.ndarray
    growth: np.ndarray
    kinds: np.ndarray
    verdict: np.ndarray

    @property
    def cycles_per_orbit(self) -> np.ndarray:
        """sqrt(eigenvalues), NaN where divergent."""
        return _cycles(self.eigenvalues)

    @property
    def stable(self) -> np.ndarray:
        """K positive definite beyond round-off (with dampers >= 0 no mode then grows)."""
        return self.verdict == "stable"

    def _counts(self) -> list[tuple[str, int]]:
        names, number = np.unique(self.verdict, return_counts=True)
        return [(str(v), int(c)) for v, c in zip(names, number, strict=True)]

    def __repr__(self) -> str:
        counts = ", ".join(f"{c} {v}" for v, c in self._counts())
        return (f"BatchModalResult({self.eigenvalues.shape[0]} chains of "
                f"{self.eigenvalues.shape[1]} modes: {counts})")

    def _repr_html_(self) -> str:
        from . import display as d

        return d.block("BatchModalResult", d.text(repr(self)),
                       d.table(["verdict", "chains"], self._counts()))

    def to_xarray(self):
        """An xarray Dataset over (chain, mode): the fields above, with units."""
        import xarray as xr

        per_mode = {
            "eigenvalue": (self.eigenvalues, "omega_k^2 / Omega^2 of K x = w^2 M x"),
            "cycles_per_orbit": (self.cycles_per_orbit, "natural frequency, cycles per orbit"),
            "damped_cycles_per_orbit": (self.damped_cycles_per_orbit,
                                        "damped frequency, cycles per orbit"),
            "damping_ratio": (self.damping_ratio, "damping ratio zeta_k"),
            "growth_per_rad": (self.growth, "growth per radian of orbit (> 0: grows)"),
        }
        data = {key: (("chain", "mode"), v, {"units": "1", "long_name": what})
                for key, (v, what) in per_mode.items()}
        data["kind"] = (("chain", "mode"), self.kinds,
                        {"long_name": "oscillatory, overdamped, divergent or neutral"})
        data["stiffness_min"] = ("chain", self.stiffness_min,
                                 {"units": "N m/rad", "long_name": "lowest eigenvalue of K"})
        data["stability"] = ("chain", self.verdict, {"long_name": "modal verdict"})
        B, n = self.eigenvalues.shape
        return xr.Dataset(data, coords={"chain": np.arange(B), "mode": np.arange(1, n + 1)})


def _state_roots(M: np.ndarray, D: np.ndarray, K: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and eigenvectors of the state matrices [[0, I], [-M^-1 K, -M^-1 D]]
    (LinearModel.state_matrices), batched."""
    F, n = M.shape[0], M.shape[-1]
    Minv = np.linalg.inv(M)
    A = np.zeros((F, 2 * n, 2 * n))
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n] = -Minv @ K
    A[:, n:, n:] = -Minv @ D
    return np.linalg.eig(A)


def quadratic_modes(batch: BatchArrays, phi: np.ndarray | None = None, chunk: int = 20000
                    ) -> BatchModalResult:
    """Modes of ``M x'' + (C + G) x' + K x = 0`` for every chain: dampers and gyroscopic
    coupling included, the numbers and verdict of ``chainsat.linearize(sc, phi).modes()``.

    The undamped modes come from batched Cholesky and ``eigh`` of (K, M); the damped ones
    from batched eigenvalues of the state matrices, two roots to each undamped mode by
    :func:`chainsat.modal.mode_roots`, as :func:`chainsat.modal.modes` does. A chain with
    C = 0 and G = 0 exactly (on the vertical, no dampers) whose K is positive definite skips
    the state matrix: its roots are +-i w_k, so every mode oscillates undamped at its natural
    frequency. Kinds, verdicts and neutral modes follow :func:`chainsat.modal.planar_kinds`.

    Parameters
    ----------
    batch : BatchArrays
    phi : (B, n) or (n,) array, optional
        Relative angles to linearize about (rad), default zero: the chain's equilibrium,
        which the gyroscopic matrix G depends on.
    chunk : int
        Chains per block, at most; blocks also hold no more than 2e6 entries of state
        matrices (about 48 MB of them and their eigenvectors: 20,000 chains of 5 bodies, 50
        of 100).

    Returns
    -------
    BatchModalResult
    """
    from . import modal

    B, n = batch.size, batch.n
    ev = np.empty((B, n))
    kmin = np.empty(B)
    damped = np.empty((B, n))
    zeta = np.empty((B, n))
    growth = np.empty((B, n))
    kinds = np.empty((B, n), dtype="<U11")
    verdict = np.empty(B, dtype="<U21")
    phi_b = None if phi is None else np.broadcast_to(np.asarray(phi, dtype=float), (B, n))
    chunk = max(1, min(int(chunk), 2_000_000 // (2 * n) ** 2))
    for start in range(0, B, chunk):
        sl = slice(start, min(B, start + chunk))
        part = batch.take(sl)
        M, C, G, K = linear_matrices(part, None if phi_b is None else phi_b[sl])
        # symmetrized as chainsat.linearize does
        M = 0.5 * (M + np.swapaxes(M, -1, -2))
        K = 0.5 * (K + np.swapaxes(K, -1, -2))
        G = 0.5 * (G - np.swapaxes(G, -1, -2))
        omega = part.omega
        # K x = w^2 M x by the Cholesky reduction of chainsat.linear.eigh_pair
        L = np.linalg.cholesky(M)
        Linv = np.linalg.solve(L, np.broadcast_to(np.eye(n), M.shape))
        A = Linv @ K @ np.swapaxes(Linv, -1, -2)
        w2, y = np.linalg.eigh(0.5 * (A + np.swapaxes(A, -1, -2)))
        vecs = np.swapaxes(Linv, -1, -2) @ y
        shapes = vecs / np.take_along_axis(
            vecs, np.argmax(np.abs(vecs), axis=1)[:, None, :], axis=1)
        k_ev = np.linalg.eigvalsh(K)
        static = k_ev[:, 0] > 1e-12 * np.maximum(np.abs(k_ev).max(axis=1),
                                                 np.finfo(float).tiny)
        stable = (w2[:, 0] > 0) & static
        # the undamped symmetric answers (exact when C and G vanish)
        with np.errstate(invalid="ignore"):
            d_part = np.where(w2 >= 0, np.sqrt(np.abs(w2)), np.nan) / omega[:, None]
        z_part = np.where(w2 >= 0, 0.0, np.nan)
        e = w2 / (omega**2)[:, None]
        g = np.where(e < 0, np.sqrt(np.abs(e)), 0.0)
        on_axis = np.zeros(len(omega), dtype=bool)
        plain = (~C.any(axis=(1, 2))) & (~G.any(axis=(1, 2))) & stable
        full = np.flatnonzero(~plain)
        if full.size:
            lam, V = _state_roots(M[full], C[full] + G[full], K[full])
            roots = modal.mode_roots(lam, V, M[full], shapes[full],
                                     w2[full] / (omega[full] ** 2)[:, None])
            dmp, zt, gr = modal.root_numbers(roots, omega[full])
            # modes() keeps the symmetric answers where C and G are zero to round-off
            tiny = modal.negligible_damping(M[full], C[full], G[full], K[full], omega[full])
            d_part[full] = np.where(tiny[:, None], d_part[full], dmp)
            z_part[full] = np.where(tiny[:, None], z_part[full], zt)
            g[full] = np.where(tiny[:, None], g[full], gr)
            on_axis[full] = np.all(np.real(lam) <= 1e-9 * np.abs(lam).max(axis=1)[:, None],
                                   axis=1)
        kd, neutral = modal.planar_kinds(e, z_part, stable, on_axis)
        e, d_part, g = (np.where(neutral, 0.0, x) for x in (e, d_part, g))
        z_part = np.where(neutral, np.nan, z_part)
        stable &= ~neutral.any(axis=1)
        divergent = (kd == "divergent").any(axis=1)
        ev[sl], kmin[sl], damped[sl], zeta[sl], growth[sl], kinds[sl] = (
            e, k_ev[:, 0], d_part, z_part, g, kd)
        verdict[sl] = np.where(stable, "stable", np.where(
            divergent, "divergence", np.where(neutral.any(axis=1), "neutral",
                                              "gyroscopically stable")))
    return BatchModalResult(ev, kmin, damped, zeta, growth, kinds, verdict)

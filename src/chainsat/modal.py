"""Modal analysis of the linear model: frequencies, shapes, energy shares, stability."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .linear import LinearModel, eigh_pair
from .model import Spacecraft


@dataclass(frozen=True)
class ModalResult:
    """Modes of ``M x'' + (C + G) x' + K x = 0``, lowest first: one result for the planar
    chain and the three-dimensional model, whose fields mean the same for both.

    Attributes
    ----------
    body_names : list of str
    omega : float
        Orbital rate, rad/s.
    eigenvalues : (n_modes,) array
        omega_k^2 / Omega^2 (negative: divergent, with growth sqrt(-value) per radian of
        orbit when undamped; 0: neutral). Planar: from the undamped problem K x = w^2 M x
        (Eq. 57; G = 0 on the vertical); three-dimensional: the squared frequency
        |Im l| / Omega of the state matrix, where the gyroscopic roll-yaw coupling makes
        K x = w^2 M x meaningless.
    shapes : (n_dof, n_modes) array
        Mode shapes in the minimal coordinates ``dof_names`` (planar: relative angles phi_p),
        one column per mode, largest entry +1 (the real part of ``complex_shapes``).
    shapes_absolute : array
        Planar: the shapes in absolute angles phi_0p from the local vertical, (n, n_modes);
        three-dimensional: equal to ``shapes``.
    energy_share : (n_modes, n_bodies) array
        Each body's share of the mode's kinetic energy (rows sum to 1).
    damped_cycles_per_orbit, damping_ratio : (n_modes,) arrays
        From the full quadratic eigenproblem with C and G (equal to the undamped ones and 0
        when C and G are zero to round-off, :func:`negligible_damping`; planar: from the two
        roots each undamped mode is given, :func:`mode_roots`).
    stable : bool
        K is positive definite and no mode grows (the planar chain with dampers >= 0: K
        positive definite); False when a mode is neutral.
    state_eigenvalues : (2 n_dof,) complex array
        Eigenvalues of the first-order state matrix, rad/s.
    labels : list of str
        Per mode "pitch" (all its energy in rotations about t3 and in-plane translations,
        every planar mode), "roll-yaw" (none) or "coupled".
    kinds : list of str
        Per mode "oscillatory", "overdamped", "divergent" (a real root leaves the origin),
        "flutter" (a complex pair in the right half-plane) or "neutral" (zero stiffness to
        round-off, a zero root: an offset stays, a rate drifts linearly; eigenvalue, damped
        frequency and growth 0, damping ratio NaN).
    dof_names : list of str
        Names of the minimal coordinates of ``shapes`` (planar ``phi[B_p]``).
    complex_shapes : (n_dof, n_modes) complex array
        The shapes with their phases (three-dimensional roll-yaw modes are complex).
    growth : (n_modes,) array
        Real part of the mode's leading root per radian of orbit (negative: decays): of the
        state matrix with C and G (planar: sqrt(-eigenvalue) and 0 when C and G are zero).
    spatial : bool
        Whether these are the three-dimensional modes (minimal coordinates, roll, pitch and
        yaw) rather than the paper's planar ones.
    """

    body_names: list[str]
    omega: float
    eigenvalues: np.ndarray
    shapes: np.ndarray
    shapes_absolute: np.ndarray
    energy_share: np.ndarray
    damped_cycles_per_orbit: np.ndarray
    damping_ratio: np.ndarray
    stable: bool
    state_eigenvalues: np.ndarray | None = None
    labels: list[str] = None  # type: ignore[assignment]
    kinds: list[str] = None  # type: ignore[assignment]
    dof_names: list[str] = None  # type: ignore[assignment]
    complex_shapes: np.ndarray = None  # type: ignore[assignment]
    growth: np.ndarray = None  # type: ignore[assignment]
    spatial: bool = False

    def __post_init__(self) -> None:
        # planar results built from the paper's fields alone get the common ones here
        ev = np.asarray(self.eigenvalues, dtype=float)
        fill = object.__setattr__
        if self.dof_names is None:
            fill(self, "dof_names", [f"phi[{b}]" for b in self.body_names])
        if self.complex_shapes is None:
            fill(self, "complex_shapes", np.asarray(self.shapes, dtype=complex))
        if self.labels is None:
            fill(self, "labels", ["pitch"] * len(ev))
        zeta = np.asarray(self.damping_ratio, dtype=float)
        if self.kinds is None:
            kinds, _ = planar_kinds(ev[None], zeta[None], np.array([self.stable]),
                                    np.array([self._roots_on_axis()]))
            fill(self, "kinds", [str(k) for k in kinds[0]])
        if self.growth is None:
            # the undamped estimate sqrt(-w^2) for divergence, -zeta w_n for a decaying mode
            divergent = np.array([k == "divergent" for k in self.kinds], dtype=bool)
            wn = np.sqrt(np.abs(ev))
            decay = np.where(ev > 0, -np.nan_to_num(zeta) * wn, 0.0)
            fill(self, "growth", np.where(divergent, wn, decay))

    def _roots_on_axis(self) -> bool:
        lam = self.state_eigenvalues
        return False if lam is None else _on_axis(lam)

    @property
    def cycles_per_orbit(self) -> np.ndarray:
        """Natural frequencies omega_k / Omega (cycles per orbit); NaN for unstable modes."""
        with np.errstate(invalid="ignore"):
            return np.where(self.eigenvalues >= 0, np.sqrt(np.abs(self.eigenvalues)), np.nan)

    @property
    def rad_per_s(self) -> np.ndarray:
        """Natural frequencies in rad/s."""
        return self.cycles_per_orbit * self.omega

    @property
    def period_s(self) -> np.ndarray:
        """Natural periods in s."""
        return 2.0 * np.pi / self.rad_per_s

    @property
    def unstable_modes(self) -> list[int]:
        """Indices of the modes that grow (divergence or flutter)."""
        return [k for k, kind in enumerate(self.kinds) if kind in ("divergent", "flutter")]

    @property
    def growth_rate_per_orbit(self) -> np.ndarray:
        """e-folding rate of growing modes, 1/rad of orbit (zero for the others)."""
        return np.clip(self.growth, 0.0, None)

    @property
    def neutral_modes(self) -> list[int]:
        """Indices of the modes with no restoring stiffness (kind "neutral")."""
        return [k for k, kind in enumerate(self.kinds) if kind == "neutral"]

    @property
    def gyroscopically_stable(self) -> bool:
        """K indefinite, yet no eigenvalue of the full model grows (gyroscopic stabilization);
        False when a mode is neutral (a zero root is a free drift, not a coupling)."""
        return (not self.stable and not self.unstable_modes and not self.neutral_modes
                and self._roots_on_axis())

    @property
    def stability(self) -> str:
        """The verdict in a word: "stable", "divergence", "flutter", "neutral" or
        "gyroscopically stable" (the ``stability`` of a sweep)."""
        bad = {self.kinds[k] for k in self.unstable_modes}
        if self.stable:
            return "stable"
        if bad:
            return "flutter" if "flutter" in bad else "divergence"
        return "neutral" if self.neutral_modes else "gyroscopically stable"

    def verdict(self) -> str:
        """One-line stability verdict."""
        bad = self.unstable_modes
        if not bad:
            over = [k for k, kind in enumerate(self.kinds) if kind == "overdamped"]
            if self.stable and not over:
                return ("stable: K is positive definite, every mode oscillates about the "
                        "equilibrium")
            if self.stable:
                which = ", ".join(f"mode {k + 1} ({self.labels[k]})" for k in over)
                rest = ("" if len(over) == len(self.kinds)
                        else ", the others oscillate about the equilibrium")
                return (f"stable: K is positive definite; {which} overdamped (returns without "
                        f"oscillating){rest}")
            if self.neutral_modes:
                which = "; ".join(f"mode {k + 1} ({self.labels[k]}, dominated by "
                                  f"{self.dominant_body(k)})" for k in self.neutral_modes)
                return (f"neutral: no restoring torque in {which}: an offset there stays and "
                        "a rate drifts linearly")
            return ("gyroscopically stable: K is not positive definite, but the gyroscopic "
                    "coupling keeps every eigenvalue on the imaginary axis (fragile: energy "
                    "dissipation destabilizes it)")
        parts = []
        for k in bad:
            what = ("divergence (a real eigenvalue leaves the origin)"
                    if self.kinds[k] == "divergent"
                    else "flutter (a complex pair crosses into the right half-plane)")
            parts.append(f"mode {k + 1} ({self.labels[k]}, dominated by "
                         f"{self.dominant_body(k)}): {what}, e-folds in "
                         f"{1 / (2 * np.pi * self.growth[k]):.3g} orbits")
        return "UNSTABLE: " + "; ".join(parts)

    def __repr__(self) -> str:
        freqs = ", ".join(d if np.isfinite(f) else "divergent"
                          for f, d in ((f, f"{f:.5g}") for f in self.cycles_per_orbit))
        what = "three-dimensional modes" if self.spatial else "modes"
        verdict = ("stable" if self.stable else
                   f"UNSTABLE (modes {', '.join(str(k + 1) for k in self.unstable_modes)})"
                   if self.unstable_modes else
                   f"neutral (modes {', '.join(str(k + 1) for k in self.neutral_modes)})"
                   if self.neutral_modes else "gyroscopically stable")
        return (f"ModalResult({len(self.eigenvalues)} {what}, cycles per orbit: {freqs}; "
                f"{verdict})")

    def _repr_html_(self) -> str:
        from . import display as d

        rows = [(k + 1, self.labels[k], self.kinds[k], d.number(self.cycles_per_orbit[k], ".5f"),
                 d.number(self.damped_cycles_per_orbit[k], ".5f"),
                 d.number(self.damping_ratio[k], ".4f"), d.number(self.rad_per_s[k], ".5e"),
                 d.number(self.period_s[k], ".1f"),
                 self.dominant_body(k) if np.all(np.isfinite(self.energy_share[k])) else "\u2014")
                for k in range(len(self.eigenvalues))]
        return d.block(
            "ModalResult",
            d.table(["mode", "motion", "kind", "cycles/orbit", "damped", "zeta", "rad/s",
                     "period (s)", "dominant body"], rows),
            d.text(f"stability: {self.verdict()}"),
            d.figure(lambda ax: self.plot(ax=ax), size=(5.0, 2.4)))

    def dominant_body(self, k: int) -> str:
        """Name of the body with the largest kinetic-energy share in mode ``k``."""
        return self.body_names[int(np.argmax(self.energy_share[k]))]

    def to_pandas(self):
        """A DataFrame, one row per mode: frequencies, period, damping and energy shares."""
        import pandas as pd

        data = {
            "cycles_per_orbit": self.cycles_per_orbit,
            "rad_per_s": self.rad_per_s,
            "period_s": self.period_s,
            "damped_cycles_per_orbit": self.damped_cycles_per_orbit,
            "damping_ratio": self.damping_ratio,
            "growth_per_rad": self.growth,
            "kind": self.kinds,
            "label": self.labels,
        }
        for j, name in enumerate(self.body_names):
            data[f"energy_share[{name}]"] = self.energy_share[:, j]
        return pd.DataFrame(data, index=pd.RangeIndex(1, len(self.eigenvalues) + 1, name="mode"))

    def to_xarray(self):
        """An xarray Dataset with dimensions (mode, body, coordinate): per-mode frequencies,
        damping, growth, kind and label, energy shares per body, shapes per minimal
        coordinate (real and imaginary parts); planar results also keep the shapes in
        relative and absolute angles per body."""
        import xarray as xr

        mode = np.arange(1, len(self.eigenvalues) + 1)
        data = {
            "cycles_per_orbit": ("mode", self.cycles_per_orbit,
                                 {"units": "1", "long_name": "natural frequency "
                                  "omega_k / Omega, cycles per orbit"}),
            "rad_per_s": ("mode", self.rad_per_s,
                          {"units": "rad/s", "long_name": "natural frequency omega_k"}),
            "period_s": ("mode", self.period_s,
                         {"units": "s", "long_name": "natural period 2 pi / omega_k"}),
            "damped_cycles_per_orbit": ("mode", self.damped_cycles_per_orbit,
                                        {"units": "1", "long_name": "damped frequency, "
                                         "cycles per orbit"}),
            "damping_ratio": ("mode", self.damping_ratio,
                              {"units": "1", "long_name": "damping ratio zeta_k"}),
            "growth_per_rad": ("mode", self.growth,
                               {"units": "1", "long_name": "real part of the leading root "
                                "per radian of orbit (> 0: grows)"}),
            "kind": ("mode", np.array(self.kinds, dtype=str),
                     {"long_name": "oscillatory, overdamped, divergent, flutter or "
                      "neutral"}),
            "label": ("mode", np.array(self.labels, dtype=str),
                      {"long_name": "pitch, roll-yaw or coupled"}),
            "energy_share": (("mode", "body"), self.energy_share,
                             {"units": "1", "long_name": "share of the mode's kinetic "
                              "energy"}),
            "shape_real": (("coordinate", "mode"), np.real(self.complex_shapes),
                           {"units": "1", "long_name": "mode shape in the minimal "
                            "coordinates, real part, largest entry 1"}),
            "shape_imag": (("coordinate", "mode"), np.imag(self.complex_shapes),
                           {"units": "1", "long_name": "mode shape, imaginary part"}),
        }
        if not self.spatial:
            data["shape_relative"] = (("body", "mode"), self.shapes,
                                      {"units": "1", "long_name": "mode shape in phi_p, "
                                       "largest entry 1"})
            data["shape_absolute"] = (("body", "mode"), self.shapes_absolute,
                                      {"units": "1", "long_name": "mode shape in phi_0p"})
        return xr.Dataset(
            data,
            coords={"mode": ("mode", mode, {"units": "1", "long_name": "mode number k"}),
                    "body": ("body", self.body_names, {"long_name": "body B_p"}),
                    "coordinate": ("coordinate", list(self.dof_names),
                                   {"long_name": "minimal coordinate"})},
            attrs={"orbital_rate_rad_s": self.omega, "stable": int(self.stable),
                   "three_dimensional": int(self.spatial), "verdict": self.verdict()},
        )

    def to_dict(self) -> dict:
        """Plain-Python form (for JSON)."""
        def clean(a: np.ndarray) -> list:
            return [None if not np.isfinite(x) else float(x) for x in np.ravel(a)]

        return {
            "bodies": list(self.body_names),
            "orbital_rate_rad_s": self.omega,
            "stable": self.stable,
            "verdict": self.verdict(),
            "modes": [
                {
                    "mode": k + 1,
                    "cycles_per_orbit": clean(self.cycles_per_orbit[k:k + 1])[0],
                    "rad_per_s": clean(self.rad_per_s[k:k + 1])[0],
                    "period_s": clean(self.period_s[k:k + 1])[0],
                    "omega2_over_Omega2": float(self.eigenvalues[k]),
                    "damped_cycles_per_orbit": clean(self.damped_cycles_per_orbit[k:k + 1])[0],
                    "damping_ratio": clean(self.damping_ratio[k:k + 1])[0],
                    "shape_relative": clean(self.shapes[:, k]),
                    "shape_absolute": clean(self.shapes_absolute[:, k]),
                    "energy_share": clean(self.energy_share[k]),
                    "dominant_body": self.dominant_body(k),
                    "kind": self.kinds[k],
                    "label": self.labels[k],
                    "growth_per_rad": clean(self.growth[k:k + 1])[0],
                }
                for k in range(len(self.eigenvalues))
            ],
        }

    def to_html(self, spacecraft: Spacecraft, path: str | os.PathLike | None = None) -> str:
        """Interactive report of these modes of ``spacecraft`` (table, animated shapes, the
        model drawn to scale) as one HTML page, also written to ``path`` if given. Needs
        ``chainsat[view]``."""
        from .hooks import call

        return call("to_html", spacecraft, path, modal=self)

    def view(self, spacecraft: Spacecraft, path: str | os.PathLike | None = None) -> Path:
        """Open :meth:`to_html` in a web browser (written to ``path`` or a temporary file)."""
        from .hooks import call

        return call("view", spacecraft, path, modal=self)

    def plot(self, ax=None):
        """Bar chart of the mode shapes in absolute angles, one group per mode."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 3.5))
        # planar: absolute angles per body; three-dimensional: |entry| per minimal coordinate
        names = self.dof_names if self.spatial else self.body_names
        values = np.abs(self.complex_shapes) if self.spatial else self.shapes_absolute
        width = 0.8 / len(names)
        for j, name in enumerate(names):
            x = np.arange(len(self.eigenvalues)) + j * width
            ax.bar(x, values[j], width, label=name)
        labels = [f"{f:.4f}" for f in self.damped_cycles_per_orbit] if self.spatial else [
            f"{f:.4f}" for f in self.cycles_per_orbit]
        ax.set_xticks(np.arange(len(labels)) + 0.4 - width / 2, labels)
        ax.set_xlabel(r"mode frequency $\omega_k/\Omega$ (cycles/orbit)")
        ax.set_ylabel(r"|shape| in the minimal coordinates (1)" if self.spatial
                      else r"shape in $\phi_{0p}$ (1)")
        ax.legend(fontsize="small")
        return ax


NEUTRAL_RTOL = 1e-9
"""A planar mode is neutral when |omega_k^2 / Omega^2| is below this times max(1, the largest
such value): zero stiffness to round-off, on the gravity-gradient scale (1 is 3 Omega^2 times
an inertia) or on that of stiff springs."""

NEGLIGIBLE_RTOL = 1e-10
"""C and G count as zero when every entry is below this times Omega max|M| and
sqrt(max|K| max|M|), the damping scales of orbital and elastic motion (units drop out)."""


def negligible_damping(M: np.ndarray, C: np.ndarray, G: np.ndarray, K: np.ndarray,
                       omega: np.ndarray | float) -> np.ndarray:
    """Whether C and G are zero to round-off relative to the model's own scales, per chain.

    Parameters
    ----------
    M, C, G, K : (..., n, n) arrays
        Mass, damping, gyroscopic and stiffness matrices (SI).
    omega : float or (...,) array
        Orbital rate, rad/s.

    Returns
    -------
    (...,) bool array
    """
    def big(X: np.ndarray) -> np.ndarray:
        return np.abs(X).max(axis=(-2, -1))

    scale = np.maximum(np.asarray(omega) * big(M), np.sqrt(big(K) * big(M)))
    return (big(C) <= NEGLIGIBLE_RTOL * scale) & (big(G) <= NEGLIGIBLE_RTOL * scale)


def _conjugates(lam: np.ndarray) -> np.ndarray:
    """Index of each root's complex conjugate (itself for a real root), per chain."""
    gap = np.abs(lam[..., :, None] - np.conj(lam[..., None, :]))
    return np.argmin(gap, axis=-1)


def _rising(lam: np.ndarray, divergent: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positive real roots, and whether they are as many as the divergent modes (then each
    divergent mode gets one of them: with G = 0 and C >= 0 a root in the right half-plane is
    real, one per negative eigenvalue of K)."""
    rising = (lam.imag == 0) & (lam.real > 1e-9 * np.abs(lam).max(axis=-1, keepdims=True))
    return rising, rising.sum(axis=-1) == divergent.sum(axis=-1)


def _misplaced(owner: np.ndarray, partner: np.ndarray, rising: np.ndarray,
               divergent: np.ndarray, matched: np.ndarray) -> np.ndarray:
    """Per chain: some mode does not own exactly two roots, a conjugate pair is split, or
    (where ``matched``) a divergent mode does not own exactly one positive real root."""
    n = divergent.shape[-1]
    mine = owner[..., None, :] == np.arange(n)[:, None]  # (..., mode, root)
    together = np.take_along_axis(owner, partner, axis=-1) == owner
    ups = (mine & rising[..., None, :]).sum(axis=-1)
    return (np.any(mine.sum(axis=-1) != 2, axis=-1) | ~np.all(together, axis=-1)
            | (matched & np.any(ups != divergent, axis=-1)))


def assign_roots(lam: np.ndarray, mac: np.ndarray, divergent: np.ndarray) -> np.ndarray:
    """Owner mode of each root of one chain: every mode gets exactly two roots, a conjugate
    pair stays together, each divergent mode one positive real root (when there are as many
    as divergent modes), and the total modal assurance criterion is largest.

    The one-to-one assignment (:func:`scipy.optimize.linear_sum_assignment`, two slots per
    mode, the first slot of a divergent mode kept for a positive real root) first; a
    conjugate pair it splits between two modes (its halves score alike, so ties can) is then
    joined in whichever of the two modes loses the least, the root it displaces moving to
    the other.

    Parameters
    ----------
    lam : (2n,) complex array
        Roots of the state matrix.
    mac : (2n, n) array
        M-weighted modal assurance criterion (0 to 1) of each root's shape against each mode.
    divergent : (n,) bool array
        Modes with a negative eigenvalue of K x = w^2 M x.

    Returns
    -------
    (2n,) int array
    """
    n = mac.shape[1]
    partner = _conjugates(lam)
    rising, matched = _rising(lam, divergent)
    score = mac.copy()
    if matched:  # a positive real root outside a divergent mode scores below any MAC
        score -= 2.0 * (rising[:, None] & ~divergent[None, :])
    owner = np.argmax(score, axis=1)
    if not _misplaced(owner, partner, rising, divergent, matched):
        return owner
    from scipy.optimize import linear_sum_assignment

    slots = np.repeat(score, 2, axis=1)
    if matched:  # the first slot of a divergent mode takes a positive real root only
        first = np.zeros(2 * n, bool)
        first[0::2] = divergent
        slots -= 2.0 * (first[None, :] & ~rising[:, None])
        slots -= 2.0 * (~first[None, :] & rising[:, None])
    rows, cols = linear_sum_assignment(-slots)
    owner = np.empty(2 * n, int)
    owner[rows] = cols // 2
    for _ in range(2 * n):
        split = [i for i in range(2 * n) if owner[partner[i]] != owner[i]]
        if not split:
            break
        i = split[0]
        j = int(partner[i])
        a, b = owner[i], owner[j]
        x = next(r for r in np.flatnonzero(owner == a) if r != i)  # a's other root
        y = next(r for r in np.flatnonzero(owner == b) if r != j)
        join_a = score[j, a] + score[x, b] - score[j, b] - score[x, a]
        join_b = score[i, b] + score[y, a] - score[i, a] - score[y, b]
        if join_a >= join_b:
            owner[j], owner[x] = a, b
        else:
            owner[i], owner[y] = b, a
    return owner


def mode_roots(lam: np.ndarray, V: np.ndarray, M: np.ndarray, shapes: np.ndarray,
               ev: np.ndarray) -> np.ndarray:
    """The two state-matrix roots of each undamped mode, batched: (F, n, 2) complex.

    Each root goes to the undamped mode its eigenvector's displacement part resembles most
    (M-weighted modal assurance criterion); where that does not give every mode exactly two
    roots with conjugate pairs together and each divergent mode its positive real root,
    :func:`assign_roots` makes it one-to-one.

    Parameters
    ----------
    lam : (F, 2n) complex array
    V : (F, 2n, 2n) complex array
        Eigenvectors of the state matrices, in columns.
    M : (F, n, n) array
    shapes : (F, n, n) array
        Undamped mode shapes, in columns.
    ev : (F, n) array
        Their eigenvalues omega_k^2 / Omega^2 (negative beyond round-off: divergent).
    """
    n = M.shape[-1]
    X = V[:, :n]
    cross = np.abs(np.swapaxes(X.conj(), -1, -2) @ M @ shapes) ** 2
    norm_x = np.real(np.einsum("fir,fij,fjr->fr", X.conj(), M, X))
    norm_s = np.einsum("fik,fij,fjk->fk", shapes, M, shapes)
    mac = cross / (norm_x[:, :, None] * norm_s[:, None, :])
    tol = NEUTRAL_RTOL * np.maximum(1.0, np.abs(ev).max(axis=1, initial=0.0))
    divergent = ev < -tol[:, None]
    rising, matched = _rising(lam, divergent)
    score = mac - 2.0 * (matched[:, None, None] & rising[:, :, None] & ~divergent[:, None, :])
    owner = np.argmax(score, axis=2)
    for f in np.flatnonzero(_misplaced(owner, _conjugates(lam), rising, divergent, matched)):
        owner[f] = assign_roots(lam[f], mac[f], divergent[f])
    order = np.argsort(owner, axis=1, kind="stable")  # mode 0's two roots, mode 1's, ...
    return np.take_along_axis(lam, order, axis=1).reshape(lam.shape[0], n, 2)


def root_numbers(roots: np.ndarray, omega: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Damped frequency (cycles per orbit), damping ratio and growth (per radian of orbit) of
    modes from their two roots l1, l2: w_n^2 = l1 l2, zeta = -(l1 + l2) / (2 w_n), damped
    frequency max |Im l| (both NaN unless w_n^2 > 0: a saddle +a, -b), growth max Re l (0
    for Re l > 0 within round-off, 1e-9 of the largest |l|, of the imaginary axis).

    Parameters
    ----------
    roots : (F, n, 2) complex array, rad/s
    omega : (F,) array, rad/s
    """
    wn2 = np.real(roots[..., 0] * roots[..., 1])
    ok = wn2 > 0.0
    wn = np.sqrt(np.where(ok, wn2, 1.0))
    om = np.asarray(omega, dtype=float)[:, None]
    zeta = np.where(ok, -np.real(roots.sum(axis=-1)) / (2.0 * wn), np.nan)
    damped = np.where(ok, np.abs(roots.imag).max(axis=-1) / om, np.nan)
    # a root on the imaginary axis to round-off (as ModalResult judges it) does not grow
    grow = np.real(roots).max(axis=-1)
    tol = 1e-9 * np.abs(roots).max(axis=(-2, -1), initial=0.0)[:, None]
    grow = np.where((grow > 0) & (grow <= tol), 0.0, grow)
    return damped, zeta, grow / om


def planar_kinds(ev: np.ndarray, zeta: np.ndarray, stable: np.ndarray,
                 on_axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Kinds of the planar modes, batched, and which are neutral.

    A mode is "neutral" when K x = w^2 M x gives it zero stiffness to round-off
    (:data:`NEUTRAL_RTOL`): nothing restores it. Otherwise the gyroscopic coupling, when it
    holds every root of the full model on the imaginary axis of a K that is not positive
    definite, makes every mode "oscillatory"; else a negative value is "divergent", zeta >= 1
    "overdamped", the rest "oscillatory".

    Parameters
    ----------
    ev : (F, n) array
        omega_k^2 / Omega^2.
    zeta : (F, n) array
    stable, on_axis : (F,) bool arrays
        K positive definite; every root of the state matrix has Re l <= 0 to round-off.

    Returns
    -------
    kinds : (F, n) str array
    neutral : (F, n) bool array
    """
    tol = NEUTRAL_RTOL * np.maximum(1.0, np.abs(ev).max(axis=1, initial=0.0))
    neutral = np.abs(ev) <= tol[:, None]
    kinds = np.where(ev < 0, "divergent",
                     np.where(np.nan_to_num(zeta) >= 1.0, "overdamped", "oscillatory"))
    kinds[(on_axis & ~stable)[:, None] & ~neutral] = "oscillatory"
    kinds[neutral] = "neutral"
    return kinds.astype("<U11"), neutral


def _normalize(vectors: np.ndarray) -> np.ndarray:
    idx = np.argmax(np.abs(vectors), axis=0)
    return vectors / vectors[idx, np.arange(vectors.shape[1])]


def kinetic_energy_shares(lin: LinearModel, shapes_abs: np.ndarray, m: np.ndarray,
                          I33: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Per-body kinetic energy of each mode (rows sum to 1).

    Body p's energy for absolute rates w is 1/2 m_p |sum_k v_pk w_k|^2 + 1/2 I33_p w_p^2,
    with e_p = sum_k R(theta_k) v_pk (about the vertical, R = identity).
    """
    trans = np.einsum("pka,km->mpa", v, shapes_abs)
    energy = 0.5 * m[None, :] * np.sum(trans**2, axis=-1) + 0.5 * I33[None, :] * shapes_abs.T**2
    return energy / energy.sum(axis=1, keepdims=True)


def modes(lin: LinearModel | Spacecraft, m: np.ndarray | None = None,
          I33: np.ndarray | None = None, v: np.ndarray | None = None) -> ModalResult:
    """Modal analysis of a linear model.

    Natural frequencies in cycles per orbit are sqrt(eig(K, M)) / Omega; with the paper's
    notation, ``M phi'' + 3 Omega^2 K_paper phi = 0`` gives (w/Omega)^2 = 3 eig(K_paper, M).
    Planar damped frequencies, damping ratios and growth come from the two roots of the state
    matrix each undamped mode is given (:func:`mode_roots`); a mode of zero stiffness to
    round-off is "neutral" (:func:`planar_kinds`).

    Parameters
    ----------
    lin : LinearModel or Spacecraft
        A Spacecraft is linearized first (:func:`chainsat.linearize`, about its equilibrium).
    m, I33, v : arrays, optional
        Masses, moments and mass-centre vectors for the energy shares; taken from the
        linear model's spacecraft when it was made by :func:`chainsat.linearize`.

    Raises
    ------
    TypeError
        If ``lin`` is neither a LinearModel nor a Spacecraft.
    """
    if isinstance(lin, Spacecraft):
        from .linear import linearize

        lin = linearize(lin)
    elif not isinstance(lin, LinearModel):
        raise TypeError(f"modes() needs a LinearModel (or a Spacecraft), got "
                        f"{type(lin).__name__}: call chainsat.linearize(spacecraft) first")
    if lin.is_spatial:
        return _spatial_modes(lin)
    m = lin.masses if m is None else m
    I33 = lin.I33 if I33 is None else I33
    v = lin.cm_vectors if v is None else v
    evals, vecs = eigh_pair(lin.K, lin.M)
    order = np.argsort(evals)
    evals, vecs = evals[order], vecs[:, order]
    shapes = _normalize(vecs)
    n = lin.n
    T = np.tril(np.ones((n, n)))
    shapes_abs = T @ shapes
    if m is None or I33 is None or v is None:
        energy = np.full((n, n), np.nan)
    else:
        theta = T @ lin.phi_eq
        # rotate v into the equilibrium attitude: body k's vector turns with theta_k
        cs, sn = np.cos(theta), np.sin(theta)
        vr = np.stack([cs[None, :] * v[..., 0] - sn[None, :] * v[..., 1],
                       sn[None, :] * v[..., 0] + cs[None, :] * v[..., 1]], axis=-1)
        energy = kinetic_energy_shares(lin, shapes_abs, m, I33, vr)
    ev = evals / lin.omega**2
    A, _ = lin.state_matrices()
    lam_all, V = np.linalg.eig(A)
    roots = mode_roots(lam_all[None], V[None], lin.M[None], shapes[None], ev[None])
    damped, zeta, growth = (x[0] for x in root_numbers(roots, np.array([lin.omega])))
    if negligible_damping(lin.M, lin.C, lin.G, lin.K, lin.omega):
        # Undamped and non-gyroscopic: exact from the symmetric problem; a divergent mode
        # has no frequency or damping ratio (NaN) and grows at sqrt(-w^2).
        with np.errstate(invalid="ignore"):
            damped = np.where(ev >= 0, np.sqrt(np.abs(ev)), np.nan)
        zeta = np.where(ev >= 0, 0.0, np.nan)
        growth = np.where(ev < 0, np.sqrt(np.abs(ev)), 0.0)
    static = bool(ev[0] > 0 and lin.is_statically_stable())
    on_axis = np.array([_on_axis(lam_all)])
    kinds, neutral = planar_kinds(ev[None], zeta[None], np.array([static]), on_axis)
    neutral = neutral[0]
    # nothing restores a neutral mode: no frequency, it neither grows nor decays
    ev, damped, growth = (np.where(neutral, 0.0, x) for x in (ev, damped, growth))
    zeta = np.where(neutral, np.nan, zeta)
    return ModalResult(
        body_names=list(lin.body_names),
        omega=lin.omega,
        eigenvalues=ev,
        shapes=shapes,
        shapes_absolute=shapes_abs,
        energy_share=energy,
        damped_cycles_per_orbit=damped,
        damping_ratio=zeta,
        stable=static and not neutral.any(),
        state_eigenvalues=lam_all,
        kinds=[str(k) for k in kinds[0]],
        growth=growth,
    )


def _on_axis(lam: np.ndarray) -> bool:
    """Every root has Re l <= 0 to round-off (relative to the largest |l|)."""
    if lam.size == 0:
        return False
    return bool(np.all(np.real(lam) <= 1e-9 * np.max(np.abs(lam))))


def _spatial_modes(lin: LinearModel) -> ModalResult:
    """Modes of the three-dimensional linear model from the first-order eigenproblem.

    With gyroscopic coupling (roll-yaw) the symmetric problem K x = w^2 M x does not give the
    frequencies; the eigenvalues l of the state matrix do: a mode is a conjugate pair
    (frequency |Im l| / Omega cycles per orbit, damping ratio -Re l / |l|), or a real root
    (divergence when positive), or "neutral" (a zero root of a singular K: nothing restores
    it). Each mode's kinetic energy is split over the bodies with their
    velocity Jacobians; a mode is labelled "pitch" when all its energy is in rotations about
    t3 and in-plane translations, "roll-yaw" when none is, else "coupled".
    """
    n = lin.n
    lam, V = _block_eig(lin)
    scale = max(float(np.max(np.abs(lam))), lin.omega)
    tol = 1e-7 * scale
    # one representative per mode: Im > 0 for pairs, each real root by itself
    keep = [i for i in range(2 * n) if lam[i].imag > tol or abs(lam[i].imag) <= tol]
    reals = [i for i in keep if abs(lam[i].imag) <= tol]
    pairs = [i for i in keep if lam[i].imag > tol]
    modes_idx: list[tuple[int, ...]] = [(i,) for i in pairs]
    # real roots come in +-a pairs (divergence) or as overdamped pairs: group by magnitude
    reals = sorted(reals, key=lambda i: lam[i].real)
    while reals:
        i = reals.pop()
        if reals:
            j = min(reals, key=lambda r: abs(abs(lam[r].real) - abs(lam[i].real)))
            reals.remove(j)
            modes_idx.append((i, j))
        else:
            modes_idx.append((i,))
    # K singular to round-off (on the gravity-gradient scale Omega^2 M, or K's own): a zero
    # root is then a neutral direction, not a slow mode; the double zero root of an undamped
    # one splits by about sqrt(round-off), hence the looser test on the roots
    k_ev = np.linalg.eigvalsh(0.5 * (lin.K + lin.K.T))
    singular = bool(np.min(np.abs(k_ev)) <= NEUTRAL_RTOL * max(
        lin.omega**2 * float(np.max(np.abs(lin.M))), float(np.max(np.abs(k_ev)))))
    freq, growth, zeta, kinds, shapes = [], [], [], [], []
    for idx in modes_idx:
        roots = lam[list(idx)]
        lead = roots[np.argmax(roots.real)]
        f = abs(lead.imag) / lin.omega
        g = float(np.max(roots.real)) / lin.omega
        freq.append(f)
        growth.append(g)  # per radian of orbit
        mag = abs(lead)
        zeta.append(-lead.real / mag if mag > 0 and f > 0 else np.nan)
        if singular and abs(lead) <= 1e-6 * scale:
            kinds.append("neutral")
            freq[-1], growth[-1], zeta[-1] = 0.0, 0.0, np.nan
        elif g > 1e-7 * scale / lin.omega:
            kinds.append("flutter" if f > 1e-7 else "divergent")
        else:
            kinds.append("oscillatory" if f > 1e-7 else "overdamped")
        shapes.append(V[:n, idx[0]])
    order = np.lexsort((np.array(growth), np.array(freq)))
    freq = np.array(freq)[order]
    growth = np.array(growth)[order]
    zeta = np.array(zeta)[order]
    kinds = [kinds[i] for i in order]
    S = np.stack([shapes[i] for i in order], axis=1)
    S = S / S[np.argmax(np.abs(S), axis=0), np.arange(S.shape[1])]
    energy, labels = _spatial_energy(lin, S)
    evals = np.where(np.array(kinds) == "divergent", -growth**2, freq**2)
    if np.any(lin.C):
        evals = _undamped_eigenvalues(lin, S)
    evals = np.where(np.array(kinds) == "neutral", 0.0, evals)
    return ModalResult(
        body_names=list(lin.body_names), omega=lin.omega, eigenvalues=evals,
        shapes=np.real(S), shapes_absolute=np.real(S), energy_share=energy,
        damped_cycles_per_orbit=freq, damping_ratio=zeta,
        stable=bool(lin.is_statically_stable()
                    and all(k in ("oscillatory", "overdamped") for k in kinds)),  # no neutral
        state_eigenvalues=lam, labels=labels, kinds=kinds, dof_names=list(lin.dof_names),
        complex_shapes=S, growth=growth, spatial=True)


def _block_eig(lin: LinearModel, A: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and eigenvectors of the state matrix, one decoupled group at a time.

    Coordinates that M, G, K and C do not couple (pitch and roll-yaw of a planar chain) are
    solved apart, so a pitch and a roll-yaw mode of equal frequency keep shapes that lie in
    their own group instead of an arbitrary mix of the two (which would defeat the labels).
    """
    from scipy.sparse.csgraph import connected_components

    n = lin.n
    if A is None:
        A, _ = lin.state_matrices()
    W = sum(np.abs(X) for X in (lin.M, lin.G, lin.K, lin.C))
    linked = W > 1e-13 * max(float(W.max()), np.finfo(float).tiny)
    count, group = connected_components(linked, directed=False)
    lam = np.empty(2 * n, complex)
    V = np.zeros((2 * n, 2 * n), complex)
    col = 0
    for g in range(count):
        idx = np.flatnonzero(group == g)
        s = np.concatenate([idx, n + idx])
        lg, vg = np.linalg.eig(A[np.ix_(s, s)])
        k = len(s)
        lam[col:col + k] = lg
        V[s, col:col + k] = vg
        col += k
    return lam, V


def _undamped_eigenvalues(lin: LinearModel, S: np.ndarray) -> np.ndarray:
    """omega_k^2 / Omega^2 of the damped modes' undamped counterparts (C = 0, gyroscopic
    coupling kept), as the planar ``eigenvalues`` are of K x = w^2 M x: each damped shape is
    assigned its own undamped mode, the one-to-one assignment that maximizes the total
    M-weighted modal assurance criterion (so the set of values is exactly the undamped set,
    however heavily damped the modes are); an imaginary root i w gives (w / Omega)^2, a real
    one a gives -(a / Omega)^2 (divergent)."""
    from scipy.optimize import linear_sum_assignment

    n = lin.n
    Minv = np.linalg.inv(lin.M)
    A0 = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ lin.K, -Minv @ lin.G]])
    lam0, V0 = _block_eig(lin, A0)
    scale = max(float(np.max(np.abs(lam0))) / lin.omega, 1.0)
    tol = 1e-7 * scale * lin.omega
    # one root per undamped mode: i w with w > 0, or the non-negative root of a real pair
    rep = (lam0.imag > tol) | ((np.abs(lam0.imag) <= tol) & (lam0.real >= -tol))
    if rep.sum() < S.shape[1]:  # not expected from M, G, K; keep every root then
        rep[:] = True
    lam0, V0 = lam0[rep], V0[:, rep]
    X = V0[:n]
    cross = np.abs(X.conj().T @ lin.M @ S) ** 2
    norm_x = np.real(np.einsum("ir,ij,jr->r", X.conj(), lin.M, X))
    norm_s = np.real(np.einsum("ik,ij,jk->k", S.conj(), lin.M, S))
    mac = cross / np.outer(norm_x, norm_s)
    owner = np.empty(S.shape[1], int)
    rows, cols = linear_sum_assignment(-mac)
    owner[cols] = rows
    root = lam0[owner] / lin.omega
    real = np.abs(root.imag) <= 1e-7 * scale
    return np.where(real, -root.real**2, root.imag**2)


def _spatial_energy(lin: LinearModel, S: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """Per-body kinetic-energy shares of complex mode shapes, and the pitch/roll-yaw label."""
    Jw, Jv = lin.body_jacobians
    m = lin.masses
    Ic = lin.inertia_eq
    w = np.einsum("kaj,jm->mka", Jw, S)  # (mode, body, 3)
    v = np.einsum("kaj,jm->mka", Jv, S)
    e_rot = 0.5 * np.real(np.einsum("mka,kab,mkb->mk", w.conj(), Ic, w))
    e_tr = 0.5 * m[None, :] * np.sum(np.abs(v) ** 2, axis=-1)
    energy = e_rot + e_tr
    shares = energy / energy.sum(axis=1, keepdims=True)
    # in-plane part: rotation about t3 (t3 component of w, with the t3 rows of Ic) and
    # translation in t1-t2
    e_in = (0.5 * Ic[None, :, 2, 2] * np.abs(w[..., 2]) ** 2
            + 0.5 * m[None, :] * np.sum(np.abs(v[..., :2]) ** 2, axis=-1)).sum(axis=1)
    frac = e_in / energy.sum(axis=1)
    labels = ["pitch" if f > 1 - 1e-6 else "roll-yaw" if f < 1e-6 else "coupled" for f in frac]
    return shares, labels

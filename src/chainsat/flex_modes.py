"""Coupled modes of a spacecraft with flexible bodies, labelled by their energy (the function
:func:`flexible_modes`, ``chainsat.flexible_modes``).

The modes of the hybrid-coordinate linear model (:mod:`chainsat.dynamics.flexible`): the
eigenvalues of its first-order state matrix, each mode labelled "attitude", "hinge" or
"elastic" by the group of coordinates that holds the largest share of its kinetic energy, with
the hinges free (the hinge coordinates move) or locked (removed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dynamics.flexible import GROUPS, FlexibleLinearModel, flexible_linear_model
from .errors import ModelError
from .model import Spacecraft

HINGE_OPTIONS = ("free", "locked")


@dataclass(frozen=True)
class FlexibleModes:
    """Modes of ``M z'' + (C + G) z' + K z = 0`` in hybrid coordinates, lowest first.

    Attributes
    ----------
    name : str
        The spacecraft's name.
    omega : float
        Orbital rate, rad/s.
    frequencies_hz : (n_modes,) array
        Damped frequencies |Im l| / 2 pi, Hz (0 for a real root).
    damping_ratio : (n_modes,) array
        -Re l / |l| (NaN for a zero root).
    energy_share : (n_modes, 3) array
        Share of each mode's kinetic energy z'^H M z' in the attitude, hinge and elastic
        coordinates (rows sum to 1; the rigid-elastic coupling terms are split half to each
        side, so a share can fall slightly outside [0, 1]).
    labels : list of str
        The group with the largest share.
    shapes : (n_dof, n_modes) complex array
        Mode shapes, largest entry 1.
    dof_names : list of str
    hinges : str
        "free" or "locked".
    """

    name: str
    omega: float
    frequencies_hz: np.ndarray
    damping_ratio: np.ndarray
    energy_share: np.ndarray
    labels: list[str]
    shapes: np.ndarray
    dof_names: list[str]
    hinges: str

    @property
    def cycles_per_orbit(self) -> np.ndarray:
        """The frequencies in cycles per orbit."""
        return 2.0 * np.pi * self.frequencies_hz / self.omega

    def __repr__(self) -> str:
        count = {g: self.labels.count(g) for g in GROUPS}
        low = ", ".join(f"{f:.4g}" for f in self.frequencies_hz[self.frequencies_hz > 0][:3])
        return (f"FlexibleModes({self.name}, hinges {self.hinges}: {len(self.labels)} modes "
                f"({count['attitude']} attitude, {count['hinge']} hinge, {count['elastic']} "
                f"elastic); lowest nonzero {low} Hz)")

    def to_pandas(self):
        """One row per mode: frequency, damping, label and energy shares."""
        import pandas as pd

        data = {"frequency_hz": self.frequencies_hz, "cycles_per_orbit": self.cycles_per_orbit,
                "damping_ratio": self.damping_ratio, "label": self.labels}
        for j, g in enumerate(GROUPS):
            data[f"share_{g}"] = self.energy_share[:, j]
        return pd.DataFrame(data, index=pd.RangeIndex(1, len(self.labels) + 1, name="mode"))

    def to_xarray(self):
        """Dataset with dimensions ``mode``, ``group`` and ``dof`` (shape magnitudes)."""
        import xarray as xr

        mode = np.arange(1, len(self.labels) + 1)
        return xr.Dataset(
            {"frequency": ("mode", self.frequencies_hz, {"units": "Hz"}),
             "damping_ratio": ("mode", self.damping_ratio),
             "label": ("mode", np.array(self.labels, dtype=object)),
             "energy_share": (("mode", "group"), self.energy_share),
             "shape_magnitude": (("dof", "mode"), np.abs(self.shapes))},
            coords={"mode": mode, "group": list(GROUPS), "dof": self.dof_names},
            attrs={"spacecraft": self.name, "hinges": self.hinges,
                   "orbital_rate_rad_s": self.omega})

    def _repr_html_(self) -> str:
        from . import display as d

        rows = [(k + 1, d.number(f), d.number(z), lab,
                 *(f"{100 * s:.1f}%" for s in self.energy_share[k]))
                for k, (f, z, lab) in enumerate(zip(self.frequencies_hz, self.damping_ratio,
                                                    self.labels, strict=True))]
        return d.block(f"FlexibleModes of {self.name} (hinges {self.hinges})",
                       d.text(repr(self)),
                       d.table(["mode", "Hz", "zeta", "label", *GROUPS], rows,
                               "kinetic-energy share per group of coordinates"))

    def plot(self, ax=None):
        """Bar chart of the energy shares per mode against frequency; returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        k = np.arange(len(self.labels))
        bottom = np.zeros(len(k))
        for j, g in enumerate(GROUPS):
            share = np.clip(self.energy_share[:, j], 0.0, None)
            ax.bar(k + 1, share, bottom=bottom, label=g)
            bottom += share
        ax.set_xticks(k + 1, [f"{f:.3g}" for f in self.frequencies_hz], rotation=60)
        ax.set_xlabel("mode frequency, Hz")
        ax.set_ylabel("kinetic-energy share")
        ax.set_title(f"{self.name}: coupled modes (hinges {self.hinges})")
        ax.legend()
        return ax


def modes_of(lin: FlexibleLinearModel, name: str = "spacecraft") -> FlexibleModes:
    """The modes of a hybrid-coordinate linear model (see :class:`FlexibleModes`).

    Each complex pair gives one mode (its root with Im l > 0); each real root is a mode of
    its own (frequency 0).
    """
    n = lin.n
    A, _ = lin.state_matrices()
    lam, V = np.linalg.eig(A)
    scale = max(float(np.max(np.abs(lam))), lin.omega)
    tol = 1e-9 * scale
    keep = [i for i in range(2 * n) if lam[i].imag > tol or abs(lam[i].imag) <= tol]
    freq = np.array([max(lam[i].imag, 0.0) / (2 * np.pi) if lam[i].imag > tol else 0.0
                     for i in keep])
    mag = np.abs(lam[keep])
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = np.where(mag > tol, -lam[keep].real / mag, np.nan)
    order = np.lexsort((-lam[keep].real, freq))
    keep = [keep[i] for i in order]
    freq, zeta = freq[order], zeta[order]
    # the velocity part z' = l z carries the kinetic energy; the position part is the shape
    S = V[:n, keep]
    S = S / S[np.argmax(np.abs(S), axis=0), np.arange(S.shape[1])]
    MS = lin.M @ S
    part = np.real(np.conj(S) * MS)  # (dof, mode): each coordinate's share of z^H M z
    total = part.sum(axis=0)
    groups = np.array(lin.groups)
    share = np.stack([part[groups == g].sum(axis=0) for g in GROUPS], axis=1) / total[:, None]
    labels = [GROUPS[j] for j in np.argmax(share, axis=1)]
    return FlexibleModes(name, lin.omega, freq, zeta, share, labels, S, list(lin.dof_names),
                         "locked" if lin.hinges_locked else "free")


def flexible_modes(sc: Spacecraft, hinges: str = "free", warn: bool = True) -> FlexibleModes:
    """Coupled modes of a spacecraft with flexible bodies (rigid bodies stay rigid).

    Parameters
    ----------
    sc : Spacecraft
        On a circular orbit; flexible bodies carry a :class:`~chainsat.model.Flex`.
    hinges : {"free", "locked"}
        "locked": the hinge coordinates removed (the hinges-locked modes).
    warn : bool
        Warnings of the linearization.

    Returns
    -------
    FlexibleModes
    """
    if hinges not in HINGE_OPTIONS:
        raise ModelError("hinges", hinges, f"must be one of {', '.join(HINGE_OPTIONS)}")
    lin = flexible_linear_model(sc, warn)
    if hinges == "locked":
        lin = lin.locked()
    return modes_of(lin, sc.name)

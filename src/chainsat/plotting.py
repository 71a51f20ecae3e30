"""Figures laid out like the paper's: Fig. 3, the natural response of the chain."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any


def fig3(res: Any, path: str | os.PathLike | None = None, fig: Any = None) -> Any:
    """Each body's angle from the local vertical phi_0p (deg) and rate dphi_0p/dtheta
    against the orbital angle in orbits, one row per body (Hablani, Fig. 3).

    Parameters
    ----------
    res : SimulationResult
    path : path, optional
        Save the figure there, atomically (format from the suffix).
    fig : matplotlib Figure, optional
        Draw into this figure; by default a new one (without pyplot when ``path`` is given, so
        that no display is needed).

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = res.n
    if fig is None:
        size = (9.0, 1.6 * n + 1.0)
        if path is None:
            import matplotlib.pyplot as plt

            fig = plt.figure(figsize=size)
        else:
            from matplotlib.figure import Figure

            fig = Figure(figsize=size)
    axes = fig.subplots(n, 2, sharex=True, squeeze=False)
    x = res.orbits
    names = res.spacecraft.body_names
    for j in range(n):
        axes[j, 0].plot(x, res.phi_abs_deg[:, j], lw=0.8)
        axes[j, 0].set_ylabel(f"{names[j]}\nphi_0{j}, deg")
        axes[j, 1].plot(x, res.dphi_abs_dtheta[:, j], lw=0.8, color="C1")
        axes[j, 1].set_ylabel(f"dphi_0{j}/dtheta")
        for ax in axes[j]:
            ax.grid(True, lw=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("orbital angle theta, orbits")
    title = f"{res.spacecraft.name}: response, model '{res.model}'"
    if not res.complete:
        title += f"  [INCOMPLETE: {res.status}]"
    fig.suptitle(title)
    fig.tight_layout()
    if path is not None:
        from .io.atomic import atomic_write

        fmt = Path(path).suffix.lstrip(".") or "png"
        atomic_write(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=120))
    return fig

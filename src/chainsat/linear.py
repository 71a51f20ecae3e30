"""Linearization about an equilibrium: :func:`linearize`, the entry of the linear analyses.

The equations of the linear model (M, C, G, K and the inputs, Eqs. 46, 55, 57) and the
equilibrium search live with the nonlinear equations, in :mod:`chainsat.dynamics.linearization`;
this module is the public entry that picks the dynamics (planar or three-dimensional) of a
spacecraft and asks it for its linear model.
"""

from __future__ import annotations

import numpy as np

from .dynamics.linearization import LinearModel, eigh_pair, equilibrium, require_circular
from .model import Spacecraft

__all__ = ["LinearModel", "eigh_pair", "equilibrium", "linearize"]


def linearize(sc: Spacecraft, phi: np.ndarray | None = None, warn: bool = True,
              spatial: bool | None = None) -> LinearModel:
    """Linear model of the chain about an equilibrium.

    Parameters
    ----------
    sc : Spacecraft
    phi : (n,) array, optional
        Planar model: relative angles (rad) to linearize about. By default phi = 0 if that is
        an equilibrium; otherwise the equilibrium found from phi = 0, with a
        :class:`NonEquilibriumWarning`.
    warn : bool
        Emit warnings for non-equilibrium and unstable configurations.
    spatial : bool, optional
        Use the three-dimensional model (roll, pitch and yaw; minimal coordinates). By default
        whenever the spacecraft needs it (:attr:`Spacecraft.needs_3d`); ``True`` forces it.

    Returns
    -------
    LinearModel
    """
    require_circular(sc)
    from .dynamics.system import PlanarDynamics, dynamics_of

    dyn = dynamics_of(sc, spatial=spatial)
    if isinstance(dyn, PlanarDynamics):
        return dyn.linearize(warn, phi)
    if phi is not None:
        raise ValueError("phi applies to the planar model; the three-dimensional "
                         "linearization finds its equilibrium itself")
    return dyn.linearize(warn)

"""Applied loads on the bodies: a force at a point of each body plus a couple.

The three-dimensional recursion takes them as one wrench per body, (n, 9) rows of couple
(body components, N m, about the body's mass centre), force (body components, N) and point
of application (body frame, m, from the body's reference point: B0's mass centre, another
body's inboard hinge O_n), :mod:`chainsat.dynamics.articulated`. :func:`pack_wrenches` builds
those rows; :func:`planar_torques` gives the paper's planar route the same loads by Eqs. (37)
and (39), in-plane parts only.

In both routes the net applied force's mass-weighted share is removed at each body's mass
centre: the composite mass centre follows its orbit (the paper's Eqs. 5 and 14; Eq. 15 asks
sum F_E^n = 0), what perturbs the orbit itself being the orbit model's part.
"""

from __future__ import annotations

import numpy as np

from ..errors import ChainsatWarning, ModelError
from ..model import ChainArrays, Spacecraft

__all__ = ["pack_wrenches", "planar_torques"]


def _rows(name: str, value, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape[-2:] != shape:
        raise ModelError(name, f"shape {arr.shape}", f"must end in {shape}: one 3-vector "
                         "per body (body frame)")
    if not np.all(np.isfinite(arr)):
        raise ModelError(name, "non-finite", "must be finite numbers")
    return arr


def mass_centres(sc: Spacecraft) -> np.ndarray:
    """Each body's mass centre from its reference point (body frame, m), (n, 3): zero for B0
    (its reference point is its mass centre), c_n for the others."""
    out = np.array([b.c for b in sc.bodies], dtype=float)
    out[0] = 0.0
    return out


def pack_wrenches(torque: np.ndarray, force: np.ndarray | None,
                  point: np.ndarray | None, centres: np.ndarray) -> np.ndarray:
    """The (..., n, 9) wrench rows of the three-dimensional recursion.

    Parameters
    ----------
    torque : (..., n, 3) array
        Couple on each body, body components, N m.
    force : (..., n, 3) array or None
        Force on each body, body components, N (None: none).
    point : (..., n, 3) array or None
        Where each force acts, body frame from the body's reference point, m (None: at
        each body's mass centre).
    centres : (n, 3) array
        The mass centres from the reference points (:func:`mass_centres`), the default point.

    Returns
    -------
    (..., n, 9) array
    """
    n = centres.shape[0]
    f = np.zeros_like(torque) if force is None else _rows("body_force", force, (n, 3))
    p = centres if point is None else _rows("force_point", point, (n, 3))
    shape = np.broadcast_shapes(torque.shape, f.shape, np.shape(p))
    return np.concatenate([np.broadcast_to(torque, shape), np.broadcast_to(f, shape),
                           np.broadcast_to(p, shape)], axis=-1)


_warned: set[str] = set()


def _warn_once(key: str, text: str) -> None:
    import warnings

    if key not in _warned:
        _warned.add(key)
        warnings.warn(text, ChainsatWarning, stacklevel=4)


def planar_torques(arrays: ChainArrays, theta: np.ndarray, force: np.ndarray,
                   point: np.ndarray | None, names: list[str] | None = None) -> np.ndarray:
    """Forces at points of the planar chain's bodies as torques on its absolute angles.

    Each body's force f_n (in-plane body components turned by theta_n into F_t) at its point
    becomes, with the body's share -(m_n / m) F of the net force F at its mass centre, a
    force F_E^n at O_n and a torque G_E^n about O_n (about the mass centre for B0); Eqs. (37)
    and (39) (:func:`chainsat.dynamics.paper.total_external_loads`) give the generalized
    forces G_ET^m on the relative angles, and Q_theta_k = G_ET^k - G_ET^(k+1) those on the
    absolute angles, which enter the planar equations as body torques do. The out-of-plane
    parts (the force along t3 and its moments about t1, t2) have no place in the plane: a
    non-zero one is dropped with one warning.

    Parameters
    ----------
    arrays : ChainArrays
    theta : (n,) array
        Absolute angles, rad.
    force : (n, 3) array
        Force on each body, body components (axis 3 along t3), N.
    point : (n, 3) array or None
        Points of application, body frame from the reference point, m (None: mass centres).
    names : list of str, optional
        Body names for the warning.

    Returns
    -------
    (n,) array
        Generalized forces on the absolute angles, N m (add them to the body torques).
    """
    from .exact import hinge_forces_to_absolute
    from .paper import total_external_loads

    n = arrays.n
    f = _rows("body_force", force, (n, 3))
    c = np.zeros((n, 2))
    c[1:] = arrays.c[1:]
    if point is None:
        p, out_of_plane = c, f[:, 2] != 0.0
    else:
        full = _rows("force_point", point, (n, 3))
        p = full[:, :2]
        out_of_plane = (f[:, 2] != 0.0) | ((full[:, 2] != 0.0) & np.any(f[:, :2] != 0.0,
                                                                          axis=1))
    if np.any(out_of_plane):
        bad = [names[k] if names else str(k) for k in np.flatnonzero(out_of_plane)]
        _warn_once("planar-force", "the planar model keeps the in-plane part of the applied "
                   f"forces: the out-of-plane part on {', '.join(bad)} is dropped")
    cs, sn = np.cos(theta), np.sin(theta)

    def turn(v):
        return np.stack([cs * v[:, 0] - sn * v[:, 1], sn * v[:, 0] + cs * v[:, 1]], axis=-1)

    F = turn(f[:, :2])
    P, C = turn(p), turn(c)
    net = F.sum(axis=0)
    share = arrays.m[:, None] / arrays.m.sum() * net[None, :]
    torque = (P[:, 0] * F[:, 1] - P[:, 1] * F[:, 0]
              - (C[:, 0] * share[:, 1] - C[:, 1] * share[:, 0]))
    return hinge_forces_to_absolute(total_external_loads(arrays, theta, torque, F - share))

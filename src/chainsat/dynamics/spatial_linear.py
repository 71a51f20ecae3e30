"""Equilibrium and exact linearization of the three-dimensional chain.

Minimal coordinates ``x``: a small rotation vector for B0 and for every spherical hinge (body
components, applied on the right: ``q = q_eq * exp(x/2)``), and the angles of revolute and
universal hinges. About a relative equilibrium (every body at rest in F_t) the speeds are the
time derivatives of these coordinates to first order, so the linear model is

``M x'' + (D + G) x' + K x = B u``

with u = [body torques (3 per body, body components), hinge torques per degree of freedom].
The derivatives come from the O(N) recursion itself by complex-step differentiation: the
kernel runs on complex numbers, and Im f(x + i h e_j) / h is the exact derivative to round-off
(no truncation error, unlike a finite difference). M^-1 comes from the response to unit
generalized forces (the accelerations are exactly linear in them).
"""

from __future__ import annotations

import numpy as np

from .. import rotations as rt
from ..errors import check_memory
from . import articulated as ab
from .spatial_model import SpatialModel, rhs

_H = 1e-30  # complex step


def from_minimal(model: SpatialModel, y_eq: np.ndarray, x: np.ndarray,
                 v: np.ndarray | None = None) -> np.ndarray:
    """The full state of minimal coordinates ``x`` about ``y_eq`` and speeds ``v``
    (complex-safe)."""
    lay = model.layout
    dtype = np.result_type(x, float if v is None else v)
    y = np.array(y_eq, dtype=dtype)
    if v is not None:
        y[lay.nq:] = v
    j = 0
    for k in range(lay.n):
        qs, nd = lay.q_start[k], lay.v_count[k]
        if lay.kinds[k] in ("base", "spherical"):
            y[qs:qs + 4] = rt.quat_mul(np.asarray(y_eq[qs:qs + 4], dtype=dtype),
                                       rt.quat_from_rotvec(x[j:j + 3]))
        else:
            y[qs:qs + nd] = y_eq[qs:qs + nd] + x[j:j + nd]
        j += nd
    return y


def to_minimal(model: SpatialModel, y_ref: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Minimal coordinates and speeds of ``y`` about ``y_ref`` (inverse of
    :func:`from_minimal`)."""
    lay = model.layout
    x = []
    for k in range(lay.n):
        qs, nd = lay.q_start[k], lay.v_count[k]
        if lay.kinds[k] in ("base", "spherical"):
            dq = rt.quat_mul(rt.quat_conj(y_ref[qs:qs + 4]), y[qs:qs + 4] /
                             np.linalg.norm(y[qs:qs + 4]))
            x.extend(rt.rotvec_from_quat(dq))
        else:
            x.extend(y[qs:qs + nd] - y_ref[qs:qs + nd])
    return np.concatenate([x, y[lay.nq:]])


def _accel(model: SpatialModel, y: np.ndarray, bt=None, ht=None) -> np.ndarray:
    return rhs(model, y, bt, ht)[model.layout.nq:]


def equilibrium(model: SpatialModel, y0: np.ndarray | None = None, tol: float = 1e-13,
                max_iter: int = 50) -> tuple[np.ndarray, float]:
    """A relative equilibrium (all bodies at rest in F_t) near ``y0`` by Newton's method.

    Returns the state and the largest residual acceleration (rad/s^2).
    """
    lay = model.layout
    y = np.zeros(lay.size) if y0 is None else np.array(y0, dtype=float)
    if y0 is None:
        y[0] = 1.0
        for k in range(1, lay.n):
            if lay.kinds[k] == "spherical":
                y[lay.q_start[k]] = 1.0
    y[lay.nq:] = 0.0
    nv = lay.nv
    scale = model.omega**2
    res = np.inf
    for it in range(max_iter + 1):
        f = _accel(model, y)
        res = float(np.max(np.abs(f)))
        if res <= tol * scale or it == max_iter:
            break
        J = np.empty((nv, nv))
        for j in range(nv):
            dx = np.zeros(nv, dtype=complex)
            dx[j] = 1j * _H
            J[:, j] = np.imag(_accel(model, from_minimal(model, y, dx))) / _H
        step = np.linalg.lstsq(J, -f, rcond=None)[0]
        y = lay.normalize(from_minimal(model, y, step))
    return wrap_free_angles(model, y), res


def wrap_free_angles(model: SpatialModel, y: np.ndarray) -> np.ndarray:
    """``y`` with each revolute or universal angle that has no spring in (-pi, pi].

    Without a spring the dynamics are 2 pi-periodic in such an angle, so the wrapped state is
    the same configuration (Newton's steps can carry an angle several turns round).
    """
    lay = model.layout
    y = np.array(y, dtype=float)
    for k in range(1, lay.n):
        if lay.kinds[k] not in ("revolute", "universal"):
            continue
        for j in range(int(lay.q_count[k])):
            s = int(lay.q_start[k]) + j
            if model.props[k, ab.P_K + j] == 0.0 and not -np.pi < y[s] <= np.pi:
                y[s] = np.pi - (np.pi - y[s]) % (2.0 * np.pi) + 0.0
    return y


#: Largest condition number of M^-1 accepted: beyond it the inverse has no correct digit left
#: worth the name (double precision carries about 16).
MAX_MASS_CONDITION = 1e14


def _mass_matrix(model: SpatialModel, Minv: np.ndarray) -> np.ndarray:
    """M from M^-1, or a ModelError naming the bodies whose inertias make it singular in
    double precision (allowed inertias span 36 decades; one chain cannot use all of them)."""
    with np.errstate(all="ignore"):
        cond = float(np.linalg.cond(Minv)) if np.all(np.isfinite(Minv)) else np.inf
    if not cond <= MAX_MASS_CONDITION:
        from ..errors import ModelError

        moments = [np.linalg.eigvalsh(np.reshape(model.props[k, ab.P_I:ab.P_I + 9], (3, 3)))
                   for k in range(model.n)]
        big = max(range(model.n), key=lambda k: moments[k].max())
        small = min(range(model.n), key=lambda k: moments[k].min())
        names = model.layout.body_names
        tensor = np.reshape(model.props[big, ab.P_I:ab.P_I + 9], (3, 3))
        given = (np.diag(tensor) if np.count_nonzero(tensor - np.diag(np.diag(tensor))) == 0
                 else tensor)
        raise ModelError(f"body[{big}].inertia_kg_m2 ({names[big]})", given.tolist(),
                         f"the mass matrix is singular in double precision (condition number "
                         f"{cond:.2g} > {MAX_MASS_CONDITION:g}): principal moments span "
                         f"{moments[small].min():.3g} ({names[small]}) to "
                         f"{moments[big].max():.3g} kg m^2; bring them closer together")
    M = np.linalg.inv(Minv)
    return 0.5 * (M + M.T)


def linear_matrices(model: SpatialModel, y_eq: np.ndarray) -> dict[str, np.ndarray]:
    """M, D, G, K, B of the linear model about the relative equilibrium ``y_eq``.

    Returns a dict with ``M`` (nv, nv) kg m^2, ``D`` damping and ``G`` gyroscopic (N m s),
    ``K`` stiffness (N m), ``B`` (nv, 3 n + nv - 3) input matrix and ``A`` the first-order
    state matrix for [x, x'].
    """
    lay = model.layout
    nv, n = lay.nv, lay.n
    nh = nv - 3
    # M^-1, M, Ax, Av, K, D, G, their sums and B: about 12 (nv, nv) float arrays
    check_memory(12 * 8.0 * nv * (nv + 3 * n), "body", f"{n} bodies",
                 f"the three-dimensional linear model's dense {nv} x {nv} matrices")
    f0 = _accel(model, y_eq)
    # accelerations are linear in the inputs: unit generalized forces give M^-1 exactly
    Minv = np.empty((nv, nv))
    for j in range(nv):
        bt = np.zeros((n, 3))
        ht = np.zeros(nh)
        if j < 3:
            bt[0, j] = 1.0
        else:
            ht[j - 3] = 1.0
        Minv[:, j] = _accel(model, y_eq, bt, ht) - f0
    M = _mass_matrix(model, Minv)
    Ax = np.empty((nv, nv))
    Av = np.empty((nv, nv))
    for j in range(nv):
        dx = np.zeros(nv, dtype=complex)
        dx[j] = 1j * _H
        Ax[:, j] = np.imag(_accel(model, from_minimal(model, y_eq, dx))) / _H
        dv = np.zeros(nv, dtype=complex)
        dv[j] = 1j * _H
        Av[:, j] = np.imag(_accel(model, from_minimal(model, y_eq, np.zeros(nv), dv))) / _H
    K = -M @ Ax
    DG = -M @ Av
    D = 0.5 * (DG + DG.T)
    G = 0.5 * (DG - DG.T)
    # inputs: every body torque component, then every hinge torque
    nu = 3 * n + nh
    Bu = np.empty((nv, nu))
    for j in range(nu):
        bt = np.zeros((n, 3))
        ht = np.zeros(nh)
        if j < 3 * n:
            bt[j // 3, j % 3] = 1.0
        else:
            ht[j - 3 * n] = 1.0
        Bu[:, j] = _accel(model, y_eq, bt, ht) - f0
    B = M @ Bu
    A = np.block([[np.zeros((nv, nv)), np.eye(nv)], [Ax, Av]])
    return {"M": M, "D": D, "G": G, "K": 0.5 * (K + K.T), "K_raw": K, "B": B, "A": A}


def body_jacobians(model: SpatialModel, y_eq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Jacobians of each body's angular velocity (n, 3, nv) and mass-centre velocity
    (n, 3, nv), F_t components, with respect to the speeds at ``y_eq`` (exactly linear)."""
    lay = model.layout
    data = model.create_data(float)
    Jw = np.empty((lay.n, 3, lay.nv))
    Jv = np.empty((lay.n, 3, lay.nv))
    for j in range(lay.nv):
        y = np.array(y_eq, dtype=float)
        y[lay.nq:] = 0.0
        y[lay.nq + j] = 1.0
        ab.kinematics(model.ints, model.props, model.omega, y, data.ws, data.tmp)
        Jw[:, :, j] = data.ws[:, ab.W_W:ab.W_W + 3]
        Jv[:, :, j] = data.ws[:, ab.W_VG:ab.W_VG + 3]
    return Jw, Jv

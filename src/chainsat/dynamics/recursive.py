"""O(N) articulated-body recursion for the planar chain (readable numpy reference).

Why it is exact. In the orbiting (Hill) frame the second-order gravity-gradient field plus the
centrifugal field puts a force ``3 Omega^2 x t1 dm`` on every mass element (x its radial
coordinate from the orbit point, the paper's Eq. 4 minus the orbital term), and the frame's
rotation adds the Coriolis force ``-2 Omega t3 x v dm``. Both are linear in the element's
position and velocity, so summed over the whole chain they act on the composite mass centre
only through its own position and velocity: the mass centre obeys the Clohessy-Wiltshire
equations, decoupled from the attitude, and a shift of the whole chain (or a uniform velocity)
changes every body's force by an amount proportional to its mass, which accelerates the mass
centre and nothing else. Hence the free-floating chain (B0 with x, y, theta plus N hinges)
integrated by an articulated-body recursion has exactly the absolute angular accelerations of
the constrained model of :mod:`chainsat.dynamics.exact` (mass centre on the orbit, the paper's
Eqs. 5 and 14), whatever the floating base is doing. We evaluate the field with positions and
velocities taken from the composite mass centre, so that the base's linear acceleration is
zero up to round-off (a built-in check) and no large uniform forces cancel.

Planar spatial algebra (Featherstone's 3-vectors): a motion vector is (omega, v_x, v_y) with
v the velocity of the body point at the reference point; a force vector is (n_z, f_x, f_y)
with n the moment about that point. Each body k has its reference point P_k at its inboard
hinge O_k (B0: its mass centre), and all vectors are in orbital-frame axes, so the transform
from P_(k-1) to P_k is a pure translation by r_k = R(theta_(k-1)) l_(k-1). The joint motion
subspace is S = (1, 0, 0). Per body, the external wrench is the tidal force at the mass
centre, the Coriolis force, the gravity-gradient torque 3 Omega^2 (R I_p R^T)_21 (Eq. 8) and
any applied body torque G_E^p; the joint torque is the hinge torque G_H^(n-1,n) plus springs
and dampers. ``quadratic=False`` drops every velocity-product term of the recursion (the
bias accelerations and v x* I v), which removes exactly the centripetal terms P'(theta' o
theta') of the exact model and leaves the paper's Eq. (45).
"""

from __future__ import annotations

import numpy as np

from ..model import ChainArrays


def _crm(v: np.ndarray) -> np.ndarray:
    """Motion cross product matrix: crm(v) @ m = v x m (planar)."""
    w, vx, vy = v
    return np.array([[0.0, 0.0, 0.0], [vy, 0.0, -w], [-vx, w, 0.0]])


def _crf(v: np.ndarray) -> np.ndarray:
    """Force cross product matrix: crf(v) @ f = v x* f = -crm(v)^T f."""
    return -_crm(v).T


def _translate(r: np.ndarray) -> np.ndarray:
    """Motion transform from a point A to B = A + r (orbital-frame axes)."""
    return np.array([[1.0, 0.0, 0.0], [-r[1], 1.0, 0.0], [r[0], 0.0, 1.0]])


def _rot(theta: float) -> np.ndarray:
    cs, sn = np.cos(theta), np.sin(theta)
    return np.array([[cs, -sn], [sn, cs]])


def spatial_inertia(m: float, I33: float, c: np.ndarray) -> np.ndarray:
    """Spatial inertia about a point, mass centre at offset c from it (orbital axes)."""
    return np.array([[I33 + m * (c @ c), -m * c[1], m * c[0]],
                     [-m * c[1], m, 0.0],
                     [m * c[0], 0.0, m]])


def accelerations(
    arrays: ChainArrays,
    theta: np.ndarray,
    dtheta: np.ndarray,
    body_torque: np.ndarray,
    hinge_torque: np.ndarray,
    quadratic: bool = True,
) -> np.ndarray:
    """Absolute angular accelerations d^2 theta/dt^2 by the articulated-body recursion, O(N).

    Same result as :func:`chainsat.dynamics.exact.accelerations` with
    ``q_theta = exact.generalized_forces(body_torque, hinge_torque)``.

    Parameters
    ----------
    arrays : ChainArrays
    theta, dtheta : (n,) absolute angles phi_0p (rad) and rates (rad/s).
    body_torque : (n,) external torques G_E^p about each body's mass centre, N m.
    hinge_torque : (n,) torques G_H^(n-1,n) on B_n (reaction on B_(n-1)), N m, springs and
        dampers included; index 0 is ignored.
    quadratic : bool
        Keep the centripetal terms (exact model); ``False`` is the paper's Eq. (45).

    Returns
    -------
    (n,) array, rad/s^2.
    """
    n = arrays.n
    w = arrays.omega
    S = np.array([1.0, 0.0, 0.0])
    dphi = np.diff(dtheta, prepend=0.0)
    # Pass 1, outward: positions, velocities, bias accelerations.
    P = np.zeros((n, 2))
    r = np.zeros((n, 2))
    cw = np.zeros((n, 2))
    V = np.zeros((n, 3))
    cbias = np.zeros((n, 3))
    for k in range(n):
        if k > 0:
            r[k] = _rot(theta[k - 1]) @ arrays.l[k - 1]
            P[k] = P[k - 1] + r[k]
            V[k] = _translate(r[k]) @ V[k - 1] + S * dphi[k]
            if quadratic:
                cbias[k] = _crm(V[k]) @ (S * dphi[k])
        else:
            V[k] = np.array([dtheta[0], 0.0, 0.0])
        cw[k] = _rot(theta[k]) @ arrays.c[k]
    # Mass centres and their velocities from the composite mass centre (Eqs. 5, 13, 14).
    g = P + cw
    gv = V[:, 1:] + V[:, :1] * np.stack([-cw[:, 1], cw[:, 0]], axis=1)
    g -= arrays.m @ g / arrays.m.sum()
    gv -= arrays.m @ gv / arrays.m.sum()
    IA = np.zeros((n, 3, 3))
    pA = np.zeros((n, 3))
    for k in range(n):
        m = arrays.m[k]
        I = spatial_inertia(m, arrays.I33[k], cw[k])
        force = np.array([3.0 * w**2 * m * g[k, 0], 0.0]) + 2.0 * w * m * np.array(
            [gv[k, 1], -gv[k, 0]])
        R = _rot(theta[k])
        tau_gg = 3.0 * w**2 * (R @ arrays.Ip[k] @ R.T)[1, 0]  # Eq. (8)
        moment = tau_gg + body_torque[k] + cw[k, 0] * force[1] - cw[k, 1] * force[0]
        IA[k] = I
        pA[k] = -np.array([moment, force[0], force[1]])
        if quadratic:
            pA[k] += _crf(V[k]) @ I @ V[k]
    # Pass 2, inward: articulated inertias and bias forces.
    U = np.zeros((n, 3))
    D = np.zeros(n)
    u = np.zeros(n)
    for k in range(n - 1, 0, -1):
        tau = hinge_torque[k]
        U[k] = IA[k] @ S
        D[k] = S @ U[k]
        u[k] = tau - S @ pA[k]
        Ia = IA[k] - np.outer(U[k], U[k]) / D[k]
        pa = pA[k] + Ia @ cbias[k] + U[k] * u[k] / D[k]
        X = _translate(r[k])
        IA[k - 1] += X.T @ Ia @ X
        pA[k - 1] += X.T @ pa
    # Floating base, then pass 3, outward: accelerations.
    a = np.zeros((n, 3))
    a[0] = np.linalg.solve(IA[0], -pA[0])
    ddtheta = np.zeros(n)
    ddtheta[0] = a[0, 0]
    for k in range(1, n):
        ap = _translate(r[k]) @ a[k - 1] + cbias[k]
        ddphi = (u[k] - U[k] @ ap) / D[k]
        a[k] = ap + S * ddphi
        ddtheta[k] = ddtheta[k - 1] + ddphi
    return ddtheta


def _rotate(cs: np.ndarray, sn: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Components of R(theta) v for body-fixed vectors v (n, 2), over (..., n) angles."""
    return cs * v[:, 0] - sn * v[:, 1], sn * v[:, 0] + cs * v[:, 1]


def mass_centre_kinematics(
    arrays: ChainArrays,
    theta: np.ndarray,
    dtheta: np.ndarray,
    ddtheta: np.ndarray | None = None,
    quadratic: bool = True,
) -> tuple[np.ndarray, ...]:
    """Mass-centre positions e_p, velocities e_p' (and accelerations e_p'') in O(N) per state.

    With r_p = sum_(k<p) R_k l_k + R_p c_p (body p's mass centre from B0's), e_p = r_p -
    sum_q m_q r_q / m is its offset from the composite mass centre (the paper's e_p, Eqs.
    13-14); derivatives in the orbiting frame follow from d(R_k x)/dt = theta_k' J R_k x, by
    prefix sums over the bodies instead of the O(N^2) vectors v_pk.

    Parameters
    ----------
    arrays : ChainArrays
    theta, dtheta : (..., n) arrays
        Absolute angles phi_0p (rad) and rates (rad/s).
    ddtheta : (..., n) array, optional
        Absolute angular accelerations (rad/s^2); if given, e_p'' is returned too.
    quadratic : bool
        Keep the centripetal terms -theta_k'^2 R_k x of e_p'' (``False`` drops them, as the
        paper's Eq. 31 does).

    Returns
    -------
    e, de[, dde] : (..., n, 2) arrays, m, m/s[, m/s^2], components along t1, t2.
    """
    theta = np.asarray(theta, dtype=float)
    dtheta = np.asarray(dtheta, dtype=float)
    cs, sn = np.cos(theta), np.sin(theta)
    lx, ly = _rotate(cs, sn, arrays.l)
    cx, cy = _rotate(cs, sn, arrays.c)
    m = arrays.m
    total = m.sum()

    def place(hx, hy, bx, by):
        # exclusive prefix sum of the hinge terms plus the body's own term, then centred
        px = np.cumsum(hx, axis=-1) - hx + bx
        py = np.cumsum(hy, axis=-1) - hy + by
        px -= (px @ m / total)[..., None]
        py -= (py @ m / total)[..., None]
        return np.stack([px, py], axis=-1)

    e = place(lx, ly, cx, cy)
    # J (x, y) = (-y, x)
    de = place(-dtheta * ly, dtheta * lx, -dtheta * cy, dtheta * cx)
    if ddtheta is None:
        return e, de
    dd = np.asarray(ddtheta, dtype=float)
    hx, hy, bx, by = -dd * ly, dd * lx, -dd * cy, dd * cx
    if quadratic:
        w2 = dtheta * dtheta
        hx, hy, bx, by = hx - w2 * lx, hy - w2 * ly, bx - w2 * cx, by - w2 * cy
    return e, de, place(hx, hy, bx, by)


def jacobi_integral(arrays: ChainArrays, theta: np.ndarray, dtheta: np.ndarray) -> np.ndarray:
    """The Jacobi integral in O(N) per state, vectorized over (..., n) states.

    Same value as :func:`chainsat.dynamics.exact.jacobi_integral` (to round-off) without the
    (n, n) mass matrix: T = 1/2 sum_p m_p |e_p'|^2 + 1/2 sum_p I33_p theta_p'^2 from the
    mass-centre velocities of :func:`mass_centre_kinematics`, V = 3 Omega^2/2 [sum_k (R_k Ip_k
    R_k^T)_11 - sum_p m_p (e_p . t1)^2], plus the hinge springs 1/2 sum k_n phi_n^2.

    Parameters
    ----------
    arrays : ChainArrays
    theta, dtheta : (..., n) arrays
        Absolute angles (rad) and rates (rad/s).

    Returns
    -------
    (...,) array (a float for one state), J.
    """
    theta = np.asarray(theta, dtype=float)
    dtheta = np.asarray(dtheta, dtype=float)
    e, de = mass_centre_kinematics(arrays, theta, dtheta)
    m = arrays.m
    kinetic = 0.5 * (np.sum(m * np.sum(de * de, axis=-1), axis=-1)
                     + np.sum(arrays.I33 * dtheta * dtheta, axis=-1))
    cs, sn = np.cos(theta), np.sin(theta)
    Ip = arrays.Ip
    # (R Ip R^T)_11 with the first row of R = (cos, -sin)
    rot = cs * cs * Ip[:, 0, 0] - 2.0 * cs * sn * Ip[:, 0, 1] + sn * sn * Ip[:, 1, 1]
    pot = 1.5 * arrays.omega**2 * (np.sum(rot, axis=-1)
                                   - np.sum(m * e[..., 0] ** 2, axis=-1))
    phi = np.diff(theta, axis=-1, prepend=0.0)
    springs = 0.5 * np.sum(arrays.k * phi * phi, axis=-1)
    value = kinetic + pot + springs
    return float(value) if np.ndim(value) == 0 else value

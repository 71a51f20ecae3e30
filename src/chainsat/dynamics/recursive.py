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

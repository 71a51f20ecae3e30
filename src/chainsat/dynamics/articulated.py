"""O(N) articulated-body dynamics of the three-dimensional chain in the orbiting frame.

Why it is exact. Take the non-rotating frame whose origin O falls freely along the circular
orbit: there the uniform part of gravity is gone and every mass element at x (from O) feels
only the tidal field ``Omega^2 (3 (x . t1) t1 - x)`` (the paper's Eq. 4 without its orbital
term), which sums over a rigid body to a force at its mass centre and the gravity-gradient
torque ``3 Omega^2 t1 x I t1`` (Eq. 8). The orbital frame F_t turns about O at ``Omega t3``.
The tidal field is linear in position, so the composite mass centre obeys its own
(Clohessy-Wiltshire) equations, decoupled from the attitude: with it at O and at rest in F_t
(the paper's Eqs. 5 and 14) the free-floating chain has exactly the attitude motion of the
paper's constrained one. Each call therefore places the bodies about the composite mass centre
and gives B0 the translational velocity that keeps it at rest; the recursion then returns a
mass-centre acceleration of zero up to round-off (a built-in check, ``base_acceleration``).

Spatial algebra (Featherstone), Plücker coordinates at O, F_t axes: a motion vector is
(omega, v_O), a force vector (n_O, f). Velocities are inertial (falling frame), so body k's
spatial velocity has angular part ``Omega t3 + w_k`` (w_k relative to F_t). A hinge's motion
subspace column for a rotation about unit s through point P is ``(s, P x s)``; its bias
acceleration is ``v_parent x (S dq) + (s_a dq1) x (s_b dq2)`` (the last term for a universal
hinge, whose first axis is fixed in the parent and second in the child). Inward: articulated
inertias; B0 floats (``a_0 = -IA_0^-1 pA_0``); outward: hinge accelerations.

The kernels use only arithmetic and ``np.cos/np.sin/np.sqrt`` on scalars, so the very same code
runs compiled (numba, float) and, through ``.py_func``, on complex numbers: complex-step
differentiation gives the exact linearization (:mod:`chainsat.dynamics.spatial_linear`). Rebound
with CasADi's math for ``np``, it also runs on symbols (object arrays), which is the optimizer's
model (:mod:`chainsat.dynamics.casadi_spatial`); the one branch on state values lives in
:func:`_rotvec_factor`, which has a branch-free symbolic twin there.

Applied loads. ``body_torque`` is (n, 3): a couple on each body (body components, N m), or
(n, 9): a wrench per body, the couple, then a force (body components, N) and the point where
it acts (body frame, m, from the body's reference point: B0's mass centre, another body's
inboard hinge). A force f_k at P_k enters body k's spatial force at O as (P_k x f_k, f_k).
The net applied force F = sum f_k would accelerate the composite mass centre off its orbit;
the chain is the paper's (Eqs. 5, 14: the composite mass centre on its orbit, what perturbs
the orbit being the orbit model's part), so each body also gets ``-(m_k / m) F`` at its mass
centre G_k. These shares sum to no force and, the G_k averaging to O, to no moment about
O: the attitude sees the applied moments about the composite mass centre and the relative
distribution of the forces, exactly as the paper's F_E^n with sum F_E^n = 0 (Eqs. 15, 37,
39).

Packed model (built by :class:`chainsat.dynamics.spatial_model.SpatialModel`):
``ints`` (n, 6): kind code, parent, q_start, q_count, v_start, v_count;
``props`` (n, 34): m, I (9, body frame), l (3), c (3), axes a (3) and b (3), stiffness (3),
damping (3), inboard hinge location on the parent (3), unused (3). Bodies are ordered with
every parent before its children, so the same passes serve chains and trees.
"""

from __future__ import annotations

import numpy as np
from numba import carray, njit

from ..numba_cache import CACHE_DIR as _CACHE_DIR  # noqa: F401 (set before the kernels)
from .addresses import f64_at, i64_at

# ints columns
KIND, PARENT, QS, QC, VS, VC = range(6)
NINT = 6
# props columns
P_M = 0
P_I = 1  # 9 entries, row major
P_L = 10
P_C = 13
P_A = 16
P_B = 19
P_K = 22
P_D = 25
P_AT = 28  # 3: where this body's inboard hinge sits on its parent (parent frame)
NPROP = 34

# workspace per body, columns of ws (n, NW)
W_C = 0        # 9: C_k body -> F_t, row major
W_H = 9        # 3: reference point (hinge O_k; B0: mass centre), from O
W_G = 12       # 3: mass centre, from O
W_W = 15       # 3: angular velocity relative to F_t (F_t comps)
W_VG = 18      # 3: mass-centre velocity relative to F_t
W_V = 21       # 6: spatial velocity (inertial) at O
W_CB = 27      # 6: bias acceleration
W_S = 33       # 18: motion subspace, 3 columns of 6 (column j at W_S + 6 j)
W_U = 51       # 18: IA S
W_DI = 69      # 9: D^-1
W_UU = 78      # 3: u = tau - S^T pA
W_A = 81       # 6: spatial acceleration
W_PA = 87      # 6: articulated bias force
W_VH = 93      # 3: velocity of the reference point relative to F_t (before the shift)
W_IC = 96      # 9: central inertia in F_t
W_FE = 105     # 3: applied external force (F_t), before its mass-weighted share is removed
W_PE = 108     # 3: its point of application, from O (F_t)
NW = 111
NTMP = 120
# articulated inertias, separate array (n, 36)

BASE, REVOLUTE, UNIVERSAL, SPHERICAL, FIXED = range(5)


@njit(cache=True, nogil=True)
def _quat_matrix(w, x, y, z, out, o):
    s = 1.0 / (w * w + x * x + y * y + z * z)
    out[o + 0] = 1 - 2 * s * (y * y + z * z)
    out[o + 1] = 2 * s * (x * y - w * z)
    out[o + 2] = 2 * s * (x * z + w * y)
    out[o + 3] = 2 * s * (x * y + w * z)
    out[o + 4] = 1 - 2 * s * (x * x + z * z)
    out[o + 5] = 2 * s * (y * z - w * x)
    out[o + 6] = 2 * s * (x * z - w * y)
    out[o + 7] = 2 * s * (y * z + w * x)
    out[o + 8] = 1 - 2 * s * (x * x + y * y)


@njit(cache=True, nogil=True)
def _axis_matrix(a0, a1, a2, angle, out):
    """rot(a, angle) into the 9-array ``out`` (Rodrigues)."""
    s = np.sin(angle)
    c1 = 1.0 - np.cos(angle)
    out[0] = 1.0 + c1 * (a0 * a0 - 1.0)
    out[1] = -s * a2 + c1 * a0 * a1
    out[2] = s * a1 + c1 * a0 * a2
    out[3] = s * a2 + c1 * a0 * a1
    out[4] = 1.0 + c1 * (a1 * a1 - 1.0)
    out[5] = -s * a0 + c1 * a1 * a2
    out[6] = -s * a1 + c1 * a0 * a2
    out[7] = s * a0 + c1 * a1 * a2
    out[8] = 1.0 + c1 * (a2 * a2 - 1.0)


@njit(cache=True, nogil=True)
def _mat_mul(A, ao, B, bo, out, oo):
    """out[oo:oo+9] = A[ao:ao+9] @ B[bo:bo+9] (3x3 row major)."""
    for i in range(3):
        for j in range(3):
            acc = 0.0 * A[ao]
            for k in range(3):
                acc += A[ao + 3 * i + k] * B[bo + 3 * k + j]
            out[oo + 3 * i + j] = acc


@njit(cache=True, nogil=True)
def _mat_vec(A, ao, v0, v1, v2, out, oo):
    for i in range(3):
        out[oo + i] = A[ao + 3 * i] * v0 + A[ao + 3 * i + 1] * v1 + A[ao + 3 * i + 2] * v2


@njit(cache=True, nogil=True)
def _crm(v, vo, m, mo, out, oo):
    """out = v x m for spatial motion vectors (6-blocks at offsets)."""
    w0, w1, w2 = v[vo], v[vo + 1], v[vo + 2]
    u0, u1, u2 = v[vo + 3], v[vo + 4], v[vo + 5]
    a0, a1, a2 = m[mo], m[mo + 1], m[mo + 2]
    b0, b1, b2 = m[mo + 3], m[mo + 4], m[mo + 5]
    out[oo] = w1 * a2 - w2 * a1
    out[oo + 1] = w2 * a0 - w0 * a2
    out[oo + 2] = w0 * a1 - w1 * a0
    out[oo + 3] = w1 * b2 - w2 * b1 + u1 * a2 - u2 * a1
    out[oo + 4] = w2 * b0 - w0 * b2 + u2 * a0 - u0 * a2
    out[oo + 5] = w0 * b1 - w1 * b0 + u0 * a1 - u1 * a0


@njit(cache=True, nogil=True)
def _sym_inverse(A, n, out, o):
    """out[o:o+n*n] = A^-1 for symmetric positive definite A (n = 1, 2 or 3, row major,
    flat) by the adjugate: one division. Complex-safe (no pivoting, no abs)."""
    if n == 1:
        out[o] = 1.0 / A[0]
    elif n == 2:
        r = 1.0 / (A[0] * A[3] - A[1] * A[1])
        out[o] = A[3] * r
        out[o + 1] = -A[1] * r
        out[o + 2] = -A[1] * r
        out[o + 3] = A[0] * r
    else:
        a, b, c, d, e, f = A[0], A[1], A[2], A[4], A[5], A[8]
        c00 = d * f - e * e
        c01 = c * e - b * f
        c02 = b * e - c * d
        r = 1.0 / (a * c00 + b * c01 + c * c02)
        c11 = (a * f - c * c) * r
        c12 = (b * c - a * e) * r
        c22 = (a * d - b * b) * r
        c00 *= r
        c01 *= r
        c02 *= r
        out[o] = c00
        out[o + 1] = c01
        out[o + 2] = c02
        out[o + 3] = c01
        out[o + 4] = c11
        out[o + 5] = c12
        out[o + 6] = c02
        out[o + 7] = c12
        out[o + 8] = c22


@njit(cache=True, nogil=True)
def _cholesky_solve(A, n, b, x, L):
    """Solve A x = b for symmetric positive definite A (n x n, row major in a flat array),
    by Cholesky; L is scratch of n*n. Complex-safe (no pivoting, no abs)."""
    for i in range(n):
        for j in range(i + 1):
            s = A[i * n + j]
            for k in range(j):
                s -= L[i * n + k] * L[j * n + k]
            if i == j:
                L[i * n + i] = np.sqrt(s)
            else:
                L[i * n + j] = s / L[j * n + j]
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= L[i * n + k] * x[k]
        x[i] = s / L[i * n + i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, n):
            s -= L[k * n + i] * x[k]
        x[i] = s / L[i * n + i]


@njit(cache=True, nogil=True)
def _rotvec_factor(qw, qx, qy, qz):
    """(q_v (normalized, q_w >= 0), angle / |q_v|) of a quaternion: its rotation vector is
    their product. The one kernel function that branches on the state's values; the CasADi
    evaluation (:mod:`chainsat.dynamics.casadi_spatial`) swaps in a branch-free twin."""
    nrm = np.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    if qw.real < 0:
        nrm = -nrm
    qw, qx, qy, qz = qw / nrm, qx / nrm, qy / nrm, qz / nrm
    s2 = qx * qx + qy * qy + qz * qz
    if s2.real < 1e-16:
        return qx, qy, qz, 2.0 / qw * (1.0 - s2 / (3.0 * qw * qw))
    # angle / |q_v| with angle = 2 atan(|q_v| / q_w), in the form that stays finite through
    # a half turn (q_w = 0)
    sv = np.sqrt(s2)
    if qw.real >= sv.real:
        return qx, qy, qz, 2.0 * np.arctan(sv / qw) / sv
    return qx, qy, qz, 2.0 * (0.5 * np.pi - np.arctan(qw / sv)) / sv


@njit(cache=True, nogil=True)
def kinematics(ints, props, omega, y, ws, tmp):
    """Attitudes, positions about the composite mass centre, velocities (F_t) and the
    inertial spatial velocities of every body; fills ``ws`` (``tmp``: scratch, >= NTMP)."""
    n = ints.shape[0]
    mtot = 0.0
    gx = 0.0 * y[0]
    gy = 0.0 * y[0]
    gz = 0.0 * y[0]
    vx = 0.0 * y[0]
    vy = 0.0 * y[0]
    vz = 0.0 * y[0]
    R = tmp[0:9]
    T = tmp[9:18]
    for k in range(n):
        kind = ints[k, KIND]
        qs = ints[k, QS]
        vs = ints[k, VS]
        if kind == BASE:
            _quat_matrix(y[qs], y[qs + 1], y[qs + 2], y[qs + 3], ws[k], W_C)
            for i in range(3):
                ws[k, W_H + i] = 0.0
                ws[k, W_VH + i] = 0.0
            _mat_vec(ws[k], W_C, y[vs], y[vs + 1], y[vs + 2], ws[k], W_W)
        else:
            p = ints[k, PARENT]
            if kind == REVOLUTE:
                _axis_matrix(props[k, P_A], props[k, P_A + 1], props[k, P_A + 2], y[qs], R)
            elif kind == UNIVERSAL:
                _axis_matrix(props[k, P_A], props[k, P_A + 1], props[k, P_A + 2], y[qs], T)
                _axis_matrix(props[k, P_B], props[k, P_B + 1], props[k, P_B + 2], y[qs + 1],
                             R)
                for i in range(9):
                    ws[k, W_IC + i] = R[i]  # scratch
                _mat_mul(T, 0, ws[k], W_IC, R, 0)
            elif kind == SPHERICAL:
                _quat_matrix(y[qs], y[qs + 1], y[qs + 2], y[qs + 3], R, 0)
            else:
                for i in range(9):
                    R[i] = 1.0 if i % 4 == 0 else 0.0
            _mat_mul(ws[p], W_C, R, 0, ws[k], W_C)
            # hinge point: parent's reference point + C_p at (at = l_p along a chain)
            _mat_vec(ws[p], W_C, props[k, P_AT], props[k, P_AT + 1], props[k, P_AT + 2], T, 0)
            wp0, wp1, wp2 = ws[p, W_W], ws[p, W_W + 1], ws[p, W_W + 2]
            for i in range(3):
                ws[k, W_H + i] = ws[p, W_H + i] + T[i]
            # hinge-point velocity relative to F_t, v_H,p + w_p x (C_p l_p)
            ws[k, W_VH] = ws[p, W_VH] + wp1 * T[2] - wp2 * T[1]
            ws[k, W_VH + 1] = ws[p, W_VH + 1] + wp2 * T[0] - wp0 * T[2]
            ws[k, W_VH + 2] = ws[p, W_VH + 2] + wp0 * T[1] - wp1 * T[0]
            # relative angular velocity: the parent's plus the hinge rate (F_t components)
            for i in range(3):
                ws[k, W_W + i] = ws[p, W_W + i]
            if kind == REVOLUTE:
                _mat_vec(ws[p], W_C, props[k, P_A], props[k, P_A + 1], props[k, P_A + 2], T, 0)
                for i in range(3):
                    ws[k, W_S + i] = T[i]
                    ws[k, W_W + i] += T[i] * y[vs]
            elif kind == UNIVERSAL:
                _mat_vec(ws[p], W_C, props[k, P_A], props[k, P_A + 1], props[k, P_A + 2], T, 0)
                for i in range(3):
                    ws[k, W_S + i] = T[i]
                    ws[k, W_W + i] += T[i] * y[vs]
                _mat_vec(ws[k], W_C, props[k, P_B], props[k, P_B + 1], props[k, P_B + 2], T, 0)
                for i in range(3):
                    ws[k, W_S + 6 + i] = T[i]
                    ws[k, W_W + i] += T[i] * y[vs + 1]
            elif kind == SPHERICAL:
                for j in range(3):
                    for i in range(3):
                        ws[k, W_S + 6 * j + i] = ws[k, W_C + 3 * i + j]
                _mat_vec(ws[k], W_C, y[vs], y[vs + 1], y[vs + 2], T, 0)
                for i in range(3):
                    ws[k, W_W + i] += T[i]
        # mass centre G = H + C c and its relative velocity v_H + w x (C c)
        _mat_vec(ws[k], W_C, props[k, P_C], props[k, P_C + 1], props[k, P_C + 2], T, 0)
        w0, w1, w2 = ws[k, W_W], ws[k, W_W + 1], ws[k, W_W + 2]
        for i in range(3):
            ws[k, W_G + i] = ws[k, W_H + i] + T[i]
        ws[k, W_VG] = ws[k, W_VH] + w1 * T[2] - w2 * T[1]
        ws[k, W_VG + 1] = ws[k, W_VH + 1] + w2 * T[0] - w0 * T[2]
        ws[k, W_VG + 2] = ws[k, W_VH + 2] + w0 * T[1] - w1 * T[0]
        m = props[k, P_M]
        mtot += m
        gx += m * ws[k, W_G]
        gy += m * ws[k, W_G + 1]
        gz += m * ws[k, W_G + 2]
        vx += m * ws[k, W_VG]
        vy += m * ws[k, W_VG + 1]
        vz += m * ws[k, W_VG + 2]
    gx /= mtot
    gy /= mtot
    gz /= mtot
    vx /= mtot
    vy /= mtot
    vz /= mtot
    for k in range(n):
        ws[k, W_H] -= gx
        ws[k, W_H + 1] -= gy
        ws[k, W_H + 2] -= gz
        ws[k, W_G] -= gx
        ws[k, W_G + 1] -= gy
        ws[k, W_G + 2] -= gz
        ws[k, W_VG] -= vx
        ws[k, W_VG + 1] -= vy
        ws[k, W_VG + 2] -= vz
        # inertial spatial velocity at O: omega = Omega t3 + w, v_O = u_G + G x omega with
        # u_G = v_G + Omega t3 x G
        G0, G1, G2 = ws[k, W_G], ws[k, W_G + 1], ws[k, W_G + 2]
        o0 = ws[k, W_W]
        o1 = ws[k, W_W + 1]
        o2 = ws[k, W_W + 2] + omega
        u0 = ws[k, W_VG] - omega * G1
        u1 = ws[k, W_VG + 1] + omega * G0
        u2 = ws[k, W_VG + 2]
        ws[k, W_V] = o0
        ws[k, W_V + 1] = o1
        ws[k, W_V + 2] = o2
        ws[k, W_V + 3] = u0 + G1 * o2 - G2 * o1
        ws[k, W_V + 4] = u1 + G2 * o0 - G0 * o2
        ws[k, W_V + 5] = u2 + G0 * o1 - G1 * o0
        # motion subspace linear parts: P x s with P the hinge point
        if ints[k, KIND] != BASE:
            H0, H1, H2 = ws[k, W_H], ws[k, W_H + 1], ws[k, W_H + 2]
            for j in range(ints[k, VC]):
                o = W_S + 6 * j
                s0, s1, s2 = ws[k, o], ws[k, o + 1], ws[k, o + 2]
                ws[k, o + 3] = H1 * s2 - H2 * s1
                ws[k, o + 4] = H2 * s0 - H0 * s2
                ws[k, o + 5] = H0 * s1 - H1 * s0
        # central inertia in F_t: C I C^T
        _mat_mul(ws[k], W_C, props[k], P_I, T, 0)
        for i in range(3):
            for j in range(3):
                acc = 0.0 * T[0]
                for l in range(3):
                    acc += T[3 * i + l] * ws[k, W_C + 3 * j + l]
                ws[k, W_IC + 3 * i + j] = acc


@njit(cache=True, nogil=True)
def rhs(ints, props, omega, y, body_torque, hinge_torque, ws, IA, tmp, out):
    """dy/dt of the three-dimensional chain on a circular orbit; writes into ``out``.

    Parameters
    ----------
    ints, props : packed model (module docstring).
    omega : float
        Orbital rate Omega, rad/s.
    y : (nq + nv,) state (:mod:`chainsat.dynamics.coordinates`).
    body_torque : (n, 3) external torque on each body about its mass centre, body
        components, N m; or (n, 9), a wrench per body: that couple, a force (body
        components, N) and its point of application (body frame from the body's reference
        point, m), the net force's mass-weighted share removed (module docstring).
    hinge_torque : (nv - 3,) applied torque per hinge degree of freedom (on B_n, reaction on
        B_(n-1)), N m; the springs and dampers of the model are added here.
    ws, IA, tmp : workspace (n, NW), articulated inertias (n, 36) and scratch (NTMP,), all
        of the dtype of y; the call allocates nothing.
    out : (nq + nv,) output.
    """
    rhs_frame(ints, props, omega, 0.0, omega * omega, y, body_torque, hinge_torque, ws, IA,
              tmp, out)


# Slots of the address table of :func:`rhs_at` (built by SpatialModel.create_data)
T_N, T_SIZE, T_NH, T_INTS, T_PROPS, T_OMEGA, T_BT, T_HT, T_WS, T_IA, T_TMP, T_OUT = range(12)
NTABLE = 12


@njit(cache=True)
def rhs_at(y, table):
    """:func:`rhs` on the buffers whose addresses the int64 table at address ``table`` lists
    (slots ``T_*``), for calls from Python: the dispatcher then checks two arguments, not ten.
    Raises ValueError if y's length is not the table's. The GIL is kept (releasing and taking
    it back would cost a tenth of a five-body call); threads call :func:`rhs`."""
    t = carray(i64_at(table), NTABLE)
    n, nh, size = t[T_N], t[T_NH], t[T_SIZE]
    if y.shape[0] != size:
        raise ValueError("y does not have this model's length nq + nv")
    rhs(carray(i64_at(t[T_INTS]), (n, NINT)), carray(f64_at(t[T_PROPS]), (n, NPROP)),
        carray(f64_at(t[T_OMEGA]), 1)[0], y, carray(f64_at(t[T_BT]), (n, 3)),
        carray(f64_at(t[T_HT]), nh), carray(f64_at(t[T_WS]), (n, NW)),
        carray(f64_at(t[T_IA]), (n, 36)), carray(f64_at(t[T_TMP]), NTMP),
        carray(f64_at(t[T_OUT]), size))


@njit(cache=True, nogil=True)
def rhs_frame(ints, props, rate, accel, tidal, y, body_torque, hinge_torque, ws, IA, tmp,
              out):
    """:func:`rhs` with the orbital frame's state given: its rate ``rate`` = d nu/dt (rad/s)
    and angular acceleration ``accel`` (rad/s^2) about t3, and the gravity-gradient
    coefficient ``tidal`` = mu / r^3 (1/s^2); on an eccentric orbit these follow the true
    anomaly nu (:meth:`chainsat.model.Orbit.frame`), on a circular one they are
    (Omega, 0, Omega^2)."""
    rhs_field(ints, props, rate, accel, tidal, 0.0, 1.0, y, body_torque, hinge_torque, ws,
              IA, tmp, out)


@njit(cache=True, nogil=True)
def rhs_field(ints, props, rate, accel, tidal, mu, radius, y, body_torque, hinge_torque, ws,
              IA, tmp, out):
    """:func:`rhs_frame` with the field chosen: ``mu = 0`` the second-order gravity-gradient
    field (Eqs. 4, 8); ``mu > 0`` the exact point-mass field of a planet of gravitational
    parameter ``mu`` (m^3/s^2) whose centre lies at ``-radius t1`` (m) from the composite mass
    centre: each body's mass centre feels the inverse-square force at its true position and its
    own gravity-gradient torque there (MacCullagh). The part of the force proportional to
    mass (the field at O) is removed: it moves only the mass centre, which the paper holds on
    its orbit (Eq. 5)."""
    kinematics(ints, props, rate, y, ws, tmp)
    rhs_known(ints, props, rate, accel, tidal, mu, radius, y, body_torque, hinge_torque, ws,
              IA, tmp, out)


@njit(cache=True, nogil=True)
def rhs_known(ints, props, rate, accel, tidal, mu, radius, y, body_torque, hinge_torque, ws,
              IA, tmp, out):
    """:func:`rhs_field` on kinematics already in ``ws`` (:func:`kinematics` at this ``y``
    and ``rate``): for a caller that needed them first, such as the load field."""
    omega = rate
    n = ints.shape[0]
    w2 = tidal
    scratch = tmp[18:54]
    fext = tmp[54:60]
    Iv = tmp[60:66]
    x6 = tmp[66:72]
    L = tmp[72:108]
    D = tmp[108:117]
    # --- applied forces (a wrench per body): in F_t, their points from O, and their sum
    wrench = body_torque.shape[1] >= 9
    mtot = 0.0
    fn0 = 0.0 * y[0]
    fn1 = 0.0 * y[0]
    fn2 = 0.0 * y[0]
    if wrench:
        for k in range(n):
            mtot += props[k, P_M]
            _mat_vec(ws[k], W_C, body_torque[k, 3], body_torque[k, 4], body_torque[k, 5],
                     ws[k], W_FE)
            _mat_vec(ws[k], W_C, body_torque[k, 6], body_torque[k, 7], body_torque[k, 8],
                     ws[k], W_PE)
            for i in range(3):
                ws[k, W_PE + i] += ws[k, W_H + i]
            fn0 += ws[k, W_FE]
            fn1 += ws[k, W_FE + 1]
            fn2 += ws[k, W_FE + 2]
    # --- per-body spatial inertia, bias force and bias acceleration
    for k in range(n):
        m = props[k, P_M]
        G0, G1, G2 = ws[k, W_G], ws[k, W_G + 1], ws[k, W_G + 2]
        # spatial inertia at O: [[Ic + m(G.G 1 - G G^T), m Gx], [m Gx^T, m 1]]
        gg = G0 * G0 + G1 * G1 + G2 * G2
        Gv = (G0, G1, G2)
        for i in range(6):
            for j in range(6):
                IA[k, 6 * i + j] = 0.0
        for i in range(3):
            for j in range(3):
                IA[k, 6 * i + j] = ws[k, W_IC + 3 * i + j] - m * Gv[i] * Gv[j]
            IA[k, 6 * i + i] += m * gg
            IA[k, 6 * (3 + i) + 3 + i] = m
        # m * skew(G) in the upper right, its transpose lower left
        IA[k, 6 * 0 + 4] = -m * G2
        IA[k, 6 * 0 + 5] = m * G1
        IA[k, 6 * 1 + 3] = m * G2
        IA[k, 6 * 1 + 5] = -m * G0
        IA[k, 6 * 2 + 3] = -m * G1
        IA[k, 6 * 2 + 4] = m * G0
        for i in range(3):
            for j in range(3):
                IA[k, 6 * (3 + j) + i] = IA[k, 6 * i + 3 + j]
        # external force: tidal force at G, gravity-gradient torque (Eq. 8), body torque
        if mu == 0.0:
            f0 = w2 * m * 2.0 * G0
            f1 = -w2 * m * G1
            f2 = -w2 * m * G2
            # t1 x (Ic t1) = (0, -(Ic t1)_3, (Ic t1)_2)
            tq0 = 0.0 * G0
            tq1 = -3.0 * w2 * ws[k, W_IC + 6]
            tq2 = 3.0 * w2 * ws[k, W_IC + 3]
        else:
            # r = R (t1 + g), g = G / R: the force -mu m r / |r|^3 less its value at O, with
            # (1 + delta)^(-3/2) - 1 by expm1/log1p so that no digits cancel
            g0 = G0 / radius
            g1 = G1 / radius
            g2 = G2 / radius
            delta = 2.0 * g0 + g0 * g0 + g1 * g1 + g2 * g2
            p32 = np.expm1(-1.5 * np.log1p(delta))
            c = mu * m / (radius * radius)
            f0 = -c * ((1.0 + g0) * p32 + g0)
            f1 = -c * (g1 * p32 + g1)
            f2 = -c * (g2 * p32 + g2)
            # torque 3 mu / |r|^5 (r x Ic r), r in units of R
            r0 = 1.0 + g0
            q3 = 3.0 * mu / (radius * radius * radius) * (1.0 + p32) * (1.0 + p32) ** (2.0 / 3.0)
            Ir0 = ws[k, W_IC] * r0 + ws[k, W_IC + 1] * g1 + ws[k, W_IC + 2] * g2
            Ir1 = ws[k, W_IC + 3] * r0 + ws[k, W_IC + 4] * g1 + ws[k, W_IC + 5] * g2
            Ir2 = ws[k, W_IC + 6] * r0 + ws[k, W_IC + 7] * g1 + ws[k, W_IC + 8] * g2
            tq0 = q3 * (g1 * Ir2 - g2 * Ir1)
            tq1 = q3 * (g2 * Ir0 - r0 * Ir2)
            tq2 = q3 * (r0 * Ir1 - g1 * Ir0)
            # the force of MacCullagh's inertia term, -grad of -mu/(2|r|^3)(tr I - 3 u.I u):
            # mu/2 [-3 tr I r/|r|^5 - 6 I r/|r|^5 + 15 (r.I r) r/|r|^7], r in units of R
            inv5 = q3 / (3.0 * radius)  # mu / (R^4 |r'|^5)
            inv2 = 1.0 / (1.0 + delta)
            trI = ws[k, W_IC] + ws[k, W_IC + 4] + ws[k, W_IC + 8]
            rIr = r0 * Ir0 + g1 * Ir1 + g2 * Ir2
            a_r = 0.5 * inv5 * (-3.0 * trI + 15.0 * rIr * inv2)
            f0 += a_r * r0 - 3.0 * inv5 * Ir0
            f1 += a_r * g1 - 3.0 * inv5 * Ir1
            f2 += a_r * g2 - 3.0 * inv5 * Ir2
        _mat_vec(ws[k], W_C, body_torque[k, 0], body_torque[k, 1], body_torque[k, 2],
                 scratch, 0)
        if wrench:
            # the applied force at its point, less the body's share of the net force at G
            share = m / mtot
            f0 += ws[k, W_FE] - share * fn0
            f1 += ws[k, W_FE + 1] - share * fn1
            f2 += ws[k, W_FE + 2] - share * fn2
            P0, P1, P2 = ws[k, W_PE] - G0, ws[k, W_PE + 1] - G1, ws[k, W_PE + 2] - G2
            F0, F1, F2 = ws[k, W_FE], ws[k, W_FE + 1], ws[k, W_FE + 2]
            scratch[0] += P1 * F2 - P2 * F1
            scratch[1] += P2 * F0 - P0 * F2
            scratch[2] += P0 * F1 - P1 * F0
        fext[0] = G1 * f2 - G2 * f1 + tq0 + scratch[0]
        fext[1] = G2 * f0 - G0 * f2 + tq1 + scratch[1]
        fext[2] = G0 * f1 - G1 * f0 + tq2 + scratch[2]
        fext[3] = f0
        fext[4] = f1
        fext[5] = f2
        # pA = v x* (I v) - fext, with v x* f = (w x n + u x f, w x f)
        for i in range(6):
            acc = 0.0 * y[0]
            for j in range(6):
                acc += IA[k, 6 * i + j] * ws[k, W_V + j]
            Iv[i] = acc
        o0, o1, o2 = ws[k, W_V], ws[k, W_V + 1], ws[k, W_V + 2]
        u0, u1, u2 = ws[k, W_V + 3], ws[k, W_V + 4], ws[k, W_V + 5]
        ws[k, W_PA] = o1 * Iv[2] - o2 * Iv[1] + u1 * Iv[5] - u2 * Iv[4] - fext[0]
        ws[k, W_PA + 1] = o2 * Iv[0] - o0 * Iv[2] + u2 * Iv[3] - u0 * Iv[5] - fext[1]
        ws[k, W_PA + 2] = o0 * Iv[1] - o1 * Iv[0] + u0 * Iv[4] - u1 * Iv[3] - fext[2]
        ws[k, W_PA + 3] = o1 * Iv[5] - o2 * Iv[4] - fext[3]
        ws[k, W_PA + 4] = o2 * Iv[3] - o0 * Iv[5] - fext[4]
        ws[k, W_PA + 5] = o0 * Iv[4] - o1 * Iv[3] - fext[5]
        # bias acceleration c = v_parent x (S dq) [+ (s_a dq1) x (s_b dq2)]
        for i in range(6):
            ws[k, W_CB + i] = 0.0
        kind = ints[k, KIND]
        if kind != BASE and kind != FIXED:
            p = ints[k, PARENT]
            vs = ints[k, VS]
            for i in range(6):
                acc = 0.0 * y[0]
                for j in range(ints[k, VC]):
                    acc += ws[k, W_S + 6 * j + i] * y[vs + j]
                x6[i] = acc
            _crm(ws[p], W_V, x6, 0, ws[k], W_CB)
            if kind == UNIVERSAL:
                for i in range(6):
                    x6[i] = ws[k, W_S + i] * y[vs]
                    Iv[i] = ws[k, W_S + 6 + i] * y[vs + 1]
                _crm(x6, 0, Iv, 0, scratch, 0)
                for i in range(6):
                    ws[k, W_CB + i] += scratch[i]
    # --- inward pass: articulated inertias and bias forces
    # (rows of ws and IA as 1-d views, and W = U D^-1 formed once, keep the inner loops short)
    W = tmp[0:18]  # U D^-1, column a at 6 a (tmp[0:18] is kinematics' scratch, free here)
    for k in range(n - 1, 0, -1):
        kind = ints[k, KIND]
        p = ints[k, PARENT]
        nd = ints[k, VC]
        vs = ints[k, VS]
        hs = vs - ints[0, VS] - 3  # index of this hinge's first dof in hinge_torque
        wk = ws[k]
        IAk = IA[k]
        if nd > 0 and kind == SPHERICAL:
            # A ball joint's motion subspace is every rotation about its point H; the
            # projection Ia does not depend on the basis of that space, so use
            # S' = [1; H x] (F_t axes) instead of S = S' C_k: U' = IA S' costs a third of
            # IA S. Forces and accelerations across the joint are then in F_t components
            # (u' = C_k u, and the hinge accelerations are C_k^T of the solved ones).
            H0, H1, H2 = wk[W_H], wk[W_H + 1], wk[W_H + 2]
            for i in range(6):
                r = 6 * i
                a3, a4, a5 = IAk[r + 3], IAk[r + 4], IAk[r + 5]
                wk[W_U + i] = IAk[r] + a4 * H2 - a5 * H1
                wk[W_U + 6 + i] = IAk[r + 1] - a3 * H2 + a5 * H0
                wk[W_U + 12 + i] = IAk[r + 2] + a3 * H1 - a4 * H0
            for b in range(3):
                ub = W_U + 6 * b
                D[b] = wk[ub] + H2 * wk[ub + 4] - H1 * wk[ub + 5]
                D[3 + b] = wk[ub + 1] - H2 * wk[ub + 3] + H0 * wk[ub + 5]
                D[6 + b] = wk[ub + 2] + H1 * wk[ub + 3] - H0 * wk[ub + 4]
            _sym_inverse(D, 3, wk, W_DI)
            # tau = applied - dampers - springs (B_k components)
            for j in range(3):
                x6[j] = hinge_torque[hs + j] - props[k, P_D + j] * y[vs + j]
            qs = ints[k, QS]
            # spring on the rotation vector theta of R_k (B_k components), skipped without
            # stiffness (a test on the model's real constants: complex steps branch alike)
            kx, ky, kz = props[k, P_K], props[k, P_K + 1], props[k, P_K + 2]
            if kx != 0.0 or ky != 0.0 or kz != 0.0:
                qx, qy, qz, fac = _rotvec_factor(y[qs], y[qs + 1], y[qs + 2], y[qs + 3])
                x6[0] -= kx * fac * qx
                x6[1] -= ky * fac * qy
                x6[2] -= kz * fac * qz
            # u' = C_k tau - S'^T pA
            p0, p1, p2 = wk[W_PA], wk[W_PA + 1], wk[W_PA + 2]
            p3, p4, p5 = wk[W_PA + 3], wk[W_PA + 4], wk[W_PA + 5]
            sp0 = p0 + H2 * p4 - H1 * p5
            sp1 = p1 - H2 * p3 + H0 * p5
            sp2 = p2 + H1 * p3 - H0 * p4
            for i in range(3):
                r = W_C + 3 * i
                wk[W_UU + i] = wk[r] * x6[0] + wk[r + 1] * x6[1] + wk[r + 2] * x6[2]
            wk[W_UU] -= sp0
            wk[W_UU + 1] -= sp1
            wk[W_UU + 2] -= sp2
            # Ia = IA - U' D^-1 U'^T annihilates S' = [1; H x], so its lower right block K
            # gives all of it: [[H x K (H x)^T, H x K], [K (H x)^T, K]] (a third of the
            # general update's work). K = IA_ll - U_l D^-1 U_l^T, U_l the lower rows of U';
            # the columns of U_l D^-1 go to x6[0:3], x6[3:6], Iv[0:3] (free here).
            di0, di1, di2 = wk[W_DI], wk[W_DI + 1], wk[W_DI + 2]
            di4, di5, di8 = wk[W_DI + 4], wk[W_DI + 5], wk[W_DI + 8]
            for i in range(3):
                a0, a1, a2 = wk[W_U + 3 + i], wk[W_U + 9 + i], wk[W_U + 15 + i]
                x6[i] = a0 * di0 + a1 * di1 + a2 * di2
                x6[3 + i] = a0 * di1 + a1 * di4 + a2 * di5
                Iv[i] = a0 * di2 + a1 * di5 + a2 * di8
            for i in range(3):
                for j in range(i, 3):
                    acc = (IAk[6 * (3 + i) + 3 + j] - x6[i] * wk[W_U + 3 + j]
                           - x6[3 + i] * wk[W_U + 9 + j] - Iv[i] * wk[W_U + 15 + j])
                    scratch[6 * (3 + i) + 3 + j] = acc
                    scratch[6 * (3 + j) + 3 + i] = acc
            # Q = H x K (upper right), its transpose lower left; P = rows of Q crossed by H
            for j in range(3):
                k0 = scratch[6 * 3 + 3 + j]
                k1 = scratch[6 * 4 + 3 + j]
                k2 = scratch[6 * 5 + 3 + j]
                q0 = H1 * k2 - H2 * k1
                q1 = H2 * k0 - H0 * k2
                q2 = H0 * k1 - H1 * k0
                scratch[3 + j] = q0
                scratch[6 + 3 + j] = q1
                scratch[12 + 3 + j] = q2
                scratch[6 * (3 + j)] = q0
                scratch[6 * (3 + j) + 1] = q1
                scratch[6 * (3 + j) + 2] = q2
            for i in range(3):
                q0, q1, q2 = scratch[6 * i + 3], scratch[6 * i + 4], scratch[6 * i + 5]
                scratch[6 * i] = H1 * q2 - H2 * q1
                scratch[6 * i + 1] = H2 * q0 - H0 * q2
                scratch[6 * i + 2] = H0 * q1 - H1 * q0
            # pa = pA + Ia c + U' D^-1 u', Ia c = [H x (K e); K e] with e = c_lin - H x c_ang
            c0, c1, c2 = wk[W_CB], wk[W_CB + 1], wk[W_CB + 2]
            e0 = wk[W_CB + 3] - (H1 * c2 - H2 * c1)
            e1 = wk[W_CB + 4] - (H2 * c0 - H0 * c2)
            e2 = wk[W_CB + 5] - (H0 * c1 - H1 * c0)
            ke0 = scratch[21] * e0 + scratch[22] * e1 + scratch[23] * e2
            ke1 = scratch[27] * e0 + scratch[28] * e1 + scratch[29] * e2
            ke2 = scratch[33] * e0 + scratch[34] * e1 + scratch[35] * e2
            u0, u1, u2 = wk[W_UU], wk[W_UU + 1], wk[W_UU + 2]
            g0 = di0 * u0 + di1 * u1 + di2 * u2
            g1 = di1 * u0 + di4 * u1 + di5 * u2
            g2 = di2 * u0 + di5 * u1 + di8 * u2
            for i in range(6):
                Iv[i] = (wk[W_PA + i] + wk[W_U + i] * g0 + wk[W_U + 6 + i] * g1
                         + wk[W_U + 12 + i] * g2)
            Iv[0] += H1 * ke2 - H2 * ke1
            Iv[1] += H2 * ke0 - H0 * ke2
            Iv[2] += H0 * ke1 - H1 * ke0
            Iv[3] += ke0
            Iv[4] += ke1
            Iv[5] += ke2
        elif nd > 0:
            # U = IA S (6 x nd), D = S^T U
            for j in range(nd):
                sj = W_S + 6 * j
                uj = W_U + 6 * j
                for i in range(6):
                    r = 6 * i
                    wk[uj + i] = (IAk[r] * wk[sj] + IAk[r + 1] * wk[sj + 1]
                                  + IAk[r + 2] * wk[sj + 2] + IAk[r + 3] * wk[sj + 3]
                                  + IAk[r + 4] * wk[sj + 4] + IAk[r + 5] * wk[sj + 5])
            for a in range(nd):
                sa = W_S + 6 * a
                for b in range(nd):
                    ub = W_U + 6 * b
                    D[a * nd + b] = (wk[sa] * wk[ub] + wk[sa + 1] * wk[ub + 1]
                                     + wk[sa + 2] * wk[ub + 2] + wk[sa + 3] * wk[ub + 3]
                                     + wk[sa + 4] * wk[ub + 4] + wk[sa + 5] * wk[ub + 5])
            # D^-1 (symmetric, nd <= 3) in closed form: one division
            _sym_inverse(D, nd, wk, W_DI)
            # u = tau - S^T pA, tau = applied + springs + dampers
            for j in range(nd):
                sj = W_S + 6 * j
                acc = (wk[sj] * wk[W_PA] + wk[sj + 1] * wk[W_PA + 1]
                       + wk[sj + 2] * wk[W_PA + 2] + wk[sj + 3] * wk[W_PA + 3]
                       + wk[sj + 4] * wk[W_PA + 4] + wk[sj + 5] * wk[W_PA + 5])
                wk[W_UU + j] = (hinge_torque[hs + j] - acc
                                - props[k, P_D + j] * y[vs + j])
            qs = ints[k, QS]
            for j in range(nd):
                wk[W_UU + j] -= props[k, P_K + j] * y[qs + j]
        if nd > 0 and kind != SPHERICAL:
            # W = U D^-1; Ia = IA - W U^T (symmetric: upper half, mirrored);
            # pa = pA + Ia c + W u
            for a in range(nd):
                for i in range(6):
                    acc = 0.0 * y[0]
                    for b in range(nd):
                        acc += wk[W_U + 6 * b + i] * wk[W_DI + b * nd + a]
                    W[6 * a + i] = acc
            for i in range(6):
                for j in range(i, 6):
                    acc = IAk[6 * i + j]
                    for a in range(nd):
                        acc -= W[6 * a + i] * wk[W_U + 6 * a + j]
                    scratch[6 * i + j] = acc
                    scratch[6 * j + i] = acc
            for a in range(nd):
                x6[a] = wk[W_UU + a]
            for i in range(6):
                r = 6 * i
                acc = (wk[W_PA + i] + scratch[r] * wk[W_CB] + scratch[r + 1] * wk[W_CB + 1]
                       + scratch[r + 2] * wk[W_CB + 2] + scratch[r + 3] * wk[W_CB + 3]
                       + scratch[r + 4] * wk[W_CB + 4] + scratch[r + 5] * wk[W_CB + 5])
                for a in range(nd):
                    acc += W[6 * a + i] * x6[a]
                Iv[i] = acc
        elif nd == 0:
            for i in range(36):
                scratch[i] = IAk[i]
            for i in range(6):
                acc = wk[W_PA + i]
                for j in range(6):
                    acc += scratch[6 * i + j] * wk[W_CB + j]
                Iv[i] = acc
        IAp = IA[p]
        for i in range(36):
            IAp[i] += scratch[i]
        for i in range(6):
            ws[p, W_PA + i] += Iv[i]
    # --- base: a_0 = -IA_0^-1 pA_0
    for i in range(6):
        x6[i] = -ws[0, W_PA + i]
    for i in range(36):
        scratch[i] = IA[0, i]
    _cholesky_solve(scratch, 6, x6, Iv, L)
    for i in range(6):
        ws[0, W_A + i] = Iv[i]
    # --- outward pass: hinge accelerations
    for k in range(1, n):
        p = ints[k, PARENT]
        nd = ints[k, VC]
        vs = ints[k, VS]
        wk = ws[k]
        for i in range(6):
            x6[i] = ws[p, W_A + i] + wk[W_CB + i]
        for b in range(nd):  # u - U^T (a_parent + c)
            ub = W_U + 6 * b
            fext[b] = wk[W_UU + b] - (wk[ub] * x6[0] + wk[ub + 1] * x6[1] + wk[ub + 2] * x6[2]
                                      + wk[ub + 3] * x6[3] + wk[ub + 4] * x6[4]
                                      + wk[ub + 5] * x6[5])
        if ints[k, KIND] == SPHERICAL:
            # solved in the basis S' = [1; H x] (inward pass): F_t components
            for a in range(3):
                Iv[a] = (wk[W_DI + 3 * a] * fext[0] + wk[W_DI + 3 * a + 1] * fext[1]
                         + wk[W_DI + 3 * a + 2] * fext[2])
            for a in range(3):
                out[vs + a] = (wk[W_C + a] * Iv[0] + wk[W_C + 3 + a] * Iv[1]
                               + wk[W_C + 6 + a] * Iv[2])
            H0, H1, H2 = wk[W_H], wk[W_H + 1], wk[W_H + 2]
            wk[W_A] = x6[0] + Iv[0]
            wk[W_A + 1] = x6[1] + Iv[1]
            wk[W_A + 2] = x6[2] + Iv[2]
            wk[W_A + 3] = x6[3] + H1 * Iv[2] - H2 * Iv[1]
            wk[W_A + 4] = x6[4] + H2 * Iv[0] - H0 * Iv[2]
            wk[W_A + 5] = x6[5] + H0 * Iv[1] - H1 * Iv[0]
            continue
        for a in range(nd):
            acc = 0.0 * y[0]
            for b in range(nd):
                acc += wk[W_DI + a * nd + b] * fext[b]
            out[vs + a] = acc
        for i in range(6):
            acc = x6[i]
            for a in range(nd):
                acc += wk[W_S + 6 * a + i] * out[vs + a]
            wk[W_A + i] = acc
    # --- B0: dw0/dt (body components) = C0^T (alpha0 - d(nu')/dt t3 - nu' t3 x w_rel0)
    vs0 = ints[0, VS]
    a0 = ws[0, W_A] + omega * ws[0, W_W + 1]
    a1 = ws[0, W_A + 1] - omega * ws[0, W_W]
    a2 = ws[0, W_A + 2] - accel
    for i in range(3):
        out[vs0 + i] = ws[0, W_C + i] * a0 + ws[0, W_C + 3 + i] * a1 + ws[0, W_C + 6 + i] * a2
    # --- position derivatives; quaternions get a norm-restoring term at the frame's rate
    for k in range(n):
        kind = ints[k, KIND]
        qs = ints[k, QS]
        vs = ints[k, VS]
        if kind == BASE or kind == SPHERICAL:
            qw, qx, qy, qz = y[qs], y[qs + 1], y[qs + 2], y[qs + 3]
            wx, wy, wz = y[vs], y[vs + 1], y[vs + 2]
            corr = omega * (1.0 - (qw * qw + qx * qx + qy * qy + qz * qz))
            out[qs] = 0.5 * (-qx * wx - qy * wy - qz * wz) + corr * qw
            out[qs + 1] = 0.5 * (qw * wx + qy * wz - qz * wy) + corr * qx
            out[qs + 2] = 0.5 * (qw * wy - qx * wz + qz * wx) + corr * qy
            out[qs + 3] = 0.5 * (qw * wz + qx * wy - qy * wx) + corr * qz
        else:
            for j in range(ints[k, QC]):
                out[qs + j] = y[vs + j]


@njit(cache=True, nogil=True)
def rhs_args(args, y, out):
    """:func:`rhs` behind the compiled integrator's interface ``rhs(args, y, out)``, with
    ``args = (ints, props, omega, body_torque, hinge_torque, ws, IA, tmp)``."""
    ints, props, omega, body_torque, hinge_torque, ws, IA, tmp = args
    rhs(ints, props, omega, y, body_torque, hinge_torque, ws, IA, tmp, out)


@njit(cache=True, nogil=True)
def kepler_frame(mean_motion, e, nu):
    """(d nu/dt, d^2 nu/dt^2, mu / r^3) of a Keplerian ellipse at true anomaly ``nu``, in the
    floating-point operations of :meth:`chainsat.model.Orbit.frame`: n (1 + e cos nu)^2 /
    (1 - e^2)^(3/2), -2 n^2 e sin nu (1 + e cos nu)^3 / (1 - e^2)^3 and
    n^2 (1 + e cos nu)^3 / (1 - e^2)^3."""
    p = 1.0 - e * e
    k = 1.0 + e * np.cos(nu)
    rate = mean_motion * k * k / p**1.5
    accel = -2.0 * mean_motion * mean_motion * e * np.sin(nu) * k**3 / p**3
    tidal = mean_motion * mean_motion * k**3 / p**3
    return rate, accel, tidal


@njit(cache=True, nogil=True)
def rhs_orbit_args(args, y, out):
    """:func:`rhs_field` on a Keplerian orbit behind the compiled integrator's autonomous
    interface ``rhs(args, y, out)``: the true anomaly nu is the last state, advancing at
    d nu/dt (:func:`kepler_frame`), so the time-varying frame needs no time argument.

    ``args = (ints, props, mean_motion, e, mu, a, body_torque, hinge_torque, ws, IA, tmp, m)``
    with ``a`` the semi-major axis (m), ``mu`` 0 for the gravity-gradient field or the planet's
    gravitational parameter for the inverse-square one, and ``m = nq + nv`` the chain state's
    length. ``y`` holds one or more chain states of length ``m`` one after another, then nu:
    several copies share the frame and the integrator's steps (a batch of perturbed flows).
    """
    ints, props, mean_motion, e, mu, a, body_torque, hinge_torque, ws, IA, tmp, m = args
    last = y.shape[0] - 1
    nu = y[last]
    rate, accel, tidal = kepler_frame(mean_motion, e, nu)
    radius = a * (1.0 - e * e) / (1.0 + e * np.cos(nu))
    for c in range(last // m):
        s = c * m
        rhs_field(ints, props, rate, accel, tidal, mu, radius, y[s:s + m], body_torque,
                  hinge_torque, ws, IA, tmp, out[s:s + m])
    out[last] = rate

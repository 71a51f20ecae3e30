"""Numba kernels: the O(N) articulated-body right-hand side and the O(N^2) dense one.

Both evaluate d/dt [theta, dtheta/dt] of the exact planar model (absolute angles, SI units)
and write into a caller-owned output; all scratch lives in a preallocated workspace, so a call
allocates nothing. :mod:`chainsat.dynamics.recursive` is the readable numpy version of the
recursion (derivation there); :mod:`chainsat.dynamics.exact` is the model both must match.

Packed model columns (``props``, shape (n, NPROP)): m, I33, Ip11, Ip12, Ip22, l_x, l_y, c_x,
c_y, hinge stiffness k, hinge damping d.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

NPROP = 11
NWORK = 26

# props columns
_M, _I33, _I11, _I12, _I22, _LX, _LY, _CX, _CY, _K, _D = range(NPROP)
# workspace columns (per body)
_RX, _RY, _CWX, _CWY, _W, _VX, _VY, _C1, _C2, _GX, _GY, _GVX, _GVY = range(13)
_A00, _A01, _A02, _A11, _A12, _A22, _P0, _P1, _P2, _U, _COS, _SIN = range(13, 25)


@njit(cache=True, fastmath=False, nogil=True)
def rhs_recursive(props, omega, ws, y, body_torque, hinge_torque, quadratic, out):
    """Articulated-body recursion for y = [theta, dtheta/dt]; writes dy/dt into ``out``.

    Three passes over the bodies (outward kinematics, inward articulated inertias, outward
    accelerations), each O(1) per body. See :mod:`chainsat.dynamics.recursive`.
    """
    n = props.shape[0]
    w2 = 3.0 * omega * omega
    tw = 2.0 * omega
    # Pass 1 (outward): hinge offsets r_k, mass-centre offsets, velocities, bias accelerations.
    px = 0.0
    py = 0.0
    vx = 0.0
    vy = 0.0
    mtot = 0.0
    sgx = 0.0
    sgy = 0.0
    sgvx = 0.0
    sgvy = 0.0
    wprev = 0.0
    csp = 1.0
    snp = 0.0
    for k in range(n):
        th = y[k]
        wk = y[n + k]
        cs = math.cos(th)
        sn = math.sin(th)
        ws[k, _COS] = cs
        ws[k, _SIN] = sn
        if k > 0:
            lx = props[k - 1, _LX]
            ly = props[k - 1, _LY]
            rx = csp * lx - snp * ly
            ry = snp * lx + csp * ly
            px += rx
            py += ry
            vx -= wprev * ry
            vy += wprev * rx
            dphi = wk - wprev
            ws[k, _RX] = rx
            ws[k, _RY] = ry
            if quadratic:
                ws[k, _C1] = vy * dphi
                ws[k, _C2] = -vx * dphi
            else:
                ws[k, _C1] = 0.0
                ws[k, _C2] = 0.0
        cx = props[k, _CX]
        cy = props[k, _CY]
        cwx = cs * cx - sn * cy
        cwy = sn * cx + cs * cy
        ws[k, _CWX] = cwx
        ws[k, _CWY] = cwy
        ws[k, _W] = wk
        ws[k, _VX] = vx
        ws[k, _VY] = vy
        gx = px + cwx
        gy = py + cwy
        gvx = vx - wk * cwy
        gvy = vy + wk * cwx
        ws[k, _GX] = gx
        ws[k, _GY] = gy
        ws[k, _GVX] = gvx
        ws[k, _GVY] = gvy
        csp = cs
        snp = sn
        m = props[k, _M]
        mtot += m
        sgx += m * gx
        sgy += m * gy
        sgvx += m * gvx
        sgvy += m * gvy
        wprev = wk
    # Composite mass centre (Eqs. 5, 14): the field is evaluated relative to it.
    gx0 = sgx / mtot
    gvx0 = sgvx / mtot
    gvy0 = sgvy / mtot
    # Pass 2 (inward): body wrench, articulated inertia and bias force, folded into the parent.
    for k in range(n - 1, -1, -1):
        m = props[k, _M]
        cwx = ws[k, _CWX]
        cwy = ws[k, _CWY]
        wk = ws[k, _W]
        vx = ws[k, _VX]
        vy = ws[k, _VY]
        th = y[k]
        cs = ws[k, _COS]
        sn = ws[k, _SIN]
        # tidal + Coriolis force at the mass centre; gravity-gradient torque, Eq. (8)
        fx = w2 * m * (ws[k, _GX] - gx0) + tw * m * (ws[k, _GVY] - gvy0)
        fy = -tw * m * (ws[k, _GVX] - gvx0)
        tau_gg = w2 * (sn * cs * (props[k, _I11] - props[k, _I22])
                       + (cs * cs - sn * sn) * props[k, _I12])
        nz = tau_gg + body_torque[k] + cwx * fy - cwy * fx
        # spatial inertia of the body about P_k (orbital axes)
        i00 = props[k, _I33] + m * (cwx * cwx + cwy * cwy)
        i01 = -m * cwy
        i02 = m * cwx
        p0 = -nz
        p1 = -fx
        p2 = -fy
        if quadratic:
            # v x* (I v); the moment of I v does not enter in the plane
            h1 = i01 * wk + m * vx
            h2 = i02 * wk + m * vy
            p0 += vx * h2 - vy * h1
            p1 -= wk * h2
            p2 += wk * h1
        # add this body's own terms to what its children already folded in
        a00 = ws[k, _A00] + i00
        a01 = ws[k, _A01] + i01
        a02 = ws[k, _A02] + i02
        a11 = ws[k, _A11] + m
        a12 = ws[k, _A12]
        a22 = ws[k, _A22] + m
        p0 += ws[k, _P0]
        p1 += ws[k, _P1]
        p2 += ws[k, _P2]
        ws[k, _A00] = a00
        ws[k, _A01] = a01
        ws[k, _A02] = a02
        ws[k, _P0] = p0
        ws[k, _P1] = p1
        ws[k, _P2] = p2
        if k == 0:
            ws[k, _A11] = a11
            ws[k, _A12] = a12
            ws[k, _A22] = a22
            break
        dphi = wk - ws[k - 1, _W]
        phi = th - y[k - 1]
        tau = hinge_torque[k] - props[k, _K] * phi - props[k, _D] * dphi
        u = tau - p0
        ws[k, _U] = u
        inv = 1.0 / a00
        b11 = a11 - a01 * a01 * inv
        b12 = a12 - a01 * a02 * inv
        b22 = a22 - a02 * a02 * inv
        c1 = ws[k, _C1]
        c2 = ws[k, _C2]
        q0 = tau
        q1 = p1 + b11 * c1 + b12 * c2 + a01 * u * inv
        q2 = p2 + b12 * c1 + b22 * c2 + a02 * u * inv
        rx = ws[k, _RX]
        ry = ws[k, _RY]
        al = -b11 * ry + b12 * rx
        be = -b12 * ry + b22 * rx
        j = k - 1
        ws[j, _A00] += -ry * al + rx * be
        ws[j, _A01] += al
        ws[j, _A02] += be
        ws[j, _A11] += b11
        ws[j, _A12] += b12
        ws[j, _A22] += b22
        ws[j, _P0] += q0 - ry * q1 + rx * q2
        ws[j, _P1] += q1
        ws[j, _P2] += q2
    # Floating base: solve the 3x3 articulated inertia of the whole chain (Cramer's rule).
    a00 = ws[0, _A00]
    a01 = ws[0, _A01]
    a02 = ws[0, _A02]
    a11 = ws[0, _A11]
    a12 = ws[0, _A12]
    a22 = ws[0, _A22]
    b0 = -ws[0, _P0]
    b1 = -ws[0, _P1]
    b2 = -ws[0, _P2]
    m00 = a11 * a22 - a12 * a12
    m01 = a02 * a12 - a01 * a22
    m02 = a01 * a12 - a02 * a11
    det = a00 * m00 + a01 * m01 + a02 * m02
    m11 = a00 * a22 - a02 * a02
    m12 = a01 * a02 - a00 * a12
    m22 = a00 * a11 - a01 * a01
    e0 = (m00 * b0 + m01 * b1 + m02 * b2) / det
    e1 = (m01 * b0 + m11 * b1 + m12 * b2) / det
    e2 = (m02 * b0 + m12 * b1 + m22 * b2) / det
    out[0] = y[n]
    out[n] = e0
    ddth = e0
    # Pass 3 (outward): joint and body accelerations; clear the accumulators for the next call.
    for k in range(n):
        if k > 0:
            rx = ws[k, _RX]
            ry = ws[k, _RY]
            ap0 = e0
            ap1 = -ry * e0 + e1 + ws[k, _C1]
            ap2 = rx * e0 + e2 + ws[k, _C2]
            dd = (ws[k, _U] - ws[k, _A00] * ap0 - ws[k, _A01] * ap1
                  - ws[k, _A02] * ap2) / ws[k, _A00]
            e0 = ap0 + dd
            e1 = ap1
            e2 = ap2
            ddth += dd
            out[k] = y[n + k]
            out[n + k] = ddth
        ws[k, _A00] = 0.0
        ws[k, _A01] = 0.0
        ws[k, _A02] = 0.0
        ws[k, _A11] = 0.0
        ws[k, _A12] = 0.0
        ws[k, _A22] = 0.0
        ws[k, _P0] = 0.0
        ws[k, _P1] = 0.0
        ws[k, _P2] = 0.0


@njit(cache=True, nogil=True)
def rhs_dense(props, omega, a, b, W, Mw, y, body_torque, hinge_torque, quadratic, out):
    """The exact model's coefficient form, O(N^2) to build and O(N^3) to solve.

    ``M theta'' + 2 Omega P' theta' + P'(theta' o theta') + dV/dtheta = Q`` with
    P_kj = a_kj cos(theta_j - theta_k) + b_kj sin(theta_j - theta_k) (see
    :mod:`chainsat.dynamics.exact`); ``Mw`` is an (n, n + 4) scratch array: the mass matrix,
    the right-hand side and the first rows of the rotation matrices.
    """
    n = props.shape[0]
    w2 = 3.0 * omega * omega
    tw = 2.0 * omega
    # rows r_k = (cos, -sin) and r'_k = (-sin, -cos) of R(theta_k)
    for k in range(n):
        Mw[k, n + 1] = math.cos(y[k])
        Mw[k, n + 2] = math.sin(y[k])
    for k in range(n):
        ck = Mw[k, n + 1]
        sk = Mw[k, n + 2]
        rhs = body_torque[k]
        # generalized forces of hinge torques, springs and dampers (T^-T applied)
        if k > 0:
            rhs += (hinge_torque[k] - props[k, _K] * (y[k] - y[k - 1])
                    - props[k, _D] * (y[n + k] - y[n + k - 1]))
        if k < n - 1:
            rhs -= (hinge_torque[k + 1] - props[k + 1, _K] * (y[k + 1] - y[k])
                    - props[k + 1, _D] * (y[n + k + 1] - y[n + k]))
        # rotational gravity gradient: 3 Omega^2 r'_k Ip_k r_k
        i11 = props[k, _I11]
        i12 = props[k, _I12]
        i22 = props[k, _I22]
        rot = (-sk) * (i11 * ck - i12 * sk) + (-ck) * (i12 * ck - i22 * sk)
        trans = 0.0
        for j in range(n):
            cj = Mw[j, n + 1]
            sj = Mw[j, n + 2]
            cd = cj * ck + sj * sk  # cos(theta_j - theta_k)
            sd = sj * ck - cj * sk  # sin(theta_j - theta_k)
            Mw[k, j] = a[k, j] * cd + b[k, j] * sd
            dP = b[k, j] * cd - a[k, j] * sd
            wj = y[n + j]
            rhs -= tw * dP * wj
            if quadratic:
                rhs -= dP * wj * wj
            # r'_k W_kj r_j^T
            trans += ((-sk) * (W[k, j, 0, 0] * cj - W[k, j, 0, 1] * sj)
                      + (-ck) * (W[k, j, 1, 0] * cj - W[k, j, 1, 1] * sj))
        Mw[k, k] += props[k, _I33]
        rhs -= w2 * (rot - trans)
        Mw[k, n] = rhs
    # Cholesky in place (lower triangle), then two triangular solves on column n.
    for j in range(n):
        s = Mw[j, j]
        for p in range(j):
            s -= Mw[j, p] * Mw[j, p]
        d = math.sqrt(s)
        Mw[j, j] = d
        for i in range(j + 1, n):
            s = Mw[i, j]
            for p in range(j):
                s -= Mw[i, p] * Mw[j, p]
            Mw[i, j] = s / d
    for i in range(n):
        s = Mw[i, n]
        for p in range(i):
            s -= Mw[i, p] * Mw[p, n + 3]
        Mw[i, n + 3] = s / Mw[i, i]
    for i in range(n - 1, -1, -1):
        s = Mw[i, n + 3]
        for p in range(i + 1, n):
            s -= Mw[p, i] * out[n + p]
        out[n + i] = s / Mw[i, i]
    for k in range(n):
        out[k] = y[n + k]


@njit(cache=True, nogil=True)
def accelerations_recursive(props, omega, ws, Y, body_torque, hinge_torque, quadratic, acc):
    """Absolute accelerations d2theta/dt2 at every row of Y (rad/s^2) into ``acc`` (nt, n):
    :func:`rhs_recursive` along a trajectory in one compiled call, with the torques of each
    row (``hinge_torque[:, 0]`` is ignored: B0 has no inboard hinge)."""
    n = acc.shape[1]
    out = np.empty(2 * n)
    bt = np.empty(n)
    ht = np.empty(n)
    for k in range(Y.shape[0]):
        for j in range(n):
            bt[j] = body_torque[k, j]
            ht[j] = hinge_torque[k, j]
        ht[0] = 0.0
        rhs_recursive(props, omega, ws, Y[k], bt, ht, quadratic, out)
        for j in range(n):
            acc[k, j] = out[n + j]

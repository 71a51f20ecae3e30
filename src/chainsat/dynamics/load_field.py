"""The environment's loads computed inside the compiled right-hand side: the load field.

Every evaluation places each plate from the kinematics the recursion computes anyway (its
outward normal and centre from the body's attitude and position, its velocity from the
body's motion in F_t and F_t's rotation), reads the environment at the current time from a
table sampled along the orbit (cubic Hermite interpolation on a uniform grid), applies the plate
force laws and the dipole torque of :mod:`chainsat.environment.surface_forces`, and hands
the resulting wrench per body to the recursion (:mod:`chainsat.dynamics.articulated`, which
removes the net force's mass-weighted share: the composite mass centre keeps its orbit).
Nothing runs in Python per step.

Packed inputs (:func:`pack_plates`, :func:`pack_environment`):

``plates`` (np, NPLATE): body index, area (m^2), normal (3, body frame), centre (3, body
frame from the reference point, m), two-sided flag, C_D, absorbed, specular, diffuse.

``table`` (nt, NENV) on times t0 + i dt: sun direction (3, F_t), solar pressure (N/m^2,
the illumination included), density (kg/m^3), wind (3: the air's velocity relative to the
composite mass centre, F_t, m/s), magnetic field (3, F_t, T).

``dipoles`` (n, 3): each body's residual dipole, body frame, A m^2.

``mask`` (3,) floats: the weights of drag, solar pressure and magnetic torque (1 on, 0 off),
so one kernel serves the whole environment and each source alone (the budget).

The frame stays the circular orbit's (rate Omega about t3, gravity gradient Omega^2): J2's
turning of the orbit plane is not in the recursion yet.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..environment.surface_forces import magnetic_torque, plate_drag, plate_solar_pressure
from ..model import Spacecraft
from ..numba_cache import CACHE_DIR as _CACHE_DIR  # noqa: F401 (set before the kernels)
from . import articulated as ab

NPLATE = 13
PL_BODY, PL_AREA, PL_N, PL_C, PL_TWO, PL_CD, PL_ABS, PL_SPEC, PL_DIFF = 0, 1, 2, 5, 8, 9, 10, 11, 12
NENV = 11
E_SUN, E_P, E_RHO, E_WIND, E_B = 0, 3, 4, 5, 8


def active_sources(sc: Spacecraft) -> list[str]:
    """The environment's sources that act on ``sc``: ``aerodynamic`` (an atmosphere and
    plates), ``solar_pressure`` (on, and plates), ``magnetic`` (a field and a residual
    dipole)."""
    env = sc.environment
    plates = bool(sc.surfaces)
    dipole = any(any(x != 0.0 for x in getattr(b, "residual_dipole", (0.0,) * 3))
                 for b in sc.bodies)
    return [name for name, on in (("aerodynamic", env.atmosphere != "none" and plates),
                                  ("solar_pressure", env.solar_pressure and plates),
                                  ("magnetic", env.magnetic_field != "none" and dipole)) if on]


def pack_plates(sc: Spacecraft) -> np.ndarray:
    """The spacecraft's ``[[surface]]`` plates as the (np, NPLATE) float array of the kernel."""
    names = list(sc.body_names)
    out = np.zeros((len(sc.surfaces), NPLATE))
    for i, s in enumerate(sc.surfaces):
        out[i, PL_BODY] = names.index(s.body)
        out[i, PL_AREA] = s.area
        out[i, PL_N:PL_N + 3] = s.normal
        out[i, PL_C:PL_C + 3] = s.center
        out[i, PL_TWO] = 1.0 if s.two_sided else 0.0
        out[i, PL_CD] = s.drag_coefficient
        out[i, PL_ABS] = s.absorbed
        out[i, PL_SPEC] = s.specular
        out[i, PL_DIFF] = s.diffuse
    return out


def pack_dipoles(sc: Spacecraft) -> np.ndarray:
    """Each body's residual dipole (n, 3), body frame, A m^2."""
    return np.array([getattr(b, "residual_dipole", (0.0, 0.0, 0.0)) for b in sc.bodies],
                    dtype=float).reshape(-1, 3)


def pack_environment(samples) -> np.ndarray:
    """The (nt, NENV) table of :class:`chainsat.environment.EnvironmentSamples` (an unknown
    sun, without an epoch, is a zero pressure)."""
    nt = len(samples.t)
    table = np.zeros((nt, NENV))
    sun = np.nan_to_num(np.asarray(samples.sun, dtype=float))
    table[:, E_SUN:E_SUN + 3] = sun
    table[:, E_P] = np.nan_to_num(np.asarray(samples.solar_pressure, dtype=float))
    table[:, E_RHO] = samples.density
    table[:, E_WIND:E_WIND + 3] = samples.wind
    table[:, E_B:E_B + 3] = samples.magnetic_field
    return np.ascontiguousarray(table)


@njit(cache=True, nogil=True)
def environment_at(table, t0, dt, t, row):
    """The table's row at time t (clamped to its ends) into ``row``: cubic Hermite
    interpolation with central-difference slopes (Catmull-Rom), continuous with its first
    derivative, so that the integrator's error control sees no kinks at the grid points."""
    nt = table.shape[0]
    if nt == 1:
        for c in range(table.shape[1]):
            row[c] = table[0, c]
        return
    x = (t - t0) / dt
    if x <= 0.0:
        i, f = 0, 0.0
    elif x >= nt - 1:
        i, f = nt - 2, 1.0
    else:
        i = int(x)
        f = x - i
    a = i - 1 if i > 0 else 0
    b = i + 2 if i + 2 < nt else nt - 1
    f2 = f * f
    f3 = f2 * f
    h00 = 2.0 * f3 - 3.0 * f2 + 1.0
    h10 = f3 - 2.0 * f2 + f
    h01 = -2.0 * f3 + 3.0 * f2
    h11 = f3 - f2
    sa = 1.0 / (i + 1 - a)  # one-sided slopes at the ends
    sb = 1.0 / (b - i)
    for c in range(table.shape[1]):
        p0, p1 = table[i, c], table[i + 1, c]
        m0 = (p1 - table[a, c]) * sa
        m1 = (table[b, c] - p0) * sb
        row[c] = h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1


@njit(cache=True, nogil=True)
def plate_wrenches(ints, props, omega, ws, plates, dipoles, row, mask, couple, wrench):
    """The environment's wrench on each body, from the kinematics in ``ws`` (filled by
    :func:`chainsat.dynamics.articulated.kinematics`) and the environment ``row``.

    Each plate's outward normal n = C_k n_b and arm r = C_k c_b from the body's reference
    point H_k; its velocity relative to the composite mass centre in non-rotating axes
    (F_t components) is v_G,k + w_k x (H_k + r - G_k) + Omega t3 x (H_k + r), and it meets
    the air at that less the wind. The drag and solar-pressure forces (F_t) are summed per
    body as a force at the reference point and their moment about it; the dipole torque is
    m x B. ``couple`` (n, 3, body components, N m) is added to the couples. Writes the (n, 9)
    rows of the recursion into ``wrench`` (couple and force in body components, point zero).
    """
    n = ints.shape[0]
    for k in range(n):
        for i in range(9):
            wrench[k, i] = 0.0
        for i in range(3):
            ws[k, ab.W_FE + i] = 0.0  # scratch here: force (F_t)
            ws[k, ab.W_PE + i] = 0.0  # and moment about H_k (F_t)
    rho = row[E_RHO] * mask[0]
    pressure = row[E_P] * mask[1]
    for p in range(plates.shape[0]):
        k = int(plates[p, PL_BODY])
        wk = ws[k]
        nb0, nb1, nb2 = plates[p, PL_N], plates[p, PL_N + 1], plates[p, PL_N + 2]
        cb0, cb1, cb2 = plates[p, PL_C], plates[p, PL_C + 1], plates[p, PL_C + 2]
        n0 = wk[ab.W_C] * nb0 + wk[ab.W_C + 1] * nb1 + wk[ab.W_C + 2] * nb2
        n1 = wk[ab.W_C + 3] * nb0 + wk[ab.W_C + 4] * nb1 + wk[ab.W_C + 5] * nb2
        n2 = wk[ab.W_C + 6] * nb0 + wk[ab.W_C + 7] * nb1 + wk[ab.W_C + 8] * nb2
        r0 = wk[ab.W_C] * cb0 + wk[ab.W_C + 1] * cb1 + wk[ab.W_C + 2] * cb2
        r1 = wk[ab.W_C + 3] * cb0 + wk[ab.W_C + 4] * cb1 + wk[ab.W_C + 5] * cb2
        r2 = wk[ab.W_C + 6] * cb0 + wk[ab.W_C + 7] * cb1 + wk[ab.W_C + 8] * cb2
        two = plates[p, PL_TWO] != 0.0
        area = plates[p, PL_AREA]
        f0 = 0.0
        f1 = 0.0
        f2 = 0.0
        if rho != 0.0:
            x0 = wk[ab.W_H] + r0
            x1 = wk[ab.W_H + 1] + r1
            x2 = wk[ab.W_H + 2] + r2
            d0, d1, d2 = x0 - wk[ab.W_G], x1 - wk[ab.W_G + 1], x2 - wk[ab.W_G + 2]
            w0, w1, w2 = wk[ab.W_W], wk[ab.W_W + 1], wk[ab.W_W + 2]
            v0 = wk[ab.W_VG] + w1 * d2 - w2 * d1 - omega * x1 - row[E_WIND]
            v1 = wk[ab.W_VG + 1] + w2 * d0 - w0 * d2 + omega * x0 - row[E_WIND + 1]
            v2 = wk[ab.W_VG + 2] + w0 * d1 - w1 * d0 - row[E_WIND + 2]
            a0, a1, a2 = plate_drag(rho, v0, v1, v2, n0, n1, n2, area, plates[p, PL_CD], two)
            f0 += a0
            f1 += a1
            f2 += a2
        if pressure != 0.0:
            a0, a1, a2 = plate_solar_pressure(pressure, row[E_SUN], row[E_SUN + 1],
                                              row[E_SUN + 2], n0, n1, n2, area,
                                              plates[p, PL_ABS], plates[p, PL_SPEC],
                                              plates[p, PL_DIFF], two)
            f0 += a0
            f1 += a1
            f2 += a2
        wk[ab.W_FE] += f0
        wk[ab.W_FE + 1] += f1
        wk[ab.W_FE + 2] += f2
        wk[ab.W_PE] += r1 * f2 - r2 * f1
        wk[ab.W_PE + 1] += r2 * f0 - r0 * f2
        wk[ab.W_PE + 2] += r0 * f1 - r1 * f0
    b0, b1, b2 = row[E_B] * mask[2], row[E_B + 1] * mask[2], row[E_B + 2] * mask[2]
    for k in range(n):
        wk = ws[k]
        # F_t -> body components: C^T
        M0, M1, M2 = wk[ab.W_PE], wk[ab.W_PE + 1], wk[ab.W_PE + 2]
        F0, F1, F2 = wk[ab.W_FE], wk[ab.W_FE + 1], wk[ab.W_FE + 2]
        for i in range(3):
            wrench[k, i] = (wk[ab.W_C + i] * M0 + wk[ab.W_C + 3 + i] * M1
                            + wk[ab.W_C + 6 + i] * M2 + couple[k, i])
            wrench[k, 3 + i] = (wk[ab.W_C + i] * F0 + wk[ab.W_C + 3 + i] * F1
                                + wk[ab.W_C + 6 + i] * F2)
        if b0 != 0.0 or b1 != 0.0 or b2 != 0.0:
            bb0 = wk[ab.W_C] * b0 + wk[ab.W_C + 3] * b1 + wk[ab.W_C + 6] * b2
            bb1 = wk[ab.W_C + 1] * b0 + wk[ab.W_C + 4] * b1 + wk[ab.W_C + 7] * b2
            bb2 = wk[ab.W_C + 2] * b0 + wk[ab.W_C + 5] * b1 + wk[ab.W_C + 8] * b2
            t0, t1, t2 = magnetic_torque(dipoles[k, 0], dipoles[k, 1], dipoles[k, 2],
                                         bb0, bb1, bb2)
            wrench[k, 0] += t0
            wrench[k, 1] += t1
            wrench[k, 2] += t2


@njit(cache=True, nogil=True)
def rhs_environment_args(args, y, out):
    """The chain on a circular orbit with the environment's loads, behind the compiled
    integrator's autonomous interface ``rhs(args, y, out)``: the time t (s from the epoch)
    rides along as the last state (dt/dt = 1) and picks the environment's row.

    ``args = (ints, props, omega, couple, hinge_torque, ws, IA, tmp, plates, dipoles, table,
    t0, dt, mask, row, wrench)``; ``couple`` (n, 3) body torques besides the environment's.
    """
    (ints, props, omega, couple, hinge_torque, ws, IA, tmp, plates, dipoles, table, t0, dt,
     mask, row, wrench) = args
    last = y.shape[0] - 1
    environment_at(table, t0, dt, y[last], row)
    ab.kinematics(ints, props, omega, y[:last], ws, tmp)
    plate_wrenches(ints, props, omega, ws, plates, dipoles, row, mask, couple, wrench)
    ab.rhs_known(ints, props, omega, 0.0, omega * omega, 0.0, 1.0, y[:last], wrench,
                 hinge_torque, ws, IA, tmp, out[:last])
    out[last] = 1.0


def compiled_rhs(model, body_torque: np.ndarray, hinge_torque: np.ndarray, env: tuple):
    """The :class:`~chainsat.dynamics.system.CompiledRHS` of :func:`rhs_environment_args` for
    constant torques and an environment ``env`` = (plates, dipoles, table, t0, dt): the time
    rides along as one more state, integrated exactly (its tolerance is moot)."""
    from .system import CompiledRHS

    plates, dipoles, table, t0, dt = env
    n = model.n
    data = model.create_data(float)
    args = (model.ints, model.props, float(model.omega),
            np.ascontiguousarray(body_torque, dtype=float).reshape(n, 3),
            np.ascontiguousarray(hinge_torque, dtype=float), data.ws, data.IA, data.tmp,
            np.ascontiguousarray(plates, dtype=float).reshape(-1, NPLATE),
            np.ascontiguousarray(dipoles, dtype=float).reshape(n, 3),
            np.ascontiguousarray(table, dtype=float), float(t0), float(dt), np.ones(3),
            np.zeros(NENV), np.zeros((n, 9)))
    return CompiledRHS(rhs_environment_args, args, model.layout.size, np.array([0.0]),
                       np.array([1.0]))


def wrenches_at(model, y: np.ndarray, plates: np.ndarray, dipoles: np.ndarray,
                row: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The environment's (n, 9) wrench rows at state ``y`` and environment ``row`` (the
    kernel's own computation, for analyses that hold the state)."""
    data = model.create_data(float)
    y = np.ascontiguousarray(y, dtype=float)
    ab.kinematics(model.ints, model.props, model.omega, y, data.ws, data.tmp)
    wrench = np.zeros((model.n, 9))
    plate_wrenches(model.ints, model.props, model.omega, data.ws,
                   np.ascontiguousarray(plates, dtype=float).reshape(-1, NPLATE),
                   np.ascontiguousarray(dipoles, dtype=float),
                   np.ascontiguousarray(row, dtype=float),
                   np.ascontiguousarray(mask, dtype=float), np.zeros((model.n, 3)), wrench)
    return wrench

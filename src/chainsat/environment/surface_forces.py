"""Force laws of a flat plate and of a magnetic dipole, as compiled scalar functions.

Plain floats in, a force or torque out (numba ``@njit``): usable inside other compiled
kernels, with no Python objects. Vectors are passed as their three components. No plate
shadows or shields another (each sees the undisturbed flow and the full sunlight).
"""

from __future__ import annotations

import math

from numba import njit


@njit(nogil=True)
def plate_drag(rho: float, vx: float, vy: float, vz: float, nx: float, ny: float,
               nz: float, area: float, cd: float,
               two_sided: bool) -> tuple[float, float, float]:
    """Free-molecular flat-plate drag, N: F = -1/2 rho |v|^2 C_D A max(0, n . v_hat) v_hat.

    The force acts along the relative wind (against the plate's velocity v relative to the
    atmosphere), proportional to the plate's area projected on the flow; a two-sided plate
    uses |n . v_hat|. The model of Vallado (Eq. 8-28) per plate, with C_D lumping the
    momentum exchange: no lift (no force along the plate for a diffuse-reflecting gas), no
    dependence of C_D on incidence, speed ratio or wall temperature; valid where the mean
    free path exceeds the spacecraft (above about 150 km).

    Parameters
    ----------
    rho : float
        Atmospheric density, kg/m^3.
    vx, vy, vz : float
        Velocity of the plate relative to the atmosphere, m/s.
    nx, ny, nz : float
        Outward unit normal.
    area, cd : float
        Area (m^2) and drag coefficient.
    two_sided : bool
        Both faces exposed.

    Returns
    -------
    (fx, fy, fz) : floats, N, in the axes of the inputs
    """
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    if speed == 0.0 or rho == 0.0:
        return 0.0, 0.0, 0.0
    cos_t = (nx * vx + ny * vy + nz * vz) / speed
    if two_sided:
        cos_t = abs(cos_t)
    elif cos_t <= 0.0:
        return 0.0, 0.0, 0.0
    k = -0.5 * rho * speed * cd * area * cos_t  # times v = speed * v_hat
    return k * vx, k * vy, k * vz


@njit(nogil=True)
def plate_solar_pressure(pressure: float, sx: float, sy: float, sz: float, nx: float,
                         ny: float, nz: float, area: float, absorbed: float,
                         specular: float, diffuse: float,
                         two_sided: bool) -> tuple[float, float, float]:
    """Solar radiation force on a flat plate, N (Wertz; Vallado Eq. 8-45 form).

    F = -P A cos(theta) [(absorbed + diffuse) s_hat + 2 (specular cos(theta) + diffuse/3) n],
    cos(theta) = n . s_hat, zero if the lit side is not the face n (one-sided plate); a
    two-sided plate is lit on the face toward the sun (normal -n when n . s_hat < 0), both
    faces with the same optical properties. Lambertian diffuse reflection, no thermal
    re-emission, no shadowing by other plates.

    Parameters
    ----------
    pressure : float
        Radiation pressure at the plate, N/m^2 (4.56e-6 at 1 AU, times the illuminated
        fraction).
    sx, sy, sz : float
        Unit vector from the plate toward the sun.
    nx, ny, nz : float
        Outward unit normal.
    area : float
        m^2.
    absorbed, specular, diffuse : float
        Fractions of the incident light, summing to 1.
    two_sided : bool

    Returns
    -------
    (fx, fy, fz) : floats, N
    """
    cos_t = nx * sx + ny * sy + nz * sz
    if cos_t < 0.0:
        if not two_sided:
            return 0.0, 0.0, 0.0
        nx, ny, nz, cos_t = -nx, -ny, -nz, -cos_t
    if cos_t == 0.0 or pressure == 0.0:
        return 0.0, 0.0, 0.0
    k = -pressure * area * cos_t
    ks = k * (absorbed + diffuse)
    kn = k * 2.0 * (specular * cos_t + diffuse / 3.0)
    return ks * sx + kn * nx, ks * sy + kn * ny, ks * sz + kn * nz


@njit(nogil=True)
def magnetic_torque(mx: float, my: float, mz: float, bx: float, by: float,
                    bz: float) -> tuple[float, float, float]:
    """Torque of a magnetic dipole m (A m^2) in a field B (T): m x B, N m.

    Parameters
    ----------
    mx, my, mz : float
        Dipole moment, A m^2.
    bx, by, bz : float
        Field, T, in the same axes.

    Returns
    -------
    (tx, ty, tz) : floats, N m
    """
    return my * bz - mz * by, mz * bx - mx * bz, mx * by - my * bx

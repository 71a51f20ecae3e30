"""The planet's rotation and geographic coordinates: Greenwich sidereal time, the inertial to
planet-fixed rotation, and geodetic latitude, longitude and altitude.

Time is seconds since J2000.0 (2000-01-01 12:00 UTC) throughout; UT1 is taken equal to UTC
(|UT1 - UTC| < 0.9 s, i.e. under 4e-3 deg of rotation).
"""

from __future__ import annotations

import numpy as np

#: Seconds per Julian century.
JULIAN_CENTURY_S = 36525.0 * 86400.0
#: WGS-84 flattening of the Earth's ellipsoid.
WGS84_FLATTENING = 1.0 / 298.257223563


def gmst(t_j2000_s: np.ndarray | float) -> np.ndarray:
    """Greenwich mean sidereal time, rad in [0, 2 pi): the IAU-1982 expression.

    theta = 67310.54841 s + (876600 h + 8640184.812866 s) T + 0.093104 s T^2 - 6.2e-6 s T^3,
    T in Julian centuries of UT1 from J2000 (Vallado, Fundamentals of Astrodynamics, 4th ed.,
    Eq. 3-47). Its error here is dominated by the UT1 = UTC approximation (under 4e-3 deg).

    Parameters
    ----------
    t_j2000_s : array_like
        UTC seconds since J2000.0.

    Returns
    -------
    ndarray
        GMST, rad.
    """
    T = np.asarray(t_j2000_s, dtype=float) / JULIAN_CENTURY_S
    seconds = (67310.54841 + (876600.0 * 3600.0 + 8640184.812866) * T + 0.093104 * T**2
               - 6.2e-6 * T**3)
    return np.mod(seconds * (2.0 * np.pi / 86400.0), 2.0 * np.pi)


def rotation_z(angle: np.ndarray | float) -> np.ndarray:
    """Frame rotation about z by ``angle``: components in the new frame = R3 @ components in
    the old frame.

    Parameters
    ----------
    angle : array_like
        rad.

    Returns
    -------
    (..., 3, 3) ndarray
    """
    a = np.asarray(angle, dtype=float)
    c, s = np.cos(a), np.sin(a)
    out = np.zeros((*a.shape, 3, 3))
    out[..., 0, 0] = c
    out[..., 0, 1] = s
    out[..., 1, 0] = -s
    out[..., 1, 1] = c
    out[..., 2, 2] = 1.0
    return out


def inertial_to_fixed(vectors: np.ndarray, t_j2000_s: np.ndarray | float) -> np.ndarray:
    """Planet-fixed (ECEF) components of inertial (ECI) ``vectors``: a rotation by GMST
    about the pole (polar motion and the equation of the equinoxes neglected).

    Parameters
    ----------
    vectors : (..., 3) array
    t_j2000_s : array_like
        UTC seconds since J2000.0, broadcast against ``vectors[..., 0]``.

    Returns
    -------
    (..., 3) ndarray
    """
    return np.einsum("...ij,...j->...i", rotation_z(gmst(t_j2000_s)), vectors)


def fixed_to_inertial(vectors: np.ndarray, t_j2000_s: np.ndarray | float) -> np.ndarray:
    """Inverse of :func:`inertial_to_fixed`: ECI components of planet-fixed ``vectors``.

    Parameters
    ----------
    vectors : (..., 3) array
    t_j2000_s : array_like
        UTC seconds since J2000.0.

    Returns
    -------
    (..., 3) ndarray
    """
    return np.einsum("...ji,...j->...i", rotation_z(gmst(t_j2000_s)), vectors)


def geodetic(r_fixed: np.ndarray, radius: float,
             flattening: float = WGS84_FLATTENING) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Geodetic latitude, longitude (rad) and altitude above the ellipsoid (m).

    Bowring's iteration on the reference ellipsoid (equatorial radius ``radius``,
    ``flattening``), three passes: better than 1 mm in altitude below GEO.

    Parameters
    ----------
    r_fixed : (..., 3) array
        Planet-fixed position, m.
    radius : float
        Equatorial radius, m.
    flattening : float
        Ellipsoid flattening (0: a sphere).

    Returns
    -------
    latitude, longitude, altitude : ndarray
    """
    r = np.asarray(r_fixed, dtype=float)
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    lon = np.arctan2(y, x)
    p = np.hypot(x, y)
    e2 = flattening * (2.0 - flattening)
    lat = np.arctan2(z, p * (1.0 - e2))
    for _ in range(3):
        n = radius / np.sqrt(1.0 - e2 * np.sin(lat) ** 2)
        lat = np.arctan2(z + e2 * n * np.sin(lat), p)
    n = radius / np.sqrt(1.0 - e2 * np.sin(lat) ** 2)
    cos_lat = np.cos(lat)
    # the altitude from the larger of the two projections (well conditioned at the poles too)
    alt = np.where(np.abs(cos_lat) > 0.5, p / np.where(cos_lat == 0.0, 1.0, cos_lat) - n,
                   z / np.where(np.sin(lat) == 0.0, 1.0, np.sin(lat)) - n * (1.0 - e2))
    return lat, lon, alt

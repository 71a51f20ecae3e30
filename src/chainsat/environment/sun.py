"""The sun: its position from the epoch, the solar radiation pressure at a distance, and the
planet's shadow (cylindrical, or conical with the penumbra).
"""

from __future__ import annotations

import numpy as np

from .earth_rotation import JULIAN_CENTURY_S

#: Astronomical unit, m (IAU 2012).
AU_M = 1.495978707e11
#: Solar radiation pressure on a black surface facing the sun at 1 AU, N/m^2 (1367 W/m^2 / c,
#: Vallado Eq. 8-44's value).
SOLAR_PRESSURE_1AU = 4.56e-6
#: Photospheric radius of the sun, m (IAU 2015 nominal).
SUN_RADIUS_M = 6.957e8


def sun_position(t_j2000_s: np.ndarray | float) -> np.ndarray:
    """Geocentric position of the sun, ECI (mean equator and equinox of date), m.

    The Astronomical Almanac's low-precision formulae as given by Vallado (Fundamentals of
    Astrodynamics, 4th ed., Algorithm 29): mean longitude 280.460 + 36000.771 T deg, mean
    anomaly 357.5291092 + 35999.05034 T deg, ecliptic longitude with the equation of centre
    1.914666471 sin M + 0.019994643 sin 2M, distance 1.000140612 - 0.016708617 cos M -
    0.000139589 cos 2M AU, obliquity 23.439291 - 0.0130042 T deg; T in Julian centuries from
    J2000. Accuracy about 0.01 deg in direction (1950-2050) and 1e-4 AU in distance.

    Parameters
    ----------
    t_j2000_s : array_like
        Seconds since J2000.0 (UTC taken as TT: 69 s, 8e-4 deg of the sun's motion).

    Returns
    -------
    (..., 3) ndarray
    """
    T = np.asarray(t_j2000_s, dtype=float) / JULIAN_CENTURY_S
    lam_m = np.radians(280.460 + 36000.771 * T)
    M = np.radians(357.5291092 + 35999.05034 * T)
    lam = lam_m + np.radians(1.914666471 * np.sin(M) + 0.019994643 * np.sin(2.0 * M))
    dist = (1.000140612 - 0.016708617 * np.cos(M) - 0.000139589 * np.cos(2.0 * M)) * AU_M
    eps = np.radians(23.439291 - 0.0130042 * T)
    return np.stack([dist * np.cos(lam), dist * np.cos(eps) * np.sin(lam),
                     dist * np.sin(eps) * np.sin(lam)], axis=-1)


def solar_pressure(distance: np.ndarray | float) -> np.ndarray:
    """Solar radiation pressure on a black surface facing the sun, N/m^2: 4.56e-6 (1 AU /
    d)^2.

    Parameters
    ----------
    distance : array_like
        Distance from the sun, m.

    Returns
    -------
    ndarray
    """
    return SOLAR_PRESSURE_1AU * (AU_M / np.asarray(distance, dtype=float)) ** 2


def shadow_cylindrical(r: np.ndarray, sun: np.ndarray, radius: float) -> np.ndarray:
    """Illumination 0 or 1 behind a cylindrical shadow of the planet (the sun at infinity).

    In shadow when r . s_hat < 0 and the distance from the sun line |r - (r . s_hat) s_hat|
    < R (Vallado Algorithm 34, cylindrical case). It has no penumbra: its edge lies in the
    middle of the true penumbra (where the conical model has half the disc lit), which lasts
    about 8 s per crossing at 500 km with the sun in the orbit plane (angular width
    2 asin(R_sun / 1 AU) along the orbit).

    Parameters
    ----------
    r : (..., 3) array
        Spacecraft position from the planet's centre, m.
    sun : (..., 3) array
        Sun position from the planet's centre, m.
    radius : float
        Planet radius, m.
    """
    r = np.asarray(r, dtype=float)
    s_hat = np.asarray(sun, dtype=float)
    s_hat = s_hat / np.linalg.norm(s_hat, axis=-1, keepdims=True)
    along = np.sum(r * s_hat, axis=-1)
    across = np.linalg.norm(r - along[..., None] * s_hat, axis=-1)
    return np.where((along < 0.0) & (across < radius), 0.0, 1.0)


def shadow_conical(r: np.ndarray, sun: np.ndarray, radius: float,
                   sun_radius: float = SUN_RADIUS_M) -> np.ndarray:
    """Illumination fraction 0..1 of the sun's disc as seen from ``r`` (umbra, penumbra).

    The fraction of the solar disc not covered by the planet's disc, both taken as flat
    circular discs of apparent radii a = asin(R_sun / |s - r|) and b = asin(R / |r|) at an
    apparent separation c (Montenbruck & Gill, Satellite Orbits, Sec. 3.4.2): no
    atmospheric refraction or limb darkening, a spherical planet.

    Parameters
    ----------
    r : (..., 3) array
        Spacecraft position from the planet's centre, m.
    sun : (..., 3) array
        Sun position from the planet's centre, m.
    radius : float
        Planet radius, m.
    sun_radius : float
        Radius of the sun, m.

    Returns
    -------
    ndarray
        1 in full sunlight, 0 in the umbra.
    """
    r = np.asarray(r, dtype=float)
    to_sun = np.asarray(sun, dtype=float) - r
    d_sun = np.linalg.norm(to_sun, axis=-1)
    d_planet = np.linalg.norm(r, axis=-1)
    a = np.arcsin(np.clip(sun_radius / d_sun, 0.0, 1.0))
    b = np.arcsin(np.clip(radius / d_planet, 0.0, 1.0))
    cos_c = -np.sum(r * to_sun, axis=-1) / (d_planet * d_sun)
    c = np.arccos(np.clip(cos_c, -1.0, 1.0))
    # partial overlap of the two discs (circle-circle intersection area over pi a^2)
    with np.errstate(invalid="ignore", divide="ignore"):
        x = (c * c + a * a - b * b) / (2.0 * c)
        y = np.sqrt(np.maximum(a * a - x * x, 0.0))
        area = (a * a * np.arccos(np.clip(x / a, -1.0, 1.0))
                + b * b * np.arccos(np.clip((c - x) / b, -1.0, 1.0)) - c * y)
        partial = 1.0 - area / (np.pi * a * a)
    return np.select([c >= a + b, c <= b - a, c <= a - b],
                     [1.0, 0.0, 1.0 - (b * b) / (a * a)], partial)

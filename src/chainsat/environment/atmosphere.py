"""The neutral atmosphere: density (an exponential table, or NRLMSIS 2.1 through ``pymsis``)
and the co-rotating wind."""

from __future__ import annotations

from datetime import datetime

import numpy as np

from ..errors import require

#: Vallado, Fundamentals of Astrodynamics (4th ed.), Table 8-4: base altitude (km), nominal
#: density (kg/m^3) and scale height (km) of the exponential atmosphere (CIRA-72 above 150 km,
#: the U.S. Standard Atmosphere 1976 below).
EXPONENTIAL_TABLE = np.array([
    (0, 1.225, 7.249), (25, 3.899e-2, 6.349), (30, 1.774e-2, 6.682), (40, 3.972e-3, 7.554),
    (50, 1.057e-3, 8.382), (60, 3.206e-4, 7.714), (70, 8.770e-5, 6.549),
    (80, 1.905e-5, 5.799), (90, 3.396e-6, 5.382), (100, 5.297e-7, 5.877),
    (110, 9.661e-8, 7.263), (120, 2.438e-8, 9.473), (130, 8.484e-9, 12.636),
    (140, 3.845e-9, 16.149), (150, 2.070e-9, 22.523), (180, 5.464e-10, 29.740),
    (200, 2.789e-10, 37.105), (250, 7.248e-11, 45.546), (300, 2.418e-11, 53.628),
    (350, 9.518e-12, 53.298), (400, 3.725e-12, 58.515), (450, 1.585e-12, 60.828),
    (500, 6.967e-13, 63.822), (600, 1.454e-13, 71.835), (700, 3.614e-14, 88.667),
    (800, 1.170e-14, 124.64), (900, 5.245e-15, 181.05), (1000, 3.019e-15, 268.00),
])


def exponential_density(altitude: np.ndarray | float) -> np.ndarray:
    """Density, kg/m^3, of the piecewise exponential atmosphere (Vallado Table 8-4).

    rho = rho0 exp(-(h - h0) / H) in the band h0 <= h < h1 of the table; above 1000 km the
    last band continues. A static, mean-activity model: NRLMSIS varies 15 to 60 times
    between low and high solar activity at 400-600 km and 2 to 4 times from night to day
    (docs/environment.md); use it for those. Below 0 km the sea-level value.

    Parameters
    ----------
    altitude : array_like
        Altitude above the ellipsoid, m.
    """
    h_km = np.maximum(np.asarray(altitude, dtype=float) / 1e3, 0.0)
    band = np.clip(np.searchsorted(EXPONENTIAL_TABLE[:, 0], h_km, side="right") - 1, 0,
                   len(EXPONENTIAL_TABLE) - 1)
    h0, rho0, scale = EXPONENTIAL_TABLE[band].T
    return rho0 * np.exp(-(h_km - h0) / scale)


def nrlmsis_density(epoch: datetime, t: np.ndarray, latitude: np.ndarray,
                    longitude: np.ndarray, altitude: np.ndarray, f107: float,
                    ap: float) -> np.ndarray:
    """Total mass density, kg/m^3, of NRLMSIS 2.1 (``pymsis``), at fixed F10.7 and Ap.

    NRLMSIS 2.1 (Emmert et al. 2021) is an empirical model of the thermosphere (its
    authors give a density scatter of about 10-20 % against data at 400-500 km). Here the
    daily and 81-day mean F10.7 are both ``f107`` and the daily Ap is ``ap`` (the model's
    storm-time Ap history taken constant).

    Parameters
    ----------
    epoch : datetime
        UTC instant of t = 0.
    t : (n,) array
        Seconds from the epoch.
    latitude, longitude : (n,) arrays
        Geodetic, rad.
    altitude : (n,) array
        Geodetic altitude, m.
    f107, ap : float
        Solar flux (sfu) and geomagnetic index.
    """
    pymsis = require("pymsis", "environment", "the NRLMSIS atmosphere")
    t = np.asarray(t, dtype=float)
    dates = (np.datetime64(epoch.replace(tzinfo=None), "us")
             + (t * 1e6).astype("timedelta64[us]"))
    n = t.size
    out = pymsis.calculate(dates, np.degrees(longitude), np.degrees(latitude),
                           np.asarray(altitude, dtype=float) / 1e3, f107s=np.full(n, f107),
                           f107as=np.full(n, f107), aps=np.full((n, 7), ap))
    return np.asarray(out, dtype=float)[..., 0].reshape(n)


def corotating_wind(r: np.ndarray, rotation_rate: float) -> np.ndarray:
    """Velocity of an atmosphere turning with the planet, ECI, m/s: omega_p z_hat x r.

    Parameters
    ----------
    r : (..., 3) array
        Position, m.
    rotation_rate : float
        The planet's rotation rate, rad/s.
    """
    r = np.asarray(r, dtype=float)
    return rotation_rate * np.stack([-r[..., 1], r[..., 0], np.zeros_like(r[..., 0])],
                                    axis=-1)



"""The planet's magnetic field: IGRF's tilted centred dipole, or the full IGRF through
``ppigrf``."""

from __future__ import annotations

from datetime import datetime

import numpy as np

from ..errors import ModelError, require

#: IGRF-14 first-degree Gauss coefficients g10, g11, h11 (nT), every five years (2030: the
#: predicted secular variation carried forward). Alken et al. 2025, Earth Planets Space.
IGRF_DIPOLE = {
    2000.0: (-29619.4, -1728.2, 5186.1),
    2005.0: (-29554.63, -1669.05, 5077.99),
    2010.0: (-29496.57, -1586.42, 4944.26),
    2015.0: (-29441.46, -1501.77, 4795.99),
    2020.0: (-29403.41, -1451.37, 4653.35),
    2025.0: (-29350.0, -1410.3, 4545.5),
    2030.0: (-29287.0, -1360.3, 4438.0),
}
#: IGRF's reference radius, m.
IGRF_RADIUS_M = 6371.2e3


def decimal_year(when: datetime) -> float:
    """The year with its fraction (2027.21...) of a UTC instant."""
    start = datetime(when.year, 1, 1, tzinfo=when.tzinfo)
    end = datetime(when.year + 1, 1, 1, tzinfo=when.tzinfo)
    return when.year + (when - start).total_seconds() / (end - start).total_seconds()


def dipole_coefficients(year: float) -> np.ndarray:
    """IGRF's (g11, h11, g10), nT, at decimal ``year``: linear between the five-yearly values
    (2000-2030).

    Raises
    ------
    ModelError
        Outside 2000-2030.
    """
    years = np.array(sorted(IGRF_DIPOLE))
    if not years[0] <= year <= years[-1]:
        raise ModelError("orbit.epoch", year, f"the dipole field is tabulated for "
                         f"{years[0]:.0f}-{years[-1]:.0f}")
    g = np.array([IGRF_DIPOLE[y] for y in years])
    g10, g11, h11 = (np.interp(year, years, g[:, k]) for k in range(3))
    return np.array([g11, h11, g10])


def dipole_field(r_fixed: np.ndarray, year: float) -> np.ndarray:
    """Field of IGRF's first degree (the tilted centred dipole), planet-fixed axes, T.

    From the degree-1 potential V = a (a/r)^2 (g10 cos theta + (g11 cos phi + h11 sin phi)
    sin theta) = a^3 (g . r) / r^3 with g = (g11, h11, g10): B = -grad V = (a/r)^3 (3 (g .
    r_hat) r_hat - g). Accuracy against the full IGRF: the dipole carries about 90 % of the
    surface field; in LEO the difference is up to about 20 % in magnitude and 10-20 deg in
    direction (the South Atlantic anomaly worst), less higher up as (a/r)^(n+2).

    Parameters
    ----------
    r_fixed : (..., 3) array
        Planet-fixed position, m.
    year : float
        Decimal year of the coefficients.
    """
    g = dipole_coefficients(year) * 1e-9
    r = np.asarray(r_fixed, dtype=float)
    rn = np.linalg.norm(r, axis=-1, keepdims=True)
    r_hat = r / rn
    return (IGRF_RADIUS_M / rn) ** 3 * (3.0 * np.sum(r_hat * g, axis=-1, keepdims=True)
                                        * r_hat - g)


def igrf_field(r_fixed: np.ndarray, when: datetime) -> np.ndarray:
    """The full IGRF-14 (degree 13) through ``ppigrf``, planet-fixed axes, T.

    The coefficients are taken at one instant ``when`` for every point (the secular
    variation, below 150 nT per year, is negligible over a run); IGRF's own accuracy is
    about 10 nT at the surface (its uncertainty, not counting crustal and external fields).

    Parameters
    ----------
    r_fixed : (n, 3) array
        Planet-fixed position, m.
    when : datetime
        UTC instant of the coefficients.
    """
    ppigrf = require("ppigrf", "environment", "the IGRF field")
    r = np.asarray(r_fixed, dtype=float)
    rn = np.linalg.norm(r, axis=-1)
    # kept 1e-9 rad off the poles, where ppigrf's expansion divides by sin(theta)
    theta = np.clip(np.arccos(np.clip(r[..., 2] / rn, -1.0, 1.0)), 1e-9, np.pi - 1e-9)
    phi = np.arctan2(r[..., 1], r[..., 0])
    Br, Bt, Bp = ppigrf.igrf_gc(rn / 1e3, np.degrees(theta), np.degrees(phi),
                                when.replace(tzinfo=None))
    Br, Bt, Bp = (np.asarray(x, dtype=float).reshape(rn.shape) * 1e-9 for x in (Br, Bt, Bp))
    st, ct, sp, cp = np.sin(theta), np.cos(theta), np.sin(phi), np.cos(phi)
    # spherical (r, theta southward, phi eastward) unit vectors in planet-fixed axes
    e_r = np.stack([st * cp, st * sp, ct], axis=-1)
    e_t = np.stack([ct * cp, ct * sp, -st], axis=-1)
    e_p = np.stack([-sp, cp, np.zeros_like(sp)], axis=-1)
    return Br[..., None] * e_r + Bt[..., None] * e_t + Bp[..., None] * e_p

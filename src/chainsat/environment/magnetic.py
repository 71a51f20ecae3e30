"""The planet's magnetic field: IGRF's tilted centred dipole, or the full IGRF through
``ppigrf``."""

from __future__ import annotations

import math
from datetime import UTC, datetime

import numpy as np
from numba import njit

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
    """The year with its fraction (2027.21...) of a UTC instant.

    Parameters
    ----------
    when : datetime

    Returns
    -------
    float
    """
    start = datetime(when.year, 1, 1, tzinfo=when.tzinfo)
    end = datetime(when.year + 1, 1, 1, tzinfo=when.tzinfo)
    return when.year + (when - start).total_seconds() / (end - start).total_seconds()


def dipole_coefficients(year: float) -> np.ndarray:
    """IGRF's (g11, h11, g10), nT, at decimal ``year``: linear between the five-yearly values
    (2000-2030).

    Parameters
    ----------
    year : float
        Decimal year.

    Returns
    -------
    (3,) ndarray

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
    r_hat) r_hat - g). Accuracy against the full IGRF-14 (2027, a 5-deg grid): at 500 km
    the vector difference is 20 % of |B| (median), up to 74 % over the South Atlantic
    anomaly, the direction 8 deg (median), up to 35 deg; in GEO 3 % and 1 deg (up to 6 % and
    3 deg), the higher degrees falling off as (a/r)^(n+2).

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


def igrf_coefficients(when: datetime) -> tuple[np.ndarray, np.ndarray]:
    """IGRF-14's Gauss coefficients g_nm, h_nm (nT, Schmidt semi-normalised) at ``when``.

    Read from ``ppigrf``'s coefficient file and interpolated linearly in time between its
    five-yearly models, as ``ppigrf`` does.

    Returns
    -------
    g, h : (14, 14) arrays
        Indexed [n, m], zero where m > n.

    Raises
    ------
    ModelError
        Outside the file's span (1900-2030).
    """
    shc = require("ppigrf.ppigrf", "environment", "the IGRF field")
    gdf, hdf = shc.read_shc(shc.shc_fn)
    when = when.astimezone(UTC).replace(tzinfo=None) if when.tzinfo else when
    times = gdf.index.to_pydatetime()
    if not times[0] <= when <= times[-1]:
        raise ModelError("orbit.epoch", when.isoformat(), f"IGRF covers {times[0].year}-"
                                                          f"{times[-1].year}")
    k = min(int(np.searchsorted(times, when, side="right")) - 1, len(times) - 2)
    w = (when - times[k]).total_seconds() / (times[k + 1] - times[k]).total_seconds()
    g = np.zeros((14, 14))
    h = np.zeros((14, 14))
    for (n, m), col in gdf.items():
        g[n, m] = (1.0 - w) * col.iloc[k] + w * col.iloc[k + 1]
    for (n, m), col in hdf.items():
        h[n, m] = (1.0 - w) * col.iloc[k] + w * col.iloc[k + 1]
    return g, h


@njit(cache=False, nogil=True)
def _synthesis(r: np.ndarray, g: np.ndarray, h: np.ndarray, a: float) -> np.ndarray:
    """B (nT, planet-fixed) of the Gauss coefficients at points r (m): the gradient of the
    internal potential, Schmidt semi-normalised Legendre functions by the standard recursion
    (P_nn = sqrt((2n-1)/2n) sin P_(n-1)(n-1); P_nm = ((2n-1) cos P_(n-1)m - sqrt((n-1)^2 -
    m^2) P_(n-2)m) / sqrt(n^2 - m^2))."""
    nmax = g.shape[0] - 1
    out = np.empty((r.shape[0], 3))
    P = np.zeros((nmax + 1, nmax + 1))
    dP = np.zeros((nmax + 1, nmax + 1))
    for k in range(r.shape[0]):
        x, y, z = r[k, 0], r[k, 1], r[k, 2]
        rn = math.sqrt(x * x + y * y + z * z)
        ct = z / rn
        st = math.sqrt(max(1.0 - ct * ct, 0.0))
        if st < 1e-12:  # on the axis: the limit, taken 1e-12 rad off it
            st = 1e-12
            ct = math.copysign(math.sqrt(1.0 - st * st), ct)
        phi = math.atan2(y, x)
        P[0, 0] = 1.0
        dP[0, 0] = 0.0
        for n in range(1, nmax + 1):
            if n == 1:
                P[1, 1] = st
                dP[1, 1] = ct
            else:
                f = math.sqrt((2.0 * n - 1.0) / (2.0 * n))
                P[n, n] = f * st * P[n - 1, n - 1]
                dP[n, n] = f * (ct * P[n - 1, n - 1] + st * dP[n - 1, n - 1])
            for m in range(n):
                d = math.sqrt(float(n * n - m * m))
                e = math.sqrt(float((n - 1) * (n - 1) - m * m)) if n - 1 >= m else 0.0
                p2 = P[n - 2, m] if n - 2 >= m else 0.0
                dp2 = dP[n - 2, m] if n - 2 >= m else 0.0
                P[n, m] = ((2.0 * n - 1.0) * ct * P[n - 1, m] - e * p2) / d
                dP[n, m] = ((2.0 * n - 1.0) * (ct * dP[n - 1, m] - st * P[n - 1, m])
                            - e * dp2) / d
        br = 0.0
        bt = 0.0
        bp = 0.0
        ratio = a / rn
        rr = ratio * ratio
        for n in range(1, nmax + 1):
            rr *= ratio  # (a/r)^(n+2)
            for m in range(n + 1):
                cm = math.cos(m * phi)
                sm = math.sin(m * phi)
                gh = g[n, m] * cm + h[n, m] * sm
                br += rr * (n + 1) * gh * P[n, m]
                bt -= rr * gh * dP[n, m]
                bp += rr * m * (g[n, m] * sm - h[n, m] * cm) * P[n, m] / st
        cp = math.cos(phi)
        sp = math.sin(phi)
        # spherical (r, theta southward, phi eastward) to planet-fixed axes
        out[k, 0] = br * st * cp + bt * ct * cp - bp * sp
        out[k, 1] = br * st * sp + bt * ct * sp + bp * cp
        out[k, 2] = br * ct - bt * st
    return out


def igrf_field(r_fixed: np.ndarray, when: datetime) -> np.ndarray:
    """The full IGRF-14 (degree 13), planet-fixed axes, T.

    The coefficients (``ppigrf``'s file, :func:`igrf_coefficients`) are taken at one
    instant ``when`` for every point (the secular variation, below 150 nT per year, is
    negligible over a run); the field is their spherical-harmonic synthesis, compiled: it
    equals ``ppigrf.igrf_gc`` to 1e-14 and takes about 15 us per point where that takes
    150 us. IGRF's accuracy is about 10 nT at the surface (not counting crustal and external
    fields).

    Parameters
    ----------
    r_fixed : (n, 3) array
        Planet-fixed position, m.
    when : datetime
        UTC instant of the coefficients.
    """
    g, h = igrf_coefficients(when)
    r = np.ascontiguousarray(np.asarray(r_fixed, dtype=float).reshape(-1, 3))
    return _synthesis(r, g, h, IGRF_RADIUS_M).reshape(np.shape(r_fixed)) * 1e-9

"""Small analysis helpers for the simulation tests (independent of the code under test)."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicHermiteSpline

import chainsat


def single_body(I11: float = 100.0, I22: float = 300.0, I33: float = 350.0,
                altitude_km: float = 400.0) -> chainsat.Spacecraft:
    """A one-body spacecraft (no hinges) on a circular Earth orbit."""
    body = chainsat.Body("B0", 100.0, (I11, I22, I33))
    return chainsat.Spacecraft((body,), (), chainsat.Orbit("altitude_km", altitude_km))


def upward_zero_crossings(t: np.ndarray, x: np.ndarray, dx: np.ndarray) -> np.ndarray:
    """Times where x crosses zero upwards, from a cubic Hermite fit of (x, dx) samples."""
    roots = np.asarray(CubicHermiteSpline(t, x, dx).roots(discontinuity=False,
                                                         extrapolate=False))
    out = []
    for k in np.nonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))[0]:
        inside = roots[(roots >= t[k]) & (roots <= t[k + 1])]
        out.append(inside[0] if len(inside) else np.nan)
    return np.array(out)


def period(t: np.ndarray, x: np.ndarray, dx: np.ndarray) -> float:
    """Mean period between the first and last upward zero crossing."""
    z = upward_zero_crossings(t, x, dx)
    return float((z[-1] - z[0]) / (len(z) - 1))

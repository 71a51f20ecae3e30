"""Sidereal time, the sun's position and the planet's shadow against independent values."""

from __future__ import annotations

import math
from datetime import UTC, datetime

import numpy as np
import pytest

from chainsat.environment import (
    AU_M,
    geodetic,
    gmst,
    shadow_conical,
    shadow_cylindrical,
    sun_position,
)
from chainsat.environment.sun import SUN_RADIUS_M
from chainsat.model import J2000
from chainsat.planets import EARTH


def _t(*args: int) -> float:
    return (datetime(*args, tzinfo=UTC) - J2000).total_seconds()


def test_gmst_at_j2000_and_vallados_example():
    # GMST at J2000.0 is 18h 41m 50.54841s = 280.46061837 deg (the IAU-1982 constant term)
    assert math.degrees(gmst(0.0)) == pytest.approx(280.46061837, abs=1e-8)
    # Vallado, Fundamentals of Astrodynamics, Example 3-5: 1992 Aug 20 12:14 UT1
    assert math.degrees(gmst(_t(1992, 8, 20, 12, 14))) == pytest.approx(152.578787810,
                                                                        abs=1e-6)


def _ra_dec(r):
    return (math.degrees(math.atan2(r[1], r[0])) % 360.0,
            math.degrees(math.asin(r[2] / np.linalg.norm(r))))


@pytest.mark.parametrize("when, ra, dec", [
    ((2024, 3, 20, 3, 6), 0.0, 0.0),           # March equinox (USNO, to the minute)
    ((2024, 6, 20, 20, 51), 90.0, 23.4362),    # June solstice: the obliquity of 2024
    ((2024, 9, 22, 12, 44), 180.0, 0.0),       # September equinox
    ((2024, 12, 21, 9, 21), 270.0, -23.4362),  # December solstice
])
def test_sun_at_the_equinoxes_and_solstices(when, ra, dec):
    r = sun_position(_t(*when))
    got_ra, got_dec = _ra_dec(r)
    assert (got_ra - ra + 180.0) % 360.0 - 180.0 == pytest.approx(0.0, abs=0.012)
    assert got_dec == pytest.approx(dec, abs=0.01)


def test_sun_distance_at_perihelion_and_aphelion():
    # 2024: perihelion Jan 3 00:39 UTC at 0.983307 AU, aphelion Jul 5 05:06 UTC at 1.016725 AU
    assert np.linalg.norm(sun_position(_t(2024, 1, 3, 0, 39))) / AU_M == pytest.approx(
        0.983307, abs=2e-4)
    assert np.linalg.norm(sun_position(_t(2024, 7, 5, 5, 6))) / AU_M == pytest.approx(
        1.016725, abs=2e-4)


R_ORBIT = EARTH.radius + 500e3


def _ring(theta):
    """Points of a circular orbit in the x-y plane, the sun far along +x."""
    return np.stack([R_ORBIT * np.cos(theta), R_ORBIT * np.sin(theta), 0 * theta], axis=-1)


def test_cylindrical_shadow_spans_the_closed_form_half_angle():
    """With the sun in the orbit plane the shadow is centred on the anti-sun point with
    half-angle asin(R_e / r): entry and exit at pi -+ that angle."""
    half = math.asin(EARTH.radius / R_ORBIT)
    sun = np.array([AU_M, 0.0, 0.0])
    eps = 1e-7
    theta = np.array([math.pi - half - eps, math.pi - half + eps, math.pi,
                      math.pi + half - eps, math.pi + half + eps, 0.0])
    lit = shadow_cylindrical(_ring(theta), sun, EARTH.radius)
    assert lit.tolist() == [1.0, 0.0, 0.0, 0.0, 1.0, 1.0]


def test_conical_shadow_umbra_penumbra_and_the_limb():
    """The umbra and penumbra bounds are where the discs' apparent separation c is b - a
    and a + b; with the sun's centre on the planet's limb (c = b) about half the disc is
    covered (a little more, the limb being convex toward the sun's disc)."""
    sun = np.array([AU_M, 0.0, 0.0])
    theta = np.linspace(math.pi - 1.5, math.pi + 1.5, 300001)
    r = _ring(theta)
    lit = shadow_conical(r, sun, EARTH.radius)
    a = np.arcsin(SUN_RADIUS_M / np.linalg.norm(sun - r, axis=-1))
    b = np.arcsin(EARTH.radius / R_ORBIT)
    c = np.arccos(np.clip(-np.sum(r * (sun - r), axis=-1)
                          / (R_ORBIT * np.linalg.norm(sun - r, axis=-1)), -1, 1))
    assert np.all(lit[c <= b - a] == 0.0) and np.all(lit[c >= a + b] == 1.0)
    inside = (c > b - a) & (c < a + b)
    assert np.all((lit[inside] > 0.0) & (lit[inside] < 1.0))
    k = np.argmin(np.abs(c - b))
    assert lit[k] == pytest.approx(0.5, abs=0.01)
    # the penumbra lasts 2 a / n per crossing: its angular width is 2 a along the orbit
    width = theta[inside & (theta < math.pi)]
    assert width[-1] - width[0] == pytest.approx(2.0 * a[k], abs=3e-5)  # grid step 1e-5


def test_geodetic_inverts_the_ellipsoid():
    f = 1.0 / 298.257223563
    e2 = f * (2 - f)
    lat = np.radians([0.0, 30.0, 60.0, 89.9, -45.0])
    h = np.array([0.0, 400e3, 35786e3, 600e3, -100.0])
    lon = np.radians([10.0, -120.0, 45.0, 0.0, 179.0])
    n = EARTH.radius / np.sqrt(1 - e2 * np.sin(lat) ** 2)
    r = np.stack([(n + h) * np.cos(lat) * np.cos(lon), (n + h) * np.cos(lat) * np.sin(lon),
                  (n * (1 - e2) + h) * np.sin(lat)], axis=-1)
    glat, glon, galt = geodetic(r, EARTH.radius, f)
    np.testing.assert_allclose(glat, lat, atol=1e-12)
    np.testing.assert_allclose(glon, lon, atol=1e-12)
    np.testing.assert_allclose(galt, h, atol=1e-4)

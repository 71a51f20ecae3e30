"""The atmosphere and the magnetic field against closed forms and peer models."""

from __future__ import annotations

import math
from datetime import UTC, datetime

import numpy as np
import pytest

from chainsat.environment import (
    corotating_wind,
    dipole_coefficients,
    dipole_field,
    exponential_density,
    igrf_field,
    nrlmsis_density,
)
from chainsat.environment.magnetic import IGRF_RADIUS_M, decimal_year
from chainsat.planets import EARTH


def test_exponential_density_is_continuous_enough_and_falls_with_altitude():
    """Sea level is the standard 1.225 kg/m^3; each band's scale height links it to the next
    band's base within the table's own rounding (a few per cent)."""
    assert exponential_density(0.0) == pytest.approx(1.225)
    edges = np.array([25, 30, 40, 50, 100, 150, 200, 300, 400, 500, 600, 800, 1000]) * 1e3
    below = exponential_density(edges - 1e-6)
    above = exponential_density(edges)
    np.testing.assert_allclose(below, above, rtol=0.08)
    h = np.linspace(0.0, 1200e3, 1201)
    assert np.all(np.diff(exponential_density(h)) < 0.0)


def test_nrlmsis_density_follows_solar_activity():
    """At 400 km NRLMSIS brackets the exponential table's mean value between low and high
    solar flux, and its density rises with F10.7."""
    pytest.importorskip("pymsis")
    epoch = datetime(2027, 3, 20, 12, tzinfo=UTC)
    t = np.zeros(1)
    args = (epoch, t, np.zeros(1), np.zeros(1), np.full(1, 400e3))
    low = nrlmsis_density(*args, 70.0, 4.0)[0]
    high = nrlmsis_density(*args, 250.0, 15.0)[0]
    mean = exponential_density(400e3)
    assert low < mean < high
    assert high / low > 5.0  # the thermosphere swells with the sun's activity


def test_corotating_wind_at_the_equator():
    """omega_e x r: 465 m/s eastward at the equator, zero at the pole."""
    w = corotating_wind(np.array([[EARTH.radius, 0.0, 0.0], [0.0, 0.0, 7e6]]),
                        EARTH.rotation_rate)
    np.testing.assert_allclose(w[0], [0.0, EARTH.rotation_rate * EARTH.radius, 0.0])
    assert w[0, 1] == pytest.approx(465.1, abs=0.1)
    np.testing.assert_array_equal(w[1], 0.0)


def test_dipole_field_on_its_axis_and_its_equator():
    """A centred dipole: 2 B0 (a/r)^3 along its axis, B0 (a/r)^3 on its equator, B0 = |g|."""
    g = dipole_coefficients(2027.0) * 1e-9
    b0 = np.linalg.norm(g)
    axis = g / b0
    r = 7000e3
    on_axis = dipole_field(r * axis, 2027.0)
    np.testing.assert_allclose(on_axis, 2 * b0 * (IGRF_RADIUS_M / r) ** 3 * axis, rtol=1e-12)
    across = np.cross(axis, [1.0, 0.0, 0.0])
    across /= np.linalg.norm(across)
    on_equator = dipole_field(r * across, 2027.0)
    np.testing.assert_allclose(on_equator, -b0 * (IGRF_RADIUS_M / r) ** 3 * axis, rtol=1e-12)
    # the dipole points south (g10 < 0): the field at the north pole points down
    assert dipole_field(np.array([0.0, 0.0, r]), 2027.0)[2] < 0.0


def test_dipole_is_igrfs_first_degree():
    """Against ppigrf restricted to degree 1 (its own coefficient file)."""
    ppigrf = pytest.importorskip("ppigrf")
    when = datetime(2027, 3, 20)
    r_km, theta, phi = 6900.0, 50.0, 120.0
    Br, Bt, Bp = (x.item() * 1e-9 for x in ppigrf.igrf_gc(r_km, theta, phi, when,
                                                            max_degree=1))
    th, ph = math.radians(theta), math.radians(phi)
    r = r_km * 1e3 * np.array([math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph),
                               math.cos(th)])
    b = dipole_field(r, decimal_year(when.replace(tzinfo=UTC)))
    e_r = r / np.linalg.norm(r)
    e_t = np.array([math.cos(th) * math.cos(ph), math.cos(th) * math.sin(ph), -math.sin(th)])
    e_p = np.array([-math.sin(ph), math.cos(ph), 0.0])
    np.testing.assert_allclose([b @ e_r, b @ e_t, b @ e_p], [Br, Bt, Bp], rtol=2e-3)


def test_igrf_synthesis_is_ppigrfs_field_everywhere():
    """Random points from LEO to GEO, the poles included, against ppigrf.igrf_gc."""
    ppigrf = pytest.importorskip("ppigrf")
    rng = np.random.default_rng(7)
    u = rng.normal(size=(60, 3))
    u[0], u[1] = (0.0, 0.0, 1.0), (0.0, 0.0, -1.0)
    r = u / np.linalg.norm(u, axis=1)[:, None] * rng.uniform(6.6e6, 4.3e7, (60, 1))
    b = igrf_field(r, datetime(2027, 3, 20, tzinfo=UTC))
    rn = np.linalg.norm(r, axis=1)
    th = np.clip(np.arccos(r[:, 2] / rn), 1e-9, np.pi - 1e-9)
    ph = np.arctan2(r[:, 1], r[:, 0])
    Br, Bt, Bp = (x[0] * 1e-9 for x in ppigrf.igrf_gc(rn / 1e3, np.degrees(th),
                                                        np.degrees(ph), datetime(2027, 3, 20)))
    e_r = r / rn[:, None]
    e_t = np.stack([np.cos(th) * np.cos(ph), np.cos(th) * np.sin(ph), -np.sin(th)], axis=-1)
    e_p = np.stack([-np.sin(ph), np.cos(ph), 0 * ph], axis=-1)
    ref = Br[:, None] * e_r + Bt[:, None] * e_t + Bp[:, None] * e_p
    np.testing.assert_allclose(b, ref, rtol=0, atol=1e-8 * np.max(np.abs(ref)))


def test_igrf_field_matches_ppigrf_in_local_axes():
    """Our planet-fixed IGRF vector, projected on east, north and up at a geocentric point,
    against ppigrf's own geocentric components."""
    ppigrf = pytest.importorskip("ppigrf")
    when = datetime(2027, 3, 20, tzinfo=UTC)
    lat, lon, r = math.radians(-30.0), math.radians(-40.0), 6878e3  # near the SAA
    pos = r * np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon),
                        math.sin(lat)])
    b = igrf_field(pos[None, :], when)[0]
    Br, Bt, Bp = (x.item() * 1e-9 for x in ppigrf.igrf_gc(r / 1e3, 90.0 - math.degrees(lat),
                                                            math.degrees(lon),
                                                            when.replace(tzinfo=None)))
    up = pos / r
    east = np.array([-math.sin(lon), math.cos(lon), 0.0])
    north = np.cross(up, east)
    np.testing.assert_allclose([b @ up, b @ north, b @ east], [Br, -Bt, Bp], rtol=1e-12)
    # the higher degrees fall off as (a/r)^(n+2): in GEO the dipole is IGRF to a few per cent
    geo = pos * (42164e3 / r)
    b_geo = igrf_field(geo[None, :], when)[0]
    d_geo = dipole_field(geo, decimal_year(when))
    assert np.linalg.norm(d_geo - b_geo) < 0.07 * np.linalg.norm(b_geo)
    d = dipole_field(pos, decimal_year(when))
    assert np.linalg.norm(d - b) > 0.3 * np.linalg.norm(b)  # but not in LEO over the SAA

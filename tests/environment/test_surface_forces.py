"""Plate drag, plate solar pressure and the dipole torque against their closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from chainsat.environment import magnetic_torque, plate_drag, plate_solar_pressure

RHO, SPEED, AREA, CD = 3e-12, 7600.0, 2.0, 2.2
Q = 0.5 * RHO * SPEED**2  # dynamic pressure


@pytest.mark.parametrize("incidence_deg", [0.0, 30.0, 60.0, 89.0])
def test_drag_at_known_incidence(incidence_deg):
    """A plate whose normal makes angle a with the velocity: |F| = q C_D A cos a, against v."""
    a = math.radians(incidence_deg)
    n = (math.cos(a), math.sin(a), 0.0)
    f = np.array(plate_drag(RHO, SPEED, 0.0, 0.0, *n, AREA, CD, False))
    np.testing.assert_allclose(f, [-Q * CD * AREA * math.cos(a), 0.0, 0.0], rtol=1e-14,
                               atol=1e-30)


def test_drag_on_the_back_of_a_plate():
    """A one-sided plate facing away from the flow feels nothing; a two-sided one the same
    drag as when facing it."""
    assert plate_drag(RHO, SPEED, 0.0, 0.0, -1.0, 0.0, 0.0, AREA, CD, False) == (0.0, 0.0, 0.0)
    back = plate_drag(RHO, SPEED, 0.0, 0.0, -0.6, 0.8, 0.0, AREA, CD, True)
    front = plate_drag(RHO, SPEED, 0.0, 0.0, 0.6, 0.8, 0.0, AREA, CD, False)
    np.testing.assert_allclose(back, front, rtol=1e-15)
    np.testing.assert_allclose(front[0], -Q * CD * AREA * 0.6, rtol=1e-14)


def test_drag_torque_of_an_offset_plate():
    """Drag at a plate centre offset d along the velocity's normal: torque d x F, |d| F."""
    d = np.array([0.0, 1.5, 0.0])
    f = np.array(plate_drag(RHO, SPEED, 0.0, 0.0, 1.0, 0.0, 0.0, AREA, CD, False))
    np.testing.assert_allclose(np.cross(d, f), [0.0, 0.0, 1.5 * Q * CD * AREA], rtol=1e-14)


P = 4.56e-6


def _srp(s, n, absorbed, specular, diffuse, two_sided=False):
    return np.array(plate_solar_pressure(P, *s, *n, AREA, absorbed, specular, diffuse,
                                         two_sided))


def test_solar_pressure_at_normal_incidence():
    """Facing the sun: absorbed P A, specular 2 P A, diffuse (1 + 2/3) P A, all away from
    the sun (a black plate takes the photons' momentum, a mirror twice that)."""
    s, n = (1.0, 0.0, 0.0), (1.0, 0.0, 0.0)
    np.testing.assert_allclose(_srp(s, n, 1, 0, 0), [-P * AREA, 0, 0], rtol=1e-15)
    np.testing.assert_allclose(_srp(s, n, 0, 1, 0), [-2 * P * AREA, 0, 0], rtol=1e-15)
    np.testing.assert_allclose(_srp(s, n, 0, 0, 1), [-(1 + 2 / 3) * P * AREA, 0, 0],
                               rtol=1e-15)


def test_solar_pressure_at_45_degrees():
    """Sun at 45 deg from the normal: absorbed P A cos45 along -s; specular 2 P A cos^2 45
    along -n; diffuse P A cos45 along -s plus 2/3 P A cos45 along -n."""
    c = math.sqrt(0.5)
    s, n = (c, c, 0.0), (1.0, 0.0, 0.0)
    s_v, n_v = np.array(s), np.array(n)
    np.testing.assert_allclose(_srp(s, n, 1, 0, 0), -P * AREA * c * s_v, rtol=1e-14)
    np.testing.assert_allclose(_srp(s, n, 0, 1, 0), -2 * P * AREA * c * c * n_v, rtol=1e-14,
                               atol=1e-25)
    np.testing.assert_allclose(_srp(s, n, 0, 0, 1),
                               -P * AREA * c * (s_v + 2 / 3 * n_v), rtol=1e-14)
    # a mixture is the weighted sum of its parts
    np.testing.assert_allclose(_srp(s, n, 0.7, 0.2, 0.1),
                               0.7 * _srp(s, n, 1, 0, 0) + 0.2 * _srp(s, n, 0, 1, 0)
                               + 0.1 * _srp(s, n, 0, 0, 1), rtol=1e-14)


def test_solar_pressure_on_the_dark_side():
    s = (1.0, 0.0, 0.0)
    assert _srp(s, (-1.0, 0.0, 0.0), 1, 0, 0).tolist() == [0.0, 0.0, 0.0]
    np.testing.assert_allclose(_srp(s, (-1.0, 0.0, 0.0), 0.7, 0.2, 0.1, True),
                               _srp(s, (1.0, 0.0, 0.0), 0.7, 0.2, 0.1), rtol=1e-15)


def test_dipole_torque_aligned_and_crossed():
    assert magnetic_torque(0.0, 0.0, 0.5, 0.0, 0.0, 3e-5) == (0.0, 0.0, 0.0)
    # m along z, B along x: m x B = 0.5 * 3e-5 along y
    np.testing.assert_allclose(magnetic_torque(0.0, 0.0, 0.5, 3e-5, 0.0, 0.0),
                               (0.0, 1.5e-5, 0.0), rtol=1e-15)

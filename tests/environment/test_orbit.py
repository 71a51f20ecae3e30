"""The orbit in space: Kepler invariants, the J2 node drift, a sun-synchronous orbit, SGP4's
reference vectors, and the orbiting frame's rates against finite differences."""

from __future__ import annotations

import math
from datetime import UTC, datetime
from importlib import resources

import numpy as np
import pytest

from chainsat.environment import (
    j2_secular_rates,
    j2_states,
    kepler_states,
    orbit_states,
    orbiting_frame,
    sgp4_states,
    sun_position,
)
from chainsat.environment.orbit import j2_jerk
from chainsat.errors import ModelError
from chainsat.model import J2000, Orbit
from chainsat.planets import EARTH


def _orbit(**kw) -> Orbit:
    args = {"kind": "altitude_km", "value": 700.0}
    args.update(kw)
    return Orbit(**args)


def _node(r, v):
    h = np.cross(r, v)
    return np.unwrap(np.arctan2(h[:, 0], -h[:, 1]))


def test_kepler_conserves_energy_and_momentum_and_matches_the_orbit_frame():
    orbit = _orbit(eccentricity=0.1, true_anomaly=0.3, inclination=0.9, raan=1.0,
                   arg_perigee=2.0)
    t = np.linspace(0.0, orbit.period, 101)
    r, v = kepler_states(orbit, t)
    mu = EARTH.mu
    energy = 0.5 * np.sum(v * v, -1) - mu / np.linalg.norm(r, axis=-1)
    np.testing.assert_allclose(energy, -mu / (2 * orbit.radius), rtol=1e-12)
    h = np.cross(r, v)
    np.testing.assert_allclose(h, np.broadcast_to(h[0], h.shape), rtol=1e-10, atol=1e-3)
    # the orbit normal is (sin i sin raan, -sin i cos raan, cos i)
    np.testing.assert_allclose(h[0] / np.linalg.norm(h[0]),
                               [math.sin(0.9) * math.sin(1.0), -math.sin(0.9) * math.cos(1.0),
                                math.cos(0.9)], atol=1e-14)
    C, omega, alpha = orbiting_frame(r, v, -mu * r / np.linalg.norm(r, axis=-1)[:, None]**3)
    rates = np.array([orbit.frame(nu) for nu in orbit.true_anomaly_at(t)])
    np.testing.assert_allclose(omega[:, 2], rates[:, 0], rtol=1e-10)
    np.testing.assert_allclose(alpha[:, 2], rates[:, 1], rtol=1e-8, atol=1e-20)
    # no rotation about t1 (round-off only: 1e-16 of the rate)
    assert np.max(np.abs(omega[:, :2])) < 1e-18 and np.max(np.abs(alpha[:, :2])) < 1e-20
    np.testing.assert_allclose(np.einsum("nji,njk->nik", C, C), np.broadcast_to(np.eye(3),
                               C.shape), atol=1e-15)


def test_j2_node_drift_rate():
    """-3/2 n J2 (R/p)^2 cos i from the integrated orbit, fitted over five orbits."""
    orbit = _orbit(inclination=math.radians(51.6), raan=0.5, j2=True)
    t = np.linspace(0.0, 5 * orbit.period, 501)
    r, v = j2_states(orbit, t)
    slope = np.polyfit(t, _node(r, v), 1)[0]
    p = orbit.radius
    expected = -1.5 * orbit.rate * EARTH.j2 * (EARTH.radius / p) ** 2 * math.cos(orbit.inclination)
    assert slope == pytest.approx(expected, rel=0.01)
    assert j2_secular_rates(orbit)[0] == pytest.approx(expected, rel=1e-14)


def test_a_sun_synchronous_node_follows_the_sun():
    """At the inclination where -3/2 n J2 (R/p)^2 cos i is the sun's mean motion the node
    keeps its angle to the sun over days (near 14 May, where the sun's right ascension
    advances at its mean rate)."""
    a = EARTH.radius + 700e3
    n = math.sqrt(EARTH.mu / a**3)
    sun_rate = 2 * math.pi / (365.2422 * 86400.0)
    incl = math.acos(-sun_rate / (1.5 * n * EARTH.j2 * (EARTH.radius / a) ** 2))
    epoch = datetime(2027, 5, 14, tzinfo=UTC)
    orbit = _orbit(inclination=incl, epoch=epoch, j2=True)
    t = np.linspace(0.0, 2.0 * 86400.0, 2001)
    r, v = j2_states(orbit, t)
    node = _node(r, v)
    s = sun_position((epoch - J2000).total_seconds() + t)
    sun_ra = np.unwrap(np.arctan2(s[:, 1], s[:, 0]))
    assert node[-1] - node[0] == pytest.approx(sun_rate * t[-1], rel=0.03)  # about 2 deg
    lag = (node - node[0]) - (sun_ra - sun_ra[0])
    assert np.max(np.abs(lag)) < math.radians(0.1)


def test_frame_rates_are_the_derivatives_of_the_frame():
    """With J2 the frame turns about t1 too: omega from C^T dC/dt and alpha from d omega/dt,
    both by central differences on a fine grid."""
    orbit = _orbit(inclination=math.radians(60.0), raan=0.3, arg_perigee=0.4,
                   eccentricity=0.01, j2=True)
    dt = 0.5
    t = np.arange(0.0, 600.0, dt)
    r, v, a = orbit_states(orbit, t)
    C, omega, alpha = orbiting_frame(r, v, a, j2_jerk(r, v, orbit.planet))
    dC = (C[2:] - C[:-2]) / (2 * dt)
    W = np.einsum("nji,njk->nik", C[1:-1], dC)  # skew(omega) in F_t axes
    omega_fd = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=-1)
    assert np.max(np.abs(omega[:, 0])) > 1e-8  # J2 really turns the plane
    np.testing.assert_allclose(omega_fd, omega[1:-1], atol=2e-12)
    alpha_fd = (omega[2:] - omega[:-2]) / (2 * dt)
    np.testing.assert_allclose(alpha_fd, alpha[1:-1], atol=1e-13)


def _reference(sat_number: str):
    """Satellite ``sat_number``'s TLE and first two reference states from sgp4's own
    verification files (Vallado et al. 2006, 'Revisiting Spacetrack Report #3')."""
    pytest.importorskip("sgp4")
    files = resources.files("sgp4")
    lines = files.joinpath("SGP4-VER.TLE").read_text().splitlines()
    tle = [next(x for x in lines if x.startswith(f"1 {sat_number}")),
           next(x for x in lines if x.startswith(f"2 {sat_number}"))]
    out = files.joinpath("tcppver.out").read_text().splitlines()
    k = out.index(f"{int(sat_number)} xx")
    rows = [np.array(out[k + j].split()[:7], dtype=float) for j in (1, 2)]
    return [x[:69] for x in tle], rows


def test_sgp4_reproduces_its_reference_vectors():
    tle, rows = _reference("00005")
    orbit = Orbit.from_tle(tle)
    t = np.array([row[0] * 60.0 for row in rows])
    r, v = sgp4_states(orbit, t)
    for k, row in enumerate(rows):
        np.testing.assert_allclose(r[k], row[1:4] * 1e3, atol=1e-2)  # 1 cm
        np.testing.assert_allclose(v[k], row[4:7] * 1e3, atol=1e-5)


def test_times_must_run_forward_from_the_epoch():
    with pytest.raises(ModelError, match="non-decreasing"):
        orbit_states(_orbit(), np.array([0.0, 2.0, 1.0]))


def test_a_tle_given_a_later_epoch_starts_the_chain_where_sgp4_does():
    """The Orbit's anomaly at t = 0 is the TLE's mean anomaly advanced to the epoch: the
    argument of latitude of its Kepler state agrees with SGP4's there, to J2's drift over the
    7.2 hours (about a degree)."""
    tle, _ = _reference("00005")
    tle_epoch = Orbit.from_tle(tle).epoch
    orbit = Orbit.from_tle(tle, datetime(2000, 6, 28, 2, 0, tzinfo=UTC))
    # day 179.78495062 of 2000 is 27 June 18:50:19.73 UTC, 7 h 9 min 40.27 s before
    assert (orbit.epoch - tle_epoch).total_seconds() == pytest.approx(25780.27, abs=0.01)
    r_k, v_k = kepler_states(orbit, np.zeros(1))
    r_s, v_s = sgp4_states(orbit, np.zeros(1))

    def latitude_argument(r, v):
        h = np.cross(r, v)
        node = np.cross([0.0, 0.0, 1.0], h)
        u = math.atan2(np.dot(np.cross(node, r), h) / np.linalg.norm(h), np.dot(node, r))
        return math.degrees(u)

    diff = latitude_argument(r_k[0], v_k[0]) - latitude_argument(r_s[0], v_s[0])
    assert abs((diff + 180.0) % 360.0 - 180.0) < 3.0


def test_drag_lowers_a_circular_orbit_by_2_pi_rho_a2_b_per_orbit():
    """Without J2 (a planet with J2 = 0) and with the air at rest, a circular equatorial orbit
    at constant density loses da = -2 pi rho a^2 (C_D A / m) per orbit (first order, from
    da/dt = -rho B sqrt(mu a))."""
    from dataclasses import replace

    from chainsat.environment import exponential_density

    planet = replace(EARTH, j2=0.0)
    orbit = Orbit("altitude_km", 400.0, planet, j2=True)
    ballistic = 0.044  # 2.2 * 10 m^2 / 500 kg
    t = np.linspace(0.0, orbit.period, 201)
    r, v = j2_states(orbit, t, ballistic=ballistic)
    energy = 0.5 * np.sum(v * v, -1) - planet.mu / np.linalg.norm(r, axis=-1)
    a = -planet.mu / (2.0 * energy)
    rho = exponential_density(400e3)
    expected = -2.0 * math.pi * rho * orbit.radius**2 * ballistic
    assert a[-1] - a[0] == pytest.approx(expected, rel=2e-3)  # 47 m
    assert -60.0 < expected < -40.0

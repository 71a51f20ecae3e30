"""The composite mass centre's orbit in space and the orbiting frame F_t.

Positions and velocities are planet-centred inertial (ECI: the planet's equator and the
equinox, J2000-like; precession since J2000, 0.38 deg by 2027, and nutation are not modelled,
and SGP4's TEME frame is taken as this frame). Three orbit models:

- two-body Keplerian motion from the orbit's elements (exact for a point-mass planet);
- two-body + J2, integrated numerically (DOP853, relative tolerance 1e-11) on the requested
  time grid from the osculating elements at t = 0 (the node and perigee then drift at the
  secular rates of :func:`j2_secular_rates`, plus J2's short-period terms), with the drag on
  the composite when an atmosphere is on (the exponential table, a constant C_D A / m);
- SGP4 through the ``sgp4`` package for a TLE (its accuracy is the TLE's: about 1 km at epoch,
  growing by 1-3 km per day).

The orbiting frame F_t: t1 along the local vertical away from the planet (r / |r|), t3 along
the orbit normal (r x v / |r x v|), t2 = t3 x t1 (along the velocity on a circular orbit).
"""

from __future__ import annotations

import bisect
import math
from datetime import timedelta

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import ModelError, require
from ..model import Orbit
from ..planets import Planet
from .atmosphere import EXPONENTIAL_TABLE, corotating_wind, exponential_density
from .earth_rotation import WGS84_FLATTENING


def perifocal_to_inertial(raan: float, inclination: float, arg_perigee: float) -> np.ndarray:
    """The rotation matrix R3(-raan) R1(-i) R3(-arg_perigee): inertial components of
    perifocal (P toward perigee, Q, W the orbit normal) components.

    Parameters
    ----------
    raan, inclination, arg_perigee : float
        rad.

    Returns
    -------
    (3, 3) ndarray
    """
    cO, sO = math.cos(raan), math.sin(raan)
    ci, si = math.cos(inclination), math.sin(inclination)
    cw, sw = math.cos(arg_perigee), math.sin(arg_perigee)
    return np.array([
        [cO * cw - sO * sw * ci, -cO * sw - sO * cw * ci, sO * si],
        [sO * cw + cO * sw * ci, -sO * sw + cO * cw * ci, -cO * si],
        [sw * si, cw * si, ci],
    ])


def kepler_states(orbit: Orbit, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two-body position and velocity of the composite mass centre, ECI, m and m/s.

    Exact for a point-mass planet (Kepler's equation solved to 1e-15 rad).

    Parameters
    ----------
    orbit : Orbit
        Size (semi-major axis), eccentricity, true anomaly at t = 0 and orientation.
    t : (n,) array
        Seconds from the epoch.

    Returns
    -------
    r, v : (n, 3) arrays
    """
    nu = np.asarray(orbit.true_anomaly_at(np.asarray(t, dtype=float)), dtype=float)
    e = orbit.eccentricity
    p = orbit.radius * (1.0 - e * e)
    mu = orbit.planet.mu
    r = p / (1.0 + e * np.cos(nu))
    pf_r = np.stack([r * np.cos(nu), r * np.sin(nu), np.zeros_like(nu)], axis=-1)
    k = math.sqrt(mu / p)
    pf_v = np.stack([-k * np.sin(nu), k * (e + np.cos(nu)), np.zeros_like(nu)], axis=-1)
    R = perifocal_to_inertial(orbit.raan, orbit.inclination, orbit.arg_perigee)
    return pf_r @ R.T, pf_v @ R.T


def gravity_acceleration(r: np.ndarray, planet: Planet, j2: bool = True) -> np.ndarray:
    """Point-mass plus (if ``j2``) J2 gravitational acceleration, m/s^2, ECI (the planet's
    pole along z; Vallado Eq. 8-30 for J2).

    Parameters
    ----------
    r : (..., 3) array
        Position, m.
    planet : Planet
    j2 : bool
        Include the J2 term.

    Returns
    -------
    (..., 3) ndarray
    """
    r = np.asarray(r, dtype=float)
    rn = np.linalg.norm(r, axis=-1, keepdims=True)
    a = -planet.mu * r / rn**3
    if j2:
        a = a + j2_acceleration(r, planet)
    return a


def j2_acceleration(r: np.ndarray, planet: Planet) -> np.ndarray:
    """The J2 part of gravity, m/s^2: -3/2 J2 mu R^2 / r^5 [x (1 - 5 z^2/r^2), y (1 - 5
    z^2/r^2), z (3 - 5 z^2/r^2)] (Vallado Eq. 8-30).

    Parameters
    ----------
    r : (..., 3) array
        ECI position, m.
    planet : Planet

    Returns
    -------
    (..., 3) ndarray
    """
    r = np.asarray(r, dtype=float)
    rn2 = np.sum(r * r, axis=-1, keepdims=True)
    z2 = r[..., 2:3] ** 2 / rn2
    k = -1.5 * planet.j2 * planet.mu * planet.radius**2 / rn2**2.5
    factor = np.concatenate([1.0 - 5.0 * z2, 1.0 - 5.0 * z2, 3.0 - 5.0 * z2], axis=-1)
    return k * r * factor


def j2_secular_rates(orbit: Orbit) -> tuple[float, float, float]:
    """Secular drift rates of node, perigee and mean anomaly under J2, rad/s.

    dRAAN/dt = -3/2 n J2 (R/p)^2 cos i; d omega/dt = 3/4 n J2 (R/p)^2 (5 cos^2 i - 1);
    dM/dt - n = 3/4 n J2 (R/p)^2 sqrt(1 - e^2) (3 cos^2 i - 1) (Vallado Eqs. 9-41), first
    order in J2, the orbit's elements taken as mean elements.

    Parameters
    ----------
    orbit : Orbit

    Returns
    -------
    raan_rate, arg_perigee_rate, mean_anomaly_rate_change : float
    """
    n = orbit.rate
    e = orbit.eccentricity
    p = orbit.radius * (1.0 - e * e)
    k = n * orbit.planet.j2 * (orbit.planet.radius / p) ** 2
    ci = math.cos(orbit.inclination)
    return (-1.5 * k * ci, 0.75 * k * (5.0 * ci * ci - 1.0),
            0.75 * k * math.sqrt(1.0 - e * e) * (3.0 * ci * ci - 1.0))


def _altitude(r: float, z: float, radius: float) -> float:
    """Altitude above the WGS-84 ellipsoid to first order in the flattening (the ellipsoid's
    radius R (1 - f sin^2 latitude)): within 30 m of the geodetic altitude in LEO."""
    return r - radius * (1.0 - WGS84_FLATTENING * (z / r) ** 2)


def drag_acceleration(r: np.ndarray, v: np.ndarray, ballistic: float,
                      rotation_rate: float, radius: float) -> np.ndarray:
    """Drag on the composite, m/s^2: -1/2 rho (C_D A / m) |v_rel| v_rel, v_rel = v -
    rotation_rate z x r, rho of the exponential atmosphere (:func:`exponential_density`).

    Parameters
    ----------
    r, v : (..., 3) arrays
        ECI position and velocity.
    ballistic : float
        C_D A / m of the composite, m^2/kg.
    rotation_rate : float
        The atmosphere's rotation rate, rad/s (0: at rest).
    radius : float
        The planet's equatorial radius, m.
    """
    r = np.asarray(r, dtype=float)
    rn = np.linalg.norm(r, axis=-1)
    rho = exponential_density(rn - radius * (1.0 - WGS84_FLATTENING * (r[..., 2] / rn) ** 2))
    v_rel = np.asarray(v, dtype=float) - corotating_wind(r, rotation_rate)
    speed = np.linalg.norm(v_rel, axis=-1)
    return (-0.5 * ballistic * rho * speed)[..., None] * v_rel


def j2_states(orbit: Orbit, t: np.ndarray, rtol: float = 1e-11, ballistic: float = 0.0,
              rotation_rate: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Two-body + J2 (+ drag) position and velocity, ECI, integrated on the grid ``t``.

    The initial state is the Keplerian state of the orbit's elements at t = 0 (osculating
    elements); DOP853 with relative tolerance ``rtol`` and absolute tolerance 1e-6 m (1e-9
    m/s), evaluated at the grid points by the integrator's dense output. With
    ``ballistic`` > 0 the composite also feels drag (:func:`drag_acceleration`: the
    exponential atmosphere, a constant C_D A / m).

    Parameters
    ----------
    orbit : Orbit
    t : (n,) array
        Non-decreasing seconds from the epoch, t[0] >= 0.
    rtol : float
    ballistic : float
        C_D A / m of the composite, m^2/kg (0: no drag).
    rotation_rate : float
        The atmosphere's rotation rate, rad/s (0: at rest in ECI).

    Returns
    -------
    r, v : (n, 3) arrays
    """
    t = np.asarray(t, dtype=float)
    r0, v0 = kepler_states(orbit, np.zeros(1))
    mu, R, J2 = orbit.planet.mu, orbit.planet.radius, orbit.planet.j2
    k = -1.5 * J2 * mu * R * R
    table_h = (EXPONENTIAL_TABLE[:, 0] * 1e3).tolist()
    table = [(h0 * 1e3, rho0, scale * 1e3) for h0, rho0, scale in EXPONENTIAL_TABLE]
    half_b = 0.5 * ballistic
    we = rotation_rate

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        x, yy, z, vx, vy, vz = y
        r2 = x * x + yy * yy + z * z
        r1 = math.sqrt(r2)
        g = -mu / (r2 * r1)
        q = k / (r2 * r2 * r1)
        w = 5.0 * z * z / r2
        ax, ay, az = x * (g + q * (1.0 - w)), yy * (g + q * (1.0 - w)), z * (g + q * (3.0 - w))
        if half_b:
            h = max(_altitude(r1, z, R), 0.0)
            h0, rho0, scale = table[max(bisect.bisect_right(table_h, h) - 1, 0)]
            ux, uy = vx + we * yy, vy - we * x
            f = -half_b * rho0 * math.exp(-(h - h0) / scale) * math.sqrt(ux * ux + uy * uy
                                                                         + vz * vz)
            ax, ay, az = ax + f * ux, ay + f * uy, az + f * vz
        return [vx, vy, vz, ax, ay, az]

    if t.size == 0:
        return np.zeros((0, 3)), np.zeros((0, 3))
    t_end = float(t[-1])
    y0 = np.concatenate([r0[0], v0[0]])
    if t_end == 0.0:
        return np.repeat(r0, t.size, axis=0), np.repeat(v0, t.size, axis=0)
    sol = solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", t_eval=t, rtol=rtol,
                    atol=np.array([1e-6] * 3 + [1e-9] * 3))
    if not sol.success:  # pragma: no cover - the two-body + J2 problem is smooth
        raise RuntimeError(f"the J2 orbit integration failed: {sol.message}")
    return sol.y[:3].T.copy(), sol.y[3:].T.copy()


def sgp4_states(orbit: Orbit, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position and velocity from the orbit's TLE by SGP4 (``sgp4`` package), m and m/s, in
    SGP4's TEME frame (taken as ECI; it differs from J2000 by precession and nutation).

    Parameters
    ----------
    orbit : Orbit
        An orbit built from a TLE; t = 0 is its epoch (the TLE's own unless another was
        given).
    t : (n,) array
        Seconds from the epoch.

    Returns
    -------
    r, v : (n, 3) arrays
    """
    api = require("sgp4.api", "environment", "an orbit from a TLE (SGP4)")
    if orbit.tle is None:
        raise ModelError("orbit.tle", None, "SGP4 needs an orbit given by a TLE")
    sat = api.Satrec.twoline2rv(*orbit.tle, api.WGS72)
    start = orbit.epoch
    jd0, fr0 = api.jday(start.year, start.month, start.day, start.hour, start.minute,
                        start.second + start.microsecond * 1e-6)
    t = np.asarray(t, dtype=float)
    jd = np.full(t.shape, jd0)
    fr = fr0 + t / 86400.0
    err, r, v = sat.sgp4_array(jd, fr)
    bad = np.flatnonzero(err)
    if bad.size:
        when = start + timedelta(seconds=float(t[bad[0]]))
        raise ModelError("orbit.tle", list(orbit.tle),
                         f"SGP4 fails at {when.isoformat()} (error {int(err[bad[0]])}: "
                         f"{api.SGP4_ERRORS[int(err[bad[0]])]})")
    return r * 1e3, v * 1e3


def orbit_states(orbit: Orbit, t: np.ndarray, ballistic: float = 0.0,
                 rotation_rate: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration of the composite mass centre, ECI.

    The model follows the orbit: SGP4 for a TLE, two-body + J2 if ``orbit.j2`` (with drag
    on the composite if ``ballistic`` > 0), two-body otherwise. The acceleration is
    point-mass gravity, plus J2 for the J2 and TLE orbits (for SGP4 an approximation of its
    full force model), plus the drag that was integrated.

    Parameters
    ----------
    orbit : Orbit
    t : (n,) array
        Non-decreasing seconds from the epoch, >= 0.
    ballistic : float
        C_D A / m of the composite, m^2/kg, for the J2 orbit's drag (0: none).
    rotation_rate : float
        The atmosphere's rotation rate for that drag, rad/s.

    Returns
    -------
    r, v, a : (n, 3) arrays, m, m/s, m/s^2
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or not np.all(np.isfinite(t)) or (t.size and (t[0] < 0.0 or np.any(
            np.diff(t) < 0.0))):
        raise ModelError("t", t, "must be finite, non-decreasing seconds from the epoch, >= 0")
    if orbit.tle is not None:
        r, v = sgp4_states(orbit, t)
    elif orbit.j2:
        r, v = j2_states(orbit, t, ballistic=ballistic, rotation_rate=rotation_rate)
    else:
        r, v = kepler_states(orbit, t)
    a = gravity_acceleration(r, orbit.planet, orbit.j2 or orbit.tle is not None)
    if orbit.j2 and orbit.tle is None and ballistic > 0.0:
        a = a + drag_acceleration(r, v, ballistic, rotation_rate, orbit.planet.radius)
    return r, v, a


def j2_jerk(r: np.ndarray, v: np.ndarray, planet: Planet) -> np.ndarray:
    """d/dt of the J2 acceleration along the motion, m/s^3: the directional derivative of
    :func:`j2_acceleration` along ``v`` by a central difference over 1 m (relative error
    about 1e-9).

    Parameters
    ----------
    r, v : (n, 3) arrays
        ECI position (m) and velocity (m/s).
    planet : Planet

    Returns
    -------
    (n, 3) ndarray
    """
    r = np.asarray(r, dtype=float)
    v = np.asarray(v, dtype=float)
    speed = np.linalg.norm(v, axis=-1, keepdims=True)
    h = 1.0 / np.where(speed > 0.0, speed, 1.0)  # seconds to move 1 m
    return (j2_acceleration(r + v * h, planet) - j2_acceleration(r - v * h, planet)) / (2.0 * h)


def orbiting_frame(r: np.ndarray, v: np.ndarray, a: np.ndarray,
                   jerk: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The orbiting frame F_t, its angular velocity and its angular acceleration.

    t1 = r/|r|, t3 = h/|h| with h = r x v, t2 = t3 x t1. Its angular velocity, in F_t axes,
    is omega = (|r| a.t3 / |h|, 0, |h|/|r|^2): about t3 at the orbit's angular rate, and about
    t1 when a force out of the orbit plane (J2) turns the plane. Its angular acceleration
    (the derivative of those components, which in the frame's own axes equals the inertial
    one) is alpha3 = (r (a.t2) - 2 |h| (v.t1)) / |r|^3 and alpha1 = d(|r| a_n / |h|)/dt with
    d a_n/dt = jerk.t3 - omega1 (a.t2) (orbit-plane rotation of t3).

    Parameters
    ----------
    r, v, a : (n, 3) arrays
        Position, velocity and acceleration, ECI.
    jerk : (n, 3) array, optional
        da/dt along the motion of the out-of-plane (non-central) part of the acceleration;
        None: zero.

    Returns
    -------
    C : (n, 3, 3) array
        Columns t1, t2, t3 in ECI: ECI components = C @ F_t components.
    omega, alpha : (n, 3) arrays
        rad/s and rad/s^2, F_t axes.
    """
    r = np.asarray(r, dtype=float)
    v = np.asarray(v, dtype=float)
    a = np.asarray(a, dtype=float)
    rn = np.linalg.norm(r, axis=-1)
    h_vec = np.cross(r, v)
    h = np.linalg.norm(h_vec, axis=-1)
    t1 = r / rn[:, None]
    t3 = h_vec / h[:, None]
    t2 = np.cross(t3, t1)
    C = np.stack([t1, t2, t3], axis=-1)
    a2, an = np.sum(a * t2, axis=-1), np.sum(a * t3, axis=-1)
    rdot = np.sum(v * t1, axis=-1)
    hdot = rn * a2
    w1 = rn * an / h
    w3 = h / rn**2
    dan = -w1 * a2 if jerk is None else np.sum(np.asarray(jerk) * t3, axis=-1) - w1 * a2
    al1 = (rdot * an + rn * dan) / h - rn * an * hdot / h**2
    al3 = (hdot * rn - 2.0 * h * rdot) / rn**3
    zero = np.zeros_like(rn)
    return C, np.stack([w1, zero, w3], axis=-1), np.stack([al1, zero, al3], axis=-1)

"""Planet constants: the one place where gravitational parameters and radii live."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Planet:
    """A planet: spherical for gravity gradient, oblate (J2) for the orbit when asked.

    Parameters
    ----------
    name : str
        Identifier used in model files.
    mu : float
        Gravitational parameter GM, m^3/s^2.
    radius : float
        Mean equatorial radius, m.
    rotation_rate : float
        Sidereal rotation rate, rad/s (the co-rotating atmosphere turns with it).
    j2 : float
        Second zonal harmonic J2 (unnormalised), for the orbit's node and perigee drift.
    """

    name: str
    mu: float
    radius: float
    rotation_rate: float = 0.0
    j2: float = 0.0


# IERS 2010 / WGS-84 values (Earth: EGM2008 J2, IERS rotation rate); Moon and Mars from
# Vallado, Fundamentals of Astrodynamics (4th ed.), Table D-3 and D-4.
EARTH = Planet("earth", mu=3.986004418e14, radius=6378137.0, rotation_rate=7.292115e-5,
               j2=1.08262668e-3)
MOON = Planet("moon", mu=4.9048695e12, radius=1737400.0, rotation_rate=2.6616995e-6,
              j2=2.027e-4)
MARS = Planet("mars", mu=4.282837e13, radius=3396200.0, rotation_rate=7.0882181e-5,
              j2=1.9555e-3)

PLANETS: dict[str, Planet] = {p.name: p for p in (EARTH, MOON, MARS)}

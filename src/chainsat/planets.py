"""Planet constants: the one place where gravitational parameters and radii live."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Planet:
    """A spherical planet.

    Parameters
    ----------
    name : str
        Identifier used in model files.
    mu : float
        Gravitational parameter GM, m^3/s^2.
    radius : float
        Mean equatorial radius, m.
    """

    name: str
    mu: float
    radius: float


# IERS 2010 / WGS-84 values.
EARTH = Planet("earth", mu=3.986004418e14, radius=6378137.0)
MOON = Planet("moon", mu=4.9048695e12, radius=1737400.0)
MARS = Planet("mars", mu=4.282837e13, radius=3396200.0)

PLANETS: dict[str, Planet] = {p.name: p for p in (EARTH, MOON, MARS)}

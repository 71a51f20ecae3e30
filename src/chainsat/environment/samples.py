"""Everything the environmental loads need along the orbit, sampled on a time grid, in the
orbiting frame's axes."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from typing import TYPE_CHECKING

import numpy as np
from scipy.interpolate import CubicSpline

from ..model import Spacecraft
from .atmosphere import corotating_wind, exponential_density, nrlmsis_density
from .earth_rotation import geodetic, gmst, rotation_z
from .magnetic import decimal_year, dipole_field, igrf_field
from .orbit import j2_jerk, orbit_states, orbiting_frame
from .sun import shadow_conical, shadow_cylindrical, solar_pressure, sun_position

if TYPE_CHECKING:
    import pandas as pd
    import xarray as xr
    from matplotlib.axes import Axes


def _readonly(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.flags.writeable = False


@dataclass(frozen=True, repr=False, eq=False)
class EnvironmentSamples:
    """The environment of the composite mass centre at times ``t``; vectors in F_t axes.

    F_t is the orbiting frame (t1 local vertical away from the planet, t2 along track, t3 the
    orbit normal) of the true position and velocity. Arrays are read-only; models switched
    off give zeros (density, field, solar pressure).

    Attributes
    ----------
    t : (n,) seconds from the epoch.
    position, velocity : (n, 3) planet-centred inertial (ECI) position (m) and velocity (m/s)
        of the composite mass centre.
    frame : (n, 3, 3) columns t1, t2, t3 in ECI (ECI components = frame @ F_t components).
    omega, alpha : (n, 3) angular velocity (rad/s) and acceleration (rad/s^2) of F_t in F_t
        axes; (0, 0, Omega) and zero on a circular Keplerian orbit.
    mu_over_r3 : (n,) the gravity-gradient coefficient mu / |r|^3, 1/s^2.
    latitude, longitude, altitude : (n,) geodetic (WGS-84) rad, rad, m; the longitude is NaN
        without an epoch.
    sun : (n, 3) unit vector from the composite mass centre toward the sun, F_t (NaN without
        an epoch).
    sun_distance : (n,) m from the composite mass centre to the sun (NaN without an epoch).
    illumination : (n,) 0 (umbra) .. 1 (full sun), the model's shadow (NaN without an epoch).
    solar_pressure : (n,) N/m^2 on a black plate facing the sun: 4.56e-6 (1 AU / d)^2 times
        the illumination; zero unless ``environment.solar_pressure``.
    density : (n,) kg/m^3, zero without an atmosphere.
    wind : (n, 3) velocity of the atmosphere relative to the composite mass centre, m/s, F_t
        (v_atm - v: a plate moving at u relative to the mass centre meets the air at
        u - wind).
    magnetic_field : (n, 3) T, F_t; zero without a field.
    """

    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    frame: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray
    mu_over_r3: np.ndarray
    latitude: np.ndarray
    longitude: np.ndarray
    altitude: np.ndarray
    sun: np.ndarray
    sun_distance: np.ndarray
    illumination: np.ndarray
    solar_pressure: np.ndarray
    density: np.ndarray
    wind: np.ndarray
    magnetic_field: np.ndarray

    def __post_init__(self) -> None:
        _readonly(*(getattr(self, name) for name in self.__dataclass_fields__))

    def __len__(self) -> int:
        return int(self.t.size)

    def __repr__(self) -> str:
        n = len(self)
        span = f"{self.t[0]:g}..{self.t[-1]:g} s" if n else "empty"
        lit = np.nanmean(self.illumination) if n and np.any(np.isfinite(self.illumination)) \
            else float("nan")
        return (f"EnvironmentSamples({n} times, {span}; altitude "
                f"{np.min(self.altitude, initial=np.inf) / 1e3:.1f}.."
                f"{np.max(self.altitude, initial=-np.inf) / 1e3:.1f} km, sunlit {lit:.0%}, "
                f"density max {np.max(self.density, initial=0.0):.3g} kg/m^3, |B| max "
                f"{np.max(np.linalg.norm(self.magnetic_field, axis=-1), initial=0.0):.3g} T)")

    _SCALARS = ("mu_over_r3", "latitude", "longitude", "altitude", "sun_distance",
                "illumination", "solar_pressure", "density")
    _VECTORS = ("position", "velocity", "omega", "alpha", "sun", "wind", "magnetic_field")

    def to_pandas(self) -> pd.DataFrame:
        """One row per time ``t`` (s); scalars as columns, vectors as ``name_1..name_3``
        (the frame matrix is left out; see :meth:`to_xarray`)."""
        import pandas as pd

        columns = {name: getattr(self, name) for name in self._SCALARS}
        for name in self._VECTORS:
            for k in range(3):
                columns[f"{name}_{k + 1}"] = getattr(self, name)[:, k]
        return pd.DataFrame(columns, index=pd.Index(self.t, name="t"))

    def plot(self, ax: Axes | None = None) -> Axes:
        """Illumination, density and field strength over time, each scaled to its largest
        value (the shape of the orbit's environment at a glance)."""
        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots(figsize=(7, 3))
        for values, label in ((self.illumination, "illumination"),
                              (self.density, "density"),
                              (np.linalg.norm(self.magnetic_field, axis=-1), "|B|")):
            top = np.nanmax(values, initial=0.0) if np.any(np.isfinite(values)) else 0.0
            if top > 0.0:
                ax.plot(self.t, values / top, label=f"{label} / {top:.3g}")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("scaled to its maximum (1)")
        ax.legend(fontsize="small")
        return ax

    def _repr_html_(self) -> str:
        from .. import display as d

        def span(values: np.ndarray, spec: str = ".4g") -> tuple[str, str]:
            if not values.size or not np.any(np.isfinite(values)):
                return "\u2014", "\u2014"
            return d.number(float(np.nanmin(values)), spec), d.number(float(np.nanmax(values)),
                                                                       spec)

        rows = [(name, unit, *span(values)) for name, unit, values in (
            ("altitude", "km", self.altitude / 1e3),
            ("illumination", "1", self.illumination),
            ("solar pressure", "N/m^2", self.solar_pressure),
            ("density", "kg/m^3", self.density),
            ("|wind|", "m/s", np.linalg.norm(self.wind, axis=-1)),
            ("|B|", "T", np.linalg.norm(self.magnetic_field, axis=-1)),
            ("omega_1 (F_t about t1)", "rad/s", self.omega[:, 0]),
            ("omega_3 (F_t about t3)", "rad/s", self.omega[:, 2]))]
        return d.block("EnvironmentSamples", d.text(repr(self)),
                       d.table(["quantity", "unit", "min", "max"], rows),
                       d.figure(lambda ax: self.plot(ax=ax), size=(5.0, 2.4)))

    def to_xarray(self) -> xr.Dataset:
        """The samples as an :class:`xarray.Dataset` (SI units in ``attrs``), time ``t``."""
        import xarray as xr

        units = {"position": "m", "velocity": "m s-1", "omega": "rad s-1",
                 "alpha": "rad s-2", "mu_over_r3": "s-2", "latitude": "rad",
                 "longitude": "rad", "altitude": "m", "sun": "1", "sun_distance": "m",
                 "illumination": "1", "solar_pressure": "N m-2", "density": "kg m-3",
                 "wind": "m s-1", "magnetic_field": "T"}
        data = {}
        for name, unit in units.items():
            value = getattr(self, name)
            dims = ("t",) if value.ndim == 1 else ("t", "axis")
            data[name] = xr.Variable(dims, value, {"units": unit})
        data["frame"] = xr.Variable(("t", "axis", "column"), self.frame, {"units": "1"})
        return xr.Dataset(data, coords={"t": ("t", self.t, {"units": "s"}),
                                        "axis": ["1", "2", "3"]})


def _to_frame(frame: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """F_t components of ECI ``vectors``: frame^T @ v."""
    return np.einsum("nji,nj->ni", frame, vectors)


#: NRLMSIS is evaluated at most this often (s) along a finer grid, and its log density
#: interpolated by a cubic spline in between: over ten orbits at 500 km on a 5 s grid, 1e-5
#: relative error (99th percentile), 2e-3 at most where NRLMSIS itself steps by that much at
#: UTC midnight (its day of year changes), for a twelfth of the cost.
NRLMSIS_STEP_S = 60.0


def _nrlmsis_on(t: np.ndarray, epoch: datetime, latitude: np.ndarray, longitude: np.ndarray,
                altitude: np.ndarray, f107: float, ap: float) -> np.ndarray:
    """NRLMSIS density on the grid ``t``, evaluated every NRLMSIS_STEP_S or so."""
    nodes = [0] if t.size else []
    for k in range(1, t.size):
        if t[k] - t[nodes[-1]] >= NRLMSIS_STEP_S:
            nodes.append(k)
    if t.size and nodes[-1] != t.size - 1:
        nodes.append(t.size - 1)
    if len(nodes) < 4 or len(nodes) == t.size or np.any(np.diff(t[nodes]) <= 0.0):
        return nrlmsis_density(epoch, t, latitude, longitude, altitude, f107, ap)
    idx = np.array(nodes)
    rho = nrlmsis_density(epoch, t[idx], latitude[idx], longitude[idx], altitude[idx], f107,
                          ap)
    return np.exp(CubicSpline(t[idx], np.log(rho))(t))


def ballistic_coefficient(sc: Spacecraft) -> float:
    """C_D A / m of the composite, m^2/kg, in its reference attitude (every body frame along
    F_t, the flow along -t2): sum over the plates of C_D A max(0, n . t2) (two-sided:
    |n . t2|), over the total mass. The J2 orbit's drag uses it."""
    total = 0.0
    for p in sc.surfaces:
        facing = abs(p.normal[1]) if p.two_sided else max(p.normal[1], 0.0)
        total += p.drag_coefficient * p.area * facing
    return total / sc.total_mass


def environment_samples(sc: Spacecraft, t: np.ndarray) -> EnvironmentSamples:
    """Sample the orbit, the sun, the shadow, the atmosphere and the field along ``t``.

    The orbit follows ``sc.orbit`` (Keplerian, two-body + J2 integrated on ``t`` with the
    composite's drag (:func:`ballistic_coefficient`) when an atmosphere is on, or SGP4);
    the sun (Astronomical Almanac, ~0.01 deg), the shadow (``environment.shadow``), the
    density (``environment.atmosphere``), the co-rotating wind (if
    ``environment.atmosphere_rotates``) and the field (``environment.magnetic_field``) are
    evaluated at the composite mass centre. See ``docs/environment.md``.

    Parameters
    ----------
    sc : Spacecraft
    t : (n,) array
        Non-decreasing seconds from the orbit's epoch, >= 0.

    Returns
    -------
    EnvironmentSamples
    """
    orbit, env = sc.orbit, sc.environment
    planet = orbit.planet
    t = np.array(t, dtype=float).reshape(-1)
    drag = orbit.j2 and env.atmosphere != "none"
    r, v, a = orbit_states(orbit, t, ballistic_coefficient(sc) if drag else 0.0,
                           planet.rotation_rate if env.atmosphere_rotates else 0.0)
    jerk = j2_jerk(r, v, planet) if (orbit.j2 or orbit.tle is not None) else None
    frame, omega, alpha = orbiting_frame(r, v, a, jerk)
    rn = np.linalg.norm(r, axis=-1)
    n = t.size
    nan = np.full(n, np.nan)
    zeros3 = np.zeros((n, 3))

    has_epoch = orbit.epoch is not None
    if has_epoch:
        t_j2000 = orbit.epoch_j2000_s + t
        to_fixed = rotation_z(gmst(t_j2000))
        r_fixed = np.einsum("nij,nj->ni", to_fixed, r)
    else:
        r_fixed = r  # latitude and altitude do not depend on the rotation angle
    flattening = 1.0 / 298.257223563 if planet.name == "earth" else 0.0
    latitude, longitude, altitude = geodetic(r_fixed, planet.radius, flattening)
    if not has_epoch:
        longitude = nan.copy()

    if has_epoch:
        s = sun_position(t_j2000) - r
        sun_distance = np.linalg.norm(s, axis=-1)
        sun = _to_frame(frame, s / sun_distance[:, None])
        shadow = shadow_conical if env.shadow == "conical" else shadow_cylindrical
        illumination = shadow(r, s + r, planet.radius)
    else:
        sun, sun_distance, illumination = np.full((n, 3), np.nan), nan.copy(), nan.copy()
    pressure = (solar_pressure(sun_distance) * illumination if env.solar_pressure
                else np.zeros(n))

    if env.atmosphere == "exponential":
        density = exponential_density(altitude)
    elif env.atmosphere == "nrlmsis":
        density = _nrlmsis_on(t, orbit.epoch, latitude, longitude, altitude, env.f107, env.ap)
    else:
        density = np.zeros(n)
    air = corotating_wind(r, planet.rotation_rate) if env.atmosphere_rotates else zeros3
    wind = _to_frame(frame, air - v)

    if env.magnetic_field == "none":
        field = zeros3.copy()
    else:
        if env.magnetic_field == "dipole":
            b_fixed = dipole_field(r_fixed, decimal_year(orbit.epoch))
        else:
            b_fixed = igrf_field(r_fixed, orbit.epoch)
        field = _to_frame(frame, np.einsum("nji,nj->ni", to_fixed, b_fixed))

    return EnvironmentSamples(
        t=t, position=r, velocity=v, frame=frame, omega=omega, alpha=alpha,
        mu_over_r3=planet.mu / rn**3, latitude=latitude, longitude=longitude,
        altitude=altitude, sun=sun, sun_distance=sun_distance, illumination=illumination,
        solar_pressure=pressure, density=density, wind=wind, magnetic_field=field)

"""The spacecraft's environment: its orbit in space, the sun and the planet's shadow, the
atmosphere and the magnetic field, and the force laws of plates and dipoles.

Pure functions of arrays in SI units (no I/O); :func:`environment_samples` evaluates all of
them along an orbit for the loads. Conventions, models and accuracies: ``docs/environment.md``.
"""

from __future__ import annotations

from .atmosphere import EXPONENTIAL_TABLE, corotating_wind, exponential_density, nrlmsis_density
from .earth_rotation import fixed_to_inertial, geodetic, gmst, inertial_to_fixed
from .magnetic import IGRF_DIPOLE, dipole_coefficients, dipole_field, igrf_field
from .orbit import (
    drag_acceleration,
    gravity_acceleration,
    j2_acceleration,
    j2_secular_rates,
    j2_states,
    kepler_states,
    orbit_states,
    orbiting_frame,
    sgp4_states,
)
from .samples import EnvironmentSamples, ballistic_coefficient, environment_samples
from .sun import (
    AU_M,
    SOLAR_PRESSURE_1AU,
    shadow_conical,
    shadow_cylindrical,
    solar_pressure,
    sun_position,
)
from .surface_forces import magnetic_torque, plate_drag, plate_solar_pressure

__all__ = [
    "AU_M", "EXPONENTIAL_TABLE", "IGRF_DIPOLE", "SOLAR_PRESSURE_1AU", "EnvironmentSamples",
    "ballistic_coefficient", "corotating_wind", "dipole_coefficients", "dipole_field",
    "drag_acceleration", "environment_samples",
    "exponential_density", "fixed_to_inertial", "geodetic", "gmst", "gravity_acceleration",
    "igrf_field", "inertial_to_fixed", "j2_acceleration", "j2_secular_rates", "j2_states",
    "kepler_states", "magnetic_torque", "nrlmsis_density", "orbit_states", "orbiting_frame",
    "plate_drag", "plate_solar_pressure", "sgp4_states", "shadow_conical",
    "shadow_cylindrical", "solar_pressure", "sun_position",
]

"""environment_samples: a circular equatorial orbit where every quantity has a closed form."""

from __future__ import annotations

import math
from datetime import UTC, datetime

import numpy as np
import pytest

from chainsat.environment import environment_samples
from chainsat.model import Body, Environment, Orbit, Spacecraft, Surface
from chainsat.planets import EARTH

# the 2024 March equinox (03:06 UTC): the sun on the equator, in an equatorial orbit's plane
EQUINOX = datetime(2024, 3, 20, 3, 6, tzinfo=UTC)


def _sc(environment: Environment, **orbit) -> Spacecraft:
    kw = {"kind": "altitude_km", "value": 500.0, "epoch": EQUINOX}
    kw.update(orbit)
    hub = Body("hub", 100.0, (10.0, 10.0, 10.0), residual_dipole=(0.0, 0.0, 1.0))
    return Spacecraft((hub,), (), Orbit(**kw), environment=environment,
                      surfaces=(Surface("hub", 1.0, (1.0, 0.0, 0.0)),))


def test_circular_equatorial_orbit_in_closed_form():
    env = Environment(atmosphere="exponential", solar_pressure=True, shadow="cylindrical",
                      magnetic_field="dipole")
    sc = _sc(env)
    n, r = sc.orbit.rate, sc.orbit.radius
    t = np.linspace(0.0, sc.orbit.period, 3601)[:-1]
    s = environment_samples(sc, t)
    np.testing.assert_allclose(s.omega, np.broadcast_to([0.0, 0.0, n], s.omega.shape),
                               atol=1e-18)
    np.testing.assert_allclose(s.alpha, 0.0, atol=1e-20)
    np.testing.assert_allclose(s.mu_over_r3, n * n, rtol=1e-12)
    # the air turns with the earth: relative to the spacecraft it blows along -t2 at
    # n r - omega_e r (a prograde orbit outruns it)
    np.testing.assert_allclose(s.wind, np.broadcast_to(
        [0.0, -(n - EARTH.rotation_rate) * r, 0.0], s.wind.shape), atol=1e-8)
    np.testing.assert_allclose(s.altitude, 500e3, atol=1e-6)
    # the sun in the orbit plane: shadowed for the fraction asin(R/r)/pi of the orbit
    assert np.mean(s.illumination == 0.0) == pytest.approx(
        math.asin(EARTH.radius / r) / math.pi, abs=2e-3)
    # in the plane to the sun's accuracy (0.01 deg) and its northward motion (0.39 deg/day)
    assert np.all(np.abs(s.sun[:, 2]) < np.radians(0.01 + 0.395 * t / 86400.0))
    np.testing.assert_allclose(np.linalg.norm(s.sun, axis=-1), 1.0, rtol=1e-14)
    lit = s.illumination == 1.0
    np.testing.assert_allclose(s.solar_pressure[lit], 4.56e-6 / 0.996**2, rtol=2e-3)
    assert np.all(s.solar_pressure[~lit] == 0.0)
    # at t = 0 the spacecraft is on the x axis; the sun is along +x, so t1 points at it
    assert s.sun[0, 0] == pytest.approx(1.0, abs=1e-6)
    # the dipole's field at the equator runs roughly northward: along the orbit normal t3
    assert np.all(s.magnetic_field[:, 2] > 0.9 * np.linalg.norm(s.magnetic_field, axis=-1))
    assert "3600 times" in repr(s)
    ds = s.to_xarray()
    assert ds["density"].attrs["units"] == "kg m-3" and ds.sizes["t"] == 3600


def test_switched_off_models_give_zeros_and_no_epoch_nans():
    sc = _sc(Environment(), epoch=None)
    s = environment_samples(sc, np.array([0.0, 10.0]))
    assert np.all(s.density == 0.0) and np.all(s.magnetic_field == 0.0)
    assert np.all(s.solar_pressure == 0.0)
    assert np.all(np.isnan(s.sun)) and np.all(np.isnan(s.illumination))
    assert np.all(np.isnan(s.longitude)) and np.all(np.isfinite(s.latitude))
    with pytest.raises(ValueError, match="read-only"):
        s.density[0] = 1.0


def test_nrlmsis_and_igrf_run_through_the_samples():
    pytest.importorskip("pymsis")
    pytest.importorskip("ppigrf")
    env = Environment(atmosphere="nrlmsis", magnetic_field="igrf", solar_pressure=True)
    sc = _sc(env, inclination=math.radians(51.6), j2=True)
    s = environment_samples(sc, np.linspace(0.0, 600.0, 7))
    assert np.all((s.density > 1e-13) & (s.density < 1e-11))
    # on a fine grid NRLMSIS runs every minute and is interpolated in between
    from chainsat.environment import nrlmsis_density

    t = np.arange(0.0, 1200.0, 5.0)
    fine = environment_samples(sc, t)
    direct = nrlmsis_density(sc.orbit.epoch, t, fine.latitude, fine.longitude, fine.altitude,
                             env.f107, env.ap)
    np.testing.assert_allclose(fine.density, direct, rtol=1e-4)
    b = np.linalg.norm(s.magnetic_field, axis=-1)
    assert np.all((b > 1.5e-5) & (b < 6e-5))  # LEO field strengths, 15-60 microtesla


def test_ballistic_coefficient_counts_the_area_facing_the_flow():
    from chainsat.environment import ballistic_coefficient

    hub = Body("hub", 100.0, (10.0, 10.0, 10.0))
    c = math.sqrt(0.5)
    plates = (Surface("hub", 2.0, (0.0, 1.0, 0.0)),                     # faces the flow
              Surface("hub", 2.0, (0.0, -1.0, 0.0)),                    # its back: nothing
              Surface("hub", 4.0, (c, -c, 0.0), two_sided=True),        # both faces: cos 45
              Surface("hub", 9.0, (1.0, 0.0, 0.0), drag_coefficient=3.0))  # edge-on
    sc = Spacecraft((hub,), (), Orbit("altitude_km", 400.0), surfaces=plates)
    assert ballistic_coefficient(sc) == pytest.approx(2.2 * (2.0 + 4.0 * c) / 100.0,
                                                      rel=1e-14)


def test_samples_table_plot_and_notebook_view():
    sc = _sc(Environment(atmosphere="exponential", magnetic_field="dipole",
                         solar_pressure=True))
    s = environment_samples(sc, np.linspace(0.0, sc.orbit.period, 50))
    df = s.to_pandas()
    assert df.shape == (50, 8 + 7 * 3) and df.index.name == "t"
    np.testing.assert_array_equal(df["wind_2"].to_numpy(), s.wind[:, 1])
    html = s._repr_html_()
    assert "EnvironmentSamples" in html and "kg/m^3" in html and "<img" in html
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ax = s.plot()
    assert len(ax.get_lines()) == 3
    plt.close(ax.figure)

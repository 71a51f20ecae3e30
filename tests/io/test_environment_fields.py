"""The environment's fields in the model file: orbit orientation, epoch, TLE, [environment],
[[surface]] plates and residual dipoles; exact round trips and one-line errors."""

from __future__ import annotations

import math
from datetime import UTC, datetime

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import chainsat.model as model
from chainsat.errors import ModelError
from chainsat.io.model_file import dumps, loads

BASE = """
name = "sat"
[orbit]
altitude_km = 500.0
{orbit}
{environment}
[[body]]
name = "hub"
mass_kg = 100.0
inertia_kg_m2 = [10.0, 20.0, 25.0]
l_m = [1.0, 0.0, 0.0]
{dipole}
[[body]]
name = "wing_up"
mass_kg = 5.0
inertia_kg_m2 = [1.0, 2.0, 2.5]
c_m = [0.5, 0.0, 0.0]
[[hinge]]
{surface}
"""

ORBIT = """inclination_deg = 97.4
raan_deg = 30.0
arg_perigee_deg = 10.0
epoch = "2027-03-20T12:00:00Z"
j2 = true"""

ENVIRONMENT = """[environment]
atmosphere = "exponential"
f107 = 120.0
ap = 4.0
atmosphere_rotates = false
solar_pressure = true
shadow = "cylindrical"
magnetic_field = "dipole"
"""

SURFACE = """[[surface]]
body = "wing_up"
area_m2 = 12.0
normal = [0.0, 1.0, 0.0]
center_m = [3.0, 0.0, 0.0]
two_sided = true
drag_coefficient = 2.2
absorbed = 0.7
specular = 0.2
diffuse = 0.1
"""

# The ISS element set of the python-sgp4 documentation.
TLE = ["1 25544U 98067A   19343.69339541  .00001764  00000-0  38792-4 0  9991",
       "2 25544  51.6439 211.2001 0007417  17.6667  85.6398 15.50103472202482"]


def text(orbit: str = ORBIT, environment: str = ENVIRONMENT, dipole: str =
         "residual_dipole_A_m2 = [0.0, 0.0, 0.5]", surface: str = SURFACE) -> str:
    return BASE.format(orbit=orbit, environment=environment, dipole=dipole, surface=surface)


def test_fields_read_in_si_and_round_trip_exactly():
    sc = loads(text())
    o = sc.orbit
    assert o.inclination == math.radians(97.4)
    assert o.raan == math.radians(30.0) and o.arg_perigee == math.radians(10.0)
    assert o.epoch == datetime(2027, 3, 20, 12, tzinfo=UTC) and o.j2
    # 2027-03-20 12:00 is 9938 days after 2000-01-01 12:00 (27 years, 7 of them leap years)
    assert o.epoch_j2000_s == (27 * 365 + 7 + 31 + 28 + 19) * 86400.0
    env = sc.environment
    assert (env.atmosphere, env.f107, env.ap, env.atmosphere_rotates, env.solar_pressure,
            env.shadow, env.magnetic_field) == ("exponential", 120.0, 4.0, False, True,
                                                "cylindrical", "dipole")
    (s,) = sc.surfaces
    assert (s.body, s.area, s.normal, s.center, s.two_sided) == (
        "wing_up", 12.0, (0.0, 1.0, 0.0), (3.0, 0.0, 0.0), True)
    assert (s.drag_coefficient, s.absorbed, s.specular, s.diffuse) == (2.2, 0.7, 0.2, 0.1)
    assert sc.bodies[0].residual_dipole == (0.0, 0.0, 0.5)
    assert sc.bodies[1].residual_dipole == (0.0, 0.0, 0.0)
    again = loads(dumps(sc))
    assert again == sc
    assert repr(sc).endswith("; environment: exponential atmosphere (at rest), solar pressure "
                             "(cylindrical shadow), dipole field; 1 plates)")
    assert "raan_deg = 30.0\n" in dumps(sc)  # degrees written as given, not 29.999999999999996


def test_absent_means_off_and_old_files_write_nothing_new():
    sc = loads(text(orbit="", environment="", dipole="", surface=""))
    assert sc.environment == model.Environment() and sc.environment.is_off
    assert sc.surfaces == () and sc.orbit.epoch is None and not sc.orbit.j2
    out = dumps(sc)
    for word in ("environment", "surface", "epoch", "j2", "inclination", "dipole"):
        assert word not in out
    assert loads(out) == sc


def test_absorbed_defaults_to_the_light_not_reflected():
    surface = SURFACE.replace("absorbed = 0.7\n", "")
    (s,) = loads(text(surface=surface)).surfaces
    assert s.absorbed == pytest.approx(0.7, abs=1e-15)
    (s,) = loads(text(surface="[[surface]]\nbody = 'hub'\narea_m2 = 1.0\n"
                              "normal = [1.0, 0.0, 0.0]\ncenter_m = [0.0, 0.0, 0.0]\n")).surfaces
    assert (s.absorbed, s.specular, s.diffuse, s.drag_coefficient, s.two_sided) == (
        1.0, 0.0, 0.0, 2.2, False)


def test_epoch_offsets_are_converted_to_utc_and_toml_datetimes_accepted():
    sc = loads(text(orbit='epoch = "2027-03-20T14:00:00+02:00"'))
    assert sc.orbit.epoch == datetime(2027, 3, 20, 12, tzinfo=UTC)
    sc2 = loads(text(orbit="epoch = 2027-03-20T12:00:00Z"))
    assert sc2.orbit.epoch == sc.orbit.epoch
    assert loads(dumps(sc)) == sc


def test_tle_orbit_takes_its_elements_from_the_lines():
    sc = loads(text(orbit="", dipole="", surface="", environment="").replace(
        "altitude_km = 500.0", f"tle = {TLE!r}".replace("'", '"')))
    o = sc.orbit
    assert o.tle == tuple(TLE)
    assert o.inclination == pytest.approx(math.radians(51.6439), abs=1e-15)
    assert o.eccentricity == 0.0007417
    assert o.rate == pytest.approx(15.50103472 * 2 * math.pi / 86400.0, rel=1e-12)
    # day 343.69339541 of 2019: 9 December, 16:38:29.363 UTC
    assert abs((o.epoch - datetime(2019, 12, 9, 16, 38, 29, 363000, tzinfo=UTC))
               .total_seconds()) < 1e-3
    assert loads(dumps(sc)) == sc
    later = loads(dumps(sc).replace("[orbit]\n", '[orbit]\nepoch = "2019-12-10T00:00:00Z"\n'))
    assert later.orbit.epoch == datetime(2019, 12, 10, tzinfo=UTC)
    assert loads(dumps(later)) == later


def _error(doc: str) -> ModelError:
    with pytest.raises(ModelError) as info:
        loads(doc)
    line = str(info.value)
    assert "\n" not in line
    return info.value


@pytest.mark.parametrize("old, new, field, rule", [
    ('body = "wing_up"', 'body = "wing_down"', "surface[0].body", "unknown body"),
    ("normal = [0.0, 1.0, 0.0]", "normal = [0.0, 0.0, 0.0]", "surface[0].normal",
     "nonzero unit"),
    ("normal = [0.0, 1.0, 0.0]", "normal = [0.0, 2.0, 0.0]", "surface[0].normal",
     "unit vector (its norm is 2"),
    ("area_m2 = 12.0", "area_m2 = -1.0", "surface[0].area_m2", "> 0"),
    ("drag_coefficient = 2.2", "drag_coefficient = -2.2", "surface[0].drag_coefficient",
     ">= 0"),
    ("specular = 0.2", "specular = -0.2", "surface[0].specular", ">= 0"),
    ("diffuse = 0.1", "diffuse = 0.2", "surface[0]", "sum to 1.1"),
    ("two_sided = true", "two_sided = 1", "surface[0].two_sided", "true or false"),
    ("area_m2 = 12.0\n", "", "surface[0].area_m2", "missing"),
    ("absorbed = 0.7", "absorptance = 0.7", "surface[0].absorptance", "unknown field"),
    ('epoch = "2027-03-20T12:00:00Z"', 'epoch = "next tuesday"', "orbit.epoch",
     "ISO 8601"),
    ('epoch = "2027-03-20T12:00:00Z"', "epoch = 12.0", "orbit.epoch", "ISO 8601"),
    ("inclination_deg = 97.4", "inclination_deg = 200.0", "orbit.inclination_deg",
     "between 0 and 180"),
    ("j2 = true", 'j2 = "yes"', "orbit.j2", "true or false"),
    ('atmosphere = "exponential"', 'atmosphere = "jacchia"', "environment.atmosphere",
     "one of none, exponential, nrlmsis"),
    ('shadow = "cylindrical"', 'shadow = "round"', "environment.shadow", "one of"),
    ('magnetic_field = "dipole"', 'magnetic_field = "wmm"', "environment.magnetic_field",
     "one of none, dipole, igrf"),
    ("f107 = 120.0", "f107 = -1.0", "environment.f107", "> 0"),
    ("ap = 4.0", "ap = -4.0", "environment.ap", ">= 0"),
    ("solar_pressure = true", "solar_pressure = 1", "environment.solar_pressure",
     "true or false"),
    ("ap = 4.0", "kp = 4.0", "environment.kp", "unknown field"),
    ("residual_dipole_A_m2 = [0.0, 0.0, 0.5]", "residual_dipole_A_m2 = [0.0, 0.5]",
     "body[0].residual_dipole_A_m2 (hub)", "3 numbers"),
    ('epoch = "2027-03-20T12:00:00Z"\n', "", "orbit.epoch",
     "environment.solar_pressure needs"),
])
def test_bad_input_one_line_naming_field_value_rule(old, new, field, rule):
    doc = text()
    assert old in doc
    err = _error(doc.replace(old, new, 1))
    assert err.field == field, str(err)
    assert rule in err.rule, str(err)


def test_orientation_or_size_with_a_tle_is_refused():
    tle = f"tle = {TLE!r}".replace("'", '"')
    for extra, field in (("inclination_deg = 10.0", "orbit.inclination_deg"),
                         ("raan_deg = 10.0", "orbit.raan_deg"),
                         ("altitude_km = 500.0", "orbit.altitude_km"),
                         ("j2 = true", "orbit.j2")):
        doc = text(orbit=f"{tle}\n{extra}", environment="", dipole="", surface="").replace(
            "altitude_km = 500.0\n", "", 1)
        err = _error(doc)
        assert err.field == field and "TLE" in err.rule, str(err)
    bad = [TLE[0], TLE[1][:-1] + "0"]
    err = _error(text(orbit=f"tle = {bad!r}".replace("'", '"'), environment="", dipole="",
                      surface="").replace("altitude_km = 500.0\n", "", 1))
    assert err.field == "orbit.tle[1]" and "checksum" in err.rule


@pytest.mark.parametrize("setting, module", [('atmosphere = "nrlmsis"', "pymsis"),
                                             ('magnetic_field = "igrf"', "ppigrf")])
def test_a_missing_extra_is_named_with_its_pip_install(monkeypatch, setting, module):
    real = model.extra_available
    monkeypatch.setattr(model, "extra_available", lambda name: name != module and real(name))
    err = _error(text(environment=f"[environment]\n{setting}\n"))
    assert err.field.startswith("environment.")
    assert module in err.rule and "pip install 'chainsat[environment]'" in err.rule


def test_the_tle_needs_sgp4(monkeypatch):
    monkeypatch.setattr(model, "extra_available", lambda name: name != "sgp4")
    with pytest.raises(ModelError, match=r"sgp4.*pip install 'chainsat\[environment\]'"):
        model.Orbit.from_tle(TLE)


def test_environment_models_are_the_earths():
    err = _error(text().replace("altitude_km = 500.0", 'altitude_km = 500.0\nplanet = "mars"'))
    assert err.field.startswith("environment.") and "earth" in err.rule


def test_copies_keep_the_environment():
    sc = loads(text())
    assert sc.with_initial(None).surfaces == sc.surfaces
    assert sc.with_orbit(sc.orbit).environment == sc.environment


_angle = st.floats(0.0, 360.0, allow_nan=False)
_fraction = st.floats(0.0, 1.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(incl=st.floats(0.0, 180.0, allow_nan=False), raan=_angle, argp=_angle, nu=_angle,
       micro=st.integers(0, 999_999), spec=_fraction, diff=_fraction,
       normal=st.tuples(*[st.floats(-1.0, 1.0, allow_nan=False)] * 3).filter(
           lambda v: 0.1 < math.sqrt(sum(x * x for x in v))))
def test_random_orientations_epochs_and_plates_round_trip_exactly(incl, raan, argp, nu, micro,
                                                                 spec, diff, normal):
    norm = math.sqrt(sum(x * x for x in normal))
    orbit = model.Orbit("altitude_km", 500.0, inclination=math.radians(incl),
                        raan=math.radians(raan), arg_perigee=math.radians(argp),
                        true_anomaly=math.radians(nu),
                        epoch=datetime(2027, 3, 20, 12, 0, 0, micro, tzinfo=UTC), j2=True)
    plate = model.Surface("hub", 2.5, tuple(x / norm for x in normal), (0.1, 0.2, 0.3),
                          absorbed=max(0.0, 1.0 - spec * 0.5 - diff * 0.5),
                          specular=spec * 0.5, diffuse=diff * 0.5)
    sc = model.Spacecraft((model.Body("hub", 10.0, (1.0, 1.0, 1.0)),), (), orbit,
                          surfaces=(plate,))
    assert loads(dumps(sc)) == sc


def test_the_model_report_lists_the_environment():
    pytest.importorskip("plotly")
    page = loads(text()).to_html()
    for row in ("<td>97.4°, 30°, 10°</td>", "<td>2027-03-20 12:00:00 UTC</td>",
                "<td>two-body + J2</td>", "<td>1, 12 m² in all</td>",
                "<td>residual dipoles</td><td>hub</td>"):
        assert row in page
    assert "epoch (t = 0)" not in loads(text(orbit="", environment="", dipole="",
                                             surface="")).to_html()

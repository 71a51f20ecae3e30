"""[[wheel]] and [[controller]] tables: exact round trip and one-line errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from chainsat.errors import ModelError
from chainsat.io.model_file import dumps, loads

BASE = """
name = "hub3"
[orbit]
altitude_km = 500.0
[[body]]
name = "hub"
mass_kg = 500.0
inertia_kg_m2 = [300.0, 400.0, 500.0]
"""

WHEELS = """
[[wheel]]
body = "hub"
axis = [1.0, 0.0, 0.0]
inertia_kg_m2 = 0.05
max_torque_N_m = 0.1
max_speed_rpm = 6000.0
speed_rpm = 100.0
friction_N_m = 0.001
viscous_N_m_s = 1e-6
[[wheel]]
name = "pitch"
body = "hub"
axis = [0.0, 0.6, 0.8]
inertia_kg_m2 = 0.05
speed_rad_s = 0.1
"""

PD = """
[[controller]]
kind = "attitude_pd"
body = "hub"
target_attitude_deg = [10.0, 0.0, 0.0]
bandwidth_orbits = 0.05
actuators = ["wheel:*"]
sample_s = 0.5
"""


def test_wheels_and_controller_round_trip_exactly():
    sc = loads(BASE + WHEELS + PD)
    assert [w.name for w in sc.wheels] == ["wheel1", "pitch"]
    assert sc.wheels[0].speed == pytest.approx(100.0 * 2 * math.pi / 60.0)
    assert loads(dumps(sc)) == sc
    # Wie's gains from the natural period: Kp = 2 w_n^2 J, Kd = 2 zeta w_n J (J: 300..500)
    wn = 2 * math.pi / (0.05 * sc.orbit.period)
    c = sc.controllers[0]
    assert np.allclose(c.kp, 2 * wn**2 * np.array([300.0, 400.0, 500.0]), rtol=1e-12)
    assert np.allclose(c.kd, 2 * wn / math.sqrt(2) * np.array([300.0, 400.0, 500.0]),
                       rtol=1e-12)
    # pitch 10 deg about t3: q = (cos 5deg, 0, 0, sin 5deg)
    assert np.allclose(c.target_quaternion, [math.cos(math.radians(5)), 0, 0,
                                             math.sin(math.radians(5))], atol=1e-15)


@pytest.mark.parametrize(("edit", "field"), [
    (('body = "hub"\naxis = [1.0', 'body = "arm"\naxis = [1.0'), "wheel[0].body"),
    (("axis = [1.0, 0.0, 0.0]", "axis = [1.0, 1.0, 0.0]"), "wheel[0].axis"),
    (("inertia_kg_m2 = 0.05\nmax", "inertia_kg_m2 = 0.0\nmax"), "wheel[0].inertia_kg_m2"),
    (("max_torque_N_m = 0.1", "max_torque_N_m = -1.0"), "wheel[0].max_torque_N_m"),
    (("speed_rpm = 100.0", "speed_rpm = 7000.0"), "wheel[0].speed_rad_s"),
    (("friction_N_m = 0.001", "friction = 0.001"), "wheel[0].friction"),
    (("friction_N_m = 0.001", "friction_N_m = -0.001"), "wheel[0].friction_N_m"),
    (('"wheel:*"', '"wheel:roll"'), "controller[0].actuators"),
    (("sample_s = 0.5", "sample_s = 0.0"), "controller[0].sample_s"),
    (('kind = "attitude_pd"', 'kind = "lqg"'), "controller[0].kind"),
    (("bandwidth_orbits = 0.05", "kp = 1.0"), "controller[0].kp"),
])
def test_bad_actuator_input_names_the_field(edit, field):
    text = (BASE + WHEELS + PD).replace(*edit)
    with pytest.raises(ModelError) as err:
        loads(text)
    assert err.value.field == field
    assert "\n" not in str(err.value)


def test_python_controller_round_trips_and_needs_a_function():
    text = BASE + WHEELS + """
[[controller]]
kind = "python"
body = "hub"
function = "mypackage.laws:hold"
sample_s = 1.0
"""
    sc = loads(text)
    assert sc.controllers[0].function == "mypackage.laws:hold"
    assert loads(dumps(sc)) == sc
    with pytest.raises(ModelError) as err:
        loads(text.replace('"mypackage.laws:hold"', '"hold"'))
    assert err.value.field == "controller[0].function"

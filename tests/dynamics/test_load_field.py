"""The compiled load field: plates placed from the kinematics, loads handed to the recursion.

References: each plate's centre and normal from the positions and attitudes of the bodies
(:func:`chainsat.dynamics.spatial_model.positions`), its velocity by central differences of
its centre along the state's motion, the force laws evaluated on those in plain Python
(their ``py_func``), and the wrench put through the dynamics interface as forces at the plate
centres.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import chainsat
from chainsat.dynamics import load_field as lf
from chainsat.dynamics import spatial_model as sm
from chainsat.dynamics.system import SpatialDynamics
from chainsat.environment.surface_forces import magnetic_torque, plate_drag, plate_solar_pressure
from chainsat.model import Surface
from tests.strategies import ROOT


@pytest.fixture(scope="module")
def plated():
    sc = chainsat.load(ROOT / "examples" / "two_wing_hub.toml")
    surfaces = (Surface("wing_up", 12.0, (0.0, 1.0, 0.0), (3.0, 0.2, 0.0), True, 2.2, 0.7,
                        0.2, 0.1),
                Surface("hub", 4.0, (0.0, 1.0, 0.0), (0.0, 1.0, 0.0)),
                Surface("hub", 4.0, (1.0, 0.0, 0.0), (1.0, 0.0, 0.3), False, 2.0, 0.5, 0.5,
                        0.0),
                Surface("sensor_boom", 0.5, (0.0, 0.0, 1.0), (0.0, 1.0, 0.0)))
    bodies = list(sc.bodies)
    bodies[0] = replace(bodies[0], residual_dipole=(0.1, -0.2, 0.5))
    return replace(sc, bodies=tuple(bodies), surfaces=surfaces)


def test_plate_loads_follow_the_kinematics_and_the_force_laws(plated):
    dyn = SpatialDynamics(plated)
    model, lay = dyn.spatial_model, dyn.layout
    rng = np.random.default_rng(11)
    y = dyn.initial_state()
    y[lay.nq:] = rng.uniform(-3, 3, lay.nv) * model.omega
    row = np.zeros(lf.NENV)
    sun = rng.normal(size=3)
    row[lf.E_SUN:lf.E_SUN + 3] = sun / np.linalg.norm(sun)
    row[lf.E_P] = 4.56e-6
    row[lf.E_RHO] = 3e-12
    row[lf.E_WIND:lf.E_WIND + 3] = [50.0, -7600.0, 20.0]
    row[lf.E_B:lf.E_B + 3] = [2e-5, -1e-5, 3e-5]
    plates, dipoles = lf.pack_plates(plated), lf.pack_dipoles(plated)
    wrench = lf.wrenches_at(model, y, plates, dipoles, row, np.ones(3))

    ydot = dyn.rhs(0.0, y)
    h = 1e-2
    t3 = np.array([0.0, 0.0, 1.0])
    names = list(plated.body_names)

    def placed(yy):
        C, H, _ = sm.positions(model, yy)
        return C, H

    C, H = placed(y)
    Cp, Hp = placed(y + h * ydot)
    Cm, Hm = placed(y - h * ydot)
    force_b = np.zeros((lay.n, 3))
    couple_b = np.zeros((lay.n, 3))
    for s in plated.surfaces:
        k = names.index(s.body)
        x = H[k] + C[k] @ s.center
        v = ((Hp[k] + Cp[k] @ s.center) - (Hm[k] + Cm[k] @ s.center)) / (2 * h)
        v = v + model.omega * np.cross(t3, x) - row[lf.E_WIND:lf.E_WIND + 3]
        nrm = C[k] @ s.normal
        f = np.array(plate_drag.py_func(row[lf.E_RHO], *v, *nrm, s.area, s.drag_coefficient,
                                        s.two_sided))
        f += np.array(plate_solar_pressure.py_func(row[lf.E_P], *row[lf.E_SUN:lf.E_SUN + 3],
                                                   *nrm, s.area, s.absorbed, s.specular,
                                                   s.diffuse, s.two_sided))
        force_b[k] += C[k].T @ f
        couple_b[k] += np.cross(s.center, C[k].T @ f)
    for k, b in enumerate(plated.bodies):
        couple_b[k] += magnetic_torque.py_func(*b.residual_dipole,
                                               *(C[k].T @ row[lf.E_B:lf.E_B + 3]))
    assert np.max(np.abs(force_b)) > 1e-6  # the check is not vacuous
    np.testing.assert_allclose(wrench[:, 3:6], force_b, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(wrench[:, 0:3], couple_b, rtol=1e-9, atol=1e-15)
    np.testing.assert_array_equal(wrench[:, 6:9], 0.0)

    # each source alone, and the sum is the whole
    parts = [lf.wrenches_at(model, y, plates, dipoles, row, np.eye(3)[i]) for i in range(3)]
    np.testing.assert_allclose(sum(parts), wrench, rtol=1e-12, atol=1e-18)


def test_the_compiled_rhs_with_the_environment_is_the_interface_with_those_forces(plated):
    """rhs_environment_args at time t equals dynamics_of(sc).rhs with the wrench of the
    interpolated environment row as forces and couples (the time state advancing at 1)."""
    dyn = SpatialDynamics(plated)
    model, lay = dyn.spatial_model, dyn.layout
    rng = np.random.default_rng(5)
    y = dyn.initial_state()
    y[lay.nq:] = rng.uniform(-2, 2, lay.nv) * model.omega
    # each column a quadratic in time, which the cubic Hermite (Catmull-Rom) interpolation
    # reproduces exactly
    t0, dt, t = 0.0, 100.0, 230.0
    coef = rng.uniform(-1, 1, (3, lf.NENV))
    scale = np.ones(lf.NENV)
    scale[lf.E_P] = 4.56e-6
    scale[lf.E_RHO] = 1e-12
    scale[lf.E_WIND:lf.E_WIND + 3] = 7600.0
    scale[lf.E_B:lf.E_B + 3] = 4e-5

    def quadratic(tt):
        x = tt / 500.0
        return scale * (coef[0] + coef[1] * x + coef[2] * x * x) + np.where(
            np.arange(lf.NENV) == lf.E_RHO, 2e-12, 0.0)

    table = np.array([quadratic(t0 + i * dt) for i in range(6)])
    row = quadratic(t)
    plates, dipoles = lf.pack_plates(plated), lf.pack_dipoles(plated)
    data = model.create_data(float)
    args = (model.ints, model.props, model.omega, np.zeros((lay.n, 3)), np.zeros(lay.nv - 3),
            data.ws, data.IA, data.tmp, plates, dipoles, table, t0, dt, np.ones(3),
            np.zeros(lf.NENV), np.zeros((lay.n, 9)))
    out = np.zeros(lay.size + 1)
    lf.rhs_environment_args(args, np.append(y, t), out)
    w = lf.wrenches_at(model, y, plates, dipoles, row, np.ones(3))
    expected = dyn.rhs(0.0, y, w[:, 0:3], None, w[:, 3:6], w[:, 6:9])
    np.testing.assert_allclose(out[:-1], expected, rtol=1e-10, atol=1e-20)
    assert out[-1] == 1.0

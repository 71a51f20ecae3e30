"""simulate()'s option objects, and the earlier keywords mapped onto them."""

from __future__ import annotations

import numpy as np
import pytest

import chainsat
from chainsat.errors import ModelError
from chainsat.model import InitialState, SpatialInitialState
from chainsat.simulation import Inputs, OutputTimes, Solver, simulate
from chainsat.simulation.spatial import simulate_spatial


def _same(a, b) -> None:
    """The same run (to round-off: rates given in rad/s are divided by Omega once)."""
    np.testing.assert_array_equal(a.t, b.t)
    np.testing.assert_allclose(a.phi_abs, b.phi_abs, rtol=0, atol=1e-14)
    np.testing.assert_allclose(a.dphi_abs, b.dphi_abs, rtol=0, atol=1e-17)
    np.testing.assert_array_equal(a.body_torque, b.body_torque)
    np.testing.assert_array_equal(a.hinge_torque, b.hinge_torque)


def test_old_keywords_map_onto_the_objects_with_a_deprecation_warning(table1):
    w = table1.orbit.rate
    phi = np.radians([1.0, 2.0, -1.0, 0.5, 3.0])
    rate = np.array([0.01, -0.02, 0.0, 0.03, 0.0])  # d/dtheta
    body = [1e-4, 0.0, 0.0, 0.0, -2e-5]
    with pytest.warns(DeprecationWarning) as record:
        old = simulate(table1, orbits=0.1, phi0=phi, dphi0=rate * w, absolute=True,
                       rate_unit="rad/s", body_torque=body, rtol=1e-9, atol=1e-11,
                       samples_per_orbit=50, backend="scipy", method="RK45")
    message = str(record[0].message)
    for replacement in ("times=OutputTimes", "initial=InitialState", "inputs=Inputs",
                        "solver=Solver", "divide rad/s by sc.orbit.rate"):
        assert replacement in message
    new = simulate(table1, OutputTimes(0.1, 50),
                   initial=InitialState(tuple(phi), tuple(rate), absolute=True),
                   inputs=Inputs(body), solver=Solver("RK45", 1e-9, 1e-11, backend="scipy"))
    _same(old, new)
    for key in ("rtol", "atol", "method", "backend"):
        assert old.settings[key] == new.settings[key]
    # the explicit grid, and the duration as a plain number of orbits
    t = np.linspace(0.0, 0.05 * table1.orbit.period, 7)
    with pytest.warns(DeprecationWarning, match="times=OutputTimes"):
        old = simulate(table1, t_eval=t, progress=False)
    _same(old, simulate(table1, OutputTimes(t=t), progress=False))
    _same(simulate(table1, 0.05), simulate(table1, OutputTimes(orbits=0.05)))


def test_the_objects_check_their_fields_and_refuse_a_double_request(table1):
    with pytest.raises(ModelError) as info:
        Solver(method="RK45", backend="compiled")
    assert info.value.field == "method" and "DOP853 only" in str(info.value)
    with pytest.raises(ModelError) as info:
        Solver(max_steps=0)
    assert info.value.field == "max_steps"
    with pytest.raises(ModelError) as info:
        OutputTimes(t=["a"])
    assert info.value.field == "t"
    assert OutputTimes(t=np.array([1.0, 2.0])) == OutputTimes(t=(1.0, 2.0))  # hashable form
    with pytest.raises(TypeError, match="solver"), pytest.warns(DeprecationWarning):
        simulate(table1, 0.1, solver=Solver(), rtol=1e-9)
    with pytest.raises(TypeError, match="duration twice"), pytest.warns(DeprecationWarning):
        simulate(table1, 0.1, orbits=0.2)
    with pytest.raises(TypeError, match="unexpected keyword argument 'rtoll'"):
        simulate(table1, 0.1, rtoll=1e-9)
    with pytest.raises(ModelError) as info:
        simulate(table1, "ten")
    assert info.value.field == "times"
    with pytest.raises(ModelError) as info:
        simulate(table1, 0.1, initial=np.zeros(5), spatial=False)
    assert info.value.field == "initial"


def test_one_call_for_the_three_dimensional_model(table1):
    """The same options drive the three-dimensional run: identical to simulate_spatial."""
    boom = chainsat.load(chainsat.examples.path("boom_gimbal"))
    times, solver = OutputTimes(0.05, 200), Solver(rtol=1e-9, atol=1e-11)
    ref = simulate_spatial(boom, times, solver, progress=False)
    res = simulate(boom, times, initial=None, solver=solver, progress=False)
    np.testing.assert_array_equal(res.y, ref.y)
    # a state vector or a SpatialInitialState selects the three-dimensional model by itself
    y0 = simulate_spatial(table1, times, solver, progress=False).y[-1]
    by_state = simulate(table1, times, initial=y0, solver=solver, progress=False)
    ref0 = simulate_spatial(table1, times, solver, y0=y0, progress=False)
    np.testing.assert_array_equal(by_state.y, ref0.y)
    n = table1.n_bodies
    tilt = SpatialInitialState(((np.cos(0.01), np.sin(0.01), 0.0, 0.0),) * n,
                               ((0.0, 0.0, 0.0),) * n)
    rolled = simulate(table1, times, initial=tilt, solver=solver, progress=False)
    assert rolled.settings["model"] == "exact-3d"
    np.testing.assert_allclose(rolled.y[0, :4], tilt.quaternion[0], atol=1e-15)
    # torques per body (n, 3) through Inputs
    torque = np.zeros((boom.n_bodies, 3))
    torque[0, 2] = 1e-3
    pushed = simulate(boom, times, inputs=Inputs(body_torque=torque), solver=solver,
                      progress=False)
    ref = simulate_spatial(boom, times, solver, body_torque=torque, progress=False)
    np.testing.assert_array_equal(pushed.y, ref.y)


def test_old_keywords_reach_the_three_dimensional_run():
    boom = chainsat.load(chainsat.examples.path("boom_gimbal"))
    phi = [0.01, 0.0, 0.02]
    with pytest.warns(DeprecationWarning, match="initial=InitialState"):
        old = simulate(boom, orbits=0.05, samples_per_orbit=100, phi0=phi, rtol=1e-9,
                       progress=False)
    new = simulate(boom, OutputTimes(0.05, 100), initial=InitialState(tuple(phi), (0.0,) * 3),
                   solver=Solver(rtol=1e-9), progress=False)
    np.testing.assert_array_equal(old.y, new.y)
    # the start is the planar state mapped into the layout: B0 pitched by phi[0] about t3
    q0 = new.y[0, :4]
    np.testing.assert_allclose(q0, [np.cos(0.005), 0.0, 0.0, np.sin(0.005)], atol=1e-15)

"""The hot Python entry ``SpatialModel.rhs(y, data)`` of the three-dimensional chain.

It runs the same kernel as the ten-argument ``articulated.rhs`` through an address table, so
its output must be that call's bit for bit, and agree with the second route (Kane,
``dynamics/spatial.py``) to round-off, on random chains, trees, states and torques.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from chainsat.dynamics import articulated as ab
from chainsat.dynamics import spatial
from chainsat.dynamics import spatial_model as sm
from chainsat.model import Body, Hinge, Orbit, Spacecraft
from tests.dynamics.spatial_strategies import rest_state, spatial_chains, states, torques


def _chain() -> Spacecraft:
    """Three bodies, a sprung spherical and a universal hinge, off-axis arms."""
    inertia = np.array([[120.0, 3.0, -2.0], [3.0, 90.0, 1.5], [-2.0, 1.5, 150.0]])
    bodies = (Body("B0", 200.0, inertia, (1.2, 0.1, -0.05)),
              Body("B1", 30.0, inertia / 5, (1.5, 0.0, 0.1), (0.7, 0.05, 0.0)),
              Body("B2", 20.0, inertia / 8, (0.0, 0.0, 0.0), (0.6, -0.1, 0.02)))
    w = 1e-3
    hinges = (Hinge((50 * w**2,) * 3, (30 * w,) * 3, "spherical"),
              Hinge((0.0, 0.0), (0.0, 0.0), "universal", ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0))))
    return Spacecraft(bodies, hinges, Orbit.from_rate(w))


@given(st.data())
def test_entry_is_the_ten_argument_kernel_bit_for_bit_and_agrees_with_route2(data):
    """Random chains and trees of every hinge kind, large attitudes, body and hinge
    torques set in the data; each data object keeps its own buffers (two models'
    data interleaved do not mix)."""
    sc = data.draw(spatial_chains(tree=data.draw(st.booleans())))
    model = sm.SpatialModel.from_spacecraft(sc)
    lay = model.layout
    y = data.draw(states(lay, model.omega))
    bt, ht = data.draw(torques(lay, model.omega))
    ref = model.create_data()
    ab.rhs(model.ints, model.props, model.omega, y, bt, ht, ref.ws, ref.IA, ref.tmp, ref.out)

    d = model.create_data()
    d.body_torque[:] = bt
    d.hinge_torque[:] = ht
    other = sm.SpatialModel.from_spacecraft(data.draw(spatial_chains()))
    d_other = other.create_data()
    y_other = rest_state(other.layout)
    out = model.rhs(y, d)
    assert out is d.out
    other.rhs(y_other, d_other)
    np.testing.assert_array_equal(model.rhs(y, d), ref.out)
    np.testing.assert_array_equal(d.ws, ref.ws)
    np.testing.assert_array_equal(d.IA, ref.IA)

    kane = spatial.rhs(spatial.KaneModel.from_spacecraft(sc), y, bt, ht)
    rate = model.omega + np.max(np.abs(y[lay.nq:]))
    scale = np.r_[np.full(lay.nq, rate), np.full(lay.nv, rate**2)]
    floor = np.maximum(np.abs(kane), scale)
    assert np.all(np.abs(out - kane) <= 1e-9 * np.max(floor))


def test_complex_data_runs_the_same_kernel_in_python():
    """Complex steps through the entry: the imaginary part of dy/dt is the derivative
    along the step, equal to the central difference of the float entry."""
    sc = _chain()
    model = sm.SpatialModel.from_spacecraft(sc)
    lay = model.layout
    rng = np.random.default_rng(3)
    y = rest_state(lay) + 0.05 * rng.standard_normal(lay.size)
    y[lay.nq:] *= model.omega
    direction = rng.standard_normal(lay.size)
    h = 1e-30
    dc = model.create_data(complex)
    deriv = model.rhs(y + 1j * h * direction, dc).imag / h
    d = model.create_data()
    e = 1e-6
    central = (model.rhs(y + e * direction, d).copy() - model.rhs(y - e * direction, d)) / (2 * e)
    scale = np.max(np.abs(deriv))
    np.testing.assert_allclose(deriv, central, rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(model.rhs(y + 0j, dc).real, model.rhs(y, d), rtol=1e-13,
                               atol=1e-13 * np.max(np.abs(d.out)))


def test_entry_refuses_a_wrong_length_another_models_data_and_swapped_buffers():
    """The compiled call reads buffers by address: it must never see a state of another
    length, another model's table, or a buffer that is no longer the one listed."""
    model = sm.SpatialModel.from_spacecraft(_chain())
    other = sm.SpatialModel.from_spacecraft(_chain())
    y = rest_state(model.layout)
    d = model.create_data()
    with pytest.raises(ValueError, match="length"):
        model.rhs(y[:-1], d)
    with pytest.raises(ValueError, match="length"):
        model.rhs(np.r_[y, 0.0], d)
    with pytest.raises(ValueError, match="create_data"):
        model.rhs(y, other.create_data())
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.body_torque = np.ones((model.n, 3))

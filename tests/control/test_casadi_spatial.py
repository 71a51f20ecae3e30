"""The articulated-body kernel evaluated on CasADi symbols equals the compiled kernel.

One source of the dynamics: the same code runs compiled (numba, floats) and on SX symbols
(object arrays). Random chains and trees with random hinge kinds, springs and dampers,
states and torques; the CasADi function must agree with the numba kernel to round-off, its
derivative with the complex-step one, and its quaternion kinematics with the kernel's
(without the kernel's norm-restoring term, which vanishes at unit norm).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from chainsat.dynamics import spatial_model as sm
from tests.dynamics.spatial_strategies import spatial_chains, states, torques

ca = pytest.importorskip("casadi")
cs = pytest.importorskip("chainsat.dynamics.casadi_spatial")


def _function(model: sm.SpatialModel):
    lay = model.layout
    y = ca.SX.sym("y", lay.size)
    bt = ca.SX.sym("bt", 3 * model.n)
    ht = ca.SX.sym("ht", lay.nv - 3)
    return ca.Function("f", [y, bt, ht], [cs.rhs_sx(model, y, bt, ht)]), y, bt, ht


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), tree=st.booleans())
def test_symbolic_kernel_matches_numba(data, tree):
    sc = data.draw(spatial_chains(max_bodies=5, tree=tree))
    model = sm.SpatialModel.from_spacecraft(sc)
    lay = model.layout
    y = data.draw(states(lay, model.omega))
    bt, ht = data.draw(torques(lay, model.omega))
    f, *_ = _function(model)
    got = np.array(f(y, bt.ravel(), ht)).ravel()
    ref = sm.rhs(model, y, bt, ht)
    scale = max(np.abs(ref).max(), model.omega**2)
    assert np.max(np.abs(got - ref)) <= 1e-10 * scale


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_symbolic_jacobian_matches_complex_step(data):
    sc = data.draw(spatial_chains(max_bodies=4, tree=True))
    model = sm.SpatialModel.from_spacecraft(sc)
    lay = model.layout
    y = data.draw(states(lay, model.omega))
    bt, ht = data.draw(torques(lay, model.omega))
    f, ys, bts, hts = _function(model)
    jac = ca.Function("J", [ys, bts, hts], [ca.jacobian(f(ys, bts, hts), ys)])
    J = np.array(jac(y, bt.ravel(), ht))
    h = 1e-30
    for j in range(lay.size):
        yc = y.astype(complex)
        yc[j] += 1j * h
        col = sm.rhs(model, yc, bt, ht).imag / h
        assert np.allclose(J[:, j], col, rtol=1e-8, atol=1e-9 * max(np.abs(col).max(), 1e-6))


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_nlp_dynamics_pieces(data):
    sc = data.draw(spatial_chains(max_bodies=4, tree=True))
    model = sm.SpatialModel.from_spacecraft(sc)
    lay = model.layout
    y = data.draw(states(lay, model.omega))
    bt, ht = data.draw(torques(lay, model.omega))
    dyn = cs.spatial_dynamics(model)
    q, v = y[:lay.nq], y[lay.nq:]
    u = np.concatenate([bt.ravel(), ht])
    ref = sm.rhs(model, y, bt, ht)
    # residual vanishes at the kernel's accelerations
    r = np.array(dyn.residual(q, v, ref[lay.nq:], u)).ravel()
    assert np.max(np.abs(r)) <= 1e-10 * max(np.abs(ref[lay.nq:]).max(), model.omega**2)
    # kinematics equal the kernel's at unit quaternions (its restoring term is then zero)
    qd = np.array(dyn.qdot(q, v)).ravel()
    assert np.allclose(qd, ref[:lay.nq], rtol=1e-12, atol=1e-15)
    # body rates: the layout's own angular velocities, body components
    w = np.array(dyn.rates(q, v)).ravel()
    assert np.allclose(w[:3 * lay.n], lay.angular_velocities(y).ravel(), rtol=1e-10,
                       atol=1e-14)
    assert np.allclose(w[3 * lay.n:], v[3:])

"""The CasADi transcription equals the numpy exact model to round-off."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from chainsat.dynamics import exact
from chainsat.dynamics.casadi_planar import accelerations_function, numeric_accelerations
from tests.control.helpers import random_chain


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 6), quadratic=st.booleans())
def test_casadi_equals_exact_accelerations(seed, n, quadratic):
    rng = np.random.default_rng(seed)
    sc = random_chain(rng, n, omega=rng.uniform(5e-4, 2e-3), springs=True)
    f = accelerations_function(sc.arrays, quadratic)
    for _ in range(3):
        phi = rng.uniform(-np.pi, np.pi, n)
        dphi = rng.uniform(-0.05, 0.05, n)
        body, hinge = rng.normal(0, 0.1, n), rng.normal(0, 0.1, n)
        got = np.array(f(phi, dphi, body, hinge)).ravel()
        want = numeric_accelerations(sc.arrays, phi, dphi, body, hinge, quadratic)
        assert np.allclose(got, want, rtol=1e-11, atol=1e-13 * np.abs(want).max())


def test_single_free_body_is_newton():
    """One body, no gravity: I33 phi'' = G_E."""
    from tests.control.helpers import single_body

    sc = single_body(250.0)
    f = accelerations_function(sc.arrays)
    assert float(f([0.3], [0.01], [5.0], [7.0])) == pytest.approx(5.0 / 250.0, rel=1e-12)


def test_hinge_torque_reaction_conserves_momentum_without_gravity():
    """An internal hinge torque leaves the total angular momentum rate zero (no gravity)."""
    rng = np.random.default_rng(3)
    sc = random_chain(rng, 4, omega=1e-12)
    model = exact.PlanarModel.from_arrays(sc.arrays)
    f = accelerations_function(sc.arrays, quadratic=False)
    phi = rng.uniform(-1, 1, 4)
    dd = np.array(f(phi, np.zeros(4), np.zeros(4), [0.0, 1.0, -2.0, 0.5])).ravel()
    T = exact.relative_to_absolute(4)
    # d/dt of sum_k (M theta')_k at rest = sum_k (M theta'')_k
    M = exact.planar_terms(model, T @ phi, np.zeros(4)).M
    assert abs(np.sum(M @ (T @ dd))) < 1e-12 * np.abs(M @ (T @ dd)).max()


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 6), quadratic=st.booleans())
def test_implicit_residual_vanishes_on_the_numpy_accelerations(seed, n, quadratic):
    """The NLP's implicit equations r(q, v, a, u) = 0 hold at the numpy model's a, and only there
    (r is linear in a with the mass matrix as slope)."""
    from chainsat.dynamics.casadi_planar import planar_dynamics

    rng = np.random.default_rng(seed)
    sc = random_chain(rng, n, omega=rng.uniform(5e-4, 2e-3), springs=True)
    dyn = planar_dynamics(sc.arrays, quadratic)
    assert (dyn.n_q, dyn.n_v, dyn.n_u) == (n, n, 2 * n - 1)
    phi = rng.uniform(-np.pi, np.pi, n)
    dphi = rng.uniform(-0.05, 0.05, n)
    u = rng.normal(0, 0.1, 2 * n - 1)
    body, hinge = u[:n], np.concatenate([[0.0], u[n:]])
    a = numeric_accelerations(sc.arrays, phi, dphi, body, hinge, quadratic)
    r = np.array(dyn.residual(phi, dphi, a, u)).ravel()
    scale = np.abs(dyn.residual_scale * a).max() + np.abs(u).max()
    assert np.abs(r).max() < 1e-11 * scale
    da = rng.normal(0, 1e-3, n)
    model = exact.PlanarModel.from_arrays(sc.arrays)
    T = exact.relative_to_absolute(n)
    M = exact.planar_terms(model, T @ phi, T @ dphi).M
    r2 = np.array(dyn.residual(phi, dphi, a + da, u)).ravel()
    np.testing.assert_allclose(r2, M @ (T @ da), rtol=1e-9, atol=1e-12 * np.abs(M).max())
    # the driven rates: absolute rate for body torques, hinge rate for hinge torques
    w = np.array(dyn.rates(phi, dphi)).ravel()
    np.testing.assert_allclose(w, np.concatenate([np.cumsum(dphi), dphi[1:]]), rtol=1e-14)

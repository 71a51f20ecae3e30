"""The O(N) articulated-body recursion and the compiled kernels against the O(N^2) model."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from chainsat.dynamics import exact, recursive
from chainsat.fast import FastModel, rhs
from chainsat.model import ChainArrays

chain_sizes = st.integers(min_value=1, max_value=9)
seeds = st.integers(min_value=0, max_value=2**32 - 1)


def random_arrays(rng: np.random.Generator, n: int, omega: float = 1.1e-3,
                  springs: bool = True) -> ChainArrays:
    """A random planar chain: off-vertical hinge vectors, full in-plane inertia, springs."""
    Ip = np.empty((n, 2, 2))
    for k in range(n):
        A = rng.normal(size=(2, 2))
        Ip[k] = A @ A.T + 0.5 * np.eye(2)
    c = rng.normal(size=(n, 2))
    c[0] = 0.0
    k = np.r_[0.0, rng.uniform(0.0, 2.0, n - 1)] if springs else np.zeros(n)
    d = np.r_[0.0, rng.uniform(0.0, 1.0, n - 1)] if springs else np.zeros(n)
    return ChainArrays(m=rng.uniform(0.5, 10.0, n), I33=rng.uniform(0.5, 10.0, n), Ip=Ip,
                       l=rng.normal(size=(n, 2)), c=c, k=k, d=d, omega=omega)


def _case(seed: int, n: int):
    rng = np.random.default_rng(seed)
    arrays = random_arrays(rng, n, omega=rng.uniform(0.2, 2.0))
    theta = rng.uniform(-np.pi, np.pi, n)
    dtheta = rng.normal(size=n)
    body = rng.normal(size=n)
    hinge = rng.normal(size=n)
    hinge[0] = 0.0
    return arrays, theta, dtheta, body, hinge


def _reference(arrays, theta, dtheta, body, hinge, quadratic):
    model = exact.PlanarModel.from_arrays(arrays)
    phi, dphi = np.diff(theta, prepend=0.0), np.diff(dtheta, prepend=0.0)
    total = hinge + exact.spring_damper_torques(arrays, phi, dphi)
    q = exact.generalized_forces(body, total)
    return exact.accelerations(model, theta, dtheta, q, quadratic=quadratic), total


@settings(max_examples=60, deadline=None)
@given(seed=seeds, n=chain_sizes)
def test_numpy_recursion_matches_exact(seed: int, n: int) -> None:
    arrays, theta, dtheta, body, hinge = _case(seed, n)
    for quadratic in (True, False):
        ref, total = _reference(arrays, theta, dtheta, body, hinge, quadratic)
        got = recursive.accelerations(arrays, theta, dtheta, body, total, quadratic)
        scale = 1.0 + np.max(np.abs(ref))
        assert np.max(np.abs(got - ref)) < 1e-11 * scale * n


@settings(max_examples=60, deadline=None)
@given(seed=seeds, n=chain_sizes)
def test_compiled_kernels_match_exact(seed: int, n: int) -> None:
    arrays, theta, dtheta, body, hinge = _case(seed, n)
    y = np.r_[theta, dtheta]
    for form in ("recursive", "dense"):
        model = FastModel.from_arrays(arrays, form)
        data = model.create_data()
        data.body_torque[:] = body
        data.hinge_torque[:] = hinge
        for quadratic in (True, False):
            ref, _ = _reference(arrays, theta, dtheta, body, hinge, quadratic)
            out = rhs(model, data, y, quadratic=quadratic).copy()
            np.testing.assert_array_equal(out[:n], dtheta)
            scale = 1.0 + np.max(np.abs(ref))
            assert np.max(np.abs(out[n:] - ref)) < 1e-11 * scale * n, (form, quadratic)


def test_quadratic_terms_are_the_centripetal_part() -> None:
    """Exact minus paper accelerations equal -M^-1 P'(theta' o theta') (the dropped terms)."""
    arrays, theta, dtheta, _, _ = _case(7, 6)
    model = exact.PlanarModel.from_arrays(arrays)
    terms = exact.planar_terms(model, theta, dtheta)
    data_model = FastModel.from_arrays(arrays, "recursive")
    data = data_model.create_data()
    y = np.r_[theta, dtheta]
    full = rhs(data_model, data, y, quadratic=True)[6:].copy()
    paper = rhs(data_model, data, y, quadratic=False)[6:].copy()
    expected = -np.linalg.solve(terms.M, terms.quadratic)
    np.testing.assert_allclose(full - paper, expected, rtol=1e-10, atol=1e-13)


def test_vertical_chain_at_rest_is_in_equilibrium() -> None:
    """Mass centres on the local vertical, no rates, no torques: zero acceleration (Sec. V)."""
    n = 40
    arrays = random_arrays(np.random.default_rng(3), n, springs=False)
    arrays = type(arrays)(m=arrays.m, I33=arrays.I33, Ip=arrays.Ip * np.array([[1, 0], [0, 1]]),
                          l=arrays.l * [1, 0], c=arrays.c * [1, 0], k=arrays.k, d=arrays.d,
                          omega=arrays.omega)
    model = FastModel.from_arrays(arrays, "recursive")
    out = rhs(model, model.create_data(), np.zeros(2 * n))
    assert np.max(np.abs(out)) < 1e-20

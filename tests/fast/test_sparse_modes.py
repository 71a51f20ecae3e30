"""Sparse banded lowest modes against the dense O(N^2) model and a rigid-body closed form."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from chainsat.dynamics import exact
from chainsat.errors import ModelError
from chainsat.fast import lowest_modes
from chainsat.model import ChainArrays


def _dense_eigenvalues(arrays: ChainArrays, theta: np.ndarray) -> np.ndarray:
    model = exact.PlanarModel.from_arrays(arrays)
    T = exact.relative_to_absolute(arrays.n)
    M = T.T @ exact.planar_terms(model, theta, np.zeros(arrays.n)).M @ T
    K = T.T @ exact.potential_hessian(model, theta) @ T + np.diag(arrays.k)
    return sla.eigh(0.5 * (K + K.T), 0.5 * (M + M.T), eigvals_only=True) / arrays.omega**2


def test_random_off_vertical_chain_matches_dense() -> None:
    rng = np.random.default_rng(4)
    n = 10
    Ip = np.array([np.diag(rng.uniform(1, 5, 2)) for _ in range(n)])
    Ip[:, 0, 1] = Ip[:, 1, 0] = rng.normal(scale=0.3, size=n)
    c = rng.normal(size=(n, 2))
    c[0] = 0.0
    arrays = ChainArrays(m=rng.uniform(1, 5, n), I33=rng.uniform(5, 10, n), Ip=Ip,
                         l=rng.normal(size=(n, 2)), c=c, k=np.r_[0, rng.uniform(0, 1e-5, n - 1)],
                         d=np.zeros(n), omega=1.1e-3)
    theta = np.cumsum(rng.normal(scale=0.3, size=n))
    ref = _dense_eigenvalues(arrays, theta)
    got = lowest_modes(arrays, k=4, theta=theta, sigma=(ref[0] - 1.0) * arrays.omega**2)
    np.testing.assert_allclose(got.eigenvalues, ref[:4], rtol=1e-7, atol=1e-9)


def _boom(n: int, k: float) -> ChainArrays:
    Ip = np.tile(np.diag([100.0, 1000.0]), (n, 1, 1))
    c = np.tile([0.75, 0.0], (n, 1))
    c[0] = 0.0
    return ChainArrays(m=np.full(n, 30.0), I33=np.full(n, 1200.0), Ip=Ip,
                       l=np.tile([1.5, 0.0], (n, 1)), c=c, k=np.r_[0.0, np.full(n - 1, k)],
                       d=np.zeros(n), omega=1.1e-3)


def test_boom_modes_match_dense_and_shapes_are_eigenvectors() -> None:
    arrays = _boom(60, 50.0)
    ref = _dense_eigenvalues(arrays, np.zeros(60))
    got = lowest_modes(arrays, k=5)
    np.testing.assert_allclose(got.eigenvalues, ref[:5], rtol=1e-9)
    model = exact.PlanarModel.from_arrays(arrays)
    T = exact.relative_to_absolute(60)
    M = T.T @ exact.planar_terms(model, np.zeros(60), np.zeros(60)).M @ T
    K = T.T @ exact.potential_hessian(model, np.zeros(60)) @ T + np.diag(arrays.k)
    x = got.shapes[:, 0]
    lam = got.eigenvalues[0] * arrays.omega**2
    assert np.linalg.norm(K @ x - lam * M @ x) < 1e-7 * np.linalg.norm(K @ x)


def test_stiff_boom_librates_like_one_rigid_body() -> None:
    """Locked hinges: pitch libration omega^2 = 3 Omega^2 (I22 - I11) / I33 of the composite."""
    n = 3000
    arrays = _boom(n, 1e12)
    P = np.r_[0.0, np.cumsum(arrays.l[:-1, 0])]
    x = P + arrays.c[:, 0]
    x -= arrays.m @ x / arrays.m.sum()
    I11 = arrays.Ip[:, 0, 0].sum()
    I22 = arrays.Ip[:, 1, 1].sum() + arrays.m @ x**2
    I33 = arrays.I33.sum() + arrays.m @ x**2
    got = lowest_modes(arrays, k=1)
    assert got.eigenvalues[0] == pytest.approx(3.0 * (I22 - I11) / I33, rel=1e-6)
    assert np.allclose(got.shapes_absolute[:, 0], 1.0, atol=1e-6)  # the boom turns as one


def test_bad_k() -> None:
    with pytest.raises(ModelError, match="k"):
        lowest_modes(_boom(5, 1.0), k=5)

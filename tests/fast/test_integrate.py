"""chainsat.fast.integrate against scipy's DOP853 on the O(N^2) model, and invariants."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import chainsat
from chainsat import fast
from chainsat.dynamics import exact
from chainsat.errors import ModelError
from chainsat.model import ChainArrays

TABLE1 = Path(__file__).resolve().parents[2] / "examples" / "table1.toml"


@pytest.fixture(scope="module")
def table1():
    sc = chainsat.load(TABLE1)
    arrays = sc.arrays
    phi, dphi = sc.initial.relative()
    T = exact.relative_to_absolute(arrays.n)
    y0 = np.r_[T @ phi, T @ dphi * arrays.omega]
    return sc, arrays, y0


def _scipy(arrays: ChainArrays, y0, t_eval, quadratic=True, body=None, hinge=None, rtol=1e-10,
           atol=1e-12):
    n = arrays.n
    model = exact.PlanarModel.from_arrays(arrays)
    body = np.zeros(n) if body is None else body
    hinge = np.zeros(n) if hinge is None else hinge

    def f(_t, y):
        th, dth = y[:n], y[n:]
        total = hinge + exact.spring_damper_torques(arrays, np.diff(th, prepend=0.0),
                                                    np.diff(dth, prepend=0.0))
        q = exact.generalized_forces(body, total)
        return np.r_[dth, exact.accelerations(model, th, dth, q, quadratic=quadratic)]

    sol = solve_ivp(f, (t_eval[0], t_eval[-1]), y0, method="DOP853", rtol=rtol, atol=atol,
                    t_eval=t_eval)
    assert sol.success
    return sol.y.T


@pytest.mark.parametrize("quadratic", [True, False])
def test_table1_ten_orbits_matches_scipy(table1, quadratic) -> None:
    sc, arrays, y0 = table1
    t_eval = np.linspace(0.0, 10 * sc.orbit.period, 401)
    y, status, message = fast.integrate(arrays, y0, t_eval, 1e-10, 1e-12, quadratic, None, None)
    assert status == 0, message
    ref = _scipy(arrays, y0, t_eval, quadratic)
    assert y.shape == ref.shape == (401, 10)
    # Same method and step control; the right-hand sides differ only by round-off.
    np.testing.assert_allclose(y[:, :5], ref[:, :5], rtol=0, atol=1e-11)
    np.testing.assert_allclose(y[:, 5:], ref[:, 5:], rtol=0, atol=1e-11 * arrays.omega)
    np.testing.assert_array_equal(y[0], y0)


def test_springs_dampers_torques_and_formulations_match_scipy() -> None:
    rng = np.random.default_rng(11)
    n = 4
    Ip = np.array([np.diag(rng.uniform(1, 5, 2)) for _ in range(n)])
    arrays = ChainArrays(m=rng.uniform(1, 5, n), I33=rng.uniform(2, 6, n), Ip=Ip,
                         l=rng.normal(size=(n, 2)), c=np.r_[[[0, 0]], rng.normal(size=(n - 1, 2))],
                         k=np.r_[0, rng.uniform(0, 1e-5, n - 1)],
                         d=np.r_[0, rng.uniform(0, 1e-3, n - 1)], omega=1.1e-3)
    y0 = np.r_[rng.normal(scale=0.2, size=n), rng.normal(scale=1e-4, size=n)]
    body = rng.normal(scale=1e-6, size=n)
    hinge = rng.normal(scale=1e-6, size=n)
    t_eval = np.sort(rng.uniform(0, 6000.0, 50))
    ref = _scipy(arrays, y0, t_eval, True, body, hinge)
    for form in ("recursive", "dense"):
        y, status, _ = fast.integrate(arrays, y0, t_eval, 1e-10, 1e-12, True, body, hinge,
                                      formulation=form)
        assert status == 0
        assert np.all(np.abs(y - ref) < 1e-9 * np.abs(ref).max(axis=0)), form


def test_jacobi_integral_conserved(table1) -> None:
    """No dampers or inputs: the orbiting-frame energy is a constant of the exact model."""
    sc, arrays, y0 = table1
    t_eval = np.linspace(0.0, 10 * sc.orbit.period, 50)
    y, status, _ = fast.integrate(arrays, y0 * 8.0, t_eval, 1e-11, 1e-13, True, None, None)
    assert status == 0
    model = exact.PlanarModel.from_arrays(arrays)
    h = np.array([exact.jacobi_integral(model, r[:5], r[5:]) for r in y])
    scale = abs(exact.potential(model, y0[:5] * 8.0) - exact.potential(model, np.zeros(5)))
    assert np.max(np.abs(h - h[0])) < 1e-8 * scale


def test_failure_reports_status_and_partial_rows(table1) -> None:
    sc, arrays, y0 = table1
    t_eval = np.linspace(0.0, sc.orbit.period, 11)
    y, status, message = fast.integrate(arrays, y0, t_eval, 1e-10, 1e-12, True, None, None,
                                        max_steps=3)
    assert status == -2 and "steps" in message
    assert 1 <= y.shape[0] < 11


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"y0": np.zeros(3)}, "y0"),
    ({"t_eval": np.array([0.0, 2.0, 1.0])}, "t_eval"),
    ({"body_torque_const": np.zeros(2)}, "body_torque"),
    ({"rtol": -1.0}, "rtol"),
])
def test_bad_input_names_the_field(table1, kwargs, field) -> None:
    _, arrays, y0 = table1
    args = {"y0": y0, "t_eval": np.linspace(0, 100, 3)} | kwargs
    with pytest.raises(ModelError, match=field):
        fast.integrate(arrays, **args)

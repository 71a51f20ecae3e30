"""Route 1 (the paper's formulas, literally) against route 2 (first-principles Lagrange)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from chainsat.dynamics import exact, paper
from tests.strategies import chains

T_of = exact.relative_to_absolute


def _state(seed: int, n: int, omega: float):
    rng = np.random.default_rng(seed)
    phi = rng.uniform(-np.pi, np.pi, n)  # large attitudes
    dphi = rng.uniform(-2.0, 2.0, n) * omega  # rates comparable to the orbital rate
    ddphi = rng.uniform(-1.0, 1.0, n) * omega**2
    return phi, dphi, ddphi


@given(chains(), st.integers(0, 2**32 - 1))
def test_eq45_equals_exact_without_quadratic_rate_terms(sc, seed):
    """Eq. (45), coded literally, is route 2 with its centripetal terms removed."""
    A = sc.arrays
    n = A.n
    phi, dphi, ddphi = _state(seed, n, A.omega)
    rng = np.random.default_rng(seed + 1)
    body = rng.normal(size=n)
    hinge = rng.normal(size=n)
    T = T_of(n)
    terms = exact.planar_terms(exact.PlanarModel.from_arrays(A), T @ phi, T @ dphi)
    lhs2 = T.T @ (terms.M @ T @ ddphi + terms.gyro @ T @ dphi + terms.gravity)
    rhs2 = T.T @ exact.generalized_forces(body, hinge)
    res1 = paper.eq45_residual(A, phi, dphi, ddphi, body, hinge)
    scale = np.max(np.abs(lhs2)) + np.max(np.abs(rhs2))
    np.testing.assert_allclose(res1, lhs2 - rhs2, rtol=0, atol=1e-11 * scale)


@given(chains(), st.integers(0, 2**32 - 1))
def test_quadratic_rate_terms_are_what_the_paper_drops(sc, seed):
    """The dropped terms vanish at zero relative rates and scale with the square of the rates."""
    A = sc.arrays
    model = exact.PlanarModel.from_arrays(A)
    phi, dphi, _ = _state(seed, A.n, A.omega)
    T = T_of(A.n)
    q1 = exact.planar_terms(model, T @ phi, T @ dphi).quadratic
    q2 = exact.planar_terms(model, T @ phi, 2.0 * T @ dphi).quadratic
    np.testing.assert_allclose(q2, 4.0 * q1, rtol=1e-10, atol=1e-14)
    assert np.all(exact.planar_terms(model, T @ phi, np.zeros(A.n)).quadratic == 0.0)


@given(chains(), st.integers(0, 2**32 - 1))
def test_paper_matrix_properties_eqs_42_44(sc, seed):
    """I'^33 symmetric positive definite, lambda' antisymmetric with zero diagonal (42-44)."""
    A = sc.arrays
    phi, _, _ = _state(seed, A.n, A.omega)
    M, G, _ = paper.eq45_matrices(A, phi)
    scale = np.max(np.abs(M))
    np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-12 * scale)
    assert np.linalg.eigvalsh(M)[0] > 0
    gscale = A.omega * scale  # gyroscopic terms are O(Omega M); G may be pure round-off
    np.testing.assert_allclose(G, -G.T, rtol=0, atol=1e-12 * gscale)
    np.testing.assert_allclose(np.diag(G), 0.0, atol=1e-12 * gscale)


@given(chains(aligned=True))
def test_eq55_and_eq57_equal_linearization_of_route_2(sc):
    """3 Omega^2 K of Eq. (55) and M of Eq. (57) are the Hessian and mass of route 2 at 0."""
    A = sc.arrays
    M57, K57 = paper.linear_model_57(A)
    model = exact.PlanarModel.from_arrays(A)
    T = T_of(A.n)
    K2 = T.T @ exact.potential_hessian(model, np.zeros(A.n)) @ T
    M2 = T.T @ exact.planar_terms(model, np.zeros(A.n), np.zeros(A.n)).M @ T
    np.testing.assert_allclose(K57, K2, rtol=0, atol=1e-11 * np.max(np.abs(K2)))
    np.testing.assert_allclose(M57, M2, rtol=0, atol=1e-11 * np.max(np.abs(M2)))
    np.testing.assert_allclose(K57, K57.T, rtol=0, atol=1e-12 * np.max(np.abs(K57)))
    # Linearized gyroscopic terms vanish on the vertical (Sec. V, after Eq. 44).
    _, G, _ = paper.eq45_matrices(A, np.zeros(A.n))
    assert np.max(np.abs(G)) <= 1e-12 * np.max(np.abs(M57)) * A.omega


@given(chains(full_inertia=True), st.integers(0, 2**32 - 1))
def test_gravity_is_gradient_of_potential_and_hessian_is_its_jacobian(sc, seed):
    """Central differences of V and of dV/dtheta (independent of the closed forms)."""
    A = sc.arrays
    model = exact.PlanarModel.from_arrays(A)
    theta = np.random.default_rng(seed).uniform(-np.pi, np.pi, A.n)
    h = 1e-5
    eye = np.eye(A.n)
    grad_fd = np.array([(exact.potential(model, theta + h * e)
                         - exact.potential(model, theta - h * e)) / (2 * h) for e in eye])
    hess_fd = np.array([(exact.gravity_torque_gradient(model, theta + h * e)
                         - exact.gravity_torque_gradient(model, theta - h * e)) / (2 * h)
                        for e in eye])
    g = exact.gravity_torque_gradient(model, theta)
    H = exact.potential_hessian(model, theta)
    scale = 3 * A.omega**2 * (np.max(A.I33) + np.sum(A.m) * 36.0)
    np.testing.assert_allclose(g, grad_fd, rtol=0, atol=1e-7 * scale)
    np.testing.assert_allclose(H, hess_fd, rtol=0, atol=1e-7 * scale)
    np.testing.assert_allclose(H, H.T, rtol=0, atol=1e-12 * scale)


@given(chains(), st.integers(0, 2**32 - 1))
def test_mass_matrix_is_kinetic_energy_of_the_bodies(sc, seed):
    """1/2 w^T M w equals sum_p 1/2 m_p |de_p/dt|^2 + 1/2 I33_p w_p^2 (finite-difference e_p).

    The mass centres e_p come from the chain geometry (Eqs. 11-14), independent of W, a, b.
    """
    A = sc.arrays
    model = exact.PlanarModel.from_arrays(A)
    rng = np.random.default_rng(seed)
    theta = rng.uniform(-np.pi, np.pi, A.n)
    w = rng.normal(size=A.n)
    h = 1e-6
    e_plus = exact.mass_centres(A.m, A.l, A.c, theta + h * w)
    e_minus = exact.mass_centres(A.m, A.l, A.c, theta - h * w)
    v = (e_plus - e_minus) / (2 * h)
    ke = 0.5 * np.sum(A.m * np.sum(v**2, axis=1)) + 0.5 * np.sum(A.I33 * w**2)
    M = exact.planar_terms(model, theta, np.zeros(A.n)).M
    assert np.isclose(0.5 * w @ M @ w, ke, rtol=1e-8)
    # The composite mass centre stays at the orbit point (Eq. 5).
    e = exact.mass_centres(A.m, A.l, A.c, theta)
    np.testing.assert_allclose(A.m @ e, 0.0, atol=1e-10 * A.m.sum())


def test_selection_functions_eq3():
    """H1(l) = H2(-l - 1) and H1 + H2 = 1 (Eq. 3)."""
    for ell in range(-5, 6):
        assert paper.H1(ell) == paper.H2(-ell - 1)
        assert paper.H1(ell) + paper.H2(ell) == 1


@given(chains(), st.integers(0, 2**32 - 1))
def test_batched_states_equal_one_at_a_time(sc, seed):
    """accelerations and jacobi_integral over a (T, n) batch equal T separate calls."""
    A = sc.arrays
    model = exact.PlanarModel.from_arrays(A)
    rng = np.random.default_rng(seed)
    theta = rng.uniform(-np.pi, np.pi, (4, A.n))
    dtheta = rng.normal(size=(4, A.n)) * A.omega
    q = rng.normal(size=(4, A.n)) * 1e-3
    acc = exact.accelerations(model, theta, dtheta, q)
    h = exact.jacobi_integral(model, theta, dtheta)
    for k in range(4):
        np.testing.assert_allclose(acc[k], exact.accelerations(model, theta[k], dtheta[k], q[k]),
                                   rtol=1e-12, atol=1e-300)
        assert h[k] == pytest.approx(exact.jacobi_integral(model, theta[k], dtheta[k]),
                                     rel=1e-12, abs=1e-300)


@given(chains(aligned=True), st.integers(0, 2**32 - 1))
def test_eq57b_inputs_equal_the_linear_input_matrix(sc, seed):
    """G_E + G_H of Eq. (57b) equal B u of the linearized route 2 for the same torques."""
    import chainsat

    n = sc.n_bodies
    rng = np.random.default_rng(seed)
    body, hinge = rng.normal(size=n), rng.normal(size=n)
    hinge[0] = 0.0
    G_E, G_H = paper.input_vectors_57b(body, hinge)
    lin = chainsat.linearize(sc, warn=False)
    u = np.concatenate([body, hinge[1:]])
    np.testing.assert_allclose(G_E + G_H, lin.B @ u, rtol=1e-12, atol=1e-12)
    if n == 2:
        np.testing.assert_allclose(paper.two_body_rhs_58(body[0], body[1], hinge[1]),
                                   G_E + G_H, rtol=1e-14)

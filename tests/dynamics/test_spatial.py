"""The three-dimensional chain (Kane) against the planar model and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import chainsat
from chainsat.dynamics import exact, spatial
from tests.strategies import chains, make_chain


@given(chains(max_bodies=5), st.integers(0, 2**32 - 1))
def test_planar_motion_of_the_3d_model_is_the_exact_planar_model(sc, seed):
    """Kane in 3-D, restricted to planar states, gives route 2's accelerations (Lagrange)."""
    rng = np.random.default_rng(seed)
    n = sc.n_bodies
    phi = rng.uniform(-np.pi, np.pi, n)
    dphi = rng.uniform(-2, 2, n) * sc.orbit.rate
    body = rng.normal(size=n) * 1e-3
    hinge = rng.normal(size=n) * 1e-3
    torque3 = np.zeros((n, 3))
    torque3[:, 2] = body
    dy = spatial.rhs(spatial.SpatialModel.from_spacecraft(sc), spatial.planar_state(phi, dphi),
                     torque3, hinge)
    T = exact.relative_to_absolute(n)
    q = exact.generalized_forces(body, hinge)
    ddtheta = exact.accelerations(exact.PlanarModel.from_arrays(sc.arrays), T @ phi, T @ dphi, q)
    ddphi = np.linalg.solve(T, ddtheta)
    du = dy[4 + n - 1:]
    scale = np.max(np.abs(ddphi)) + 1e-30
    np.testing.assert_allclose(du[2], ddphi[0], rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(du[3:], ddphi[1:], rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(du[:2], 0.0, atol=1e-10 * scale)  # no roll/yaw excitation


def test_single_body_roll_yaw_frequencies_closed_form():
    """Classical gravity-gradient roll/yaw: s^4 + (1 + 3 kr + kr ky) s^2 + 4 kr ky = 0.

    Roll axis t2 (along track), pitch t3, yaw t1 (vertical): kr = (I33 - I11)/I22,
    ky = (I33 - I22)/I11, in units of the orbital rate.
    """
    I11, I22, I33 = 300.0, 700.0, 900.0
    sc = make_chain([10.0], [[I11, I22, I33]], [(0, 0)], [(0, 0)], omega=1e-3)
    freqs, stable = spatial.modes_3d(sc)
    kr, ky = (I33 - I11) / I22, (I33 - I22) / I11
    b, c = 1 + 3 * kr + kr * ky, 4 * kr * ky
    roll_yaw = np.sqrt((b + np.array([-1, 1]) * np.sqrt(b * b - 4 * c)) / 2)
    pitch = np.sqrt(3 * (I22 - I11) / I33)
    np.testing.assert_allclose(freqs, np.sort([*roll_yaw, pitch]), rtol=1e-6)
    assert stable


def test_table1_3d_modes_contain_the_planar_ones(table1):
    freqs, _ = spatial.modes_3d(table1)
    planar = chainsat.linearize(table1).modes().cycles_per_orbit
    for f in planar:
        assert np.min(np.abs(freqs - f)) < 1e-5 * f


@pytest.mark.slow
def test_jacobi_integral_conserved_in_3d_tumbling():
    """An off-plane three-body chain, large initial roll and yaw: h conserved over 3 orbits."""
    rng = np.random.default_rng(7)
    bodies = []
    for k in range(3):
        a, b = rng.uniform(50, 200, 2)
        tensor = np.diag([a, b, 0.9 * (a + b)])
        tensor[0, 2] = tensor[2, 0] = 5.0
        bodies.append(chainsat.Body(f"B{k}", rng.uniform(10, 100), tensor,
                                    l=tuple(rng.uniform(-1, 1, 3)) if k < 2 else (0, 0, 0),
                                    c=tuple(rng.uniform(-1, 1, 3)) if k else (0, 0, 0)))
    sc = chainsat.Spacecraft(tuple(bodies), (chainsat.Hinge(), chainsat.Hinge()),
                             chainsat.Orbit.from_rate(1e-3))
    model = spatial.SpatialModel.from_spacecraft(sc)
    q0 = spatial.quat_from_body_angles(0.3, 0.4, -0.5)
    y0 = np.concatenate([q0, [0.2, -0.3], [2e-4, -1e-4, 3e-4], [1e-4, -2e-4]])
    period = 2 * np.pi / 1e-3
    sol = solve_ivp(lambda t, y: spatial.rhs(model, y), (0, 3 * period), y0, method="DOP853",
                    rtol=1e-11, atol=1e-13, t_eval=np.linspace(0, 3 * period, 31))
    assert sol.success
    h = np.array([spatial.jacobi_integral(model, y) for y in sol.y.T])
    scale = np.max(np.abs(h - h[0])) / np.abs(h[0])
    assert scale < 1e-8
    # and the motion really left the plane
    assert np.max(np.abs(sol.y[1:3])) > 0.05

"""State space, controllability and LQR hold: checked against physics and peer solvers."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy import linalg, optimize

import chainsat
from chainsat.control import (
    controllability,
    hold,
    lqr,
    resolve_actuators,
    static_hold_torque,
    to_statespace,
)
from chainsat.dynamics import exact
from chainsat.errors import ModelError
from tests.control.helpers import NO_GRAVITY_RATE, TABLE1, chain


@pytest.fixture(scope="module")
def table1():
    return chainsat.load(TABLE1)


@pytest.fixture(scope="module")
def lin1(table1):
    return chainsat.linearize(table1)


def test_named_signals(lin1):
    sys = to_statespace(lin1, actuators="default")
    assert sys.ninputs == 5 and sys.nstates == 10 and sys.noutputs == 10
    assert sys.input_labels == ["G_E[B0]", "G_H[B0-B1]", "G_H[B1-B2]", "G_H[B2-B3]",
                                "G_H[B3-B4]"]
    assert sys.output_labels[0] == "phi_rel[B0]" and sys.output_labels[5] == "phi_abs[B0]"
    assert sys.state_labels[5] == "dphi[B0]"
    # no output shares a state's name, and none is called theta (the orbital angle)
    assert not set(sys.output_labels) & set(sys.state_labels)
    assert not any(name.startswith("theta") for name in sys.output_labels)
    assert to_statespace(lin1, outputs="absolute").noutputs == 5


def test_dc_gain_matches_exact_static_deflection(table1, lin1):
    """A small constant torque tilts the chain to the exact static equilibrium (first order)."""
    sys = to_statespace(lin1, actuators=["G_E[B0]", "G_H[B1-B2]"], outputs="absolute")
    u = np.array([2e-5, -1e-5])
    model = exact.PlanarModel.from_arrays(table1.arrays)
    T = exact.relative_to_absolute(5)

    def balance(theta):  # dV/dtheta = Q (statics, Eq. 45 at rest)
        q = exact.generalized_forces(np.array([u[0], 0, 0, 0, 0]),
                                     np.array([0, 0, u[1], 0, 0]))
        return exact.gravity_torque_gradient(model, theta) - q

    theta = optimize.fsolve(balance, np.zeros(5), xtol=1e-12)
    dc = sys.dcgain() @ u
    np.testing.assert_allclose(dc, theta, rtol=2e-3, atol=1e-3 * np.abs(theta).max())
    assert np.allclose(T @ np.linalg.solve(lin1.K, lin1.B[:, [0, 6]] @ u), dc)


def test_actuator_names_and_errors(lin1):
    assert resolve_actuators(lin1.body_names, "B0,H1,B3-B4") == [0, 5, 8]
    assert resolve_actuators(lin1.body_names, None) == [0, 5, 6, 7, 8]
    with pytest.raises(ModelError, match="unknown actuator"):
        resolve_actuators(lin1.body_names, ["B9"])


def test_internal_torque_cannot_turn_a_free_chain():
    """No gravity (K = G = 0, Omega = 0): a hinge torque conserves angular momentum, so the
    overall rotation (eigenvalue 0) is uncontrollable; gravity gradient couples it back in."""
    args = ([300.0, 30.0], [(1e3, 1e4, 1.2e4), (100.0, 1e3, 1.2e3)], [(0.75, 0.0), (0, 0)],
            [(0, 0), (0.75, 0.0)])
    near = chainsat.linearize(chain(*args, omega=NO_GRAVITY_RATE), warn=False)
    zero = np.zeros((2, 2))
    free = dataclasses.replace(near, omega=0.0, K=zero, K_gravity=zero, G=zero)
    rep = controllability(free, ["H1"])
    assert not rep.controllable
    assert rep.rank == 2  # only the hinge angle and rate; double integrators decouple
    assert np.all(np.abs(rep.uncontrollable) < 1e-9)
    # One body torque on a free two-body chain: a double integrator with one input direction.
    assert controllability(free, ["B0"]).rank == 2
    assert controllability(free, ["B0", "H1"]).controllable
    orbiting = chainsat.linearize(chain(*args, omega=1.1e-3), warn=False)
    assert controllability(orbiting, ["H1"]).controllable
    assert "NOT controllable" in str(rep)


def test_lqr_riccati_and_stability(lin1):
    d = lqr(lin1, max_angle=np.radians(0.5), max_torque=[0.01, 0.005, 0.005, 0.005, 0.005])
    A, B = lin1.state_matrices()
    B = B[:, d.actuators]
    S = linalg.solve_continuous_are(A, B, d.Q, d.R)
    np.testing.assert_allclose(d.S, S, rtol=1e-6, atol=1e-9 * np.abs(S).max())
    np.testing.assert_allclose(d.K, np.linalg.solve(d.R, B.T @ S), rtol=1e-6,
                               atol=1e-9 * np.abs(d.K).max())
    assert np.all(np.linalg.eigvals(A - B @ d.K).real < 0)


@pytest.mark.usefixtures("simulator")
def test_lqr_hold_cost_matches_riccati_on_exact_model(table1, lin1):
    """From a small offset the exact closed loop costs x0^T S x0 (linear-quadratic theory)."""
    d = lqr(lin1, max_angle=np.radians(0.5), max_torque=0.01)
    phi0 = np.radians([0.05, -0.05, 0.03, 0.0, 0.02])
    res = hold(table1, d, orbits=0.5, phi0=phi0, dphi0_rad_s=np.zeros(5), samples_per_orbit=4000)
    x = np.hstack([np.asarray(res.sim.phi), np.asarray(res.sim.dphi)])
    integrand = np.einsum("ti,ij,tj->t", x, d.Q, x) + np.einsum("ti,ij,tj->t", res.u, d.R,
                                                                  res.u)
    cost = np.trapezoid(integrand, res.t)
    x0 = np.concatenate([phi0, np.zeros(5)])
    assert cost == pytest.approx(x0 @ d.S @ x0, rel=2e-3)
    assert res.pointing()["final_error_deg"].max() < 1e-3 * np.degrees(np.abs(phi0).max())
    table = res.actuators()
    np.testing.assert_allclose(table["peak_torque_N_m"], np.abs(res.u).max(axis=0))


@pytest.mark.usefixtures("simulator")
def test_saturated_hold_respects_limits_and_settles(table1, lin1):
    d = lqr(lin1, max_angle=np.radians(0.2), max_torque=0.05)
    limit = 2e-3
    res = hold(table1, d, orbits=1.0, phi0=np.radians([2.0, 1.0, 0, 0, 0]),
               dphi0_rad_s=np.zeros(5), saturation=limit)
    assert np.all(np.abs(res.u) <= limit * (1 + 1e-12))
    assert res.actuators()["peak_torque_N_m"].iloc[0] == pytest.approx(limit)
    assert res.pointing()["final_error_deg"].max() < 0.01
    ds = res.to_xarray()
    assert ds["torque"].shape == (res.t.size, 5)


def test_static_hold_torque_balances_exact_gravity(table1):
    """Holding an offset attitude costs the gravity torque, from finite differences of V."""
    acts = resolve_actuators(table1.body_names, None)
    phi = np.radians([20.0, -30.0, 5.0, 0.0, 10.0])
    u = static_hold_torque(table1, acts, phi)
    model = exact.PlanarModel.from_arrays(table1.arrays)
    T = exact.relative_to_absolute(5)
    h = 1e-6
    grad = np.array([(exact.potential(model, T @ (phi + h * e))
                      - exact.potential(model, T @ (phi - h * e))) / (2 * h) for e in np.eye(5)])
    B = np.hstack([T.T, np.eye(5)[:, 1:]])[:, acts]
    np.testing.assert_allclose(B @ u, grad, rtol=1e-6, atol=1e-9 * np.abs(grad).max())
    small = np.radians([0.01, 0.02, -0.01, 0.0, 0.01])
    np.testing.assert_allclose(static_hold_torque(table1, acts, small, linear=True),
                               static_hold_torque(table1, acts, small), rtol=1e-3)


def test_long_chain_rank_agrees_with_pbh_and_exact_arithmetic():
    """12 bodies: the double-precision Kalman matrix is numerically rank-deficient; the
    staircase rank must agree with the PBH margins and with a 60-digit Kalman rank."""
    import mpmath

    from chainsat.control.statespace import normalized_state_matrices
    from tests.strategies import make_chain

    rng = np.random.default_rng(0)
    n = 12
    inertias = [np.diag([a, b, 0.9 * (a + b)]) for a, b in rng.uniform(10, 100, (n, 2))]
    sc = make_chain(rng.uniform(10, 50, n), inertias, [(1.0, 0.0)] * n, [(0.5, 0.0)] * n)
    lin = chainsat.linearize(sc, warn=False)
    rep = controllability(lin, ["B0"])
    As, Bs, _ = normalized_state_matrices(lin)
    b = Bs[:, [0]]
    mpmath.mp.dps = 60
    A_mp, col = mpmath.matrix(As.tolist()), mpmath.matrix(b.tolist())
    cols = []
    for _ in range(As.shape[0]):
        cols.append(col)
        col = A_mp * col
    kalman = mpmath.matrix(As.shape[0], As.shape[0])
    for j, c in enumerate(cols):
        for i in range(As.shape[0]):
            kalman[i, j] = c[i]
    sv = mpmath.svd_r(kalman, compute_uv=False)
    exact_rank = sum(1 for x in sv if x > mpmath.mpf(10) ** -40 * max(sv))
    assert exact_rank == rep.n_states == rep.rank
    assert rep.controllable and rep.uncontrollable.size == 0


@pytest.mark.usefixtures("simulator")
def test_hold_initial_rate_units(lin1, table1):
    """dphi0_rad_s = w and dphi0_dtheta = w / Omega start the same motion at w rad/s."""
    d = lqr(lin1, max_angle=np.radians(0.5), max_torque=0.01)
    w = np.array([2e-5, -1e-5, 0.0, 1e-5, 0.0])
    a = hold(table1, d, orbits=0.02, dphi0_rad_s=w)
    b = hold(table1, d, orbits=0.02, dphi0_dtheta=w / table1.orbit.rate)
    np.testing.assert_allclose(np.asarray(a.sim.dphi)[0], w, rtol=1e-12)
    np.testing.assert_allclose(np.asarray(a.sim.phi), np.asarray(b.sim.phi), rtol=1e-9,
                               atol=1e-15)
    with pytest.raises(chainsat.ModelError, match="one unit"):
        hold(table1, d, orbits=0.02, dphi0_rad_s=w, dphi0_dtheta=w)


def test_hold_results_tabulate_once_and_print_short(lin1, table1):
    from chainsat.control import controllability

    d = lqr(lin1, max_angle=np.radians(0.5), max_torque=0.01)
    res = hold(table1, d, orbits=0.02, samples_per_orbit=400)
    df = res.to_pandas()
    n, m = table1.n_bodies, len(d.actuators)
    # phi, dphi, pointing error per body; torque, power per actuator: no cross product
    assert df.shape == (len(res.t), 3 * n + 2 * m) and df.columns.is_unique
    np.testing.assert_array_equal(df[f"torque[{d.names[0]}]"], res.u[:, 0])
    np.testing.assert_array_equal(df[f"phi[{lin1.body_names[1]}]"], np.asarray(res.sim.phi)[:, 1])
    for obj in (res, d, controllability(lin1, d.names[:1])):
        text = repr(obj)
        assert len(text) < 250 and "array(" not in text and "\n" not in text, text
    html = res._repr_html_()
    assert "<table" in html and "max_error_deg" in html and "array(" not in html

"""The four models against each other, at the orders the equations predict.

Expected orders (from the structure of the exact equations, not from runs): with every l, c on
the local vertical, M(theta) depends on cos(theta_j - theta_k) and V is even in theta, so the
leading nonlinearity is the gyroscopic term 2 Omega P'(theta) theta', P' ~ -a sin(theta_j -
theta_k): quadratic in the state. Eq. (57) drops it (lambda' = 0 on linearization), so
linear - nonlinear = O(phi0^2), i.e. O(phi0) relative to the response. The paper model drops
only P'(theta)(theta'^2), cubic in the state: paper - exact = O(phi0^2) relative. The
inverse-square field differs from the gravity-gradient one by the next term of the expansion
of 1/|R t1 + e|, of relative order |e|/R.
"""

from __future__ import annotations

import numpy as np
import pytest

import chainsat
from chainsat.model import InitialState
from chainsat.simulation import Inputs, OutputTimes, Solver, simulate

TIGHT = {"progress": False, "solver": Solver(rtol=1e-13, atol=1e-18)}


@pytest.fixture(scope="module")
def small_runs(table1):
    """2 orbits of Table 1 from phi_p = a (all bodies), for a = 0.01 and 0.02 deg."""
    out = {}
    for a_deg in (0.01, 0.02):
        phi0 = np.full(5, np.radians(a_deg))
        start = InitialState(tuple(phi0), (0.0,) * 5)
        out[a_deg] = {m: simulate(table1, 2, m, initial=start, **TIGHT)
                      for m in ("linear", "paper", "exact")}
    return out


def _rel(runs: dict, x: str, y: str) -> float:
    return float(np.max(np.abs(runs[x].phi - runs[y].phi)) / np.max(np.abs(runs["exact"].phi)))


def test_linear_paper_exact_agree_at_small_amplitude(small_runs):
    a = np.radians(0.01)
    runs = small_runs[0.01]
    assert _rel(runs, "linear", "exact") < 2.0 * a        # O(phi0) relative
    assert _rel(runs, "paper", "exact") < 30.0 * a**2     # O(phi0^2) relative
    assert _rel(runs, "linear", "paper") < 2.0 * a


def test_differences_scale_as_predicted(small_runs):
    lin = _rel(small_runs[0.02], "linear", "exact") / _rel(small_runs[0.01], "linear", "exact")
    pap = _rel(small_runs[0.02], "paper", "exact") / _rel(small_runs[0.01], "paper", "exact")
    assert lin == pytest.approx(2.0, rel=0.05)
    assert pap == pytest.approx(4.0, rel=0.05)


def test_modal_superposition_equals_integrated_linear(table1):
    integ = simulate(table1, 10, "linear", solver=Solver(rtol=1e-12, atol=1e-15), progress=False)
    modal = simulate(table1, 10, "linear", linear_solution="modal", progress=False)
    assert modal.complete and modal.settings["linear_solution"] == "modal"
    np.testing.assert_allclose(modal.phi, integ.phi, rtol=0, atol=1e-9)
    np.testing.assert_allclose(modal.dphi_abs_dtheta, integ.dphi_abs_dtheta, rtol=0, atol=1e-9)


def test_modal_superposition_with_dampers_springs_and_torques(table1):
    # C != 0 takes the complex-mode branch; constant inputs give the particular solution.
    hinges = tuple(chainsat.Hinge(stiffness=0.02 * (k + 1), damping=5.0) for k in range(4))
    sc = chainsat.Spacecraft(table1.bodies, hinges, table1.orbit, table1.initial)
    inputs = Inputs([1e-4, 0, 0, 0, -2e-5], [0, 3e-5, 0, -1e-5, 2e-5])
    integ = simulate(sc, 3, "linear", inputs=inputs, solver=Solver(rtol=1e-12, atol=1e-15),
                     progress=False)
    modal = simulate(sc, 3, "linear", inputs=inputs, linear_solution="modal", progress=False)
    np.testing.assert_allclose(modal.phi, integ.phi, rtol=0, atol=1e-9)
    np.testing.assert_allclose(modal.dphi, integ.dphi, rtol=0, atol=1e-9 * sc.orbit.rate)


@pytest.mark.filterwarnings("ignore:orbit radius")  # radii below the surface on purpose
def test_inverse_square_approaches_exact_as_radius_grows(table1):
    diffs = []
    for radius_km in (10.0, 100.0, 1000.0):
        sc = table1.with_orbit(chainsat.Orbit("radius_km", radius_km))
        ex = simulate(sc, 1, "exact", solver=Solver(rtol=1e-12), progress=False)
        inv = simulate(sc, 1, "inverse-square", solver=Solver(rtol=1e-12), progress=False)
        diffs.append(np.max(np.abs(ex.phi - inv.phi)) / np.max(np.abs(ex.phi)))
        # the inverse-square model conserves its own Jacobi integral
        assert inv.jacobi_drift() < 1e-8
    # first-order convergence in |e|/R: each tenfold radius divides the difference by ~10
    assert diffs[0] / diffs[1] == pytest.approx(10.0, rel=0.15)
    assert diffs[1] / diffs[2] == pytest.approx(10.0, rel=0.15)


def test_paper_literal_route_equals_fast_route(table1):
    # Eq. (45) coded literally vs exact.accelerations(quadratic=False): same equations.
    lit = simulate(table1, OutputTimes(0.2, 50), "paper", solver=Solver(rtol=1e-12),
                   paper_route="literal", progress=False)
    fast = simulate(table1, OutputTimes(0.2, 50), "paper", solver=Solver(rtol=1e-12),
                    progress=False)
    np.testing.assert_allclose(lit.phi, fast.phi, rtol=0, atol=1e-10)


def test_doubling_accuracy_moves_final_state_less_than_stated(table1, exact10):
    # docs/simulation.md states: at the defaults (rtol 1e-10, atol 1e-12) the 10-orbit state of
    # Table 1 is good to 1e-9 rad in angle and 1e-9 in dphi/dtheta.
    finer = simulate(table1, 10, "exact", solver=Solver(rtol=0.5e-10, atol=0.5e-12),
                     progress=False)
    assert np.max(np.abs(finer.phi_abs[-1] - exact10.phi_abs[-1])) < 1e-9
    assert np.max(np.abs(finer.dphi_abs_dtheta[-1] - exact10.dphi_abs_dtheta[-1])) < 1e-9

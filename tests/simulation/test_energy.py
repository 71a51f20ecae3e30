"""The energy report: drift of h where it is conserved, the energy balance where work is done.

The expected values are obtained independently of the code under test. For one rigid body the
Jacobi integral is, up to a constant, E = 1/2 I33 theta'^2 + 3/2 Omega^2 (I22 - I11) sin^2 theta
(tests/simulation/test_single_body.py derives the potential). The work of a constant torque is
exact without quadrature: W = G . (theta(t) - theta(0)) for body torques and tau . (phi(t) -
phi(0)) for hinge torques (phi_n is the angle the hinge torque turns through). A viscous damper
removes d phi_n'^2, which the test integrates itself.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

import chainsat
from chainsat.commands.simulate import summary
from chainsat.linear import linearize
from chainsat.model import InitialState
from chainsat.simulation import Inputs, OutputTimes, Solver, simulate
from tests.simulation.helpers import single_body

pytestmark = pytest.mark.filterwarnings("ignore::chainsat.errors.NonEquilibriumWarning")


def _printed(text: str, label: str) -> float:
    """The number after ``label =`` in a summary."""
    match = re.search(re.escape(label) + r" = (\S+) J", text)
    assert match, text
    return float(match.group(1))


@pytest.mark.parametrize("model", ["exact", "paper"])  # one body: the two models coincide
def test_single_body_balance_against_closed_form(model):
    I11, I22, I33 = 100.0, 300.0, 350.0
    sc = single_body(I11, I22, I33)
    W, G = sc.orbit.rate, 2e-5  # G is about half the peak gravity torque at 3 deg
    res = simulate(sc, OutputTimes(2, 400), model,
                   initial=InitialState((np.radians(3.0),), (0.0,) * sc.n_bodies),
                   inputs=Inputs([G]), solver=Solver(rtol=1e-12, atol=1e-14), progress=False)
    th, dth = res.phi_abs[:, 0], res.dphi_abs[:, 0]
    E = 0.5 * I33 * dth**2 + 1.5 * W**2 * (I22 - I11) * np.sin(th) ** 2
    work = G * (th - th[0])
    assert np.ptp(work) > 0.3 * np.ptp(E)  # the torque does much of the energy exchange
    bal = res.energy_balance()
    assert res.does_work
    np.testing.assert_allclose(bal.delta_h, E - E[0], rtol=0, atol=1e-9 * np.ptp(E))
    np.testing.assert_allclose(bal.work_inputs, work, rtol=0, atol=1e-6 * np.ptp(work))
    np.testing.assert_array_equal(bal.work_dampers, 0.0)
    assert bal.relative_residual < 1e-6
    text = summary(res)
    assert "excitation energy" not in text and "energy balance" in text
    np.testing.assert_allclose(_printed(text, "h(end) - h(0)"), E[-1] - E[0], rtol=1e-4)
    np.testing.assert_allclose(_printed(text, "work done"), work[-1], rtol=1e-4)


def _damped(table1):
    hinges = tuple(chainsat.Hinge(stiffness=0.02, damping=5.0) for _ in range(4))
    return chainsat.Spacecraft(table1.bodies, hinges, table1.orbit, table1.initial)


@pytest.mark.parametrize("model", ["exact", "linear", "inverse-square"])
def test_chain_with_dampers_and_torques_balances(table1, model):
    sc = _damped(table1)
    G = np.array([1e-4, 0.0, 0.0, 0.0, 0.0])
    tau = np.array([0.0, 0.0, 2e-5, 0.0, -1e-5])
    res = simulate(sc, OutputTimes(1, 400), model, inputs=Inputs(G, tau),
                   solver=Solver(rtol=1e-12, atol=1e-14), progress=False)
    work_in = (res.phi_abs - res.phi_abs[0]) @ G + (res.phi - res.phi[0]) @ tau
    loss = cumulative_simpson(5.0 * np.sum(res.dphi[:, 1:] ** 2, axis=1), x=res.t, initial=0.0)
    bal = res.energy_balance()
    scale = max(np.ptp(work_in), loss[-1])
    np.testing.assert_allclose(bal.work_inputs, work_in, rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(bal.work_dampers, -loss, rtol=0, atol=1e-9 * loss[-1])
    # h changes by what the inputs and dampers did (springs are in h)
    np.testing.assert_allclose(bal.delta_h, work_in - loss, rtol=0, atol=1e-6 * scale)
    assert bal.relative_residual < 1e-6
    text = summary(res)
    assert "excitation energy" not in text
    np.testing.assert_allclose(_printed(text, "work done"), work_in[-1] - loss[-1], rtol=1e-4)
    # jacobi_drift stays what it says: the largest change of h, here caused by the dampers
    h = res.jacobi()
    assert res.jacobi_drift(relative=False) == pytest.approx(np.max(np.abs(h - h[0])))


def test_paper_model_residual_is_its_dropped_centripetal_power(table1):
    # Eq. (45) lacks P'(theta'^2) on the left, so its trajectories gain
    # dh/dt = theta' . Q + theta' . P'(theta'^2): the balance residual is the integral of the
    # second term, which the exact model's term list gives sample by sample.
    res = simulate(_damped(table1), OutputTimes(1, 400), "paper",
                   solver=Solver(rtol=1e-12, atol=1e-14), progress=False)
    quad = np.sum(res.dphi_abs * res.rate_terms()["quadratic"], axis=1)
    expected = cumulative_simpson(quad, x=res.t, initial=0.0)
    bal = res.energy_balance()
    assert np.max(np.abs(bal.residual)) > 1e-5 * bal.scale  # the paper model's own drift
    # to 0.1 %, plus the quadrature error of the 2e-4 J of damper work (1e-6 of it)
    np.testing.assert_allclose(bal.residual, expected, rtol=0,
                               atol=1e-3 * np.max(np.abs(expected)) + 1e-6 * bal.scale)
    assert "paper model's own non-conservation" in summary(res)


def test_paper_model_without_inputs_still_reports_its_drift(paper10):
    text = summary(paper10)
    assert not paper10.does_work and "energy balance" not in text
    match = re.search(r"Jacobi integral drift: (\S+) of the excitation energy", text)
    assert match and 1e-5 < float(match.group(1)) < 3e-2


def _off_vertical():
    # mass centres off the local vertical: the equilibrium is not phi = 0
    b0 = chainsat.Body("B0", 300.0, (1000.0, 10000.0, 12000.0), l=(0.75, 0.2, 0.0))
    b1 = chainsat.Body("B1", 30.0, (100.0, 1000.0, 1200.0), c=(0.75, 0.1, 0.0))
    return chainsat.Spacecraft((b0, b1), (chainsat.Hinge(damping=5.0),),
                               chainsat.Orbit("altitude_km", 400.0))


@pytest.mark.parametrize("model", ["linear", "exact"])
def test_start_at_equilibrium_has_no_excitation_energy(model):
    sc = _off_vertical()
    free = chainsat.Spacecraft(sc.bodies, (chainsat.Hinge(),), sc.orbit)
    phi_eq = linearize(free, warn=False).phi_eq
    assert np.max(np.abs(phi_eq)) > 1e-4
    # no dampers: h(0) - h_eq is round-off (it was ~1e-40 J and the drift ratio 3e5)
    res = simulate(free, 1, model,
                   initial=InitialState(tuple(phi_eq), (0.0,) * free.n_bodies),
                   progress=False)
    assert abs(res.excitation_energy) <= res.energy_floor
    assert np.isnan(res.jacobi_drift())
    assert res.jacobi_drift(relative=False) <= res.energy_floor
    line = summary(res).splitlines()[-1]
    assert "J (absolute" in line and "of the excitation energy" not in line
    assert float(line.split()[3]) <= res.energy_floor
    # with a damper at rest in equilibrium nothing is exchanged: an absolute residual, no 0/0
    res = simulate(sc, 1, model, initial=InitialState(tuple(phi_eq), (0.0,) * sc.n_bodies),
                   progress=False)
    assert res.does_work and np.isnan(res.energy_balance().relative_residual)
    assert "no energy was exchanged" in summary(res)

"""Inputs: constant, time-function and feedback torques, hinge springs and dampers.

Each check uses a law the applied torques must obey, derived independently of the code:
static offsets from the paper's literal stiffness (Eq. 55), the angular-momentum balance of the
whole chain (internal hinge torques cancel, so only gravity and external torques change it) and
the energy balance dh/dt = theta' . Q of the Jacobi integral.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

from chainsat.dynamics import exact, paper
from chainsat.errors import ModelError, SimulationError
from chainsat.model import InitialState
from chainsat.simulation import Inputs, OutputTimes, Solver, simulate
from tests.simulation.helpers import single_body


def _static_offset(sc, rhs: np.ndarray) -> np.ndarray:
    # Eq. (57a) at rest: 3 Omega^2 K phi = G_E + G_H in the paper's row convention (Eq. 56):
    # row 0 carries sum_p G_E^p, row m carries sum_(n >= m) G_E^n + G_H^(m-1,m).
    K = paper.stiffness_K(sc.arrays)
    return np.linalg.solve(3.0 * sc.orbit.rate**2 * K, rhs)


@pytest.mark.parametrize(("body", "hinge"), [
    ([2e-5, 0, 0, 0, 0], [0, 0, 0, 0, 0]),     # external torque on B0
    ([0, 0, 0, 0, 0], [0, 0, 1e-5, 0, 0]),     # hinge torque pair at O_2 (B1-B2)
    ([0, 0, 0, 1e-5, 0], [0, 0, 0, 0, -5e-6]),
])
def test_static_offset_matches_eq55_stiffness(table1, body, hinge):
    body, hinge = np.array(body, float), np.array(hinge, float)
    rhs = paper.total_external_torques(body)
    rhs[1:] += hinge[1:]
    phi_s = _static_offset(table1, rhs)
    assert np.max(np.abs(phi_s)) > 1e-5  # a visible offset
    res = simulate(table1, 2, "exact",
                   initial=InitialState(tuple(phi_s), (0.0,) * table1.n_bodies),
                   inputs=Inputs(body, hinge), solver=Solver(rtol=1e-12), progress=False)
    # starting at the linear static offset, only the O(phi_s^2) nonlinearity moves the chain
    assert np.max(np.abs(res.phi - phi_s)) < 1e-3 * np.max(np.abs(phi_s))
    np.testing.assert_array_equal(res.body_torque[0], body)
    np.testing.assert_array_equal(res.hinge_torque[0], hinge[1:])  # one column per hinge


def test_hinge_torques_do_not_change_total_angular_momentum_balance(table1):
    # H = 1^T M(theta) (Omega + theta') is the inertial angular momentum about the mass centre.
    # Lagrange: dH/dt = sum_k (dT/dtheta_k - dV/dtheta_k + Q_k); T and the centrifugal part of
    # V depend on angle differences only, hinge pairs cancel in sum_k Q_k, so
    # dH/dt = -sum_k dV_gg/dtheta_k + sum_p G_E^p whatever the hinge torques do.
    w = table1.orbit.rate

    def hinge(t: float) -> np.ndarray:
        return np.array([0.0, 2e-3 * np.sin(3 * w * t), 0.0, -1e-3, 1e-3 * np.cos(w * t)])

    body = np.array([1e-4, 0.0, 0.0, 0.0, 0.0])
    res = simulate(table1, OutputTimes(2, 1000), "exact", inputs=Inputs(body, hinge),
                   solver=Solver(rtol=1e-12), progress=False)
    assert res.settings["hinge_torque_kind"] == "time"
    pm = exact.PlanarModel.from_arrays(table1.arrays)
    H = np.empty(len(res.t))
    rate = np.empty(len(res.t))
    for k, (th, dth) in enumerate(zip(res.phi_abs, res.dphi_abs, strict=True)):
        P, _ = exact.coupling(pm, th)
        H[k] = np.sum((P + np.diag(table1.arrays.I33)) @ (w + dth))
        rate[k] = -np.sum(exact.gravity_torque_gradient(pm, th)) + body.sum()
    balance = cumulative_simpson(rate, x=res.t, initial=0.0)
    swing = np.ptp(H)
    assert swing > 0.01 * abs(H[0])  # the balance is not trivially zero
    np.testing.assert_allclose(H - H[0], balance, rtol=0, atol=1e-8 * swing)
    # and the hinge torques did act: the hinge angles differ from the run without them
    free = simulate(table1, OutputTimes(2, 1000), "exact", inputs=Inputs(body),
                    solver=Solver(rtol=1e-12), progress=False)
    assert np.max(np.abs(free.phi[:, 2] - res.phi[:, 2])) > 1e-2


def test_feedback_damping_energy_balance(table1):
    # a rate-feedback torque on B0, G = -kd dtheta_0/dt, removes energy at kd theta_0'^2
    kd = 20.0

    def feedback(t: float, phi: np.ndarray, dphi: np.ndarray) -> np.ndarray:
        return np.array([-kd * dphi[0], 0.0, 0.0, 0.0, 0.0])

    res = simulate(table1, OutputTimes(2, 1000), "exact", inputs=Inputs(feedback),
                   solver=Solver(rtol=1e-12), progress=False)
    assert res.settings["body_torque_kind"] == "feedback"
    np.testing.assert_allclose(res.body_torque[:, 0], -kd * res.dphi[:, 0])
    h = res.jacobi()
    loss = cumulative_simpson(kd * res.dphi_abs[:, 0] ** 2, x=res.t, initial=0.0)
    assert loss[-1] > 0.05 * (h[0] - res.jacobi_reference)  # the damping matters
    np.testing.assert_allclose(h - h[0], -loss, rtol=0, atol=1e-6 * loss[-1])


def test_hinge_springs_and_dampers_of_the_model(table1):
    # springs store energy (in h, so h is conserved), dampers dissipate sum_n d_n phi_n'^2
    import chainsat

    springs = tuple(chainsat.Hinge(stiffness=0.05) for _ in range(4))
    sc = chainsat.Spacecraft(table1.bodies, springs, table1.orbit, table1.initial)
    res = simulate(sc, 2, "exact", progress=False)
    assert res.jacobi_drift() < 1e-8
    np.testing.assert_allclose(res.spring_damper_torque, -0.05 * res.phi[:, 1:])
    dampers = tuple(chainsat.Hinge(damping=10.0) for _ in range(4))
    sc = chainsat.Spacecraft(table1.bodies, dampers, table1.orbit, table1.initial)
    res = simulate(sc, OutputTimes(2, 1000), "exact", solver=Solver(rtol=1e-12), progress=False)
    h = res.jacobi()
    loss = cumulative_simpson(10.0 * np.sum(res.dphi[:, 1:] ** 2, axis=1), x=res.t, initial=0.0)
    np.testing.assert_allclose(h - h[0], -loss, rtol=0, atol=1e-6 * loss[-1])


def test_time_function_torque_forced_linear_response():
    # single body, linear model: I33 x'' + k x = G0 sin(w t) from rest has the closed form
    # x = G0 / (I33 (w0^2 - w^2)) (sin w t - (w / w0) sin w0 t).
    sc = single_body(100.0, 300.0, 350.0)
    W = sc.orbit.rate
    w0 = W * np.sqrt(3 * 200.0 / 350.0)
    w, G0 = 0.37 * W, 1e-6
    res = simulate(sc, 3, "linear",
                   initial=InitialState((0.0,), (0.0,) * sc.n_bodies),
                   inputs=Inputs(lambda t: [G0 * np.sin(w * t)]),
                   solver=Solver(rtol=1e-12, atol=1e-16), progress=False)
    t = res.t
    x = G0 / (350.0 * (w0**2 - w**2)) * (np.sin(w * t) - (w / w0) * np.sin(w0 * t))
    np.testing.assert_allclose(res.phi_abs[:, 0], x, rtol=0, atol=1e-9 * np.max(np.abs(x)))


RULE = "must be 0: B0 has no inboard hinge; entry n is the torque at hinge O_n on B_n"


def test_hinge_torque_entry_0_is_refused_not_dropped(table1):
    # [0.1, 0, 0, 0, 0] used to run as if no torque were given
    with pytest.raises(ModelError) as info:
        simulate(table1, 0.1, inputs=Inputs(hinge_torque=[0.1, 0, 0, 0, 0]), progress=False)
    err = info.value
    assert (err.field, err.value, err.rule) == ("hinge_torque[0]", 0.1, RULE)
    # a callable is checked at its first evaluation, before any integration
    calls = []

    def early(t, phi, dphi):
        calls.append(t)
        return [1e-3, 0, 0, 0, 0]

    with pytest.raises(ModelError, match=r"hinge_torque\[0\]"):
        simulate(table1, 0.1, inputs=Inputs(hinge_torque=early), progress=False)
    assert calls == [0.0]
    # ... and one that turns nonzero later fails the run there instead of being dropped
    t_bad = 0.05 * table1.orbit.period

    def late(t):
        return [1e-3 if t > t_bad else 0.0, 0, 0, 0, 0]

    with pytest.raises(SimulationError, match=r"hinge_torque\[0\] = 0\.001") as info:
        simulate(table1, 0.1, inputs=Inputs(hinge_torque=late), progress=False)
    assert 0.0 < info.value.partial.orbits[-1] <= 0.05 + 1e-9  # stopped before it


def test_hinge_torque_entry_n_acts_on_hinge_n(table1):
    # what entry 0 was meant to do must go in entry n: one constant torque at O_1 turns phi_1
    # by the static offset of Eq. (57a) (see test_static_offset_matches_eq55_stiffness), here
    # from rest at phi = 0, so it swings about that offset
    tau = np.array([0.0, 1e-4, 0.0, 0.0, 0.0])
    res = simulate(table1, 0.5,
                   initial=InitialState(tuple(np.zeros(5)), (0.0,) * table1.n_bodies),
                   inputs=Inputs(hinge_torque=tau), progress=False)
    rhs = np.zeros(5)
    rhs[1] = tau[1]
    phi_s = _static_offset(table1, rhs)
    assert np.max(np.abs(res.phi[:, 1])) > 0.5 * abs(phi_s[1])
    np.testing.assert_array_equal(res.hinge_torque[:, 0], 1e-4)  # hinge O_1, B0-B1

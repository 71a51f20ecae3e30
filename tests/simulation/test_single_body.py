"""One rigid body in a circular orbit: the gravity-gradient pendulum, in closed form.

Derivation (independent of the code): for a body with principal moments I11 (along the local
vertical at theta = 0), I22, I33 pitching by theta about the orbit normal, the gravity-gradient
potential in the orbiting frame is V = 3/2 Omega^2 (I11 cos^2 theta + I22 sin^2 theta), so

    I33 theta'' = -dV/dtheta = -(3/2) Omega^2 (I22 - I11) sin 2 theta.

With u = 2 theta this is the pendulum u'' = -w0^2 sin u, w0^2 = 3 Omega^2 sigma,
sigma = (I22 - I11)/I33. Small amplitude: w0/Omega = sqrt(3 sigma) cycles per orbit. From rest at
amplitude theta0 (u0 = 2 theta0) the period is 4 K(k)/w0 with k = sin(u0/2) = sin theta0, i.e.
P/P_orbit = 2 K(m = sin^2 theta0) / (pi sqrt(3 sigma)) (scipy.special.ellipk takes m = k^2).
A constant torque G shifts the equilibrium to sin 2 theta_s = 2 G / (3 Omega^2 (I22 - I11)).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import ellipk

from chainsat.model import InitialState
from chainsat.simulation import Inputs, OutputTimes, Solver, simulate
from tests.simulation.helpers import period, single_body

I11, I22, I33 = 100.0, 300.0, 350.0
SIGMA = (I22 - I11) / I33


@pytest.fixture(scope="module")
def sc():
    return single_body(I11, I22, I33)


def _period_orbits(sc, amp: float) -> float:
    res = simulate(sc, OutputTimes(5, 400), "exact",
                   initial=InitialState((amp,), (0.0,) * sc.n_bodies),
                   solver=Solver(rtol=1e-12), progress=False)
    return period(res.t, res.phi_abs[:, 0], res.dphi_abs[:, 0]) / sc.orbit.period


def test_small_amplitude_libration_frequency(sc):
    # amplitude 1e-3 rad: the amplitude correction K(m)/K(0) - 1 ~ theta0^2/4 = 2.5e-7
    freq = 1.0 / _period_orbits(sc, 1e-3)
    assert freq == pytest.approx(np.sqrt(3.0 * SIGMA), rel=1e-6)


@pytest.mark.parametrize("amp_deg", [30.0, 60.0, 85.0])
def test_large_amplitude_period_is_elliptic_integral(sc, amp_deg: float):
    theta0 = np.radians(amp_deg)
    expected = 2.0 * ellipk(np.sin(theta0) ** 2) / (np.pi * np.sqrt(3.0 * SIGMA))
    assert _period_orbits(sc, theta0) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("model", ["paper", "inverse-square"])
def test_other_models_same_pendulum(sc, model: str):
    # one body: no relative rates, so paper == exact; inverse-square differs by O(size/R) ~ 0
    theta0 = np.radians(60.0)
    res = simulate(sc, OutputTimes(3, 400), model,
                   initial=InitialState((theta0,), (0.0,) * sc.n_bodies),
                   solver=Solver(rtol=1e-12), progress=False)
    expected = 2.0 * ellipk(np.sin(theta0) ** 2) / (np.pi * np.sqrt(3.0 * SIGMA))
    got = period(res.t, res.phi_abs[:, 0], res.dphi_abs[:, 0]) / sc.orbit.period
    assert got == pytest.approx(expected, rel=1e-8)


def test_constant_torque_static_offset(sc):
    w = sc.orbit.rate
    G = 0.2 * 1.5 * w**2 * (I22 - I11)  # 20 % of the largest restoring torque
    theta_s = 0.5 * np.arcsin(2.0 * G / (3.0 * w**2 * (I22 - I11)))
    # starting at the predicted offset, at rest, the body stays there
    res = simulate(sc, 3, "exact",
                   initial=InitialState((theta_s,), (0.0,) * sc.n_bodies),
                   inputs=Inputs([G]), solver=Solver(rtol=1e-12), progress=False)
    assert np.max(np.abs(res.phi_abs[:, 0] - theta_s)) < 1e-9
    # from theta = 0 it swings between 0 and the turning point where V(theta) - G theta = V(0)
    def energy(x: float) -> float:
        return 1.5 * w**2 * (I22 - I11) * np.sin(x) ** 2 - G * x

    turn = brentq(energy, theta_s, np.pi / 2 - 1e-9)
    res0 = simulate(sc, OutputTimes(3, 2000), "exact",
                    initial=InitialState((0.0,), (0.0,) * sc.n_bodies),
                    inputs=Inputs([G]), solver=Solver(rtol=1e-12), progress=False)
    assert np.max(res0.phi_abs[:, 0]) == pytest.approx(turn, rel=1e-6)
    assert np.min(res0.phi_abs[:, 0]) == pytest.approx(0.0, abs=1e-9)
    # the small-torque limit is the linear stiffness 3 Omega^2 (I22 - I11)
    g_small = 1e-3 * G
    lin = simulate(sc, 1, "linear",
                   initial=InitialState((g_small / (3 * w**2 * (I22 - I11)),), (0.0,)),
                   inputs=Inputs([g_small]), progress=False)
    assert np.ptp(lin.phi_abs[:, 0]) < 1e-15


def test_spectrum_peak_is_libration_frequency(sc):
    res = simulate(sc, OutputTimes(40, 20), "linear",
                   initial=InitialState((1e-3,), (0.0,) * sc.n_bodies),
                   progress=False)
    (freq, amp), = res.spectrum_peaks(1)[0]
    assert freq == pytest.approx(np.sqrt(3.0 * SIGMA), abs=2e-3)
    assert amp == pytest.approx(np.degrees(1e-3), rel=0.02)

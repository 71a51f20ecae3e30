"""Hinge constraint forces: Eq. (31) coded literally vs Newton-Euler of the outboard sub-chain.

Eq. (31) neglects the terms quadratic in the rates, as the paper model does. Two comparisons:
along a ``paper`` trajectory the Newton-Euler force without centripetal terms must equal
Eq. (31); along an ``exact`` trajectory the full Newton-Euler force must equal Eq. (31) plus the
missing centripetal term. Finally the Newton-Euler forces must close every body's rotational
equation about its own mass centre (Euler's law with Eq. (8)'s gravity torque), which checks
them against the dynamics rather than against each other.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import chainsat
from chainsat.simulation import Inputs, OutputTimes, Solver, hinge_loads, simulate
from tests.strategies import chains


@pytest.fixture(scope="module")
def short_runs(table1):
    runs = {m: simulate(table1, OutputTimes(2, 40), m, solver=Solver(rtol=1e-12), progress=False)
            for m in ("paper", "exact")}
    # with external and hinge torques, springs and dampers as well
    hinges = tuple(chainsat.Hinge(stiffness=0.01, damping=2.0) for _ in range(4))
    sc = chainsat.Spacecraft(table1.bodies, hinges, table1.orbit, table1.initial)
    runs["forced"] = simulate(sc, OutputTimes(2, 40), "exact",
                              inputs=Inputs([1e-3, 0, -2e-4, 0, 1e-4],
                                            lambda t, p, dp: [0, -0.01 * p[1], 1e-4, 0, 0]),
                              solver=Solver(rtol=1e-12), progress=False)
    return runs


def test_eq31_equals_newton_euler_along_paper_trajectory(table1, short_runs):
    res = short_runs["paper"]
    ne = hinge_loads.newton_euler_forces(table1.arrays, res.phi_abs, res.dphi_abs,
                                         res.ddphi_abs, quadratic=False)
    scale = np.max(np.abs(ne))
    assert scale > 1e-4  # N: the forces are not trivially zero
    np.testing.assert_allclose(res.hinge_force_eq31, ne, rtol=0, atol=1e-12 * scale)


def test_exact_newton_euler_is_eq31_plus_centripetal(table1, short_runs):
    res = short_runs["exact"]
    extra = hinge_loads.centripetal_forces(table1.arrays, res.phi_abs, res.dphi_abs)
    scale = np.max(np.abs(res.hinge_force_newton_euler))
    assert np.max(np.abs(extra)) > 1e-3 * scale  # the omitted term is visible at 2.5 deg
    np.testing.assert_allclose(res.hinge_force_newton_euler, res.hinge_force_eq31 + extra,
                               rtol=0, atol=1e-12 * scale)


def _rot(a: np.ndarray) -> np.ndarray:
    cs, sn = np.cos(a), np.sin(a)
    return np.array([[cs, -sn], [sn, cs]])


def _cross(r: np.ndarray, f: np.ndarray) -> float:
    return float(r[0] * f[1] - r[1] * f[0])


@pytest.mark.parametrize("run", ["exact", "forced"])
def test_newton_euler_forces_close_each_body_rotation(table1, short_runs, run):
    # I33_n theta_n'' = 3 Omega^2 (t1 x I_n t1) . t3 + r_in x F_in + r_out x F_out + hinge
    # torques, r_in = -R_n c_n (to O_n), r_out = R_n (l_n - c_n) (to O_(n+1)), F_in =
    # F_H^(n-1,n), F_out = -F_H^(n,n+1).
    res = short_runs[run]
    a = res.spacecraft.arrays
    w = a.omega
    F = res.hinge_force_newton_euler
    n = a.n
    worst, scale = 0.0, 0.0
    for k in range(len(res.t)):
        tau = np.r_[0.0, res.hinge_torque[k] + res.spring_damper_torque[k]]  # B0: no hinge
        for b in range(n):
            R = _rot(res.phi_abs[k, b])
            A = R @ a.Ip[b] @ R.T
            torque = 3.0 * w**2 * A[1, 0] + res.body_torque[k, b] + tau[b]
            if b > 0:
                torque += _cross(-R @ a.c[b], F[k, b - 1])
            if b < n - 1:
                torque += _cross(R @ (a.l[b] - a.c[b]), -F[k, b])
                torque -= tau[b + 1]
            lhs = a.I33[b] * res.ddphi_abs[k, b]
            worst = max(worst, abs(lhs - torque))
            scale = max(scale, abs(lhs))
    assert scale > 0.0
    assert worst < 1e-9 * scale


@given(chain=chains(min_bodies=2, max_bodies=5), seed=st.integers(0, 2**32 - 1))
def test_eq31_kinematic_identity_random_chains(chain, seed):
    # Both sides are linear in the accelerations, so the identity holds at any state and any
    # accelerations, also for mass centres off the local vertical.
    rng = np.random.default_rng(seed)
    n = chain.n_bodies
    w = chain.orbit.rate
    phi = rng.uniform(-1.0, 1.0, (3, n))
    dphi = rng.uniform(-0.5, 0.5, (3, n)) * w
    ddphi = rng.uniform(-0.5, 0.5, (3, n)) * w**2
    eq31 = hinge_loads.eq31_forces(chain.arrays, phi, dphi, ddphi)
    ne = hinge_loads.newton_euler_forces(chain.arrays, np.cumsum(phi, 1), np.cumsum(dphi, 1),
                                         np.cumsum(ddphi, 1), quadratic=False)
    scale = np.max(np.abs(ne)) + 1e-300
    np.testing.assert_allclose(eq31, ne, rtol=0, atol=1e-10 * scale)


def _eq31_per_sample(arrays, phi, dphi, ddphi):
    """Eq. (31) sample by sample from the literal per-sample geometry of Eqs. (23), (49), (50)."""
    from chainsat.dynamics import exact, paper

    nt, n = phi.shape
    N = n - 1
    m = arrays.m.sum()
    w = arrays.omega
    e = exact.mass_centres(arrays.m, arrays.l, arrays.c, np.cumsum(phi, axis=1))
    out = np.zeros((nt, N, 2))
    for k in range(nt):
        g = paper.geometry(arrays, phi[k])
        for i in range(N):
            Mp = g.M[i] - g.mu[i] * g.M[0] / m
            delta = sum((paper.H2(i - q) * arrays.m[q] * e[k, q] for q in range(1, N + 1)),
                        np.zeros(2))
            f = ddphi[k] @ np.stack([Mp[:, 1], -Mp[:, 0]], axis=-1) + 2 * w * dphi[k] @ Mp[:, :2]
            f[0] -= 3.0 * w**2 * delta[0]
            out[k, i] = f
    return out


@given(chain=chains(min_bodies=1, max_bodies=6), seed=st.integers(0, 2**32 - 1))
def test_eq31_over_time_equals_the_literal_sums(chain, seed):
    # the time-vectorized Eq. (31) against the paper's sums evaluated one sample at a time
    rng = np.random.default_rng(seed)
    n = chain.n_bodies
    w = chain.orbit.rate
    phi = rng.uniform(-3.0, 3.0, (4, n))
    dphi = rng.uniform(-1.0, 1.0, (4, n)) * w
    ddphi = rng.uniform(-1.0, 1.0, (4, n)) * w**2
    fast = hinge_loads.eq31_forces(chain.arrays, phi, dphi, ddphi)
    ref = _eq31_per_sample(chain.arrays, phi, dphi, ddphi)
    assert fast.shape == (4, n - 1, 2)
    scale = np.abs(ref).max(initial=0.0) + 1e-300
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-12 * scale)

"""Linear model and modal analysis: closed forms, invariants and a peer tool."""

from __future__ import annotations

import dataclasses
import warnings

import control
import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st

import chainsat
from chainsat import batch, modal
from chainsat.dynamics import paper
from chainsat.errors import ChainsatWarning, NonEquilibriumWarning, UnstableConfigurationWarning
from chainsat.model import Hinge
from tests.strategies import chains, make_chain


def test_single_body_pitch_libration_frequency():
    """A single rigid body librates at sqrt(3 (I22 - I11) / I33) cycles per orbit."""
    I11, I22, I33 = 300.0, 900.0, 1100.0
    sc = make_chain([50.0], [[I11, I22, I33]], [(0.0, 0.0)], [(0.0, 0.0)], omega=1.2e-3)
    res = chainsat.linearize(sc).modes()
    expected = np.sqrt(3.0 * (I22 - I11) / I33)
    assert res.cycles_per_orbit[0] == pytest.approx(expected, rel=1e-13)
    assert res.rad_per_s[0] == pytest.approx(expected * 1.2e-3, rel=1e-13)
    assert res.period_s[0] == pytest.approx(2 * np.pi / (expected * 1.2e-3), rel=1e-13)
    assert res.stable


def test_two_body_closed_form():
    """Two bodies: M and K equal the corrected closed form of Eq. (58)-(59) (errata E2)."""
    m0, m1, l0, c1 = 300.0, 30.0, 0.75, 2.0
    I0, I1 = (1000.0, 10000.0, 11500.0), (100.0, 2000.0, 2100.0)
    sc = make_chain([m0, m1], [I0, I1], [(l0, 0.0), (0.0, 0.0)], [(0.0, 0.0), (c1, 0.0)])
    lin = chainsat.linearize(sc)
    M, K = paper.two_body_corrected(m0, m1, l0, c1, I0, I1)
    np.testing.assert_allclose(lin.M, M, rtol=1e-13)
    np.testing.assert_allclose(lin.K_paper, K, rtol=1e-13)
    # The stiffness printed in Eq. (59) is not what Eq. (55) gives (K00 and K01 = K11 differ).
    _, K59 = paper.two_body_eq59(m0, m1, l0, c1, I0, I1)
    K55 = paper.stiffness_K(sc.arrays)
    np.testing.assert_allclose(K55, K, rtol=1e-13)
    assert abs(K59[0, 0] - K[0, 0]) > 1.0 and abs(K59[0, 1] - K[0, 1]) > 1.0


def test_table1_matrices_two_routes_and_symmetry(table1):
    """For Table 1, Eq. (57) and the linearization of route 2 agree; M SPD, K SPD."""
    lin = chainsat.linearize(table1)
    M57, K57 = paper.linear_model_57(table1.arrays)
    np.testing.assert_allclose(lin.M, M57, rtol=1e-12)
    np.testing.assert_allclose(lin.K, K57, rtol=1e-12)
    assert np.linalg.eigvalsh(lin.M)[0] > 0 and lin.is_statically_stable()
    np.testing.assert_array_equal(lin.G, 0.0)


@given(chains(aligned=True, max_bodies=5))
def test_modes_invariants(sc):
    """Energy shares sum to one; shapes are M-orthogonal; frequencies solve det(K - w^2 M) = 0."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnstableConfigurationWarning)
        lin = chainsat.linearize(sc)
    res = lin.modes()
    np.testing.assert_allclose(res.energy_share.sum(axis=1), 1.0, rtol=1e-12)
    assert np.all(res.energy_share >= -1e-15)
    X = res.shapes
    G = X.T @ lin.M @ X
    np.testing.assert_allclose(G - np.diag(np.diag(G)), 0.0, atol=1e-9 * np.max(np.abs(G)))
    for k, lam in enumerate(res.eigenvalues):
        w2 = lam * lin.omega**2
        r = (lin.K - w2 * lin.M) @ X[:, k]
        assert np.linalg.norm(r) <= 1e-9 * np.linalg.norm(lin.K) * np.linalg.norm(X[:, k])
    ev = np.linalg.eigvalsh(lin.K)
    if abs(ev[0]) > 1e-9 * np.max(np.abs(ev)):  # a neutral direction (zero to round-off,
        assert res.stable == bool(ev[0] > 0)   # e.g. bodies with I11 = I22) has no sign
    else:
        assert not res.stable


def test_damped_modes_match_python_control():
    """With hinge dampers and springs, damped frequencies and ratios equal control.damp."""
    sc = make_chain([300.0, 30.0, 30.0],
                    [[1000.0, 10000.0, 11000.0], [100.0, 1000.0, 1100.0], [100, 1250, 1350]],
                    [(0.75, 0.0), (1.5, 0.0), (0.0, 0.0)], [(0, 0), (0.75, 0.0), (0.75, 0.0)],
                    omega=1.1e-3, springs=[0.02, 0.01], dampers=[3.0, 1.0])
    lin = chainsat.linearize(sc)
    res = lin.modes()
    A, B = lin.state_matrices()
    wn, zeta, _ = control.damp(control.ss(A, B, np.eye(A.shape[0]), 0), doprint=False)
    # control.damp gives natural frequencies |lambda|; damped frequency = wn sqrt(1 - zeta^2)
    order = np.argsort(wn)[::2]
    wd = wn[order] * np.sqrt(1 - zeta[order] ** 2)
    np.testing.assert_allclose(res.damped_cycles_per_orbit, wd / lin.omega, rtol=1e-8)
    np.testing.assert_allclose(res.damping_ratio, zeta[order], rtol=1e-8)
    assert np.all(res.damping_ratio > 0)


def test_damped_table1_modes_match_python_control_one_pair_per_mode(table1):
    """Table 1 with dampers 0.2, 0.9, 1.0, 0.3 N m s/rad: the most-resembling-mode rule gave
    two of its five modes no root pair (NaN). Every mode gets one conjugate pair now, and the
    set of (damped frequency, damping ratio) is control.damp's, pair by pair."""
    hinges = tuple(dataclasses.replace(h, damping=d)
                   for h, d in zip(table1.hinges, (0.2, 0.9, 1.0, 0.3), strict=True))
    lin = chainsat.linearize(dataclasses.replace(table1, hinges=hinges))
    res = lin.modes()
    A, B = lin.state_matrices()
    wn, zeta, _ = control.damp(control.ss(A, B, np.eye(A.shape[0]), 0), doprint=False)
    assert np.all(zeta < 1)  # five conjugate pairs, each listed twice by control.damp
    peer = sorted(zip(wn * np.sqrt(1 - zeta**2) / lin.omega, zeta, strict=True))[::2]
    ours = sorted(zip(res.damped_cycles_per_orbit, res.damping_ratio, strict=True))
    np.testing.assert_allclose(np.array(ours), np.array(peer), rtol=1e-8)
    assert res.kinds == ["oscillatory"] * 5 and res.stable


@st.composite
def _damped_chains(draw):
    """Random planar chains (on the vertical or off it) with random springs and dampers,
    from none to heavily overdamped."""
    base = draw(chains(min_bodies=2, max_bodies=5, aligned=draw(st.booleans())))
    hinges = tuple(Hinge(draw(st.sampled_from([0.0, 1e-4, 3e-3])),
                         draw(st.one_of(st.just(0.0), st.floats(1e-4, 20.0))))
                   for _ in range(base.n_bodies - 1))
    return dataclasses.replace(base, hinges=hinges)


@settings(max_examples=60)
@given(_damped_chains())
def test_every_damped_planar_mode_gets_two_roots(sc):
    """One-to-one pairing: the roots given to the modes are the state matrix's eigenvalues
    (scipy.linalg.eigvals) each exactly once, two per mode, a conjugate pair together; so
    no mode with positive stiffness lacks a damped frequency or damping ratio, and a mode's
    two roots have the product w_n^2 and sum -2 zeta w_n its numbers say."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ChainsatWarning)
            lin = chainsat.linearize(sc, warn=False)
    except RuntimeError:  # no equilibrium found from phi = 0
        assume(False)
    res = lin.modes()
    A, _ = lin.state_matrices()
    lam, V = np.linalg.eig(A)
    roots = modal.mode_roots(lam[None], V[None], lin.M[None], res.shapes[None],
                             res.eigenvalues[None])[0]
    peer = scipy.linalg.eigvals(A)
    scale = max(float(np.abs(peer).max()), lin.omega)
    # equal multisets: the closest one-to-one matching leaves no root more than round-off away
    gap = np.abs(roots.ravel()[:, None] - peer[None, :])
    rows, cols = scipy.optimize.linear_sum_assignment(gap)
    assert len(rows) == len(peer) and gap[rows, cols].max() <= 1e-9 * scale
    for r0, r1 in roots:  # a pair about zero (a neutral mode) may be either, to round-off
        assert (r0.imag == 0 and r1.imag == 0) or r0 == np.conj(r1) or max(
            abs(r0), abs(r1)) < 1e-6 * scale
    positive = (res.eigenvalues > 1e-9 * max(1.0, np.abs(res.eigenvalues).max()))
    assert np.all(np.isfinite(res.damped_cycles_per_orbit[positive]))
    assert np.all(np.isfinite(res.damping_ratio[positive]))
    damped = np.any(lin.C)
    event("dampers" if damped else "no dampers")
    if damped:
        wn = np.sqrt(np.real(roots[positive, 0] * roots[positive, 1]))
        zeta = res.damping_ratio[positive]
        np.testing.assert_allclose(-2 * zeta * wn, np.real(roots.sum(axis=1))[positive],
                                   rtol=1e-9, atol=1e-12 * scale)
        wd = np.abs(roots.imag).max(axis=1)[positive] / lin.omega
        np.testing.assert_allclose(res.damped_cycles_per_orbit[positive], wd, rtol=1e-12)


def test_divergent_hinge_with_a_damper_grows_at_the_damped_root():
    """m x'' + d x' - k x = 0: the growth is the positive root (-d + sqrt(d^2 + 4 k m)) / (2m)
    of the full model, not the undamped sqrt(k / m)."""
    m, d, k, omega = 2.0, 0.3, 0.05, 0.01
    lin = chainsat.LinearModel(
        body_names=["a"], omega=omega, phi_eq=np.zeros(1), M=np.array([[m]]),
        C=np.array([[d]]), G=np.zeros((1, 1)), K=np.array([[-k]]),
        K_gravity=np.array([[-k]]), B=np.eye(1))
    res = lin.modes()
    root = (-d + np.sqrt(d * d + 4 * k * m)) / (2 * m)
    assert res.kinds == ["divergent"] and res.unstable_modes == [0]
    assert res.growth[0] == pytest.approx(root / omega, rel=1e-12)
    assert root < np.sqrt(k / m)  # the damper slows the divergence
    assert np.isnan(res.damped_cycles_per_orbit[0]) and np.isnan(res.damping_ratio[0])
    assert f"{1 / (2 * np.pi * root / omega):.3g} orbits" in res.verdict()


def test_divergent_damped_pair_grows_at_the_roots_of_its_characteristic_polynomial():
    """Two bodies with l_0 = c_1 = 0 and (I22 - I11) / I33 = r = -0.6 both, a spring k and a
    damper d: theta_0 = theta_1 diverges undamped, as sqrt(-3 r) per radian; the hinge
    coordinate obeys q'' + d mu q' + (3 r Omega^2 + k mu) q = 0 (mu = 1/I33_0 + 1/I33_1), and
    grows at its positive root. The batched modes agree."""
    omega, k, d = 1.1e-3, 1e-4, 0.5
    bodies = (chainsat.Body("B0", 200.0, (1600.0, 1000.0, 1000.0)),
              chainsat.Body("B1", 50.0, (340.0, 100.0, 400.0)))
    sc = chainsat.Spacecraft(bodies, (Hinge(k, d),), chainsat.Orbit.from_rate(omega))
    mu = 1 / 1000 + 1 / 400
    w2 = -1.8 * omega**2 + k * mu
    q_root = (-d * mu + np.sqrt((d * mu) ** 2 - 4 * w2)) / 2
    expect = np.sort([np.sqrt(1.8), q_root / omega])
    with pytest.warns(UnstableConfigurationWarning):
        res = chainsat.linearize(sc).modes()
    assert res.kinds == ["divergent", "divergent"]
    np.testing.assert_allclose(np.sort(res.growth), expect, rtol=1e-9)
    np.testing.assert_allclose(res.eigenvalues, [-1.8, w2 / omega**2], rtol=1e-9)
    got = batch.quadratic_modes(batch.BatchArrays.stack([sc.arrays]))
    np.testing.assert_allclose(np.sort(got.growth[0]), expect, rtol=1e-9)
    assert got.verdict[0] == "divergence"


@pytest.mark.parametrize("units", [1e-9, 1.0, 1e6])
def test_damping_counts_whatever_the_units(units):
    """m x'' + d x' + k x = 0 with zeta = 0.1 gives zeta = d / (2 sqrt(k m)) = 0.1 however the
    model is scaled (a tiny body's d = 2e-19 N m s/rad is no round-off), and the damping
    one part in 1e13 of that is zero."""
    m, k, omega = 1e-6 * units, 1e-12 * units, 1e-3
    for d, zeta in ((0.2 * np.sqrt(k * m), 0.1), (2e-14 * np.sqrt(k * m), 0.0)):
        lin = chainsat.LinearModel(
            body_names=["a"], omega=omega, phi_eq=np.zeros(1), M=np.array([[m]]),
            C=np.array([[d]]), G=np.zeros((1, 1)), K=np.array([[k]]),
            K_gravity=np.array([[k]]), B=np.eye(1))
        res = lin.modes()
        assert res.damping_ratio[0] == pytest.approx(zeta, rel=1e-12, abs=0.0)
        wd = np.sqrt(k / m) * np.sqrt(1 - zeta**2) / omega
        assert res.damped_cycles_per_orbit[0] == pytest.approx(wd, rel=1e-12)
        assert modal.negligible_damping(lin.M, lin.C, lin.G, lin.K, omega) == (zeta == 0.0)


def test_equilibrium_of_a_flat_potential_and_a_singular_hessian(monkeypatch):
    """One body with I11 = I22 has a constant potential: every angle is an equilibrium, the
    search returns its start. A Hessian that is singular where the gradient is not raises
    the documented RuntimeError, naming it, instead of numpy's LinAlgError."""
    flat = make_chain([50.0], [[2.0, 2.0, 3.0]], [(0.0, 0.0)], [(0.0, 0.0)])
    np.testing.assert_array_equal(chainsat.linear.equilibrium(flat), [0.0])
    off = make_chain([100.0, 20.0], [[200.0, 900.0, 1000.0], [50.0, 400.0, 420.0]],
                     [(1.0, 0.6), (0, 0)], [(0, 0), (1.5, -0.2)])
    monkeypatch.setattr(chainsat.dynamics.exact, "potential_hessian",
                        lambda model, theta: np.zeros((len(theta), len(theta))))
    with pytest.raises(RuntimeError, match="Hessian of the potential is singular"):
        chainsat.linear.equilibrium(off)


def test_unstable_configuration_warns_and_names_mode():
    """A body with I11 > I22 on the vertical is statically unstable: warning and verdict."""
    sc = make_chain([100.0], [[900.0, 300.0, 1100.0]], [(0.0, 0.0)], [(0.0, 0.0)])
    with pytest.warns(UnstableConfigurationWarning, match="not positive definite"):
        lin = chainsat.linearize(sc)
    res = lin.modes()
    assert not res.stable and res.unstable_modes == [0]
    assert res.eigenvalues[0] == pytest.approx(3.0 * (300.0 - 900.0) / 1100.0, rel=1e-12)
    assert "UNSTABLE" in res.verdict()


def test_off_vertical_chain_warns_and_linearizes_about_equilibrium():
    """Mass centres off the vertical: phi = 0 is not an equilibrium; the found one is."""
    sc = make_chain([100.0, 20.0], [[200.0, 900.0, 1000.0], [50.0, 400.0, 420.0]],
                    [(1.0, 0.6), (0, 0)], [(0, 0), (1.5, -0.2)])
    with pytest.warns(NonEquilibriumWarning, match="not an equilibrium"):
        lin = chainsat.linearize(sc)
    assert np.max(np.abs(lin.phi_eq)) > 1e-3
    # At the equilibrium the gravity torques vanish (checked through the paper's Eq. 45).
    f = paper.eq45_matrices(sc.arrays, lin.phi_eq)[2]
    assert np.max(np.abs(f)) < 1e-12 * sc.arrays.omega**2 * 1e3


def test_gyroscopic_stabilization_verdict_matches_closed_form():
    """x'' + G x' - k x = 0 with G = [[0, -g], [g, 0]] is stable iff g > 2 sqrt(k)."""
    k = 0.25
    for g, expect in ((1.2, True), (0.8, False)):
        lin = chainsat.LinearModel(
            body_names=["a", "b"], omega=1.0, phi_eq=np.zeros(2), M=np.eye(2),
            C=np.zeros((2, 2)), G=np.array([[0.0, -g], [g, 0.0]]), K=-k * np.eye(2),
            K_gravity=-k * np.eye(2), B=np.eye(2))
        res = lin.modes()
        assert not res.stable
        assert res.gyroscopically_stable is expect
        assert ("gyroscopically stable" in res.verdict()) is expect


def test_overdamped_and_divergent_modes_closed_form():
    """One damped hinge dof x'' + c x' + k x = 0 (c, k per unit inertia): both regimes.

    A two-body chain whose main body is pinned by a huge inertia leaves the arm's hinge
    mode as a single oscillator; compare zeta = c / (2 sqrt(k)) from its own M, C, K.
    """
    for damping in (0.001, 5.0):  # under- and overdamped
        sc = make_chain([1e6, 5.0], [[1e9, 2e9, 3e9], [1.0, 2.0, 2.5]],
                        [(1.0, 0.0), (0.0, 0.0)], [(0.0, 0.0), (0.5, 0.0)], omega=1e-3,
                        springs=[0.01], dampers=[damping])
        lin = chainsat.linearize(sc)
        res = lin.modes()
        k = int(np.argmax(res.energy_share[:, 1]))  # the arm's mode
        # reduce to the hinge coordinate with B0 fixed (B0 is 1e9 times heavier)
        m11, c11, k11 = lin.M[1, 1], lin.C[1, 1], lin.K[1, 1]
        wn = np.sqrt(k11 / m11)
        z = c11 / (2 * np.sqrt(k11 * m11))
        assert res.damping_ratio[k] == pytest.approx(z, rel=1e-4)
        wd = wn * np.sqrt(max(0.0, 1 - z * z)) / lin.omega
        assert res.damped_cycles_per_orbit[k] == pytest.approx(wd, rel=1e-4, abs=1e-9)

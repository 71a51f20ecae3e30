"""Batched modal analysis against chainsat.linearize(...).modes(), chain by chain."""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, event, given
from hypothesis import strategies as st

import chainsat
from chainsat import batch
from chainsat.errors import ChainsatWarning
from chainsat.model import Body, Hinge, Orbit, Spacecraft
from tests.strategies import chains

TABLE1 = Path(__file__).resolve().parents[1] / "examples" / "table1.toml"


def _random_spacecraft(rng: np.random.Generator, n: int, vertical: bool) -> Spacecraft:
    bodies = []
    for k in range(n):
        i11, i22 = rng.uniform(1, 50, 2)
        i12 = 0.0 if vertical else rng.uniform(-0.3, 0.3) * min(i11, i22)
        l = [rng.uniform(0.5, 2.0), 0.0 if vertical else rng.normal(scale=0.3), 0.0]
        c = [0.0, 0.0, 0.0] if k == 0 else [rng.uniform(0.2, 1.5),
                                             0.0 if vertical else rng.normal(scale=0.3), 0.0]
        inertia = ((i11, i12, 0.0), (i12, i22, 0.0), (0.0, 0.0, i11 + i22))
        bodies.append(Body(f"B{k}", rng.uniform(1, 50), inertia, l, c))
    hinges = [Hinge(rng.uniform(0, 1e-3), rng.uniform(0, 1e-2)) for _ in range(n - 1)]
    return Spacecraft(tuple(bodies), tuple(hinges), Orbit("altitude_km", rng.uniform(300, 900)))


@pytest.mark.parametrize("vertical", [True, False])
def test_matches_linearize_chain_by_chain(vertical: bool) -> None:
    rng = np.random.default_rng(5 if vertical else 6)
    craft = [_random_spacecraft(rng, 5, vertical) for _ in range(6)]
    phi = rng.normal(scale=0.2, size=(6, 5))
    b = batch.BatchArrays.stack([sc.arrays for sc in craft])
    M, K = batch.matrices(b, phi)
    res = batch.modes(b, phi, stiffness=True)
    for i, sc in enumerate(craft):
        lin = chainsat.linearize(sc, phi=phi[i], warn=False)
        np.testing.assert_allclose(M[i], lin.M, rtol=1e-12, atol=1e-12 * np.abs(lin.M).max())
        np.testing.assert_allclose(K[i], lin.K, rtol=1e-10, atol=1e-10 * np.abs(lin.K).max())
        ref = lin.modes().eigenvalues
        np.testing.assert_allclose(res.eigenvalues[i], ref, rtol=1e-9,
                                   atol=1e-9 * np.abs(ref).max())
        assert res.stiffness_min[i] == pytest.approx(np.linalg.eigvalsh(lin.K)[0], rel=1e-9,
                                                     abs=1e-12)
        assert np.sign(res.stiffness_min[i]) == np.sign(res.eigenvalues[i, 0])


def test_table1_frequencies_and_chunking() -> None:
    sc = chainsat.load(TABLE1)
    b = batch.BatchArrays.repeat(sc.arrays, 7)
    b.m[:, 1] *= np.linspace(0.5, 2.0, 7)
    whole = batch.modes(b)
    pieces = batch.modes(b, chunk=3)
    np.testing.assert_array_equal(whole.eigenvalues, pieces.eigenvalues)
    first = chainsat.linearize(sc.with_initial(None)).modes()
    b1 = batch.BatchArrays.repeat(sc.arrays, 1)
    np.testing.assert_allclose(batch.modes(b1).cycles_per_orbit[0], first.cycles_per_orbit,
                               rtol=1e-10)
    assert bool(batch.modes(b1).stable[0]) == first.stable


def test_stack_rejects_mixed_sizes() -> None:
    sc = chainsat.load(TABLE1)
    small = Spacecraft(sc.bodies[:2], sc.hinges[:1], sc.orbit)
    with pytest.raises(chainsat.ModelError, match="same number of bodies"):
        batch.BatchArrays.stack([sc.arrays, small.arrays])


def _modal_fields(res):
    """The per-mode numbers of a ModalResult, as quadratic_modes reports them."""
    bad = res.unstable_modes
    verdict = ("stable" if res.stable
               else "flutter" if any(res.kinds[k] == "flutter" for k in bad)
               else "divergence" if bad else "neutral" if "neutral" in res.kinds
               else "gyroscopically stable")
    return (res.eigenvalues, res.damped_cycles_per_orbit, res.damping_ratio, res.growth,
            list(res.kinds), verdict)


def assert_same_modes(got: batch.BatchModalResult, i: int, ref) -> None:
    """Chain i of a batched result against ``chainsat.linearize(chain).modes()``: equal
    verdicts and kinds, equal NaN patterns, numbers to round-off (the damped frequency near
    critical damping, where |Im l| goes as the square root of a perturbation, to 1e-6)."""
    ev, damped, zeta, growth, kinds, verdict = _modal_fields(ref)
    assert got.verdict[i] == verdict
    assert list(got.kinds[i]) == kinds
    scale = max(1.0, float(np.abs(ev).max()))
    np.testing.assert_allclose(got.eigenvalues[i], ev, rtol=1e-8, atol=1e-10 * scale)
    wn = np.sqrt(scale)
    np.testing.assert_allclose(got.damped_cycles_per_orbit[i], damped, rtol=1e-6,
                               atol=1e-6 * wn)
    np.testing.assert_allclose(got.damping_ratio[i], zeta, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(got.growth[i], growth, rtol=1e-7, atol=1e-9 * wn)


@st.composite
def _damped_chains(draw):
    """Three chains of one random geometry (off the vertical or on it) with random springs
    and dampers: from none to heavily overdamped (zeta ~ d / (2 I w) reaches ~10)."""
    aligned = draw(st.booleans())
    base = draw(chains(min_bodies=1 if aligned else 2, max_bodies=4, aligned=aligned))
    n = base.n_bodies
    out = []
    for _ in range(3):
        springs = [draw(st.sampled_from([0.0, 1e-4, 3e-3])) for _ in range(n - 1)]
        dampers = [draw(st.one_of(st.just(0.0), st.floats(1e-4, 20.0))) for _ in range(n - 1)]
        hinges = tuple(Hinge(k, d) for k, d in zip(springs, dampers, strict=True))
        out.append(dataclasses.replace(base, hinges=hinges))
    return out


@given(_damped_chains())
def test_quadratic_modes_equal_linearize_modes_with_dampers_and_gyroscopic_coupling(crafts):
    """The full linear model M x'' + (C + G) x' + K x = 0 chain by chain: C from the dampers,
    G nonzero at an equilibrium off the vertical; every verdict, kind, undamped and damped
    frequency, damping ratio and growth equals chainsat.linearize(chain).modes()'s."""
    refs = []
    for sc in crafts:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ChainsatWarning)
                refs.append(chainsat.linearize(sc, warn=False))
        except (RuntimeError, np.linalg.LinAlgError):  # no equilibrium found from phi = 0
            assume(False)
    b = batch.BatchArrays.stack([sc.arrays for sc in crafts])
    phi = np.array([lin.phi_eq for lin in refs])
    _, C, G, _ = batch.linear_matrices(b, phi)
    got = batch.quadratic_modes(b, phi)
    for i, lin in enumerate(refs):
        np.testing.assert_allclose(C[i], lin.C, rtol=0, atol=0)
        np.testing.assert_allclose(G[i], lin.G, rtol=1e-9, atol=1e-12 * np.abs(lin.M).max()
                                   * lin.omega)
        event(f"G {'nonzero' if np.any(lin.G) else 'zero'}, {got.verdict[i]}")
        event(" ".join(sorted(set(got.kinds[i]))))
        assert_same_modes(got, i, lin.modes())


def test_gyroscopic_matrix_vanishes_on_the_vertical_only() -> None:
    """G = 2 Omega T^T P' T is exactly zero for a chain on the local vertical (Eq. 44) and
    nonzero at the equilibrium of one with mass centres off it."""
    rng = np.random.default_rng(8)
    on = _random_spacecraft(rng, 4, vertical=True)
    off = _random_spacecraft(rng, 4, vertical=False)
    for sc, zero in ((on, True), (off, False)):
        lin = chainsat.linearize(sc, warn=False)
        _, _, G, _ = batch.linear_matrices(batch.BatchArrays.stack([sc.arrays]),
                                           lin.phi_eq[None])
        assert bool(np.any(G[0])) is not zero
        assert bool(np.any(lin.G)) is not zero
        np.testing.assert_allclose(G[0], -np.swapaxes(G[0], 0, 1), atol=1e-18)


def _coincident_pair(I0, I1, k: float, d: float, omega: float) -> Spacecraft:
    """Two bodies whose mass centres coincide with the hinge (l_0 = c_1 = 0): no
    translation, each body its own gravity-gradient pendulum, joined by a spring-damper."""
    return Spacecraft((Body("B0", 200.0, I0), Body("B1", 50.0, I1)), (Hinge(k, d),),
                      Orbit.from_rate(omega))


def test_one_damped_hinge_on_two_bodies_against_the_characteristic_polynomial() -> None:
    """Hand derivation. With l_0 = c_1 = 0 the absolute angles obey
    I_p theta_p'' + 3 Omega^2 (I22_p - I11_p) theta_p = +-(k q + d q'), q = theta_1 - theta_0.
    With equal ratios (I22 - I11) / I33 = r for both bodies (w_p^2 = 3 Omega^2 r):
    theta_0 = theta_1 is a mode at w_p, undamped; and q'' + d mu q' + (w_p^2 + k mu) q = 0,
    mu = 1/I33_0 + 1/I33_1: roots -d mu / 2 +- sqrt((d mu / 2)^2 - w_p^2 - k mu)."""
    omega, r = 1.1e-3, 0.6
    I0, I1 = (1000.0, 1600.0, 1000.0), (100.0, 340.0, 400.0)
    mu = 1 / I0[2] + 1 / I1[2]
    k = 2e-4  # stiff: w^2 = w_p^2 + k mu is 2.7 w_p^2
    wn = np.sqrt(3 * r * omega**2 + k * mu)
    crafts = [_coincident_pair(I0, I1, k, d, omega) for d in (0.0, 0.1, 0.9 * 2 * wn / mu,
                                                            3.0 * 2 * wn / mu)]
    b = batch.BatchArrays.stack([sc.arrays for sc in crafts])
    got = batch.quadratic_modes(b)
    for i, sc in enumerate(crafts):
        d = sc.hinges[0].damping
        roots = np.roots([1.0, d * mu, wn**2])
        zeta = d * mu / (2 * wn)
        np.testing.assert_allclose(got.eigenvalues[i], [3 * r, (wn / omega) ** 2], rtol=1e-12)
        np.testing.assert_allclose(got.damping_ratio[i], [0.0, zeta], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(got.damped_cycles_per_orbit[i],
                                   [np.sqrt(3 * r), np.max(np.abs(roots.imag)) / omega],
                                   rtol=1e-9, atol=1e-12)
        # growth: the leading root, -d mu / 2 underdamped, the slower real root overdamped
        np.testing.assert_allclose(got.growth[i], [0.0, np.max(roots.real) / omega],
                                   rtol=1e-9, atol=1e-12)
        assert got.verdict[i] == "stable"
        assert list(got.kinds[i]) == ["oscillatory", "overdamped" if zeta >= 1 else
                                      "oscillatory"]
    assert got.kinds[3, 1] == "overdamped" and got.damped_cycles_per_orbit[3, 1] == 0.0
    assert repr(got) == "BatchModalResult(4 chains of 2 modes: 4 stable)"
    ds = got.to_xarray()
    assert float(ds["damping_ratio"].sel(chain=1, mode=2)) == pytest.approx(0.1 * mu / (2 * wn))
    assert list(ds["kind"].sel(chain=3).values) == ["oscillatory", "overdamped"]


@pytest.mark.parametrize("vertical", [True, False])
def test_gravity_gradient_equals_the_exact_model(vertical: bool) -> None:
    """The batched dV/dtheta against chainsat.dynamics.exact at random angles, and exactly
    zero on the vertical for chains whose vectors lie along t1."""
    from chainsat.dynamics import exact

    rng = np.random.default_rng(11 if vertical else 12)
    craft = [_random_spacecraft(rng, 4, vertical) for _ in range(5)]
    b = batch.BatchArrays.stack([sc.arrays for sc in craft])
    phi = rng.normal(scale=0.3, size=(5, 4))
    got = batch.gravity_gradient(b, phi)
    for i, sc in enumerate(craft):
        model = exact.PlanarModel.from_arrays(sc.arrays)
        ref = exact.gravity_torque_gradient(model, np.cumsum(phi[i]))
        np.testing.assert_allclose(got[i], ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())
    at_zero = batch.gravity_gradient(b)
    assert bool(np.any(at_zero)) is not vertical


def test_quadratic_modes_do_not_depend_on_the_blocks() -> None:
    """Blocks of any size give the same numbers as one block (row by row the same LAPACK
    calls on the same matrices)."""
    rng = np.random.default_rng(13)
    craft = [_random_spacecraft(rng, 3, vertical=False) for _ in range(7)]
    b = batch.BatchArrays.stack([sc.arrays for sc in craft])
    phi = np.array([chainsat.linearize(sc, warn=False).phi_eq for sc in craft])
    whole, pieces = batch.quadratic_modes(b, phi), batch.quadratic_modes(b, phi, chunk=3)
    for field in ("eigenvalues", "damped_cycles_per_orbit", "damping_ratio", "growth"):
        np.testing.assert_array_equal(getattr(pieces, field), getattr(whole, field))
    np.testing.assert_array_equal(pieces.verdict, whole.verdict)

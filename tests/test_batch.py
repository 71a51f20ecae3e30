"""Batched modal analysis against chainsat.linearize(...).modes(), chain by chain."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import chainsat
from chainsat import batch
from chainsat.model import Body, Hinge, Orbit, Spacecraft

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

"""Builders for the control tests (independent of the shared strategies module)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from chainsat.model import Spacecraft
from tests.strategies import make_chain

ROOT = Path(__file__).resolve().parents[2]
TABLE1 = ROOT / "examples" / "table1.toml"
TWO_BODY = ROOT / "examples" / "two_body_sec7.toml"

# An orbital rate so small that gravity gradient (3 Omega^2 dI ~ 1e-20 N m/rad here) and the
# orbital coupling 2 Omega are negligible: "no gravity" through the public Orbit type.
NO_GRAVITY_RATE = 1e-12

chain = make_chain  # plain-list builder shared with the core tests


def random_chain(rng: np.random.Generator, n: int, omega: float = 1.1e-3,
                 aligned: bool = False, springs: bool = False) -> Spacecraft:
    """A random chain; ``aligned`` puts l and c on the local vertical."""
    masses = rng.uniform(1.0, 500.0, n)
    inertias = []
    for _ in range(n):
        a, b = rng.uniform(1.0, 1000.0, 2)
        inertias.append((a, b, rng.uniform(0.6, 1.0) * (a + b)))
    if aligned:
        ls = [(rng.uniform(-3.0, 3.0), 0.0) for _ in range(n)]
        cs = [(rng.uniform(-3.0, 3.0), 0.0) for _ in range(n)]
    else:
        ls = [tuple(rng.uniform(-3.0, 3.0, 2)) for _ in range(n)]
        cs = [tuple(rng.uniform(-3.0, 3.0, 2)) for _ in range(n)]
    k = list(rng.uniform(0.0, 0.05, n - 1)) if springs else None
    d = list(rng.uniform(0.0, 5.0, n - 1)) if springs else None
    return chain(masses, inertias, ls, cs, omega, k, d)


def single_body(I33: float = 500.0, omega: float = NO_GRAVITY_RATE) -> Spacecraft:
    """One rigid body, principal moments (0.6 I33, 0.8 I33, I33)."""
    return chain([100.0], [(0.6 * I33, 0.8 * I33, I33)], [(0.0, 0.0)], [(0.0, 0.0)], omega)

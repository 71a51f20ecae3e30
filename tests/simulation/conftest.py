"""Shared, expensive simulation runs (computed once per test session)."""

from __future__ import annotations

from pathlib import Path

import pytest

import chainsat
from chainsat.simulation import simulate

ROOT = Path(__file__).resolve().parents[2]
TABLE1 = ROOT / "examples" / "table1.toml"


@pytest.fixture(scope="session")
def table1() -> chainsat.Spacecraft:
    """The paper's Table 1 spacecraft with the Sec. VI initial state (2.5 deg, at rest)."""
    return chainsat.load(TABLE1)


@pytest.fixture(scope="session")
def exact10(table1):
    """10 orbits of Table 1, exact model, default tolerances (rtol 1e-10)."""
    return simulate(table1, orbits=10, model="exact", progress=False)


@pytest.fixture(scope="session")
def paper10(table1):
    """10 orbits of Table 1, paper model (Eq. 45), default tolerances."""
    return simulate(table1, orbits=10, model="paper", progress=False)

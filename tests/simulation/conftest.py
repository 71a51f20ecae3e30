"""Shared, expensive simulation runs (computed once per test session)."""

from __future__ import annotations

import pytest

from chainsat.simulation import simulate

# ``table1`` (the paper's Table 1 with the Sec. VI initial state) comes from tests/conftest.py.


@pytest.fixture(scope="session")
def exact10(table1):
    """10 orbits of Table 1, exact model, default tolerances (rtol 1e-10)."""
    return simulate(table1, 10, model="exact", progress=False)


@pytest.fixture(scope="session")
def paper10(table1):
    """10 orbits of Table 1, paper model (Eq. 45), default tolerances."""
    return simulate(table1, 10, model="paper", progress=False)

"""Control-test fixtures."""

from __future__ import annotations

import pytest


@pytest.fixture
def simulator():
    """chainsat.simulation.simulate, which the replays and closed loops run on."""
    from chainsat.simulation import simulate

    return simulate

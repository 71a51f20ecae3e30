"""Control-test fixtures: the simulator per the simulation contract."""

from __future__ import annotations

import pytest


@pytest.fixture
def simulator(monkeypatch):
    """chainsat.simulation.simulate (TEMPORARY: the scaffold while it is not there yet)."""
    import chainsat.simulation as sim

    if not hasattr(sim, "simulate"):
        from tests.control import scaffold

        monkeypatch.setattr(sim, "simulate", scaffold.simulate, raising=False)
    return sim.simulate

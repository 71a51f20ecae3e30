"""Shared fixtures; random-chain strategies live in tests/strategies.py."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, settings

import chainsat
from chainsat.model import Spacecraft
from tests.strategies import TABLE1

settings.register_profile("chainsat", deadline=None, max_examples=40,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("chainsat")


@pytest.fixture(scope="session")

def table1() -> Spacecraft:
    """The paper's Table 1 spacecraft."""
    return chainsat.load(TABLE1)

"""Short reprs with the key numbers, notebook HTML with a table, the verdict and a plot."""

from __future__ import annotations

import math

import numpy as np
import pytest

import chainsat


@pytest.fixture(scope="module")
def run(table1):
    return chainsat.simulate(table1, 10)


@pytest.fixture(scope="module")
def table1():
    from tests.strategies import TABLE1

    return chainsat.load(TABLE1)


def test_spacecraft_repr_names_bodies_mass_and_orbit(table1):
    text = repr(table1)
    assert len(text) < 250
    assert "5 bodies B0..B4" in text and "420 kg" in text  # Table 1: 300 + 4 x 30 kg
    assert "altitude_km = 400" in text
    html = table1._repr_html_()
    assert html.count("<tr>") == (1 + 5) + (1 + 4)  # header, then a row per body / hinge


def test_modal_views_show_the_frequencies_and_verdict(table1):
    lin = chainsat.linearize(table1, warn=False)
    res = lin.modes()
    # Table 1's corrected frequencies (errata E1, checked against the symbolic derivation)
    assert "1.5146, 1.5665, 1.6535, 1.7352, 1.8599" in repr(res) and "stable" in repr(res)
    assert "statically stable" in repr(lin) and len(repr(lin)) < 250
    html = res._repr_html_()
    assert "<table" in html and "<img" in html and res.verdict() in html
    assert abs(res.cycles_per_orbit[0] - 1.5146) < 5e-5
    assert f"<td>{res.cycles_per_orbit[0]:.5f}</td>" in html


def test_simulation_repr_is_short_and_carries_the_peak(run):
    text = repr(run)
    assert len(text) < 250  # it was 11,884 characters of arrays
    peak = np.max(np.abs(np.degrees(np.cumsum(run.phi, axis=1))), axis=0)  # Eq. (47)
    j = int(np.argmax(peak))
    assert f"max |phi_0p| {peak[j]:.4g} deg ({run.spacecraft.body_names[j]})" in text
    assert "10 orbits" in text and "Jacobi drift" in text
    html = run._repr_html_()
    assert "<img" in html and html.count("<tr>") == 1 + 5


def test_maneuver_repr_reports_the_design(table1):
    pytest.importorskip("casadi")
    from tests.strategies import TABLE1

    sc = chainsat.load(TABLE1.parent / "two_body_sec7.toml")
    res = chainsat.maneuver(sc, [math.radians(5.0), 0.0], 600.0, intervals=10)
    text = repr(res)
    assert len(text) < 300 and "T = 600 s" in text and res.status in text
    for name, peak in zip(res.names, np.max(np.abs(res.u), axis=0), strict=True):
        assert f"{name} {peak:.3g}" in text
    html = res._repr_html_()
    assert "<img" in html and "peak_torque_N_m" in html

"""Figures show what they are for: the stability boundary, dispersions with units, targets."""

from __future__ import annotations

import dataclasses
import math

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import chainsat
from chainsat.sweep import plot, sweep


def _with_b0_inertia(sc, i11, i22):
    b0 = sc.bodies[0]
    inertia = np.diag([i11, i22, b0.inertia[2][2]])
    bodies = (dataclasses.replace(b0, inertia=inertia), *sc.bodies[1:])
    return chainsat.Spacecraft(bodies, sc.hinges, sc.orbit, sc.initial, sc.name)


def _mesh(ax):
    return next(c for c in ax.collections if hasattr(c, "get_array") and c.norm is not None)


def test_stability_map_is_centred_on_zero_with_the_boundary_and_sides_labelled(table1):
    # B0's pitch stiffness changes sign where I11 passes I22 (plus the chain's share)
    i11 = np.linspace(1000.0, 30000.0, 5)
    i22 = np.linspace(5000.0, 15000.0, 3)
    ds = sweep(table1, grid={"B0.inertia_kg_m2[0]": i11, "B0.inertia_kg_m2[1]": i22},
               workers=1)
    fig = plot(ds)
    ax = fig.axes[0]
    assert _mesh(ax).norm(0.0) == pytest.approx(0.5)  # white at zero, whatever the range
    contours = [c for c in ax.collections if hasattr(c, "levels")]
    assert contours and list(contours[0].levels) == [0.0]
    texts = {t.get_text(): t.get_position() for t in ax.texts}
    assert set(texts) == {"stable", "unstable"}
    for label, expected in (("stable", True), ("unstable", False)):
        x, y = texts[label]  # the label sits on a grid point of its side, by linearize
        lin = chainsat.linearize(_with_b0_inertia(table1, x, y), warn=False)
        assert lin.is_statically_stable() is expected
    assert "(kg m^2)" in ax.get_xlabel()


def test_a_map_on_one_side_of_zero_still_shows_its_variation(table1):
    ds = sweep(table1, grid={"B1.mass_kg": [20.0, 30.0, 40.0], "B2.mass_kg": [20.0, 40.0]},
               workers=1)
    assert bool(ds["stable"].all())
    mesh = _mesh(plot(ds).axes[0])
    values = ds["eigenvalue"].isel(mode=0).values  # 2.2927 .. 2.2952: all close together
    # the colour scale spans the data, not +-max around zero (which made the map one colour)
    assert mesh.norm(values.min()) == pytest.approx(0.0)
    assert mesh.norm(values.max()) == pytest.approx(1.0)
    colours = mesh.cmap(mesh.norm(np.ravel(mesh.get_array())))
    assert len(np.unique(colours.round(6), axis=0)) > 1


@pytest.mark.parametrize("samples", [20, 400])
def test_monte_carlo_histograms_count_every_sample_with_units(table1, samples):
    ds = sweep(table1, vary={"B1.mass_kg": ("normal", 30.0, 2.0)}, samples=samples, workers=1)
    fig = plot(ds)
    ax = fig.axes[0]
    heights = [p.get_height() for p in ax.patches]
    assert sum(heights) == samples
    # more samples, more bins: the bin rule follows the count (2 bins would hide the shape)
    assert 5 <= len(heights) <= 4 * math.sqrt(samples) + 5
    assert "cycles/orbit" in ax.get_xlabel() and ax.get_ylabel() == "samples"


def test_fig3_labels_and_duration(table1):
    res = chainsat.simulate(table1, 0.5)
    fig = res.plot()
    assert "0.5 orbits" in fig._suptitle.get_text()
    assert fig.axes[0].get_ylabel().endswith(r"$\phi_{00}$ (deg)")
    assert fig.axes[-1].get_xlabel() == r"orbital angle $\theta$ (orbits)"


def test_maneuver_plot_draws_targets_and_limits(two_body_sc):
    pytest.importorskip("casadi")
    res = chainsat.maneuver(two_body_sc, [math.radians(5.0), math.radians(-5.0)], 600.0,
                            intervals=10, torque_limits=[0.05, 0.02])
    fig = res.plot()
    angles, _, torque, _ = fig.axes[:4]

    def levels(ax):
        return sorted(round(line.get_ydata()[0], 9) for line in ax.lines
                      if len(set(line.get_ydata())) == 1)
    assert levels(angles) == [-5.0, 5.0]
    assert levels(torque) == [-0.05, -0.02, 0.02, 0.05]
    assert "T = 600 s" in fig._suptitle.get_text()


@pytest.fixture
def two_body_sc():
    from tests.strategies import TABLE1

    return chainsat.load(TABLE1.parent / "two_body_sec7.toml")

"""One convention each (docs/conventions.md): indices, angle syntax, --json, file messages."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

import chainsat
from chainsat.cli import main
from chainsat.errors import ModelError
from chainsat.io import model_file
from chainsat.simulation import Inputs
from chainsat.sweep import _set, sweep
from tests.strategies import TABLE1


def _with_hinges(sc, stiffness):
    hinges = tuple(chainsat.Hinge(stiffness=k) for k in stiffness)
    return chainsat.Spacecraft(sc.bodies, hinges, sc.orbit, sc.initial, sc.name)


def test_sweep_paths_count_hinges_from_zero_like_the_model_file(table1):
    # hinge[0] is the first [[hinge]] table (O_1, B0-B1): a spring there changes the modes
    # exactly as a Spacecraft built with that spring on its first hinge
    k = 0.2
    by_position = sweep(table1, grid={"hinge[0].stiffness_N_m_per_rad": [k]}, workers=1)
    by_name = sweep(table1, grid={"B0-B1.stiffness_N_m_per_rad": [k]}, workers=1)
    by_body = sweep(table1, grid={"body[1].mass_kg": [table1.bodies[1].mass]}, workers=1)
    direct = chainsat.linearize(_with_hinges(table1, [k, 0, 0, 0]), warn=False).modes()
    nominal = chainsat.linearize(table1, warn=False).modes()
    for ds, expected in ((by_position, direct), (by_name, direct), (by_body, nominal)):
        np.testing.assert_allclose(ds["cycles_per_orbit"].values[0], expected.cycles_per_orbit,
                                   rtol=1e-9)
    with pytest.raises(ModelError, match=r"0\.\.3 \(counted from 0"):
        sweep(table1, grid={"hinge[4].stiffness_N_m_per_rad": [k]}, workers=1)


def test_one_angle_syntax_for_simulate_and_maneuver(tmp_path, capsys):
    # --phi takes what maneuver --to takes: keyed (others zero) or one per body, with units
    keyed, listed = tmp_path / "keyed.nc", tmp_path / "listed.nc"
    assert main(["simulate", str(TABLE1), "--orbits", "0.01", "--no-progress",
                 "--phi", "phi0=2.5deg,B3=0.01rad", "--out", str(keyed)]) == 0
    assert main(["simulate", str(TABLE1), "--orbits", "0.01", "--no-progress",
                 "--phi", "2.5deg,0rad,0deg,0.01rad,0deg", "--out", str(listed)]) == 0
    for path in (keyed, listed):
        with xr.open_dataset(path) as ds:
            np.testing.assert_allclose(ds.attrs["initial_phi_rad"],
                                       [math.radians(2.5), 0, 0, 0.01, 0], rtol=1e-15)
    capsys.readouterr()
    assert main(["simulate", str(TABLE1), "--phi", "2.5,0,0,0,0", "--no-progress"]) == 2
    assert "--phi[0]" in capsys.readouterr().err  # a unit is required


def test_simulate_json_is_the_run_and_names_its_files(tmp_path, capsys):
    nc = tmp_path / "run.nc"
    assert main(["simulate", str(TABLE1), "--orbits", "0.2", "--no-progress", "--json",
                 "--out", str(nc)]) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)  # stdout is the JSON document alone
    assert f"wrote {nc} (NetCDF-4)" in captured.err
    assert doc["files"] == [{"path": str(nc), "format": "NetCDF-4"}]
    with xr.open_dataset(nc) as ds:  # the peaks are those of the file's time histories
        peaks = np.abs(ds["phi_abs_deg"]).max("time")
        for b in ds["body"].values:
            assert doc["bodies"][b]["max_abs_phi_0p_deg"] == pytest.approx(float(peaks.sel(
                body=b)), rel=1e-12)
    assert doc["status"] == "complete" and doc["samples"] == 41


def test_sweep_json_counts_failures_by_reason(tmp_path, capsys):
    out = tmp_path / "s.nc"
    # a negative mass is an invalid model; Table 1 itself is stable (errata E1: all
    # frequencies real); a 5000 kg B1 too
    assert main(["sweep", str(TABLE1), "--grid", "B1.mass_kg=-1,30,5000", "--workers", "1",
                 "--no-progress", "--json", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert doc["samples"] == 3 and doc["failed"] == 1 and doc["stable"] == 2
    (reason, count), = doc["failures"].items()
    assert count == 1 and "mass_kg" in reason
    assert f"wrote {out} (NetCDF-4)" in captured.err


def test_modes_accepts_a_spacecraft_or_says_to_linearize(table1):
    via_spacecraft = chainsat.modes(table1)
    via_linear = chainsat.linearize(table1, warn=False).modes()
    np.testing.assert_allclose(via_spacecraft.cycles_per_orbit, via_linear.cycles_per_orbit)
    np.testing.assert_allclose(via_spacecraft.energy_share, via_linear.energy_share)
    with pytest.raises(TypeError, match=r"call chainsat\.linearize"):
        chainsat.modes("table1.toml")


def test_hinge_torques_one_per_hinge_in_and_out(table1):
    # N values (O_1..O_N) as input give the same run as the equations' n-entry layout
    per_hinge = chainsat.simulate(table1, 0.2, inputs=Inputs(hinge_torque=[0, 2e-5, 0, 0]))
    layout = chainsat.simulate(table1, 0.2, inputs=Inputs(hinge_torque=[0, 0, 2e-5, 0, 0]))
    feedback = chainsat.simulate(table1, 0.2,
                                 inputs=Inputs(hinge_torque=lambda t, p, dp: [0, 2e-5, 0, 0]))
    np.testing.assert_array_equal(per_hinge.phi, layout.phi)
    np.testing.assert_allclose(feedback.phi, layout.phi, rtol=0, atol=1e-12)
    assert per_hinge.hinge_torque.shape == (len(per_hinge.t), 4)  # like the hinge dimension
    assert per_hinge.to_xarray()["hinge_torque"].sel(hinge="B1-B2").values[0] == 2e-5


def test_sweeping_the_orbit_size_keeps_its_other_fields(table1):
    # altitude replaces the file's size field only; the eccentricity stays
    doc = model_file.to_dict(table1)
    doc["orbit"]["eccentricity"] = 0.01
    _set(doc, "orbit.radius_km", 7000.0)
    assert {k: v for k, v in doc["orbit"].items() if k != "planet"} == {
        "eccentricity": 0.01, "radius_km": 7000.0}
    _set(doc, "orbit.eccentricity", 0.02)
    assert doc["orbit"]["radius_km"] == 7000.0 and doc["orbit"]["eccentricity"] == 0.02

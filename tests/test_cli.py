"""The command line, run as a user would: exit codes, one-line errors, JSON output."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import scipy.linalg as sla

import chainsat
from tests.strategies import TABLE1


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "chainsat.cli", *args], capture_output=True,
                          text=True, timeout=120)


def test_modes_table_and_json(table1):
    out = run("modes", str(TABLE1))
    assert out.returncode == 0, out.stderr
    assert "cyc/orbit" in out.stdout and "stability: stable" in out.stdout
    assert "triangle inequality" in out.stderr and "Traceback" not in out.stderr
    assert f"warning: {TABLE1}: bodies B0, " in out.stderr  # warnings name the file
    js = run("modes", str(TABLE1), "--json")
    doc = json.loads(js.stdout)
    # Independent: the frequencies solve the generalized eigenproblem of the printed matrices.
    M = np.array(doc["mass_matrix_kg_m2"])
    K = np.array(doc["stiffness_K_paper_kg_m2"])
    expected = np.sqrt(3 * sla.eigh(K, M, eigvals_only=True))
    got = [m["cycles_per_orbit"] for m in doc["modes"]]
    np.testing.assert_allclose(got, expected, rtol=1e-12)
    assert doc["stable"] is True


def test_bad_file_exits_2_without_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(TABLE1.read_text().replace("mass_kg = 300.0", "mass_kg = 0.0"))
    out = run("modes", str(bad))
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr
    assert "bad.toml" in lines[0] and "body[0].mass_kg" in lines[0] and "> 0" in lines[0]


def test_missing_file_exits_2():
    out = run("modes", "no/such/file.toml")
    assert out.returncode == 2 and "cannot be read" in out.stderr
    assert "Traceback" not in out.stderr


def test_invalid_toml_exits_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[orbit\n")
    out = run("modes", str(bad))
    assert out.returncode == 2 and "not valid TOML" in out.stderr


def test_modes_3d_json_contains_planar_modes():
    doc = json.loads(run("modes", str(TABLE1), "--json", "--3d").stdout)
    planar = [m["cycles_per_orbit"] for m in doc["modes"]]
    freqs = np.array(doc["modes_3d"]["cycles_per_orbit"])
    assert len(freqs) == len(planar) + 2  # the rigid chain adds whole-body roll and yaw
    for f in planar:
        assert np.min(np.abs(freqs - f)) < 1e-5


def test_three_dimensional_modes_report_names_the_base_and_prints_no_negative_zero(capsys):
    from chainsat.cli import main

    assert main(["modes", str(TABLE1.parent / "hub_gimbal.toml")]) == 0
    text = capsys.readouterr().out
    assert "equilibrium: hub pitch/roll/yaw" in text and "-0.0000" not in text


def _overdamped_arm(tmp_path):
    """A hub and an arm on a hinge damper far above critical: zeta > 1 for the hinge mode."""
    sc = chainsat.Spacecraft(
        (chainsat.Body("hub", 300.0, (6000.0, 7000.0, 12000.0), l=(0.75, 0.0, 0.0)),
         chainsat.Body("arm", 30.0, (100.0, 1000.0, 1050.0), c=(0.75, 0.0, 0.0))),
        (chainsat.Hinge(stiffness=0.5, damping=500.0, kind="universal",
                        axes=((0.0, 0.0, 1.0), (0.0, 1.0, 0.0))),),
        chainsat.Orbit("altitude_km", 400.0), name="overdamped")
    path = tmp_path / "overdamped.toml"
    chainsat.save(sc, path)
    return sc, path


def test_three_dimensional_modes_agree_in_text_and_json(tmp_path):
    sc, path = _overdamped_arm(tmp_path)
    res = chainsat.linearize(sc).modes()
    over = [k for k, kind in enumerate(res.kinds) if kind == "overdamped"]
    assert over  # the model is what the test needs
    doc = json.loads(run("modes", str(path), "--json").stdout)
    # one meaning per key: cycles_per_orbit undamped, damped_cycles_per_orbit the oscillation
    for k, mode in enumerate(doc["modes"]):
        assert mode["cycles_per_orbit"] == pytest.approx(doc["modes_3d"]["cycles_per_orbit"][k])
        assert mode["damped_cycles_per_orbit"] == pytest.approx(
            doc["modes_3d"]["damped_cycles_per_orbit"][k])
    for k in over:
        assert doc["modes"][k]["damped_cycles_per_orbit"] == 0.0
    assert "every mode oscillates" not in doc["verdict"] and "overdamped" in doc["verdict"]
    text = run("modes", str(path)).stdout
    assert "every mode oscillates" not in text
    rows = [line.split() for line in text.splitlines() if line[:4].strip().isdigit()
            and ("oscillatory" in line or "overdamped" in line)]
    omega = sc.orbit.rate
    for row in rows:  # cyc/orbit, rad/s, Hz, period s: one frequency four ways
        f, rad, hz = float(row[1]), float(row[2]), float(row[3])
        assert rad == pytest.approx(f * omega, rel=1e-4)
        assert hz == pytest.approx(rad / (2 * np.pi), rel=1e-3)
        if f > 0:
            assert float(row[4]) == pytest.approx(2 * np.pi / rad, rel=1e-3)

"""[body.flex] in the model file: beams and modal files, their round trip and their errors."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from scipy import linalg

from chainsat.dynamics.flexible import modal_data
from chainsat.errors import ModelError
from chainsat.io import model_file as mf

HEAD = """
name = "flexwing"
[orbit]
altitude_km = 550.0
[[body]]
name = "hub"
mass_kg = 800.0
inertia_kg_m2 = [533.3, 533.3, 533.3]
[[body]]
name = "wing"
mass_kg = 30.0
inertia_kg_m2 = [10.0, 90.0, 100.0]
c_m = [3.0, 0.0, 0.0]
"""
TAIL = """
[[hinge]]
at_m = [1.0, 0.0, 0.0]
stiffness_N_m_per_rad = 0.01
"""
BEAM = """[body.flex]
damping_ratio = 0.005
beam = { length_m = 6.0, EI_N_m2 = 4.0e3, modes = 3 }
"""


def lumped_modes(n: int = 12, length: float = 6.0, mass: float = 30.0):
    """A lumped-mass model of its own (spring chain): masses, stations, mass-normalized
    shapes of all its modes and their frequencies, by SciPy's generalized eigensolver."""
    m = np.full(n, mass / n)
    x = length * (np.arange(n) + 1.0) / n
    K = 2.0 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    K[-1, -1] = 1.0
    K *= 1e3
    w2, phi = linalg.eigh(K, np.diag(m))
    return m, x, phi, np.sqrt(w2) / (2 * np.pi)


def write_modal(tmp_path, phi, m, x, name="wing_modes.npz"):
    # transverse deflection along t2 of stations along t1: r x phi is about t3
    translation = np.zeros((3, phi.shape[1]))
    rotation = np.zeros((3, phi.shape[1]))
    translation[1] = m @ phi
    rotation[2] = (m * x) @ phi
    np.savez(tmp_path / name, shapes=phi, mass=np.diag(m), translation=translation,
             rotation=rotation)
    return translation, rotation


def modal_toml(freq, name="wing_modes.npz", zeta="0.01"):
    return (HEAD + f"[body.flex]\nfrequencies_hz = {list(map(float, freq))}\n"
            f"damping_ratio = {zeta}\nmodal_file = \"{name}\"\n" + TAIL)


def test_beam_round_trip(tmp_path):
    sc = mf.loads(HEAD + BEAM + TAIL)
    assert sc.bodies[1].flex.beam.modes == 3 and sc.is_flexible
    mf.save(sc, tmp_path / "m.toml")
    assert mf.load(tmp_path / "m.toml") == sc


def test_modal_file_round_trip_and_identities(tmp_path):
    m, x, phi, f = lumped_modes()
    P, H = write_modal(tmp_path, phi, m, x)
    (tmp_path / "m.toml").write_text(modal_toml(f))
    sc = mf.load(tmp_path / "m.toml")
    d = modal_data(sc.bodies[1])
    assert np.array_equal(d.P, P) and np.array_equal(d.H, H)
    # all modes of the lumped model: the identities hold exactly (completeness)
    assert np.trace(d.effective_mass) == pytest.approx(m.sum(), rel=1e-12)
    assert np.trace(d.effective_inertia) == pytest.approx((m * x**2).sum(), rel=1e-12)
    mf.save(sc, tmp_path / "again.toml")
    assert mf.load(tmp_path / "again.toml") == sc


@pytest.mark.parametrize(("flex", "field", "rule"), [
    ("frequencies_hz = [0.3, -1.0]\nmodal_file = \"x.npz\"", "frequencies_hz[1]", "> 0"),
    ("damping_ratio = [0.01, 0.02]\nbeam = { length_m = 6.0, EI_N_m2 = 4e3, modes = 3 }",
     "damping_ratio", "3 numbers"),
    ("beam = { length_m = 5.0, EI_N_m2 = 4e3, modes = 3 }", "beam.length_m", "twice |c_m|"),
    ("beam = { length_m = 6.0, EI_N_m2 = 0.0, modes = 3 }", "beam.EI_N_m2", "> 0"),
    ("beam = { length_m = 6.0, EI_N_m2 = 4e3, modes = 3, bending_axis = [1.0, 0, 0] }",
     "beam.bending_axis", "normal to c_m"),
    ("beam = { length_m = 6.0, EI_N_m2 = 4e3, modes = 3 }\nfrequencies_hz = [1.0]",
     "flex.beam", "not both"),
])
def test_bad_flex_is_one_line(flex, field, rule):
    with pytest.raises(ModelError) as err:
        mf.loads(HEAD + "[body.flex]\n" + flex + "\n" + TAIL)
    text = str(err.value)
    assert "\n" not in text and field in text and rule in text, text


def test_modal_file_count_and_normalization(tmp_path):
    m, x, phi, f = lumped_modes()
    write_modal(tmp_path, phi, m, x)
    (tmp_path / "m.toml").write_text(modal_toml(f[:5]))
    with pytest.raises(ModelError, match=r"one column per frequency"):
        mf.load(tmp_path / "m.toml")
    write_modal(tmp_path, phi * (1.0 + 1e-4), m, x, name="off.npz")
    (tmp_path / "m.toml").write_text(modal_toml(f, name="off.npz"))
    with pytest.raises(ModelError) as err:
        mf.load(tmp_path / "m.toml")
    # (1 + 1e-4)^2 - 1 = 2.0001e-4 on the diagonal
    assert "not mass-normalized" in str(err.value) and "0.00020001" in str(err.value)


def test_cli_modes_hinges_locked_and_bad_input(tmp_path):
    (tmp_path / "m.toml").write_text(HEAD + BEAM + TAIL)
    out = subprocess.run([sys.executable, "-m", "chainsat", "modes", str(tmp_path / "m.toml"),
                          "--hinges", "locked"], capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr
    assert "hinges locked" in out.stdout and "elastic" in out.stdout
    out = subprocess.run([sys.executable, "-m", "chainsat", "modes", str(tmp_path / "m.toml"),
                          "--json"], capture_output=True, text=True, check=False)
    flex = json.loads(out.stdout)["flexible_modes"]
    assert flex["hinges"] == "free" and flex["label"].count("elastic") == 3
    (tmp_path / "bad.toml").write_text(HEAD + BEAM.replace("6.0", "5.0") + TAIL)
    out = subprocess.run([sys.executable, "-m", "chainsat", "modes", str(tmp_path / "bad.toml")],
                         capture_output=True, text=True, check=False)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1

"""What ``chainsat import`` refuses before MuJoCo reads anything: FIFOs (as the source, an
``<include>`` or a mesh), trees too large to compile in reasonable time, and names that the
model file could not hold."""

from __future__ import annotations

import os
import warnings

import pytest

from chainsat.cli import main
from chainsat.errors import ModelError
from chainsat.io.importer import MAX_IMPORT_BODIES, check_sources

_BODY = '<body name="a"><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body>'


def test_fifos_are_refused_as_source_include_and_mesh(tmp_path):
    os.mkfifo(tmp_path / "robot.urdf")
    with pytest.raises(ModelError, match=r"robot\.urdf.*FIFO"):
        check_sources(tmp_path / "robot.urdf")  # opening it would block the compiler forever
    os.mkfifo(tmp_path / "inc.xml")
    (tmp_path / "a.xml").write_text(f'<mujoco><include file="inc.xml"/><worldbody>{_BODY}'
                                    "</worldbody></mujoco>")
    with pytest.raises(ModelError, match=r"<include file>.*FIFO"):
        check_sources(tmp_path / "a.xml")
    (tmp_path / "meshes").mkdir()
    os.mkfifo(tmp_path / "meshes" / "m.stl")
    (tmp_path / "b.xml").write_text('<mujoco><compiler meshdir="meshes"/><asset><mesh '
                                    f'name="m" file="m.stl"/></asset><worldbody>{_BODY}'
                                    "</worldbody></mujoco>")
    with pytest.raises(ModelError, match=r"<mesh file>.*FIFO"):
        check_sources(tmp_path / "b.xml")
    (tmp_path / "c.xml").write_text(f"<mujoco><worldbody>{_BODY}</worldbody></mujoco>")
    assert check_sources(tmp_path / "c.xml") == 1


def test_trees_too_large_to_compile_are_refused_up_front(tmp_path):
    n = MAX_IMPORT_BODIES + 1
    links = "".join(f'<link name="l{i}"/>' for i in range(n))
    (tmp_path / "big.urdf").write_text(f'<robot name="big">{links}</robot>')
    with pytest.raises(ModelError, match=f"has {n} bodies"):
        check_sources(tmp_path / "big.urdf")


@pytest.mark.parametrize("name", ["a\nb", "a\x1b[31mb", "x" * 500])
def test_names_the_model_file_could_not_hold_are_refused(tmp_path, capsys, name):
    (tmp_path / "r.urdf").write_text('<robot name="r"><link name="a"/></robot>')
    out = tmp_path / "m.toml"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        code = main(["import", str(tmp_path / "r.urdf"), "--orbit", "altitude_km=500", "-o",
                     str(out), "--name", name])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--name" in err, err
    assert len(err) < 400 and not out.exists()

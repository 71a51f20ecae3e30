"""URDF and MJCF import (MuJoCo's compiler) against the same models written directly, with
frames converted by hand (scipy's rotations, not chainsat's)."""

from __future__ import annotations

import os

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import chainsat
from chainsat.errors import ModelError
from chainsat.model import Body, Hinge, Orbit, Spacecraft

pytest.importorskip("mujoco", reason="the import extra (MuJoCo) is not installed")
from chainsat.io.importer import import_model

ORBIT = Orbit("altitude_km", 500.0)

URDF = """<robot name="r">
  <link name="hub"><inertial><origin xyz="0 0 0"/><mass value="500"/>
    <inertia ixx="400" ixy="0" ixz="0" iyy="300" iyz="0" izz="350"/></inertial></link>
  <link name="arm"><inertial><origin xyz="1 0 0" rpy="0 0.3 0"/><mass value="20"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="30" iyz="0" izz="30"/></inertial></link>
  <link name="tip"><inertial><origin xyz="0.2 0.1 0"/><mass value="5"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1.5" iyz="0" izz="2"/></inertial></link>
  <joint name="j1" type="continuous"><parent link="hub"/><child link="arm"/>
    <origin xyz="1 0 0" rpy="0 0 0.2"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="fixed"><parent link="arm"/><child link="tip"/>
    <origin xyz="2 0 0"/></joint>
</robot>"""

MJCF = """<mujoco model="m"><compiler angle="radian"/><worldbody>
  <body name="hub"><freejoint/>
    <inertial pos="0 0 0" mass="500" diaginertia="400 300 350"/>
    <body name="boom" pos="1 0 0" euler="0 0 0.2">
      <joint name="ball" type="ball" stiffness="0.5"/>
      <inertial pos="3 0 0" mass="20" diaginertia="0.1 60 60"/>
      <body name="gimbal" pos="6 0 0" euler="0.1 0 0">
        <joint name="az" type="hinge" axis="0 0 1" stiffness="0.2" damping="0.01"/>
        <joint name="el" type="hinge" axis="0 1 0" stiffness="0.3"/>
        <inertial pos="0.3 0 0" quat="0.9 0.1 0.3 0" mass="10" diaginertia="2 2.5 3"/>
      </body>
    </body>
  </body>
</worldbody></mujoco>"""


def rot(**kw) -> np.ndarray:
    return Rotation.from_euler("xyz", [kw.get("x", 0.0), kw.get("y", 0.0), kw.get("z", 0.0)]
                               ).as_matrix()


def frequencies(sc: Spacecraft) -> np.ndarray:
    return chainsat.linearize(sc, warn=False).modes().damped_cycles_per_orbit


def test_urdf_matches_the_hand_converted_model(tmp_path):
    path = tmp_path / "r.urdf"
    path.write_text(URDF)
    imported = import_model(path, ORBIT)
    Q = rot(z=0.2)  # the arm's frame relative to the hub
    arm_I = Q @ rot(y=0.3) @ np.diag([1.0, 30.0, 30.0]) @ rot(y=0.3).T @ Q.T
    direct = Spacecraft((
        Body("hub", 500.0, (400.0, 300.0, 350.0), l=(1.0, 0.0, 0.0)),
        Body("arm", 20.0, arm_I, c=Q @ [1.0, 0, 0], l=Q @ [2.0, 0, 0]),
        Body("tip", 5.0, Q @ np.diag([1.0, 1.5, 2.0]) @ Q.T, c=Q @ [0.2, 0.1, 0.0])),
        (Hinge(kind="revolute"), Hinge(kind="fixed")), ORBIT)
    np.testing.assert_allclose(frequencies(imported), frequencies(direct), rtol=1e-9)
    assert [h.kind for h in imported.hinges] == ["revolute", "fixed"]


def test_mjcf_ball_and_two_axis_gimbal_match_the_hand_converted_model(tmp_path):
    path = tmp_path / "m.xml"
    path.write_text(MJCF)
    imported = import_model(path, ORBIT)
    Qb = rot(z=0.2)
    Qg = Qb @ rot(x=0.1)
    Ri = Rotation.from_quat([0.1, 0.3, 0.0, 0.9]).as_matrix()  # scipy: scalar last
    direct = Spacecraft((
        Body("hub", 500.0, (400.0, 300.0, 350.0), l=(1.0, 0.0, 0.0)),
        Body("boom", 20.0, Qb @ np.diag([0.1, 60.0, 60.0]) @ Qb.T, c=Qb @ [3.0, 0, 0],
             l=Qb @ [6.0, 0, 0]),
        Body("gimbal", 10.0, Qg @ Ri @ np.diag([2.0, 2.5, 3.0]) @ Ri.T @ Qg.T,
             c=Qg @ [0.3, 0, 0])),
        (Hinge(0.5, kind="spherical"),
         Hinge((0.2, 0.3), (0.01, 0.0), kind="universal",
               axes=(tuple(Qg @ [0, 0, 1.0]), tuple(Qg @ [0, 1.0, 0])))),
        ORBIT)
    np.testing.assert_allclose(frequencies(imported), frequencies(direct), rtol=1e-8)
    assert [h.kind for h in imported.hinges] == ["spherical", "universal"]


def test_prismatic_joint_is_refused_by_name(tmp_path):
    path = tmp_path / "p.urdf"
    path.write_text(URDF.replace('type="continuous"', 'type="prismatic"').replace(
        '<axis xyz="0 0 1"/>', '<axis xyz="0 0 1"/><limit lower="0" upper="1" effort="1" '
        'velocity="1"/>'))
    with pytest.raises(ModelError, match=r"'j1'.*prismatic"):
        import_model(path, ORBIT)


def test_cli_import_writes_a_model_that_loads(tmp_path):
    from chainsat.cli import main

    src = tmp_path / "r.urdf"
    src.write_text(URDF)
    out = tmp_path / "r.toml"
    assert main(["import", str(src), "--orbit", "altitude_km=500", "-o", str(out)]) == 0
    sc = chainsat.load(out)
    np.testing.assert_allclose(frequencies(sc), frequencies(import_model(src, ORBIT)))
    assert main(["import", str(src), "--orbit", "height=5", "-o", str(out)]) == 2


def test_cli_import_refuses_a_directory_as_output(tmp_path):
    from chainsat.cli import main

    src = tmp_path / "r.urdf"
    src.write_text(URDF)
    target = tmp_path / "dir.toml"
    target.mkdir()
    assert main(["import", str(src), "--orbit", "altitude_km=500", "-o", str(target)]) == 2
    assert target.is_dir()


def test_mjcf_include_or_mesh_that_is_a_fifo_is_refused_not_waited_on(tmp_path):
    os.mkfifo(tmp_path / "inc.xml")
    os.mkfifo(tmp_path / "part.stl")
    body = ('<worldbody><body name="a"><freejoint/>'
            '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>{geom}</body></worldbody>')
    include = tmp_path / "include.xml"
    include.write_text('<mujoco><include file="inc.xml"/>' + body.format(geom="") + "</mujoco>")
    mesh = tmp_path / "mesh.xml"
    mesh.write_text('<mujoco><asset><mesh name="p" file="part.stl"/></asset>'
                    + body.format(geom='<geom type="mesh" mesh="p"/>') + "</mujoco>")
    with pytest.raises(ModelError, match=r"include\.xml: <include> file .*not a regular file"):
        import_model(include, ORBIT)
    with pytest.raises(ModelError, match=r"mesh\.xml: <mesh> file .*not a regular file"):
        import_model(mesh, ORBIT)


def test_mjcf_nan_axis_is_one_line_naming_file_and_joint(tmp_path, capfd):
    from chainsat.cli import main

    path = tmp_path / "nan.xml"
    path.write_text(MJCF.replace('axis="0 0 1"', 'axis="nan 0 1"'))
    assert main(["import", str(path), "--orbit", "altitude_km=500",
                 "-o", str(tmp_path / "o.toml")]) == 2
    captured = capfd.readouterr()  # file descriptors: MuJoCo prints from C
    lines = [x for x in (captured.out + captured.err).splitlines() if x.strip()]
    assert len(lines) == 1, lines
    assert "nan.xml: joint 'az'" in lines[0] and "finite" in lines[0]


def test_mjcf_hinge_range_becomes_the_hinge_limits(tmp_path):
    path = tmp_path / "m.xml"
    path.write_text(MJCF.replace('<joint name="az" type="hinge" axis="0 0 1"',
                                 '<joint name="az" type="hinge" axis="0 0 1" range="-1 2"')
                    .replace('<joint name="el" type="hinge" axis="0 1 0"',
                             '<joint name="el" type="hinge" axis="0 1 0" range="-0.5 0.5"'))
    assert import_model(path, ORBIT).hinges[1].limits == ((-1.0, 2.0), (-0.5, 0.5))


def test_mjcf_missing_meshes_are_left_out_unless_a_mass_comes_from_them(tmp_path):
    from chainsat.errors import ChainsatWarning

    text = ('<mujoco><compiler meshdir="meshes"/><asset><mesh name="s" file="gone.stl"/>'
            '</asset><worldbody><body name="a"><freejoint/>{inertial}'
            '<geom type="mesh" mesh="s"/></body></worldbody></mujoco>')
    path = tmp_path / "m.xml"
    path.write_text(text.format(inertial='<inertial pos="0 0 0" mass="3" '
                                         'diaginertia="1 2 2.5"/>'))
    with pytest.warns(ChainsatWarning, match="gone.stl"):
        sc = import_model(path, ORBIT)
    assert sc.total_mass == 3.0
    path.write_text(text.format(inertial=""))
    with pytest.raises(ModelError, match=r"m\.xml: body 'a' mesh = 'gone.stl': takes its mass"):
        import_model(path, ORBIT)

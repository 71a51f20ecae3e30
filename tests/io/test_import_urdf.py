"""URDF import without MuJoCo: massless links, missing meshes, limits and dampers, prismatic
joints, bad input. Expected models are built by hand, frames with scipy's rotations."""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import chainsat
from chainsat.cli import main
from chainsat.errors import ChainsatWarning, ModelError
from chainsat.io.importer import import_model
from chainsat.io.model_file import dumps, loads
from chainsat.model import Body, Hinge, Orbit, Spacecraft

ORBIT = Orbit("altitude_km", 500.0)


def inertial(mass: float, moments=(1.0, 2.0, 2.5), xyz="0 0 0", rpy="0 0 0") -> str:
    a, b, c = moments
    return (f'<inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{mass}"/>'
            f'<inertia ixx="{a}" ixy="0" ixz="0" iyy="{b}" iyz="0" izz="{c}"/></inertial>')


def joint(name, kind, parent, child, xyz="0 0 0", rpy="0 0 0", extra="") -> str:
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{xyz}" rpy="{rpy}"/>{extra}</joint>')


def write(tmp_path, body: str, name="r.urdf"):
    path = tmp_path / name
    path.write_text(f'<robot name="r">{body}</robot>')
    return path


def frequencies(sc: Spacecraft) -> np.ndarray:
    return chainsat.linearize(sc, warn=False).modes().damped_cycles_per_orbit


def quiet_import(path, **kw) -> Spacecraft:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return import_model(path, ORBIT, **kw)


def test_massless_link_keeps_its_frame_for_the_moving_joint_under_it(tmp_path):
    # hub -fixed-> massless mount -revolute-> arm; rpy in all three angles (URDF: extrinsic
    # x-y-z, scipy's "xyz")
    path = write(tmp_path, "".join([
        '<link name="hub">' + inertial(500.0, (400.0, 300.0, 350.0)) + "</link>",
        '<link name="mount"/>',
        '<link name="arm">' + inertial(20.0, (1.0, 30.0, 30.0), "1 0 0") + "</link>",
        joint("fix", "fixed", "hub", "mount", "1 0 0", "0.1 0.2 0.3"),
        joint("j", "continuous", "mount", "arm", "0.5 0 0", "0.2 0 0", '<axis xyz="0 0 1"/>'),
    ]))
    imported = import_model(path, ORBIT)
    Rm = Rotation.from_euler("xyz", [0.1, 0.2, 0.3]).as_matrix()
    Q = Rm @ Rotation.from_euler("xyz", [0.2, 0.0, 0.0]).as_matrix()
    direct = Spacecraft((
        Body("hub", 500.0, (400.0, 300.0, 350.0), l=np.array([1.0, 0, 0]) + Rm @ [0.5, 0, 0]),
        Body("arm", 20.0, Q @ np.diag([1.0, 30.0, 30.0]) @ Q.T, c=Q @ [1.0, 0, 0])),
        (Hinge(kind="revolute", axes=(tuple(Q @ [0, 0, 1.0]),)),), ORBIT)
    assert imported.body_names == ["hub", "arm"]
    np.testing.assert_allclose(frequencies(imported), frequencies(direct), rtol=1e-9)


def test_link_without_inertial_has_no_mass_whatever_its_geometry(tmp_path):
    # MuJoCo's compiler gave this 1 x 0.1 x 0.1 m box 10 kg; URDF says no mass
    box = ('<collision><geometry><box size="1 0.1 0.1"/></geometry></collision>'
           '<visual><geometry><mesh filename="package://nowhere/tool.dae"/></geometry>'
           '</visual>')
    path = write(tmp_path, '<link name="hub">' + inertial(5.0) + "</link>"
                 f'<link name="tool">{box}</link>' + joint("t", "fixed", "hub", "tool", "1 0 0"))
    with pytest.warns(ChainsatWarning, match="tool.*massless") as record:
        sc = import_model(path, ORBIT)
    assert len(record) == 1
    assert sc.n_bodies == 1 and sc.total_mass == 5.0


def test_meshes_are_never_opened(tmp_path):
    fifo = tmp_path / "mesh.stl"
    os.mkfifo(fifo)  # opening it would block the import
    geometry = (f'<visual><geometry><mesh filename="{fifo}"/></geometry></visual>'
                '<collision><geometry><mesh filename="package://absent/m.dae"/></geometry>'
                '</collision>')
    path = write(tmp_path, f'<link name="hub">{inertial(5.0)}{geometry}</link>')
    assert import_model(path, ORBIT).total_mass == 5.0


def test_massive_link_on_a_fixed_joint_is_a_fixed_hinge_and_massless_ones_merge(tmp_path):
    path = write(tmp_path, "".join([
        '<link name="world"/>', '<link name="base">' + inertial(4.0) + "</link>",
        '<link name="flange"/>', '<link name="tool">' + inertial(1.0, xyz="0 0 0.1") + "</link>",
        joint("w", "fixed", "world", "base", "0 0 1"),
        joint("f", "fixed", "base", "flange", "0 0 0.5"),
        joint("t", "fixed", "flange", "tool", "0 0 0.2")]))
    sc = import_model(path, ORBIT)
    # the massless root and flange fold into base; the tool keeps its body on a fixed hinge
    assert sc.body_names == ["base", "tool"] and [h.kind for h in sc.hinges] == ["fixed"]
    np.testing.assert_allclose(sc.bodies[0].l, [0.0, 0.0, 0.7], atol=1e-15)
    np.testing.assert_allclose(sc.bodies[1].c, [0.0, 0.0, 0.1], atol=1e-15)


def test_massless_bodies_that_cannot_merge_are_refused_saying_why(tmp_path):
    axis = '<axis xyz="0 0 1"/>'
    root = write(tmp_path, '<link name="base"/><link name="arm">' + inertial(1.0) + "</link>"
                 + joint("j", "continuous", "base", "arm", extra=axis))
    with pytest.raises(ModelError, match=r"r\.urdf: link 'base'.*B0 floats and needs"):
        import_model(root, ORBIT)
    between = write(tmp_path, "".join([
        '<link name="hub">' + inertial(5.0) + "</link>", '<link name="cross"/>',
        '<link name="arm">' + inertial(1.0) + "</link>",
        joint("j1", "continuous", "hub", "cross", extra=axis),
        joint("j2", "continuous", "cross", "arm", "1 0 0", extra=axis)]), "between.urdf")
    with pytest.raises(ModelError, match=r"link 'cross'.*'j1'.*cannot be merged"):
        import_model(between, ORBIT)


def test_massless_leaf_on_a_moving_joint_is_left_out_with_a_warning(tmp_path):
    path = write(tmp_path, '<link name="hub">' + inertial(5.0) + '</link><link name="probe"/>'
                 + joint("p", "continuous", "hub", "probe", extra='<axis xyz="0 0 1"/>'))
    with pytest.warns(ChainsatWarning, match="probe.*left out"):
        sc = import_model(path, ORBIT)
    assert sc.n_bodies == 1


def test_limits_and_damping_are_kept_and_friction_is_named_once(tmp_path):
    extra = ('<axis xyz="0 1 0"/><limit lower="-1.5" upper="0.25" effort="10" velocity="1"/>'
             '<dynamics damping="0.5" friction="0.1"/>')
    path = write(tmp_path, '<link name="hub">' + inertial(5.0) + '</link><link name="arm">'
                 + inertial(1.0) + "</link>" + joint("j", "revolute", "hub", "arm", "1 0 0",
                                                     extra=extra))
    with pytest.warns(ChainsatWarning) as record:
        sc = import_model(path, ORBIT)
    assert len(record) == 1
    assert "friction" in str(record[0].message) and "effort/velocity" in str(record[0].message)
    h = sc.hinges[0]
    assert h.limits == ((-1.5, 0.25),) and h.damping == 0.5 and h.axes == ((0.0, 1.0, 0.0),)
    again = loads(dumps(sc))
    assert again.hinges[0].limits == h.limits  # limits_rad in the model file


def test_continuous_joint_has_no_limits(tmp_path):
    path = write(tmp_path, '<link name="hub">' + inertial(5.0) + '</link><link name="arm">'
                 + inertial(1.0) + "</link>" + joint("j", "continuous", "hub", "arm"))
    assert import_model(path, ORBIT).hinges[0].limits is None


def test_prismatic_joint_locks_only_on_request(tmp_path):
    body = ('<link name="hub">' + inertial(5.0) + '</link><link name="finger">'
            + inertial(0.1) + "</link>" + joint("slide", "prismatic", "hub", "finger", "0 1 0",
            extra='<axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/>'))
    path = write(tmp_path, body)
    with pytest.raises(ModelError, match=r"'slide'.*--lock-prismatic"):
        import_model(path, ORBIT)
    with pytest.warns(ChainsatWarning) as record:
        sc = import_model(path, ORBIT, lock_prismatic=True)
    assert any("slide locked" in str(w.message) for w in record)
    assert [h.kind for h in sc.hinges] == ["fixed"]


def test_bad_input_names_the_file_and_the_joint(tmp_path):
    path = write(tmp_path, '<link name="hub">' + inertial(5.0) + '</link><link name="arm">'
                 + inertial(1.0) + "</link>"
                 + joint("elbow", "continuous", "hub", "arm", extra='<axis xyz="nan 0 1"/>'))
    with pytest.raises(ModelError, match=r"r\.urdf: joint 'elbow' axis xyz = 'nan 0 1'"):
        import_model(path, ORBIT)
    fifo = tmp_path / "fifo.urdf"
    os.mkfifo(fifo)
    with pytest.raises(ModelError, match="not a regular file"):
        import_model(fifo, ORBIT)


@pytest.mark.parametrize("name", ["two\nlines", "esc\x1b[31m", "x" * 500])
def test_cli_refuses_a_bad_name_before_writing(tmp_path, name):
    path = write(tmp_path, '<link name="hub">' + inertial(5.0) + "</link>")
    out = tmp_path / "m.toml"
    assert main(["import", str(path), "--orbit", "altitude_km=500", "-o", str(out),
                 "--name", name]) == 2
    assert not out.exists()


def test_hinge_limits_are_validated():
    with pytest.raises(ModelError, match=r"limits_rad\[0\].*lower must be below upper"):
        Hinge(kind="revolute", limits=((1.0, -1.0),))
    with pytest.raises(ModelError, match="spherical hinge has no angle limits"):
        Hinge(kind="spherical", limits=((-1.0, 1.0),))
    with pytest.raises(ModelError, match="2 pairs"):
        Hinge(kind="universal", axes=((1.0, 0, 0), (0, 1.0, 0)), limits=((-1.0, 1.0),))


def test_model_file_names_a_bad_limit(tmp_path):
    text = dumps(Spacecraft((Body("a", 1.0, (1.0, 1.0, 1.0), l=(1.0, 0, 0)),
                             Body("b", 1.0, (1.0, 1.0, 1.0))),
                            (Hinge(limits=((-1.0, 1.0),)),), ORBIT))
    with pytest.raises(ModelError, match=r"hinge\[0\]\.limits_rad\[0\]"):
        loads(text.replace("-1.0,", "2.0,"))


def test_two_revolute_joints_through_a_massless_cross_at_one_point_are_a_universal_hinge(
        tmp_path):
    lim = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
    path = write(tmp_path, "".join([
        '<link name="hub">' + inertial(500.0, (400.0, 300.0, 350.0)) + "</link>",
        '<link name="cross"/>',
        '<link name="boom">' + inertial(20.0, (1.0, 30.0, 30.0), "2 0 0") + "</link>",
        joint("az", "revolute", "hub", "cross", "1 0 0", "0 0 0.3",
              '<axis xyz="0 0 1"/>' + lim + '<dynamics damping="0.2"/>'),
        joint("el", "revolute", "cross", "boom", "0 0 0", "0.1 0 0",
              '<axis xyz="0 1 0"/>' + lim)]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # effort and velocity have no counterpart
        imported = import_model(path, ORBIT)
    Rc = Rotation.from_euler("z", 0.3).as_matrix()
    Q = Rc @ Rotation.from_euler("x", 0.1).as_matrix()
    direct = Spacecraft((
        Body("hub", 500.0, (400.0, 300.0, 350.0), l=(1.0, 0.0, 0.0)),
        Body("boom", 20.0, Q @ np.diag([1.0, 30.0, 30.0]) @ Q.T, c=Q @ [2.0, 0, 0])),
        (Hinge(0.0, (0.2, 0.0), kind="universal",
               axes=(tuple(Rc @ [0, 0, 1.0]), tuple(Q @ [0, 1.0, 0]))),), ORBIT)
    assert [h.kind for h in imported.hinges] == ["universal"]
    assert imported.hinges[0].limits == ((-1.0, 1.0), (-1.0, 1.0))
    np.testing.assert_allclose(frequencies(imported), frequencies(direct), rtol=1e-9)


def test_fixed_links_that_are_no_body_on_their_own_merge_into_their_parent(tmp_path):
    # a sensor frame with mass but no inertia, and a root whose own inertia is singular
    # (rank one, as some stock quadrupeds ship it) that takes the trunk fixed to it
    singular = ('<inertial><mass value="0.001"/><inertia ixx="1e-6" ixy="1e-6" ixz="1e-6" '
                'iyy="1e-6" iyz="1e-6" izz="1e-6"/></inertial>')
    point = ('<inertial><mass value="0.01"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" '
             'izz="0"/></inertial>')
    path = write(tmp_path, "".join([
        f'<link name="base">{singular}</link>', '<link name="trunk">' + inertial(5.0) + "</link>",
        f'<link name="optical_frame">{point}</link>',
        '<link name="arm">' + inertial(1.0, xyz="0.5 0 0") + "</link>",
        joint("b", "fixed", "base", "trunk", "0 0 0.1"),
        joint("o", "fixed", "trunk", "optical_frame", "0.2 0 0"),
        joint("a", "fixed", "trunk", "arm", "0 0.3 0")]))
    sc = import_model(path, ORBIT)
    assert sc.body_names == ["base", "arm"] and [h.kind for h in sc.hinges] == ["fixed"]
    assert sc.bodies[0].mass == pytest.approx(5.011, rel=1e-15)

"""Stock robot descriptions from example-robot-data import unedited and give modes; their
composite mass properties agree with Pinocchio's reading of the same files."""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from importlib.metadata import PackageNotFoundError, distribution

import numpy as np
import pytest

import chainsat
from chainsat.io.importer import import_model
from chainsat.model import Orbit, Spacecraft

try:
    ROBOTS = distribution("example-robot-data").locate_file(
        "cmeel.prefix/share/example-robot-data/robots")
except PackageNotFoundError:
    ROBOTS = None
pytestmark = pytest.mark.skipif(ROBOTS is None or not ROBOTS.is_dir(),
                                reason="example-robot-data (test extra) is not installed")

FILES = {
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "kinova": "kinova_description/robots/kinova.urdf",
    "solo12": "solo_description/robots/solo12.urdf",
}
ORBIT = Orbit("altitude_km", 500.0)


def robot(key: str) -> Spacecraft:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return import_model(ROBOTS / FILES[key], ORBIT, lock_prismatic=key == "panda")


def composite(sc: Spacecraft) -> tuple[float, np.ndarray]:
    """Total mass and the inertia about the composite mass centre, from the model's fields:
    each body's reference point is its parent's plus the hinge offset (``at``, else the
    parent's ``l``); its mass centre lies ``c`` beyond (all in the common body-frame axes)."""
    ref, centre = [], []
    for k, b in enumerate(sc.bodies):
        if k == 0:
            ref.append(np.zeros(3))
        else:
            p, h = sc.parents[k], sc.hinges[k - 1]
            ref.append(ref[p] + np.array(h.at if h.at is not None else sc.bodies[p].l))
        centre.append(ref[-1] + np.array(b.c))
    m = np.array([b.mass for b in sc.bodies])
    r = np.array(centre) - (m @ np.array(centre)) / m.sum()
    inertia = sum(np.array(b.inertia) + mk * (d @ d * np.eye(3) - np.outer(d, d))
                  for b, mk, d in zip(sc.bodies, m, r, strict=True))
    return float(m.sum()), inertia


@pytest.mark.parametrize("key", list(FILES))
def test_stock_robot_imports_unedited_and_gives_modes(key):
    sc = robot(key)
    urdf = ET.parse(ROBOTS / FILES[key]).getroot()
    moving = [j for j in urdf.iter("joint") if j.get("type") in ("revolute", "continuous")]
    assert sum(h.ndof for h in sc.hinges) == len(moving)
    # every link with mass is in the model, alone or merged (massless ones fold in)
    total = sum(float(i.find("mass").get("value")) for i in urdf.iter("inertial"))
    assert sc.total_mass == pytest.approx(total, rel=1e-14)
    limited = {j.get("name"): (float(j.find("limit").get("lower")),
                               float(j.find("limit").get("upper")))
               for j in moving if j.get("type") == "revolute"}
    kept = sorted(h.limits[0] for h in sc.hinges if h.limits)
    assert kept == sorted(limited.values())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lin = chainsat.linearize(sc)
        res = lin.modes()
    assert lin.n == 3 + len(moving)
    assert np.all(np.isfinite(res.eigenvalues))
    # spring-free hinge angles of the equilibrium are reported wrapped to (-pi, pi]
    assert np.all(lin.phi_eq > -math.pi) and np.all(lin.phi_eq <= math.pi)


@pytest.mark.parametrize("key", list(FILES))
def test_mass_properties_match_pinocchio(key):
    pin = pytest.importorskip("pinocchio", reason="Pinocchio (pin) is not installed")
    path = str(ROBOTS / FILES[key])
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    data = model.createData()
    pin.ccrba(model, data, pin.neutral(model), np.zeros(model.nv))
    mass, inertia = composite(robot(key))
    assert mass == pytest.approx(pin.computeTotalMass(model), rel=1e-14)
    # centroidal inertia, root-link axes at the neutral configuration (all joints at zero)
    scale = np.abs(data.Ig.inertia).max()
    np.testing.assert_allclose(inertia, data.Ig.inertia, rtol=0, atol=1e-13 * scale)


def test_cli_imports_panda_with_its_fingers_locked(tmp_path, capsys):
    from chainsat.cli import main

    out = tmp_path / "panda.toml"
    args = ["import", str(ROBOTS / FILES["panda"]), "--orbit", "altitude_km=500", "-o", str(out)]
    assert main(args) == 2 and not out.exists()  # prismatic fingers: refused by name
    assert "panda_finger_joint1" in capsys.readouterr().err
    assert main([*args, "--lock-prismatic", "-q"]) == 0
    assert "7 revolute, 3 fixed" in capsys.readouterr().err
    sc = chainsat.load(out)
    assert sc.total_mass == pytest.approx(robot("panda").total_mass, rel=1e-15)
    assert [h.limits for h in sc.hinges] == [h.limits for h in robot("panda").hinges]

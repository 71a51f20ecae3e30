"""Trees: a hub with two wings equals the chain rooted at one wing (an independent planar
route), and a tree locked by fixed hinges is the rigid composite body."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import chainsat
from chainsat.errors import ModelError
from chainsat.model import Body, Hinge, Orbit, Spacecraft

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
ORBIT = Orbit("altitude_km", 500.0)


def _hub_two_wings(kind: str = "revolute") -> tuple[Spacecraft, Spacecraft]:
    """The same spacecraft as a tree rooted at the hub and as a chain rooted at one wing."""
    hub_I, wing_I = (500.0, 400.0, 700.0), (20.0, 150.0, 160.0)
    a, b = np.array([1.2, 0.0, 0.0]), np.array([-0.8, 0.0, 0.0])   # hinge points on the hub
    cA, cB = np.array([2.5, 0.0, 0.0]), np.array([-3.0, 0.0, 0.0])  # wing mass centres
    tree = Spacecraft(
        (Body("hub", 900.0, hub_I),
         Body("A", 40.0, wing_I, c=cA, parent="hub"),
         Body("B", 55.0, wing_I, c=cB, parent="hub")),
        (Hinge(0.02, kind=kind, at=a), Hinge(0.03, kind=kind, at=b)), ORBIT)
    chain = Spacecraft(
        (Body("A", 40.0, wing_I, l=-cA),          # from A's mass centre to hinge A
         Body("hub", 900.0, hub_I, c=-a, l=b - a),  # hinge A -> hub centre; hinge A -> hinge B
         Body("B", 55.0, wing_I, c=cB)),
        (Hinge(0.02, kind=kind), Hinge(0.03, kind=kind)), ORBIT)
    return tree, chain


def test_tree_equals_the_rerooted_chain_of_the_planar_route():
    tree, chain = _hub_two_wings()
    assert tree.needs_3d and not tree.is_chain and chain.is_planar
    planar = chainsat.linearize(chain).modes()          # exact.py: the planar Lagrangian
    res = chainsat.linearize(tree).modes()               # the O(N) recursion on the tree
    pitch = [f for f, lab in zip(res.damped_cycles_per_orbit, res.labels, strict=True)
             if lab == "pitch"]
    np.testing.assert_allclose(pitch, planar.cycles_per_orbit, rtol=1e-9)


def test_spherical_tree_equals_the_rerooted_spherical_chain():
    tree, chain = _hub_two_wings("spherical")
    f_tree = chainsat.linearize(tree).modes().damped_cycles_per_orbit
    f_chain = chainsat.linearize(chain, spatial=True).modes().damped_cycles_per_orbit
    np.testing.assert_allclose(f_tree, f_chain, rtol=1e-8)


def test_locked_tree_is_the_rigid_composite_body():
    sc = chainsat.load(EXAMPLES / "two_wing_hub.toml")
    import dataclasses

    locked = dataclasses.replace(sc, hinges=tuple(dataclasses.replace(
        h, kind="fixed", axes=None, stiffness=0.0, damping=0.0) for h in sc.hinges),
        initial=None)
    res = chainsat.linearize(locked).modes()
    # composite inertia about the composite mass centre, by the parallel-axis theorem
    centres = [np.zeros(3)] + [np.array(h.at) + np.array(b.c)
                               for b, h in zip(locked.bodies[1:], locked.hinges, strict=True)]
    inertias = [np.array(b.inertia) for b in locked.bodies]
    m = np.array([b.mass for b in locked.bodies])
    G = np.sum(m[:, None] * np.array(centres), axis=0) / m.sum()
    J = sum(I + mk * ((r - G) @ (r - G) * np.eye(3) - np.outer(r - G, r - G))
            for I, mk, r in zip(inertias, m, centres, strict=True))
    rigid = Spacecraft((Body("rigid", m.sum(), J),), (), ORBIT)
    expected = chainsat.linearize(rigid, spatial=True, warn=False).modes()
    np.testing.assert_allclose(res.damped_cycles_per_orbit, expected.damped_cycles_per_orbit,
                               rtol=1e-9)


def test_tree_parent_must_come_first():
    with pytest.raises(ModelError, match="listed before"):
        Spacecraft((Body("hub", 1.0, (1, 1, 1)), Body("A", 1.0, (1, 1, 1), parent="B"),
                    Body("B", 1.0, (1, 1, 1))), (Hinge(), Hinge()), ORBIT)


def test_paper_model_refuses_a_tree():
    tree, _ = _hub_two_wings()
    with pytest.raises(ModelError, match="three-dimensional"):
        chainsat.simulate(tree, 0.1, model="paper")

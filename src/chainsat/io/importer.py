"""Import a chainsat model from URDF or MJCF, through MuJoCo's own model compiler.

MuJoCo (the ``import`` extra) parses both formats and compiles them into one model: each
body's mass, mass-centre position and principal inertia with the rotation of its principal
frame, its placement in its parent at the reference configuration, and its joints with their
anchors and axes. Static bodies are kept (``fusestatic`` off) so that a fixed joint becomes a
``fixed`` hinge.

Frames: chainsat's body frames coincide with the orbital frame when every hinge coordinate
is zero, so all of them are parallel in the reference configuration. We take the root body's
frame for all of them: body k's vectors and inertia are rotated from its own MuJoCo frame by
its orientation relative to the root at the reference configuration. The root link becomes
B0 (floating); the root frame's axes are F_t's at zero attitude (x along the local vertical,
y along track, z the orbit normal). Units are SI in both formats.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import ModelError
from ..model import Body, Hinge, Orbit, Spacecraft
from ..rotations import quat_to_matrix

# mjtJoint: free 0, ball 1, slide 2, hinge 3
_FREE, _BALL, _SLIDE, _HINGE = 0, 1, 2, 3


#: Most bodies (URDF links, MJCF bodies) imported: MuJoCo's compiler takes about N^3 time
#: (11 s for 1,000 links, 13 min for 5,000) inside one call that no signal interrupts.
MAX_IMPORT_BODIES = 1000
#: Largest URDF or MJCF file read (and each included file), bytes.
MAX_SOURCE_BYTES = 64 * 2**20
_FILE_ATTRIBUTES = ("file", "filename")


def check_sources(path: str | os.PathLike) -> int:
    """Refuse, before MuJoCo reads anything, what would block or take too long: a source, an
    ``<include>`` or a referenced mesh, texture or height field that is not a regular file
    (a FIFO would hang the compiler), and trees of more than :data:`MAX_IMPORT_BODIES`
    bodies. Returns the number of bodies (URDF links, MJCF bodies) found.
    """
    import xml.etree.ElementTree as ET

    from .atomic import check_input_file

    bodies = 0
    todo, seen = [Path(path)], set()
    while todo:
        source = todo.pop()
        check_input_file(source, "file" if source == Path(path) else "<include file>",
                         MAX_SOURCE_BYTES)
        if source.resolve() in seen:
            continue
        seen.add(source.resolve())
        try:
            root = ET.parse(source).getroot()
        except ET.ParseError as err:
            raise ModelError("file", str(source), f"is not XML: {err}") from None
        bodies += sum(1 for e in root.iter() if e.tag in ("link", "body"))
        base = source.parent
        dirs = {"mesh": base, "hfield": base, "texture": base, "skin": base}
        for compiler in root.iter("compiler"):
            for key, tags in (("assetdir", dirs), ("meshdir", ("mesh", "skin")),
                              ("texturedir", ("texture",))):
                if compiler.get(key):
                    for tag in tags:
                        dirs[tag] = base / compiler.get(key)
        for element in root.iter():
            for attr in _FILE_ATTRIBUTES:
                name = element.get(attr)
                if not name or name.startswith("package://"):
                    continue
                ref = Path(name) if os.path.isabs(name) else (
                    base / name if element.tag == "include" else dirs.get(element.tag, base)
                    / name)
                if element.tag == "include":
                    todo.append(ref)
                elif ref.exists():  # a missing file is MuJoCo's to report
                    check_input_file(ref, f"<{element.tag} {attr}>")
    if bodies > MAX_IMPORT_BODIES:
        raise ModelError("file", str(path), f"has {bodies} bodies; chainsat imports at most "
                         f"{MAX_IMPORT_BODIES} (MuJoCo's compiler grows as N^3 and cannot be "
                         "interrupted)")
    return bodies


def _compile(path: str | os.PathLike):
    check_sources(path)
    try:
        import mujoco
    except ImportError:
        raise ModelError("import", str(path), "needs MuJoCo's model compiler: pip install "
                         "'chainsat[import]'") from None
    try:
        spec = mujoco.MjSpec.from_file(str(path))
        spec.compiler.fusestatic = False
        return spec.compile()
    except (ValueError, RuntimeError, mujoco.FatalError) as err:  # type: ignore[attr-defined]
        message = " ".join(str(err).split())
        raise ModelError("file", str(path), f"MuJoCo cannot compile it: {message}") from None


def import_model(path: str | os.PathLike, orbit: Orbit, name: str | None = None) -> Spacecraft:
    """A :class:`Spacecraft` from a URDF or MJCF file.

    Parameters
    ----------
    path : path
        URDF (root element ``robot``) or MJCF (``mujoco``) file.
    orbit : Orbit
        The orbit to fly (neither format has one).
    name : str, optional
        Model name (default: the file's model name).

    Returns
    -------
    Spacecraft
        Links/bodies to bodies (mass, mass centre, full inertia tensor), joint stiffness and
        damping to hinge springs and dampers (isotropic for a ball joint), revolute and
        continuous joints to revolute hinges with their axes, two hinge joints of one body at
        one anchor to a universal hinge, ball joints to spherical hinges, fixed joints (or none)
        to fixed hinges; the root body is B0.

    Raises
    ------
    ModelError
        Prismatic or other joints (named), several roots, massless bodies, a file MuJoCo
        cannot compile.
    """
    m = _compile(path)
    names = [m.body(i).name or f"body{i}" for i in range(m.nbody)]
    roots = [i for i in range(1, m.nbody) if m.body_parentid[i] == 0]
    if len(roots) != 1:
        raise ModelError("file", str(path), f"needs exactly one root body under the world; "
                         f"found {len(roots)}: {', '.join(names[i] for i in roots)}")
    root = roots[0]
    order = [root]
    for i in range(1, m.nbody):  # MuJoCo numbers bodies depth-first: parents come first
        if i != root and m.body_parentid[i] != 0:
            order.append(i)
    # orientation of each body frame relative to the root at the reference configuration
    Q = {root: np.eye(3)}
    for i in order[1:]:
        Q[i] = Q[m.body_parentid[i]] @ quat_to_matrix(m.body_quat[i])
    ref = {}   # each body's chainsat reference point in its own MuJoCo frame
    bodies, hinges = [], []
    for i in order:
        mass = float(m.body_mass[i])
        if mass <= 0.0:
            raise ModelError(f"body {names[i]!r}", mass, "has no mass; give it an inertial")
        Ri = quat_to_matrix(m.body_iquat[i])
        inertia = Q[i] @ Ri @ np.diag(m.body_inertia[i]) @ Ri.T @ Q[i].T
        inertia = 0.5 * (inertia + inertia.T)
        # round-off of the frame products (1e-14 of the moments) is not a product of inertia
        inertia[np.abs(inertia) < 1e-12 * np.abs(inertia).max()] = 0.0
        joints = list(range(m.body_jntadr[i], m.body_jntadr[i] + m.body_jntnum[i]))
        kinds = [int(m.jnt_type[j]) for j in joints]
        if i == root:
            if any(k != _FREE for k in kinds):
                raise ModelError(f"joint {m.joint(joints[0]).name!r}", "root",
                                 "the root body floats; it can have no joint but a free one")
            ref[i] = np.array(m.body_ipos[i])
            bodies.append(Body(names[i], mass, inertia))
            continue
        for j, k in zip(joints, kinds, strict=True):
            if k not in (_HINGE, _BALL):
                kind = {_FREE: "free", _SLIDE: "prismatic (slide)"}.get(k, str(k))
                raise ModelError(f"joint {m.joint(j).name!r}", kind,
                                 "chainsat hinges rotate only: revolute, continuous, ball or "
                                 "fixed joints are supported")
        anchors = [np.array(m.jnt_pos[j]) for j in joints]
        if any(np.max(np.abs(a - anchors[0])) > 1e-12 for a in anchors[1:]):
            raise ModelError(f"body {names[i]!r}", "joints at different anchors",
                             "several joints of one body must share one anchor point")
        anchor = anchors[0] if anchors else np.zeros(3)
        axes = [Q[i] @ np.array(m.jnt_axis[j]) for j in joints]
        # joint springs (MJCF stiffness) and dampers (damping, per degree of freedom)
        k = [float(m.jnt_stiffness[j]) for j in joints]
        d = [float(x) for j in joints for x in
             m.dof_damping[m.jnt_dofadr[j]:m.jnt_dofadr[j] + (3 if m.jnt_type[j] == _BALL else 1)]]
        if kinds == [_HINGE]:
            hinge = Hinge(k[0], d[0], kind="revolute", axes=(tuple(axes[0]),))
        elif kinds == [_HINGE, _HINGE]:
            hinge = Hinge(tuple(k), tuple(d), kind="universal",
                          axes=(tuple(axes[0]), tuple(axes[1])))
        elif kinds == [_BALL]:
            hinge = Hinge(k[0], tuple(d), kind="spherical")
        elif not kinds:
            hinge = Hinge(kind="fixed")
        else:
            raise ModelError(f"body {names[i]!r}", f"{len(kinds)} joints",
                             "one hinge, two hinges (universal), one ball or none (fixed)")
        p = m.body_parentid[i]
        # the hinge point in the parent's MuJoCo frame, then relative to the parent's reference
        at_parent = np.array(m.body_pos[i]) + quat_to_matrix(m.body_quat[i]) @ anchor
        at = Q[p] @ (at_parent - ref[p])
        ref[i] = anchor
        c = Q[i] @ (np.array(m.body_ipos[i]) - anchor)
        hinge = Hinge(hinge.stiffness, hinge.damping, hinge.kind, hinge.axes,
                      at=tuple(float(x) for x in at))
        bodies.append(Body(names[i], mass, inertia, c=tuple(float(x) for x in c),
                           parent=names[p]))
        hinges.append(hinge)
    # a plain chain keeps the chain fields: parent implied, hinge at the parent's l
    model_name = name or os.path.splitext(os.path.basename(os.fspath(path)))[0] or "imported"
    return _as_chain_if_possible(Spacecraft(tuple(bodies), tuple(hinges), orbit,
                                            name=model_name))


def _as_chain_if_possible(sc: Spacecraft) -> Spacecraft:
    """Write a chain with l_m (the paper's fields) instead of parent and at_m."""
    if any(p != k - 1 for k, p in enumerate(sc.parents) if k):
        return sc
    bodies = list(sc.bodies)
    hinges = list(sc.hinges)
    for k in range(1, len(bodies)):
        b = bodies[k - 1]
        bodies[k - 1] = Body(b.name, b.mass, b.inertia, l=hinges[k - 1].at, c=b.c)
        h = hinges[k - 1]
        hinges[k - 1] = Hinge(h.stiffness, h.damping, h.kind,
                              h.axes if h.kind in ("revolute", "universal") else None)
    last = bodies[-1]
    bodies[-1] = Body(last.name, last.mass, last.inertia, c=last.c)
    return Spacecraft(tuple(bodies), tuple(hinges), sc.orbit, name=sc.name)

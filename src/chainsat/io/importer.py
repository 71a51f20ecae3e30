"""Import a chainsat model from URDF (read here) or MJCF (through MuJoCo's compiler).

URDF is read with the standard library's XML parser, on purpose. The dynamics need only a
small, fully specified subset of the format: each link's ``<inertial>`` (mass, mass-centre
origin, inertia tensor) and each joint's type, origin, axis, ``<limit>`` and ``<dynamics>``.
Reading that subset directly

- never opens a mesh (``<visual>`` and ``<collision>`` never enter the dynamics), so a file
  imports without its meshes, its ``package://`` packages or their decoders, and a mesh that is
  a FIFO cannot block the import;
- keeps the URDF meaning of a link without ``<inertial>``: no mass (MuJoCo's compiler invents
  one from the collision geometry at 1000 kg/m^3);
- merges massless links into their parent through fixed joints as Pinocchio and MuJoCo do,
  in one pass over the links (MuJoCo's compile grows about as N^3; here a 1,000-link chain
  imports in 1.7 s and a 5,000-link one in 11 s, most of it the validation of each body).

Kept URDF parsers were weighed: ``urdf_parser_py`` (last release 2021) and ``yourdfpy``
(kept; needs lxml and trimesh, built around meshes and scene graphs) would parse the same few
elements, while the merging of links and the change of frames are chainsat's own either way;
Pinocchio's parser (urdfdom) is a 400 MB install. Pinocchio is the independent check of the
mass properties in the test suite instead.

MJCF is richer (defaults, includes, inertia from geoms, compiler options): MuJoCo (the
``import`` extra) compiles it, after a check that no file it would read (the model, an
``<include>``, an asset) is a FIFO or device, with the meshes whose files are missing left out
(unless a body takes its mass from one), and with its warnings caught (a warning it would
print becomes one chainsat warning, and none is shown beside an error). Static bodies are
kept (``fusestatic`` off) so that a body without joints becomes a ``fixed`` hinge.

Frames: chainsat's body frames coincide with the orbital frame when every hinge coordinate
is zero, so all of them are parallel in the reference configuration. We take the root link's
frame for all of them: each link's vectors and inertia are rotated from its own frame by its
orientation relative to the root at zero joint angles. The root link becomes B0 (floating);
the root frame's axes are F_t's at zero attitude (x along the local vertical, y along track,
z the orbit normal). Units are SI in both formats.
"""

from __future__ import annotations

import os
import stat
import xml.etree.ElementTree as ET
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ChainsatWarning, ModelError, warn
from ..model import (
    MASS_RANGE_KG,
    MIN_INERTIA_KG_M2,
    Body,
    Hinge,
    Orbit,
    Spacecraft,
    check_name,
)
from ..rotations import quat_to_matrix

#: Largest URDF or MJCF file read, bytes (a 5,000-link URDF is about 5 MB).
MAX_SOURCE_BYTES = 64 * 2**20

# mjtJoint: free 0, ball 1, slide 2, hinge 3
_FREE, _BALL, _SLIDE, _HINGE = 0, 1, 2, 3


def _regular(path: str | os.PathLike, what: str) -> os.stat_result:
    """The stat of ``path`` if it is a regular file (a FIFO or device would block)."""
    try:
        st = os.stat(path)
    except OSError as err:
        raise ModelError(what, str(path), f"cannot be read ({err.strerror or err})") from None
    if not stat.S_ISREG(st.st_mode):
        raise ModelError(what, str(path), "is not a regular file (a FIFO, device or directory "
                                          "would block or never end)")
    return st


def _read_source(path: str | os.PathLike) -> bytes:
    st = _regular(path, "file")
    if st.st_size > MAX_SOURCE_BYTES:
        raise ModelError("file", str(path), f"is {st.st_size} bytes; import reads at most "
                                            f"{MAX_SOURCE_BYTES} bytes")
    try:
        with open(path, "rb") as f:
            return f.read(MAX_SOURCE_BYTES + 1)
    except OSError as err:
        raise ModelError("file", str(path), f"cannot be read ({err.strerror or err})") from None


def import_model(path: str | os.PathLike, orbit: Orbit, name: str | None = None, *,
                 lock_prismatic: bool = False) -> Spacecraft:
    """A :class:`Spacecraft` from a URDF or MJCF file.

    Parameters
    ----------
    path : path
        URDF (root element ``robot``) or MJCF (``mujoco``) file.
    orbit : Orbit
        The orbit to fly (neither format has one).
    name : str, optional
        Model name (default: the file's stem).
    lock_prismatic : bool
        Lock prismatic (slide) joints at their zero position, with a warning (chainsat hinges
        only rotate); by default they are refused.

    Returns
    -------
    Spacecraft
        Links to bodies (mass, mass centre, full inertia tensor); massless links merged into
        their parent through fixed joints (keeping their frames for the joints below them);
        revolute and continuous joints to revolute hinges with their axes, limits
        (``Hinge.limits``) and dampers, two of them through a massless cross at one point to
        a universal hinge; a link with mass on a fixed joint to a fixed hinge. MJCF: joint
        stiffness and damping to hinge springs and dampers, two hinge joints of one body at
        one anchor to a universal hinge, ball joints to spherical hinges, a body without
        joints to a fixed hinge. The root link is B0.

    Raises
    ------
    ModelError
        One line naming the file and the link or joint: a joint chainsat cannot model
        (floating, planar, prismatic unless locked), a massless link that cannot be merged
        (the root, or one between two moving joints), a malformed field, a FIFO.
    """
    source = str(path)
    if name is not None:
        check_name("--name", name)
    raw = _read_source(path)
    try:
        root = ET.fromstring(raw)
    except ET.ParseError as err:
        raise ModelError("file", source, f"is not well-formed XML ({err})") from None
    model_name = name or os.path.splitext(os.path.basename(source))[0] or "imported"
    try:
        model_name = check_name("name", model_name)
    except ModelError:  # a file name that is no model name
        model_name = "imported"
    if root.tag == "robot":
        try:
            return _from_urdf(root, source, orbit, lock_prismatic, model_name)
        except ModelError as err:
            raise err.with_source(source) from None
    if root.tag == "mujoco":
        return _from_mjcf(path, root, orbit, lock_prismatic, model_name)
    raise ModelError("file", source, f"root element <{root.tag}> is neither URDF's <robot> "
                                     "nor MJCF's <mujoco>")


# ----------------------------------------------------------------------------- URDF


@dataclass
class _Link:
    name: str
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))      # in the link frame
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))  # about com
    has_inertial: bool = False
    has_geometry: bool = False


@dataclass
class _Joint:
    name: str
    kind: str
    parent: str
    child: str
    xyz: np.ndarray
    R: np.ndarray
    axis: np.ndarray
    limits: tuple[float, float] | None
    damping: float


def _numbers(text: str | None, count: int, what: str, default: tuple) -> np.ndarray:
    if text is None:
        return np.array(default, dtype=float)
    parts = text.split()
    try:
        values = np.array([float(p) for p in parts], dtype=float)
    except ValueError:
        values = np.array([])
    if values.size != count or not np.all(np.isfinite(values)):
        raise ModelError(what, text, f"must be {count} finite number{'s' * (count > 1)}")
    return values


def _number(element: ET.Element, attr: str, what: str, default: float | None = None) -> float:
    text = element.get(attr)
    if text is None:
        if default is None:
            raise ModelError(f"{what} {attr}", None, "missing required attribute")
        return default
    return float(_numbers(text, 1, f"{what} {attr}", ())[0])


def _rpy(rpy: np.ndarray) -> np.ndarray:
    """URDF's fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    (cr, cp, cy), (sr, sp, sy) = np.cos(rpy), np.sin(rpy)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _origin(element: ET.Element, what: str) -> tuple[np.ndarray, np.ndarray]:
    origin = element.find("origin")
    if origin is None:
        return np.zeros(3), np.eye(3)
    xyz = _numbers(origin.get("xyz"), 3, f"{what} origin xyz", (0.0, 0.0, 0.0))
    rpy = _numbers(origin.get("rpy"), 3, f"{what} origin rpy", (0.0, 0.0, 0.0))
    return xyz, _rpy(rpy)


_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
_JOINT_KINDS = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
_DYNAMICS_KEPT = {"damping"}
_LIMIT_KEPT = {"lower", "upper"}


def _link(el: ET.Element) -> _Link:
    name = el.get("name")
    if not name:
        raise ModelError("link name", name, "every <link> needs a name")
    link = _Link(name, has_geometry=el.find("visual") is not None
                 or el.find("collision") is not None)
    inertial = el.find("inertial")
    if inertial is None:
        return link
    what = f"link {name!r} inertial"
    xyz, R = _origin(inertial, what)
    mass_el = inertial.find("mass")
    mass = _number(mass_el, "value", f"{what} mass") if mass_el is not None else 0.0
    if mass < 0.0:
        raise ModelError(f"{what} mass", mass, "must be >= 0 kg")
    inertia_el = inertial.find("inertia")
    v = ([_number(inertia_el, key, f"{what} inertia", 0.0) for key in _INERTIA_KEYS]
         if inertia_el is not None else [0.0] * 6)
    inertia = np.array([[v[0], v[1], v[2]], [v[1], v[3], v[4]], [v[2], v[4], v[5]]])
    link.mass, link.com, link.inertia = mass, xyz, R @ inertia @ R.T
    link.has_inertial = True
    return link


def _joint(el: ET.Element, ignored: Counter) -> _Joint:
    name = el.get("name") or "(unnamed)"
    what = f"joint {name!r}"
    kind = el.get("type")
    if kind not in _JOINT_KINDS:
        raise ModelError(f"{what} type", kind, f"must be one of {', '.join(_JOINT_KINDS)}")
    ends = []
    for tag in ("parent", "child"):
        e = el.find(tag)
        if e is None or not e.get("link"):
            raise ModelError(f"{what} {tag}", None, f"needs <{tag} link=\"...\"/>")
        ends.append(e.get("link"))
    xyz, R = _origin(el, what)
    axis = np.array([1.0, 0.0, 0.0])
    limits = None
    damping = 0.0
    if kind in ("revolute", "continuous", "prismatic"):
        axis_el = el.find("axis")
        if axis_el is not None:
            axis = _numbers(axis_el.get("xyz"), 3, f"{what} axis xyz", (1.0, 0.0, 0.0))
        norm = float(np.linalg.norm(axis))
        if norm == 0.0:
            raise ModelError(f"{what} axis xyz", axis_el.get("xyz"), "must be a nonzero vector")
        axis = axis / norm
        limit = el.find("limit")
        if limit is not None:
            extra = sorted(set(limit.attrib) - _LIMIT_KEPT)
            if extra:
                ignored[f"<limit> {'/'.join(extra)}"] += 1
            if kind == "revolute":
                lo = _number(limit, "lower", f"{what} limit", 0.0)
                hi = _number(limit, "upper", f"{what} limit", 0.0)
                if lo < hi:
                    limits = (lo, hi)
                else:
                    warn(f"{what}: limit lower = {lo:g} >= upper = {hi:g} rad leaves no "
                         "range; imported without limits", ChainsatWarning)
        elif kind == "revolute":
            raise ModelError(f"{what} limit", None, "a revolute joint needs <limit> (URDF); "
                                                    "use type=\"continuous\" for none")
        dyn = el.find("dynamics")
        if dyn is not None:
            damping = _number(dyn, "damping", f"{what} dynamics", 0.0)
            if damping < 0.0:
                raise ModelError(f"{what} dynamics damping", damping, "must be >= 0 N m s/rad")
            extra = sorted(k for k in set(dyn.attrib) - _DYNAMICS_KEPT
                           if _number(dyn, k, f"{what} dynamics", 0.0) != 0.0)
            if extra:
                ignored[f"<dynamics> {'/'.join(extra)}"] += 1
        for tag in ("mimic", "safety_controller", "calibration"):
            if el.find(tag) is not None:
                ignored[f"<{tag}>"] += 1
    return _Joint(name, kind, ends[0], ends[1], xyz, R, axis, limits, damping)


def _central(m: float, first: np.ndarray, about_root: np.ndarray) -> tuple[float, np.ndarray]:
    """Mass and inertia about the mass centre from the sums about the root frame's origin."""
    if m == 0.0:
        return 0.0, np.zeros((3, 3))
    c = first / m
    return m, about_root - m * (c @ c * np.eye(3) - np.outer(c, c))


def _is_body(m: float, inertia: np.ndarray) -> bool:
    """Whether a mass and central inertia make a chainsat body (the ranges of Body)."""
    if not MASS_RANGE_KG[0] <= m <= MASS_RANGE_KG[1]:
        return False
    sym = 0.5 * (inertia + inertia.T)
    return bool(np.linalg.eigvalsh(sym)[0] >= MIN_INERTIA_KG_M2)


def _from_urdf(robot: ET.Element, source: str, orbit: Orbit, lock_prismatic: bool,
               name: str) -> Spacecraft:
    """Links and joints of a URDF robot to chainsat bodies and hinges (see the module doc)."""
    ignored: Counter = Counter()
    links: dict[str, _Link] = {}
    for el in robot.findall("link"):
        link = _link(el)
        if link.name in links:
            raise ModelError("link name", link.name, "link names must be unique")
        links[link.name] = link
    if not links:
        raise ModelError("robot", robot.get("name"), "has no <link>")
    joints = [_joint(el, ignored) for el in robot.findall("joint")]
    for tag in sorted({el.tag for el in robot} - {"link", "joint", "material"}):
        ignored[f"<{tag}>"] += 1
    below: dict[str, list[_Joint]] = {n: [] for n in links}
    inboard: dict[str, _Joint] = {}
    for j in joints:
        for end in (j.parent, j.child):
            if end not in links:
                raise ModelError(f"joint {j.name!r}", end, "names no <link> of the file")
        if j.child in inboard:
            raise ModelError(f"link {j.child!r}", j.name, f"is the child of two joints "
                             f"({inboard[j.child].name!r} and {j.name!r}); URDF is a tree")
        inboard[j.child] = j
        below[j.parent].append(j)
    roots = [n for n in links if n not in inboard]
    if len(roots) != 1:
        raise ModelError("robot", f"{len(roots)} root links", "must be a tree with one root "
                         f"link (found: {', '.join(roots[:5]) or 'none: a loop'})")
    locked = [j.name for j in joints if j.kind == "prismatic"]
    if locked and not lock_prismatic:
        raise ModelError(f"joint {locked[0]!r}", "prismatic", "chainsat hinges rotate only; "
                         "lock prismatic joints at zero with --lock-prismatic "
                         "(lock_prismatic=True)")
    for j in joints:
        if j.kind in ("floating", "planar"):
            raise ModelError(f"joint {j.name!r}", j.kind, "chainsat hinges are revolute, "
                             "universal, spherical or fixed; only the root floats")

    # every link's pose in the root frame at zero joint angles (depth first: parents first,
    # each branch of a tree together, in the file's order)
    order, pose, stack = [], {roots[0]: (np.zeros(3), np.eye(3))}, [roots[0]]
    while stack:
        name = stack.pop()
        order.append(name)
        p, R = pose[name]
        for j in below[name]:
            pose[j.child] = (p + R @ j.xyz, R @ j.R)
        stack.extend(j.child for j in reversed(below[name]))
    if len(order) != len(links):
        raise ModelError("robot", source, "its joints form a loop")

    # bodies: a massless link merges into its parent through a fixed (or locked prismatic)
    # joint, and so does any fixed link that is no body on its own (mass below chainsat's
    # range, inertia not positive definite) or whose parent is none yet (a massless root or a
    # massless link on a moving joint keeps its frame and takes the mass fixed to it); a link
    # that is a body on a fixed joint stays one, on a fixed hinge
    moving = {j.child for j in joints if j.kind in ("revolute", "continuous")}
    group: dict[str, str] = {}
    sums: dict[str, list] = {}  # per body so far: mass, first moment, inertia about the root
    for name in order:
        link = links[name]
        p, R = pose[name]
        r = p + R @ link.com
        own = [link.mass, link.mass * r,
               R @ link.inertia @ R.T + link.mass * (r @ r * np.eye(3) - np.outer(r, r))]
        up = group[inboard[name].parent] if name != roots[0] else None
        if up is not None and name not in moving and (
                link.mass == 0.0 or not _is_body(link.mass, link.inertia)
                or not _is_body(*_central(*sums[up]))):
            group[name] = up
            sums[up] = [a + b for a, b in zip(sums[up], own, strict=True)]
        else:
            group[name] = name
            sums[name] = own
    members: dict[str, list[str]] = {}
    for name in order:
        members.setdefault(group[name], []).append(name)

    def mass_properties(top: str) -> tuple[float, np.ndarray, np.ndarray]:
        m, first = 0.0, np.zeros(3)
        for n in members[top]:
            link = links[n]
            m += link.mass
            first += link.mass * (pose[n][0] + pose[n][1] @ link.com)
        if m == 0.0:
            return 0.0, np.zeros(3), np.zeros((3, 3))
        com = first / m
        inertia = np.zeros((3, 3))
        for n in members[top]:
            link = links[n]
            R = pose[n][1]
            d = pose[n][0] + R @ link.com - com
            inertia += R @ link.inertia @ R.T + link.mass * (d @ d * np.eye(3) - np.outer(d, d))
        return m, com, 0.5 * (inertia + inertia.T)

    tops = [n for n in order if group[n] == n]
    props = {top: mass_properties(top) for top in tops}
    if props[roots[0]][0] == 0.0:
        raise ModelError(f"link {roots[0]!r}", "no mass", "the root link and the links fixed to "
                         "it have no <inertial> mass; B0 floats and needs one (a massless base "
                         "cannot be merged into a parent: it has none)")
    # massless bodies behind a moving joint: dropped if nothing hangs below, else refused
    carries = {top: props[top][0] > 0.0 for top in tops}  # mass in it or below it
    for top in reversed(tops[1:]):  # depth-first order: children after their parents
        carries[group[inboard[top].parent]] |= carries[top]
    below_top: dict[str, list[str]] = {top: [] for top in tops}
    for top in tops[1:]:
        below_top[group[inboard[top].parent]].append(top)
    dropped: list[str] = []
    gone: set[str] = set()
    crosses: dict[str, str] = {}  # body -> the massless cross between its two joints
    kept = []
    for top in tops:
        if top != roots[0] and group[inboard[top].parent] in gone:
            gone.add(top)
            continue
        if props[top][0] == 0.0 and top != roots[0]:
            if not carries[top]:
                gone.add(top)
                dropped.append(top)
                continue
            # two revolute joints through a massless cross at one point: a universal hinge
            kids = below_top[top]
            if (len(kids) == 1 and kids[0] in moving and group[inboard[top].parent] in kept
                    and np.max(np.abs(pose[kids[0]][0] - pose[top][0])) <= 1e-9):
                crosses[kids[0]] = top
                continue
            raise ModelError(f"link {top!r}", "no mass", f"has no <inertial> mass and moves on "
                             f"joint {inboard[top].name!r} with moving joints below it; it "
                             "cannot be merged through a fixed joint, nor be the cross of a "
                             "universal hinge (one moving joint below it, at the same point): "
                             "give it an <inertial>")
        kept.append(top)
    if dropped:
        warn(f"{source}: massless link{'s' * (len(dropped) > 1)} "
             f"{', '.join(dropped)} on moving joints with nothing below carry no dynamics; "
             "left out", ChainsatWarning)
    if locked:
        warn(f"{source}: prismatic joint{'s' * (len(locked) > 1)} {', '.join(locked)} "
             "locked at zero: fixed hinges", ChainsatWarning)
    no_inertial = [n for n in order if not links[n].has_inertial and links[n].has_geometry]
    if no_inertial:
        ignored[f"geometry of link{'s' * (len(no_inertial) > 1)} without <inertial> "
                f"({', '.join(no_inertial[:4])}{', ...' if len(no_inertial) > 4 else ''}: "
                "massless, as URDF says)"] += 1
    if ignored:
        what = ", ".join(f"{k} ({v} joint{'s' * (v > 1)})" if k.startswith(
            ("<dynamics>", "<limit>", "<mimic>", "<safety", "<calibration")) else k
            for k, v in sorted(ignored.items()))
        warn(f"{source}: without a counterpart in a chainsat model, ignored: {what}",
             ChainsatWarning)

    # a body is named for its top link, or for its first link with mass if the top has none
    label = {top: top if links[top].mass > 0.0 else
             next(n for n in members[top] if links[n].mass > 0.0) for top in kept}
    parts = []
    ref = {}  # each body's chainsat reference point in the root frame
    for top in kept:
        m, com, inertia = props[top]
        inertia = inertia.copy()
        # round-off of the frame products (1e-15 of the moments) is not a product of inertia
        inertia[np.abs(inertia) < 1e-13 * np.abs(inertia).max()] = 0.0
        if top == roots[0]:
            ref[top] = com
            parts.append(_Part(label[top], m, inertia, np.zeros(3), None, {}, f"link {top!r}",
                               ""))
            continue
        j = inboard[top]
        joints_in = [inboard[crosses[top]], j] if top in crosses else [j]
        parent = group[joints_in[0].parent]
        anchor = pose[top][0]
        ref[top] = anchor
        hinge: dict = {"at": anchor - ref[parent], "kind": "fixed"}
        if top in moving:
            axes = []
            for jj in joints_in:
                axis = pose[jj.child][1] @ jj.axis
                axis[np.abs(axis) < 1e-15] = 0.0  # round-off of the frame rotations
                axes.append(tuple(map(float, axis)))
            ranges = [jj.limits for jj in joints_in]
            hinge.update(kind="universal" if len(axes) == 2 else "revolute", axes=tuple(axes),
                         damping=tuple(jj.damping for jj in joints_in) if len(axes) == 2
                         else j.damping,
                         limits=tuple(ranges) if all(ranges) else None)
            if any(ranges) and not all(ranges):
                warn(f"{source}: joints {joints_in[0].name!r} and {j.name!r} form one universal "
                     "hinge and only one has limits; imported without limits", ChainsatWarning)
        parts.append(_Part(label[top], m, inertia, com - anchor, label[parent], hinge,
                           f"link {top!r}", " and ".join(f"joint {jj.name!r}"
                                                         for jj in joints_in)))
    return _assemble(parts, orbit, name)


# ----------------------------------------------------------------------------- MJCF


_ASSET_FILES = {"mesh": ("file",), "hfield": ("file",), "skin": ("file",),
                "texture": ("file", "fileright", "fileleft", "fileup", "filedown",
                            "filefront", "fileback")}


def _check_mjcf_files(path: str | os.PathLike, root: ET.Element, seen: set | None = None) -> None:
    """Refuse an ``<include>`` or asset file that is not a regular file, before MuJoCo."""
    base = Path(path).parent
    seen = set() if seen is None else seen
    dirs = {"mesh": [], "texture": []}
    for comp in root.iter("compiler"):
        for key, kinds in (("assetdir", ("mesh", "texture")), ("meshdir", ("mesh",)),
                           ("texturedir", ("texture",))):
            if comp.get(key):
                for kind in kinds:
                    dirs[kind].append(comp.get(key))
    for inc in root.iter("include"):
        file = inc.get("file")
        if not file:
            continue
        target = base / file
        _regular(target, "<include> file")
        resolved = os.path.realpath(target)
        if resolved in seen:
            continue
        seen.add(resolved)
        try:
            sub = ET.fromstring(_read_source(target))
        except ET.ParseError:
            continue  # MuJoCo names the file and the error
        _check_mjcf_files(target, sub, seen)
    for tag, attrs in _ASSET_FILES.items():
        for el in root.iter(tag):
            for attr in attrs:
                file = el.get(attr)
                if not file:
                    continue
                for d in [*dirs.get(tag if tag in dirs else "mesh", []), ""]:
                    candidate = base / d / file
                    if os.path.lexists(candidate):
                        _regular(candidate, f"<{tag}> {attr}")


def _compile(path: str | os.PathLike):
    try:
        import mujoco
    except ImportError:
        raise ModelError("import", str(path), "needs MuJoCo's model compiler for MJCF: pip "
                         "install 'chainsat[import]'") from None
    caught: list[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(lambda text: caught.append(" ".join(str(text).split())))
    try:
        spec = mujoco.MjSpec.from_file(str(path))
        spec.compiler.fusestatic = False
        gone = _drop_missing_meshes(spec, Path(path).parent, mujoco)
        model = spec.compile()
    except ModelError as err:
        raise err.with_source(str(path)) from None
    except (ValueError, RuntimeError, mujoco.FatalError) as err:  # type: ignore[attr-defined]
        message = " ".join(str(err).split())
        raise ModelError("file", str(path), f"MuJoCo cannot compile it: {message}") from None
    finally:
        mujoco.set_mju_user_warning(previous)
    return model, list(dict.fromkeys(caught)), gone


def _drop_missing_meshes(spec, base: Path, mujoco) -> list[str]:
    """Delete the meshes whose files are absent and the geoms that show them, unless a body
    takes its mass from such a geom (then refuse: there is no mass without the file)."""
    missing = {}
    for mesh in list(spec.meshes):
        if not mesh.file:
            continue
        file = Path(mesh.file)
        places = [file] if file.is_absolute() else [base / spec.meshdir / file, base / file]
        if not any(p.exists() for p in places):
            missing[mesh.name or file.stem] = mesh
    if not missing:
        return []
    rule = spec.compiler.inertiafromgeom
    for geom in list(spec.geoms):
        if geom.meshname not in missing:
            continue
        body = geom.parent
        if rule == mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_TRUE or (
                rule == mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_AUTO
                and not body.explicitinertial):
            raise ModelError(f"body {body.name!r} mesh", missing[geom.meshname].file,
                             "takes its mass from this mesh, whose file is missing; give the "
                             "body an <inertial> or provide the file")
        spec.delete(geom)
    for mesh in missing.values():
        spec.delete(mesh)
    return [m.file for m in missing.values()]


def _from_mjcf(path: str | os.PathLike, root: ET.Element, orbit: Orbit, lock_prismatic: bool,
               name: str) -> Spacecraft:
    """An MJCF model compiled by MuJoCo to chainsat bodies and hinges."""
    source = str(path)
    try:
        _check_mjcf_files(path, root)
    except ModelError as err:
        raise err.with_source(source) from None
    m, mujoco_warnings, gone = _compile(path)
    try:
        sc = _from_compiled(m, orbit, lock_prismatic, source, name)
    except ModelError as err:  # the one line; what MuJoCo warned about is not repeated
        raise err.with_source(source) from None
    if gone:
        warn(f"{source}: mesh files not found, their geometry left out (it never enters the "
             f"dynamics): {', '.join(gone)}", ChainsatWarning)
    if mujoco_warnings:
        warn(f"{source}: MuJoCo: {'; '.join(mujoco_warnings)}", ChainsatWarning)
    return sc


def _from_compiled(m, orbit: Orbit, lock_prismatic: bool, source: str,
                   name: str) -> Spacecraft:
    names = [m.body(i).name or f"body{i}" for i in range(m.nbody)]
    roots = [i for i in range(1, m.nbody) if m.body_parentid[i] == 0]
    if len(roots) != 1:
        raise ModelError("file", source, f"needs exactly one root body under the world; "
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
    parts = []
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
            parts.append(_Part(names[i], mass, inertia, np.zeros(3), None, {},
                               f"body {names[i]!r}", ""))
            continue
        if lock_prismatic and _SLIDE in kinds:
            warn(f"{source}: prismatic (slide) joints of body {names[i]!r} locked at zero",
                 ChainsatWarning)
            joints = [j for j, k in zip(joints, kinds, strict=True) if k != _SLIDE]
            kinds = [k for k in kinds if k != _SLIDE]
        for j, k in zip(joints, kinds, strict=True):
            if k not in (_HINGE, _BALL):
                kind = {_FREE: "free", _SLIDE: "prismatic (slide)"}.get(k, str(k))
                hint = (": lock prismatic joints with --lock-prismatic (lock_prismatic=True)"
                        if k == _SLIDE else "")
                raise ModelError(f"joint {m.joint(j).name!r}", kind,
                                 "chainsat hinges rotate only: revolute, continuous, ball or "
                                 "fixed joints are supported" + hint)
        anchors = [np.array(m.jnt_pos[j]) for j in joints]
        if any(np.max(np.abs(a - anchors[0])) > 1e-12 for a in anchors[1:]):
            raise ModelError(f"body {names[i]!r}", "joints at different anchors",
                             "several joints of one body must share one anchor point")
        anchor = anchors[0] if anchors else np.zeros(3)
        axes = [tuple(float(x) for x in Q[i] @ np.array(m.jnt_axis[j])) for j in joints]
        # joint springs (MJCF stiffness) and dampers (damping, per degree of freedom)
        k = [float(m.jnt_stiffness[j]) for j in joints]
        d = [float(x) for j in joints for x in
             m.dof_damping[m.jnt_dofadr[j]:m.jnt_dofadr[j] + (3 if m.jnt_type[j] == _BALL else 1)]]
        limits = tuple((float(m.jnt_range[j][0]), float(m.jnt_range[j][1]))
                       if m.jnt_limited[j] and int(m.jnt_type[j]) == _HINGE else None
                       for j in joints)
        lim = limits if limits and all(x is not None for x in limits) else None
        if kinds == [_HINGE]:
            hinge = {"stiffness": k[0], "damping": d[0], "kind": "revolute", "axes": (axes[0],),
                     "limits": lim}
        elif kinds == [_HINGE, _HINGE]:
            hinge = {"stiffness": tuple(k), "damping": tuple(d), "kind": "universal",
                     "axes": (axes[0], axes[1]), "limits": lim}
        elif kinds == [_BALL]:
            hinge = {"stiffness": k[0], "damping": tuple(d), "kind": "spherical"}
        elif not kinds:
            hinge = {"kind": "fixed"}
        else:
            raise ModelError(f"body {names[i]!r}", f"{len(kinds)} joints",
                             "one hinge, two hinges (universal), one ball or none (fixed)")
        p = m.body_parentid[i]
        # the hinge point in the parent's MuJoCo frame, then relative to the parent's reference
        at_parent = np.array(m.body_pos[i]) + quat_to_matrix(m.body_quat[i]) @ anchor
        at = Q[p] @ (at_parent - ref[p])
        ref[i] = anchor
        c = Q[i] @ (np.array(m.body_ipos[i]) - anchor)
        hinge["at"] = at
        joint = f"joint {m.joint(joints[0]).name!r}" if joints else f"body {names[i]!r}"
        parts.append(_Part(names[i], mass, inertia, c, names[p], hinge, f"body {names[i]!r}",
                           joint))
    return _assemble(parts, orbit, name)


@dataclass
class _Part:
    """A body before validation: the tree form (parent, hinge ``at``), root-frame axes."""

    name: str
    mass: float
    inertia: np.ndarray
    c: np.ndarray
    parent: str | None
    hinge: dict           # Hinge's fields, ``at`` included; empty for the root
    what_body: str        # "link 'x'": where an error lies in the source
    what_hinge: str


def _vec(v) -> tuple[float, ...]:
    return tuple(float(x) for x in v)


def _assemble(parts: list[_Part], orbit: Orbit, name: str) -> Spacecraft:
    """The spacecraft, each body and hinge validated once; a chain (each body hanging from the
    one before) keeps the chain fields (the paper's l, no parent, no at)."""
    index = {p.name: k for k, p in enumerate(parts)}
    chain = all(index.get(p.parent) == k - 1 for k, p in enumerate(parts) if k)
    bodies, hinges = [], []
    for k, p in enumerate(parts):
        fields = dict(p.hinge)
        at = fields.pop("at", None)
        try:
            if chain:
                l = parts[k + 1].hinge["at"] if k + 1 < len(parts) else (0.0, 0.0, 0.0)
                bodies.append(Body(p.name, p.mass, p.inertia, l=_vec(l), c=_vec(p.c)))
            else:
                bodies.append(Body(p.name, p.mass, p.inertia, c=_vec(p.c), parent=p.parent))
        except ModelError as err:
            raise ModelError(f"{p.what_body} ({err.field})", err.value, err.rule) from None
        if k:
            try:
                hinges.append(Hinge(**fields, at=None if chain else _vec(at)))
            except ModelError as err:
                raise ModelError(f"{p.what_hinge} {err.field}", err.value, err.rule) from None
    return Spacecraft(tuple(bodies), tuple(hinges), orbit, name=name)

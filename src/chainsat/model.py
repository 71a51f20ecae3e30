"""The fixed model: bodies, hinges, the orbit and the spacecraft chain.

These are small immutable dataclasses in SI units. They validate themselves on construction
(raising :class:`~chainsat.errors.ModelError`) and expose plain arrays for the kernels through
:meth:`Spacecraft.arrays`. Nothing here reads files or prints.

Geometry follows Hablani's Fig. 1: ``l`` of body i runs from its reference point (the mass
centre for B0, the inboard hinge O_i otherwise) to the outboard hinge O_(i+1); ``c`` of body n
runs from its inboard hinge O_n to its mass centre. Both are fixed in the body frame, whose
axes coincide with the orbital frame (t1 local vertical, t2 along track, t3 orbit normal) when
all angles are zero.
"""

from __future__ import annotations

import importlib.util
import math
import numbers
import os
import weakref
from dataclasses import dataclass, field, replace
from datetime import UTC, datetime, timedelta
from functools import cached_property
from pathlib import Path

import numpy as np

from .errors import (
    NO_VALUE,
    ChainsatWarning,
    ModelError,
    NonPhysicalInertiaWarning,
    name_bodies,
    warn,
)
from .planets import EARTH, Planet

Vector3 = tuple[float, float, float]
Tensor3 = tuple[Vector3, Vector3, Vector3]


def _is_number(value: object) -> bool:
    # bool is an int in Python and "300" converts with float(): neither is a number here.
    if type(value) is float or type(value) is int:  # the common case, without the ABC check
        return True
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


#: Plausibility bounds of the chain's geometry and masses (beyond them no spacecraft exists
#: and double-precision products such as m l^2 lose meaning).
MAX_LENGTH_M = 1e6
MASS_RANGE_KG = (1e-6, 1e12)
MAX_INERTIA_KG_M2 = 1e24
MIN_INERTIA_KG_M2 = 1e-12
#: Hinge springs (N m/rad) and dampers (N m s/rad) beyond this are rigid joints in effect and
#: overflow the modal analysis.
MAX_HINGE_COEFFICIENT = 1e15
#: Largest residual dipole moment, A m^2 (spacecraft have 0.01 to 100; a 1e6 A m^2 dipole is
#: a superconducting magnet).
MAX_DIPOLE_A_M2 = 1e6
#: Largest plate area, m^2 (a square kilometre of sail).
MAX_AREA_M2 = 1e6
#: Longest name, characters (names label table columns and NetCDF variables).
MAX_NAME_CHARS = 80
#: Orbit radius range, in planet radii: inside 1e-3 R is no orbit; the upper end still admits
#: the nearly field-free rates (1e-12 rad/s about Earth) used to study a chain without
#: gravity gradient, and keeps Omega^2 and R^3 far from under- and overflow.
ORBIT_RADIUS_RANGE = (1e-3, 1e9)


def _finite(name: str, value: float) -> float:
    if not _is_number(value):
        raise ModelError(name, value, "must be a number")
    try:
        x = float(value)
    except OverflowError:
        raise ModelError(name, value, "is too large for a floating-point number") from None
    if not math.isfinite(x):
        raise ModelError(name, value, "must be finite")
    return x


def check_name(field_name: str, value: object) -> str:
    """A name that can be printed and stored: a non-empty one-line string without NUL."""
    if not isinstance(value, str) or not value.strip():
        raise ModelError(field_name, value, "must be a non-empty string")
    if not value.isprintable():
        raise ModelError(field_name, value, "must be printable text on one line (no line "
                                            "breaks, tabs, NUL or other control characters)")
    if len(value) > MAX_NAME_CHARS:
        raise ModelError(field_name, value, f"must be at most {MAX_NAME_CHARS} characters")
    return value


def _vector3(name: str, value: object, bound: float = MAX_LENGTH_M, unit: str = "m") -> Vector3:
    try:
        items = list(value)  # type: ignore[call-overload]
    except TypeError:
        raise ModelError(name, value, "must be a list of 3 numbers") from None
    if len(items) != 3:
        raise ModelError(name, value, "must be a list of 3 numbers")
    out = tuple(_finite(f"{name}[{k}]", v) for k, v in enumerate(items))
    for k, v in enumerate(out):
        if abs(v) > bound:
            raise ModelError(f"{name}[{k}]", v, f"must be within +-{bound:g} {unit}")
    return out  # type: ignore[return-value]


def finite_array(name: str, value: object, n: int, unit: str = "",
                 per: str | None = "body") -> np.ndarray:
    """``value`` as a finite float array of shape (n,), or a ModelError naming ``name``.

    Parameters
    ----------
    name : str
        Field or argument name for the message.
    value : array_like
        The input.
    n : int
        Required length (one value per body).
    unit : str
        Unit named in the message, e.g. "N m".
    per : str or None
        What each entry belongs to, named in the message ("(one per body)"); None: nothing.
    """
    what = f"{n} numbers{' in ' + unit if unit else ''}" + (f" (one per {per})" if per else "")
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(name, value, f"must be {what}") from None
    if arr.shape != (n,):
        raise ModelError(name, value, f"must be {what}")
    if not np.all(np.isfinite(arr)):
        raise ModelError(name, value, "must be finite")
    return arr


def _inertia(name: str, value: object) -> Tensor3:
    """Accept principal moments [I11, I22, I33] or a full symmetric 3x3 tensor."""
    if (isinstance(value, list | tuple) and len(value) == 3
            and all(type(x) is float or type(x) is int for x in value)):
        # principal moments (a model file's usual form): the checks below without NumPy,
        # which a 100,000-body chain would otherwise spend most of its loading time in
        moments = [_finite(name, x) for x in value]
        if max(abs(x) for x in moments) > MAX_INERTIA_KG_M2:
            raise ModelError(name, value, f"must be at most {MAX_INERTIA_KG_M2:g} kg m^2")
        if min(moments) <= 0.0:
            raise ModelError(name, value, "inertia tensor must be positive definite (kg m^2)")
        if min(moments) < MIN_INERTIA_KG_M2:
            raise ModelError(name, value, f"principal moments must be >= {MIN_INERTIA_KG_M2:g} "
                                          "kg m^2")
        a, b, c = moments
        return ((a, 0.0, 0.0), (0.0, b, 0.0), (0.0, 0.0, c))
    try:
        flat = (np.ravel(np.asarray(value, dtype=object)) if not isinstance(value, str)
                else [value])
    except (TypeError, ValueError):  # ragged nesting
        raise ModelError(name, value, "must be [I11, I22, I33] or a 3x3 tensor") from None
    if any(not _is_number(x) for x in flat):
        raise ModelError(name, value, "must be [I11, I22, I33] or a 3x3 tensor of numbers")
    try:
        arr = np.asarray([_finite(name, x) for x in flat], dtype=float).reshape(
            np.shape(np.asarray(value, dtype=object)))
    except (TypeError, ValueError):
        raise ModelError(name, value, "must be [I11, I22, I33] or a 3x3 tensor") from None
    if arr.shape == (3,):
        arr = np.diag(arr)
    if arr.shape != (3, 3):
        raise ModelError(name, value, "must be [I11, I22, I33] or a 3x3 tensor")
    if not np.all(np.isfinite(arr)):
        raise ModelError(name, value, "must be finite")
    if not np.allclose(arr, arr.T, rtol=0.0, atol=1e-12 * max(1.0, float(np.abs(arr).max()))):
        raise ModelError(name, value, "inertia tensor must be symmetric")
    if float(np.abs(arr).max()) > MAX_INERTIA_KG_M2:
        raise ModelError(name, value, f"must be at most {MAX_INERTIA_KG_M2:g} kg m^2")
    eig = np.linalg.eigvalsh(arr)
    if eig[0] <= 0.0:
        raise ModelError(name, value, "inertia tensor must be positive definite (kg m^2)")
    if eig[0] < MIN_INERTIA_KG_M2:
        raise ModelError(name, value, f"principal moments must be >= {MIN_INERTIA_KG_M2:g} "
                                      "kg m^2")
    return tuple(tuple(float(x) for x in row) for row in arr)  # type: ignore[return-value]


@dataclass(frozen=True)
class Body:
    """One rigid body of the chain.

    Parameters
    ----------
    name : str
        Unique name.
    mass : float
        Mass m_p, kg (> 0).
    inertia : tuple of tuple of float
        Central inertia tensor I_p in the body frame, kg m^2 (symmetric positive definite).
        A 3-sequence is read as principal moments (I11, I22, I33).
    l : tuple of float
        l_p, m: from the body's reference point (mass centre of B0, inboard hinge O_p of the
        others) to its outboard hinge O_(p+1), in the body frame. Unused for the last body.
    c : tuple of float
        c_p, m: from the inboard hinge O_p to the mass centre, in the body frame. Zero for B0.
    parent : str, optional
        Name of the inboard body this one hangs from (trees: a hub carrying several chains).
        None: the previous body of the list (a chain, the paper's topology).
    residual_dipole : tuple of float
        Residual magnetic dipole moment, A m^2, body frame (zero: none); the magnetic field
        turns it with the torque m x B.
    flex : Flex, optional
        Small elastic deformation in the body's cantilever modes (None: rigid). The mass,
        inertia, ``l`` and ``c`` are those of the undeformed body.
    """

    name: str
    mass: float
    inertia: Tensor3
    l: Vector3 = (0.0, 0.0, 0.0)
    c: Vector3 = (0.0, 0.0, 0.0)
    parent: str | None = None
    residual_dipole: Vector3 = (0.0, 0.0, 0.0)
    flex: Flex | None = None

    def __post_init__(self) -> None:
        check_name("name", self.name)
        mass = _finite(f"{self.name}.mass_kg", self.mass)
        if mass <= 0.0:
            raise ModelError(f"{self.name}.mass_kg", self.mass, "must be > 0 kg")
        if not MASS_RANGE_KG[0] <= mass <= MASS_RANGE_KG[1]:
            raise ModelError(f"{self.name}.mass_kg", self.mass,
                             f"must be between {MASS_RANGE_KG[0]:g} and {MASS_RANGE_KG[1]:g} kg")
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "inertia", _inertia(f"{self.name}.inertia_kg_m2", self.inertia))
        object.__setattr__(self, "l", _vector3(f"{self.name}.l_m", self.l))
        object.__setattr__(self, "c", _vector3(f"{self.name}.c_m", self.c))
        if self.parent is not None and (not isinstance(self.parent, str) or not self.parent):
            raise ModelError(f"{self.name}.parent", self.parent, "must be a body name")
        dipole = _vector3(f"{self.name}.residual_dipole_A_m2", self.residual_dipole,
                          MAX_DIPOLE_A_M2, "A m^2")
        object.__setattr__(self, "residual_dipole", dipole)
        if self.flex is not None:
            self._check_flex()

    def _check_flex(self) -> None:
        if not isinstance(self.flex, Flex):
            raise ModelError(f"{self.name}.flex", self.flex, "must be a Flex")
        beam = self.flex.beam
        if beam is None:
            return
        c = np.array(self.c)
        half = float(np.linalg.norm(c))
        if abs(2.0 * half - beam.length) > 1e-6 * beam.length:
            raise ModelError(f"{self.name}.flex.beam.length_m", beam.length,
                             f"must be twice |c_m| = {2.0 * half:.9g} m (the beam runs along c "
                             "from the inboard hinge; its mass centre is at mid-length)")
        if abs(float(np.dot(c / half, beam.bending_axis))) > 1e-9:
            raise ModelError(f"{self.name}.flex.beam.bending_axis", list(beam.bending_axis),
                             "must be normal to c_m (the beam's axis)")

    @property
    def principal_moments(self) -> np.ndarray:
        """Principal moments of inertia, ascending, kg m^2."""
        return np.linalg.eigvalsh(np.array(self.inertia))

    def physical_check(self) -> None:
        """Warn if the principal moments violate the triangle inequality.

        A real mass distribution has I_a + I_b >= I_c for every permutation. The planar model
        uses only I33 and I22 - I11, so it can still proceed, but the body is not physical.
        """
        check_bodies((self,))


#: Bodies and orbits already checked by a Spacecraft's construction in this process, by
#: identity: a spacecraft derived from another (``with_initial``, ``dataclasses.replace``)
#: shares them and does not warn again.
_CHECKED: weakref.WeakValueDictionary[int, object] = weakref.WeakValueDictionary()


def _checked(item: object) -> bool:
    """Whether ``item`` (this very object) has been checked in this process."""
    return _CHECKED.get(id(item)) is item


def check_bodies(bodies: tuple[Body, ...]) -> None:
    """Warn about non-physical inertia once for all ``bodies``, naming those concerned."""
    inertia = np.array([b.inertia for b in bodies])
    moments = np.linalg.eigvalsh(inertia)  # ascending per body
    names = np.array([b.name for b in bodies], dtype=object)
    not_rigid = moments[:, 0] + moments[:, 1] < moments[:, 2] * (1.0 - 1e-12)
    if np.any(not_rigid):
        warn(f"{name_bodies(list(names[not_rigid]))}: principal moments break the triangle "
             "inequality; the planar model uses only I33 and I22 - I11; 3-D results describe "
             "no real body.", NonPhysicalInertiaWarning)


HINGE_KINDS = ("revolute", "universal", "spherical", "fixed")
#: Degrees of freedom (velocity coordinates) and position coordinates of each hinge kind.
HINGE_DOF = {"revolute": 1, "universal": 2, "spherical": 3, "fixed": 0}
HINGE_NQ = {"revolute": 1, "universal": 2, "spherical": 4, "fixed": 0}
T3_AXIS: Vector3 = (0.0, 0.0, 1.0)


def _unit_axis(name: str, value: object, what: str = "axis") -> Vector3:
    """A unit hinge axis (or other direction, ``what``); within 1e-6 of unit it is normalised
    with a warning, within 1e-12 kept as given (so that a written file reads back bit for
    bit: dividing a unit vector by its norm again can move its last bits)."""
    axis = np.array(_vector3(name, value))
    norm = float(np.linalg.norm(axis))
    if norm == 0.0:
        raise ModelError(name, value, f"{what} must be a nonzero unit vector")
    if abs(norm - 1.0) > 1e-6:
        raise ModelError(name, value, f"{what} must be a unit vector (its norm is {norm:.6g})")
    if abs(norm - 1.0) <= 1e-12:
        return tuple(float(x) for x in axis)  # type: ignore[return-value]
    warn(f"{name} = {list(axis)} has norm {norm:.9f}; normalised to unit length",
         ChainsatWarning)
    return tuple(float(x) for x in axis / norm)  # type: ignore[return-value]


def _per_dof(name: str, value: object, ndof: int, unit: str) -> float | tuple[float, ...]:
    if _is_number(value):
        x = _finite(name, value)
        if x < 0.0:
            raise ModelError(name, value, f"must be >= 0 {unit}")
        if x > MAX_HINGE_COEFFICIENT:
            raise ModelError(name, value, f"must be at most {MAX_HINGE_COEFFICIENT:g} {unit}")
        return x
    try:
        items = list(value)  # type: ignore[call-overload]
    except TypeError:
        raise ModelError(name, value, f"must be a number or {ndof} numbers in {unit}") from None
    if len(items) != ndof:
        raise ModelError(name, value, f"must be a number or {ndof} numbers (one per degree "
                                      f"of freedom of this hinge) in {unit}")
    out = tuple(_finite(f"{name}[{k}]", v) for k, v in enumerate(items))
    for k, x in enumerate(out):
        if x < 0.0:
            raise ModelError(f"{name}[{k}]", x, f"must be >= 0 {unit}")
        if x > MAX_HINGE_COEFFICIENT:
            raise ModelError(f"{name}[{k}]", x, f"must be at most {MAX_HINGE_COEFFICIENT:g} "
                                                 f"{unit}")
    return out


def _limits(kind: str, ndof: int, value: object) -> tuple[tuple[float, float], ...]:
    """Hinge-angle ranges: one (lower, upper) pair per degree of freedom, rad."""
    name = "hinge.limits_rad"
    if kind not in ("revolute", "universal"):
        raise ModelError(name, value, f"a {kind} hinge has no angle limits (revolute and "
                                      "universal hinges have)")
    rule = f"must be {ndof} pair{'s' * (ndof > 1)} [lower, upper] (one per degree of freedom)"
    try:
        pairs = [list(p) for p in value]  # type: ignore[union-attr]
    except TypeError:
        raise ModelError(name, value, rule) from None
    if len(pairs) != ndof or any(len(p) != 2 for p in pairs):
        raise ModelError(name, value, rule)
    out = []
    for k, (lo, hi) in enumerate(pairs):
        lo, hi = _finite(f"{name}[{k}][0]", lo), _finite(f"{name}[{k}][1]", hi)
        if not lo < hi:
            raise ModelError(f"{name}[{k}]", [lo, hi], "lower must be below upper (rad)")
        out.append((lo, hi))
    return tuple(out)


@dataclass(frozen=True)
class Hinge:
    """The hinge O_n joining B_(n-1) (inboard) and B_n: its kind, axes, springs and dampers.

    Parameters
    ----------
    stiffness : float or tuple of float
        Spring constant, N m/rad: one value for every degree of freedom, or one per degree of
        freedom (spherical: about each axis of B_n, acting on the rotation vector).
    damping : float or tuple of float
        Viscous damper, N m s/rad, on the hinge rates; scalar or per degree of freedom.
    kind : {"revolute", "universal", "spherical", "fixed"}
        ``revolute`` (the paper's planar hinge by default) turns about ``axes[0]``;
        ``universal`` turns about ``axes[0]`` (fixed in B_(n-1)) then ``axes[1]`` (fixed in
        B_n): R_n = rot(a, q1) rot(b, q2); ``spherical`` is the paper's point connection,
        three rotational degrees of freedom; ``fixed`` locks the bodies together.
    axes : tuple of 3-vectors
        Unit axes, components in B_(n-1) and B_n at zero hinge angle (the same there).
        Revolute: one axis (default t3, the orbit normal at the vertical equilibrium);
        universal: two non-parallel axes; spherical and fixed: none.
    at : 3-vector, optional
        The hinge point from the inboard body's reference point, m (trees; a chain uses the
        inboard body's ``l``).
    limits : tuple of (lower, upper), optional
        Range of each hinge angle, rad, lower < upper: one pair per degree of freedom of a
        revolute or universal hinge (None: unlimited). Optimal maneuvers keep the angles in
        it unless given other limits.
    """

    stiffness: float | tuple[float, ...] = 0.0
    damping: float | tuple[float, ...] = 0.0
    kind: str = "revolute"
    axes: tuple[Vector3, ...] | None = None
    at: Vector3 | None = None
    limits: tuple[tuple[float, float], ...] | None = None

    def __post_init__(self) -> None:
        if self.kind not in HINGE_KINDS:
            raise ModelError("hinge.kind", self.kind, f"must be one of {', '.join(HINGE_KINDS)}")
        ndof = HINGE_DOF[self.kind]
        for attr, unit in (("stiffness", "N m/rad"), ("damping", "N m s/rad")):
            object.__setattr__(self, attr, _per_dof(f"hinge.{attr}", getattr(self, attr),
                                                    max(ndof, 1), unit))
        n_axes = {"revolute": 1, "universal": 2}.get(self.kind, 0)
        axes = self.axes
        if axes is None:
            if self.kind == "universal":
                raise ModelError("hinge.axes", NO_VALUE, "a universal hinge needs two axes")
            axes = (T3_AXIS,) if self.kind == "revolute" else ()
        try:
            axes = tuple(axes)
        except TypeError:
            raise ModelError("hinge.axes", axes, f"must be {n_axes} axes") from None
        if len(axes) != n_axes:
            raise ModelError("hinge.axes", axes, f"a {self.kind} hinge has {n_axes} axes")
        axes = tuple(a if a is T3_AXIS else _unit_axis(f"hinge.axes[{k}]", a)  # t3: checked
                     for k, a in enumerate(axes))
        if self.kind == "universal":
            cross = np.linalg.norm(np.cross(axes[0], axes[1]))
            if cross < 1e-6:
                raise ModelError("hinge.axes", [list(a) for a in axes],
                                 "the two axes of a universal hinge must not be parallel")
        object.__setattr__(self, "axes", axes)
        if self.at is not None:
            object.__setattr__(self, "at", _vector3("hinge.at_m", self.at))
        if self.limits is not None:
            object.__setattr__(self, "limits", _limits(self.kind, ndof, self.limits))

    @property
    def ndof(self) -> int:
        """Degrees of freedom (velocity coordinates): 1, 2, 3 or 0."""
        return HINGE_DOF[self.kind]

    @property
    def nq(self) -> int:
        """Position coordinates: angles, or a quaternion (4) for a spherical hinge."""
        return HINGE_NQ[self.kind]

    @property
    def is_planar(self) -> bool:
        """A revolute hinge about t3: the paper's planar hinge."""
        return self.kind == "revolute" and self.axes == (T3_AXIS,)

    def stiffness_per_dof(self) -> np.ndarray:
        """Spring constants, one per degree of freedom, N m/rad."""
        return np.broadcast_to(np.asarray(self.stiffness, dtype=float), (self.ndof,)).copy()

    def damping_per_dof(self) -> np.ndarray:
        """Damper constants, one per degree of freedom, N m s/rad."""
        return np.broadcast_to(np.asarray(self.damping, dtype=float), (self.ndof,)).copy()


ORBIT_KINDS = ("rate_rad_s", "period_s", "radius_km", "altitude_km")

#: J2000.0 as a UTC instant (2000-01-01 12:00 UTC; the TT epoch is 64.184 s earlier in UTC,
#: below the accuracy of the analytic sun and field models that use it).
J2000 = datetime(2000, 1, 1, 12, 0, 0, tzinfo=UTC)


def parse_epoch(field_name: str, value: object) -> datetime:
    """A UTC instant from an ISO 8601 text (``"2027-03-20T12:00:00Z"``) or a datetime.

    A time without offset is read as UTC; one with an offset is converted to UTC.

    Parameters
    ----------
    field_name : str
        Field for the error message.
    value : str or datetime.datetime

    Returns
    -------
    datetime.datetime
        Timezone-aware, in UTC.
    """
    if isinstance(value, str):
        try:
            value = datetime.fromisoformat(value.strip())
        except ValueError:
            raise ModelError(field_name, value, "must be a UTC time in ISO 8601, e.g. "
                                                "\"2027-03-20T12:00:00Z\"") from None
    if not isinstance(value, datetime):
        raise ModelError(field_name, value, "must be a UTC time in ISO 8601, e.g. "
                                            "\"2027-03-20T12:00:00Z\"")
    if value.tzinfo is None:
        value = value.replace(tzinfo=UTC)
    return value.astimezone(UTC)


def format_epoch(epoch: datetime) -> str:
    """ISO 8601 text of a UTC instant, ``Z`` suffix (inverse of :func:`parse_epoch`).

    Parameters
    ----------
    epoch : datetime.datetime
        Timezone-aware.

    Returns
    -------
    str
    """
    return epoch.astimezone(UTC).replace(tzinfo=None).isoformat() + "Z"


def _tle_checksum(line: str) -> int:
    return sum(int(ch) if ch.isdigit() else (1 if ch == "-" else 0) for ch in line[:68]) % 10


def tle_elements(lines: object) -> dict:
    """The mean elements of a two-line element set, checked (layout, checksums).

    Parameters
    ----------
    lines : sequence of two str
        Line 1 and line 2, 69 characters each (trailing blanks ignored).

    Returns
    -------
    dict
        ``epoch`` (UTC datetime), ``inclination``, ``raan``, ``arg_perigee``,
        ``mean_anomaly`` (rad), ``eccentricity``, ``mean_motion`` (rad/s, the TLE's Kozai
        mean motion) and ``lines`` (the two lines, stripped).
    """
    rule = "must be the two lines of a NORAD two-line element set [line1, line2]"
    if isinstance(lines, str) or not isinstance(lines, list | tuple) or len(lines) != 2 or \
            not all(isinstance(x, str) for x in lines):
        raise ModelError("orbit.tle", lines, rule)
    l1, l2 = (x.rstrip() for x in lines)
    for k, (line, tag) in enumerate(((l1, "1"), (l2, "2"))):
        if len(line) != 69 or line[0] != tag or line[1] != " ":
            raise ModelError(f"orbit.tle[{k}]", line,
                             f"must be TLE line {tag}: 69 characters starting '{tag} '")
        if not line[68].isdigit() or _tle_checksum(line) != int(line[68]):
            raise ModelError(f"orbit.tle[{k}]", line,
                             f"checksum fails (the last digit should be {_tle_checksum(line)})")
    if l1[2:7] != l2[2:7]:
        raise ModelError("orbit.tle", [l1, l2], "the two lines name different satellites")
    try:
        yy = int(l1[18:20])
        day = float(l1[20:32])
        incl, raan = float(l2[8:16]), float(l2[17:25])
        ecc = float("0." + l2[26:33].strip())
        argp, mean_anom, revs = float(l2[34:42]), float(l2[43:51]), float(l2[52:63])
    except ValueError:
        raise ModelError("orbit.tle", [l1, l2], "has a field that is not a number") from None
    if not 1.0 <= day < 367.0 or not 0.0 <= ecc < 1.0 or revs <= 0.0:
        raise ModelError("orbit.tle", [l1, l2], "has an epoch day, eccentricity or mean "
                                                "motion out of range")
    year = 1900 + yy if yy >= 57 else 2000 + yy
    epoch = datetime(year, 1, 1, tzinfo=UTC) + timedelta(days=day - 1.0)
    return {"epoch": epoch, "inclination": math.radians(incl), "raan": math.radians(raan),
            "arg_perigee": math.radians(argp), "mean_anomaly": math.radians(mean_anom),
            "eccentricity": ecc, "mean_motion": revs * 2.0 * math.pi / 86400.0,
            "lines": (l1, l2)}


def true_from_mean_anomaly(mean_anomaly: float, e: float) -> float:
    """True anomaly, rad, in [0, 2 pi), of mean anomaly ``mean_anomaly`` (rad) at
    eccentricity ``e``: Kepler's equation M = E - e sin E by Newton's method.

    Parameters
    ----------
    mean_anomaly : float
        rad.
    e : float
        0 <= e < 1.

    Returns
    -------
    float
    """
    M = math.fmod(mean_anomaly, 2.0 * math.pi)
    E = M + e * math.sin(M)
    for _ in range(50):
        dE = (E - e * math.sin(E) - M) / (1.0 - e * math.cos(E))
        E -= dE
        if abs(dE) < 1e-15:
            break
    nu = 2.0 * math.atan2(math.sqrt(1.0 + e) * math.sin(E / 2.0),
                          math.sqrt(1.0 - e) * math.cos(E / 2.0))
    return nu % (2.0 * math.pi)


def _tle_keplerian(el: dict, epoch: datetime) -> tuple[float, ...]:
    """(n, e, nu, i, raan, arg_perigee) of a TLE's mean elements at ``epoch``: the mean
    anomaly advanced from the TLE's epoch at its mean motion (node and perigee left as in
    the TLE; SGP4 gives the trajectory itself)."""
    shift = (epoch - el["epoch"]).total_seconds()
    mean = el["mean_anomaly"] + el["mean_motion"] * shift
    return (el["mean_motion"], el["eccentricity"],
            true_from_mean_anomaly(mean, el["eccentricity"]), el["inclination"], el["raan"],
            el["arg_perigee"])


def extra_available(module: str) -> bool:
    """Whether an optional dependency can be imported (found on the path, not imported).

    Parameters
    ----------
    module : str

    Returns
    -------
    bool
    """
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def _need_extra(field_name: str, value: object, module: str) -> None:
    if not extra_available(module):
        raise ModelError(field_name, value, f"needs the optional dependency {module!r}: "
                                            "pip install 'chainsat[environment]'")




@dataclass(frozen=True)
class Orbit:
    """The orbit of the composite mass centre: its size, eccentricity and starting phase.

    Parameters
    ----------
    kind : str
        One of ``rate_rad_s``, ``period_s``, ``radius_km``, ``altitude_km`` (what the user gave),
        read as the mean motion, the period, the semi-major axis and the perigee altitude (for a
        circular orbit: the rate, period, radius and altitude).
    value : float
        The value in the unit the kind names.
    planet : Planet
        Central body (Earth by default); needed to turn a rate into a radius and back.
    eccentricity : float
        0 <= e < 1; 0 (default) is the paper's circular orbit.
    true_anomaly : float
        True anomaly at t = 0, rad (0: perigee).
    inclination, raan, arg_perigee : float
        The orbit's orientation in the planet-centred inertial frame (equator and equinox of
        J2000), rad: inclination, right ascension of the ascending node, argument of perigee.
        Used by the environment (sun, field, atmosphere); the chain's own analyses need none.
    epoch : datetime.datetime, optional
        The UTC instant of t = 0 (an ISO 8601 text is accepted). Needed by the sun, the
        magnetic field and NRLMSIS.
    j2 : bool
        Whether the composite mass centre's orbit includes the planet's J2 (node and perigee
        drift); False: two-body Keplerian motion.
    tle : tuple of two str, optional
        A NORAD two-line element set: the orbit then follows SGP4 (which includes J2-J4 and
        drag), and the size, shape and orientation above are the TLE's mean elements. Build it
        with :meth:`from_tle`.
    """

    kind: str
    value: float
    planet: Planet = EARTH
    eccentricity: float = 0.0
    true_anomaly: float = 0.0
    inclination: float = 0.0
    raan: float = 0.0
    arg_perigee: float = 0.0
    epoch: datetime | None = None
    j2: bool = False
    tle: tuple[str, str] | None = None

    @classmethod
    def from_tle(cls, lines: tuple[str, str] | list[str], epoch: datetime | str | None = None,
                 planet: Planet = EARTH) -> Orbit:
        """The orbit of a two-line element set, propagated by SGP4.

        Parameters
        ----------
        lines : two str
            TLE line 1 and line 2.
        epoch : datetime or str, optional
            UTC instant of t = 0; default the TLE's own epoch.
        planet : Planet
            Must be Earth (SGP4 is an Earth model).

        Returns
        -------
        Orbit
            Mean motion, eccentricity and orientation from the TLE's mean elements, and the
            true anomaly at ``epoch`` of the mean anomaly advanced at that mean motion.
        """
        el = tle_elements(lines)
        when = el["epoch"] if epoch is None else parse_epoch("orbit.epoch", epoch)
        n, e, nu, i, raan, argp = _tle_keplerian(el, when)
        return cls("rate_rad_s", n, planet, e, nu, i, raan, argp, when, False, el["lines"])

    def __post_init__(self) -> None:
        if self.kind not in ORBIT_KINDS:
            raise ModelError("orbit", self.kind, f"give exactly one of {', '.join(ORBIT_KINDS)}")
        value = _finite(f"orbit.{self.kind}", self.value)
        e = _finite("orbit.eccentricity", self.eccentricity)
        if not 0.0 <= e < 1.0:
            raise ModelError("orbit.eccentricity", self.eccentricity, "must be in [0, 1)")
        object.__setattr__(self, "eccentricity", e)
        object.__setattr__(self, "true_anomaly",
                           _finite("orbit.true_anomaly_deg", self.true_anomaly))
        if self.kind == "altitude_km":
            if value * 1e3 <= -self.planet.radius:
                raise ModelError("orbit.altitude_km", self.value, "radius must be > 0")
        elif value <= 0.0:
            raise ModelError(f"orbit.{self.kind}", self.value, "must be > 0")
        object.__setattr__(self, "value", value)
        # Kepler's law in logarithms, so that no extreme value overflows on the way
        p = self.planet
        if self.kind == "rate_rad_s":
            log_r = (math.log(p.mu) - 2.0 * math.log(value)) / 3.0
        elif self.kind == "period_s":
            log_r = (math.log(p.mu) + 2.0 * (math.log(value) - math.log(2.0 * math.pi))) / 3.0
        else:
            log_r = math.log(value * 1e3 + (p.radius if self.kind == "altitude_km" else 0.0))
        lo, hi = ORBIT_RADIUS_RANGE
        if not math.log(lo * p.radius) <= log_r <= math.log(hi * p.radius):
            raise ModelError(f"orbit.{self.kind}", self.value,
                             f"gives an orbit radius of {math.exp(min(log_r, 700.0)):.3g} m; "
                             f"it must be between {lo:g} and {hi:g} {p.name} radii "
                             f"({lo * p.radius:.3g} to {hi * p.radius:.3g} m)")
        if e > 0.0 and self.perigee_radius <= self.planet.radius:
            raise ModelError(f"orbit.{self.kind}", self.value,
                             f"perigee {self.perigee_radius / 1e3:.1f} km from the centre is "
                             f"inside {self.planet.name} (radius {self.planet.radius / 1e3:.1f} "
                             "km)")
        self._check_orientation()

    def _check_orientation(self) -> None:
        for attr, key in (("inclination", "inclination_deg"), ("raan", "raan_deg"),
                          ("arg_perigee", "arg_perigee_deg")):
            object.__setattr__(self, attr, _finite(f"orbit.{key}", getattr(self, attr)))
        if not 0.0 <= self.inclination <= math.pi:
            raise ModelError("orbit.inclination_deg", math.degrees(self.inclination),
                             "must be between 0 and 180 deg")
        if self.epoch is not None:
            object.__setattr__(self, "epoch", parse_epoch("orbit.epoch", self.epoch))
        if not isinstance(self.j2, bool | np.bool_):
            raise ModelError("orbit.j2", self.j2, "must be true or false")
        object.__setattr__(self, "j2", bool(self.j2))
        if self.tle is None:
            return
        el = tle_elements(self.tle)
        object.__setattr__(self, "tle", el["lines"])
        if self.planet.name != "earth":
            raise ModelError("orbit.planet", self.planet.name, "a TLE (SGP4) orbits the earth")
        if self.j2:
            raise ModelError("orbit.j2", True, "a TLE orbit follows SGP4, which includes J2 "
                                               "already; omit j2")
        if self.epoch is None:
            object.__setattr__(self, "epoch", el["epoch"])
        mine = (self.kind, self.value, self.eccentricity, self.true_anomaly, self.inclination,
                self.raan, self.arg_perigee)
        if mine != ("rate_rad_s", *_tle_keplerian(el, self.epoch)):
            raise ModelError("orbit.tle", list(el["lines"]),
                             "the TLE gives the orbit's size, shape and orientation: give none "
                             "of them with it (Orbit.from_tle)")
        _need_extra("orbit.tle", list(el["lines"]), "sgp4")

    @property
    def epoch_j2000_s(self) -> float:
        """The epoch as seconds since J2000.0 (2000-01-01 12:00 UTC, leap seconds ignored).

        Raises
        ------
        ModelError
            If the orbit has no epoch.
        """
        if self.epoch is None:
            raise ModelError("orbit.epoch", NO_VALUE, "missing: the environment needs the "
                                                      "UTC time of t = 0")
        return (self.epoch - J2000).total_seconds()

    @property
    def tle_epoch(self) -> datetime | None:
        """The TLE's own epoch (None without a TLE)."""
        return None if self.tle is None else tle_elements(self.tle)["epoch"]

    @classmethod
    def from_rate(cls, rate: float, planet: Planet = EARTH) -> Orbit:
        """Circular orbit with orbital rate ``rate`` (rad/s)."""
        return cls("rate_rad_s", rate, planet)

    @property
    def is_circular(self) -> bool:
        """e = 0."""
        return self.eccentricity == 0.0

    @property
    def rate(self) -> float:
        """Mean motion n, rad/s (the orbital rate Omega of a circular orbit)."""
        if self.kind == "rate_rad_s":
            return self.value
        if self.kind == "period_s":
            return 2.0 * math.pi / self.value
        return math.sqrt(self.planet.mu / self.radius**3)

    @property
    def radius(self) -> float:
        """Semi-major axis a, m (the radius R of a circular orbit; Kepler's third law when a
        rate or period is given)."""
        if self.kind == "radius_km":
            return self.value * 1e3
        if self.kind == "altitude_km":
            return (self.planet.radius + self.value * 1e3) / (1.0 - self.eccentricity)
        return (self.planet.mu / self.rate**2) ** (1.0 / 3.0)

    @property
    def perigee_radius(self) -> float:
        """a (1 - e), m."""
        if self.kind == "altitude_km":
            return self.planet.radius + self.value * 1e3
        return self.radius * (1.0 - self.eccentricity)

    @property
    def period(self) -> float:
        """Orbital period 2 pi / n, s."""
        return 2.0 * math.pi / self.rate

    def true_anomaly_at(self, t: np.ndarray | float) -> np.ndarray:
        """True anomaly nu(t), rad, continuous (unwrapped) from ``true_anomaly`` at t = 0:
        Kepler's equation M = E - e sin E solved by Newton's method."""
        t = np.asarray(t, dtype=float)
        e = self.eccentricity
        nu0 = self.true_anomaly
        if e == 0.0:
            return nu0 + self.rate * t
        E0 = 2.0 * np.arctan(np.sqrt((1 - e) / (1 + e)) * np.tan(nu0 / 2))
        E0 += 2.0 * np.pi * np.round(nu0 / (2.0 * np.pi))
        M = (E0 - e * np.sin(E0)) + self.rate * t
        E = M + e * np.sin(M)
        for _ in range(50):
            dE = (E - e * np.sin(E) - M) / (1 - e * np.cos(E))
            E = E - dE
            if np.all(np.abs(dE) < 1e-15):
                break
        # continuous in E, so nu advances with E revolution by revolution
        beta = e / (1.0 + np.sqrt(1.0 - e * e))
        return E + 2.0 * np.arctan(beta * np.sin(E) / (1.0 - beta * np.cos(E)))

    def true_anomaly_scalar(self, t: float) -> float:
        """:meth:`true_anomaly_at` for one time, in plain floats (fast inside ODE loops)."""
        e = self.eccentricity
        if e == 0.0:
            return self.true_anomaly + self.rate * t
        nu0 = self.true_anomaly
        E0 = 2.0 * math.atan(math.sqrt((1 - e) / (1 + e)) * math.tan(nu0 / 2))
        E0 += 2.0 * math.pi * round(nu0 / (2.0 * math.pi))
        M = E0 - e * math.sin(E0) + self.rate * t
        E = M + e * math.sin(M)
        for _ in range(50):
            dE = (E - e * math.sin(E) - M) / (1 - e * math.cos(E))
            E -= dE
            if abs(dE) < 1e-15:
                break
        beta = e / (1.0 + math.sqrt(1.0 - e * e))
        return E + 2.0 * math.atan(beta * math.sin(E) / (1.0 - beta * math.cos(E)))

    def radius_at(self, nu: float) -> float:
        """Distance of the composite mass centre from the planet's centre at true anomaly
        ``nu``: a (1 - e^2) / (1 + e cos nu), m."""
        e = self.eccentricity
        return self.radius * (1.0 - e * e) / (1.0 + e * math.cos(nu))

    def frame(self, nu: float) -> tuple[float, float, float]:
        """(d nu/dt, d^2 nu/dt^2, mu / r^3) at true anomaly ``nu``: the orbital frame's rate
        (rad/s) and angular acceleration (rad/s^2) and the gravity-gradient coefficient
        (1/s^2); (Omega, 0, Omega^2) on a circular orbit."""
        n = self.rate
        e = self.eccentricity
        p = 1.0 - e * e
        k = 1.0 + e * math.cos(nu)
        rate = n * k * k / p**1.5
        accel = -2.0 * n * n * e * math.sin(nu) * k**3 / p**3
        tidal = n * n * k**3 / p**3
        return rate, accel, tidal


@dataclass(frozen=True)
class InitialState:
    """Initial angles and rates in the paper's variables.

    Parameters
    ----------
    phi : tuple of float
        Angles, rad: relative phi_p (Eq. 47's phi_p) or absolute phi_0p, per ``absolute``.
    dphi_dtheta : tuple of float
        Rates with respect to the orbital angle theta = Omega t (dimensionless, the paper's phi').
    absolute : bool
        Whether ``phi`` and ``dphi_dtheta`` are absolute (from the local vertical) or relative.
    """

    phi: tuple[float, ...]
    dphi_dtheta: tuple[float, ...]
    absolute: bool = False

    def relative(self) -> tuple[np.ndarray, np.ndarray]:
        """Relative angles phi_p (rad) and rates dphi_p/dtheta."""
        phi = np.array(self.phi, dtype=float)
        rate = np.array(self.dphi_dtheta, dtype=float)
        if self.absolute:
            return np.diff(phi, prepend=0.0), np.diff(rate, prepend=0.0)
        return phi, rate


@dataclass(frozen=True)
class SpatialInitialState:
    """Initial attitude and angular velocity of every body, in three dimensions.

    Parameters
    ----------
    quaternion : tuple of 4-tuples
        Per body, the unit quaternion (w, x, y, z), scalar first, of the rotation taking body
        components to orbital-frame (F_t) components.
    omega : tuple of 3-tuples
        Per body, the angular velocity relative to F_t, body components, rad/s.
    """

    quaternion: tuple[tuple[float, float, float, float], ...]
    omega: tuple[Vector3, ...]

    def __post_init__(self) -> None:
        try:
            q = np.array(self.quaternion, dtype=float)
            w = np.array(self.omega, dtype=float)
        except (TypeError, ValueError):
            raise ModelError("initial.quaternion", self.quaternion,
                             "must be one [w, x, y, z] per body") from None
        if q.ndim != 2 or q.shape[1] != 4 or not np.all(np.isfinite(q)):
            raise ModelError("initial.quaternion", self.quaternion,
                             "must be one finite [w, x, y, z] per body")
        if w.shape != (q.shape[0], 3) or not np.all(np.isfinite(w)):
            raise ModelError("initial.omega_rad_s", self.omega,
                             "must be one finite [w1, w2, w3] per body")
        norms = np.linalg.norm(q, axis=1)
        bad = np.flatnonzero(np.abs(norms - 1.0) > 1e-6)
        if bad.size:
            k = int(bad[0])
            raise ModelError(f"initial.quaternion[{k}]", list(q[k]),
                             f"must be a unit quaternion (its norm is {norms[k]:.6g})")
        # Renormalise only what is visibly off unit, so that a written file reads back
        # bit for bit.
        q = np.where(np.abs(norms - 1.0)[:, None] > 1e-12, q / norms[:, None], q)
        object.__setattr__(self, "quaternion", tuple(tuple(float(x) for x in r) for r in q))
        object.__setattr__(self, "omega", tuple(tuple(float(x) for x in r) for r in w))

    @property
    def n(self) -> int:
        """Number of bodies."""
        return len(self.quaternion)


@dataclass(frozen=True)
class ChainArrays:
    """Plain arrays of a chain for the numerical kernels (SI units, body frame).

    Attributes
    ----------
    m : (n,) masses; I33 : (n,) moments about the hinge axis; Ip : (n, 2, 2) in-plane inertia
    block [[I11, I12], [I12, I22]]; l, c : (n, 2) in-plane hinge vectors (l[-1], c[0] unused);
    k, d : (n,) hinge spring and damper (index 0 unused, zero); omega : orbital rate, rad/s.
    """

    m: np.ndarray
    I33: np.ndarray
    Ip: np.ndarray
    l: np.ndarray
    c: np.ndarray
    k: np.ndarray
    d: np.ndarray
    omega: float

    @property
    def n(self) -> int:
        """Number of bodies N + 1."""
        return int(self.m.shape[0])


ATMOSPHERES = ("none", "exponential", "nrlmsis")
SHADOWS = ("cylindrical", "conical")
MAGNETIC_FIELDS = ("none", "dipole", "igrf")
#: Tolerance on absorbed + specular + diffuse = 1.
FRACTION_SUM_TOLERANCE = 1e-9


def _flag(name: str, value: object) -> bool:
    if not isinstance(value, bool | np.bool_):
        raise ModelError(name, value, "must be true or false")
    return bool(value)


def _choice(name: str, value: object, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ModelError(name, value, f"must be one of {', '.join(choices)}")
    return value


@dataclass(frozen=True)
class Environment:
    """Which environment models act on the spacecraft (all off by default).

    Parameters
    ----------
    atmosphere : {"none", "exponential", "nrlmsis"}
        Density model for aerodynamic drag: none, the exponential table (Vallado, Table 8-4),
        or NRLMSIS 2.1 through ``pymsis`` (``pip install 'chainsat[environment]'``).
    f107 : float
        Solar radio flux F10.7, solar flux units (1e-22 W m^-2 Hz^-1), daily and 81-day mean,
        for NRLMSIS (default 150, moderate activity).
    ap : float
        Daily geomagnetic index Ap for NRLMSIS (default 15).
    atmosphere_rotates : bool
        The atmosphere co-rotates with the planet (wind = planet rate x r); default True.
    solar_pressure : bool
        Solar radiation pressure on the surfaces (needs the orbit's epoch).
    shadow : {"cylindrical", "conical"}
        The planet's shadow: a cylinder (umbra only) or the umbra and penumbra cones.
    magnetic_field : {"none", "dipole", "igrf"}
        The planet's field for the residual dipoles: none, IGRF's tilted centred dipole, or
        the full IGRF through ``ppigrf``.
    """

    atmosphere: str = "none"
    f107: float = 150.0
    ap: float = 15.0
    atmosphere_rotates: bool = True
    solar_pressure: bool = False
    shadow: str = "conical"
    magnetic_field: str = "none"

    def __post_init__(self) -> None:
        _choice("environment.atmosphere", self.atmosphere, ATMOSPHERES)
        _choice("environment.shadow", self.shadow, SHADOWS)
        _choice("environment.magnetic_field", self.magnetic_field, MAGNETIC_FIELDS)
        for attr in ("f107", "ap"):
            x = _finite(f"environment.{attr}", getattr(self, attr))
            if x < 0.0 or (attr == "f107" and x == 0.0):
                raise ModelError(f"environment.{attr}", getattr(self, attr),
                                 "must be > 0" if attr == "f107" else "must be >= 0")
            object.__setattr__(self, attr, x)
        for attr in ("atmosphere_rotates", "solar_pressure"):
            object.__setattr__(self, attr, _flag(f"environment.{attr}", getattr(self, attr)))
        if self.atmosphere == "nrlmsis":
            _need_extra("environment.atmosphere", self.atmosphere, "pymsis")
        if self.magnetic_field == "igrf":
            _need_extra("environment.magnetic_field", self.magnetic_field, "ppigrf")

    @property
    def is_off(self) -> bool:
        """No environment model besides gravity: no atmosphere, no sun, no field."""
        return (self.atmosphere == "none" and not self.solar_pressure
                and self.magnetic_field == "none")

    @property
    def summary(self) -> str:
        """The models switched on, in words ("exponential atmosphere, solar pressure")."""
        parts = []
        if self.atmosphere != "none":
            parts.append(f"{self.atmosphere} atmosphere"
                         + ("" if self.atmosphere_rotates else " (at rest)"))
        if self.solar_pressure:
            parts.append(f"solar pressure ({self.shadow} shadow)")
        if self.magnetic_field != "none":
            parts.append(f"{self.magnetic_field} field")
        return ", ".join(parts) or "none"

    @property
    def needs_epoch(self) -> list[str]:
        """The settings that need the orbit's epoch (the sun, the field, NRLMSIS)."""
        return [name for name, on in (("environment.solar_pressure", self.solar_pressure),
                                      ("environment.magnetic_field",
                                       self.magnetic_field != "none"),
                                      ("environment.atmosphere", self.atmosphere == "nrlmsis"))
                if on]


@dataclass(frozen=True)
class Surface:
    """A flat plate fixed in a body, exposed to the flow and the sunlight.

    Parameters
    ----------
    body : str
        Name of the body carrying it.
    area : float
        Area, m^2 (> 0).
    normal : tuple of float
        Outward unit normal, body frame.
    center : tuple of float
        Centre of the plate from the body's reference point (B0: its mass centre; the others:
        their inboard hinge), m, body frame.
    two_sided : bool
        Both faces exposed (a solar panel): the loads use |n . u| and the lit face.
    drag_coefficient : float
        C_D of the free-molecular flat-plate drag (>= 0; 2.2 typical).
    absorbed, specular, diffuse : float
        Fractions of the incident sunlight absorbed, reflected specularly and reflected
        diffusely (each >= 0, summing to 1).
    """

    body: str
    area: float
    normal: Vector3
    center: Vector3 = (0.0, 0.0, 0.0)
    two_sided: bool = False
    drag_coefficient: float = 2.2
    absorbed: float = 1.0
    specular: float = 0.0
    diffuse: float = 0.0

    def __post_init__(self) -> None:
        check_name("surface.body", self.body)
        area = _finite("surface.area_m2", self.area)
        if area <= 0.0:
            raise ModelError("surface.area_m2", self.area, "must be > 0 m^2")
        if area > MAX_AREA_M2:
            raise ModelError("surface.area_m2", self.area, f"must be at most {MAX_AREA_M2:g} m^2")
        object.__setattr__(self, "area", area)
        object.__setattr__(self, "normal", _unit_axis("surface.normal", self.normal, "normal"))
        object.__setattr__(self, "center", _vector3("surface.center_m", self.center))
        object.__setattr__(self, "two_sided", _flag("surface.two_sided", self.two_sided))
        for attr in ("drag_coefficient", "absorbed", "specular", "diffuse"):
            x = _finite(f"surface.{attr}", getattr(self, attr))
            if x < 0.0:
                raise ModelError(f"surface.{attr}", getattr(self, attr), "must be >= 0")
            if attr != "drag_coefficient" and x > 1.0:
                raise ModelError(f"surface.{attr}", getattr(self, attr), "must be <= 1 (a "
                                 "fraction of the incident light)")
            object.__setattr__(self, attr, x)
        if self.drag_coefficient > 10.0:
            raise ModelError("surface.drag_coefficient", self.drag_coefficient,
                             "must be at most 10 (free-molecular plates have 2 to 4)")
        total = self.absorbed + self.specular + self.diffuse
        if abs(total - 1.0) > FRACTION_SUM_TOLERANCE:
            raise ModelError("surface", {"absorbed": self.absorbed, "specular": self.specular,
                                         "diffuse": self.diffuse},
                             f"absorbed + specular + diffuse must be 1 (they sum to {total:.9g})")


RPM = 2.0 * math.pi / 60.0  #: rad/s per revolution per minute
#: Largest wheel speed accepted, rad/s (a million rpm: no flywheel comes near it).
MAX_WHEEL_SPEED = 1e6 * RPM


def _positive(name: str, value: object, unit: str, allow_inf: bool = False) -> float:
    if allow_inf and _is_number(value) and float(value) == math.inf:  # type: ignore[arg-type]
        return math.inf
    x = _finite(name, value)  # type: ignore[arg-type]
    if x <= 0.0:
        raise ModelError(name, value, f"must be > 0 {unit}")
    return x


def _nonnegative(name: str, value: object, unit: str) -> float:
    x = _finite(name, value)  # type: ignore[arg-type]
    if x < 0.0:
        raise ModelError(name, value, f"must be >= 0 {unit}")
    return x


@dataclass(frozen=True)
class Wheel:
    """A reaction or momentum wheel: an axisymmetric rotor spinning in a body.

    Its mass and transverse inertia belong to the carrying body (include them in the body's
    ``mass`` and ``inertia``); the wheel adds its axial inertia ``J a a^T`` and one state, its
    speed relative to the body.

    Parameters
    ----------
    body : str
        Name of the carrying body.
    axis : tuple of float
        Unit spin axis ``a``, body frame.
    inertia : float
        Axial moment of inertia J, kg m^2 (> 0).
    max_torque : float
        Largest motor torque, N m (> 0; inf: unlimited).
    max_speed : float
        Largest speed relative to the body, rad/s (> 0; inf: unlimited).
    speed : float
        Initial speed relative to the body, rad/s.
    friction : float
        Coulomb friction torque, N m (>= 0), smoothed over 0.1 % of ``max_speed`` (or
        0.1 rad/s without a speed limit).
    viscous : float
        Viscous friction coefficient, N m s/rad (>= 0).
    name : str
        Label (default ``wheel<k>`` by its place in the spacecraft, counted from 1).
    """

    body: str
    axis: Vector3
    inertia: float
    max_torque: float = math.inf
    max_speed: float = math.inf
    speed: float = 0.0
    friction: float = 0.0
    viscous: float = 0.0
    name: str = ""

    def __post_init__(self) -> None:
        check_name("wheel.body", self.body)
        if self.name:
            check_name("wheel.name", self.name)
        object.__setattr__(self, "axis", _unit_axis("wheel.axis", self.axis))
        object.__setattr__(self, "inertia", _positive("wheel.inertia_kg_m2", self.inertia,
                                                      "kg m^2"))
        object.__setattr__(self, "max_torque", _positive("wheel.max_torque_N_m",
                                                         self.max_torque, "N m", True))
        max_speed = _positive("wheel.max_speed_rad_s", self.max_speed, "rad/s", True)
        if max_speed != math.inf and max_speed > MAX_WHEEL_SPEED:
            raise ModelError("wheel.max_speed_rad_s", self.max_speed,
                             f"must be at most {MAX_WHEEL_SPEED:g} rad/s (a million rpm)")
        object.__setattr__(self, "max_speed", max_speed)
        speed = _finite("wheel.speed_rad_s", self.speed)
        if abs(speed) > min(max_speed, MAX_WHEEL_SPEED):
            raise ModelError("wheel.speed_rad_s", self.speed,
                             f"must be within the wheel's largest speed, {max_speed:g} rad/s")
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "friction", _nonnegative("wheel.friction_N_m", self.friction,
                                                          "N m"))
        object.__setattr__(self, "viscous", _nonnegative("wheel.viscous_N_m_s", self.viscous,
                                                         "N m s/rad"))

    @property
    def momentum(self) -> float:
        """Initial axial momentum of the wheel relative to the body, J * speed, N m s."""
        return self.inertia * self.speed


CONTROLLER_KINDS = ("attitude_pd", "python")


@dataclass(frozen=True)
class Controller:
    """Flight software run at a sample rate, its commands held between samples.

    ``attitude_pd`` is the quaternion-feedback PD law of Wie (Space Vehicle Dynamics and
    Control, 2nd ed., sec. 7.3): the torque wanted on ``body`` is
    ``u = -Kp sgn(dq_w) dq_v - Kd w`` with ``dq = q_t^* q`` the error quaternion of the body
    (body -> F_t) from the target ``q_t`` and ``w`` the body's angular velocity relative to F_t
    (body components); the wheels listed produce it through their motor torques (least-squares
    allocation, each torque clipped to its limit).

    ``python`` calls ``function(t, sensed) -> commands`` once per sample: ``sensed`` a dict of
    ``t`` (s), ``quaternion`` (B0, body -> F_t), ``omega`` (B0's rate relative to F_t, body
    components, rad/s), ``wheel_speed`` (rad/s, the commanded wheels, in order) and ``state``
    (the full state vector); ``commands`` the motor torques of its wheels, N m (clipped to their
    limits).

    Parameters
    ----------
    kind : str
        ``"attitude_pd"`` or ``"python"``.
    body : str
        The body whose attitude is controlled (B0).
    target_quaternion : tuple of 4 float
        q_t (w, x, y, z), body -> F_t, unit.
    kp, kd : tuple of 3 float
        Diagonal gains in body axes: N m per unit of quaternion error, N m s/rad.
    actuators : tuple of str
        ``"wheel:*"`` (every wheel on ``body``) or ``"wheel:NAME"``.
    sample : float
        Sample period, s (> 0).
    function : callable or str, optional
        The ``python`` law: a callable, or ``"module:function"`` (imported when flown).
    """

    kind: str
    body: str
    target_quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    kp: Vector3 = (0.0, 0.0, 0.0)
    kd: Vector3 = (0.0, 0.0, 0.0)
    actuators: tuple[str, ...] = ("wheel:*",)
    sample: float = 1.0
    function: object = None

    def __post_init__(self) -> None:
        if self.kind not in CONTROLLER_KINDS:
            raise ModelError("controller.kind", self.kind,
                             f"must be one of {', '.join(CONTROLLER_KINDS)}")
        check_name("controller.body", self.body)
        q = finite_array("controller.target_quaternion", self.target_quaternion, 4, per=None)
        norm = float(np.linalg.norm(q))
        if abs(norm - 1.0) > 1e-6:
            raise ModelError("controller.target_quaternion", list(self.target_quaternion),
                             f"must be a unit quaternion (its norm is {norm:.6g})")
        object.__setattr__(self, "target_quaternion", tuple(float(x) for x in q / norm))
        for attr in ("kp", "kd"):
            g = finite_array(f"controller.{attr}", getattr(self, attr), 3, per=None)
            if np.any(g < 0.0):
                raise ModelError(f"controller.{attr}", list(g), "must be >= 0")
            object.__setattr__(self, attr, tuple(float(x) for x in g))
        acts = tuple(self.actuators)
        if not acts:
            raise ModelError("controller.actuators", [], "must list at least one actuator")
        for a in acts:
            if not isinstance(a, str) or not a.startswith("wheel:") or len(a) == 6:
                raise ModelError("controller.actuators", a, "must be 'wheel:*' or "
                                 "'wheel:NAME' (wheels are the actuators so far)")
        object.__setattr__(self, "actuators", acts)
        object.__setattr__(self, "sample", _positive("controller.sample_s", self.sample, "s"))
        if self.kind == "python":
            f = self.function
            if not (callable(f) or (isinstance(f, str) and f.count(":") == 1
                                    and all(f.split(":")))):
                raise ModelError("controller.function", f, "must be a callable f(t, sensed) "
                                 "or 'module:function'")
        elif self.function is not None:
            raise ModelError("controller.function", self.function,
                             f"only a 'python' controller takes a function (kind is "
                             f"{self.kind!r})")

#: Most elastic modes of one body (a generated beam's closed form keeps its precision to here).
MAX_MODES = 20
#: Mass normalization of a modal file: Phi^T M Phi = I to within this (absolute).
MODAL_NORM_TOL = 1e-6


def check_frequencies(value: object) -> tuple[float, ...]:
    """Cantilever frequencies, Hz: 1 to :data:`MAX_MODES` numbers, each > 0 (ModelError)."""
    return _positive_list("flex.frequencies_hz", value, "Hz")


def _positive_list(name: str, value: object, unit: str) -> tuple[float, ...]:
    try:
        items = list(value)  # type: ignore[call-overload]
    except TypeError:
        raise ModelError(name, value, f"must be a list of numbers in {unit}") from None
    if not 1 <= len(items) <= MAX_MODES:
        raise ModelError(name, value, f"must list 1 to {MAX_MODES} modes")
    out = tuple(_finite(f"{name}[{k}]", v) for k, v in enumerate(items))
    for k, x in enumerate(out):
        if x <= 0.0:
            raise ModelError(f"{name}[{k}]", x, f"must be > 0 {unit}")
    return out


@dataclass(frozen=True)
class Beam:
    """A generated uniform Euler-Bernoulli cantilever: the elastic model of its body.

    The beam lies along the body's ``c`` from the inboard hinge O_n (clamped there) to twice
    ``c`` (its free end; the uniform beam's mass centre is at mid-length), its mass per length
    is the body's mass over ``length``, and it bends about ``bending_axis`` (a body axis
    normal to ``c``; the default t3 is bending in the orbit plane of a chain on the vertical).

    Parameters
    ----------
    length : float
        Length L, m (twice ``|c|``).
    EI : float
        Bending stiffness, N m^2 (> 0).
    modes : int
        Number of cantilever modes kept, 1 to :data:`MAX_MODES`.
    bending_axis : 3-vector
        Unit axis in the body frame the cross-sections turn about when the beam bends.
    """

    length: float
    EI: float
    modes: int
    bending_axis: Vector3 = (0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        length = _finite("beam.length_m", self.length)
        if not 0.0 < length <= MAX_LENGTH_M:
            raise ModelError("beam.length_m", self.length, f"must be > 0 and at most "
                                                           f"{MAX_LENGTH_M:g} m")
        EI = _finite("beam.EI_N_m2", self.EI)
        if EI <= 0.0:
            raise ModelError("beam.EI_N_m2", self.EI, "must be > 0 N m^2")
        if (not isinstance(self.modes, numbers.Integral) or isinstance(self.modes, bool)
                or not 1 <= self.modes <= MAX_MODES):
            raise ModelError("beam.modes", self.modes, f"must be a whole number from 1 to "
                                                       f"{MAX_MODES}")
        object.__setattr__(self, "length", length)
        object.__setattr__(self, "EI", EI)
        object.__setattr__(self, "modes", int(self.modes))
        object.__setattr__(self, "bending_axis", _unit_axis("beam.bending_axis",
                                                            self.bending_axis))


@dataclass(frozen=True)
class Flex:
    """Small elastic deformation of a body in the modes of the body clamped at its inboard
    hinge (cantilevered, hinge-fixed modes): a generated :class:`Beam`, or modal data.

    Parameters
    ----------
    frequencies_hz : tuple of float, optional
        Cantilever natural frequencies, Hz (> 0): modal data. None for a beam (its
        frequencies follow from its closed form).
    damping_ratio : float or tuple of float
        Modal damping ratio zeta (0 <= zeta < 1): one value for every mode or one per mode.
    beam : Beam, optional
        A generated uniform cantilever instead of modal data.
    translation : tuple of tuple of float, optional
        Modal data: the translation participation P = int phi dm, (3, modes), kg^(1/2), body
        frame, of mass-normalized shapes (int phi_i . phi_j dm = delta_ij).
    rotation : tuple of tuple of float, optional
        Modal data: the rotation participation about the inboard hinge H = int r x phi dm,
        (3, modes), kg^(1/2) m, body frame (r from the hinge).
    modal_file : str, optional
        The .npz the modal data were read from (kept to write the model file back).
    """

    frequencies_hz: tuple[float, ...] | None = None
    damping_ratio: float | tuple[float, ...] = 0.0
    beam: Beam | None = None
    translation: tuple[tuple[float, ...], ...] | None = None
    rotation: tuple[tuple[float, ...], ...] | None = None
    modal_file: str | None = None

    def __post_init__(self) -> None:
        modal = self.translation is not None or self.rotation is not None
        if self.beam is not None:
            if not isinstance(self.beam, Beam):
                raise ModelError("flex.beam", self.beam, "must be a Beam")
            if self.frequencies_hz is not None or modal:
                raise ModelError("flex.beam", "beam", "a generated beam takes no "
                                 "frequencies_hz or modal data (it has its own)")
            count = self.beam.modes
        else:
            if self.frequencies_hz is None:
                raise ModelError("flex.frequencies_hz", NO_VALUE, "give the cantilever "
                                 "frequencies with modal data, or a beam")
            freq = check_frequencies(self.frequencies_hz)
            object.__setattr__(self, "frequencies_hz", freq)
            count = len(freq)
            if self.translation is None or self.rotation is None:
                raise ModelError("flex.modal_file", NO_VALUE, "modal data need the "
                                 "translation and rotation participation matrices")
            for attr in ("translation", "rotation"):
                arr = self._matrix(attr, getattr(self, attr), count)
                object.__setattr__(self, attr, tuple(tuple(float(x) for x in row)
                                                     for row in arr))
        zeta = self.damping_ratio
        if _is_number(zeta):
            zeta = (zeta,) * count
        try:
            zeta = tuple(zeta)  # type: ignore[arg-type]
        except TypeError:
            raise ModelError("flex.damping_ratio", self.damping_ratio,
                             f"must be a number or {count} numbers (one per mode)") from None
        if len(zeta) != count:
            raise ModelError("flex.damping_ratio", list(zeta), f"must be a number or {count} "
                                                                "numbers (one per mode)")
        zeta = tuple(_finite(f"flex.damping_ratio[{k}]", z) for k, z in enumerate(zeta))
        for k, z in enumerate(zeta):
            if not 0.0 <= z < 1.0:
                raise ModelError(f"flex.damping_ratio[{k}]", z, "must be >= 0 and < 1")
        # one value for all modes stays one value (the file writes it back as given)
        same = _is_number(self.damping_ratio)
        object.__setattr__(self, "damping_ratio", zeta[0] if same else zeta)

    @staticmethod
    def _matrix(attr: str, value: object, count: int) -> np.ndarray:
        name = f"flex.{attr}"
        try:
            arr = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise ModelError(name, "...", f"must be a 3 x {count} array of numbers") from None
        if arr.shape != (3, count):
            raise ModelError(name, f"shape {arr.shape}", f"must be 3 x {count} (one column "
                             "per mode of frequencies_hz)")
        if not np.all(np.isfinite(arr)):
            raise ModelError(name, "...", "must be finite")
        return arr

    @property
    def n_modes(self) -> int:
        """Number of elastic modes."""
        return self.beam.modes if self.beam is not None else len(self.frequencies_hz or ())

    @property
    def damping_ratios(self) -> np.ndarray:
        """zeta of each mode, (n_modes,)."""
        return np.broadcast_to(np.asarray(self.damping_ratio, float), (self.n_modes,)).copy()



@dataclass(frozen=True)
class Spacecraft:
    """A chain of N+1 rigid bodies B0..BN joined by N revolute hinges, in a circular orbit.

    Parameters
    ----------
    bodies : tuple of Body
        B0 (main body) first, then outboard.
    hinges : tuple of Hinge
        Hinge O_n joins bodies n-1 and n; exactly ``len(bodies) - 1`` of them.
    orbit : Orbit
        The circular orbit of the composite mass centre.
    initial : InitialState, optional
        Initial condition (defaults to rest at phi = 0).
    name : str
        A label for reports.
    environment : Environment
        The environment models switched on (default: none, gravity gradient only).
    surfaces : tuple of Surface
        Flat plates for drag and solar pressure, each on a body named in ``bodies``.
    wheels : tuple of Wheel
        Reaction wheels, each in a body named in ``bodies`` (unnamed ones get ``wheel<k>``).
    controllers : tuple of Controller
        Flight software closing the loop in a simulation.
    """

    bodies: tuple[Body, ...]
    hinges: tuple[Hinge, ...]
    orbit: Orbit
    initial: InitialState | SpatialInitialState | None = None
    name: str = "spacecraft"
    environment: Environment = Environment()
    surfaces: tuple[Surface, ...] = ()
    wheels: tuple[Wheel, ...] = ()
    controllers: tuple[Controller, ...] = ()
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "bodies", tuple(self.bodies))
        object.__setattr__(self, "hinges", tuple(self.hinges))
        if len(self.bodies) < 1:
            raise ModelError("body", len(self.bodies), "need at least one body")
        names = [b.name for b in self.bodies]
        seen: set[str] = set()
        for name in names:  # a set: a 100,000-body chain is checked in milliseconds
            if name in seen:
                raise ModelError("body.name", name, "body names must be unique")
            seen.add(name)
        if len(self.hinges) != len(self.bodies) - 1:
            raise ModelError(
                "hinge", len(self.hinges),
                f"a chain of {len(self.bodies)} bodies needs exactly {len(self.bodies) - 1} hinges",
            )
        index = {name: k for k, name in enumerate(names)}
        if self.bodies[0].parent is not None:
            raise ModelError(f"{names[0]}.parent", self.bodies[0].parent,
                             "B0 is the root of the tree; it has no parent")
        for k, body in enumerate(self.bodies[1:], start=1):
            if body.parent is not None and index.get(body.parent, k) >= k:
                raise ModelError(f"{body.name}.parent", body.parent,
                                 "must name a body listed before this one")
        if any(v != 0.0 for v in self.bodies[0].c):
            raise ModelError(f"{self.bodies[0].name}.c_m", self.bodies[0].c,
                             "B0 has no inboard hinge; c must be zero")
        if self.bodies[0].flex is not None:
            raise ModelError(f"{self.bodies[0].name}.flex", "flex", "B0 has no inboard hinge "
                             "to be cantilevered from; only outboard bodies bend")
        if isinstance(self.initial, SpatialInitialState):
            if self.initial.n != len(self.bodies):
                raise ModelError("initial.quaternion", self.initial.n,
                                 f"need one per body ({len(self.bodies)})")
        elif self.initial is not None:
            for attr in ("phi", "dphi_dtheta"):
                values = getattr(self.initial, attr)
                if len(values) != len(self.bodies):
                    raise ModelError(f"initial.{attr}", list(values),
                                     f"need one value per body ({len(self.bodies)})")
        self._check_environment(names)
        self._check_actuators(names)
        # Once per model: a copy made for a run (new initial state, new orbit) shares the
        # bodies, and the warnings about them were given when they were first assembled.
        # Marked only once checked: a warning turned into an error must stay an error.
        fresh = tuple(b for b in self.bodies if not _checked(b))
        self._check(fresh, not _checked(self.orbit))
        for item in (*fresh, self.orbit):
            _CHECKED[id(item)] = item

    def _check_environment(self, names: list[str]) -> None:
        if not isinstance(self.environment, Environment):
            raise ModelError("environment", self.environment, "must be an Environment")
        object.__setattr__(self, "surfaces", tuple(self.surfaces))
        known = set(names)
        for k, surface in enumerate(self.surfaces):
            if not isinstance(surface, Surface):
                raise ModelError(f"surface[{k}]", surface, "must be a Surface")
            if surface.body not in known:
                raise ModelError(f"surface[{k}].body", surface.body,
                                 f"unknown body; the model has {name_bodies(names)}")
        env = self.environment
        need = env.needs_epoch
        if need and self.orbit.epoch is None:
            raise ModelError("orbit.epoch", NO_VALUE, f"missing: {need[0]} needs the UTC time "
                             "of t = 0 (the sun's direction and the field follow from it)")
        planet = self.orbit.planet.name
        for key, on in (("atmosphere", env.atmosphere != "none"),
                        ("solar_pressure", env.solar_pressure),
                        ("magnetic_field", env.magnetic_field != "none")):
            if on and planet != "earth":
                raise ModelError(f"environment.{key}", getattr(env, key),
                                 f"the environment models are the earth's (orbit.planet is "
                                 f"{planet})")

    def _check_actuators(self, names: list[str]) -> None:
        wheels = []
        for k, wheel in enumerate(self.wheels):
            if not isinstance(wheel, Wheel):
                raise ModelError(f"wheel[{k}]", wheel, "must be a Wheel")
            if wheel.body not in names:
                raise ModelError(f"wheel[{k}].body", wheel.body,
                                 f"unknown body; the bodies are {', '.join(names)}")
            wheels.append(wheel if wheel.name else replace(wheel, name=f"wheel{k + 1}"))
        wheel_names = [w.name for w in wheels]
        for name in wheel_names:
            if wheel_names.count(name) > 1:
                raise ModelError("wheel.name", name, "wheel names must be unique")
        object.__setattr__(self, "wheels", tuple(wheels))
        object.__setattr__(self, "controllers", tuple(self.controllers))
        for k, ctl in enumerate(self.controllers):
            if not isinstance(ctl, Controller):
                raise ModelError(f"controller[{k}]", ctl, "must be a Controller")
            if ctl.sample != self.controllers[0].sample:
                raise ModelError(f"controller[{k}].sample_s", ctl.sample,
                                 f"the controllers run at one sample period "
                                 f"({self.controllers[0].sample:g} s, controller[0]'s)")
            if ctl.body not in names:
                raise ModelError(f"controller[{k}].body", ctl.body,
                                 f"unknown body; the bodies are {', '.join(names)}")
            if ctl.body != names[0]:
                raise ModelError(f"controller[{k}].body", ctl.body,
                                 f"attitude control acts on B0 ({names[0]}) so far")
            for act in ctl.actuators:
                if act == "wheel:*":
                    if not any(w.body == ctl.body for w in wheels):
                        raise ModelError(f"controller[{k}].actuators", act,
                                         f"no wheel in body {ctl.body}")
                    continue
                match = [w for w in wheels if w.name == act[6:]]
                if not match:
                    raise ModelError(f"controller[{k}].actuators", act,
                                     f"unknown wheel; the wheels are "
                                     f"{', '.join(wheel_names) or 'none'}")
                if match[0].body != ctl.body:
                    raise ModelError(f"controller[{k}].actuators", act,
                                     f"wheel {match[0].name} is in body {match[0].body}, "
                                     f"not in the controlled body {ctl.body}")

    def controlled_wheels(self, controller: Controller) -> list[int]:
        """Indices (into ``wheels``) of the wheels a controller commands, in order."""
        out: list[int] = []
        for act in controller.actuators:
            for j, w in enumerate(self.wheels):
                if (act == "wheel:*" and w.body == controller.body) or act[6:] == w.name:
                    if j not in out:
                        out.append(j)
        return out

    @property
    def parents(self) -> list[int]:
        """Index of each body's inboard body (-1 for B0); k - 1 along a chain."""
        index = {b.name: k for k, b in enumerate(self.bodies)}
        return [-1] + [index[b.parent] if b.parent is not None else k - 1
                       for k, b in enumerate(self.bodies[1:], start=1)]

    @property
    def is_chain(self) -> bool:
        """Whether the bodies form a single chain (each hangs from the previous one, at the
        previous one's l)."""
        return (all(p == k - 1 for k, p in enumerate(self.parents) if k)
                and all(h.at is None for h in self.hinges))

    @property
    def is_planar(self) -> bool:
        """Whether the paper's planar model is exact for this geometry.

        True when every hinge is a revolute about t3, every l and c lies in the t1-t2 plane
        and no body has products of inertia I13 or I23: then pitch decouples from roll and
        yaw, and a planar initial state stays planar.
        """
        if not self.is_chain or not all(h.is_planar for h in self.hinges):
            return False
        if self.wheels:  # wheel speeds are states of the three-dimensional model only
            return False
        if not self.orbit.is_circular:  # the planar routes assume the paper's circular orbit
            return False
        for body in self.bodies:
            inertia = np.array(body.inertia)
            if body.l[2] != 0.0 or body.c[2] != 0.0:
                return False
            if inertia[0, 2] != 0.0 or inertia[1, 2] != 0.0:
                return False
        return True

    @property
    def needs_3d(self) -> bool:
        """Whether only the three-dimensional model can represent this spacecraft and its
        initial state (non-planar geometry or hinges, or an out-of-plane initial state)."""
        if not self.is_planar:
            return True
        if isinstance(self.initial, SpatialInitialState):
            q = np.array(self.initial.quaternion)
            w = np.array(self.initial.omega)
            return bool(np.any(q[:, 1:3] != 0.0) or np.any(w[:, :2] != 0.0))
        return False

    @property
    def is_flexible(self) -> bool:
        """Whether any body has elastic modes (:class:`Flex`)."""
        return any(b.flex is not None for b in self.bodies)

    @property
    def n_bodies(self) -> int:
        """N + 1."""
        return len(self.bodies)

    @property
    def body_names(self) -> list[str]:
        """Body names, B0 first."""
        return [b.name for b in self.bodies]

    @property
    def total_mass(self) -> float:
        """m, kg."""
        return float(sum(b.mass for b in self.bodies))

    @cached_property
    def arrays(self) -> ChainArrays:
        """The chain as plain arrays for the kernels (computed once)."""
        inertia = np.array([b.inertia for b in self.bodies])
        k = np.zeros(self.n_bodies)
        d = np.zeros(self.n_bodies)
        # The planar arrays see each hinge's rotation about t3 (exact for planar hinges).
        k[1:] = [h.stiffness_per_dof()[0] if h.ndof else 0.0 for h in self.hinges]
        d[1:] = [h.damping_per_dof()[0] if h.ndof else 0.0 for h in self.hinges]
        arrays = ChainArrays(
            m=np.array([b.mass for b in self.bodies]),
            I33=inertia[:, 2, 2].copy(),
            Ip=inertia[:, :2, :2].copy(),
            l=np.array([b.l[:2] for b in self.bodies]),
            c=np.array([b.c[:2] for b in self.bodies]),
            k=k,
            d=d,
            omega=self.orbit.rate,
        )
        for arr in (arrays.m, arrays.I33, arrays.Ip, arrays.l, arrays.c, arrays.k, arrays.d):
            arr.flags.writeable = False
        return arrays

    def physical_check(self) -> None:
        """Warn about doubtful but usable input: non-physical inertia, an orbit below the
        planet's surface.

        One warning per kind of problem, naming the bodies it concerns. Construction runs this
        check once per model (a spacecraft derived from another, with the same bodies, does
        not repeat it); the standard :mod:`warnings` filters decide what is shown.
        """
        self._check(self.bodies, True)

    def _check(self, bodies: tuple[Body, ...], orbit: bool) -> None:
        if bodies:
            check_bodies(bodies)
        if not orbit:
            return
        planet = self.orbit.planet
        if self.orbit.radius < planet.radius:
            warn(f"orbit radius {self.orbit.radius / 1e3:.1f} km is inside {planet.name} "
                 f"(radius {planet.radius / 1e3:.1f} km): the rate follows Kepler's law, but "
                 "no such circular orbit exists.", ChainsatWarning)

    def with_orbit(self, orbit: Orbit) -> Spacecraft:
        """Copy with another orbit."""
        return Spacecraft(self.bodies, self.hinges, orbit, self.initial, self.name,
                          self.environment, self.surfaces, self.wheels, self.controllers)

    def with_initial(self, initial: InitialState | None) -> Spacecraft:
        """Copy with another initial state."""
        return Spacecraft(self.bodies, self.hinges, self.orbit, initial, self.name,
                          self.environment, self.surfaces, self.wheels, self.controllers)

    def to_html(self, path: str | os.PathLike | None = None) -> str:
        """Interactive report of the model (drawn to scale, its numbers, its modes) as one
        self-contained HTML page, also written to ``path`` if given. Needs ``chainsat[view]``.
        """
        from .hooks import call

        return call("to_html", self, path)

    def view(self, path: str | os.PathLike | None = None) -> Path:
        """Open :meth:`to_html` in a web browser (written to ``path`` or a temporary file)."""
        from .hooks import call

        return call("view", self, path)

    def __repr__(self) -> str:
        names = self.body_names
        kinds = sorted({h.kind for h in self.hinges})
        springs = sum(1 for h in self.hinges if np.any(h.stiffness_per_dof() > 0))
        return (f"Spacecraft({self.name!r}: {self.n_bodies} bodies {names[0]}..{names[-1]}, "
                f"{self.total_mass:g} kg; {len(self.hinges)} hinges"
                + (f" ({', '.join(kinds)})" if kinds else "") + f", {springs} with springs; "
                f"orbit {self.orbit.kind} = {self.orbit.value:g}, period "
                f"{self.orbit.period / 60.0:.4g} min"
                + ("; initial state given" if self.initial is not None else "")
                + (f"; environment: {self.environment.summary}" if not self.environment.is_off
                   else "")
                + (f"; {len(self.surfaces)} plates" if self.surfaces else "") + ")")

    def _repr_html_(self) -> str:
        from . import display as d

        rows = [(b.name, d.number(b.mass), d.number(b.inertia[2][2]),
                 d.number(float(np.linalg.norm(b.l))), d.number(float(np.linalg.norm(b.c))))
                for b in self.bodies]
        parents = self.parents
        hinges = [(f"O_{n + 1}", f"{self.bodies[parents[n + 1]].name}-{self.bodies[n + 1].name}",
                   h.kind,
                   d.number(float(np.max(h.stiffness_per_dof(), initial=0.0))),
                   d.number(float(np.max(h.damping_per_dof(), initial=0.0))))
                  for n, h in enumerate(self.hinges)]
        return d.block(
            f"Spacecraft {self.name}",
            d.text(f"{self.n_bodies} bodies, {self.total_mass:g} kg; orbit "
                   f"{self.orbit.kind} = {self.orbit.value:g} (Omega = "
                   f"{self.orbit.rate:.4e} rad/s, period {self.orbit.period / 60.0:.4g} min)"),
            d.table(["body", "mass (kg)", "I33 (kg m^2)", "|l| (m)", "|c| (m)"], rows),
            d.table(["hinge", "joins", "kind", "stiffness (N m/rad)", "damping (N m s/rad)"],
                    hinges) if hinges else "")

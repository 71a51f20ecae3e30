"""The TOML model file: read, validate, write (round-trips exactly).

Format (see ``docs/model-format.md``)::

    name = "table1"

    [orbit]                 # exactly one of rate_rad_s, period_s, radius_km, altitude_km
    altitude_km = 400.0
    planet = "earth"        # optional, default earth

    [[body]]                # B0 first, then outboard; N+1 of them
    name = "B0"
    mass_kg = 300.0
    inertia_kg_m2 = [1000.0, 10000.0, 12000.0]   # principal I11, I22, I33 or a 3x3 tensor
    l_m = [0.75, 0.0, 0.0]  # to the outboard hinge, body frame
    # c_m = [...]           # from the inboard hinge to the mass centre (not for B0)

    [[hinge]]               # N of them; hinge n joins body n-1 and body n
    kind = "revolute"       # or "universal", "spherical", "fixed"; default revolute
    axis = [0.0, 0.0, 1.0]  # revolute (default t3); universal: axes = [[a], [b]]
    stiffness_N_m_per_rad = 0.0   # scalar, or one per degree of freedom
    damping_N_m_s_per_rad = 0.0
    # limits_rad = [[lower, upper]]  # hinge-angle range per degree of freedom (maneuvers)

    [initial]
    phi_deg = [2.5, 2.5, 2.5, 2.5, 2.5]
    dphi_dtheta = [0.0, 0.0, 0.0, 0.0, 0.0]
    angles = "relative"     # or "absolute" (from the local vertical)
    # three-dimensional alternatives (docs/model-format.md):
    # quaternion = [[w, x, y, z], ...] and omega_rad_s | omega_dtheta = [[w1, w2, w3], ...]
    # attitude_deg = [pitch, roll, yaw] (B0, 3-2-1) and hinge_deg = [[...], ...] per hinge,
    #   with rates omega0_rad_s = [..] (B0, body axes) and hinge_rate_rad_s = [[...], ...]
"""

from __future__ import annotations

import math
import os
import tomllib
from typing import Any

import numpy as np
import tomli_w

from ..errors import NO_VALUE, ChainsatWarning, ModelError, warn
from ..model import (
    HINGE_DOF,
    HINGE_KINDS,
    ORBIT_KINDS,
    Body,
    Environment,
    Hinge,
    InitialState,
    Orbit,
    Spacecraft,
    SpatialInitialState,
    Surface,
    check_name,
    format_epoch,
)
from ..planets import PLANETS
from .atomic import atomic_write_bytes, check_input_file

_TOP = {"name", "orbit", "body", "hinge", "initial", "environment", "surface"}
_ORIENTATION = ("inclination_deg", "raan_deg", "arg_perigee_deg")
#: The orbit's angles; each is also accepted in radians (``true_anomaly_rad``), which the writer
#: uses when no decimal in degrees converts back to the same double.
_ORBIT_ANGLES = ("true_anomaly_deg", *_ORIENTATION)
_ORBIT = (set(ORBIT_KINDS) | {"planet", "eccentricity", "epoch", "j2", "tle"}
          | set(_ORBIT_ANGLES) | {k[:-4] + "_rad" for k in _ORBIT_ANGLES})
_BODY = {"name", "mass_kg", "inertia_kg_m2", "l_m", "c_m", "parent", "residual_dipole_A_m2"}
_ENVIRONMENT = {"atmosphere", "f107", "ap", "atmosphere_rotates", "solar_pressure", "shadow",
                "magnetic_field"}
_SURFACE = {"body": "body", "area_m2": "area", "normal": "normal", "center_m": "center",
            "two_sided": "two_sided", "drag_coefficient": "drag_coefficient",
            "absorbed": "absorbed", "specular": "specular", "diffuse": "diffuse"}
_HINGE = {"stiffness_N_m_per_rad", "damping_N_m_s_per_rad", "kind", "axis", "axes", "at_m",
          "limits_rad"}
_INITIAL_PLANAR = {"phi_deg", "phi_rad", "dphi_dtheta", "dphi_rad_s", "angles"}
_INITIAL_QUAT = {"quaternion", "omega_rad_s", "omega_dtheta"}
_INITIAL_HINGE = {"attitude_deg", "hinge_deg", "omega0_rad_s", "hinge_rate_rad_s"}
_INITIAL = _INITIAL_PLANAR | _INITIAL_QUAT | _INITIAL_HINGE


#: Largest model file read, bytes (a 100,000-body chain is about 15 MB).
MAX_FILE_BYTES = 64 * 2**20


def _table(value: Any, field: str, what: str = "a table") -> dict:
    if not isinstance(value, dict):
        raise ModelError(field, value, f"must be {what}")
    return value


def _check_keys(table: dict, allowed: set[str], where: str) -> None:
    for key in table:
        if key not in allowed:
            raise ModelError(f"{where}{key}", table[key],
                             f"unknown field; allowed: {', '.join(sorted(allowed))}")


def _require(table: dict, key: str, where: str) -> Any:
    if key not in table:
        raise ModelError(f"{where}{key}", NO_VALUE, "missing required field")
    return table[key]


def _number(v: Any, field: str) -> float:
    """One finite number of the file as a float; ModelError naming ``field`` otherwise (a
    400-digit integer too: TOML integers are unbounded)."""
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ModelError(field, v, "must be a finite number")
    try:
        x = float(v)
    except OverflowError:
        raise ModelError(field, v, "is too large for a floating-point number") from None
    if not math.isfinite(x):
        raise ModelError(field, v, "must be a finite number")
    return x


def _number_list(value: Any, field: str, count: int, each: str = "body") -> list[float]:
    if not isinstance(value, list) or len(value) != count:
        raise ModelError(field, value, f"must be a list of {count} numbers (one per {each})")
    return [_number(v, f"{field}[{k}]") for k, v in enumerate(value)]


def _hinge(ht: Any, k: int) -> Hinge:
    where = f"hinge[{k}]."
    if not isinstance(ht, dict):
        raise ModelError(f"hinge[{k}]", ht, "must be a [[hinge]] table")
    _check_keys(ht, _HINGE, where)
    kind = ht.get("kind", "revolute")
    if kind not in HINGE_KINDS:
        raise ModelError(f"{where}kind", kind, f"must be one of {', '.join(HINGE_KINDS)}")
    allowed_axes = {"revolute": "axis", "universal": "axes"}.get(kind)
    for key in ("axis", "axes"):
        if key in ht and key != allowed_axes:
            rule = (f"a {kind} hinge takes {allowed_axes!r}" if allowed_axes
                    else f"a {kind} hinge has no axes")
            raise ModelError(f"{where}{key}", ht[key], rule)
    axes = None
    if kind == "revolute" and "axis" in ht:
        axes = (ht["axis"],)
    elif kind == "universal":
        axes = _require(ht, "axes", where)
        if not isinstance(axes, list) or len(axes) != 2:
            raise ModelError(f"{where}axes", axes, "must be two axes [[a1, a2, a3], [b1, b2, b3]]")
    try:
        return Hinge(ht.get("stiffness_N_m_per_rad", 0.0), ht.get("damping_N_m_s_per_rad", 0.0),
                     kind, axes, ht.get("at_m"), ht.get("limits_rad"))
    except ModelError as err:
        key = err.field.split(".", 1)[-1]
        key = {"stiffness": "stiffness_N_m_per_rad", "damping": "damping_N_m_s_per_rad"}.get(
            key.split("[")[0], key.split("[")[0]) + ("[" + key.split("[", 1)[1]
                                                     if "[" in key else "")
        if key.startswith("axes") and kind == "revolute":
            key = "axis"
        raise ModelError(f"{where}{key}", err.value, err.rule) from None


def _vectors(value: Any, field: str, count: int, width: int) -> np.ndarray:
    """``count`` lists of ``width`` finite numbers."""
    if not isinstance(value, list) or len(value) != count:
        raise ModelError(field, value, f"must be {count} lists of {width} numbers (one per body)")
    out = np.zeros((count, width))
    for k, row in enumerate(value):
        if not isinstance(row, list) or len(row) != width:
            raise ModelError(f"{field}[{k}]", row, f"must be a list of {width} numbers")
        for j, v in enumerate(row):
            out[k, j] = _number(v, f"{field}[{k}][{j}]")
    return out


def _spatial_initial(it: dict, sc: Spacecraft, rate: float) -> SpatialInitialState:
    """A three-dimensional [initial] table: quaternions, or hinge coordinates."""
    from ..dynamics.coordinates import StateLayout
    from ..rotations import euler321_to_quat

    n = sc.n_bodies
    layout = StateLayout.from_spacecraft(sc)
    if "quaternion" in it or "omega_rad_s" in it or "omega_dtheta" in it:
        q = _vectors(_require(it, "quaternion", "initial."), "initial.quaternion", n, 4)
        if "omega_rad_s" in it and "omega_dtheta" in it:
            raise ModelError("initial", "omega_rad_s and omega_dtheta", "give the rates once")
        if "omega_dtheta" in it:
            w = _vectors(it["omega_dtheta"], "initial.omega_dtheta", n, 3) * rate
        else:
            w = _vectors(it.get("omega_rad_s", [[0.0] * 3] * n), "initial.omega_rad_s", n, 3)
        initial = SpatialInitialState(tuple(map(tuple, q)), tuple(map(tuple, w)))
        layout.from_body_states(np.array(initial.quaternion), np.array(initial.omega))
        return initial
    # hinge coordinates: B0 by 3-2-1 angles, each hinge by its own coordinates
    att = _number_list(it.get("attitude_deg", [0.0, 0.0, 0.0]), "initial.attitude_deg", 3,
                       "angle: pitch, roll, yaw")
    w0 = _number_list(it.get("omega0_rad_s", [0.0, 0.0, 0.0]), "initial.omega0_rad_s", 3,
                      "body axis")
    hinge_deg = it.get("hinge_deg", [[0.0] * _coord_count(h.kind) for h in sc.hinges])
    rates = it.get("hinge_rate_rad_s", [[0.0] * h.ndof for h in sc.hinges])
    for field, value in (("initial.hinge_deg", hinge_deg), ("initial.hinge_rate_rad_s", rates)):
        if not isinstance(value, list) or len(value) != n - 1:
            raise ModelError(field, value, f"must be {n - 1} lists (one per hinge)")
    y = np.zeros(layout.size)
    y[0:4] = euler321_to_quat(*np.radians(att))
    y[layout.v_start[0]:layout.v_start[0] + 3] = w0
    for k, h in enumerate(sc.hinges, start=1):
        coords = _number_list(hinge_deg[k - 1], f"initial.hinge_deg[{k - 1}]",
                              _coord_count(h.kind), f"coordinate of a {h.kind} hinge")
        speeds = _number_list(rates[k - 1], f"initial.hinge_rate_rad_s[{k - 1}]", h.ndof,
                              f"degree of freedom of a {h.kind} hinge")
        qs, vs = layout.q_start[k], layout.v_start[k]
        if h.kind == "spherical":
            y[qs:qs + 4] = euler321_to_quat(*np.radians(coords))
        else:
            y[qs:qs + h.nq] = np.radians(coords)
        y[vs:vs + h.ndof] = speeds
    q = layout.quaternions(y)
    w = layout.angular_velocities(y)
    return SpatialInitialState(tuple(map(tuple, q)), tuple(map(tuple, w)))


def _coord_count(kind: str) -> int:
    """Coordinates per hinge in ``hinge_deg``: spherical hinges give 3-2-1 angles."""
    return HINGE_DOF[kind]


def _tle_orbit(orbit_t: dict) -> Orbit:
    """An [orbit] table given by a TLE: only the planet (earth) and the epoch may join it."""
    for key, value in orbit_t.items():
        if key in ("tle", "epoch", "planet"):
            continue
        what = ("orientation" if key[:-4] + "_deg" in _ORBIT_ANGLES
                else "J2 (SGP4 includes it)" if key == "j2" else "size and shape")
        raise ModelError(f"orbit.{key}", value, f"an orbit given by a TLE takes its {what} "
                                                "from the TLE; omit it")
    if orbit_t.get("planet", "earth") != "earth":
        raise ModelError("orbit.planet", orbit_t["planet"], "a TLE (SGP4) orbits the earth")
    return Orbit.from_tle(orbit_t["tle"], orbit_t.get("epoch"))


def _orbit(orbit_t: dict) -> Orbit:
    if "tle" in orbit_t:
        return _tle_orbit(orbit_t)
    given = [k for k in ORBIT_KINDS if k in orbit_t]
    if len(given) != 1:
        raise ModelError("orbit", {k: orbit_t[k] for k in given} or NO_VALUE,
                         f"give exactly one of {', '.join(ORBIT_KINDS)}")
    planet_name = orbit_t.get("planet", "earth")
    if not isinstance(planet_name, str) or planet_name not in PLANETS:
        raise ModelError("orbit.planet", planet_name, f"must be one of {', '.join(PLANETS)}")
    value = orbit_t[given[0]]
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ModelError(f"orbit.{given[0]}", value, "must be a number")
    e = _number(orbit_t["eccentricity"], "orbit.eccentricity") if (
        "eccentricity" in orbit_t) else 0.0
    rad = {}  # each angle in rad, from its _deg or its _rad field
    for key in _ORBIT_ANGLES:
        in_rad = key[:-4] + "_rad"
        if key in orbit_t and in_rad in orbit_t:
            raise ModelError("orbit", f"{key} and {in_rad}", "give the angle once")
        if in_rad in orbit_t:
            rad[key] = _number(orbit_t[in_rad], f"orbit.{in_rad}")
        elif key in orbit_t:
            rad[key] = math.radians(_number(orbit_t[key], f"orbit.{key}"))
    j2 = orbit_t.get("j2", False)
    if not isinstance(j2, bool):
        raise ModelError("orbit.j2", j2, "must be true or false")
    return Orbit(given[0], value, PLANETS[planet_name], e,
                 *(rad.get(key, 0.0) for key in _ORBIT_ANGLES), orbit_t.get("epoch"), j2)


def _environment(data: dict) -> Environment:
    if "environment" not in data:
        return Environment()
    et = _table(data["environment"], "environment", "an [environment] table")
    _check_keys(et, _ENVIRONMENT, "environment.")
    return Environment(**et)


def _surfaces(data: dict) -> tuple[Surface, ...]:
    tables = data.get("surface", [])
    if not isinstance(tables, list):
        raise ModelError("surface", tables, "must be an array of [[surface]] tables")
    out = []
    for k, st in enumerate(tables):
        where = f"surface[{k}]."
        _table(st, f"surface[{k}]", "a [[surface]] table")
        _check_keys(st, set(_SURFACE), where)
        for key in ("body", "area_m2", "normal", "center_m"):
            _require(st, key, where)
        args = {_SURFACE[key]: value for key, value in st.items()}
        reflected = [st.get(key, 0.0) for key in ("specular", "diffuse")]
        if "absorbed" not in st and all(isinstance(x, int | float) and not isinstance(x, bool)
                                        for x in reflected):
            args["absorbed"] = max(0.0, 1.0 - sum(reflected))  # the light not reflected
        try:
            out.append(Surface(**args))
        except ModelError as err:
            field = err.field.split(".", 1)[-1] if "." in err.field else ""
            raise ModelError(f"surface[{k}]" + (f".{field}" if field else ""), err.value,
                             err.rule) from None
    return tuple(out)


def from_dict(data: dict) -> Spacecraft:
    """Build a :class:`Spacecraft` from the parsed TOML document (raises ModelError)."""
    _check_keys(data, _TOP, "")
    orbit_t = _table(_require(data, "orbit", ""), "orbit", "an [orbit] table")
    _check_keys(orbit_t, _ORBIT, "orbit.")
    orbit = _orbit(orbit_t)
    environment = _environment(data)
    surfaces = _surfaces(data)

    bodies_t = _require(data, "body", "")
    if not isinstance(bodies_t, list) or not bodies_t:
        raise ModelError("body", bodies_t, "need at least one [[body]] table")
    bodies = []
    for k, bt in enumerate(bodies_t):
        where = f"body[{k}]."
        _table(bt, f"body[{k}]", "a [[body]] table")
        _check_keys(bt, _BODY, where)
        name = bt.get("name", f"B{k}")
        try:
            check_name(f"{where}name", name)
        except ModelError as err:
            raise ModelError(err.field, err.value, err.rule) from None
        mass = _require(bt, "mass_kg", where)
        inertia = _require(bt, "inertia_kg_m2", where)
        if k == 0 and "c_m" in bt and (not isinstance(bt["c_m"], list) or any(
                isinstance(x, bool) or not isinstance(x, int | float) or x != 0
                for x in bt["c_m"])):
            raise ModelError(f"{where}c_m", bt["c_m"], "B0 has no inboard hinge; omit c_m")
        if k > 0 and "c_m" not in bt:
            raise ModelError(f"{where}c_m", NO_VALUE, "missing required field (outboard body)")
        try:
            bodies.append(Body(name, mass, inertia, l=bt.get("l_m", (0.0, 0.0, 0.0)),
                               c=bt.get("c_m", (0.0, 0.0, 0.0)), parent=bt.get("parent"),
                               residual_dipole=bt.get("residual_dipole_A_m2",
                                                      (0.0, 0.0, 0.0))))
        except ModelError as err:
            # Name the field by its place in the file: body[k].mass_kg, body[k].l_m[1], ...
            prefix = f"{name}." if isinstance(name, str) else ""
            suffix = err.field[len(prefix):] if prefix and err.field.startswith(prefix) else (
                err.field)
            label = f" ({name})" if isinstance(name, str) and name != f"B{k}" else ""
            raise ModelError(f"{where}{suffix}{label}", err.value, err.rule) from None
        if k == len(bodies_t) - 1 and any(v != 0.0 for v in bodies[-1].l):
            warn(f"{where}l_m = {list(bodies[-1].l)}: the last body has no outboard hinge, so "
                 "l_m is not used", ChainsatWarning)

    hinges_t = data.get("hinge", [])
    if not isinstance(hinges_t, list):
        raise ModelError("hinge", hinges_t, "must be an array of [[hinge]] tables")
    if len(hinges_t) != len(bodies) - 1:
        raise ModelError("hinge", len(hinges_t),
                         f"a chain of {len(bodies)} bodies needs exactly {len(bodies) - 1} "
                         "[[hinge]] tables")
    hinges = [_hinge(ht, k) for k, ht in enumerate(hinges_t)]
    # a hinge without at_m sits at its inboard body's l_m, which must then be given
    index = {b.name: k for k, b in enumerate(bodies)}
    for k, body in enumerate(bodies[1:], start=1):
        parent = index.get(body.parent, k - 1) if body.parent is not None else k - 1
        if hinges[k - 1].at is None and parent < k and "l_m" not in bodies_t[parent]:
            raise ModelError(f"body[{parent}].l_m", NO_VALUE,
                             f"missing required field (hinge[{k - 1}] to {body.name} sits at "
                             "it; or give that hinge at_m)")

    initial = None
    if "initial" in data:
        it = data["initial"]
        if not isinstance(it, dict):
            raise ModelError("initial", it, "must be a table")
        _check_keys(it, _INITIAL, "initial.")
        n = len(bodies)
        forms = [name for name, keys in (("planar angles", _INITIAL_PLANAR),
                                         ("quaternions", _INITIAL_QUAT),
                                         ("hinge coordinates", _INITIAL_HINGE))
                 if keys & set(it)]
        if len(forms) > 1:
            raise ModelError("initial", ", ".join(sorted(it)),
                             f"give the initial state in one form, not {' and '.join(forms)}")
    if "initial" in data and forms and forms[0] != "planar angles":
        sc = Spacecraft(tuple(bodies), tuple(hinges), orbit, None, "spacecraft")
        initial = _spatial_initial(it, sc, orbit.rate)
    elif "initial" in data:
        if "phi_deg" in it and "phi_rad" in it:
            raise ModelError("initial", "phi_deg and phi_rad", "give the angles once")
        if "phi_rad" in it:
            phi_rad = _number_list(it["phi_rad"], "initial.phi_rad", n)
        else:
            phi_rad = [math.radians(x) for x in
                       _number_list(it.get("phi_deg", [0.0] * n), "initial.phi_deg", n)]
        if "dphi_dtheta" in it and "dphi_rad_s" in it:
            raise ModelError("initial", "dphi_dtheta and dphi_rad_s", "give the rates once")
        if "dphi_rad_s" in it:  # stored as d/dtheta = (d/dt) / Omega
            rate = [x / orbit.rate for x in
                    _number_list(it["dphi_rad_s"], "initial.dphi_rad_s", n)]
        else:
            rate = _number_list(it.get("dphi_dtheta", [0.0] * n), "initial.dphi_dtheta", n)
        angles = it.get("angles", "relative")
        if angles not in ("relative", "absolute"):
            raise ModelError("initial.angles", angles, "must be 'relative' or 'absolute'")
        initial = InitialState(tuple(phi_rad), tuple(rate), angles == "absolute")
    name = check_name("name", data.get("name", "spacecraft"))
    sc = Spacecraft(tuple(bodies), tuple(hinges), orbit, initial, name, environment,
                    surfaces)
    if isinstance(initial, InitialState) and not all(h.is_planar for h in hinges):
        _check_planar_reachable(sc, it)
    return sc


def _check_planar_reachable(sc: Spacecraft, it: dict) -> None:
    """Planar initial angles (about t3) on hinges that may not turn about t3 (fixed hinges,
    revolute and universal hinges on other axes): refused here, naming the file's field."""
    from ..dynamics.coordinates import StateLayout, initial_state

    try:
        initial_state(sc, StateLayout.from_spacecraft(sc))
    except ModelError as err:
        k = int(err.field.rsplit("[", 1)[1].rstrip("]"))
        hinge = sc.hinges[k - 1]
        if err.field.split("[")[0].endswith(".omega"):
            key = "dphi_rad_s" if "dphi_rad_s" in it else "dphi_dtheta"
            what = "rate"
        else:
            key = "phi_rad" if "phi_rad" in it else "phi_deg"
            what = "angle"
        value = it.get(key, [0.0] * sc.n_bodies)[k]
        raise ModelError(f"initial.{key}[{k}]", value,
                         f"hinge[{k - 1}] ({hinge.kind}"
                         + (f", axes {[list(a) for a in hinge.axes]}" if hinge.axes else "")
                         + f") cannot make this planar {what} about t3 between "
                           f"{sc.bodies[k - 1].name if sc.parents[k] == k - 1 else 'its bodies'}"
                           f" and {sc.bodies[k].name}; give it 0 or the initial state in hinge "
                           "coordinates (attitude_deg, hinge_deg)") from None


def loads(text: str, source: str = "<string>") -> Spacecraft:
    """Parse a model from TOML text; errors name ``source``.

    Every problem is a :class:`ModelError` of one line; a leading UTF-8 byte-order mark is
    ignored.
    """
    if text.startswith("\ufeff"):
        text = text[1:]
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ModelError("file", NO_VALUE, f"not valid TOML: {err}", source) from None
    except RecursionError:
        raise ModelError("file", NO_VALUE, "not valid TOML: arrays or tables nested too deeply",
                         source) from None
    try:
        return from_dict(data)
    except ModelError as err:
        raise err.with_source(source) from None
    except (TypeError, ValueError, AttributeError, IndexError, KeyError, OverflowError,
            RecursionError, np.linalg.LinAlgError) as err:
        # a shape of document no check above foresaw: still one line, never a traceback
        raise ModelError("file", NO_VALUE, f"malformed model ({type(err).__name__}: {err})",
                         source) from None


def _decode(raw: bytes, source: str) -> str:
    """UTF-8 text of a model file (BOM allowed); ModelError saying what else it is."""
    for bom, name in ((b"\xff\xfe\x00\x00", "UTF-32"), (b"\x00\x00\xfe\xff", "UTF-32"),
                      (b"\xff\xfe", "UTF-16"), (b"\xfe\xff", "UTF-16")):
        if raw.startswith(bom):
            raise ModelError("file", NO_VALUE, f"is {name} text; save it as UTF-8", source)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as err:
        hint = " (a binary file?)" if b"\x00" in raw[:4096] else " (save it as UTF-8)"
        raise ModelError("file", NO_VALUE, f"is not UTF-8 text: byte 0x{raw[err.start]:02x} "
                         f"at offset {err.start}{hint}", source) from None


def load(path: str | os.PathLike) -> Spacecraft:
    """Read a model file.

    Parameters
    ----------
    path : str or PathLike
        A TOML model file (format in ``docs/model-format.md``).

    Returns
    -------
    Spacecraft
    """
    path = check_input_file(path, "file", MAX_FILE_BYTES)
    try:
        raw = path.read_bytes()
    except OSError as err:
        raise ModelError("file", str(path), f"cannot be read ({err.strerror or err})") from None
    return loads(_decode(raw, str(path)), str(path))


def _inertia_out(inertia: tuple) -> list:
    arr = np.array(inertia)
    if np.count_nonzero(arr - np.diag(np.diag(arr))) == 0:
        return [float(x) for x in np.diag(arr)]
    return [[float(x) for x in row] for row in arr]


def to_dict(sc: Spacecraft) -> dict:
    """The TOML document of a spacecraft (inverse of :func:`from_dict`)."""
    doc: dict[str, Any] = {"name": sc.name}
    doc["orbit"] = _orbit_out(sc.orbit)
    bodies = []
    for k, b in enumerate(sc.bodies):
        bt: dict[str, Any] = {"name": b.name, "mass_kg": b.mass,
                              "inertia_kg_m2": _inertia_out(b.inertia)}
        if k < sc.n_bodies - 1 or any(b.l):
            bt["l_m"] = list(b.l)
        if k > 0:
            bt["c_m"] = list(b.c)
        if b.parent is not None:
            bt["parent"] = b.parent
        if any(b.residual_dipole):
            bt["residual_dipole_A_m2"] = list(b.residual_dipole)
        bodies.append(bt)
    doc["body"] = bodies
    if sc.hinges:
        doc["hinge"] = [_hinge_out(h) for h in sc.hinges]
    if isinstance(sc.initial, SpatialInitialState):
        doc["initial"] = {"quaternion": [list(q) for q in sc.initial.quaternion],
                          "omega_rad_s": [list(w) for w in sc.initial.omega]}
    elif sc.initial is not None:
        deg = [_deg_out(x) for x in sc.initial.phi]
        exact_deg = all(math.radians(d) == r for d, r in zip(deg, sc.initial.phi, strict=True))
        # Degrees where they convert back bit for bit, radians otherwise: exact round trip.
        doc["initial"] = {
            "phi_deg" if exact_deg else "phi_rad": deg if exact_deg else list(sc.initial.phi),
            "dphi_dtheta": list(sc.initial.dphi_dtheta),
            "angles": "absolute" if sc.initial.absolute else "relative",
        }
    if sc.environment != Environment():
        env = sc.environment
        doc["environment"] = {"atmosphere": env.atmosphere, "f107": env.f107, "ap": env.ap,
                              "atmosphere_rotates": env.atmosphere_rotates,
                              "solar_pressure": env.solar_pressure, "shadow": env.shadow,
                              "magnetic_field": env.magnetic_field}
    if sc.surfaces:
        doc["surface"] = [{key: (list(v) if isinstance(v := getattr(s, attr), tuple) else v)
                           for key, attr in _SURFACE.items()} for s in sc.surfaces]
    return doc


def _deg_out(angle: float) -> float:
    """``angle`` (rad) in degrees: the shortest decimal that math.radians turns back into
    ``angle`` exactly (30.0, not 29.999999999999996), when there is one."""
    deg = math.degrees(angle)
    for candidate in (*(round(deg, k) for k in range(16)), deg,
                      math.nextafter(deg, math.inf), math.nextafter(deg, -math.inf)):
        if math.radians(candidate) == angle:
            return candidate
    return deg


def _orbit_out(o: Orbit) -> dict:
    if o.tle is not None:
        out: dict[str, Any] = {"tle": list(o.tle)}
        if o.epoch != o.tle_epoch:
            out["epoch"] = format_epoch(o.epoch)
        return out
    out = {o.kind: o.value}
    if o.planet.name != "earth":
        out["planet"] = o.planet.name
    if o.eccentricity:
        out["eccentricity"] = o.eccentricity
    for key, attr in zip(_ORBIT_ANGLES, ("true_anomaly", "inclination", "raan", "arg_perigee"),
                         strict=True):
        angle = getattr(o, attr)
        if angle:
            deg = _deg_out(angle)
            # degrees where they convert back bit for bit, radians otherwise: exact round trip
            if math.radians(deg) == angle:
                out[key] = deg
            else:
                out[key[:-4] + "_rad"] = angle
    if o.epoch is not None:
        out["epoch"] = format_epoch(o.epoch)
    if o.j2:
        out["j2"] = True
    return out


def _hinge_out(h: Hinge) -> dict:
    out: dict[str, Any] = {}
    if h.kind != "revolute":
        out["kind"] = h.kind
    if h.kind == "revolute" and not h.is_planar:
        out["axis"] = list(h.axes[0])
    if h.kind == "universal":
        out["axes"] = [list(a) for a in h.axes]
    if h.at is not None:
        out["at_m"] = list(h.at)
    if h.limits is not None:
        out["limits_rad"] = [list(p) for p in h.limits]
    for key, value in (("stiffness_N_m_per_rad", h.stiffness),
                       ("damping_N_m_s_per_rad", h.damping)):
        out[key] = list(value) if isinstance(value, tuple) else value
    return out


def dumps(sc: Spacecraft) -> str:
    """TOML text of a spacecraft."""
    return tomli_w.dumps(to_dict(sc))


def save(sc: Spacecraft, path: str | os.PathLike) -> None:
    """Write a model file atomically."""
    atomic_write_bytes(path, dumps(sc).encode("utf-8"))

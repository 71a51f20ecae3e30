"""Model-file field paths of a sweep (``B1.mass_kg``, ``B0-B1.stiffness_N_m_per_rad``,
``orbit.altitude_km``, ``initial.phi_deg[0]``) and setting one in a parsed model document.

Shared by the sweep (:mod:`chainsat.sweep`) and the compiled response ensemble
(:mod:`chainsat.sweep_response`), which builds its samples through the model-file reader.
"""

from __future__ import annotations

import math
import re

from .errors import ModelError
from .io import model_file

_PATH = re.compile(r"^(?P<head>[^.\[\]]+)(?:\[(?P<hidx>\d+)\])?\.(?P<field>[A-Za-z_0-9]+)"
                   r"(?:\[(?P<idx>\d+)\])?$")
_PATH_RULE = ("must look like B1.mass_kg, B1.l_m[0], B0-B1.stiffness_N_m_per_rad, "
              "hinge[0].stiffness_N_m_per_rad, orbit.altitude_km or initial.phi_deg[0] "
              "(indices count from 0)")


def _hinge_labels(doc: dict) -> list[str]:
    """``inboard-outboard`` names of the hinges, in [[hinge]] order (body k's inboard hinge)."""
    bodies = doc["body"]
    return [f"{bodies[k].get('parent', bodies[k - 1]['name'])}-{bodies[k]['name']}"
            for k in range(1, len(bodies))]


#: model-file fields that are not numbers (a sweep cannot vary them)
_TEXT_FIELDS = {"name", "parent", "kind", "planet", "angles", "epoch", "tle", "j2"}


def _check_field(name: str, where: str, fld: str, fields: set[str]) -> None:
    """Refuse a field that the table ``where`` has not (or that is no number), naming the
    nearest one: ``bus.inertia[0]`` -> inertia_kg_m2."""
    import difflib

    numeric = sorted(fields - _TEXT_FIELDS)
    if fld not in numeric:
        near = difflib.get_close_matches(fld, numeric, n=1, cutoff=0.5) or [
            f for f in numeric if f.startswith(fld)][:1]
        hint = f"did you mean {near[0]}? " if near else ""
        raise ModelError("parameter", name, f"{where} has no numeric field {fld!r}; {hint}"
                         f"fields: {', '.join(numeric)}")


def _set(doc: dict, name: str, value: float) -> None:
    """Set the model-file field ``name`` in the TOML document ``doc`` (in place)."""
    match = _PATH.match(name)
    if match is None:
        raise ModelError("parameter", name, _PATH_RULE)
    head, hidx, fld, idx = match["head"], match["hidx"], match["field"], match["idx"]
    names = [b["name"] for b in doc["body"]]
    if head == "body" and hidx is not None and "body" not in names:
        j = int(hidx)
        if not 0 <= j < len(names):
            raise ModelError("parameter", name, f"body index must be 0..{len(names) - 1}")
        head, hidx = names[j], None
    if head in _hinge_labels(doc) and hidx is None and head not in names:
        head, hidx = "hinge", str(_hinge_labels(doc).index(head))
    if head == "orbit" and hidx is None:
        from .model import ORBIT_KINDS

        _check_field(name, "[orbit]", fld, model_file._ORBIT)
        if fld in ORBIT_KINDS:  # one size field: the new one replaces the file's
            for k in [k for k in doc["orbit"] if k in ORBIT_KINDS]:
                del doc["orbit"][k]
        doc["orbit"][fld] = float(value)
        return
    if head == "hinge" and hidx is not None:
        hinges = doc.setdefault("hinge", [{} for _ in names[1:]])
        j = int(hidx)
        if not 0 <= j < len(hinges):
            raise ModelError("parameter", name, f"hinge index must be 0..{len(hinges) - 1} "
                             "(counted from 0: hinge[0] joins B0 and B1; or name the hinge by "
                             f"its bodies, {_hinge_labels(doc)[0] if hinges else 'B0-B1'})")
        table = hinges[j]
        _check_field(name, f"hinge {name.split('.')[0]}", fld, model_file._HINGE)
    elif head == "initial" and hidx is None:
        _check_field(name, "[initial]", fld, model_file._INITIAL)
        table = doc.setdefault("initial", {})
        n = len(doc["body"])
        if fld == "phi_deg" and "phi_rad" in table:
            table["phi_deg"] = [math.degrees(x) for x in table.pop("phi_rad")]
        table.setdefault("phi_deg", [0.0] * n)
        table.setdefault("dphi_dtheta", [0.0] * n)
        table.setdefault("angles", "relative")
    else:
        if head not in names or hidx is not None:
            raise ModelError("parameter", name, f"no body or hinge {head!r}; bodies: "
                             f"{', '.join(names)}; hinges: {', '.join(_hinge_labels(doc))}")
        table = doc["body"][names.index(head)]
        _check_field(name, f"body {head}", fld, model_file._BODY)
    if idx is None:
        table[fld] = float(value)
        return
    current = table.get(fld, [0.0, 0.0, 0.0])
    if not isinstance(current, list) or int(idx) >= len(current):
        raise ModelError("parameter", name, f"{fld} has no element {idx}")
    current = list(current)
    current[int(idx)] = float(value)
    table[fld] = current

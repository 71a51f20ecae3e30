"""Quantities with units as the command line writes them: angles (SI out, ModelError on junk).

One syntax for angles everywhere on the command line (``simulate --phi``, ``maneuver --to`` and
``--from``): every value carries its unit, ``20deg`` or ``0.35rad``; a list is either one value
per body in order (``2.5deg,2.5deg,0deg``) or ``NAME=VALUE`` pairs, where NAME is ``phi<k>``
(k counted from 0, the paper's phi_k of body B_k) or a body name (``phi0=20deg,B2=-30deg``).
Light on purpose: the CLI imports it at start-up.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

from .errors import ModelError

NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
ANGLE_UNITS = {"deg": math.pi / 180.0, "rad": 1.0}
#: Largest angle accepted on the command line, degrees (100 turns): beyond it sines and
#: cosines lose their digits and no maneuver or initial state means it.
MAX_ANGLE_DEG = 36000.0


def checked_angle(field: str, text: str, rad: float) -> float:
    """``rad`` if finite and within +-:data:`MAX_ANGLE_DEG`, else ModelError naming ``field``
    and the text as given."""
    if not (math.isfinite(rad) and abs(rad) <= math.radians(MAX_ANGLE_DEG)):
        raise ModelError(field, text, f"must be a finite angle within +-{MAX_ANGLE_DEG:g} deg "
                                      "(100 turns)")
    return rad


def parse_angle(field: str, text: str) -> float:
    """``"20deg"`` or ``"0.3rad"`` -> rad. A unit is required (degrees and radians both occur).

    Parameters
    ----------
    field : str
        The flag or field, for the error message.
    text : str

    Returns
    -------
    float
        The angle in rad.
    """
    m = re.fullmatch(rf"\s*({NUMBER})\s*(deg|rad)\s*", text)
    if not m:
        raise ModelError(field, text, "must be a number with a unit, e.g. 20deg or 0.35rad")
    return checked_angle(field, text, float(m.group(1)) * ANGLE_UNITS[m.group(2)])


def parse_angles(field: str, text: str, body_names: Sequence[str]) -> dict[int, float]:
    """An angle list, one per body in order or ``NAME=VALUE`` pairs -> {body index: rad}.

    Parameters
    ----------
    field : str
        The flag, for error messages.
    text : str
        ``"2.5deg,2.5deg,0deg"`` (every body) or ``"phi0=20deg,B1=-30deg"`` (some bodies).
    body_names : sequence of str

    Returns
    -------
    dict
        Body index (0 for B0) -> angle in rad; only the bodies given.
    """
    n = len(body_names)
    items = [item.strip() for item in text.split(",") if item.strip()]
    if not items:
        raise ModelError(field, text, "expected angles, e.g. 2.5deg,0deg or phi0=20deg")
    keyed = ["=" in item for item in items]
    if not any(keyed):
        if len(items) != n:
            raise ModelError(field, text, f"need one angle per body ({n}), or NAME=VALUE "
                             f"pairs such as phi0=20deg")
        return {k: parse_angle(f"{field}[{k}]", item) for k, item in enumerate(items)}
    if not all(keyed):
        raise ModelError(field, text, "give every angle as NAME=VALUE, or none (one per body)")
    out: dict[int, float] = {}
    for item in items:
        key, value = (s.strip() for s in item.split("=", 1))
        if key in body_names:
            k = list(body_names).index(key)
        elif re.fullmatch(r"phi\d+", key) and int(key[3:]) < n:
            k = int(key[3:])
        else:
            raise ModelError(f"{field}.{key}", value,
                             f"unknown angle; use phi0..phi{n - 1} or a body name "
                             f"({', '.join(body_names)})")
        out[k] = parse_angle(f"{field}.{key}", value)
    return out

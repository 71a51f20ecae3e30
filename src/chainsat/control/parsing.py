"""Command-line quantities with units: angles, durations, torques (SI out, ModelError on junk)."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

from ..errors import ModelError
from ..units import NUMBER as _NUM
from ..units import checked_angle, parse_angle
from ..units import parse_angles as parse_angle_map  # one angle syntax for every command

__all__ = ["parse_angle", "parse_angle_map", "parse_body_torques", "parse_duration",
           "parse_torque", "parse_torque_limits"]

_TIME_UNITS = {"s": 1.0, "min": 60.0, "h": 3600.0}
#: Longest maneuver or slew, orbits (the transcriptions resolve a few orbits at most; beyond
#: this the times overflow the optimizer's scaling).
MAX_DURATION_ORBITS = 1000.0


def parse_duration(field: str, text: str, period: float | None) -> float:
    """``"0.25orbit"``, ``"600s"``, ``"10min"``, ``"1.5h"`` -> s (orbit = the orbital period).

    With ``period=None`` only the syntax and the sign are checked (an ``orbit`` counts 1 s),
    as the command line does before the model is read.
    """
    m = re.fullmatch(rf"\s*({_NUM})\s*(orbits?|s|min|h)\s*", text)
    if not m:
        raise ModelError(field, text, "must be a time with a unit: 0.25orbit, 600s, 10min, 1h")
    value = float(m.group(1))
    unit = m.group(2)
    seconds = value * ((period or 1.0) if unit.startswith("orbit") else _TIME_UNITS[unit])
    if not (math.isfinite(seconds) and seconds > 0):
        raise ModelError(field, text, "must be a finite time > 0")
    if period is not None and seconds > MAX_DURATION_ORBITS * period:
        raise ModelError(field, text, f"must be at most {MAX_DURATION_ORBITS:g} orbits "
                                      f"({MAX_DURATION_ORBITS * period:.4g} s)")
    return seconds


def _pairs(field: str, text: str) -> list[tuple[str, str]]:
    out = []
    for item in text.split(","):
        item = item.strip()
        if not item:
            continue
        if "=" not in item:
            raise ModelError(field, item, "expected NAME=VALUE (comma-separated)")
        key, value = item.split("=", 1)
        out.append((key.strip(), value.strip()))
    if not out:
        raise ModelError(field, text, "expected NAME=VALUE (comma-separated)")
    return out


def parse_torque(field: str, text: str) -> float:
    """``"0.01"`` or ``"0.01Nm"`` -> N m."""
    m = re.fullmatch(rf"\s*({_NUM})\s*(N\s*m|Nm)?\s*", text)
    if not m:
        raise ModelError(field, text, "must be a torque in N m, e.g. 0.01 or 0.01Nm")
    value = float(m.group(1))
    if not math.isfinite(value):
        raise ModelError(field, text, "must be a finite torque in N m")
    return value


def parse_body_torques(field: str, text: str, body_names: Sequence[str]) -> list[float]:
    """``"B0=0.01,B2=-0.002"`` -> external torque per body (N m), zero elsewhere."""
    out = [0.0] * len(body_names)
    for key, value in _pairs(field, text):
        if key not in body_names:
            raise ModelError(f"{field}.{key}", value,
                             f"unknown body; use one of {', '.join(body_names)}")
        out[list(body_names).index(key)] = parse_torque(f"{field}.{key}", value)
    return out


def parse_torque_limits(field: str, text: str, actuator_names: Sequence[str],
                        short: dict[str, int]) -> list[float]:
    """One limit for all actuators (``"0.02"``) or per actuator (``"B0=0.02,H1=0.005"``).

    ``short`` maps accepted names (full input names, ``B0``, ``H1``, ``B0-B1``) to positions in
    ``actuator_names``; actuators without an entry get no limit (inf).
    """
    if "=" not in text:
        value = parse_torque(field, text)
        if not value > 0:
            raise ModelError(field, text, "must be > 0 N m")
        return [value] * len(actuator_names)
    out = [math.inf] * len(actuator_names)
    for key, value in _pairs(field, text):
        if key not in short:
            raise ModelError(f"{field}.{key}", value,
                             f"not one of the chosen actuators ({', '.join(actuator_names)})")
        v = parse_torque(f"{field}.{key}", value)
        if not v > 0:
            raise ModelError(f"{field}.{key}", value, "must be > 0 N m")
        out[short[key]] = v
    return out


_EULER_PARTS = ("pitch", "roll", "yaw")


def is_spatial_target(text: str | None) -> bool:
    """Whether an angle list names three-dimensional coordinates (``B0.roll=...``)."""
    return bool(text) and any("." in item.split("=", 1)[0] for item in text.split(","))


def parse_spatial_target(field: str, text: str) -> dict[str, object]:
    """Three-dimensional targets for :func:`chainsat.control.maneuver.spatial_coordinates`.

    ``"B0.roll=30deg,B0.yaw_deg=-10,gimbal.q1=0.2rad,B0.quaternion=0.9:0.1:0.3:0.3"`` ->
    ``{"B0.roll": rad, "B0.yaw": rad, "gimbal.q1": rad, "B0.quaternion": [w, x, y, z]}``.
    Angles need a unit, in the value (``30deg``) or in the name (``roll_deg=30``); a
    quaternion is four numbers separated by colons, scalar first. Planar names (``phi0``,
    a body name) keep their meaning (B0's pitch, a revolute hinge's angle).
    """
    out: dict[str, object] = {}
    for key, value in _pairs(field, text):
        name, dot, part = key.partition(".")
        unit = None
        for suffix in ("_deg", "_rad"):
            if part.endswith(suffix):
                part, unit = part[: -len(suffix)], suffix[1:]
        if part in ("quaternion", "quat"):
            items = value.split(":")
            try:
                q = [float(x) for x in items]
            except ValueError:
                q = []
            if len(q) != 4 or not all(math.isfinite(x) for x in q):
                raise ModelError(f"{field}.{key}", value,
                                 "must be four numbers w:x:y:z, e.g. 0.9659:0:0.2588:0")
            out[f"{name}.quaternion"] = q
            continue
        if unit is not None:
            m = re.fullmatch(rf"\s*({_NUM})\s*", value)
            if not m:
                raise ModelError(f"{field}.{key}", value, f"must be a number (in {unit})")
            angle = checked_angle(f"{field}.{key}", value, float(m.group(1))
                                  * (math.pi / 180.0 if unit == "deg" else 1.0))
        else:
            angle = parse_angle(f"{field}.{key}", value)
        out[f"{name}{dot}{part}"] = angle
    return out

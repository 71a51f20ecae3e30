"""Value checks for command-line flags (argparse ``type=`` callables): one-line messages.

A bad value raises :class:`BadValue`; the command-line parser reports it like any other bad
input, ``chainsat: error: --orbits = '-1': must be > 0 orbits`` (exit status 2).

Every numeric flag of every command takes one of these types, so that each is range-checked
when the command line is read, before a model is loaded: the upper ends keep a typo (``1e308``,
``100000000``) from overflowing or exhausting memory deep inside a computation.
"""

from __future__ import annotations

import argparse
import math
import re

from ..errors import one_line

#: Largest seed accepted (NumPy takes any non-negative int; NetCDF stores 64-bit integers).
MAX_SEED = 2**63 - 1
#: Longest run in orbits (at one sample per orbit already 1e6 samples per body).
MAX_ORBITS = 1e6
#: Most output samples per orbit.
MAX_SAMPLES_PER_ORBIT = 10**6
#: Most collocation (optimizer) intervals of a maneuver or an estimate.
MAX_INTERVALS = 10_000
#: Most local worker processes.
MAX_WORKERS = 1024
#: Largest count flag otherwise (modes listed, spectral lines).
MAX_COUNT = 10**6


class BadValue(argparse.ArgumentTypeError):
    """A flag value that breaks its rule; ``chainsat.cli`` names the flag in front of it."""

    def __init__(self, text: str, rule: str) -> None:
        self.text = text
        self.rule = rule
        super().__init__(one_line(f"{text!r}: {rule}"))


def _fail(text: str, rule: str) -> BadValue:
    return BadValue(text, rule)


def floats(text: str) -> list[float]:
    """Comma-separated finite numbers, ``1,2.5,-3``; no empty items, no spaces inside a number."""
    items = text.split(",")
    if text.strip() == "":
        raise _fail(text, "expected comma-separated numbers")
    values = []
    for k, item in enumerate(items):
        part = item.strip()
        if part == "":
            raise _fail(text, f"item {k + 1} is empty (expected comma-separated numbers)")
        try:
            values.append(float(part))
        except ValueError:
            raise _fail(text, f"item {k + 1} ({part!r}) is not a number (separate the values "
                              "with commas)") from None
        if not math.isfinite(values[-1]):
            raise _fail(text, f"item {k + 1} is not finite")
    return values


def positive_float(text: str) -> float:
    """A finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise _fail(text, "expected a number") from None
    if not (math.isfinite(value) and value > 0.0):
        raise _fail(text, "must be a finite number > 0")
    return value


def orbits(text: str) -> float:
    """A duration in orbits: a finite number > 0, bare or followed by ``orbit(s)``."""
    try:
        value = float(re.sub(r"\s*orbits?\s*$", "", text))
    except ValueError:
        raise _fail(text, "expected a number of orbits (10 or 10orbits)") from None
    if not (math.isfinite(value) and value > 0.0):
        raise _fail(text, "must be > 0 orbits (a finite number)")
    if value > MAX_ORBITS:
        raise _fail(text, f"must be at most {MAX_ORBITS:g} orbits")
    return value


def nonnegative_float(text: str) -> float:
    """A finite number >= 0."""
    try:
        value = float(text)
    except ValueError:
        raise _fail(text, "expected a number") from None
    if not (math.isfinite(value) and value >= 0.0):
        raise _fail(text, "must be a finite number >= 0")
    return value


#: Largest motor copper-loss coefficient R/k_t^2, W/(N m)^2 (a kilowatt per milli-newton metre
#: squared is already no motor).
MAX_LOSS_COEFFICIENT = 1e9


def loss_coefficient(text: str) -> float:
    """A copper-loss coefficient, W/(N m)^2: finite, 0 to :data:`MAX_LOSS_COEFFICIENT`."""
    value = nonnegative_float(text)
    if value > MAX_LOSS_COEFFICIENT:
        raise _fail(text, f"must be at most {MAX_LOSS_COEFFICIENT:g} W/(N m)^2")
    return value


def absolute_tolerance(text: str) -> float:
    """An absolute solver tolerance (rad, rad per radian of orbit): finite, > 0 and <= 1."""
    value = positive_float(text)
    if value > 1.0:
        raise _fail(text, "must be <= 1 (an absolute tolerance in rad)")
    return value


def duration(text: str) -> str:
    """A time with a unit (``0.25orbit``, ``600s``, ``10min``, ``1h``), finite and > 0; kept
    as text (an orbit's length is known once the model is read, where the upper end is
    checked)."""
    from ..control.parsing import parse_duration

    try:
        parse_duration("duration", text, None)
    except ValueError as err:
        raise _fail(text, getattr(err, "rule", str(err))) from None
    return text


def eccentricity(text: str) -> float:
    """An orbit eccentricity, 0 <= e < 1 (a closed orbit)."""
    try:
        value = float(text)
    except ValueError:
        raise _fail(text, "expected a number") from None
    if not 0.0 <= value < 1.0:  # also refuses nan and inf
        raise _fail(text, "must be in [0, 1) (a closed orbit; 0 is circular)")
    return value


def tolerance(text: str) -> float:
    """A solver tolerance: finite, > 0 and < 1."""
    value = positive_float(text)
    if value >= 1.0:
        raise _fail(text, "must be < 1 (a relative tolerance)")
    return value


def _integer(text: str, lo: int, hi: int | None) -> int:
    try:
        value = int(text)
    except ValueError:
        raise _fail(text, "expected an integer") from None
    if value < lo:
        raise _fail(text, f"must be >= {lo}")
    if hi is not None and value > hi:
        raise _fail(text, f"must be at most {hi}")
    return value


def positive_int(text: str) -> int:
    """An integer >= 1 (and at most :data:`MAX_COUNT`)."""
    return _integer(text, 1, MAX_COUNT)


def samples_per_orbit(text: str) -> int:
    """Output samples per orbit, 1 to :data:`MAX_SAMPLES_PER_ORBIT`."""
    return _integer(text, 1, MAX_SAMPLES_PER_ORBIT)


def intervals(text: str) -> int:
    """Collocation intervals, 2 to :data:`MAX_INTERVALS`."""
    return _integer(text, 2, MAX_INTERVALS)


def workers(text: str) -> int:
    """Local worker processes, 1 to :data:`MAX_WORKERS`."""
    return _integer(text, 1, MAX_WORKERS)


def count(text: str) -> int:
    """A count >= 0 (at most :data:`MAX_COUNT`)."""
    return _integer(text, 0, MAX_COUNT)


def nonnegative_int(text: str) -> int:
    """An integer >= 0."""
    return _integer(text, 0, None)


def sweep_samples(text: str) -> int:
    """Monte Carlo samples, 0 to :data:`chainsat.sweep.MAX_SWEEP_SAMPLES`."""
    from ..sweep import MAX_SWEEP_SAMPLES

    return _integer(text, 0, MAX_SWEEP_SAMPLES)


def seed(text: str) -> int:
    """A random seed, 0 <= seed <= 2**63 - 1."""
    value = nonnegative_int(text)
    if value > MAX_SEED:
        raise _fail(text, f"must be <= {MAX_SEED} (2**63 - 1)")
    return value

"""Errors and warnings raised by chainsat.

Every error names the field, the offending value and the rule it breaks, in one line, so that
the CLI can print it verbatim. Warnings say what follows physically from doubtful input.
"""

from __future__ import annotations

import reprlib
import sys
import warnings
from typing import Any

NO_VALUE = object()  # for errors about a field that is absent or has no single value

#: Longest quoted value in a message, characters; longer ones are shortened with "...".
MAX_VALUE_CHARS = 120

_repr = reprlib.Repr()
_repr.maxlist = _repr.maxtuple = _repr.maxdict = _repr.maxset = 6
_repr.maxstring = _repr.maxother = MAX_VALUE_CHARS
_repr.maxlevel = 3


def one_line(text: str) -> str:
    """``text`` with line breaks and other control characters escaped (``\\n``, ``\\x00``)."""
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in text)


def shorten(value: Any) -> Any:
    """A stand-in for ``value`` whose repr is at most about :data:`MAX_VALUE_CHARS` long.

    Short values are returned unchanged; long lists, arrays and strings become a
    :class:`Shortened` that prints the first items, ``...`` and the length.
    """
    if isinstance(value, Shortened):
        return value
    try:
        value = _plain(value)
        text = repr(value)
    except Exception:  # a value whose repr fails is still named by its type
        return Shortened(f"<{type(value).__name__}>")
    if len(text) <= MAX_VALUE_CHARS:
        return value
    short = _repr.repr(value)
    if len(short) > MAX_VALUE_CHARS:
        short = short[:MAX_VALUE_CHARS - 3] + "..."
    size = f" ({len(value)} items)" if isinstance(value, list | tuple | dict) else (
        f" ({len(value)} characters)" if isinstance(value, str | bytes) else "")
    return Shortened(short + size)


def _plain(value: Any) -> Any:
    """NumPy arrays and scalars as Python lists and numbers (``nan``, not ``np.float64(nan)``),
    also inside lists and tuples."""
    if hasattr(value, "tolist") and type(value).__module__ == "numpy":
        return value.tolist()
    if isinstance(value, list | tuple) and len(value) <= 10_000:
        items = [_plain(v) for v in value]
        return items if isinstance(value, list) else tuple(items)
    return value


class Shortened:
    """A value shown shortened in a message (its repr is the shortened text)."""

    def __init__(self, text: str) -> None:
        self.text = text

    def __repr__(self) -> str:
        return self.text


class ModelError(ValueError):
    """Invalid model input: one line naming the source, the field, the value and the rule.

    Pass ``value=NO_VALUE`` for a missing field or a file-level problem: the line then reads
    ``source: field: rule``.
    """

    def __init__(self, field: str, value: Any, rule: str, source: str | None = None) -> None:
        self.field = field
        self.value = value
        self.rule = rule
        self.source = source
        super().__init__(self._line())

    def _line(self) -> str:
        where = f"{self.source}: " if self.source else ""
        if self.value is NO_VALUE:
            return one_line(f"{where}{self.field}: {self.rule}")
        return one_line(f"{where}{self.field} = {shorten(self.value)!r}: {self.rule}")

    def with_source(self, source: str) -> ModelError:
        """Return the same error located in ``source`` (a file name)."""
        return ModelError(self.field, self.value, self.rule, source)


class ChainsatWarning(UserWarning):
    """Base class of chainsat's physical-plausibility warnings."""


class NonPhysicalInertiaWarning(ChainsatWarning):
    """Principal moments violate the triangle inequality (no real rigid body has them)."""


class UnstableConfigurationWarning(ChainsatWarning):
    """The gravity-gradient stiffness matrix is not positive definite."""


class NonEquilibriumWarning(ChainsatWarning):
    """phi = 0 is not an equilibrium (mass centres off the local vertical)."""


class NonPlanarWarning(ChainsatWarning):
    """Input that couples the pitch plane to roll/yaw, which the planar model ignores."""


class CompilationCacheWarning(UserWarning):
    """No writable directory for numba's on-disk cache: kernels compile in every process."""


class MissingExtraError(ImportError):
    """An optional dependency that a feature needs is not installed; names the extra."""

    def __init__(self, module: str, extra: str, feature: str) -> None:
        self.module = module
        self.extra = extra
        self.feature = feature
        super().__init__(f"{feature} needs the optional dependency {module!r}: "
                         f"pip install 'chainsat[{extra}]'", name=module)


def require(module: str, extra: str, feature: str) -> Any:
    """Import an optional dependency, or raise :class:`MissingExtraError` naming its extra.

    Parameters
    ----------
    module : str
        Module to import, e.g. ``"casadi"``.
    extra : str
        The chainsat extra that installs it, e.g. ``"control"``.
    feature : str
        What needs it, for the message (``"chainsat maneuver"``).

    Returns
    -------
    module
        The imported module.
    """
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as err:
        raise MissingExtraError(module, extra, feature) from err


class OptionalModule:
    """A module imported on first attribute access, through :func:`require`.

    Lets a module use an optional dependency at top level (``ca = OptionalModule("casadi",
    "control", "optimal maneuvers")``) while importing it stays cheap and possible without it.
    """

    def __init__(self, module: str, extra: str, feature: str) -> None:
        self._spec = (module, extra, feature)
        self._module: Any = None

    def is_available(self) -> bool:
        """Whether the module can be imported (imports it if so)."""
        try:
            self._load()
        except MissingExtraError:
            return False
        return True

    def _load(self) -> Any:
        if self._module is None:
            self._module = require(*self._spec)
        return self._module

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(self._load(), name)


def warn(message: str, category: type[Warning]) -> None:
    """Issue a warning attributed to the first caller outside chainsat.

    The user then sees the line of their own code, and the standard filters (``-W``,
    ``PYTHONWARNINGS``, :func:`warnings.filterwarnings`) treat a warning raised from deep
    inside chainsat like one raised at that line (once per line by default).

    Parameters
    ----------
    message : str
        One or two lines: what is doubtful, which bodies, what follows.
    category : type of Warning
        Usually a :class:`ChainsatWarning` subclass.
    """
    frame = sys._getframe(1)
    level = 2  # stacklevel of the caller of this function
    while frame is not None and _ours(frame.f_globals.get("__name__", "")):
        frame = frame.f_back  # dataclass-made __init__ counts as ours: it has our globals
        level += 1
    warnings.warn(message, category, stacklevel=level)


def name_bodies(names: list[str]) -> str:
    """Name bodies in a message: 'body B0', 'bodies B0, B1, B2', or the first six and a count.

    Parameters
    ----------
    names : list of str
        Body names, at least one.

    Returns
    -------
    str
    """
    if len(names) == 1:
        return f"body {names[0]}"
    shown = ", ".join(names[:6])
    return f"bodies {shown}" + (f" and {len(names) - 6} more" if len(names) > 6 else "")


def _ours(module: str) -> bool:
    return module == "chainsat" or module.startswith("chainsat.")


def available_memory() -> float:
    """Memory a computation may use, bytes: the physical memory, or the address-space limit
    of this process (``ulimit -v``, ``RLIMIT_AS``) if lower; inf where neither is known."""
    import os

    limits = []
    try:
        limits.append(float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")))
    except (ValueError, OSError, AttributeError):
        pass
    try:
        import resource

        soft = resource.getrlimit(resource.RLIMIT_AS)[0]
        if soft != resource.RLIM_INFINITY:
            limits.append(float(soft))
    except (ImportError, ValueError, OSError):
        pass
    return min(limits, default=float("inf"))


def check_memory(need: float, field: str, value: Any, what: str) -> None:
    """Refuse, before allocating, a computation that needs ``need`` bytes when less is
    available: one ModelError naming ``field``, ``value`` and both sizes.

    Parameters
    ----------
    need : float
        Estimated peak bytes.
    field, value : the input that sets the size (``"body"``, ``"20000 bodies"``).
    what : str
        What would be built, for the message ("the dense N x N coefficients ...").
    """
    have = available_memory()
    if need > have:
        raise ModelError(field, value, f"{what} would need ~{need / 1e9:.3g} GB, more than the "
                                       f"{have / 1e9:.3g} GB of memory available")


class SimulationError(RuntimeError):
    """An integration that could not go on; carries the partial result."""

    def __init__(self, message: str, partial: Any = None) -> None:
        super().__init__(message)
        self.partial = partial

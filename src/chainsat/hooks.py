"""What the upper floors lend the objects below them: one name, one function.

A :class:`~chainsat.model.Spacecraft` draws itself (``sc.view()``, ``_repr_html_``), a linear
model has its modes (``lin.modes()``), a result opens its report; the code for each lives on a
higher floor (:mod:`chainsat.view`, :mod:`chainsat.modal`, :mod:`chainsat.control`), which a
lower module may not import (``docs/architecture.md``). Such a method calls :func:`call` with a
name; the upper floor provides the function for that name with :func:`provide`. The package root
provides all of them (:mod:`chainsat._providers`) when it is imported, which happens before any
of its modules runs, so the methods work after a plain ``import chainsat``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

_PROVIDED: dict[str, Callable[..., Any]] = {}


def provide(name: str, function: Callable[..., Any]) -> None:
    """Make ``function`` the one that :func:`call` runs for ``name`` (replacing any before)."""
    _PROVIDED[name] = function


def call(name: str, *args: Any, **kwargs: Any) -> Any:
    """Run the function provided for ``name`` with these arguments and return its result.

    Raises
    ------
    LookupError
        If nothing provides ``name`` (the package root was not imported).
    """
    try:
        function = _PROVIDED[name]
    except KeyError:
        raise LookupError(f"nothing provides {name!r}: import chainsat first") from None
    return function(*args, **kwargs)

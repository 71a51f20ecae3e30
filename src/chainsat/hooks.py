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


def callable_module(module_name: str, function: Callable[..., Any]) -> None:
    """Make the module ``module_name`` answer a call with ``function``.

    ``chainsat.sweep``, ``chainsat.floquet`` and ``chainsat.disturbances`` are modules and, as
    documented, functions: once a submodule is imported Python sets the package's attribute of
    that name to the module, so the module itself must run the function when called, while
    ``chainsat.sweep.plot`` and ``from chainsat.floquet import ...`` keep working.
    """
    import sys
    import types

    class _CallableModule(types.ModuleType):
        __doc__ = function.__doc__

        def __call__(self, *args: Any, **kwargs: Any) -> Any:
            return function(*args, **kwargs)

    sys.modules[module_name].__class__ = _CallableModule

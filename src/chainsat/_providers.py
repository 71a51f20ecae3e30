"""The upper floors' functions lent to the objects below them (see :mod:`chainsat.hooks`).

Each function imports its module only when called, so importing this (the package root does)
costs nothing at start-up.
"""

from __future__ import annotations

from typing import Any

from .hooks import provide


def _to_html(*args: Any, **kwargs: Any) -> str:
    from .view import to_html

    return to_html(*args, **kwargs)


def _view(*args: Any, **kwargs: Any):
    from .view import view

    return view(*args, **kwargs)


def _maneuver_html(*args: Any, **kwargs: Any) -> str:
    from .view import maneuver_html

    return maneuver_html(*args, **kwargs)


def _open_report(*args: Any, **kwargs: Any):
    from .view import open_report

    return open_report(*args, **kwargs)


def _modes(*args: Any, **kwargs: Any):
    from .modal import modes

    return modes(*args, **kwargs)


def _to_statespace(*args: Any, **kwargs: Any):
    from .control.statespace import to_statespace

    return to_statespace(*args, **kwargs)


for _name, _function in (("to_html", _to_html), ("view", _view),
                         ("maneuver_html", _maneuver_html), ("open_report", _open_report),
                         ("modes", _modes), ("to_statespace", _to_statespace)):
    provide(_name, _function)

"""Example models shipped with chainsat, by name (``table1``, ``two_body_sec7``).

``chainsat example --list`` lists them, ``chainsat example table1 > table1.toml`` copies one,
and every command that reads a model file also accepts a bundled name where no such file
exists (``chainsat modes table1``). In Python: ``chainsat.load(chainsat.examples.path("table1"))``.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

_DIR = Path(__file__).parent


def names() -> list[str]:
    """Names of the bundled example models, sorted.

    Returns
    -------
    list of str
    """
    return sorted(p.stem for p in _DIR.glob("*.toml"))


def path(name: str) -> Path:
    """The file of a bundled example model.

    Parameters
    ----------
    name : str
        A name from :func:`names`, with or without ``.toml``.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    KeyError
        If no example has that name; the message lists the names.
    """
    stem = name[:-5] if name.endswith(".toml") else name
    if stem not in names():
        from ..errors import shorten

        raise KeyError(f"no bundled example {shorten(name)!r}; examples: {', '.join(names())}")
    return _DIR / f"{stem}.toml"


def summary(name: str) -> str:
    """The first sentence of an example's leading comment, on one line.

    Parameters
    ----------
    name : str
        A name from :func:`names`.

    Returns
    -------
    str
        Whole words up to the first full stop that ends a sentence (not the one of an
        abbreviation such as ``Sec.`` or ``Eq.``); the whole first paragraph if none does.
    """
    lines = []
    for line in path(name).read_text(encoding="utf-8").splitlines():
        if not line.startswith("#") or not line.strip("# "):
            break
        lines.append(line.lstrip("#").strip())
    text = " ".join(lines)
    end = re.search(r"(?<!\bSec)(?<!\bEq)(?<!\bFig)(?<!\be\.g)(?<!\bi\.e)\.(?:\s|$)", text)
    return text[:end.start() + 1] if end else text


def resolve(model: str) -> str:
    """``model`` itself if it names an existing path, else the bundled example of that name.

    Parameters
    ----------
    model : str
        A path given on the command line.

    Returns
    -------
    str
        A path to read; unchanged when neither a file nor an example matches (the reader then
        reports the missing file).
    """
    if os.path.exists(model) or os.sep in model:
        return model
    try:
        return str(path(model))
    except KeyError:
        return model

"""Short text and notebook (HTML) views of chainsat's objects: the key numbers, not arrays.

Each result's ``__repr__`` is one line of its key numbers and its ``_repr_html_`` a small
table, the verdict and (where there is something to see) a small inline PNG plot. Built with
the standard library and matplotlib's Agg canvas (no pyplot state, no display needed).
"""

from __future__ import annotations

import base64
import html
import io
import math
from collections.abc import Callable, Sequence
from typing import Any


def number(x: Any, spec: str = ".4g") -> str:
    """``format(x, spec)``, or an em dash for NaN/None (a divergent mode has no frequency);
    a value that rounds to zero prints without a sign."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "\u2014"
    try:
        if math.isnan(float(x)):
            return "\u2014"
    except (TypeError, ValueError):
        return html.escape(str(x))
    text = format(x, spec)
    if text.startswith("-") and not any(c in "123456789" for c in text.split("e")[0]):
        return text[1:]  # round-off below the shown digits: 0.0000, not -0.0000
    return text


def table(header: Sequence[str], rows: Sequence[Sequence[Any]], caption: str = "") -> str:
    """An HTML table; cells are escaped text (numbers already formatted)."""
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>"
                   for row in rows)
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    return (f'<table style="border-collapse:collapse;font-size:90%">{cap}'
            f"<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")


def figure(draw: Callable[[Any], None], size: tuple[float, float] = (4.5, 2.2)) -> str:
    """``draw(ax)`` on a small Agg figure, as an inline ``<img>``; empty if drawing fails."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=size, layout="constrained")
        FigureCanvasAgg(fig)
        draw(fig.add_subplot())
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=80)
    except Exception:  # a picture is a nicety: the table and verdict still show
        return ""
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return f'<img src="data:image/png;base64,{data}" alt="plot"/>'


def block(title: str, *parts: str) -> str:
    """A titled ``<div>`` of the given HTML parts (empty parts dropped)."""
    inner = "".join(f"<div>{p}</div>" for p in parts if p)
    return f"<div><strong>{html.escape(title)}</strong>{inner}</div>"


def text(line: str) -> str:
    """Escaped text as an HTML paragraph."""
    return f'<p style="margin:0.3em 0">{html.escape(line)}</p>'

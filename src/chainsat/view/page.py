"""Assemble the sections into one self-contained HTML page (Plotly's script inlined).

Plotly's script (4.8 MB) and the frames are inlined gzip-compressed and base64-encoded, and
unpacked by the browser's own ``DecompressionStream`` (Chrome 80, Firefox 113, Safari 16.4 and
later): the page stays a few MB and still needs nothing from the network.
"""

from __future__ import annotations

import base64
import gzip
import html
import os
from importlib import resources
from pathlib import Path

from ..errors import ModelError
from ..io.atomic import atomic_write_bytes, resolve_target
from .sections import Section

EXTRA_MESSAGE = ("the HTML report needs Plotly: pip install 'chainsat[view]' (the 'view' "
                 "extra)")


def require_plotly() -> None:
    """Raise ImportError with a one-line message naming the extra if Plotly is missing."""
    try:
        import plotly  # noqa: F401
    except ImportError:
        raise ImportError(EXTRA_MESSAGE) from None


def _static(name: str) -> str:
    return resources.files(__package__).joinpath("static", name).read_text(encoding="utf-8")


def build_page(title: str, sections: list[Section]) -> str:
    """The whole page as a string: every script inlined, no network access.

    Parameters
    ----------
    title : str
        Page title.
    sections : list of Section
        From :mod:`chainsat.view.sections`, in page order.
    """
    require_plotly()
    from plotly.io.json import to_json_plotly
    from plotly.offline import get_plotlyjs

    data = {s.key: {"kind": s.kind, **s.payload} for s in sections if s.payload}
    nav = " · ".join(f'<a href="#{s.key}">{html.escape(s.key)}</a>' for s in sections)
    body = "\n".join(s.html for s in sections)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{html.escape(title)}</title>
<style>{_static("report.css")}</style>
</head><body>
<header><h1>{html.escape(title)}</h1><nav>{nav}</nav>
<p id="chainsat-status" class="note">unpacking the page…</p></header>
{body}
<script type="application/gzip;base64" id="chainsat-plotly">{packed(get_plotlyjs())}</script>
<script type="application/gzip;base64" id="chainsat-data">{packed(to_json_plotly(data))}</script>
<script>{_static("report.js")}</script>
</body></html>
"""


def packed(text: str) -> str:
    """``text`` gzip-compressed and base64-encoded (byte-for-byte reproducible: no mtime).

    Base64 has no ``<``, so the result is safe inside a script element.
    """
    return base64.b64encode(gzip.compress(text.encode("utf-8"), 9, mtime=0)).decode("ascii")


def unpacked(page: str, element_id: str) -> str:
    """The text packed into the script element ``element_id`` of ``page`` (for checks)."""
    start = page.index(f'id="{element_id}">') + len(f'id="{element_id}">')
    end = page.index("</script>", start)
    return gzip.decompress(base64.b64decode(page[start:end])).decode("utf-8")


def check_output_path(path: str | os.PathLike, flag: str = "--out") -> Path:
    """``path`` as a Path if an HTML report may be written there, else a ModelError naming
    ``flag``.

    It must end in ``.html`` or ``.htm`` and be either absent or a regular file (never a
    directory, device or FIFO, see :func:`chainsat.io.atomic.resolve_target`); a file already
    there is replaced only when the page is complete.
    """
    p = Path(path)
    if p.suffix.lower() not in (".html", ".htm"):
        raise ModelError(flag, str(path), "must end in .html or .htm")
    resolve_target(p, flag)
    for parent in p.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ModelError(flag, str(path), f"{parent} is not a directory")
            break
    return p


def write_page(path: str | os.PathLike, page: str) -> Path:
    """Write ``page`` to ``path`` completely or not at all; returns the path."""
    p = check_output_path(path)
    atomic_write_bytes(p, page.encode("utf-8"))
    return p

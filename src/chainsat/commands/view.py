"""``chainsat view MODEL.toml [--simulate ORBITS] -o report.html``: the interactive report.

One self-contained HTML page (Plotly's script inlined, no network): the model drawn to scale
in the orbital frame with its numbers, the modes table and animated mode shapes, and, with
``--simulate``, the motion from the file's initial state animated beside its plots. Needs the
``view`` extra. Exit status 2 for bad input (nothing is computed or written).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import _types


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``view`` subcommand."""
    from ..dynamics.system import PLANAR_MODELS as MODELS

    p = sub.add_parser(
        "view", help="self-contained interactive HTML report (model, modes, motion)",
        description="Write one HTML page that opens offline: the model to scale in the "
                    "orbital frame, its modes animated and, with --simulate, its motion.")
    p.add_argument("model", help="TOML model file")
    p.add_argument("-o", "--out", required=True, metavar="REPORT.html", help="page to write")
    p.add_argument("--simulate", type=_types.orbits, metavar="ORBITS",
                   help="also simulate this many orbits from the file's initial state")
    p.add_argument("--model", "--dynamics", dest="dynamics", choices=MODELS, default="exact",
                   help="model for --simulate, as simulate --model (default exact)")
    p.add_argument("--no-modes", dest="modes", action="store_false",
                   help="leave out the modes section")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Check the output and input, compute, write the page.

    Exit status 0 written; 2 bad input or output path (before computing); 5 the page could not
    be written after computing (it is kept in a rescue file named in the message); 130/143 the
    simulation was interrupted (the page is written with the motion computed so far and says
    so at its top).
    """
    from ..io.model_file import load
    from ..io.outputs import EXIT_OUTPUT, Output, check_outputs, write_outputs
    from ..view import EXTRA_MESSAGE, check_output_path

    try:
        import plotly  # noqa: F401
    except ImportError:
        print(f"chainsat: error: {EXTRA_MESSAGE}", file=sys.stderr)
        return 2
    out = check_output_path(args.out)
    check_outputs([("--out", args.out, "text")])
    sc = load(args.model)
    sc.physical_check()
    res = None
    if args.simulate is not None:
        from ..simulation import simulate

        res = simulate(sc, args.simulate, args.dynamics, progress=False)
    interrupted = res is not None and res.status == "interrupted"
    from ..view import report_html, write_page

    page = report_html(sc, modes=args.modes, simulation=res)

    def write(path: str) -> str:
        write_page(path, page)
        return f"{Path(path).stat().st_size / 1e6:.1f} MB"

    def rescue(path: str) -> None:
        write_page(path, page)

    done, failure = write_outputs([Output("--out", str(out), "text", write)], rescue,
                                  rescue_suffix=".html")
    for path, size in done:
        print(f"wrote {path} ({size})" + (" [INCOMPLETE]" if interrupted else ""))
    if failure:
        print(f"chainsat: error: {failure}", file=sys.stderr)
        return EXIT_OUTPUT
    if interrupted:
        print("chainsat: interrupted; the page shows the motion computed until then",
              file=sys.stderr)
        return 130
    return 0

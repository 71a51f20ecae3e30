"""``chainsat view MODEL.toml [--simulate ORBITS] -o report.html``: the interactive report.

One self-contained HTML page (Plotly's script inlined, no network): the model drawn to scale
in the orbital frame with its numbers, the modes table and animated mode shapes, and, with
``--simulate``, the motion from the file's initial state animated beside its plots. Needs the
``view`` extra. Exit status 2 for bad input (nothing is computed or written).
"""

from __future__ import annotations

import argparse
import math
import sys

from ..errors import ModelError


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``view`` subcommand."""
    from ..dynamics.system import PLANAR_MODELS as MODELS

    p = sub.add_parser(
        "view", help="self-contained interactive HTML report (model, modes, motion)",
        description="Write one HTML page that opens offline: the model to scale in the "
                    "orbital frame, its modes animated and, with --simulate, its motion.")
    p.add_argument("model", help="TOML model file")
    p.add_argument("-o", "--out", required=True, metavar="REPORT.html", help="page to write")
    p.add_argument("--simulate", type=float, metavar="ORBITS",
                   help="also simulate this many orbits from the file's initial state")
    p.add_argument("--model", "--dynamics", dest="dynamics", choices=MODELS, default="exact",
                   help="model for --simulate, as simulate --model (default exact)")
    p.add_argument("--no-modes", dest="modes", action="store_false",
                   help="leave out the modes section")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Check the output and input, compute, write the page."""
    from ..io.model_file import load
    from ..view import EXTRA_MESSAGE, check_output_path

    try:
        import plotly  # noqa: F401
    except ImportError:
        print(f"chainsat: error: {EXTRA_MESSAGE}", file=sys.stderr)
        return 2
    out = check_output_path(args.out)
    if args.simulate is not None and not (math.isfinite(args.simulate) and args.simulate > 0):
        raise ModelError("--simulate", args.simulate, "must be a finite number of orbits > 0")
    sc = load(args.model)
    sc.physical_check()
    res = None
    if args.simulate is not None:
        from ..simulation import simulate

        res = simulate(sc, args.simulate, args.dynamics, progress=False)
    from ..view import write_report

    write_report(out, sc, modes=args.modes, simulation=res)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB)")
    return 0

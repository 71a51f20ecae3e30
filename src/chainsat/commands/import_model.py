"""``chainsat import ROBOT.urdf|.xml --orbit altitude_km=500 -o MODEL.toml``."""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from collections import Counter

from ..errors import ModelError
from ..model import ORBIT_KINDS, Orbit, check_name
from ._types import eccentricity


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``import`` subcommand."""
    p = sub.add_parser("import", help="write a chainsat model file from a URDF or MJCF file "
                                      "(MJCF needs the 'import' extra: MuJoCo's compiler)")
    p.add_argument("source", help="URDF or MJCF file (URDF meshes are never read)")
    p.add_argument("--orbit", required=True, metavar="KIND=VALUE",
                   help=f"the orbit, one of {', '.join(ORBIT_KINDS)}, e.g. altitude_km=500")
    p.add_argument("--eccentricity", type=eccentricity, default=0.0, metavar="E",
                   help="orbit eccentricity, 0 <= E < 1 (default 0, circular); --orbit then "
                        "gives the mean motion, period, semi-major axis or perigee altitude")
    p.add_argument("-o", "--out", required=True, metavar="MODEL.toml", help="model file to write")
    p.add_argument("--name", help="model name (default: the source file's stem)")
    p.add_argument("--lock-prismatic", action="store_true",
                   help="lock prismatic (slide) joints at zero as fixed hinges (chainsat hinges "
                        "only rotate; without this they are refused)")
    p.set_defaults(func=run)


def _orbit(text: str, e: float) -> Orbit:
    kind, sep, value = text.partition("=")
    if not sep or kind not in ORBIT_KINDS:
        raise ModelError("--orbit", text, f"must be KIND=VALUE with KIND one of "
                         f"{', '.join(ORBIT_KINDS)}")
    try:
        number = float(value)
    except ValueError:
        raise ModelError("--orbit", text, "the value must be a number") from None
    if not math.isfinite(number):
        raise ModelError("--orbit", text, "the value must be finite")
    return Orbit(kind, number, eccentricity=e)


def run(args: argparse.Namespace) -> int:
    """Read the source (URDF directly, MJCF through MuJoCo), convert, check and write the
    model file.

    Exit status 0 written; 2 bad input (the output path and the name are checked before the
    source is read, the model before it is written); 5 the file could not be written (the
    model is kept in a rescue file named in the message).
    """
    from ..io.importer import import_model
    from ..io.model_file import dumps, loads, save
    from ..io.outputs import EXIT_OUTPUT, Output, check_outputs, write_outputs

    if args.name is not None:
        check_name("--name", args.name)
    orbit = _orbit(args.orbit, args.eccentricity)
    out = args.out
    if not out.endswith(".toml"):
        raise ModelError("--out", out, "must be a .toml model file")
    if args.name is not None:
        check_name("--name", args.name)
    # not a directory, device or FIFO, and a folder a file can be created in: before parsing
    check_outputs([("--out", out, "text")])
    sc = import_model(args.source, orbit, args.name, lock_prismatic=args.lock_prismatic)
    with warnings.catch_warnings():  # the import said it; the check must not say it twice
        warnings.simplefilter("ignore")
        loads(dumps(sc), out)  # what the other commands will read back: refused before writing

    def write(path: str) -> str:
        save(sc, path)
        return "chainsat model"

    _, failure = write_outputs([Output("--out", out, "text", write)],
                               lambda path: save(sc, path), rescue_suffix=".toml")
    if failure:
        print(f"chainsat: error: {failure}", file=sys.stderr)
        return EXIT_OUTPUT
    counts = Counter(h.kind for h in sc.hinges)
    kinds = ", ".join(f"{n} {kind}" for kind, n in counts.items()) or "none"
    print(f"wrote {out} (chainsat model: {sc.n_bodies} bodies, hinges: {kinds}; total mass "
          f"{sc.total_mass:g} kg)", file=sys.stderr)
    return 0

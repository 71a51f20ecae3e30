"""``chainsat example NAME``: print a bundled example model (``--list`` for the names)."""

from __future__ import annotations

import argparse
import shutil
import sys
import textwrap

from .. import examples


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``example`` subcommand."""
    p = sub.add_parser("example", help="print a bundled example model file (--list: names)",
                       description="Print a bundled example model to standard output, e.g. "
                                   "`chainsat example table1 > table1.toml`. Every command also "
                                   "reads a bundled name directly: `chainsat modes table1`.")
    p.add_argument("name", nargs="?", help="example name (see --list)")
    p.add_argument("--list", action="store_true", help="list the bundled examples")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the list or the model text; unknown names are bad input (exit 2)."""
    if args.list or args.name is None:
        names = examples.names()
        width = max(len(name) for name in names) + 2
        columns = max(60, min(100, shutil.get_terminal_size((100, 24)).columns))
        for name in names:  # the first sentence, wrapped under the names at whole words
            print(textwrap.fill(examples.summary(name), columns, initial_indent=f"{name:<{width}}",
                                subsequent_indent=" " * width, break_long_words=False,
                                break_on_hyphens=False))
        return 0
    try:
        text = examples.path(args.name).read_text(encoding="utf-8")
    except KeyError as err:
        print(f"chainsat: error: {err.args[0]}", file=sys.stderr)
        return 2
    sys.stdout.write(text)
    return 0

"""The ``chainsat`` command line: argument parsing, warnings and error reporting only.

Each subcommand lives in :mod:`chainsat.commands` as a module with ``register(subparsers)``;
modules are discovered automatically. Errors in user input print one line and exit 2 (usage
errors too, with a pointer to ``--help``); SIGTERM is handled like Ctrl-C (the partial run is
written) and exits 143. The exit statuses are listed in ``docs/simulation.md``.

Physical warnings go through :mod:`warnings`, so ``-q/--quiet``, ``python -W`` and
``PYTHONWARNINGS`` decide what is shown; each shown warning is one line naming the model file.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import re
import signal
import sys
import warnings
from typing import NoReturn

from . import __version__, commands
from .errors import ChainsatWarning, MissingExtraError, ModelError, SimulationError
from .errors import one_line as _one_line
from .io.atomic import reading
from .io.netcdf import recording_command

#: Exit status after SIGTERM (128 + 15), as a shell reports a process the signal ended.
EXIT_SIGTERM = 143
_received: list[int] = []


class Terminated(KeyboardInterrupt):
    """SIGTERM (a batch scheduler's kill): handled like Ctrl-C, so the partial run is kept."""


def _on_sigterm(signum: int, _frame: object) -> None:
    _received.append(signum)
    raise Terminated


class _Parser(argparse.ArgumentParser):
    """Usage errors in one line with a pointer to ``--help`` instead of the usage block; bad
    flag values as ``ModelError`` lines (``--orbits = '-1': must be > 0 orbits``).

    A value that starts like a negative number (``-1orbit``, ``-1e-3``, ``-.5``, ``-inf``) is
    a value, not an unknown option, so that its own check reports it; argparse alone takes
    only plain ``-1`` and ``-0.5`` for numbers.
    """

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(\.?\d|inf|nan)", re.IGNORECASE)

    def _get_value(self, action: argparse.Action, arg_string: str):
        from .commands._types import BadValue

        try:
            return super()._get_value(action, arg_string)
        except argparse.ArgumentError as err:
            if isinstance(err.__context__, BadValue):
                flag = max(action.option_strings, key=len, default=action.metavar or action.dest)
                raise ModelError(flag, err.__context__.text, err.__context__.rule) from None
            raise

    def error(self, message: str) -> NoReturn:
        self.exit(2, _one_line(f"{self.prog}: error: {message} (see '{self.prog} --help')")
                  + "\n")


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The argument parser with every registered subcommand (or only the one named ``only``,
    so that a command imports nothing it does not use)."""
    parser = _Parser(
        prog="chainsat",
        description="Attitude dynamics of hinged rigid bodies (chains and trees) in orbit, "
                    "circular or eccentric. "
                    "MODEL arguments take a TOML file or a bundled example name "
                    "(`chainsat example --list`).",
    )
    parser.add_argument("--version", action="version", version=f"chainsat {__version__}")
    quiet_help = "do not show warnings (errors are still reported)"
    parser.add_argument("-q", "--quiet", action="store_true", help=quiet_help)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    names = sorted(info.name for info in pkgutil.iter_modules(commands.__path__))
    for name in [only] if only in names else names:
        module = importlib.import_module(f"{commands.__name__}.{name}")
        if hasattr(module, "register"):
            module.register(sub)
    for subparser in sub.choices.values():
        # Also after the subcommand; SUPPRESS keeps a top-level -q from being reset.
        subparser.add_argument("-q", "--quiet", action="store_true",
                               default=argparse.SUPPRESS, help=quiet_help)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the process exit status.

    SIGTERM is handled from the first statement on, and Ctrl-C or SIGTERM at any moment (while
    the command's modules load, the model is read or anything runs) ends the command with one
    line and status 130 (143 after SIGTERM), never a traceback.
    """
    _received.clear()
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:  # not the main thread (an embedding application): leave it alone
        previous = None
    try:
        return _start(argv)
    except KeyboardInterrupt:
        terminated = signal.SIGTERM in _received
        print("chainsat: terminated (SIGTERM)" if terminated else "chainsat: interrupted",
              file=sys.stderr)
        return EXIT_SIGTERM if terminated else 130
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _start(argv: list[str] | None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    command = next((a for a in argv if not a.startswith("-")), None)
    if command is None and "--version" in argv:
        print(f"chainsat {__version__}")
        return 0
    try:
        args = build_parser(command).parse_args(argv)
    except SystemExit as done:  # usage error (2) or --help (0): a status, like the rest
        return int(done.code or 0) if not isinstance(done.code, str) else 2
    except ModelError as err:  # a flag value that breaks its rule
        _error(err)
        return 2
    return _main(args, argv)


def _main(args: argparse.Namespace, argv: list[str]) -> int:
    source = getattr(args, "model", None)
    if isinstance(source, str):
        from .examples import resolve

        args.model = resolve(source)
    prefix = f"{source}: " if isinstance(source, str) else ""
    with warnings.catch_warnings():
        # The standard filters stay in force (scoped to this call); -q adds "ignore".
        if args.quiet:
            warnings.simplefilter("ignore")
        old_format = warnings.formatwarning

        def one_line(message, category, filename, lineno, line=None):
            if issubclass(category, ChainsatWarning):
                return f"warning: {prefix}{message}\n"
            if category.__module__.startswith("chainsat") or filename.startswith(_PACKAGE_DIR):
                return f"warning: {message}\n"
            return old_format(message, category, filename, lineno, line)

        warnings.formatwarning = one_line
        command = ["chainsat", *argv]
        # no output of the command may replace one of its inputs (checked by every writer)
        inputs = [(key.upper(), value) for key in ("model", "source")
                  if isinstance(value := getattr(args, key, None), str)]
        try:
            with recording_command(command), reading(inputs):  # history names the command
                return _dispatch(args)
        finally:
            warnings.formatwarning = old_format


_PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__)) + os.sep


def _dispatch(args: argparse.Namespace) -> int:
    status = _run(args)
    if status == 130 and signal.SIGTERM in _received:
        return EXIT_SIGTERM
    return status


#: Longest error line printed, characters (values in messages are shortened already; this
#: bounds what is left, such as a message quoting two long paths).
MAX_ERROR_CHARS = 1000


def _error(err: BaseException) -> None:
    """Print ``chainsat: error: ...`` on stderr: one line, at most MAX_ERROR_CHARS long."""
    text = _one_line(f"chainsat: error: {err}")
    if len(text) > MAX_ERROR_CHARS:
        text = text[:MAX_ERROR_CHARS - 3] + "..."
    print(text, file=sys.stderr)


def _run(args: argparse.Namespace) -> int:
    try:
        return int(args.func(args) or 0)
    except ModelError as err:
        _error(err)
        return 2
    except ChainsatWarning as err:  # a warning turned into an error (-W error, PYTHONWARNINGS)
        _error(err)
        return 2
    except MissingExtraError as err:  # as view and import: what to install, in one line
        _error(err)
        return 2
    except SimulationError as err:
        _error(err)
        return 3
    except KeyboardInterrupt:
        print("chainsat: terminated (SIGTERM)" if _received else "chainsat: interrupted",
              file=sys.stderr)
        return 130
    except BrokenPipeError:
        # Output piped into `head` and closed: not an error of ours; silence the flush at exit.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())

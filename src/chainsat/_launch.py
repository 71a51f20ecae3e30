"""The console entry point: the command line's own modules load inside the interrupt guard.

``chainsat.cli.main`` turns Ctrl-C and SIGTERM into one line and status 130 / 143, but only
once ``chainsat.cli`` and what it imports have loaded. This module imports nothing of the
project's at load time, so the guard covers those imports too; before it, only the
interpreter's own start-up is left, where a signal ends the process silently.
"""

from __future__ import annotations

import signal
import sys

_terminated: list[int] = []


def _on_sigterm(signum: int, _frame: object) -> None:
    _terminated.append(signum)
    raise KeyboardInterrupt


def main() -> int:
    """Run the command line (``chainsat ...``); returns the process exit status."""
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:  # not the main thread: leave the handlers alone
        previous = None
    try:
        from .cli import main as cli_main
    except KeyboardInterrupt:
        if _terminated:
            print("chainsat: terminated (SIGTERM)", file=sys.stderr)
            return 143
        print("chainsat: interrupted", file=sys.stderr)
        return 130
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    return cli_main()

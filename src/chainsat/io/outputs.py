"""The command line's output files: checked before the run, written after it, never lost.

A command lists its requested files as :class:`Output` (flag, path, kind), calls
:func:`check_outputs` before computing and :func:`write_outputs` afterwards. If a file cannot
be written after the run (disk full, folder gone, permissions changed), the result is kept in a
rescue NetCDF file in the working folder or, failing that, the temporary folder, and the
command exits with :data:`EXIT_OUTPUT` and one line naming both files.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..errors import ModelError, one_line
from .atomic import check_output, is_disk_full

#: Exit status when a requested file could not be written after the computation.
EXIT_OUTPUT = 5

KINDS = ("netcdf", "csv", "figure", "text")


@dataclass(frozen=True)
class Output:
    """One requested output file.

    Attributes
    ----------
    flag : the command-line option that names it (for messages), e.g. ``--out``.
    path : the path as given.
    kind : ``netcdf``, ``csv``, ``figure`` or ``text``.
    write : writes the file at the path it is given (atomically) and returns the format
        written, for the ``wrote PATH (FORMAT)`` line (``NetCDF-4``, ``CSV``, ...).
    """

    flag: str
    path: str
    kind: str
    write: Callable[[str], object]


def check_outputs(requested: Sequence[tuple[str, str | None, str]]) -> None:
    """Refuse unwritable or clashing output paths before any computing.

    Parameters
    ----------
    requested : sequence of (flag, path or None, kind)
        Paths that are None are not requested and skipped.

    Raises
    ------
    ModelError
        The first path that cannot be written (see :func:`chainsat.io.atomic.check_output`)
        or two flags naming the same file.
    """
    seen: dict[Path, str] = {}
    for flag, path, kind in requested:
        if path is None:
            continue
        if kind not in KINDS:
            raise ValueError(f"unknown output kind {kind!r}")
        target = check_output(path, flag, figure=kind == "figure")
        key = target.resolve()
        if key in seen:
            raise ModelError(flag, path, f"is also the {seen[key]} file; give two names")
        seen[key] = flag


def rescue_paths(stem: str, suffix: str = ".nc") -> list[Path]:
    """New file names for a rescued result: in the working folder, then the temp folder."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    name = f"chainsat-rescued-{Path(stem).stem or 'result'}-{stamp}-{os.getpid()}{suffix}"
    folders = [Path.cwd(), Path(tempfile.gettempdir())]
    return [f / name for i, f in enumerate(folders) if f not in folders[:i]]


@contextlib.contextmanager
def signals_deferred() -> Iterator[list[int]]:
    """While files are written, the first SIGINT/SIGTERM only says so (the Ctrl-C that
    stopped a run must not also cut its partial result's write short); a second one
    abandons the write (KeyboardInterrupt). Yields the signals that arrived."""
    arrived: list[int] = []
    handlers = {}

    def hold(signum: int, _frame: object) -> None:
        arrived.append(signum)
        if len(arrived) > 1:
            raise KeyboardInterrupt
        print("chainsat: writing the result; interrupt again to abandon the write",
              file=sys.stderr)

    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            if signal.getsignal(sig) is not signal.SIG_IGN:
                handlers[sig] = signal.signal(sig, hold)
    except ValueError:  # not the main thread: signals cannot be handled here anyway
        pass
    try:
        yield arrived
    finally:
        for sig, old in handlers.items():
            signal.signal(sig, old)


def _reason(err: BaseException) -> str:
    if is_disk_full(err):
        return "no space left on the device"
    if isinstance(err, OSError) and err.strerror:
        return err.strerror
    if isinstance(err, ModelError):
        return err.rule
    return one_line(f"{type(err).__name__}: {err}")


def write_outputs(outputs: Sequence[Output], rescue: Callable[[str], object] | None,
                  rescue_suffix: str = ".nc") -> tuple[list[tuple[str, str]], str | None]:
    """Write every requested file; on a failure keep the result in a rescue file.

    Parameters
    ----------
    outputs : the files, in order.
    rescue : writes the whole result (NetCDF) at the path it is given, or None.
    rescue_suffix : the rescue file's suffix (``.nc``; ``.toml`` for a model, ``.html``).

    Returns
    -------
    written : (path, format) of each file written.
    error : None, or one line saying which file failed, why, and where the result is kept.
    """
    written: list[tuple[str, str]] = []
    failures: list[str] = []
    with signals_deferred():
        for out in outputs:
            try:
                extra = out.write(out.path)
            except (OSError, ValueError, RuntimeError) as err:
                failures.append(f"cannot write {out.flag} {out.path} ({_reason(err)})")
                continue
            label = {"netcdf": "NetCDF", "csv": "CSV", "figure": "figure", "text": "text"}
            written.append((out.path, extra if isinstance(extra, str) and extra
                            else label[out.kind]))
        if not failures:
            return written, None
        if rescue is None:
            return written, one_line("; ".join(failures))
        if rescue is not None:
            stem = next((o.path for o in outputs if o.kind == "netcdf"), outputs[0].path)
            for target in rescue_paths(stem, rescue_suffix):
                try:
                    rescue(str(target))
                except (OSError, ValueError, RuntimeError) as err:
                    kept = f"the result could not be kept either ({_reason(err)} at {target})"
                    continue
                kept = f"the result is kept in {target}"
                break
    return written, one_line("; ".join(failures) + f"; {kept}")

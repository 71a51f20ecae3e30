"""Files written completely or not at all, and output paths checked before any work.

Rules (``docs/simulation.md``, "What is kept when something fails"):

- Only a regular file is ever replaced. A path that exists as a directory, FIFO, socket or
  device is refused (:func:`check_output`, before computing, and again when writing).
- A symbolic link is written through: its target is replaced atomically and the link stays.
- The data goes to a temporary file beside the target, named
  ``.NAME.chainsat-PID-XXXXXXXX.part``, which is renamed onto the target when complete. A
  process killed while writing (SIGKILL, power loss) can leave such a file; the next write to
  the same target removes those whose process is gone, and they are always safe to delete.
- No output replaces an input of the same command: while :func:`reading` holds the inputs
  (the command line wraps every command in it), a path that resolves to one of them
  (symbolic links followed) is refused, before computing and again when writing.
- NetCDF is serialised in memory first, so a full disk is an ordinary ``OSError`` from one
  ``write`` (HDF5 failing inside its own file handling crashed the process).
"""

from __future__ import annotations

import contextlib
import contextvars
import errno
import importlib.util
import os
import re
import stat
import tempfile
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

from ..errors import ModelError

PART_MARK = ".chainsat-"
_PART = re.compile(r"^\.(?P<name>.+)\.chainsat-(?P<pid>\d+)-[A-Za-z0-9_]+\.part$")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device")):
        if test(mode):
            return name
    return "not a regular file"


_INPUTS: contextvars.ContextVar[tuple[tuple[str, Path], ...]] = contextvars.ContextVar(
    "chainsat_inputs", default=())


@contextlib.contextmanager
def reading(inputs: Iterable[tuple[str, str | os.PathLike | None]]) -> Iterator[None]:
    """Within this block no write replaces one of ``inputs``, (name, path) pairs such as
    ``("MODEL", "m.toml")``; None paths are skipped. Nested blocks add to the outer ones."""
    resolved = tuple((name, Path(os.path.realpath(os.fspath(path)))) for name, path in inputs
                     if path is not None and os.fspath(path) != "")
    token = _INPUTS.set(_INPUTS.get() + resolved)
    try:
        yield
    finally:
        _INPUTS.reset(token)


def _refuse_inputs(target: Path, flag: str, text: str) -> None:
    real = Path(os.path.realpath(target))
    for name, path in _INPUTS.get():
        if real == path or (real.exists() and path.exists() and os.path.samefile(real, path)):
            raise ModelError(flag, text, f"is the input {name} ({path}); give the output "
                                         "another name")


def resolve_target(path: str | os.PathLike, flag: str = "path") -> Path:
    """The file a write to ``path`` replaces: ``path`` itself, or a symlink's final target.

    Raises
    ------
    ModelError
        ``path`` is empty or contains a NUL, or it (or the link's target) exists and is not
        a regular file.
    """
    text = os.fspath(path)
    if not isinstance(text, str) or text.strip() == "":
        raise ModelError(flag, text, "must be a file name")
    if "\x00" in text:
        raise ModelError(flag, text, "must not contain a NUL character")
    target = Path(os.path.realpath(text)) if os.path.islink(text) else Path(text)
    _refuse_inputs(target, flag, text)
    try:
        mode = target.stat().st_mode
    except FileNotFoundError:
        return target
    except OSError as err:
        raise ModelError(flag, text, f"cannot be checked ({err.strerror})") from None
    if not stat.S_ISREG(mode):
        raise ModelError(flag, text, f"exists and is {_kind(mode)}; chainsat replaces only "
                                     "regular files")
    return target


def check_output(path: str | os.PathLike, flag: str = "path", *,
                 figure: bool = False) -> Path:
    """Check, before any work, that ``path`` can be written; returns the file to replace.

    Refuses what :func:`resolve_target` refuses, a figure format matplotlib cannot write
    (``figure=True``), a parent that is not a directory, and a folder where no file can be
    created (read-only, no permission, a pseudo file system): a probe file is created there
    and removed. Missing parent folders are fine (they are created when writing) if the
    nearest existing one is writable.

    Raises
    ------
    ModelError
        One line naming ``flag``, the path and the reason.
    """
    target = resolve_target(path, flag)
    if figure:
        check_figure_format(path, flag)
    folder = target.parent
    while not folder.exists():
        if folder == folder.parent:
            break
        folder = folder.parent
    if not folder.is_dir():
        raise ModelError(flag, os.fspath(path), f"{folder} is not a directory")
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=f".{target.name}{PART_MARK}"
                                     f"{os.getpid()}-", suffix=".part")
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        reason = err.strerror or str(err)
        raise ModelError(flag, os.fspath(path), f"cannot create a file in {folder} ({reason})"
                         ) from None
    return target


def check_input_file(path: str | os.PathLike, field: str = "file",
                     max_bytes: int | None = None) -> Path:
    """``path`` as a Path if it is a regular file that can be read without blocking (not a
    FIFO, device or directory) and, given ``max_bytes``, not larger; ModelError otherwise."""
    p = Path(path)
    try:
        st = p.stat()
    except OSError as err:
        raise ModelError(field, str(path), f"cannot be read ({err.strerror or err})") from None
    if not stat.S_ISREG(st.st_mode):  # a FIFO or device would block or never end
        raise ModelError(field, str(path), f"is not a regular file ({_kind(st.st_mode)})")
    if max_bytes is not None and st.st_size > max_bytes:
        raise ModelError(field, str(path), f"is {st.st_size} bytes; at most {max_bytes} bytes "
                                           "are read")
    return p


def figure_formats() -> dict[str, str]:
    """File suffixes matplotlib can save (without the dot) and their descriptions."""
    from matplotlib.backend_bases import FigureCanvasBase

    return dict(FigureCanvasBase.get_supported_filetypes())


def check_figure_format(path: str | os.PathLike, flag: str = "path") -> str:
    """The figure format of ``path`` from its suffix (``png`` if none); ModelError if unknown."""
    fmt = Path(os.fspath(path)).suffix.lstrip(".").lower() or "png"
    formats = figure_formats()
    if fmt not in formats:
        raise ModelError(flag, os.fspath(path), f"unknown figure format {fmt!r}; use one of "
                                                f"{', '.join(sorted(formats))}")
    return fmt


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_parts(target: str | os.PathLike) -> list[Path]:
    """Delete ``.NAME.chainsat-PID-*.part`` files beside ``target`` whose process is gone."""
    target = Path(target)
    removed = []
    try:
        entries = list(target.parent.iterdir())
    except OSError:
        return removed
    for entry in entries:
        m = _PART.match(entry.name)
        if m and m["name"] == target.name and not _pid_alive(int(m["pid"])):
            try:
                entry.unlink()
                removed.append(entry)
            except OSError:
                pass
    return removed


def atomic_write(path: str | os.PathLike, writer: Callable[[str], None]) -> None:
    """Call ``writer(tmp_path)``, then rename the temporary file onto ``path``.

    Parameters
    ----------
    path : str or PathLike
        Destination; its folder is created if needed. A symlink is written through to its
        target; an existing path that is not a regular file raises ModelError.
    writer : callable
        Writes the whole file to the temporary path it is given.

    Notes
    -----
    On any exception, Ctrl-C included, the temporary file is removed and ``path`` is left as it
    was. The file gets the permissions a plain ``open`` would give (0666 less the umask), not
    the 0600 of ``mkstemp``.
    """
    target = resolve_target(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_parts(target)
    fd, tmp = tempfile.mkstemp(dir=target.parent,
                               prefix=f".{target.name}{PART_MARK}{os.getpid()}-", suffix=".part")
    os.close(fd)
    try:
        writer(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        resolve_target(target)  # nothing else appeared there meanwhile
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _write_all(tmp: str, data: bytes | memoryview) -> None:
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())  # a full disk or quota shows here, not after the rename


def atomic_write_bytes(path: str | os.PathLike, data: bytes | memoryview) -> None:
    """Write ``data`` to ``path`` completely or not at all."""
    atomic_write(path, lambda tmp: _write_all(tmp, data))


def netcdf_engine() -> str:
    """NetCDF-4 through h5netcdf when h5py is importable, else NetCDF-3 through SciPy."""
    if importlib.util.find_spec("h5netcdf") and importlib.util.find_spec("h5py"):
        return "h5netcdf"
    return "scipy"


def is_disk_full(err: BaseException) -> bool:
    """Whether an error is a full disk or an exceeded quota."""
    return isinstance(err, OSError) and err.errno in (errno.ENOSPC, errno.EDQUOT)

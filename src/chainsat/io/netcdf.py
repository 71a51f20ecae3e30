"""NetCDF files as chainsat writes them: CF metadata, written completely or not at all.

Every NetCDF file chainsat writes goes through :func:`write`, which adds the CF global
attributes (``Conventions``, ``history`` with the chainsat version and the command line,
``source``) and keeps ``_FillValue`` off the coordinate variables (CF 2.5.1: coordinates have
no missing values). The variables themselves carry ``units`` and ``long_name`` from where they
are made (the result objects); ``docs/conventions.md`` lists the rules.
"""

from __future__ import annotations

import contextlib
import os
import shlex
import sys
from collections.abc import Iterator, Sequence
from contextvars import ContextVar
from datetime import UTC, datetime
from typing import Any, Literal

from .atomic import atomic_write_bytes, netcdf_engine

#: The CF version the files follow.
CONVENTIONS = "CF-1.10"

_COMMAND: ContextVar[str | None] = ContextVar("chainsat_command_line", default=None)


def version() -> str:
    """The installed chainsat version (the package's own string if not installed)."""
    from importlib import metadata

    try:
        return metadata.version("chainsat")
    except metadata.PackageNotFoundError:
        from .._version import __version__

        return __version__


@contextlib.contextmanager
def recording_command(argv: Sequence[str]) -> Iterator[None]:
    """Within this block, files record ``argv`` (the command line) in their ``history``."""
    token = _COMMAND.set(shlex.join(argv))
    try:
        yield
    finally:
        _COMMAND.reset(token)


def command_line() -> str:
    """What wrote the file: the chainsat command line, or the Python process's argv."""
    command = _COMMAND.get()
    if command is not None:
        return command
    argv = [a for a in sys.argv if a] or ["python"]
    return f"Python API ({shlex.join(argv)})"


def cf_dataset(ds: Any) -> Any:
    """A shallow copy of ``ds`` with the CF global attributes and coordinate encodings set.

    ``history`` gets one line, ``<UTC time> chainsat <version>: <command line>``, in front of
    any history the Dataset already has. ``complete`` (1, or 0 for a run that did not finish)
    is in every chainsat file: a Dataset that does not say is complete (its producer marks a
    partial one).
    """
    out = ds.copy(deep=False)
    stamp = datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    line = f"{stamp} chainsat {version()}: {command_line()}"
    previous = str(out.attrs.get("history", "")).strip()
    attrs = {"Conventions": CONVENTIONS, "source": f"chainsat {version()}",
             "history": f"{line}\n{previous}" if previous else line}
    out.attrs = {**attrs, **{k: v for k, v in out.attrs.items() if k not in attrs}}
    out.attrs["complete"] = int(bool(out.attrs.get("complete", 1)))
    for name in out.coords:
        out[name].encoding = {**out[name].encoding, "_FillValue": None}
    return out


def write(ds: Any, path: str | os.PathLike,
          engine: Literal["h5netcdf", "scipy"] | None = None) -> str:
    """Write an xarray Dataset as CF NetCDF, completely or not at all; returns the engine.

    Parameters
    ----------
    ds : xarray.Dataset
    path : path
    engine : str, optional
        ``h5netcdf`` (NetCDF-4; needs h5py) or ``scipy`` (NetCDF-3 64-bit offset). By default
        h5netcdf when h5py is importable, else scipy.

    Returns
    -------
    str
        The engine used.
    """
    engine = engine or netcdf_engine()
    out = cf_dataset(ds)
    # serialised in memory first: a full disk is then one failing write() (HDF5 writing into
    # a full file system itself crashed the process)
    atomic_write_bytes(path, out.to_netcdf(engine=engine))
    return engine


def format_name(engine: str) -> str:
    """The file format an engine writes, as the CLI names it: ``NetCDF-4`` or ``NetCDF-3``."""
    return "NetCDF-4" if engine in ("h5netcdf", "netcdf4") else "NetCDF-3"

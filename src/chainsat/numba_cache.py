"""Where numba's on-disk cache of the compiled kernels goes, decided before they are defined.

numba tries, per kernel file, ``NUMBA_CACHE_DIR`` if set, then ``__pycache__`` beside the source
(so a plain ``pip install`` caches into its own site-packages when that is writable, as Python
does with its ``.pyc`` files), then the user cache directory (``~/.cache/numba``); when none is
writable, ``cache=True`` raises at import. This module checks those places the way numba does
and, only if none can be written, points numba at a private temporary directory removed at
exit: the kernels then compile in every process (a few seconds on the first compiled call),
and one warning line says so.

It sits at the ground of the package because both kernel places use it (:mod:`chainsat.fast`
for the planar chain, :mod:`chainsat.dynamics.articulated` for the three-dimensional one):
importing :data:`CACHE_DIR` from here before defining a kernel is all a kernel module does.

Kernels that are not in the cache compile on their first call; :func:`announce_compilation`
makes the first such compilation of a process say so in one line on stderr when stderr is a
terminal (not in pipes, logs or tests, as with the progress bar).
"""

from __future__ import annotations

import atexit
import contextlib
import hashlib
import os
import shutil
import sys
import tempfile
from collections.abc import Iterator

from .errors import CompilationCacheWarning, warn

# numba caches a kernel beside its source file; the planar kernels' directory is the one
# checked (the three-dimensional ones, in dynamics/, sit in the same installed tree).
_HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fast")


def _writable(path: str) -> bool:
    """The test numba applies: create the directory and a temporary file in it."""
    try:
        os.makedirs(path, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        return False
    return True


def _subpath() -> str:
    # numba's cache sub-directory for files in this directory (parent name + SHA1 of the path).
    return "_".join([os.path.basename(_HERE), hashlib.sha1(_HERE.encode()).hexdigest()])


def _user_cache_dir() -> str:
    try:
        from numba.misc.appdirs import AppDirs
    except ImportError:  # layout of another numba version: the same rule, by hand
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"),
                                                                 ".cache")
        return os.path.join(base, "numba")
    return AppDirs(appname="numba", appauthor=False).user_cache_dir


def candidates() -> list[str]:
    """The directories numba would try for the kernels of this package, in its order."""
    from numba.core import config

    places = []
    if config.CACHE_DIR:
        places.append(os.path.join(config.CACHE_DIR, _subpath()))
    places.append(os.path.join(_HERE, "__pycache__"))
    places.append(os.path.join(_user_cache_dir(), _subpath()))
    return places


def configure() -> str:
    """Make sure numba can cache the kernels; return the directory it will use."""
    global _announced
    from numba.core import config

    for place in candidates():
        if _writable(place):
            return place
    _announced = True  # the warning below already says that the kernels compile
    private = tempfile.mkdtemp(prefix="chainsat-numba-")
    atexit.register(shutil.rmtree, private, ignore_errors=True)
    config.CACHE_DIR = private
    warn(
        "no writable numba cache (site-packages, ~/.cache/numba; set NUMBA_CACHE_DIR to a "
        "writable directory): kernels compile in this process, the first call takes seconds",
        CompilationCacheWarning)
    return os.path.join(private, _subpath())


#: The compile notice of this process: one line, at most once.
COMPILE_NOTICE = ("chainsat: compiling numba kernels on their first use (once; later runs load "
                  "them from the on-disk cache)")
_announced = False
_quiet = 0
_listening = False


def _on_compile(module: str) -> None:
    global _announced
    if _announced or _quiet or not module.startswith("chainsat."):
        return
    if not getattr(sys.stderr, "isatty", lambda: False)():
        return
    _announced = True
    print(COMPILE_NOTICE, file=sys.stderr, flush=True)


def announce_compilation() -> None:
    """Register the numba listener behind the one-line compile notice (once per process).

    numba raises its ``numba:compile`` event only when a kernel is compiled, not when it is
    loaded from the cache, so the notice costs nothing on a warm cache.
    """
    global _listening
    if _listening:
        return
    from numba.core import event

    class _Listener(event.Listener):
        def on_start(self, ev: event.Event) -> None:
            func = getattr(ev.data.get("dispatcher"), "py_func", None)
            _on_compile(getattr(func, "__module__", None) or "")

        def on_end(self, ev: event.Event) -> None:
            pass

    event.register("numba:compile", _Listener())
    _listening = True


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """No compile notice inside this block (a caller that reports compilation itself)."""
    global _quiet
    _quiet += 1
    try:
        yield
    finally:
        _quiet -= 1


CACHE_DIR = configure()  # on first import, before any kernel module defines its kernels
"""The directory holding the compiled kernels."""
announce_compilation()

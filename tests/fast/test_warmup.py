"""The install-time warm-up compiles what ``make demo`` needs; the rest compiles on first use
and says so once, on a terminal."""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

from numba import njit

from chainsat.fast import _cache, warmup
from tests.strategies import TABLE1


def _run(*args: str, env: dict[str, str]) -> subprocess.CompletedProcess:
    out = subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    return out


def _snapshot(cache: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(cache)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in cache.rglob("*") if p.is_file()}


def test_planar_warmup_covers_the_demo_and_leaves_the_3d_kernels_to_first_use(tmp_path):
    cache = tmp_path / "numba-cache"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    out = _run("-m", "chainsat.fast.warmup", env=env)
    assert "compiled kernels ready (planar;" in out.stdout
    warmed = _snapshot(cache)
    assert any(name.endswith(".nbi") for name in warmed)  # numba's cache index files
    # nothing of the three-dimensional recursion (its kernels and the loop copies inlining it)
    assert not [name for name in warmed if "articulated" in name]
    # the demo's two commands find every kernel they call in the cache: numba writes nothing
    _run("-m", "chainsat", "-q", "modes", str(TABLE1), env=env)
    _run("-m", "chainsat", "-q", "simulate", str(TABLE1), "--orbits", "0.5", "--out",
         str(tmp_path / "run.nc"), "--plot", str(tmp_path / "fig3.png"), env=env)
    assert _snapshot(cache) == warmed


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def _probe(name: str):
    """A function of module ``name`` that numba has never compiled (not cached)."""
    namespace = {"__name__": name}
    exec("def probe(x):\n    return x + 1\n", namespace)
    return njit(namespace["probe"])


def test_first_compilation_says_so_in_one_line_on_a_terminal_only(monkeypatch):
    _cache.announce_compilation()
    assert "numba cache" not in _cache.COMPILE_NOTICE  # that phrase is the no-cache warning's
    monkeypatch.setattr(_cache, "_announced", False)
    pipe = io.StringIO()
    monkeypatch.setattr(sys, "stderr", pipe)
    _probe("chainsat._probe_a")(1)
    assert pipe.getvalue() == ""  # a pipe, a log, a test's capture: nothing
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    _probe("not_chainsat")(1)  # another library's kernel: not ours to announce
    assert terminal.getvalue() == ""
    with _cache.quiet():
        _probe("chainsat._probe_b")(1)
    assert terminal.getvalue() == ""
    _probe("chainsat._probe_c")(1)
    _probe("chainsat._probe_d")(1.0)
    assert terminal.getvalue() == _cache.COMPILE_NOTICE + "\n"  # once per process


def test_warmup_all_leaves_every_kernel_of_chainsat_in_the_cache():
    # in this process: loads from the cache that `make test` warmed (compiles if it did not)
    with _cache.quiet():
        warmup.warmup(tuple(warmup.PARTS))
    kernels = warmup.kernels()
    names = {f"{k.py_func.__module__}.{k.py_func.__qualname__}" for k in kernels}
    # the listing finds kernels in every place they live, generated loop copies included
    for name in ("chainsat.fast.kernels.rhs_recursive", "chainsat.dynamics.articulated.rhs_at",
                 "chainsat.floquet._states_kernel", "chainsat.floquet._minimal_kernel"):
        assert name in names
    assert any(".dop853_chunk__chainsat_dynamics_articulated_rhs_orbit_args" in name
               for name in names)
    # a kernel loaded from the cache lists only the signatures it was called with; the ones
    # compiled inside a cached caller are in the cache all the same: read numba's index file
    missing = [f"{k.py_func.__module__}.{k.py_func.__qualname__}" for k in kernels
               if not k._cache._cache_file._load_index()]
    assert not missing, f"kernels the warm-up leaves out of the on-disk cache: {missing}"

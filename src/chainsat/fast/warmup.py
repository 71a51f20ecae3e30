"""Compile numba kernels ahead of their first use and store them in the on-disk cache.

``python -m chainsat.fast.warmup`` (run by the Makefile's install step) compiles what the
planar run of ``make demo`` needs: the planar integrator and right-hand sides and the
post-processing recursion, so that a new process loads them from disk and runs Table 1 for 10
orbits in well under a second. Every other kernel (three-dimensional, eccentric-orbit loop,
complex-step linearization, ensemble, Floquet) compiles on its first use instead, once, into
the same cache, with one line on a terminal's stderr saying so. ``--all`` (run by ``make test``
and ``make bench``) compiles those too, in two processes at once (:data:`GROUPS`);
:func:`kernels` lists every kernel, so a test can check that the warm-up leaves none out.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from ..model import Body, Hinge, Orbit, Spacecraft


def _bodies() -> tuple[Body, Body]:
    return (Body("a", 10.0, (1.0, 2.0, 2.5), l=(1.0, 0.0, 0.0)),
            Body("b", 1.0, (0.1, 0.2, 0.25), c=(0.5, 0.0, 0.0)))


def _planar() -> None:
    """The planar compiled DOP853 loop (dense and recursive), one right-hand side from
    Python, and a whole planar run through :func:`chainsat.simulate` (which adds the
    accelerations along the trajectory, with the argument types of a real run)."""
    from ..simulation import OutputTimes, simulate
    from . import FastModel, integrate, rhs

    sc = Spacecraft(_bodies(), (Hinge(),), Orbit.from_rate(1e-3))
    arrays = sc.arrays
    y0 = np.array([0.01, 0.02, 0.0, 0.0])
    t = np.linspace(0.0, 10.0, 3)
    for formulation in ("dense", "recursive"):
        for quadratic in (True, False):
            integrate(arrays, y0, t, quadratic=quadratic, formulation=formulation)
        model = FastModel.from_arrays(arrays, formulation)
        rhs(model, model.create_data(), y0)
    simulate(sc, OutputTimes(0.001, 2000), progress=False)


def _ensemble() -> None:
    """The ensemble kernel of Monte Carlo response sweeps."""
    from .ensemble import Ensemble, integrate_many

    arrays = Spacecraft(_bodies(), (Hinge(),), Orbit.from_rate(1e-3)).arrays
    integrate_many(Ensemble.from_arrays([arrays], np.array([[0.01, 0.02, 0.0, 0.0]])),
                   np.linspace(0.0, 10.0, 3))


def _spatial() -> None:
    """The three-dimensional kernel, its compiled loop, the SciPy-stepped route, the
    complex-step linearization and one right-hand side from Python."""
    from ..dynamics.spatial_linear import equilibrium, linear_matrices
    from ..dynamics.spatial_model import SpatialModel
    from ..simulation.spatial import OutputTimes, Solver, simulate_spatial

    sc3 = Spacecraft(_bodies(), (Hinge(kind="spherical"),), Orbit.from_rate(1e-3))
    simulate_spatial(sc3, OutputTimes(t=(10.0,)), Solver(backend="compiled"), progress=False)
    simulate_spatial(sc3, OutputTimes(t=(10.0,)), Solver(backend="scipy"), progress=False)
    spatial = SpatialModel.from_spacecraft(sc3)
    y_eq = equilibrium(spatial)[0]
    linear_matrices(spatial, y_eq)
    spatial.rhs(y_eq, spatial.create_data())  # the hot entry from Python


def _eccentric() -> None:
    """The eccentric-orbit loop (true anomaly as a state), also behind the Floquet analysis."""
    from ..simulation.spatial import OutputTimes, Solver, simulate_spatial

    ecc = Spacecraft(_bodies(), (Hinge(kind="spherical"),),
                     Orbit("rate_rad_s", 1e-3, eccentricity=0.1))
    simulate_spatial(ecc, OutputTimes(t=(10.0,)), Solver(backend="compiled"), progress=False)


def _floquet() -> None:
    """The Floquet analysis's two batch conversions between minimal coordinates and states
    (its one-orbit maps run the eccentric loop)."""
    from ..dynamics.spatial_model import SpatialModel
    from ..floquet import _BatchedFlow
    from ..simulation.spatial import Solver

    ecc = Spacecraft(_bodies(), (Hinge(kind="spherical"),),
                     Orbit("rate_rad_s", 1e-3, eccentricity=0.1))
    model = SpatialModel.from_spacecraft(ecc)
    lay = model.layout
    y_ref = np.zeros(lay.size)
    y_ref[0] = y_ref[lay.q_start[1]] = 1.0
    flow = _BatchedFlow(ecc, model, y_ref, np.ones(2 * lay.nv), Solver(), 1e-6)
    flow.minimal(flow.states(np.zeros((2, 2 * lay.nv))))


#: What each part compiles; ``planar`` is what ``make demo`` runs.
PARTS: dict[str, Callable[[], None]] = {
    "planar": _planar, "ensemble": _ensemble, "spatial": _spatial, "eccentric": _eccentric,
    "floquet": _floquet}

#: Parts that share no kernel with another group, compiled in parallel processes by
#: ``--all`` (two groups of about equal compile time: the planar kernels, the 3-D ones).
GROUPS: tuple[tuple[str, ...], ...] = (("spatial", "eccentric", "floquet"),
                                       ("planar", "ensemble"))


def kernels() -> list:
    """Every compiled kernel of chainsat (numba dispatchers cached on disk): those defined in
    its modules and the copies of the DOP853 loop made per right-hand side
    (:func:`chainsat.fast.integrator.compiled_loop`) with their stage routines, and the
    ensemble kernel; only what the warm-up has built exists of the latter two.

    Returns
    -------
    list of numba dispatchers, each once.
    """
    import importlib
    import pkgutil

    from numba.core.caching import NullCache
    from numba.core.registry import CPUDispatcher

    import chainsat

    from . import ensemble, integrator

    found: dict[int, object] = {}
    for info in pkgutil.walk_packages(chainsat.__path__, "chainsat."):
        if info.name.startswith(("chainsat.view", "chainsat.commands", "chainsat.io",
                                 "chainsat.cli", "chainsat.__main__")):
            continue  # the edge holds no kernels (and __main__ would run the command line)
        try:
            module = importlib.import_module(info.name)
        except ImportError:  # an optional extra that is not installed
            continue
        for value in vars(module).values():
            if (isinstance(value, CPUDispatcher) and value.py_func.__module__ == info.name
                    and not isinstance(value._cache, NullCache)):  # cache=True
                found[id(value)] = value
    for loop in integrator._LOOPS.values():
        found[id(loop)] = loop
        stages = loop.py_func.__globals__.get("_rhs_stages")
        if stages is not None:
            found[id(stages)] = stages
    if ensemble._KERNEL is not None:
        found[id(ensemble._KERNEL)] = ensemble._KERNEL
    return list(found.values())


def warmup(parts: tuple[str, ...] = ("planar",)) -> float:
    """Compile (or load from the cache) the kernels of ``parts``.

    Parameters
    ----------
    parts : tuple of str
        Keys of :data:`PARTS`: ``planar`` (the default: the planar integrator and right-hand
        sides, all that ``make demo`` uses), ``ensemble``, ``spatial``, ``eccentric``,
        ``floquet``.

    Returns
    -------
    float
        Seconds taken.
    """
    unknown = [p for p in parts if p not in PARTS]
    if unknown:
        from ..errors import ModelError

        raise ModelError("parts", unknown, f"must be among {', '.join(PARTS)}")
    start = time.perf_counter()
    for part in parts:
        PARTS[part]()
    return time.perf_counter() - start


def _in_parallel(groups: tuple[tuple[str, ...], ...], jobs: int) -> None:
    """Warm up each group of parts in its own process, ``jobs`` at a time (the groups share
    no kernel, so no two processes write the same cache entry)."""
    import subprocess
    import sys

    pending = list(groups)
    running: list[tuple[subprocess.Popen, tuple[str, ...]]] = []
    failed = []
    while pending or running:
        while pending and len(running) < jobs:
            group = pending.pop(0)
            cmd = [sys.executable, "-m", "chainsat.fast.warmup", "--parts", ",".join(group),
                   "--jobs", "1"]
            running.append((subprocess.Popen(cmd, stdout=subprocess.DEVNULL), group))
        proc, group = running.pop(0)
        if proc.wait() != 0:
            failed.append(",".join(group))
    if failed:
        raise RuntimeError(f"warm-up of {'; '.join(failed)} failed (its error is above)")


def main(argv: list[str] | None = None) -> None:
    """``python -m chainsat.fast.warmup [--all] [--parts a,b] [--jobs N]``."""
    parser = argparse.ArgumentParser(
        prog="python -m chainsat.fast.warmup",
        description="Compile the planar kernels (what `make demo` runs) into the on-disk "
                    "cache; the others compile on first use.")
    parser.add_argument("--all", action="store_true",
                        help=f"compile every kernel ({', '.join(PARTS)})")
    parser.add_argument("--parts", help="comma-separated parts to compile (instead of --all)")
    parser.add_argument("--jobs", type=int, default=2,
                        help="processes compiling at once for --all (default 2)")
    args = parser.parse_args(argv)
    if args.parts:
        parts = tuple(p for p in args.parts.split(",") if p)
    else:
        parts = tuple(PARTS) if args.all else ("planar",)
    from .. import numba_cache as _cache

    start = time.perf_counter()
    if args.all and not args.parts and args.jobs > 1:
        _in_parallel(GROUPS, args.jobs)
    else:
        with _cache.quiet():  # this command says what it compiled itself
            warmup(parts)
    seconds = time.perf_counter() - start
    print(f"chainsat: compiled kernels ready ({', '.join(parts)}; {seconds:.1f} s)")


if __name__ == "__main__":
    main()

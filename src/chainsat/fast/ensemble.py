"""Ensembles: many independent planar runs in one compiled call, in parallel over the runs.

Each run has its own chain (packed properties, orbital rate), initial state and output times,
and its own adaptive DOP853 step control: the step code is :func:`chainsat.fast.integrator.
dop853_chunk` itself, bound to the planar right-hand side exactly as :func:`chainsat.fast.
integrate` binds it, so a run of the ensemble takes the same steps and gives the same numbers
(bit for bit) as the same run through :func:`chainsat.fast.integrate`. The runs are spread
over numba's threads (``prange``); the Python driver calls the compiled kernel on blocks of
runs, so Ctrl-C is honoured between blocks and progress can be reported.

What a run returns is what a Monte Carlo sweep needs: the largest absolute angle |theta_p|
(the paper's phi_0p) and the largest relative angle |theta_p - theta_(p-1)| (phi_p) of every
body over the output times, the final state, the evaluation counts and a status; the full
trajectories at the output times on request (for small ensembles: R x nt x 2n floats).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ..errors import ModelError, shorten
from ..model import ChainArrays
from . import integrator as fi
from .kernels import NPROP, NWORK, rhs_recursive
from .workspace import FORMULATIONS, pack, resolve_formulation

__all__ = ["Ensemble", "EnsembleResult", "integrate_many"]


# The kernel template calls this name; :func:`_kernel` compiles a copy of the template whose
# globals bind it to the planar copy of the DOP853 loop.
_loop = None


def _ensemble_kernel(props, omega, y0, t_eval, which, rtol, atol, dense, a, b, W, bt, ht, quadratic,
                     max_steps, A, B, D, E3, E5, keep, traj, peak_abs, peak_rel, y_end,
                     status, rows_out, nfev, nsteps):
    """Integrate runs r = 0..R-1 in parallel; writes the per-run outputs in place.

    props (R, n, NPROP), omega (R,), y0 (R, 2n), atol (2n,); run r reports at the output
    times t_eval[which[r]] (t_eval is (G, nt): the distinct grids); the dense
    coefficients a, b (R, n, n) and W (R, n, n, 2, 2) when ``dense`` (else (R, 1, ...) zeros);
    bt, ht (R, n) constant torques; ``traj`` (R, nt, 2n) when ``keep`` (else (1, 1, 1)).
    Peaks are over the output rows reached (NaN if the run failed before any).
    """
    R = props.shape[0]
    n = props.shape[1]
    nt = t_eval.shape[1]
    budget = 1 << 62  # one uninterrupted call: the same steps as any chunking of it
    for r in prange(R):
        m = 2 * n
        ws = np.zeros((n, NWORK))
        Mw = np.zeros((n, n + 4)) if dense else np.zeros((1, 5))
        args = (dense, props[r], omega[r], ws, a[r], b[r], W[r], Mw, bt[r], ht[r], quadratic)
        out = np.zeros((nt, m))
        K = np.zeros((16, m))
        y = y0[r].copy()
        f = np.zeros(m)
        work = np.zeros((3, m))
        fstate = np.zeros(2)
        istate = np.zeros(4, dtype=np.int64)
        st = _loop(args, t_eval[which[r]], rtol, atol, A, B, D, E3, E5, K, out, y, f, work,
                   fstate, istate, max_steps, budget)
        rows = istate[1]
        status[r] = st
        rows_out[r] = rows
        nfev[r] = istate[2]
        nsteps[r] = istate[3]
        for i in range(m):
            y_end[r, i] = y[i]
        for p in range(n):
            pa = 0.0
            pr = 0.0
            for t in range(rows):
                v = abs(out[t, p])
                if v > pa:
                    pa = v
                prev = out[t, p - 1] if p > 0 else 0.0
                w = abs(out[t, p] - prev)
                if w > pr:
                    pr = w
            peak_abs[r, p] = pa if rows > 0 else np.nan
            peak_rel[r, p] = pr if rows > 0 else np.nan
        if keep:
            for t in range(rows):
                for i in range(m):
                    traj[r, t, i] = out[t, i]
            for t in range(rows, nt):
                for i in range(m):
                    traj[r, t, i] = np.nan


_KERNEL = None


def _kernel():
    """The ensemble kernel, compiled once per process (cached on disk) around the same
    compiled DOP853 loop as :func:`chainsat.fast.integrate`."""
    global _KERNEL
    if _KERNEL is None:
        loop = fi.compiled_loop(fi.planar_rhs)
        # the cached copy inlines the loop and the kernels: name it after their files too
        tag = fi._stamp(fi.planar_rhs) + fi._stamp(rhs_recursive)
        namespace = dict(globals())
        namespace["_loop"] = loop
        fn = type(_ensemble_kernel)(_ensemble_kernel.__code__, namespace,
                                    _ensemble_kernel.__name__)
        fn.__qualname__ = f"_ensemble_kernel__{tag}"
        fn.__module__ = __name__
        _KERNEL = njit(cache=True, nogil=True, parallel=True)(fn)
    return _KERNEL


@dataclass(frozen=True)
class Ensemble:
    """R planar chains of n bodies and their initial states, as the kernel reads them.

    Attributes
    ----------
    props : (R, n, NPROP) array
        Packed chain properties (columns of :mod:`chainsat.fast.kernels`).
    omega : (R,) array
        Orbital rates, rad/s.
    y0 : (R, 2n) array
        Initial states [theta (absolute rad), dtheta/dt (rad/s)].
    """

    props: np.ndarray
    omega: np.ndarray
    y0: np.ndarray

    @classmethod
    def from_arrays(cls, chains: Sequence[ChainArrays], y0: np.ndarray) -> Ensemble:
        """Stack chains (all of the same body count) and their initial states (R, 2n)."""
        if not chains:
            raise ModelError("chains", [], "need at least one chain")
        sizes = {c.n for c in chains}
        if len(sizes) != 1:
            raise ModelError("chains", sorted(sizes), "all chains need the same number of bodies")
        props = np.stack([pack(c) for c in chains])
        omega = np.array([c.omega for c in chains], dtype=float)
        return cls(props, omega, np.asarray(y0, dtype=float))

    @property
    def size(self) -> int:
        """Number of runs R."""
        return int(self.props.shape[0])

    @property
    def n(self) -> int:
        """Bodies per chain."""
        return int(self.props.shape[1])

    def take(self, index: slice | np.ndarray) -> Ensemble:
        """A sub-ensemble."""
        return Ensemble(self.props[index], self.omega[index], self.y0[index])


@dataclass(frozen=True)
class EnsembleResult:
    """What :func:`integrate_many` returns, one entry per run.

    Attributes
    ----------
    status : (R,) int array
        0 on success, else the failure codes of :func:`chainsat.fast.integrate`.
    peak_abs, peak_rel : (R, n) arrays
        Largest |theta_p| and |theta_p - theta_(p-1)| over the output times reached, rad.
    y_end : (R, 2n) array
        The state where each run stopped (the last output time on success).
    rows : (R,) int array
        Output times reached (all of them on success).
    nfev, nsteps : (R,) int arrays
        Right-hand-side evaluations and accepted steps.
    y : (R, nt, 2n) array or None
        The states at the output times (``trajectories=True``); NaN rows after a failure.
    elapsed : float
        Wall time of the compiled calls, s.
    """

    status: np.ndarray
    peak_abs: np.ndarray
    peak_rel: np.ndarray
    y_end: np.ndarray
    rows: np.ndarray
    nfev: np.ndarray
    nsteps: np.ndarray
    y: np.ndarray | None
    elapsed: float

    @property
    def size(self) -> int:
        """Number of runs."""
        return int(self.status.shape[0])

    @property
    def ok(self) -> np.ndarray:
        """(R,) bool: the run reached its last output time."""
        return self.status == fi.OK

    def message(self, r: int) -> str:
        """The solver's message for run ``r``."""
        return fi.MESSAGES.get(int(self.status[r]), f"status {int(self.status[r])}")

    def __repr__(self) -> str:
        return (f"<EnsembleResult {self.size} runs, {int(self.ok.sum())} ok, "
                f"{self.elapsed:.3g} s>")

    def _repr_html_(self) -> str:
        return (f"<p><b>EnsembleResult</b>: {self.size} runs, {int(self.ok.sum())} ok, "
                f"{self.elapsed:.3g} s of compiled calls</p>")

    def to_xarray(self):
        """The per-run outputs as an :class:`xarray.Dataset` (angles in degrees)."""
        import xarray as xr

        n = self.peak_abs.shape[1]
        return xr.Dataset(
            {"status": (("run",), self.status),
             "peak_abs_deg": (("run", "body"), np.degrees(self.peak_abs), {"units": "degree"}),
             "peak_rel_deg": (("run", "body"), np.degrees(self.peak_rel), {"units": "degree"}),
             "nfev": (("run",), self.nfev), "nsteps": (("run",), self.nsteps)},
            coords={"run": np.arange(self.size), "body": np.arange(n)})

    def to_pandas(self):
        """One row per run: status, evaluation counts and the peaks in degrees."""
        import pandas as pd

        cols = {"status": self.status, "nfev": self.nfev, "nsteps": self.nsteps}
        for p in range(self.peak_abs.shape[1]):
            cols[f"peak_abs_deg[{p}]"] = np.degrees(self.peak_abs[:, p])
            cols[f"peak_rel_deg[{p}]"] = np.degrees(self.peak_rel[:, p])
        return pd.DataFrame(cols)

    def plot(self, ax=None):
        """Histograms of the largest absolute angle of each body (successful runs)."""
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots() if ax is None else (ax.figure, ax)
        good = self.ok
        for p in range(self.peak_abs.shape[1]):
            ax.hist(np.degrees(self.peak_abs[good, p]), bins="auto", histtype="step",
                    label=f"body {p}")
        ax.set_xlabel("largest |phi_0p| (deg)")
        ax.set_ylabel("runs")
        ax.legend(fontsize="small")
        return fig


def _per_run(name: str, value: object, R: int, n: int) -> np.ndarray:
    if value is None:
        return np.zeros((R, n))
    arr = np.asarray(value, dtype=float)
    try:
        # a writable copy: the read-only broadcast view would compile the kernel again
        arr = np.array(np.broadcast_to(arr, (R, n)), dtype=float, order="C")
    except ValueError:
        raise ModelError(name, f"shape {arr.shape}", f"must broadcast to ({R}, {n}), N m"
                         ) from None
    if not np.all(np.isfinite(arr)):
        raise ModelError(name, shorten(arr.tolist()), "must be finite, N m")
    return arr


def integrate_many(
    ensemble: Ensemble,
    t_eval: np.ndarray,
    rtol: float = 1e-10,
    atol: float | np.ndarray = 1e-12,
    *,
    quadratic: bool = True,
    body_torque: np.ndarray | None = None,
    hinge_torque: np.ndarray | None = None,
    formulation: str = "auto",
    max_steps: int = 10_000_000,
    trajectories: bool = False,
    threads: int | None = None,
    block_seconds: float = 0.5,
    progress: Callable[[int], None] | None = None,
) -> EnsembleResult:
    """Integrate every run of ``ensemble`` with the compiled DOP853 loop, in parallel.

    Each run is exactly :func:`chainsat.fast.integrate` of its chain, initial state and
    output times with the same tolerances (same steps, same numbers).

    Parameters
    ----------
    ensemble : Ensemble
        The chains and initial states.
    t_eval : (nt,) or (R, nt) array
        Strictly increasing output times, s, shared or one row per run.
    rtol, atol : float (atol may be a (2n,) array)
        Tolerances as in :func:`chainsat.fast.integrate`.
    quadratic : bool
        Keep the centripetal rate terms (exact model).
    body_torque, hinge_torque : arrays broadcasting to (R, n), optional
        Constant torques per run, N m (hinge entry 0 ignored).
    formulation : {"auto", "recursive", "dense"}
        As in :func:`chainsat.fast.integrate` (one choice for the whole ensemble).
    max_steps : int
        Accepted-step limit per run.
    trajectories : bool
        Also return the states at the output times (R x nt x 2n floats: small ensembles).
    threads : int, optional
        numba threads for the call (default: numba's, all cores).
    block_seconds : float
        Approximate compute time of one compiled call; Ctrl-C waits at most about this long.
    progress : callable, optional
        ``progress(done)`` with the number of runs finished, after every block.

    Returns
    -------
    EnsembleResult

    Raises
    ------
    ModelError
        Bad shapes or values (checked once, before any run).
    KeyboardInterrupt
        Ctrl-C between blocks.
    """
    import numba

    if not isinstance(ensemble, Ensemble):
        raise ModelError("ensemble", type(ensemble).__name__, "must be a chainsat.fast."
                         "ensemble.Ensemble")
    R, n = ensemble.size, ensemble.n
    m = 2 * n
    props = np.ascontiguousarray(ensemble.props, dtype=float)
    omega = np.ascontiguousarray(ensemble.omega, dtype=float)
    y0 = np.ascontiguousarray(ensemble.y0, dtype=float)
    if props.shape != (R, n, NPROP) or omega.shape != (R,) or y0.shape != (R, m):
        raise ModelError("ensemble", f"props {props.shape}, omega {omega.shape}, y0 {y0.shape}",
                         f"must be ({R}, {n}, {NPROP}), ({R},), ({R}, {m})")
    for label, arr in (("ensemble.props", props), ("ensemble.omega", omega),
                       ("ensemble.y0", y0)):
        if not np.all(np.isfinite(arr)):
            raise ModelError(label, "non-finite entries", "must be finite")
    t = np.ascontiguousarray(t_eval, dtype=float)
    if t.ndim == 1:  # one grid for all: not copied R times
        t = t[None]
        which = np.zeros(R, dtype=np.int64)
    else:
        which = np.arange(R, dtype=np.int64)
    if t.ndim != 2 or t.shape[0] not in (1, R) or t.shape[1] < 1 or not np.all(np.isfinite(t)):
        raise ModelError("t_eval", f"shape {np.shape(t_eval)}",
                         f"must be (nt,) or ({R}, nt) finite s, nt >= 1")
    if np.any(np.diff(t, axis=1) <= 0.0):
        raise ModelError("t_eval", shorten(np.asarray(t_eval).tolist()),
                         "must be strictly increasing")
    if not (rtol > 0.0 and math.isfinite(rtol)):
        raise ModelError("rtol", rtol, "must be a positive number")
    atol_v = np.broadcast_to(np.asarray(atol, dtype=float), (m,)).copy()
    if np.any(atol_v < 0.0) or not np.all(np.isfinite(atol_v)):
        raise ModelError("atol", shorten(atol), "must be >= 0 and finite")
    if formulation not in FORMULATIONS:
        raise ModelError("formulation", formulation, f"must be one of {', '.join(FORMULATIONS)}")
    bt = _per_run("body_torque", body_torque, R, n)
    ht = _per_run("hinge_torque", hinge_torque, R, n).copy()
    ht[:, 0] = 0.0
    dense = resolve_formulation(formulation, n) == "dense"
    if dense:
        a, b, W = _dense_coefficients(props)
    else:
        a, b, W = np.zeros((R, 1, 1)), np.zeros((R, 1, 1)), np.zeros((R, 1, 1, 2, 2))
    nt = t.shape[1]
    traj = np.empty((R, nt, m)) if trajectories else np.zeros((1, 1, 1))
    peak_abs = np.empty((R, n))
    peak_rel = np.empty((R, n))
    y_end = np.empty((R, m))
    status = np.empty(R, dtype=np.int64)
    rows = np.empty(R, dtype=np.int64)
    nfev = np.empty(R, dtype=np.int64)
    nsteps = np.empty(R, dtype=np.int64)
    kernel = _kernel()
    previous = numba.get_num_threads()
    nthreads = previous if threads is None else max(1, min(int(threads),
                                                           numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(nthreads)
    # runs of unequal length, and threads that the OS may pause on a shared box: hand out
    # one run at a time (a run costs milliseconds, the hand-out microseconds)
    chunksize = numba.set_parallel_chunksize(1)
    elapsed = 0.0
    try:
        start = 0
        size = max(1, nthreads)  # the first block sizes the others
        while start < R:
            stop = min(R, start + size)
            s = slice(start, stop)
            tic = time.perf_counter()
            kernel(props[s], omega[s], y0[s], t, which[s], float(rtol), atol_v, dense, a[s], b[s],
                   W[s], bt[s], ht[s], bool(quadratic), int(max_steps), fi.TAB_A, fi.TAB_B,
                   fi.TAB_D, fi.TAB_E3, fi.TAB_E5, bool(trajectories),
                   traj[s] if trajectories else traj, peak_abs[s], peak_rel[s], y_end[s],
                   status[s], rows[s], nfev[s], nsteps[s])
            dt = time.perf_counter() - tic
            elapsed += dt
            per_run = dt / (stop - start)
            start = stop
            if progress is not None:
                progress(start)
            want = int(block_seconds / per_run) if per_run > 0 else 8 * size
            size = max(nthreads, min(8 * size, want))
    finally:
        numba.set_parallel_chunksize(chunksize)
        numba.set_num_threads(previous)
    return EnsembleResult(status, peak_abs, peak_rel, y_end, rows, nfev, nsteps,
                          traj if trajectories else None, elapsed)


def _dense_coefficients(props: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """a, b, W of the dense formulation for every run (as :class:`FastModel` builds them)."""
    from ..dynamics import exact

    a, b, W = [], [], []
    for p in props:
        arrays = ChainArrays(m=p[:, 0], I33=p[:, 1],
                             Ip=np.stack([p[:, 2:4], p[:, 3:5]], axis=1),
                             l=p[:, 5:7], c=p[:, 7:9], k=p[:, 9], d=p[:, 10], omega=0.0)
        pm = exact.PlanarModel.from_arrays(arrays)
        a.append(pm.a)
        b.append(pm.b)
        W.append(pm.W)
    return (np.ascontiguousarray(np.stack(a)), np.ascontiguousarray(np.stack(b)),
            np.ascontiguousarray(np.stack(W)))

"""Compiled kernels for speed and scale (numba, cached on disk).

- :func:`integrate` / :func:`solve`: DOP853 in compiled code on the exact planar model, the
  engine of ``chainsat.simulate(..., backend="compiled")``; run in chunks of about 0.1 s so
  interrupts are honoured and progress is reported (the loop itself, generic over the
  right-hand side, is :mod:`chainsat.fast.integrator`).
- :class:`FastModel` / :class:`FastData` / :func:`rhs`: one right-hand-side evaluation with a
  preallocated workspace (O(N) articulated-body recursion or the O(N^2) coefficient form).
- :func:`lowest_modes`: the lowest modes of long chains from a sparse banded eigenproblem.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from .. import numba_cache as _cache  # noqa: F401 (``chainsat.fast._cache``, as before)
from ..errors import ModelError, shorten
from ..model import ChainArrays, finite_array
from ..numba_cache import CACHE_DIR  # before any kernel module is imported
from .workspace import DENSE_MAX_BODIES, FORMULATIONS, FastData, FastModel, rhs

if TYPE_CHECKING:
    from .integrator import RunResult

__all__ = [
    "CACHE_DIR",
    "DENSE_MAX_BODIES",
    "FORMULATIONS",
    "FastData",
    "FastModel",
    "integrate",
    "lowest_modes",
    "rhs",
    "solve",
]

def _vector(name: str, value: object, n: int) -> np.ndarray:
    if value is None:
        return np.zeros(n)
    return np.ascontiguousarray(finite_array(name, value, n, "N m"))


def integrate(
    arrays: ChainArrays,
    y0: np.ndarray,
    t_eval: np.ndarray,
    rtol: float = 1e-10,
    atol: float | np.ndarray = 1e-12,
    quadratic: bool = True,
    body_torque_const: np.ndarray | None = None,
    hinge_torque_const: np.ndarray | None = None,
    *,
    formulation: str = "auto",
    max_steps: int = 10_000_000,
) -> tuple[np.ndarray, int, str]:
    """Integrate the exact planar model with a compiled DOP853 loop.

    Parameters
    ----------
    arrays : ChainArrays
        The chain (``Spacecraft.arrays``).
    y0 : (2n,) array
        Initial state [theta (absolute rad), dtheta/dt (rad/s)] at ``t_eval[0]``.
    t_eval : (nt,) array
        Strictly increasing output times, s; integration runs from ``t_eval[0]`` to
        ``t_eval[-1]`` and the outputs are interpolated (7th order) exactly at them.
    rtol, atol : float (atol may be a (2n,) array)
        Tolerances as in ``scipy.integrate.solve_ivp``.
    quadratic : bool
        Keep the centripetal rate terms (exact model); ``False`` is the paper's Eq. (45).
    body_torque_const, hinge_torque_const : (n,) arrays or None
        Constant body torques G_E^p and hinge torques G_H^(n-1,n) (index 0 ignored), N m.
    formulation : {"auto", "recursive", "dense"}
        O(N) articulated-body recursion or the O(N^2) coefficient form; ``"auto"`` picks by
        size (dense up to :data:`DENSE_MAX_BODIES` bodies).
    max_steps : int
        Give up after this many accepted steps.

    Returns
    -------
    y : (nt, 2n) array
        States at ``t_eval``; on failure only the rows reached (fewer than nt).
    status : int
        0 on success; -1 step size too small, -2 too many steps, -3 non-finite state,
        -4 interrupted (Ctrl-C), -5 arithmetic fault in the right-hand side.
    message : str
    """
    res = solve(arrays, y0, t_eval, rtol, atol, quadratic, body_torque_const,
                hinge_torque_const, formulation=formulation, max_steps=max_steps)
    message = res.message
    if res.status != 0:
        rows = len(res.y)
        reached = t_eval[rows - 1] if rows > 0 else t_eval[0]
        message = f"{message} (stopped after output t = {reached:.6g} s)"
    return res.y, res.status, message


def solve(
    arrays: ChainArrays,
    y0: np.ndarray,
    t_eval: np.ndarray,
    rtol: float = 1e-10,
    atol: float | np.ndarray = 1e-12,
    quadratic: bool = True,
    body_torque_const: np.ndarray | None = None,
    hinge_torque_const: np.ndarray | None = None,
    *,
    formulation: str = "auto",
    max_steps: int = 10_000_000,
    progress: Callable[[float], None] | None = None,
    chunk_seconds: float = 0.1,
) -> RunResult:
    """:func:`integrate` with the whole outcome, a progress callback and the chunk length.

    Parameters
    ----------
    arrays, y0, t_eval, rtol, atol, quadratic, body_torque_const, hinge_torque_const, \
formulation, max_steps
        As in :func:`integrate`.
    progress : callable, optional
        ``progress(t)`` (t in s) after every chunk.
    chunk_seconds : float
        Compute time of one chunk, s: Ctrl-C waits at most about this long.

    Returns
    -------
    chainsat.fast.integrator.RunResult
        Outputs, status, message, the time and state reached, evaluation counts. A
        KeyboardInterrupt ends the run with status -4 and the rows computed (not raised).
    """
    from .integrator import planar_rhs, run

    n = arrays.n
    y0 = np.asarray(y0, dtype=float)
    if y0.shape != (2 * n,):
        raise ModelError("y0", shorten(y0.tolist()),
                         f"must have shape ({2 * n},): [theta, dtheta/dt]")
    if not np.all(np.isfinite(y0)):
        raise ModelError("y0", shorten(y0.tolist()), "must be finite")
    t_eval = np.ascontiguousarray(t_eval, dtype=float)
    if t_eval.ndim != 1 or t_eval.size < 1 or not np.all(np.isfinite(t_eval)):
        raise ModelError("t_eval", shorten(t_eval.tolist()),
                         "must be a non-empty 1-D array of finite s")
    if np.any(np.diff(t_eval) <= 0.0):
        raise ModelError("t_eval", shorten(t_eval.tolist()), "must be strictly increasing")
    if not (rtol > 0.0 and np.isfinite(rtol)):
        raise ModelError("rtol", rtol, "must be a positive number")
    atol_v = np.broadcast_to(np.asarray(atol, dtype=float), (2 * n,)).copy()
    if np.any(atol_v < 0.0) or not np.all(np.isfinite(atol_v)):
        raise ModelError("atol", shorten(atol), "must be >= 0 and finite")
    bt = _vector("body_torque", body_torque_const, n)
    ht = _vector("hinge_torque", hinge_torque_const, n).copy()
    ht[0] = 0.0
    model = FastModel.from_arrays(arrays, formulation)
    data = model.create_data()
    dense = model.formulation == "dense"
    args = (dense, model.props, model.omega, data.ws, model.a, model.b, model.W, data.Mw, bt,
            ht, bool(quadratic))
    # first chunk from a cost model (~40 ns per body per evaluation), later ones from its time
    first = int(chunk_seconds / (4e-8 * (n * n if dense else n) + 3e-7))
    return run(planar_rhs, args, y0, t_eval, float(rtol), atol_v, max_steps=int(max_steps),
               progress=progress, chunk_seconds=chunk_seconds, first_budget=first)


def lowest_modes(*args, **kwargs):
    """See :func:`chainsat.fast.sparse_modes.lowest_modes`."""
    from .sparse_modes import lowest_modes as _lm

    return _lm(*args, **kwargs)

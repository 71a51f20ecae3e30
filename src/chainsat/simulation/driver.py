"""The integrator drivers every simulation runs through, whatever its dynamics.

:func:`_run_scipy` steps a SciPy solver over any right-hand side ``f(t, y)``; the compiled
loop over a kernel and its argument tuple is :func:`chainsat.fast.integrator.run`, driven
here by :func:`run_compiled` for every :class:`~chainsat.dynamics.system.Dynamics` that
compiles its right-hand side (planar or three-dimensional alike). Both return
``(t, y, status, message)`` with ``t`` possibly short (a failed or interrupted run keeps the
samples computed and the state reached).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from scipy import integrate as spi

from ..errors import SimulationError
from ..model import Spacecraft

if TYPE_CHECKING:
    from ..dynamics.system import CompiledRHS

METHODS = {"DOP853": spi.DOP853, "RK45": spi.RK45, "RK23": spi.RK23, "Radau": spi.Radau,
           "BDF": spi.BDF, "LSODA": spi.LSODA}


class _NonFinite(ArithmeticError):
    """The right-hand side produced a non-finite value."""


def _format_state(sc: Spacecraft, y: np.ndarray) -> str:
    n = sc.n_bodies
    if len(y) != 2 * n:  # three-dimensional layout
        with np.printoptions(precision=6, threshold=12, linewidth=10**9):
            return f"state y = {np.asarray(y)}"
    with np.printoptions(precision=6, suppress=False, linewidth=10**9, threshold=12):
        return (f"phi_abs_deg = {np.degrees(y[:n])}, "
                f"dphi_abs_dtheta = {y[n:] / sc.orbit.rate}")


def _progress_bar(enabled: bool | None, total_orbits: float):
    auto = enabled is None
    if enabled is None:
        enabled = bool(getattr(sys.stderr, "isatty", lambda: False)())
    if not enabled:
        return None
    from tqdm import tqdm

    # in auto mode, runs shorter than half a second never show a bar
    return tqdm(total=round(total_orbits, 4), unit="orbit", file=sys.stderr, leave=False,
                delay=0.5 if auto else 0.0,
                bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} orbits [{elapsed}<{remaining}]")


def _run_scipy(fun: Callable[[float, np.ndarray], np.ndarray], y0: np.ndarray,
               t_eval: np.ndarray, method: str, rtol: float, atol: np.ndarray,
               max_step: float, progress: bool | None, sc: Spacecraft,
               max_steps: int = 10_000_000) -> tuple[np.ndarray, np.ndarray, str, str]:
    """Drive the solver step by step; returns (t, y, status, message) with t possibly short."""
    omega = sc.orbit.rate
    t_end = float(t_eval[-1])
    ys = np.empty((len(t_eval), len(y0)))
    count = int(np.searchsorted(t_eval, 0.0, side="right"))
    ys[:count] = y0
    last_t, last_y = 0.0, np.array(y0)
    status, message = "complete", f"integrated to {t_end * omega / (2 * np.pi):.6g} orbits"
    bar = _progress_bar(progress, t_end * omega / (2 * np.pi))
    try:
        solver = METHODS[method](fun, 0.0, y0, t_end, rtol=rtol, atol=atol, max_step=max_step)
        steps = 0
        while solver.status == "running":
            steps += 1
            if steps > max_steps:
                raise SimulationError(
                    f"more than {max_steps} steps (is the problem stiff? try method='Radau' "
                    "or 'BDF', or looser tolerances)")
            step_message = solver.step()
            if solver.status == "failed":
                raise SimulationError(f"the {method} solver failed: {step_message}")
            if not np.all(np.isfinite(solver.y)):
                raise _NonFinite(f"the state became non-finite at t = {solver.t:.9g} s")
            stop = int(np.searchsorted(t_eval, solver.t, side="right"))
            if stop > count:
                ys[count:stop] = solver.dense_output()(t_eval[count:stop]).T
                count = stop
            if bar is not None:
                bar.update((solver.t - last_t) * omega / (2 * np.pi))
            last_t, last_y = float(solver.t), np.array(solver.y)
    except KeyboardInterrupt:
        status = "interrupted"
        message = "interrupted (Ctrl-C)"
    except (SimulationError, ArithmeticError, np.linalg.LinAlgError, ValueError) as err:
        status = "failed"
        message = str(err)
    finally:
        if bar is not None:
            bar.close()
    t_out, y_out = t_eval[:count], ys[:count]
    if status != "complete":
        if last_t > (t_out[-1] if count else -1.0):
            t_out = np.append(t_out, last_t)
            y_out = np.vstack([y_out, last_y])
        message = (f"{message}; stopped at t = {last_t:.9g} s "
                   f"({last_t * omega / (2 * np.pi):.6g} orbits) with {_format_state(sc, last_y)}"
                   f"; the result holds the {len(t_out)} samples computed up to then")
    return t_out, y_out, status, message


def run_compiled(kernel: CompiledRHS, y0: np.ndarray, t_eval: np.ndarray, rtol: float,
                 atol: np.ndarray, max_steps: int, progress: bool | None, sc: Spacecraft
                 ) -> tuple[np.ndarray, np.ndarray, str, str]:
    """The compiled DOP853 loop (:func:`chainsat.fast.integrator.run`) over the right-hand
    side a :class:`~chainsat.dynamics.system.Dynamics` compiled
    (:meth:`~chainsat.dynamics.system.Dynamics.compiled_rhs`), from the state ``y0`` at t = 0
    to the output times; returns (t, y, status, message) as :func:`_run_scipy` does."""
    from ..fast import integrator as fi

    omega = sc.orbit.rate
    bar = _progress_bar(progress, float(t_eval[-1]) * omega / (2 * np.pi))
    shown = [0.0]

    def advance(t: float) -> None:
        done = t * omega / (2 * np.pi)
        bar.update(done - shown[0])
        shown[0] = done

    size = kernel.size
    y_start = np.ascontiguousarray(np.concatenate([y0, kernel.extra_state]), dtype=float)
    atol = np.concatenate([np.broadcast_to(np.asarray(atol, dtype=float), (size,)),
                           kernel.extra_atol])
    # the loop starts at its first output time: the state is given at t = 0
    shift = int(t_eval[0] > 0.0)
    grid = np.concatenate([[0.0], t_eval]) if shift else np.ascontiguousarray(t_eval)
    try:
        res = fi.run(kernel.rhs, kernel.args, y_start, grid, float(rtol), atol,
                     max_steps=int(max_steps), progress=None if bar is None else advance,
                     first_budget=kernel.first_budget)
    finally:
        if bar is not None:
            bar.close()
    y = np.asarray(res.y, dtype=float)[shift:, :size]
    y_last = np.asarray(res.y_last, dtype=float)[:size]
    good = len(y)
    if res.status == fi.OK:
        return t_eval, y, "complete", f"integrated (compiled backend): {res.message}"
    t_out = t_eval[:good]
    status = "interrupted" if res.status == fi.INTERRUPTED else "failed"
    if res.t > (t_out[-1] if good else -1.0) and (status == "interrupted"
                                                  or np.all(np.isfinite(y_last))):
        t_out = np.append(t_out, res.t)  # keep the state reached
        y = np.vstack([y, y_last]) if good else y_last[None, :]
    if status == "interrupted":
        what = "interrupted"
    else:
        msg = res.message
        if res.status == fi.TOO_MANY_STEPS:
            msg = f"more than {max_steps} steps (is the problem stiff? try method='Radau'); {msg}"
        elif res.status == fi.ARITHMETIC:
            msg = (f"{msg} Check the inputs for extreme values (masses, lengths, torques, "
                   "tolerances)")
        what = f"compiled backend failed (status {res.status}: {msg})"
    return (t_out, y, status,
            f"{what}; stopped at t = {res.t:.9g} s ({res.t * omega / (2 * np.pi):.6g} "
            f"orbits) with {_format_state(sc, y_last)}; the result holds the "
            f"{len(t_out)} samples computed up to then")

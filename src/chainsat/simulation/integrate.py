"""Time simulation of the chain, planar or three-dimensional: :func:`simulate`.

The equations come from :func:`chainsat.dynamics.system.dynamics_of`; this module integrates
them and assembles the result. For the planar chain (the paper's variables):

Internally every model integrates the state y = [theta (absolute angles phi_0p, rad),
dtheta/dt (rad/s)], either with a SciPy ODE solver driven step by step, so that a failure, a
non-finite state or Ctrl-C keeps what was computed up to then, or (``backend="compiled"``, the
default choice of ``backend="auto"`` for the exact and paper models with constant torques) with
the compiled DOP853 loop of :func:`chainsat.fast.integrate` (see ``docs/simulation.md``).
Post-processing (accelerations, Jacobi integral) is O(N) per sample for exact and paper.

Models (the ``model`` argument):

``paper``
    Eq. (45): the nonlinear equations without the terms quadratic in the relative rates. By
    default integrated as ``exact.accelerations(quadratic=False)``, which equals Eq. (45) to
    round-off and is ~45 times faster than the literal O(N^3) transcription;
    ``paper_route="literal"`` integrates :func:`chainsat.dynamics.paper.eq45_matrices` itself.
``exact``
    All rate terms kept, gravity-gradient field (:mod:`chainsat.dynamics.exact`).
``inverse-square``
    The exact point-mass field on every body at its true position
    (:mod:`chainsat.dynamics.inverse_square`); needs the orbit radius.
``linear``
    Eq. (57) (with hinge springs, dampers and gyroscopic terms of :func:`chainsat.linearize`)
    about the equilibrium phi_eq, integrated, or (``linear_solution="modal"``) by modal
    superposition in closed form (:mod:`chainsat.simulation.modal_response`).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, get_args

import numpy as np

from ..dynamics import exact
from ..dynamics.planar_equations import PlanarEquations, planar_equations
from ..dynamics.system import PlanarDynamics
from ..errors import ModelError, SimulationError
from ..model import InitialState, Spacecraft, SpatialInitialState, finite_array
from .base import SimulationResult
from .driver import (  # noqa: F401 (METHODS, _progress_bar: the names callers knew)
    METHODS,
    _format_state,
    _NonFinite,
    _progress_bar,
    _run_scipy,
    run_compiled,
)
from .inputs import TorqueInput, torque_input
from .options import MAX_SAMPLES, Inputs, OutputTimes, Solver  # noqa: F401 (MAX_SAMPLES: re-export)
from .options import time_grid as _time_grid  # noqa: F401 (the name callers knew)
from .result import PlanarSimulationResult

if TYPE_CHECKING:
    from .spatial_result import SpatialSimulationResult

#: The planar equations of a model (:func:`chainsat.dynamics.planar_equations.planar_equations`).
build_system = planar_equations
_System = PlanarEquations

ModelName = Literal["paper", "exact", "inverse-square", "linear"]
Backend = Literal["auto", "scipy", "compiled"]
Formulation = Literal["auto", "recursive", "dense"]
Method = Literal["DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA"]
MODELS: tuple[str, ...] = get_args(ModelName)
BACKENDS: tuple[str, ...] = get_args(Backend)
FORMULATIONS: tuple[str, ...] = get_args(Formulation)
#: Largest (chunk, n, n) array the batched O(N^2) post-processing builds at once, bytes.
CHUNK_BYTES = 50_000_000

Accel = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def _given_state(sc: Spacecraft, phi0: object, dphi0: object, absolute: bool,
                 rate_unit: str, names: tuple[str, str] = ("phi0", "dphi0")
                 ) -> InitialState | None:
    """The explicitly given initial state as an InitialState (rates in d/dtheta), or None;
    ``names`` name the two fields in messages."""
    n = sc.n_bodies
    if rate_unit not in ("dtheta", "rad/s"):
        raise ModelError("rate_unit", rate_unit, "must be 'dtheta' or 'rad/s'")
    if phi0 is None and dphi0 is None:
        return None
    phi = np.zeros(n) if phi0 is None else finite_array(names[0], phi0, n)
    rate = np.zeros(n) if dphi0 is None else finite_array(names[1], dphi0, n)
    if rate_unit == "rad/s":
        rate = rate / sc.orbit.rate
    return InitialState(tuple(float(x) for x in phi), tuple(float(x) for x in rate),
                        bool(absolute))


def initial_state(sc: Spacecraft, phi0: object = None, dphi0: object = None,
                  absolute: bool = False, rate_unit: str = "dtheta") -> tuple[np.ndarray,
                                                                               np.ndarray]:
    """Initial relative angles (rad) and relative rates (rad/s).

    Parameters
    ----------
    sc : Spacecraft
        Supplies the defaults (``sc.initial``, else rest at phi = 0).
    phi0 : (n,) array, optional
        Angles in rad: relative phi_p, or absolute phi_0p if ``absolute``.
    dphi0 : (n,) array, optional
        Rates, relative or absolute like ``phi0``; in d/dtheta (``rate_unit="dtheta"``,
        dimensionless, the paper's phi') or rad/s (``rate_unit="rad/s"``). Zero if omitted.
    absolute : bool
        Whether the given ``phi0``/``dphi0`` are absolute angles from the local vertical.
    rate_unit : str
        ``dtheta`` or ``rad/s``.
    """
    n = sc.n_bodies
    state = _given_state(sc, phi0, dphi0, absolute, rate_unit)
    if state is None:
        state = sc.initial
    if state is None:
        return np.zeros(n), np.zeros(n)
    if isinstance(state, SpatialInitialState):  # quaternions about t3 (in the orbit plane)
        y = PlanarDynamics(sc).initial_state()
        return np.diff(y[:n], prepend=0.0), np.diff(y[n:], prepend=0.0)
    phi, rate = state.relative()
    return phi, rate * sc.orbit.rate


def _fast_module():
    """:mod:`chainsat.fast`, or None if it cannot be imported (numba missing)."""
    try:
        from .. import fast  # type: ignore[attr-defined]
    except ImportError:
        return None
    return fast


def choose_backend(backend: str, model: str, method: str, body: TorqueInput,
                   hinge: TorqueInput, *, paper_route: str = "lagrange",
                   linear_solution: str = "integrate", max_step: float = np.inf,
                   progress: bool | None = None) -> str:
    """The backend ``backend="auto"`` stands for (others are returned unchanged).

    ``compiled`` when the model is ``exact`` or ``paper`` (Lagrange route), the method is
    DOP853, the body and hinge torques are None or constant, no ``max_step`` is set and
    :mod:`chainsat.fast` imports (the compiled loop reports progress after every chunk);
    ``scipy`` otherwise (time-varying or feedback inputs, other methods, the inverse-square
    and linear models, the literal paper route).
    """
    if backend != "auto":
        return backend
    ok = (model == "exact" or (model == "paper" and paper_route == "lagrange"))
    ok = ok and method == "DOP853" and body.is_constant and hinge.is_constant
    ok = ok and not math.isfinite(max_step)
    ok = ok and linear_solution == "integrate"
    return "compiled" if ok and _fast_module() is not None else "scipy"


def _run_compiled(dyn: PlanarDynamics, y0: np.ndarray, t_eval: np.ndarray, rtol: float,
                  atol: np.ndarray, body: TorqueInput, hinge: TorqueInput,
                  formulation: str = "auto", max_steps: int = 10_000_000,
                  progress: bool | None = None) -> tuple[np.ndarray, np.ndarray, str, str]:
    """The planar chain through the one compiled driver (:func:`.driver.run_compiled`)."""
    if _fast_module() is None:
        raise ModelError("backend", "compiled",
                         "chainsat.fast is not available (numba missing); use backend='scipy'")
    if dyn.model not in ("exact", "paper"):
        raise ModelError("backend", "compiled",
                         f"supports the 'exact' and 'paper' models, not {dyn.model!r}")
    if not (body.is_constant and hinge.is_constant):
        raise ModelError("backend", "compiled",
                         "supports constant torques only; use backend='scipy' for callables")
    kernel = dyn.compiled_rhs(body.value, hinge.value, formulation=formulation)
    if kernel is None:
        raise ModelError("backend", "compiled", "the literal paper route has no compiled "
                         "kernel; use paper_route='lagrange' or backend='scipy'")
    return run_compiled(kernel, y0, t_eval, rtol, atol, max_steps, progress, dyn.spacecraft)


#: The keywords :func:`simulate` took before its option objects, and what replaces each.
LEGACY_KEYWORDS: dict[str, str] = {
    "orbits": "times", "samples_per_orbit": "times", "t_eval": "times",
    "phi0": "initial", "dphi0": "initial", "absolute": "initial", "rate_unit": "initial",
    "body_torque": "inputs", "hinge_torque": "inputs",
    "rtol": "solver", "atol": "solver", "method": "solver", "backend": "solver",
    "formulation": "solver", "max_step": "solver", "max_steps": "solver",
}
_REPLACEMENT = {
    "times": "times=OutputTimes(orbits, samples_per_orbit, t)",
    "initial": "initial=InitialState(phi, dphi_dtheta, absolute)",
    "inputs": "inputs=Inputs(body_torque, hinge_torque)",
    "solver": "solver=Solver(method, rtol, atol, max_steps, backend, max_step, formulation)",
}
Initial = InitialState | SpatialInitialState | np.ndarray


@dataclass(frozen=True)
class _Request:
    """One call's settings in normal form (the option objects, the explicit initial state)."""

    times: OutputTimes
    solver: Solver
    inputs: Inputs
    initial: Initial | None


def _request(sc: Spacecraft, times: object, initial: object, inputs: object, solver: object,
             legacy: dict[str, object], caller: str = "simulate") -> _Request:
    """The option objects of a :func:`simulate` call, the deprecated keywords mapped onto them
    (with one DeprecationWarning that names the replacements)."""
    unknown = sorted(set(legacy) - set(LEGACY_KEYWORDS))
    if unknown:
        raise TypeError(f"{caller}() got an unexpected keyword argument {unknown[0]!r}")
    groups = {LEGACY_KEYWORDS[k] for k in legacy}
    if legacy:
        note = (" (its rates are d/dtheta: divide rad/s by sc.orbit.rate)"
                if legacy.get("rate_unit") == "rad/s" else "")
        warnings.warn(f"{caller}({', '.join(f'{k}=' for k in legacy)}) is deprecated; pass "
                      + "; ".join(_REPLACEMENT[g] for g in sorted(groups)) + note,
                      DeprecationWarning, stacklevel=3)
    for group, given in (("initial", initial), ("inputs", inputs), ("solver", solver)):
        if group in groups and given is not None:
            raise TypeError(f"{caller}() got both {group}= and the keywords it replaces ("
                            + ", ".join(k for k in legacy if LEGACY_KEYWORDS[k] == group) + ")")
    if isinstance(times, OutputTimes):
        if "times" in groups:
            raise TypeError(f"{caller}() got both times=OutputTimes(...) and "
                            + ", ".join(k for k in legacy if LEGACY_KEYWORDS[k] == "times"))
        out_times = times
    else:
        if times is not None and "orbits" in legacy:
            raise TypeError(f"{caller}() got the duration twice (times and orbits=)")
        orbits = legacy.get("orbits", 10.0) if times is None else times
        if isinstance(orbits, bool) or not isinstance(orbits, int | float | np.number):
            raise ModelError("times", orbits, "must be an OutputTimes or a number of orbits > 0")
        t_eval = legacy.get("t_eval")
        out_times = OutputTimes(float(orbits), legacy.get("samples_per_orbit", 200),  # type: ignore[arg-type]
                                None if t_eval is None else t_eval)  # type: ignore[arg-type]
    if "solver" in groups:
        solver = Solver(**{k: v for k, v in legacy.items()  # type: ignore[arg-type]
                           if LEGACY_KEYWORDS[k] == "solver"})
    elif solver is None:
        solver = Solver()
    elif not isinstance(solver, Solver):
        raise ModelError("solver", type(solver).__name__, "must be a chainsat.Solver")
    if "inputs" in groups:
        inputs = Inputs(legacy.get("body_torque"), legacy.get("hinge_torque"))
    elif inputs is None:
        inputs = Inputs()
    elif not isinstance(inputs, Inputs):
        raise ModelError("inputs", type(inputs).__name__, "must be a chainsat.Inputs")
    if "initial" in groups:
        initial = _given_state(sc, legacy.get("phi0"), legacy.get("dphi0"),
                               bool(legacy.get("absolute", False)),
                               str(legacy.get("rate_unit", "dtheta")))
    elif isinstance(initial, InitialState):
        initial = _given_state(sc, initial.phi, initial.dphi_dtheta, initial.absolute,
                               "dtheta", names=("initial.phi", "initial.dphi_dtheta"))
    elif initial is not None and not isinstance(initial, SpatialInitialState | np.ndarray):
        raise ModelError("initial", type(initial).__name__, "must be an InitialState, a "
                         "SpatialInitialState or a state vector (three-dimensional layout)")
    return _Request(out_times, solver, inputs, initial)  # type: ignore[arg-type]


def simulate(
    sc: Spacecraft,
    times: OutputTimes | float | None = None,
    model: ModelName = "exact",
    *,
    initial: Initial | None = None,
    inputs: Inputs | None = None,
    solver: Solver | None = None,
    progress: bool | None = None,
    spatial: bool | None = None,
    paper_route: Literal["lagrange", "literal"] = "lagrange",
    linear_solution: Literal["integrate", "modal"] = "integrate",
    **deprecated: Any,
) -> SimulationResult:
    """Integrate the equations of the chain from an initial state.

    One entry point for the planar chain and the three-dimensional model: models that need
    three dimensions (:attr:`Spacecraft.needs_3d`: hinges other than revolute about t3,
    out-of-plane geometry or initial state), ``spatial=True`` or a three-dimensional
    ``initial`` are integrated by :func:`chainsat.simulation.spatial.simulate_spatial` (roll,
    pitch and yaw) and return a :class:`SpatialSimulationResult`; the planar chain, its
    special case, keeps the paper's routes (Eq. 45, Eq. 57) and returns a
    :class:`SimulationResult`. Settings that belong together come as small option objects
    (:mod:`chainsat.simulation.options`), as in diffrax, so the signature stays short as the
    model grows: when to sample, how to integrate, what acts, where to start. The model and
    its route (``paper_route``, ``linear_solution``) stay plain arguments: they choose the
    equations, not their numerics.

    Parameters
    ----------
    sc : Spacecraft
    times : OutputTimes or float, optional
        Duration and output sampling; a number is a duration in orbits at the default 200
        samples per orbit. Default ``OutputTimes()`` (10 orbits).
    model : str
        ``paper`` (Eq. 45), ``exact``, ``inverse-square`` or ``linear`` (Eq. 57); see
        ``docs/simulation.md`` for the four side by side. The three-dimensional model is
        ``exact`` or ``inverse-square``.
    initial : InitialState, SpatialInitialState or array, optional
        The initial state; default ``sc.initial`` (else rest at phi = 0). An
        :class:`~chainsat.model.InitialState` gives angles (rad, relative or absolute) and
        rates in d/dtheta; a :class:`~chainsat.model.SpatialInitialState` or a state vector in
        the layout of :mod:`chainsat.dynamics.coordinates` selects the three-dimensional
        model.
    inputs : Inputs, optional
        Applied body and hinge torques (:class:`~chainsat.simulation.options.Inputs`), N m;
        the model's hinge springs and dampers act in addition. Planar: per body (n,) and per
        hinge O_1..O_N (N values, or n with entry 0 zero, else ``ModelError``), constants,
        ``f(t)`` or feedback ``f(t, phi, dphi)`` (relative phi in rad, dphi in rad/s), checked
        at t = 0 before integrating and evaluated again at the output samples to record the
        applied torques (so they should keep no internal state). Three-dimensional: (n, 3) in
        body components and one value per hinge degree of freedom, constants or ``f(t, y)``.
    solver : Solver, optional
        Method, tolerances, step limits and backend
        (:class:`~chainsat.simulation.options.Solver`; default DOP853, rtol 1e-10, atol
        1e-12). ``backend="auto"`` picks the compiled O(N) DOP853 loop for the exact and paper
        (Lagrange route) models with constant torques and no ``max_step`` (see
        :func:`choose_backend`); the backend used is recorded in
        ``result.settings["backend"]`` (the request in ``backend_requested``).
    progress : bool or None
        Progress bar on stderr; None shows it only when stderr is a terminal.
    spatial : bool, optional
        Force the three-dimensional model (True) for a planar spacecraft.
    paper_route : str
        For ``model="paper"``: ``lagrange`` (default, fast, equal to Eq. 45 to round-off) or
        ``literal`` (the paper's Eq. 45 matrices, ~45 times slower).
    linear_solution : str
        For ``model="linear"``: ``integrate`` or ``modal`` (closed-form modal superposition;
        constant torques only).
    **deprecated
        The keywords of earlier versions (``orbits``, ``samples_per_orbit``, ``t_eval``,
        ``phi0``, ``dphi0``, ``absolute``, ``rate_unit``, ``body_torque``, ``hinge_torque``,
        ``rtol``, ``atol``, ``method``, ``backend``, ``formulation``, ``max_step``,
        ``max_steps``) still work: they are mapped onto the option objects, with a
        DeprecationWarning naming the replacement (:data:`LEGACY_KEYWORDS`).

    Returns
    -------
    SimulationResult
        A :class:`~chainsat.simulation.result.PlanarSimulationResult` (the paper's variables)
        or a :class:`SpatialSimulationResult`; both offer the three-dimensional view
        (``quaternion``, ``euler_deg``, ``omega_body``, ``hinge_loads()``, ``jacobi()``) and
        keep the :class:`~chainsat.dynamics.system.Dynamics` that made them.
        Its ``spacecraft`` is ``sc`` with the initial state actually used: ``sc`` itself if
        no ``initial`` is given, else ``sc.with_initial`` of it (rates in d/dtheta), so that
        the exported ``spacecraft_toml`` reproduces the run. ``complete=False``
        (``status="interrupted"``) if Ctrl-C stopped the run: the samples computed up to then
        are returned.

    Raises
    ------
    ModelError
        Bad arguments (one line naming the field, the value and the rule).
    SimulationError
        The integration failed (solver failure, singular mass matrix, non-finite state); the
        message names the time and the state, and ``err.partial`` is the result up to then,
        marked ``complete=False``, ``status="failed"``.

    Examples
    --------
    >>> from chainsat import OutputTimes, Solver, Inputs, InitialState
    >>> res = simulate(sc, OutputTimes(orbits=2, samples_per_orbit=100),
    ...                initial=InitialState(phi=(0.01,) * sc.n_bodies,
    ...                                     dphi_dtheta=(0.0,) * sc.n_bodies),
    ...                solver=Solver(rtol=1e-9))  # doctest: +SKIP
    """
    if model not in MODELS:
        raise ModelError("model", model, f"must be one of {', '.join(MODELS)}")
    if paper_route not in ("lagrange", "literal"):
        raise ModelError("paper_route", paper_route, "must be 'lagrange' or 'literal'")
    if linear_solution not in ("integrate", "modal"):
        raise ModelError("linear_solution", linear_solution, "must be 'integrate' or 'modal'")
    if linear_solution == "modal" and model != "linear":
        raise ModelError("linear_solution", linear_solution,
                         f"applies to the linear model, not to {model!r}")
    req = _request(sc, times, initial, inputs, solver, deprecated)
    n = sc.n_bodies
    if (isinstance(req.initial, np.ndarray) and req.initial.shape == (2 * n,) and not spatial
            and not sc.needs_3d):
        # the planar dynamics' own state [phi_0p (rad), dphi_0p/dt (rad/s)] (its length 2n
        # is never that of a three-dimensional layout, 2n + 5 for a planar chain)
        theta = np.asarray(req.initial, dtype=float)
        req = dataclasses.replace(req, initial=_given_state(
            sc, theta[:n], theta[n:], True, "rad/s", names=("initial", "initial")))
    if spatial is None:
        spatial = sc.needs_3d or isinstance(req.initial, SpatialInitialState | np.ndarray)
    if spatial:
        return _simulate_spatial(sc, model, req, progress, linear_solution)
    if isinstance(req.initial, SpatialInitialState | np.ndarray):
        raise ModelError("initial", type(req.initial).__name__, "is a three-dimensional state; "
                         "the planar model (spatial=False) takes an InitialState")
    return _simulate_planar(sc, model, req, progress, paper_route, linear_solution)


def _simulate_planar(sc: Spacecraft, model: str, req: _Request, progress: bool | None,
                     paper_route: str, linear_solution: str) -> PlanarSimulationResult:
    """The planar run of :func:`simulate` (the paper's variables)."""
    opts = req.solver
    method, rtol, atol, backend = opts.method, opts.rtol, opts.atol, opts.backend
    max_step, max_steps, formulation = opts.max_step, opts.max_steps, opts.formulation
    n = sc.n_bodies
    omega = sc.orbit.rate
    grid = req.times.grid(sc)
    if req.initial is not None:
        sc = sc.with_initial(req.initial)  # the exported model file reproduces this run
    phi, dphi = initial_state(sc)
    body = torque_input(req.inputs.body_torque, n, "body_torque")
    hinge = torque_input(req.inputs.hinge_torque, n, "hinge_torque")
    # Evaluate the inputs once at t = 0 so that a bad callable fails before integrating.
    body(0.0, phi, dphi)
    hinge(0.0, phi, dphi)
    dyn = PlanarDynamics(sc, model, paper_route)
    system = dyn.system
    requested = backend
    backend = choose_backend(backend, model, method, body, hinge, paper_route=paper_route,
                             linear_solution=linear_solution, max_step=max_step,
                             progress=progress)
    if requested == "auto" and model == "linear" and linear_solution == "modal":
        backend = "scipy"  # no integrator at all; recorded as the default one
    T = exact.relative_to_absolute(n)
    y0 = np.concatenate([T @ phi, T @ dphi])
    settings = {
        "model": model, "rtol": float(rtol), "atol": float(atol), "method": method,
        "backend": backend, "backend_requested": requested,
        "formulation": _formulation_used(formulation, n) if backend == "compiled" else "n/a",
        "paper_route": paper_route if model == "paper" else "n/a",
        "linear_solution": linear_solution if model == "linear" else "n/a",
        "body_torque_kind": body.kind, "hinge_torque_kind": hinge.kind,
        "initial_phi_rad": phi, "initial_dphi_rad_s": dphi,
        "angles_note": "phi: relative (Eq. 47); phi_abs: from the local vertical (phi_0p)",
        "quadratic_rate_terms": int(system.quadratic),
    }
    if model == "inverse-square":
        settings["gravity_field"] = "inverse-square point mass at each body's true position"
    elif model == "linear":
        settings["gravity_field"] = "gravity gradient, linearized about phi_eq"
        settings["phi_eq_rad"] = system.lin.phi_eq  # type: ignore[union-attr]
    else:
        settings["gravity_field"] = "gravity gradient (second-order expansion, Eq. 4)"

    # atol on angles in rad, on rates in rad per radian of orbit
    atol_vec = np.concatenate([np.full(n, atol), np.full(n, atol * omega)])
    if model == "linear" and linear_solution == "modal":
        from .modal_response import modal_solution

        if backend != "scipy":
            raise ModelError("backend", backend, "the modal solution needs no integrator")
        if not (body.is_constant and hinge.is_constant):
            raise ModelError("linear_solution", "modal",
                             "closed-form modal superposition needs constant torques")
        assert system.lin is not None
        x, dx = modal_solution(system.lin, grid, phi - system.lin.phi_eq, dphi,
                               np.concatenate([body.value, hinge.value[1:]]))
        y = np.hstack([(x + system.lin.phi_eq) @ T.T, dx @ T.T])
        t_out, status, message = grid, "complete", "closed-form modal superposition"
    elif backend == "compiled":
        t_out, y, status, message = _run_compiled(dyn, y0, grid, rtol, atol_vec, body, hinge,
                                                  formulation, max_steps, progress)
    else:
        def fun(t: float, yy: np.ndarray) -> np.ndarray:
            theta, dtheta = yy[:n], yy[n:]
            ph, dph = np.diff(theta, prepend=0.0), np.diff(dtheta, prepend=0.0)
            acc = system.accel(theta, dtheta, body(t, ph, dph), hinge(t, ph, dph))
            if not np.all(np.isfinite(acc)):
                raise _NonFinite(f"the accelerations were not finite at t = {t:.9g} s "
                                 f"(state {_format_state(sc, yy)})")
            return np.concatenate([dtheta, acc])

        t_out, y, status, message = _run_scipy(fun, y0, grid, method, rtol, atol_vec,
                                               max_step, progress, sc, max_steps)
    result = _assemble(dyn, t_out, y, body, hinge, status, message, settings)
    if status == "failed":
        raise SimulationError(f"simulation failed: {message}", partial=result)
    return result


def _formulation_used(formulation: str, n: int) -> str:
    fast = _fast_module()
    if fast is None:
        return formulation
    from ..fast.workspace import resolve_formulation

    return resolve_formulation(formulation, n)


def _chunks(nt: int, n: int) -> list[slice]:
    """Row blocks small enough that a (rows, n, n) float array stays within CHUNK_BYTES."""
    rows = max(1, CHUNK_BYTES // (8 * n * n))
    return [slice(s, min(s + rows, nt)) for s in range(0, nt, rows)]


def _fast_accelerations(sc: Spacecraft, quadratic: bool, y: np.ndarray, bt: np.ndarray,
                        ht: np.ndarray) -> np.ndarray | None:
    """Accelerations along the samples by the compiled O(N) recursion, or None without numba."""
    fast = _fast_module()
    if fast is None:
        return None
    from ..fast.kernels import accelerations_recursive

    fm = fast.FastModel.from_arrays(sc.arrays, "recursive")
    data = fm.create_data()
    n = sc.n_bodies
    acc = np.empty((len(y), n))
    bt = np.ascontiguousarray(np.broadcast_to(bt, (len(y), n)), dtype=float)
    ht = np.ascontiguousarray(np.broadcast_to(ht, (len(y), n)), dtype=float)
    accelerations_recursive(fm.props, fm.omega, data.ws, np.ascontiguousarray(y, dtype=float),
                            bt, ht, bool(quadratic), acc)
    return acc


def _assemble(dyn: PlanarDynamics, t: np.ndarray, y: np.ndarray, body: TorqueInput,
              hinge: TorqueInput, status: str, message: str,
              settings: dict) -> PlanarSimulationResult:
    """Post-process the samples: relative angles, applied torques, accelerations, Jacobi."""
    sc, system = dyn.spacecraft, dyn.system
    n = sc.n_bodies
    theta, dtheta = y[:, :n], y[:, n:]
    phi, dphi = np.diff(theta, axis=1, prepend=0.0), np.diff(dtheta, axis=1, prepend=0.0)
    nt = len(t)
    bt, ht, acc = np.zeros((nt, n)), np.zeros((nt, n)), np.full((nt, n), np.nan)
    jac = np.full(nt, np.nan)
    # exact/paper: O(N) per sample and (nt, n) memory (the compiled recursion, prefix sums)
    lagrange = system.name in ("exact", "paper") and system.route == "lagrange"
    for k in range(nt):
        try:
            bt[k] = body(t[k], phi[k], dphi[k])
            ht[k] = hinge(t[k], phi[k], dphi[k])
            if not lagrange:  # inverse-square, linear, literal paper: (n, n) per sample
                acc[k] = system.accel(theta[k], dtheta[k], bt[k], ht[k])
                jac[k] = system.jacobi(theta[k], dtheta[k])
        except (ArithmeticError, np.linalg.LinAlgError, ValueError):
            if status == "complete":
                raise
    if lagrange:
        fa = _fast_accelerations(sc, system.quadratic, y, bt, ht)
        if fa is None:  # no numba: the batched O(N^2) form, in bounded chunks
            fa = np.full((nt, n), np.nan)
            for sl in _chunks(nt, n):
                try:
                    fa[sl] = system.accel(theta[sl], dtheta[sl], bt[sl], ht[sl])
                except (ArithmeticError, np.linalg.LinAlgError, ValueError):
                    if status == "complete":
                        raise
        acc = fa
        if nt:
            jac = dyn.energy(y)
    springs = exact.spring_damper_torques(sc.arrays, phi, dphi)
    springs[:, 0] = 0.0
    return PlanarSimulationResult(
        t=t, phi=phi, dphi=dphi, phi_abs=theta, dphi_abs=dtheta, ddphi_abs=acc,
        body_torque=bt, hinge_torque=ht, spring_damper_torque=springs, model=system.name,
        message=message, spacecraft=sc, status=status, settings=settings, dynamics=dyn,
        jacobi_values=jac, jacobi_reference=dyn.energy_reference())


def _simulate_spatial(sc: Spacecraft, model: str, req: _Request, progress: bool | None,
                      linear_solution: str = "integrate") -> SpatialSimulationResult:
    """:func:`simulate`'s request mapped onto the three-dimensional simulation."""
    from .spatial import simulate_spatial

    if model not in ("exact", "inverse-square", "linear"):
        raise ModelError("model", model, "this spacecraft needs the three-dimensional model, "
                         "which is 'exact', 'inverse-square' or 'linear' (the paper's Eq. 45 "
                         "is planar)")
    y0 = None
    if isinstance(req.initial, InitialState):
        from ..dynamics.coordinates import StateLayout

        phi, rate = req.initial.relative()
        y0 = StateLayout.from_spacecraft(sc).from_planar(phi, rate * sc.orbit.rate)
    elif isinstance(req.initial, SpatialInitialState):
        sc = sc.with_initial(req.initial)  # type: ignore[arg-type]
    elif req.initial is not None:
        y0 = req.initial
    if model == "linear":
        res = _simulate_spatial_linear(sc, req, y0, linear_solution, progress)
    else:
        field = "inverse-square" if model == "inverse-square" else "gravity-gradient"
        res = simulate_spatial(sc, req.times, req.solver, field=field, y0=y0,
                               body_torque=req.inputs.body_torque,  # type: ignore[arg-type]
                               hinge_torque=req.inputs.hinge_torque,  # type: ignore[arg-type]
                               progress=progress)
    if res.status == "failed":  # as for the planar chain: the error carries the partial run
        raise SimulationError(f"simulation failed: {res.message}", partial=res)
    return res


def _simulate_spatial_linear(sc: Spacecraft, req: _Request, y0: np.ndarray | None,
                             linear_solution: str, progress: bool | None
                             ) -> SpatialSimulationResult:
    """The three-dimensional linear model (minimal coordinates about the equilibrium),
    integrated or by modal superposition; states kept as z = [x, v]
    (:class:`~chainsat.dynamics.system.SpatialLinearDynamics`)."""
    from ..dynamics.system import SpatialLinearDynamics
    from .spatial import _torque, applied, initial_state_spatial, sampled, spatial_initial
    from .spatial_result import SpatialSimulationResult

    if not sc.orbit.is_circular:
        raise ModelError("orbit.eccentricity", sc.orbit.eccentricity, "the linear model is "
                         "about the equilibrium of a circular orbit; use 'exact'")
    dyn = SpatialLinearDynamics(sc)
    lin = dyn.lin
    n, nh = sc.n_bodies, lin.n - 3
    grid = req.times.grid(sc)
    if y0 is not None and np.shape(y0) == (dyn.size,):  # the linear model's own z = [x, v]
        y0 = dyn.spatial_states(y0)
    y_start = initial_state_spatial(sc, dyn.spatial_model, y0)
    z0 = dyn.from_spatial_state(y_start)
    if y0 is not None:  # the exported model file reproduces this run
        sc = sc.with_initial(spatial_initial(dyn.layout, y_start))
        dyn = SpatialLinearDynamics(sc)
    bt, bt_const = _torque(req.inputs.body_torque, (n, 3), "body_torque")  # type: ignore[arg-type]
    ht, ht_const = _torque(req.inputs.hinge_torque, (nh,), "hinge_torque")  # type: ignore[arg-type]
    body_at = applied(bt, bt_const, (n, 3), "body_torque")
    hinge_at = applied(ht, ht_const, (nh,), "hinge_torque")
    body_at(0.0, y_start)  # a bad callable fails here, before integrating
    hinge_at(0.0, y_start)
    opts = req.solver
    if linear_solution == "modal":
        from .modal_response import modal_solution

        if not (bt_const and ht_const):
            raise ModelError("linear_solution", "modal",
                             "closed-form modal superposition needs constant torques")
        x, v = modal_solution(lin, grid, z0[:lin.n], z0[lin.n:], dyn.inputs_vector(bt, ht))
        t_out, z = grid, np.hstack([x, v])
        status, message = "complete", "closed-form modal superposition"
    else:
        def fun(t: float, zz: np.ndarray) -> np.ndarray:
            if bt_const and ht_const:
                return dyn.rhs(t, zz, bt, ht)
            yy = dyn.spatial_states(zz)  # callables see the full state, as in 'exact'
            return dyn.rhs(t, zz, body_at(t, yy), hinge_at(t, yy))

        atol = np.concatenate([np.full(lin.n, opts.atol),
                               np.full(lin.n, opts.atol * sc.orbit.rate)])
        t_out, z, status, message = _run_scipy(fun, z0, grid, opts.method, opts.rtol, atol,
                                               opts.max_step, progress, sc, opts.max_steps)
    settings = {"model": "linear-3d", "linear_solution": linear_solution,
                "method": opts.method if linear_solution == "integrate" else "n/a",
                "rtol": opts.rtol, "atol": opts.atol,
                "backend": "scipy" if linear_solution == "integrate" else "closed form",
                "state": "minimal coordinates and speeds about the equilibrium",
                "body_torque": "none" if req.inputs.body_torque is None else (
                    "constant" if bt_const else "callable"),
                "hinge_torque": "none" if req.inputs.hinge_torque is None else (
                    "constant" if ht_const else "callable")}
    # as the nonlinear three-dimensional run: a failed or interrupted run is returned marked
    return SpatialSimulationResult(spacecraft=sc, t=t_out, y=z, status=status,
                                   message=message, settings=settings, dynamics=dyn,
                                   model="linear",
                                   body_torque=sampled(body_at, bt_const, t_out,
                                                       dyn.spatial_states(z)),
                                   hinge_torque=sampled(hinge_at, ht_const, t_out,
                                                        dyn.spatial_states(z)))

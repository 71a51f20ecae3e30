"""Time simulation of the three-dimensional chain: :func:`simulate_spatial`.

The state is the layout of :mod:`chainsat.dynamics.coordinates` (quaternions for B0 and
spherical hinges, angles for revolute and universal hinges, and their speeds); the right-hand
side is the O(N) articulated-body recursion (:mod:`chainsat.dynamics.articulated`, compiled).
Settings that belong together are the small objects of :mod:`chainsat.simulation.options`,
shared with the planar run: :class:`Solver` (method and tolerances) and :class:`OutputTimes`
(duration and sampling).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..dynamics.coordinates import initial_state
from ..dynamics.spatial_model import SpatialModel
from ..dynamics.system import orbit_args  # noqa: F401 (the name callers knew)
from ..errors import ModelError
from ..model import Spacecraft, SpatialInitialState
from .options import OutputTimes, Solver
from .spatial_result import SpatialSimulationResult

__all__ = ["FIELDS", "OutputTimes", "Solver", "initial_state_spatial", "simulate_spatial"]

#: A torque input: None, a constant array, or ``f(t, y) -> array`` (t in s, y the state).
SpatialTorque = None | np.ndarray | Callable[[float, np.ndarray], np.ndarray]


def initial_state_spatial(sc: Spacecraft, model: SpatialModel,
                          y0: np.ndarray | None = None) -> np.ndarray:
    """The initial state: ``y0`` if given, else the model file's [initial], else rest at the
    vertical attitude (:func:`chainsat.dynamics.coordinates.initial_state`)."""
    return initial_state(sc, model.layout, y0)


def _torque(spec: SpatialTorque, shape: tuple[int, ...], name: str):
    if spec is None:
        return np.zeros(shape), True
    if callable(spec):
        return spec, False
    arr = np.asarray(spec, dtype=float)
    if arr.shape != shape or not np.all(np.isfinite(arr)):
        raise ModelError(name, f"shape {arr.shape}", f"must be finite, shape {shape}, N m")
    return arr, True


FIELDS = ("gravity-gradient", "inverse-square")


def simulate_spatial(sc: Spacecraft, times: OutputTimes | None = None,
                     solver: Solver | None = None, *, field: str = "gravity-gradient",
                     y0: np.ndarray | None = None,
                     body_torque: SpatialTorque = None, hinge_torque: SpatialTorque = None,
                     progress: bool | None = None,
                     environment: bool | None = None) -> SpatialSimulationResult:
    """Integrate the three-dimensional chain (roll, pitch and yaw of every body).

    Parameters
    ----------
    sc : Spacecraft
        Any hinge kinds and geometry; the planar chain is the special case.
    times : OutputTimes, optional
        Duration and sampling (default 10 orbits at 200 samples per orbit).
    solver : Solver, optional
        Method and tolerances (default DOP853, rtol 1e-10, atol 1e-12).
    field : {"gravity-gradient", "inverse-square"}
        The paper's second-order field (the ``exact`` model), or the exact point-mass field
        on every body at its true position (``inverse-square``; needs the orbit radius).
    y0 : array, optional
        Initial state in the layout of :mod:`chainsat.dynamics.coordinates`; default the model
        file's initial state.
    body_torque : (n, 3) array or callable ``f(t, y)``, optional
        External torque on each body about its mass centre, body components, N m.
    hinge_torque : (nv - 3,) array or callable ``f(t, y)``, optional
        Applied torque per hinge degree of freedom, N m (springs and dampers act besides).
    progress : bool, optional
        Progress bar on stderr (None: only on a terminal).
    environment : bool, optional
        The environment's loads in the loop (None, default: when the model's environment
        acts on it, :func:`chainsat.dynamics.load_field.active_sources`, and the run can take
        them, else off with one warning saying why): plate drag and solar pressure of the
        model's ``[[surface]]`` plates and the residual dipoles' torques, computed inside the
        compiled right-hand side from the kinematics and the environment sampled along the
        orbit (:mod:`chainsat.dynamics.load_field`); a circular orbit in the
        gravity-gradient field, compiled backend, constant torques. The result's hinge
        loads include the environment's loads (``environment_loads``).

    Returns
    -------
    SpatialSimulationResult
        Complete, or marked incomplete with what was computed (failure or Ctrl-C).
    """
    from ..dynamics.system import SpatialDynamics
    from .driver import _run_scipy, run_compiled

    times = times or OutputTimes()
    solver = solver or Solver()
    if field not in FIELDS:
        raise ModelError("field", field, f"must be one of {', '.join(FIELDS)}")
    dyn = SpatialDynamics(sc, "inverse-square" if field == "inverse-square" else "exact")
    mu = dyn.mu
    model = dyn.spatial_model
    lay = model.layout
    n, nh = lay.n, lay.nv - 3
    t_eval = times.grid(sc)
    y_init = initial_state_spatial(sc, model, y0)
    bt, bt_const = _torque(body_torque, (n, 3), "body_torque")
    ht, ht_const = _torque(hinge_torque, (nh,), "hinge_torque")
    body_at = applied(bt, bt_const, (n, 3), "body_torque")
    hinge_at = applied(ht, ht_const, (nh,), "hinge_torque")
    body_at(0.0, y_init)  # a bad callable fails here, before integrating
    hinge_at(0.0, y_init)
    orbit = sc.orbit
    if y0 is not None:  # the exported model file reproduces this run
        sc = sc.with_initial(spatial_initial(lay, y_init))

    def fun(t: float, y: np.ndarray) -> np.ndarray:
        return dyn.rhs(t, y, body_at(t, y), hinge_at(t, y))

    atol = np.full(lay.size, solver.atol)
    atol[lay.nq:] *= model.omega
    compiled_ok = bt_const and ht_const and solver.method == "DOP853"
    if solver.backend == "compiled" and not compiled_ok:
        raise ModelError("backend", "compiled", "applies to constant torques; use "
                         "backend='scipy'")
    backend = "compiled" if (solver.backend != "scipy" and compiled_ok) else "scipy"
    env = None
    if environment is None:
        from ..dynamics.load_field import active_sources

        acting = active_sources(sc)
        why = ("" if not acting else "it needs the compiled backend (DOP853, constant "
               "torques)" if not (compiled_ok and solver.backend != "scipy") else
               "it runs on a circular orbit in the gravity-gradient field"
               if not orbit.is_circular or mu != 0.0 else "")
        if acting and why:
            from ..errors import ChainsatWarning, warn

            warn(f"{sc.name}: the environment's loads ({', '.join(acting)}) are left out of "
                 f"this run: {why}", ChainsatWarning)
        environment = bool(acting) and not why
    if environment:
        if not (compiled_ok and solver.backend != "scipy"):
            raise ModelError("environment", True, "runs on the compiled backend (DOP853, "
                             "constant torques)")
        if not orbit.is_circular or mu != 0.0:
            raise ModelError("environment", True, "the environment's loads run on a "
                             "circular orbit in the gravity-gradient field")
        env = environment_table(sc, float(t_eval[-1]))
    if backend == "compiled":
        if env is not None:
            from ..dynamics.load_field import compiled_rhs

            kernel = compiled_rhs(model, bt, ht, env)
        else:
            kernel = dyn.compiled_rhs(bt, ht, atol=solver.atol)
        t, y, status, message = run_compiled(kernel, y_init, t_eval, solver.rtol, atol,
                                             solver.max_steps, progress, sc)
    else:
        t, y, status, message = _run_scipy(fun, y_init, t_eval, solver.method, solver.rtol,
                                           atol, np.inf, progress, sc, solver.max_steps)
    settings = {"model": "exact-3d" if mu == 0.0 else "inverse-square-3d",
                "field": field, "eccentricity": orbit.eccentricity,
                "method": solver.method, "rtol": solver.rtol,
                "atol": solver.atol,
                "backend": "compiled" if backend == "compiled" else "scipy+numba-rhs",
                "body_torque": "none" if body_torque is None else (
                    "constant" if bt_const else "callable"),
                "hinge_torque": "none" if hinge_torque is None else (
                    "constant" if ht_const else "callable"),
                "environment": bool(environment)}
    return SpatialSimulationResult(spacecraft=sc, t=t, y=y, status=status, message=message,
                                   settings=settings, dynamics=dyn, model=dyn.model,
                                   body_torque=sampled(body_at, bt_const, t, y),
                                   hinge_torque=sampled(hinge_at, ht_const, t, y),
                                   environment_loads=None if env is None else
                                   environment_wrenches(model, env, t, y))


def spatial_initial(layout, y: np.ndarray) -> SpatialInitialState:
    """The model file's [initial] of a state in the layout: each body's quaternion and
    angular velocity (rad/s, body components)."""
    return SpatialInitialState(tuple(tuple(float(x) for x in q) for q in layout.quaternions(y)),
                               tuple(tuple(float(x) for x in w)
                                     for w in layout.angular_velocities(y)))


def applied(spec, constant: bool, shape: tuple[int, ...], name: str):
    """``f(t, y)`` giving the applied torque of ``spec`` (a checked constant or a callable of
    the full state), with the callable's result checked for shape and finiteness."""
    if constant:
        return lambda t, y: spec

    def value(t: float, y: np.ndarray) -> np.ndarray:
        out = np.asarray(spec(t, y), dtype=float)
        if out.size != int(np.prod(shape)):
            raise ModelError(f"{name}(t, y)", f"shape {out.shape}",
                             f"must return {shape} values, N m")
        if not np.all(np.isfinite(out)):
            raise ModelError(f"{name}(t, y)", f"{out.ravel()[:6]} at t = {t:.9g} s",
                             "must be finite")
        return out.reshape(shape)

    return value


def sampled(at, constant: bool, t: np.ndarray, y: np.ndarray) -> np.ndarray | None:
    """The applied torque as recorded: the constant, or the callable at every sample."""
    if constant:
        return at(0.0, None)
    rows = []
    for tk, yk in zip(t, y, strict=True):
        try:
            rows.append(at(tk, yk))
        except (ModelError, ArithmeticError, ValueError):  # a failed run's last state
            rows.append(np.full_like(rows[0], np.nan) if rows else None)
    if rows and rows[0] is None:
        return None
    return np.array(rows)


#: Environment samples per orbit of the table the load field interpolates (0.5 deg).
ENVIRONMENT_SAMPLES_PER_ORBIT = 720


def environment_table(sc: Spacecraft, t_end: float) -> tuple:
    """(plates, dipoles, table, t0, dt) of :mod:`chainsat.dynamics.load_field` covering
    [0, t_end] s: the environment sampled every 1/720 orbit."""
    from ..dynamics import load_field as lf
    from ..environment import environment_samples

    dt = 2.0 * np.pi / sc.orbit.rate / ENVIRONMENT_SAMPLES_PER_ORBIT
    grid = np.arange(int(np.ceil(t_end / dt)) + 2) * dt
    table = lf.pack_environment(environment_samples(sc, grid))
    return lf.pack_plates(sc), lf.pack_dipoles(sc), table, 0.0, dt


def environment_wrenches(model: SpatialModel, env: tuple, t: np.ndarray, y: np.ndarray
                         ) -> np.ndarray:
    """The environment's (nt, n, 9) wrench rows at the samples (t, y) of a run, by the load
    field's kernel on the run's own table (:func:`environment_table`)."""
    from ..dynamics import load_field as lf

    plates, dipoles, table, t0, dt = env
    row = np.zeros(lf.NENV)
    out = np.zeros((len(t), model.n, 9))
    for i, (ti, yi) in enumerate(zip(t, y, strict=True)):
        lf.environment_at(table, t0, dt, float(ti), row)
        out[i] = lf.wrenches_at(model, yi, plates, dipoles, row, np.ones(3))
    return out

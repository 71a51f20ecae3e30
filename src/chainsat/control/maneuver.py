"""Optimal rest-to-rest maneuvers on the nonlinear (exact) model, gravity torques included.

The paper's use (2), Sec. VII: torques G_E^0 on the main body (wheels or jets) and servo torques
G_H^(n-1,n) at the hinges steer the chain between attitudes. The problem

    minimize    int_0^T u^T R u dt                      ("torque2")
             or int_0^T sum_a (|u_a w_a| + c u_a^2) dt (+ rho u^2)  ("energy": electrical)
    subject to  the exact planar equations (casadi_planar, Eq. (45) plus centripetal terms),
                phi(0) = phi_start, phi(T) = phi_target, dphi(0) = dphi(T) = 0,
                |u_a| <= u_max,a,   |phi_n| <= phi_max,n (hinge limits, at the nodes),

is transcribed by Hermite-Simpson direct collocation (compressed form) on N equal intervals
with torques linear between the nodes, and solved by IPOPT through CasADi. w_a is the rate of
the coordinate that actuator a drives (:func:`chainsat.control.results.driven_rates`).

Scaling (for IPOPT): time tau = t / T in [0, 1]; states [phi (rad), T dphi/dt (rad per unit
tau)]; torques divided by a per-actuator scale (the limit, else the peak of the linear
minimum-energy solution); the objective divided by its value at the initial guess, which is
the closed-form linear optimum of :mod:`chainsat.control.gramian`.

The |P| objective is not differentiable at P = 0; it is posed exactly with a positive/negative
split: at every node and midpoint P_a = Pref_a (s+ - s-) with slacks s+, s- >= 0, and the
Simpson sum of Pref_a (s+ + s-) is minimized (at the optimum one of the pair is zero, so the sum
is |P|). A small torque-squared term rho (default 1e-3 relative to the guess's values) makes the
optimum unique where the power is zero (torque without motion costs no mechanical energy); the
reported energies are computed afterwards from the solution, without it.

"energy" is the electrical energy of motors that do not regenerate: the mechanical power |P|
(drawn whether the motor drives or brakes) plus the copper loss c u^2, c = R_winding / k_t^2
in W/(N m)^2 (``loss_coefficient``; 0 by default, leaving mechanical energy only).
"""

from __future__ import annotations

import math
import sys
import time as _time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import ClassVar, Literal

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from ..dynamics.casadi_planar import NLPDynamics
from ..dynamics.system import dynamics_of
from ..errors import ModelError, OptionalModule, SimulationError
from ..linear import linearize
from ..model import Spacecraft
from .gramian import LinearSlew, min_duration_within_limits, min_energy_slew
from .maneuver_result import ManeuverReplay, ManeuverResult
from .results import driven_rates, expand_inputs
from .statespace import input_names, resolve_actuators

ca = OptionalModule("casadi", "control", "optimal maneuvers (chainsat maneuver)")

OBJECTIVES = ("torque2", "energy")


class ManeuverError(SimulationError):
    """The optimizer did not converge; ``partial`` is the best iterate as a ManeuverResult."""


def _angles(name: str, value: Mapping | Sequence[float] | np.ndarray | None, base: np.ndarray,
            body_names: Sequence[str]) -> np.ndarray:
    """Relative angles (rad) from a full vector or a partial {index | body name: rad} map."""
    n = len(body_names)
    if value is None:
        return base.copy()
    if isinstance(value, Mapping):
        out = base.copy()
        for key, v in value.items():
            if isinstance(key, str) and key in body_names:
                k = list(body_names).index(key)
            elif isinstance(key, str) and key.startswith("phi") and key[3:].isdigit():
                k = int(key[3:])
            elif isinstance(key, int | np.integer):
                k = int(key)
            else:
                raise ModelError(name, key, f"unknown angle; use phi0..phi{n - 1} or a body name")
            if not 0 <= k < n:
                raise ModelError(name, key, f"index out of range 0..{n - 1}")
            out[k] = float(v)
        return out
    arr = np.asarray(value, dtype=float)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ModelError(name, value, f"need {n} finite relative angles in rad")
    return arr


def _names_3d(value) -> bool:
    """Whether a target names three-dimensional coordinates (``B0.roll``, ``B1.q2``)."""
    return isinstance(value, Mapping) and any("." in str(key) for key in value)


def _limits(name: str, value: float | Sequence[float] | None, m: int) -> np.ndarray | None:
    if value is None:
        return None
    arr = np.broadcast_to(np.asarray(value, dtype=float), (m,)).copy()
    if not np.all(arr > 0.0) or np.any(np.isnan(arr)):
        raise ModelError(name, value, "limits must be > 0 (one value or one per entry)")
    return arr


@dataclass(eq=False, repr=False)
class Replay(ManeuverReplay):
    """The designed torques flown open loop on the exact planar model: ``sim`` is the
    :class:`~chainsat.simulation.SimulationResult`, ``result`` the
    :class:`PlanarManeuverResult` (see :class:`~chainsat.control.ManeuverReplay`)."""

    SIMULATOR: ClassVar[str] = "exact simulator (chainsat.simulation, DOP853, rtol 1e-10)"

    @property
    def target(self) -> np.ndarray:
        """phi_target, rad."""
        return self.result.phi_target

    @property
    def final_angle_error(self) -> np.ndarray:
        """phi(T) - phi_target per body (relative angles), rad."""
        return np.asarray(self.sim.phi)[-1] - self.target

    @property
    def final_attitude_error(self) -> np.ndarray:
        """|phi_0p(T) - phi_0p target| per body (absolute angles), rad."""
        return np.abs(np.cumsum(self.final_angle_error))

    @property
    def final_hinge_error(self) -> np.ndarray:
        """phi_n(T) - phi_n target per hinge n = 1..N, rad."""
        return self.final_angle_error[1:]

    @property
    def final_rate_error(self) -> np.ndarray:
        """dphi/dt(T) per body (target: rest), rad/s."""
        return np.asarray(self.sim.dphi)[-1]

    def rates(self) -> np.ndarray:
        """(nt, m) rates the actuators drive along the replay, rad/s."""
        return driven_rates(self.result.n, self.result.actuators, self.sim.dphi)

    def hinge_excursion(self) -> np.ndarray:
        """Largest |phi_n| (rad) of each hinge n = 1..N along the replay's output samples."""
        return np.abs(np.asarray(self.sim.phi)[:, 1:]).max(axis=0)

    def _error_lines(self, tolerance: float) -> list[str]:
        lines = ["  final angle error deg = "
                 + np.array2string(np.degrees(self.final_angle_error), precision=3)
                 + self._verdict(tolerance),
                 "  final rate error deg/s = "
                 + np.array2string(np.degrees(self.final_rate_error), precision=3)
                 + f"  (x duration: {math.degrees(self.rate_drift):.3g} deg)"]
        if self.result.n > 1:
            lines.append("  largest |hinge angle| deg = "
                         + np.array2string(np.degrees(self.hinge_excursion()), precision=4))
        return lines


@dataclass(eq=False, repr=False, kw_only=True)
class PlanarManeuverResult(ManeuverResult):
    """An optimal planar maneuver: node values of the Hermite-Simpson solution.

    Attributes
    ----------
    phi, dphi, ddphi : (N+1, n) relative angles (rad), rates (rad/s), accelerations (rad/s^2).
    phi_start, phi_target : (n,) rad.
    guess : LinearSlew or None
        The linear closed-form optimum used as initial guess.
    quadratic : bool
        Exact equations (True) or the paper's Eq. (45) without centripetal terms.

    The rest (times, torques, objective, IPOPT's verdict, limits, settings) as
    :class:`~chainsat.control.maneuver_result.ManeuverResult`.
    """

    phi: np.ndarray
    dphi: np.ndarray
    ddphi: np.ndarray
    phi_start: np.ndarray
    phi_target: np.ndarray
    guess: LinearSlew | None = field(default=None, repr=False)
    quadratic: bool = True

    _TABLE_VARIABLES: ClassVar[tuple[str, ...]] = ("phi", "dphi", "torque", "power")
    _ANGLE_LABEL: ClassVar[str] = r"$\phi_p$ (deg)"
    _SPEED_LABEL: ClassVar[str] = r"$\dot\phi_p$ (deg/s)"

    @property
    def n(self) -> int:
        """Number of bodies."""
        return self.phi.shape[1]

    def hold_torque(self) -> np.ndarray | None:
        """Torques (N m) of the chosen actuators that hold the target at rest, or None.

        The exact static balance against the gravity-gradient torques and hinge springs
        (:func:`chainsat.control.lqr.static_hold_torque`); None when these actuators cannot
        balance it. The designed torques at t = T are not this: rest to rest fixes angles and
        rates at T, not accelerations, so the optimum ends with whatever its profile needs
        there; to stay at the target the actuators must switch to the hold torque.
        """
        from .lqr import static_hold_torque

        try:
            return static_hold_torque(self.spacecraft, self.actuators, self.phi_target)
        except ModelError:
            return None

    def hinge_excursion(self, per_interval: int = 50) -> np.ndarray:
        """Largest |phi_n| (rad) of each hinge n = 1..N along the interpolating cubic.

        The limits are imposed at the nodes and at the interval midpoints; this samples the
        state polynomial of the collocation (cubic Hermite in q and dq/dt) ``per_interval``
        times per interval, so it also sees excursions between those points.
        """
        _, phi, _, _ = self.sample(per_interval)
        return np.abs(phi[:, 1:]).max(axis=0)

    def torque_functions(self):
        """(body_torque, hinge_torque) callables f(t, phi, dphi) -> (n,) for the simulator."""
        n = self.n

        def body(t: float, phi: np.ndarray, dphi: np.ndarray) -> np.ndarray:
            return expand_inputs(n, self.actuators, self.control(t)[0])[0]

        def hinge(t: float, phi: np.ndarray, dphi: np.ndarray) -> np.ndarray:
            return expand_inputs(n, self.actuators, self.control(t)[0])[1]

        return body, hinge

    def sample(self, per_interval: int = 10) -> tuple[np.ndarray, ...]:
        """Dense (t, phi, dphi, u) from the collocation interpolants (cubic Hermite states)."""
        t = self._sample_times(per_interval)
        phi = CubicHermiteSpline(self.t, self.phi, self.dphi, axis=0)(t)
        dphi = CubicHermiteSpline(self.t, self.dphi, self.ddphi, axis=0)(t)
        return t, phi, dphi, self.control(t)

    def actuator_rates(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """(nt, m) rates of the driven coordinates (:func:`driven_rates`), rad/s."""
        return driven_rates(self.n, self.actuators, v)

    def replay(self, rtol: float = 1e-10, atol: float = 1e-12,
               per_interval: int = 10) -> Replay:
        """Fly the torque history open loop on the exact model with chainsat.simulation."""
        from ..model import InitialState
        from ..simulation import Inputs, OutputTimes, Solver, simulate

        sc = self.spacecraft
        body, hinge = self.torque_functions()
        t_eval, *_ = self.sample(per_interval)
        t_eval[-1] = self.t[-1]
        start = InitialState(tuple(np.ravel(self.phi_start)),
                             tuple(np.ravel(self.dphi[0] / sc.orbit.rate)))
        sim = simulate(sc, OutputTimes(t=t_eval), "exact", initial=start,
                       inputs=Inputs(body, hinge), solver=Solver(rtol=rtol, atol=atol))
        return Replay(sim, self, self.control(np.asarray(sim.t)))

    def angle_series(self, x: np.ndarray) -> list[tuple[str, np.ndarray, float]]:
        """Relative angles phi_p with their targets, deg."""
        from ..plotting import angle_symbol

        return [(f"{angle_symbol(j, absolute=False)} {b}", np.degrees(x[:, j]),
                 math.degrees(self.phi_target[j]))
                for j, b in enumerate(self.spacecraft.body_names)]

    def _replay_angles(self, replay: ManeuverReplay) -> np.ndarray:
        return np.degrees(np.asarray(replay.sim.phi))

    def _speed_series(self, x: np.ndarray, v: np.ndarray) -> list[tuple[str, np.ndarray]]:
        return [(b, v[:, j]) for j, b in enumerate(self.spacecraft.body_names)]

    def _endpoint_lines(self) -> list[str]:
        deg = np.degrees
        return ["start  phi_deg = " + np.array2string(deg(self.phi_start), precision=4),
                "target phi_deg = " + np.array2string(deg(self.phi_target), precision=4),
                "design end state: at rest at the target by construction (boundary "
                "conditions); see the replay for the achieved error"]

    def _coordinate_data(self, t: np.ndarray, x: np.ndarray, v: np.ndarray):
        tb = ("time", "body")
        phi_abs = np.cumsum(x, axis=1)  # Eq. (47)
        data = {
            "phi": (tb, x, {"units": "rad", "long_name": "relative angle phi_p (Eq. 47)"}),
            "phi_abs": (tb, phi_abs,
                        {"units": "rad", "long_name": "angle from the local vertical phi_0p"}),
            "phi_abs_deg": (tb, np.degrees(phi_abs),
                            {"units": "degree", "long_name": "angle from the local vertical "
                             "phi_0p, in degrees"}),
            "dphi": (tb, v, {"units": "rad/s", "long_name": "relative rate dphi_p/dt"}),
            "phi_start": ("body", self.phi_start,
                          {"units": "rad", "long_name": "start relative angle (at rest)"}),
            "phi_target": ("body", self.phi_target,
                           {"units": "rad", "long_name": "target relative angle (at rest)"}),
        }
        attrs = {
            "dynamics": "exact planar equations" if self.quadratic
                        else "paper Eq. (45) (no centripetal terms)",
            "boundary_conditions": "rest to rest: dphi = 0 at t = 0 and t = T",
            "transcription": "Hermite-Simpson collocation, torques linear per interval, "
                             "implicit dynamics; hinge limits at nodes and midpoints",
        }
        return data, {}, attrs


# Without CasADi this class is never instantiated: maneuver() stops first, naming the extra.
class _BestIterate(ca.Callback if ca.is_available() else object):
    """IPOPT iteration callback keeping the least-infeasible (then cheapest) iterate."""

    def __init__(self, nx: int, ng: int, lbg: np.ndarray, ubg: np.ndarray,
                 feas_tol: float, bar=None) -> None:
        ca.Callback.__init__(self)
        self.bar = bar  # a progress bar (tqdm) shown on a terminal, or None
        self.nx, self.ng = nx, ng
        self.lbg, self.ubg = lbg, ubg
        self.feas_tol = feas_tol
        self.best: tuple[float, float, np.ndarray] | None = None
        self.construct("best_iterate", {})

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        name = ca.nlpsol_out(i)
        if name == "f":
            return ca.Sparsity.scalar()
        if name in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if name in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        return ca.Sparsity(0, 0)

    def eval(self, arg: list) -> list:
        x = np.array(arg[0]).ravel()
        f = float(arg[1])
        g = np.array(arg[2]).ravel()
        viol = float(max(0.0, np.max(self.lbg - g, initial=0.0), np.max(g - self.ubg,
                                                                           initial=0.0)))
        if np.isfinite(f) and np.all(np.isfinite(x)):
            key = (max(viol, self.feas_tol), f)
            if self.best is None or key < (max(self.best[0], self.feas_tol), self.best[1]):
                self.best = (viol, f, x.copy())
        if self.bar is not None:
            self.bar.set_postfix_str(f"objective {f:.5g}, infeasibility {viol:.2g}",
                                     refresh=False)
            self.bar.update(1)
        return [0]


def _cubic_guess(phi0: np.ndarray, phiT: np.ndarray, T: float,
                 t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    s = (t / T)[:, None]
    shape = 3 * s**2 - 2 * s**3
    return phi0 + (phiT - phi0) * shape, (phiT - phi0) * (6 * s - 6 * s**2) / T


def maneuver(sc: Spacecraft, target: Mapping | Sequence[float] | np.ndarray, duration: float, *,
             start: Mapping | Sequence[float] | np.ndarray | None = None,
             actuators: Sequence[str | int] | str | None = None,
             objective: Literal["torque2", "energy"] = "torque2",
             torque_limits: float | Sequence[float] | None = None,
             hinge_limits: float | Sequence[float] | None = None,
             R: np.ndarray | None = None, intervals: int = 40, quadratic: bool = True,
             rho: float = 1e-3, tol: float = 1e-9, max_iter: int = 1000,
             raise_on_failure: bool = True, warm_start: bool = True,
             loss_coefficient: float = 0.0, spatial: bool | None = None,
             _hint: bool = True) -> PlanarManeuverResult | SpatialManeuverResult:
    """Design an optimal rest-to-rest maneuver on the exact nonlinear model with IPOPT.

    A spacecraft that needs the three-dimensional model (:attr:`Spacecraft.needs_3d`), or
    ``spatial=True``, or a target naming three-dimensional coordinates (``"B0.roll"``), goes
    to :func:`maneuver_spatial` (targets as B0's 3-2-1 angles or a quaternion and each
    hinge's coordinates); the rest of this doc is the planar case.

    Parameters
    ----------
    sc : Spacecraft
    target : (n,) array or mapping
        Target relative angles phi_p, rad; a mapping {``"phi1"`` | body name | index: rad}
        changes only the named angles from ``start``.
    duration : float
        Maneuver time T, s.
    start : (n,) array or mapping, optional
        Start relative angles, rad (default: the equilibrium the chain is linearized about).
    actuators : see :func:`chainsat.control.statespace.resolve_actuators`; default G_E^0 and
        every hinge torque (Sec. VII).
    objective : {"torque2", "energy"}
        Integral of u^T R u, or the electrical energy int sum (|u_a w_a| + c u_a^2) dt (the
        |P| part posed exactly by a positive/negative split; see the module doc).
    torque_limits : float or (m,), optional
        |u_a| <= limit, N m (at the nodes; torques are linear in between, so everywhere).
    hinge_limits : float or (n-1,), optional
        |phi_n| <= limit for the hinge angles n = 1..N, rad (at the collocation nodes).
        Without it, the model's own hinge ranges (:attr:`Hinge.limits`) apply, if any.
    R : (m, m) array, optional
        Torque weight of "torque2" (default identity).
    intervals : int
        Number N of Hermite-Simpson intervals.
    quadratic : bool
        Exact model (True) or the paper's Eq. (45) without centripetal terms (False).
    rho : float
        Relative weight of the torque-squared regularization of the "energy" objective.
    tol : float
        IPOPT tolerance (constraint violation tolerance is tol / 10 in radians).
    max_iter : int
        IPOPT iteration limit.
    raise_on_failure : bool
        Raise :class:`ManeuverError` (carrying the best iterate) if IPOPT fails; otherwise
        return the result with ``success = False``.
    warm_start : bool
        For "energy", first solve "torque2" and start from it.
    loss_coefficient : float
        c of the "energy" objective: motor copper loss per squared torque, W/(N m)^2 (>= 0).
    spatial : bool, optional
        Force (True) or refuse (False) the three-dimensional model; by default it is used
        when the spacecraft needs it or the target names three-dimensional coordinates.

    Returns
    -------
    PlanarManeuverResult or SpatialManeuverResult (both ManeuverResult)
    """
    if spatial is None:
        spatial = sc.needs_3d or _names_3d(target) or _names_3d(start)
    if spatial:
        return maneuver_spatial(sc, target, duration, start=start, actuators=actuators,
                                objective=objective, torque_limits=torque_limits,
                                hinge_limits=hinge_limits, R=R, intervals=intervals, rho=rho,
                                tol=tol, max_iter=max_iter, raise_on_failure=raise_on_failure,
                                warm_start=warm_start, loss_coefficient=loss_coefficient)
    if objective not in OBJECTIVES:
        raise ModelError("objective", objective, f"must be one of {', '.join(OBJECTIVES)}")
    if not (isinstance(duration, int | float) and math.isfinite(duration) and duration > 0):
        raise ModelError("duration", duration, "must be a finite time > 0 s")
    if not (isinstance(intervals, int) and intervals >= 2):
        raise ModelError("intervals", intervals, "must be an integer >= 2")
    if not sc.orbit.is_circular:
        raise ModelError("orbit.eccentricity", sc.orbit.eccentricity,
                         "optimal maneuvers need a circular orbit")
    names_b = sc.body_names
    n = sc.n_bodies
    lin = linearize(sc, warn=False)
    phi0 = _angles("start", start, lin.phi_eq, names_b)
    phiT = _angles("target", target, phi0, names_b)
    idx = resolve_actuators(names_b, actuators)
    m = len(idx)
    all_names = input_names(names_b)
    act_names = [all_names[k] for k in idx]
    umax = _limits("torque_limits", torque_limits, m)
    hmax = _limits("hinge_limits", hinge_limits, n - 1) if n > 1 else None
    if hinge_limits is not None and n == 1:
        raise ModelError("hinge_limits", hinge_limits, "a single body has no hinges")
    if hmax is not None:
        for label, ph in (("start", phi0), ("target", phiT)):
            bad = np.flatnonzero(np.abs(ph[1:]) > hmax)
            if bad.size:
                k = int(bad[0]) + 1
                raise ModelError(f"{label}.phi{k}", f"{math.degrees(ph[k]):.4g} deg",
                                 f"outside the hinge limit +-{math.degrees(hmax[k - 1]):.4g} "
                                 "deg: unreachable within the limits")
    hmin = None
    if hinge_limits is None and n > 1:  # the model's own hinge ranges, if it has any
        rows, lo, hi = _model_ranges(sc, names_b, [range(k, k + 1) for k in range(1, n)],
                                     phi0, phiT)
        if rows is not None:
            hmin, hmax = np.full(n - 1, -np.inf), np.full(n - 1, np.inf)
            hmin[rows - 1], hmax[rows - 1] = lo, hi
    if not (np.isfinite(loss_coefficient) and loss_coefficient >= 0.0):
        raise ModelError("loss_coefficient", loss_coefficient, "must be >= 0 W/(N m)^2")
    if R is None:
        R = np.eye(m)
    R = np.asarray(R, dtype=float)
    if R.shape != (m, m) or not np.all(np.linalg.eigvalsh(0.5 * (R + R.T)) > 0):
        raise ModelError("R", R.tolist(), f"must be a {m} x {m} positive definite weight")
    if umax is not None and _hint:
        _warn_if_out_of_reach(lin, phi0, phiT, float(duration), idx, umax, sc.orbit.period)
    if objective == "energy" and warm_start:
        first = maneuver(sc, phiT, duration, start=phi0, actuators=idx, objective="torque2",
                         torque_limits=umax, hinge_limits=hmax if hmin is None else None,
                         R=R, intervals=intervals, quadratic=quadratic, tol=tol,
                         max_iter=max_iter, raise_on_failure=raise_on_failure, _hint=_hint)
        return _solve(sc, lin, phi0, phiT, float(duration), idx, act_names, objective, umax,
                      hmax, R, intervals, quadratic, rho, tol, max_iter, raise_on_failure,
                      warm=first, loss=loss_coefficient, hint=_hint, hmin=hmin)
    return _solve(sc, lin, phi0, phiT, float(duration), idx, act_names, objective, umax, hmax,
                  R, intervals, quadratic, rho, tol, max_iter, raise_on_failure, warm=None,
                  loss=loss_coefficient, hint=_hint, hmin=hmin)


def _solve(sc, lin, phi0, phiT, T, idx, act_names, objective, umax, hmax, R, N, quadratic,
           rho, tol, max_iter, raise_on_failure, warm, loss=0.0,
           hint: bool = True, hmin=None) -> PlanarManeuverResult:
    n, m = sc.n_bodies, len(idx)
    t_nodes = np.linspace(0.0, T, N + 1)

    # Initial guess: the linear closed-form optimum (clipped to the limits), else a cubic.
    guess_slew: LinearSlew | None = None
    if warm is not None:
        g_phi, g_dphi, g_u = warm.phi, warm.dphi, warm.u
        guess_slew = warm.guess
    else:
        try:
            guess_slew = min_energy_slew(lin, phi0, phiT, T, idx, R=R)
            xs = guess_slew.state(t_nodes)
            g_phi, g_dphi, g_u = xs[:, :n], xs[:, n:], guess_slew.control(t_nodes)
        except ModelError:
            g_phi, g_dphi = _cubic_guess(phi0, phiT, T, t_nodes)
            g_u = np.zeros((N + 1, m))
    peak = np.abs(g_u).max(axis=0)
    fallback = max(float(peak.max()), 1e-12)
    uscale = np.where(peak > 1e-6 * fallback, peak, fallback)
    if umax is not None:
        uscale = np.where(np.isfinite(umax), umax, uscale)
        g_u = np.clip(g_u, -umax, umax)
    if hmax is not None:
        g_phi = g_phi.copy()
        g_phi[:, 1:] = np.clip(g_phi[:, 1:], -hmax if hmin is None else hmin, hmax)

    dyn = dynamics_of(sc, "exact" if quadratic else "paper", spatial=False).symbolic()
    sel = np.zeros((dyn.n_u, m))
    sel[idx, np.arange(m)] = 1.0
    nlp_parts = _collocation(dyn, T, N, sel, uscale, R, objective, rho, loss,
                             g_phi, g_dphi, g_u, phi0, phiT, hmax, umax, t_nodes, hmin=hmin)
    z, J, Jsi, g, lbg, ubg, lbx, ubx, z0, unpack = nlp_parts
    run = _run_ipopt(z, J, Jsi, g, lbg, ubg, lbx, ubx, z0, tol, max_iter)
    success, status, zsol, viol, elapsed, iters, jsi = run
    Xs, Vs, As = unpack(zsol)
    res = PlanarManeuverResult(
        spacecraft=sc, t=t_nodes, phi=Xs[:n].T.copy(), dphi=(Xs[n:] / T).T.copy(),
        ddphi=(As[:, : N + 1] / T**2).T.copy(), u=(Vs * uscale[:, None]).T.copy(),
        actuators=list(idx),
        names=list(act_names), phi_start=phi0, phi_target=phiT, objective=objective,
        objective_value=jsi, success=success, status=status,
        iterations=iters, solve_time=elapsed, max_violation=viol,
        torque_limits=umax, hinge_limits=hmax if hmin is None else None, guess=guess_slew,
        loss_coefficient=float(loss),
        rho=float(rho) if objective == "energy" else 0.0, quadratic=bool(quadratic),
        R=np.asarray(R, float), tol=float(tol))
    if not success and raise_on_failure:
        msg = _failure_message(res, lin, umax) if hint else _failure_message(res, lin, None)
        raise ManeuverError(msg, partial=res)
    return res


def _progress_bar(max_iter: int):
    """IPOPT's iterations as a progress bar on a terminal (stderr a TTY), else None: nothing
    goes into a log or a pipe."""
    if not getattr(sys.stderr, "isatty", lambda: False)():
        return None
    from tqdm import tqdm

    return tqdm(total=int(max_iter), desc="IPOPT", unit="iteration", file=sys.stderr,
                leave=False, dynamic_ncols=True)


def _run_ipopt(z, J, Jsi, g, lbg, ubg, lbx, ubx, z0, tol: float, max_iter: int,
               extra: dict | None = None):
    """Solve the transcribed NLP with IPOPT; keep the least-infeasible iterate on failure.

    On a terminal, a progress bar shows the iterations (of at most ``max_iter``), the scaled
    objective and the largest constraint violation.

    Returns (success, status, z, largest constraint violation, wall time s, iterations,
    objective in SI units).
    """
    ng = g.numel()
    nlp = {"x": z, "f": J, "g": g}

    feas_tol = tol / 10.0
    bar = _progress_bar(max_iter)
    tracker = _BestIterate(z.numel(), ng, lbg, ubg, feas_tol, bar)
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.tol": tol, "ipopt.constr_viol_tol": feas_tol,
            "ipopt.max_iter": int(max_iter), "ipopt.mu_strategy": "adaptive",
            # the NLP is scaled already (rad-sized rows and variables): MUMPS's own scaling
            # only perturbs the pivoting (Table 1 energy: 188 iterations instead of 271)
            "ipopt.mumps_scaling": 0, "ipopt.mumps_permuting_scaling": 0,
            "iteration_callback": tracker, "iteration_callback_ignore_errors": True}
    opts.update(extra or {})
    solver = ca.nlpsol("maneuver", "ipopt", nlp, opts)
    t0 = _time.perf_counter()
    try:
        sol = solver(x0=z0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    finally:
        if bar is not None:
            bar.close()
    stats = solver.stats()
    elapsed = _time.perf_counter() - t0
    success = bool(stats.get("success", False))
    status = str(stats.get("return_status", "unknown"))
    zsol = np.array(sol["x"]).ravel()
    if not success and tracker.best is not None:
        zsol = tracker.best[2]  # the least-infeasible iterate, not IPOPT's last one
    gval = np.array(ca.Function("g", [z], [g])(zsol)).ravel()
    # largest violation: dynamics residuals and defects (rad), power split, midpoint limits
    viol = float(max(np.max(lbg - gval, initial=0.0), np.max(gval - ubg, initial=0.0)))
    jsi = float(ca.Function("J", [z], [Jsi])(zsol))
    return success, status, zsol, viol, elapsed, int(stats.get("iter_count", -1)), jsi


def _accelerations_of(dyn: NLPDynamics) -> ca.Function:
    """(q, v, u) -> a solving the implicit equations (linear in a: r = M a - f)."""
    q, v = ca.SX.sym("q", dyn.n_q), ca.SX.sym("v", dyn.n_v)
    a, u = ca.SX.sym("a", dyn.n_v), ca.SX.sym("u", dyn.n_u)
    r = dyn.residual(q, v, a, u)
    Mq = ca.jacobian(r, a)
    f = -ca.substitute(r, a, ca.DM.zeros(dyn.n_v))
    return ca.Function("solve_a", [q, v, u], [ca.solve(Mq, f)])


def _collocation(dyn: NLPDynamics, T: float, N: int, sel: np.ndarray, uscale: np.ndarray,
                 R: np.ndarray, objective: str, rho: float, loss: float, g_q: np.ndarray,
                 g_v: np.ndarray, g_u: np.ndarray, q0: np.ndarray, qT: np.ndarray,
                 hmax: np.ndarray | None, umax: np.ndarray | None, t_nodes: np.ndarray,
                 hrows: np.ndarray | None = None,
                 path: tuple[ca.Function, np.ndarray, np.ndarray] | None = None,
                 hmin: np.ndarray | None = None):
    """Hermite-Simpson transcription with implicit dynamics, in SX.

    Decision variables (time tau = t / T, h = 1 / N): coordinates Q (n_q x N+1), scaled
    velocities W = T v (n_v x N+1), scaled accelerations A = T^2 a at the nodes and the interval
    midpoints (n_v x 2N+1), scaled torques V = u / uscale (m x N+1), and for "energy" the power
    slacks. Constraints: the implicit equations of motion r(q, v, a, u) = 0 at every node and
    midpoint (rows divided by ``dyn.residual_scale / T^2``, so in rad like the defects), the
    Simpson defects of q and W, hinge limits at the midpoint states (the node values are
    bounds), and the power split. No mass-matrix inverse appears: derivatives stay sparse.

    ``hmax`` limits |q_r| for the coordinates r in ``hrows`` (default 1..n-1: the planar hinge
    angles), or hmin_r <= q_r <= hmax_r when ``hmin`` is given; ``path = (c, lb, ub)`` adds
    lb <= c(q) <= ub at the nodes and the midpoints (a ball joint's rotation-angle limit).
    """
    nq, nv, m = dyn.n_q, dyn.n_v, sel.shape[1]
    if hmax is not None and hrows is None:
        hrows = np.arange(1, 1 + hmax.size)
    if hmax is not None and hmin is None:
        hmin = -hmax
    h = 1.0 / N
    sym = ca.SX.sym
    Q = sym("Q", nq, N + 1)
    W = sym("W", nv, N + 1)
    A = sym("A", nv, 2 * N + 1)
    V = sym("V", m, N + 1)
    S = ca.DM(sel * uscale[None, :])  # scaled torques -> all inputs, N m
    # Midpoint states are variables of their own, tied to the Hermite interpolant by (linear
    # for angles) constraints: each equation-of-motion row then involves one point's variables
    # only, so the Lagrangian's Hessian is block diagonal and cheap to build and factor.
    Qm, Wm, Vm = sym("Qm", nq, N), sym("Wm", nv, N), sym("Vm", m, N)
    qdot_tau = dyn.qdot.map(N + 1)(Q, W)  # T qdot(q, v) = qdot(q, W) for linear kinematics
    An, Am = A[:, : N + 1], A[:, N + 1:]
    mid_q = Qm - 0.5 * (Q[:, :-1] + Q[:, 1:]) - (h / 8.0) * (qdot_tau[:, :-1] - qdot_tau[:, 1:])
    mid_w = Wm - 0.5 * (W[:, :-1] + W[:, 1:]) - (h / 8.0) * (An[:, :-1] - An[:, 1:])
    mid_v = Vm - 0.5 * (V[:, :-1] + V[:, 1:])
    qdot_m = dyn.qdot.map(N)(Qm, Wm)
    rs = ca.DM(T**2 / np.asarray(dyn.residual_scale, float))
    Qa, Wa, Va = ca.horzcat(Q, Qm), ca.horzcat(W, Wm), ca.horzcat(V, Vm)
    Aa = ca.horzcat(An, Am)
    res = dyn.residual.map(2 * N + 1)(Qa, Wa / T, Aa / T**2, ca.mtimes(S, Va))
    res = res * ca.repmat(rs, 1, 2 * N + 1)
    dq = Q[:, 1:] - Q[:, :-1] - (h / 6.0) * (qdot_tau[:, :-1] + 4.0 * qdot_m + qdot_tau[:, 1:])
    dw = W[:, 1:] - W[:, :-1] - (h / 6.0) * (An[:, :-1] + 4.0 * Am + An[:, 1:])
    g_list = [ca.vec(res), ca.vec(dq), ca.vec(dw), ca.vec(mid_q), ca.vec(mid_w), ca.vec(mid_v)]
    lb_list = [np.zeros(nv * (2 * N + 1) + 2 * (nq + nv) * N + m * N)]
    ub_list = [lb_list[0]]
    if dyn.q_equality is not None:
        # interior nodes: the end nodes are fixed by bounds, and the equality there would
        # repeat them (linearly dependent constraints)
        c = dyn.q_equality.map(N - 1)(Q[:, 1:-1])
        g_list.append(ca.vec(c))
        lb_list.append(np.zeros(c.numel()))
        ub_list.append(np.zeros(c.numel()))
    if hmax is not None:  # between the nodes too: the midpoint of the interpolating cubic
        g_list.append(ca.vec(Qm[list(hrows), :]))
        lb_list.append(np.tile(hmin, N))
        ub_list.append(np.tile(hmax, N))
    if path is not None:
        c_fn, c_lb, c_ub = path
        c = c_fn.map(2 * N + 1)(ca.horzcat(Q, Qm))
        g_list.append(ca.vec(c))
        lb_list.append(np.tile(c_lb, 2 * N + 1))
        ub_list.append(np.tile(c_ub, 2 * N + 1))

    # Objectives in SI (N^2 m^2 s, J), then normalized by the guess's value.
    Rs = np.diag(uscale) @ R @ np.diag(uscale)
    qf = ca.sum1(V * ca.mtimes(ca.DM(Rs), V))  # u^T R u at the nodes
    cross = ca.sum1(V[:, :-1] * ca.mtimes(ca.DM(Rs), V[:, 1:]))
    # Exact integral of a quadratic form of a linear-in-time u over each interval.
    J2 = ca.sum2(qf[:, :-1] + cross + qf[:, 1:]) * (h * T / 3.0)
    J2_fn = ca.Function("J2", [V], [J2])
    J2_ref = float(J2_fn(_scaled_u(g_u, uscale)))
    if not J2_ref > 0:
        J2_ref = float(np.sum(np.diag(R) * uscale**2) * T)
    z_parts = [Q, W, A, V, Qm, Wm, Vm]
    slack0: list[np.ndarray] = []
    rates_fn = dyn.rates.map(2 * N + 1)
    if objective == "torque2":
        J, Jsi = J2 / J2_ref, J2
    else:
        # |P| by a positive/negative split: P = Pref (s+ - s-), s+- >= 0, minimize s+ + s-
        # (exact at the optimum, smooth for IPOPT), at the nodes and the midpoints (Simpson).
        rates = ca.mtimes(ca.DM(sel.T), rates_fn(Qa, Wa / T))
        P_pts = Va * ca.repmat(ca.DM(uscale), 1, 2 * N + 1) * rates
        g_rates = (sel.T @ np.array(dyn.rates.map(N + 1)(np.asarray(g_q, float).T,
                                                         np.asarray(g_v, float).T))).T
        Pg = g_u * g_rates
        pmax = max(float(np.abs(Pg).max()), 1e-30)
        Pref = np.maximum(np.abs(Pg).max(axis=0), 1e-3 * pmax)
        Sp = sym("Sp", m, 2 * N + 1)
        Sn = sym("Sn", m, 2 * N + 1)
        z_parts += [Sp, Sn]
        g_list.append(ca.vec(P_pts / ca.repmat(ca.DM(Pref), 1, 2 * N + 1) - Sp + Sn))
        lb_list.append(np.zeros(m * (2 * N + 1)))
        ub_list.append(np.zeros(m * (2 * N + 1)))
        wts = np.concatenate([np.r_[1.0, np.full(N - 1, 2.0), 1.0], np.full(N, 4.0)])
        wts = wts * (h * T / 6.0)
        E = ca.sum1(ca.sum2(ca.DM(Pref[:, None] * wts[None, :]) * (Sp + Sn)))
        E_ref = max(float(np.sum(np.trapezoid(np.abs(Pg), t_nodes, axis=0))), 1e-30)
        J = (E + loss * J2) / E_ref + rho * J2 / J2_ref
        Jsi = E + loss * J2 + rho * E_ref * J2 / J2_ref
        # guess: midpoint powers by linear interpolation of the node powers
        Pm = 0.5 * (Pg[:-1] + Pg[1:])
        Pall = np.vstack([Pg, Pm]).T / Pref[:, None]
        slack0 = [np.maximum(Pall, 0.0), np.maximum(-Pall, 0.0)]
    z = ca.veccat(*z_parts)
    g = ca.vertcat(*g_list)

    # Bounds: fixed end states (at rest), hinge limits at the nodes, torque limits.
    lbQ = np.full((nq, N + 1), -np.inf)
    ubQ = np.full((nq, N + 1), np.inf)
    if hmax is not None:
        lbQ[list(hrows), :] = hmin[:, None]
        ubQ[list(hrows), :] = hmax[:, None]
    lbQ[:, 0] = ubQ[:, 0] = q0
    lbQ[:, -1] = ubQ[:, -1] = qT
    lbW = np.full((nv, N + 1), -np.inf)
    ubW = np.full((nv, N + 1), np.inf)
    lbW[:, [0, -1]] = ubW[:, [0, -1]] = 0.0
    lim = umax / uscale if umax is not None else np.full(m, np.inf)
    lbV = np.repeat(-lim[:, None], N + 1, axis=1)
    ubV = np.repeat(lim[:, None], N + 1, axis=1)
    n_s = sum(a.size for a in slack0)
    nA = nv * (2 * N + 1)
    lbVm = np.repeat(-lim[:, None], N, axis=1)
    ubVm = np.repeat(lim[:, None], N, axis=1)
    lbx = np.concatenate([lbQ.ravel(order="F"), lbW.ravel(order="F"), np.full(nA, -np.inf),
                          lbV.ravel(order="F"), np.full((nq + nv) * N, -np.inf),
                          lbVm.ravel(order="F"), np.zeros(n_s)])
    ubx = np.concatenate([ubQ.ravel(order="F"), ubW.ravel(order="F"), np.full(nA, np.inf),
                          ubV.ravel(order="F"), np.full((nq + nv) * N, np.inf),
                          ubVm.ravel(order="F"), np.full(n_s, np.inf)])

    # Guess: node values given; accelerations that satisfy the equations at the guess states
    # (nodes, then the Hermite-Simpson midpoint states built from them).
    gQ = np.asarray(g_q, float).T.copy()
    gW = (np.asarray(g_v, float) * T).T.copy()
    gQ[:, 0], gQ[:, -1], gW[:, [0, -1]] = q0, qT, 0.0
    gV = _scaled_u(g_u, uscale)
    solve_a = _accelerations_of(dyn)
    Su = np.asarray(S)
    gAn = np.array(solve_a.map(N + 1)(gQ, gW / T, Su @ gV)) * T**2
    fq = np.array(dyn.qdot.map(N + 1)(gQ, gW))
    gQm = 0.5 * (gQ[:, :-1] + gQ[:, 1:]) + (h / 8.0) * (fq[:, :-1] - fq[:, 1:])
    gWm = 0.5 * (gW[:, :-1] + gW[:, 1:]) + (h / 8.0) * (gAn[:, :-1] - gAn[:, 1:])
    gVm = 0.5 * (gV[:, :-1] + gV[:, 1:])
    gAm = np.array(solve_a.map(N)(gQm, gWm / T, Su @ gVm)) * T**2
    z0 = np.concatenate([gQ.ravel(order="F"), gW.ravel(order="F"),
                         np.hstack([gAn, gAm]).ravel(order="F"), gV.ravel(order="F"),
                         gQm.ravel(order="F"), gWm.ravel(order="F"), gVm.ravel(order="F"),
                         *[a.ravel(order="F") for a in slack0]])
    z0 = np.clip(z0, lbx, ubx)

    sizes = np.cumsum([0, nq * (N + 1), nv * (N + 1), nA, m * (N + 1)])

    def unpack(zv: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(X = [Q; W] (n_q + n_v, N+1), V (m, N+1), A (n_v, 2N+1)) from a solution vector."""
        Qv = zv[sizes[0]:sizes[1]].reshape((nq, N + 1), order="F")
        Wv = zv[sizes[1]:sizes[2]].reshape((nv, N + 1), order="F")
        Av = zv[sizes[2]:sizes[3]].reshape((nv, 2 * N + 1), order="F")
        Vv = zv[sizes[3]:sizes[4]].reshape((m, N + 1), order="F")
        return np.vstack([Qv, Wv]), Vv, Av

    return (z, J, Jsi, g, np.concatenate(lb_list), np.concatenate(ub_list), lbx, ubx, z0,
            unpack)


def _scaled_u(u: np.ndarray, uscale: np.ndarray) -> np.ndarray:
    return (np.asarray(u) / uscale).T


def _warn_if_out_of_reach(lin, phi0: np.ndarray, phiT: np.ndarray, T: float, idx,
                          umax: np.ndarray, period: float) -> None:
    """Before the NLP, in milliseconds: one linear program on the linear model (least peak
    torque of the slew in T, :func:`~chainsat.control.gramian.min_peak_ratio`). Above the
    limits, IPOPT will most likely end infeasible after its whole iteration budget: say so
    now, with the linear model's shortest duration within the limits."""
    import warnings

    from ..errors import ChainsatWarning
    from .gramian import min_peak_ratio

    ratio = min_peak_ratio(lin, phi0, phiT, T, idx, umax)
    if ratio <= 1.0:
        return
    T_lin = min_duration_within_limits(lin, phi0, phiT, idx, umax, T)
    need = (f"; it needs at least {T_lin:.4g} s ({T_lin / period:.3g} orbits)"
            if math.isfinite(T_lin) else "")
    warnings.warn(f"the linear model cannot make this slew within the torque limits in "
                  f"{T:.4g} s (least peak torque {ratio:.3g} x the limits){need}: the "
                  "optimization will most likely end infeasible; give a longer duration or "
                  "higher limits", ChainsatWarning, stacklevel=3)


def _failure_message(res: PlanarManeuverResult, lin, umax: np.ndarray | None) -> str:
    """One paragraph: status, best iterate, and a checked hint at the duration when limited."""
    msg = (f"maneuver optimization failed: IPOPT status '{res.status}' after {res.iterations} "
           f"iterations; best iterate kept (largest dynamics defect {res.max_violation:.3g} "
           "rad, peak torques "
           + ", ".join(f"{nm} {x:.3g} N m" for nm, x in zip(res.names, np.abs(res.u).max(axis=0),
                                                            strict=True)) + ")")
    if umax is None:
        return msg
    T_lin = min_duration_within_limits(lin, res.phi_start, res.phi_target, res.actuators,
                                       umax, res.duration)
    if not math.isfinite(T_lin) or T_lin <= res.duration:
        return msg
    msg += (f"; the linear model cannot make this slew within the torque limits in less than "
            f"{T_lin:.4g} s ({T_lin / res.spacecraft.orbit.period:.3g} orbits; least peak "
            "torque by linear programming, bisected on T)")
    # check that duration on the exact model (torque^2 objective, the same limits)
    trial = maneuver(res.spacecraft, res.phi_target, T_lin, start=res.phi_start,
                     actuators=res.actuators, torque_limits=umax, hinge_limits=res.hinge_limits,
                     intervals=res.t.size - 1, quadratic=res.quadratic,
                     raise_on_failure=False, _hint=False)
    if trial.success:
        msg += f"; on the exact model T = {T_lin:.4g} s solves (checked), or raise the limits"
    else:
        msg += (f"; on the exact model T = {T_lin:.4g} s fails too ({trial.status}): a lower "
                "bound, longer is needed, or raise the limits")
    return msg


# --------------------------------------------------------------------------- three dimensions
# The same transcription (:func:`_collocation`) and solver run (:func:`_run_ipopt`) with the
# three-dimensional model plugged in (:func:`chainsat.dynamics.casadi_spatial.spatial_dynamics`):
# coordinates q in the layout of :mod:`chainsat.dynamics.coordinates` (unit quaternions for B0
# and ball joints, a norm equality at every node, so no attitude singularity at any angle),
# speeds v (body rates relative to F_t, hinge rates).

EULER_NAMES = ("pitch", "roll", "yaw")


def _hinge_body(layout, key: str, field: str) -> int:
    names = list(layout.body_names)
    if key in names:
        return names.index(key)
    if key.startswith("H") and key[1:].isdigit() and 1 <= int(key[1:]) < layout.n:
        return int(key[1:])
    raise ModelError(field, key, f"unknown body; use one of {', '.join(names)} "
                     "(or H1, H2, ... for hinges)")


def spatial_coordinates(layout, field: str, value, base: np.ndarray) -> np.ndarray:
    """Position coordinates q (layout of :mod:`chainsat.dynamics.coordinates`) from a target.

    Parameters
    ----------
    layout : StateLayout
    field : str
        Name for error messages.
    value : mapping, (nq,) array or None
        None: ``base``. An array: q itself (quaternions normalized). A mapping changes only
        what it names, from ``base``: ``"<body>.pitch" | ".roll" | ".yaw"`` (rad; 3-2-1 Euler
        angles of B0 from F_t, or of a ball joint's rotation R_n), ``"<body>.quaternion"``
        (4 numbers, w first), ``"<body>.q1" | ".q2"`` (rad; revolute and universal hinge
        angles, named by the outboard body), ``"<body>"`` (a revolute hinge's angle, or B0's
        pitch), ``"phiK"`` (the planar names: B0's pitch, then revolute hinge angles).
    base : (nq,) array
    """
    from .. import rotations as rt

    nq = layout.nq
    if value is None:
        return np.array(base, float)
    if not isinstance(value, Mapping):
        q = np.asarray(value, dtype=float).ravel()
        if q.shape != (nq,) or not np.all(np.isfinite(q)):
            raise ModelError(field, np.asarray(value).tolist(),
                             f"need {nq} finite position coordinates (state layout)")
        return layout.normalize(np.concatenate([q, np.zeros(layout.nv)]))[:nq]
    q = np.array(base, float)
    euler: dict[int, dict[int, float]] = {}
    for key, val in value.items():
        key = str(key)
        name, _, part = key.partition(".")
        if not part and name.startswith("phi") and name[3:].isdigit():
            k = int(name[3:])
            if not k < layout.n:
                raise ModelError(f"{field}.{key}", val, f"index out of range 0..{layout.n - 1}")
            name, part = layout.body_names[k], ("pitch" if k == 0 else "q1")
        k = _hinge_body(layout, name, f"{field}.{key}")
        kind = layout.kinds[k]
        qs = int(layout.q_start[k])
        if not part:
            part = "pitch" if kind in ("base", "spherical") else "q1"
        if part in ("quaternion", "quat") and kind in ("base", "spherical"):
            qq = np.asarray(val, dtype=float).ravel()
            nrm = float(np.linalg.norm(qq)) if qq.shape == (4,) else 0.0
            if not (np.all(np.isfinite(qq)) and nrm > 0.5):
                raise ModelError(f"{field}.{key}", np.asarray(val).tolist(),
                                 "must be a unit quaternion [w, x, y, z]")
            q[qs:qs + 4] = qq / nrm
            euler.pop(k, None)
        elif part in EULER_NAMES and kind in ("base", "spherical"):
            euler.setdefault(k, {})[EULER_NAMES.index(part)] = float(val)
        elif part in ("q1", "q2") and kind in ("revolute", "universal"):
            j = int(part[1]) - 1
            if j >= layout.q_count[k]:
                raise ModelError(f"{field}.{key}", val, "a revolute hinge has q1 only")
            q[qs + j] = float(val)
        else:
            what = ("pitch, roll, yaw or quaternion" if kind in ("base", "spherical")
                    else "q1" + (", q2" if kind == "universal" else "") if kind != "fixed"
                    else "nothing (a fixed hinge)")
            raise ModelError(f"{field}.{key}", val, f"{name} ({kind}) takes {what}")
        if not np.all(np.isfinite(q)):
            raise ModelError(f"{field}.{key}", val, "must be finite")
    for k, angles in euler.items():
        qs = int(layout.q_start[k])
        e = rt.quat_to_euler321(q[qs:qs + 4])
        for j, a in angles.items():
            e[j] = a
        q[qs:qs + 4] = rt.euler321_to_quat(*e)
    return q


def _geodesic_guess(layout, q0: np.ndarray, qT: np.ndarray, T: float,
                    t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, v, a) at times t of the rest-to-rest cubic along each coordinate's geodesic: a
    quaternion turns about its fixed eigenaxis, q0 exp(sigma(t) theta / 2), sigma = 3 s^2 -
    2 s^3 (s = t / T), so its body rate is sigma' theta; an angle moves on the same cubic."""
    from .. import rotations as rt

    s = t / T
    sig, dsig, ddsig = 3 * s**2 - 2 * s**3, (6 * s - 6 * s**2) / T, (6 - 12 * s) / T**2
    nq = layout.nq
    Q = np.empty((t.size, nq))
    V = np.zeros((t.size, layout.nv))
    A = np.zeros((t.size, layout.nv))
    for k in range(layout.n):
        qs, vs = int(layout.q_start[k]), int(layout.v_start[k]) - nq
        if layout.kinds[k] in ("base", "spherical"):
            theta = rt.rotvec_from_quat(rt.quat_mul(rt.quat_conj(q0[qs:qs + 4]), qT[qs:qs + 4]))
            for i in range(t.size):
                Q[i, qs:qs + 4] = rt.quat_mul(q0[qs:qs + 4], rt.quat_from_rotvec(sig[i] * theta))
            V[:, vs:vs + 3] = dsig[:, None] * theta
            A[:, vs:vs + 3] = ddsig[:, None] * theta
        else:
            c = int(layout.q_count[k])
            d = qT[qs:qs + c] - q0[qs:qs + c]
            Q[:, qs:qs + c] = q0[qs:qs + c] + sig[:, None] * d
            V[:, vs:vs + c] = dsig[:, None] * d
            A[:, vs:vs + c] = ddsig[:, None] * d
    return Q, V, A


def _affine_inputs(dyn: NLPDynamics) -> ca.Function:
    """(q, v) -> (f0, B): accelerations a = f0 + B u (the residual a - f is affine in u)."""
    q, v = ca.SX.sym("q", dyn.n_q), ca.SX.sym("v", dyn.n_v)
    u = ca.SX.sym("u", dyn.n_u)
    f = -dyn.residual(q, v, ca.DM.zeros(dyn.n_v), u)
    f0 = ca.substitute(f, u, ca.DM.zeros(dyn.n_u))
    return ca.Function("affine", [q, v], [f0, ca.jacobian(f, u)])


@dataclass(eq=False, repr=False)
class SpatialReplay(ManeuverReplay):
    """The designed torques flown open loop on the three-dimensional simulator: ``sim`` is
    the ``SpatialSimulationResult``, ``result`` the :class:`SpatialManeuverResult` (see
    :class:`~chainsat.control.ManeuverReplay`)."""

    SIMULATOR: ClassVar[str] = ("three-dimensional simulator (simulate_spatial, DOP853, "
                                "rtol 1e-10)")
    _HINGE_DIM: ClassVar[str] = "hinge_dof"

    @property
    def final_attitude_error(self) -> np.ndarray:
        """(n,) each body's rotation angle from its target attitude at t = T, rad."""
        lay = self.result.layout
        q_end = lay.quaternions(np.asarray(self.sim.y)[-1])
        q_tgt = lay.quaternions(self.result.target_state)
        dots = np.abs(np.einsum("ka,ka->k", q_end, q_tgt))
        return 2.0 * np.arccos(np.clip(dots, 0.0, 1.0))

    @property
    def final_attitude_error_deg(self) -> np.ndarray:
        """(n,) :attr:`final_attitude_error` in deg."""
        return np.degrees(self.final_attitude_error)

    @property
    def final_hinge_error(self) -> np.ndarray:
        """Hinge coordinates at t = T minus the target's, rad (per degree of freedom)."""
        lay = self.result.layout
        return (lay.hinge_coordinates(np.asarray(self.sim.y)[-1])
                - lay.hinge_coordinates(self.result.target_state))

    @property
    def final_rate_error(self) -> np.ndarray:
        """Speeds at t = T (target: rest), rad/s."""
        return np.asarray(self.sim.y)[-1, self.result.layout.nq:]

    def rates(self) -> np.ndarray:
        """(nt, m) rates the actuators drive along the replay, rad/s."""
        lay = self.result.layout
        w = np.asarray(self.sim.omega_body).reshape(len(self.sim.t), -1)
        full = np.hstack([w, np.asarray(self.sim.y)[:, lay.nq + 3:]])
        return full[:, self.result.actuators]

    def _error_lines(self, tolerance: float) -> list[str]:
        lines = ["  final attitude error per body deg = "
                 + np.array2string(self.final_attitude_error_deg, precision=3)
                 + self._verdict(tolerance)]
        if self.result.layout.nv > 3:
            lines.append("  final hinge coordinate error deg = "
                         + np.array2string(np.degrees(self.final_hinge_error), precision=3))
        lines.append(f"  final speeds x duration: {math.degrees(self.rate_drift):.3g} deg")
        return lines


@dataclass(eq=False, repr=False, kw_only=True)
class SpatialManeuverResult(ManeuverResult):
    """An optimal three-dimensional maneuver: node values of the Hermite-Simpson solution.

    Attributes
    ----------
    layout : StateLayout
    q, v, a : (N+1, nq), (N+1, nv), (N+1, nv) coordinates, speeds (rad/s) and their rates
        (rad/s^2) in the layout of :mod:`chainsat.dynamics.coordinates`.
    q_start, q_target : (nq,) start and target coordinates (at rest).
    dynamics : NLPDynamics
        The model as the transcription saw it (kinematics and driven rates for sampling).

    ``actuators`` index u = [body torques (3 per body), hinge torques]; ``hinge_limits`` are
    per hinge: the angle of each revolute or universal degree of freedom, a ball joint's
    rotation. The rest as :class:`~chainsat.control.maneuver_result.ManeuverResult`.
    """

    layout: object
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    q_start: np.ndarray
    q_target: np.ndarray
    dynamics: NLPDynamics | None = field(default=None, repr=False)

    _KIND: ClassVar[str] = "three-dimensional "
    _HINGE_WORD: ClassVar[str] = "hinge rotation"
    _TABLE_VARIABLES: ClassVar[tuple[str, ...]] = ("euler_deg", "hinge_coordinate",
                                                   "speed_value", "torque", "power")
    _ANGLE_LABEL: ClassVar[str] = "attitude, hinge coordinates (deg)"
    _SPEED_LABEL: ClassVar[str] = "speeds (deg/s)"

    @property
    def n(self) -> int:
        """Number of bodies."""
        return self.layout.n

    @property
    def start_state(self) -> np.ndarray:
        """Full start state (at rest)."""
        return np.concatenate([self.q_start, np.zeros(self.layout.nv)])

    @property
    def target_state(self) -> np.ndarray:
        """Full target state (at rest)."""
        return np.concatenate([self.q_target, np.zeros(self.layout.nv)])

    @property
    def max_norm_error(self) -> float:
        """Largest | |q| - 1 | of the quaternions at the nodes (the collocation's drift)."""
        lay = self.layout
        rows = [int(lay.q_start[k]) for k in range(lay.n)
                if lay.kinds[k] in ("base", "spherical")]
        return float(max(np.abs(np.linalg.norm(self.q[:, s:s + 4], axis=1) - 1.0).max()
                         for s in rows))

    def inputs(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(body_torque (n, 3), hinge_torque (nv - 3,)) at time t, N m."""
        full = np.zeros(3 * self.n + self.layout.nv - 3)
        full[self.actuators] = self.control(t)[0]
        return full[:3 * self.n].reshape(self.n, 3), full[3 * self.n:]

    def sample(self, per_interval: int = 10) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                      np.ndarray]:
        """Dense (t, q, v, u) from the collocation interpolants (cubic Hermite in q and v;
        quaternions renormalized)."""
        t = self._sample_times(per_interval)
        qdot = np.array(self.dynamics.qdot.map(self.t.size)(self.q.T, self.v.T)).T
        q = CubicHermiteSpline(self.t, self.q, qdot, axis=0)(t)
        v = CubicHermiteSpline(self.t, self.v, self.a, axis=0)(t)
        lay = self.layout
        y = np.hstack([q, v])
        q = np.array([lay.normalize(row)[:lay.nq] for row in y])
        return t, q, v, self.control(t)

    def actuator_rates(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """(nt, m) rates the actuators drive (the model's ``rates``), rad/s."""
        w = np.array(self.dynamics.rates.map(x.shape[0])(x.T, v.T)).T
        return w[:, self.actuators]

    def attitude_deg(self, q: np.ndarray | None = None) -> np.ndarray:
        """(.., 3) B0's pitch, roll, yaw (3-2-1 from F_t), deg, at the nodes (or of ``q``)."""
        from .. import rotations as rt

        q = self.q if q is None else q
        return np.degrees(rt.quat_to_euler321(q[..., 0:4]))

    def quaternions(self, q: np.ndarray | None = None) -> np.ndarray:
        """(.., n, 4) each body's quaternion (body -> F_t, w >= 0) at the nodes (or of
        ``q``), as :attr:`SpatialSimulationResult.quaternion`."""
        q = self.q if q is None else np.asarray(q, float)
        lay, z = self.layout, np.zeros(self.layout.nv)
        out = np.array([lay.quaternions(np.concatenate([row, z]))
                        for row in np.atleast_2d(q)])
        out = np.where(out[..., :1] < 0, -out, out)
        return out if q.ndim > 1 else out[0]

    def euler_deg(self, q: np.ndarray | None = None) -> np.ndarray:
        """(.., n, 3) each body's pitch, roll, yaw (3-2-1 from F_t), deg, as
        :attr:`SpatialSimulationResult.euler_deg`."""
        from .. import rotations as rt

        return np.degrees(rt.quat_to_euler321(self.quaternions(q)))

    def hinge_coordinates(self, q: np.ndarray | None = None) -> np.ndarray:
        """(.., nv - 3) hinge angles per degree of freedom (ball joints: rotation vector), rad."""
        q = self.q if q is None else q
        lay = self.layout
        z = np.zeros(lay.nv)
        return np.array([lay.hinge_coordinates(np.concatenate([row, z])) for row in q])

    def hinge_excursion(self, per_interval: int = 50) -> np.ndarray:
        """Largest rotation (rad) of each hinge n = 1..N along the interpolating cubic: the
        largest |angle| of its degrees of freedom (a ball joint: its rotation angle)."""
        _, q, _, _ = self.sample(per_interval)
        return _hinge_angles(self.layout, q).max(axis=0)

    def hold_torque(self) -> np.ndarray | None:
        """Torques (N m) of the chosen actuators that hold the target at rest (least squares
        on the exact accelerations), or None when they cannot (residual above round-off)."""
        f0, B = _affine_inputs(self.dynamics)(self.q_target, np.zeros(self.layout.nv))
        f0, B = np.array(f0).ravel(), np.array(B)[:, self.actuators]
        u, *_ = np.linalg.lstsq(B, -f0, rcond=None)
        scale = max(float(np.abs(f0).max()), 1e-300)
        return u if np.abs(B @ u + f0).max() <= 1e-8 * scale else None

    def replay(self, rtol: float = 1e-10, atol: float = 1e-12,
               per_interval: int = 10) -> SpatialReplay:
        """Fly the torque history open loop on the three-dimensional simulator."""
        from ..simulation.spatial import OutputTimes, Solver, simulate_spatial

        t_eval, *_ = self.sample(per_interval)
        t_eval[-1] = self.t[-1]
        cache: dict = {}

        def inputs(t: float):
            if cache.get("t") != t:
                cache["t"] = t
                cache["value"] = self.inputs(t)
            return cache["value"]

        sim = simulate_spatial(self.spacecraft, OutputTimes(t=tuple(t_eval)),
                               Solver(rtol=rtol, atol=atol, backend="scipy"),
                               y0=self.start_state,
                               body_torque=lambda t, y: inputs(t)[0],
                               hinge_torque=lambda t, y: inputs(t)[1])
        return SpatialReplay(sim, self, self.control(np.asarray(sim.t)))

    def _hinge_names(self) -> list[str]:
        return [self.layout.hinge_name(k) for k in range(1, self.layout.n)]

    def _hinge_labels(self) -> list[str]:
        return [nm.replace("dq[", "").replace("w[", "rot ").replace("]", "")
                for nm in self.layout.speed_names()[3:]]

    def angle_series(self, x: np.ndarray) -> list[tuple[str, np.ndarray, float]]:
        """B0's pitch, roll, yaw and the hinge coordinates with their targets, deg."""
        att, target = self.attitude_deg(x), self.attitude_deg(self.q_target)
        b0 = self.layout.body_names[0]
        series = [(f"{b0} {nm}", att[:, j], float(target[j]))
                  for j, nm in enumerate(EULER_NAMES)]
        if self.layout.nv > 3:
            h = np.degrees(self.hinge_coordinates(x))
            ht = np.degrees(self.hinge_coordinates(self.q_target[None, :])[0])
            series += [(label, h[:, j], float(ht[j]))
                       for j, label in enumerate(self._hinge_labels())]
        return series

    def _replay_angles(self, replay: ManeuverReplay) -> np.ndarray:
        att = np.asarray(replay.sim.euler_deg)[:, 0]
        return np.hstack([att, np.degrees(np.asarray(replay.sim.hinge_coordinates))])

    def _speed_series(self, x: np.ndarray, v: np.ndarray) -> list[tuple[str, np.ndarray]]:
        return [(nm, v[:, j]) for j, nm in enumerate(self.layout.speed_names())]

    def _solver_note(self) -> str:
        return f"; largest quaternion norm error {self.max_norm_error:.1e}"

    def _coordinates_text(self, q: np.ndarray) -> str:
        lay = self.layout
        att = self.attitude_deg(q)
        parts = [f"{lay.body_names[0]} pitch/roll/yaw {np.array2string(att, precision=4)} deg"]
        h = np.degrees(self.hinge_coordinates(q[None, :])[0])
        if h.size:
            parts.append(f"hinge coordinates {np.array2string(h, precision=4)} deg")
        return "; ".join(parts)

    def _endpoint_lines(self) -> list[str]:
        return ["start:  " + self._coordinates_text(self.q_start),
                "target: " + self._coordinates_text(self.q_target)]

    def _coordinate_data(self, t: np.ndarray, x: np.ndarray, v: np.ndarray):
        lay = self.layout
        euler_attrs = {"units": "degree", "long_name": "3-2-1 angles from F_t: pitch about "
                       "t3, then roll about axis 2, then yaw about axis 1"}
        data = {
            "coordinate": (("time", "q_index"), x,
                           {"long_name": "coordinates q (quaternions w first, hinge angles "
                            "in rad)"}),
            "speed_value": (("time", "speed"), v, {"units": "rad/s", "long_name": "speeds v"}),
            "quaternion": (("time", "body", "component"), self.quaternions(x),
                           {"units": "1", "long_name": "body to orbital frame F_t quaternion, "
                            "scalar first"}),
            "euler_deg": (("time", "body", "angle"), self.euler_deg(x), euler_attrs),
            "q_start": ("q_index", self.q_start, {"long_name": "start coordinates (at rest)"}),
            "q_target": ("q_index", self.q_target,
                         {"long_name": "target coordinates (at rest)"}),
            "euler_deg_start": (("body", "angle"), self.euler_deg(self.q_start),
                                {**euler_attrs, "long_name": "start " + euler_attrs[
                                    "long_name"]}),
            "euler_deg_target": (("body", "angle"), self.euler_deg(self.q_target),
                                 {**euler_attrs, "long_name": "target " + euler_attrs[
                                     "long_name"]}),
        }
        if lay.nv > 3:
            data["hinge_coordinate"] = (("time", "hinge_dof"), self.hinge_coordinates(x),
                                        {"units": "rad", "long_name": "hinge angle per degree "
                                         "of freedom (spherical: rotation vector)"})
        coords = {
            "q_index": ("q_index", [f"q{j}" for j in range(lay.nq)]),
            "speed": ("speed", lay.speed_names()),
            "component": ("component", ["w", "x", "y", "z"],
                          {"long_name": "quaternion component"}),
            "angle": ("angle", list(EULER_NAMES), {"long_name": "3-2-1 angle"}),
            "hinge_dof": ("hinge_dof", lay.minimal_names()[3:],
                          {"long_name": "hinge degree of freedom (rot: rotation-vector "
                           "component of a spherical hinge; q: a hinge angle)"}),
        }
        attrs = {
            "dynamics": "exact three-dimensional articulated-body model (CasADi evaluation "
                        "of chainsat.dynamics.articulated)",
            "boundary_conditions": "rest to rest: every speed zero at t = 0 and t = T",
            "transcription": "Hermite-Simpson collocation, torques linear per interval, "
                             "implicit dynamics, unit quaternions at the nodes; hinge limits "
                             "at nodes and midpoints",
        }
        return data, coords, attrs


def _hinge_angles(layout, q: np.ndarray) -> np.ndarray:
    """(nt, n-1) rotation of each hinge: largest |angle| of a revolute or universal hinge's
    degrees of freedom, a ball joint's rotation angle, zero for a fixed hinge; rad."""
    out = np.zeros((q.shape[0], layout.n - 1))
    for k in range(1, layout.n):
        qs, c = int(layout.q_start[k]), int(layout.q_count[k])
        if layout.kinds[k] == "spherical":
            w = np.abs(q[:, qs]) / np.linalg.norm(q[:, qs:qs + 4], axis=1)
            out[:, k - 1] = 2.0 * np.arccos(np.clip(w, 0.0, 1.0))
        elif c:
            out[:, k - 1] = np.abs(q[:, qs:qs + c]).max(axis=1)
    return out


def maneuver_spatial(sc: Spacecraft, target, duration: float, *, start=None,
                     actuators: Sequence[str | int] | str | None = None,
                     objective: Literal["torque2", "energy"] = "torque2",
                     torque_limits: float | Sequence[float] | None = None,
                     hinge_limits: float | Sequence[float] | None = None,
                     R: np.ndarray | None = None, intervals: int = 40, rho: float = 1e-3,
                     tol: float = 1e-9, max_iter: int = 1000, raise_on_failure: bool = True,
                     warm_start: bool = True,
                     loss_coefficient: float = 0.0) -> SpatialManeuverResult:
    """Design an optimal rest-to-rest maneuver on the exact three-dimensional model.

    The same Hermite-Simpson transcription as :func:`maneuver` with the three-dimensional
    dynamics (:func:`chainsat.dynamics.casadi_spatial.spatial_dynamics`): any hinge kinds,
    trees, circular orbit; unit quaternions for B0 and the ball joints (norm equality at the
    nodes), so any angle is reachable without a singularity. Each target quaternion is taken
    in the hemisphere of its start (the shorter way round).

    Parameters
    ----------
    sc : Spacecraft
    target : mapping or (nq,) array
        See :func:`spatial_coordinates`: e.g. ``{"B0.roll": 0.5, "B0.yaw": -0.2,
        "gimbal.q1": 0.3}`` (rad) or ``{"B0.quaternion": [w, x, y, z]}``.
    duration : float
        T, s.
    start : mapping or (nq,) array, optional
        Start coordinates (default the relative equilibrium of the linear model), at rest.
    actuators : see :func:`chainsat.control.statespace.resolve_actuators` on the
        three-dimensional linear model (default B0's three axes and every hinge).
    objective, torque_limits, R, intervals, rho, tol, max_iter, raise_on_failure,
    warm_start, loss_coefficient : as :func:`maneuver`.
    hinge_limits : float or (n-1,), optional
        Per hinge, rad: |q_j| <= limit for each revolute or universal angle; a ball joint's
        rotation angle <= limit (at the nodes and the midpoints). Without it, the model's
        own hinge ranges (:attr:`Hinge.limits`) apply, if any.

    Returns
    -------
    SpatialManeuverResult
    """
    from ..dynamics.casadi_spatial import quaternion_rows

    if objective not in OBJECTIVES:
        raise ModelError("objective", objective, f"must be one of {', '.join(OBJECTIVES)}")
    if not (isinstance(duration, int | float) and math.isfinite(duration) and duration > 0):
        raise ModelError("duration", duration, "must be a finite time > 0 s")
    if not (isinstance(intervals, int) and intervals >= 2):
        raise ModelError("intervals", intervals, "must be an integer >= 2")
    if not sc.orbit.is_circular:
        raise ModelError("orbit.eccentricity", sc.orbit.eccentricity,
                         "optimal maneuvers need a circular orbit")
    dynamics = dynamics_of(sc, spatial=True)
    model = dynamics.spatial_model
    lay = model.layout
    nq, n = lay.nq, lay.n
    lin = dynamics.linearize(warn=False)
    q0 = spatial_coordinates(lay, "start", start, lin.state_eq[:nq])
    qT = spatial_coordinates(lay, "target", target, q0)
    for s in quaternion_rows(model):  # the shorter way round
        if q0[s:s + 4] @ qT[s:s + 4] < 0:
            qT[s:s + 4] = -qT[s:s + 4]
    idx = resolve_actuators(lin, actuators)
    m = len(idx)
    act_names = [lin.input_names[k] for k in idx]
    umax = _limits("torque_limits", torque_limits, m)
    if hinge_limits is not None and n == 1:
        raise ModelError("hinge_limits", hinge_limits, "a single body has no hinges")
    hmax_h = _limits("hinge_limits", hinge_limits, n - 1) if n > 1 else None
    if not (np.isfinite(loss_coefficient) and loss_coefficient >= 0.0):
        raise ModelError("loss_coefficient", loss_coefficient, "must be >= 0 W/(N m)^2")
    R = np.eye(m) if R is None else np.asarray(R, dtype=float)
    if R.shape != (m, m) or not np.all(np.linalg.eigvalsh(0.5 * (R + R.T)) > 0):
        raise ModelError("R", R.tolist(), f"must be a {m} x {m} positive definite weight")
    dyn = dynamics.symbolic()
    hrows, hmax, path = _spatial_limits(lay, hmax_h, q0, qT)
    hmin = None
    if hinge_limits is None:  # the model's own hinge ranges, if it has any
        hrows, hmin, hmax = _model_ranges(sc, lay.body_names, [
            range(int(lay.q_start[k]), int(lay.q_start[k] + lay.q_count[k]))
            for k in range(1, n)], q0, qT)
    first = None
    if objective == "energy" and warm_start:
        first = maneuver_spatial(sc, qT, duration, start=q0, actuators=idx,
                                 objective="torque2", torque_limits=umax,
                                 hinge_limits=hmax_h, R=R, intervals=intervals, tol=tol,
                                 max_iter=max_iter, raise_on_failure=raise_on_failure)
    T, N = float(duration), intervals
    t_nodes = np.linspace(0.0, T, N + 1)
    sel = np.zeros((dyn.n_u, m))
    sel[idx, np.arange(m)] = 1.0
    if first is not None:
        g_q, g_v, g_u = first.q, first.v, first.u
    else:
        g_q, g_v, g_a = _geodesic_guess(lay, q0, qT, T, t_nodes)
        # torques that best realize the guess's accelerations (least squares per node)
        f0, B = _affine_inputs(dyn).map(N + 1)(g_q.T, g_v.T)
        f0 = np.array(f0).T
        B = np.array(B).reshape(lay.nv, dyn.n_u, N + 1, order="F")  # node blocks side by side
        g_u = np.array([np.linalg.lstsq(B[:, :, i] @ sel, g_a[i] - f0[i], rcond=None)[0]
                        for i in range(N + 1)])
    peak = np.abs(g_u).max(axis=0)
    fallback = max(float(peak.max()), 1e-12)
    uscale = np.where(peak > 1e-6 * fallback, peak, fallback)
    if umax is not None:
        uscale = np.where(np.isfinite(umax), umax, uscale)
        g_u = np.clip(g_u, -umax, umax)
    parts = _collocation(dyn, T, N, sel, uscale, R, objective, rho, loss_coefficient, g_q, g_v,
                         g_u, q0, qT, hmax, umax, t_nodes, hrows=hrows, path=path,
                         hmin=hmin)
    z, J, Jsi, g, lbg, ubg, lbx, ubx, z0, unpack = parts
    success, status, zsol, viol, elapsed, iters, jsi = _run_ipopt(
        z, J, Jsi, g, lbg, ubg, lbx, ubx, z0, tol, max_iter)
    Xs, Vs, As = unpack(zsol)
    res = SpatialManeuverResult(
        spacecraft=sc, layout=lay, t=t_nodes, q=Xs[:nq].T.copy(), v=(Xs[nq:] / T).T.copy(),
        a=(As[:, :N + 1] / T**2).T.copy(), u=(Vs * uscale[:, None]).T.copy(),
        actuators=list(idx), names=act_names, q_start=q0, q_target=qT, objective=objective,
        objective_value=jsi, success=success, status=status, iterations=iters,
        solve_time=elapsed, max_violation=viol, torque_limits=umax, hinge_limits=hmax_h,
        loss_coefficient=float(loss_coefficient),
        rho=float(rho) if objective == "energy" else 0.0, R=R, tol=float(tol), dynamics=dyn)
    if not success and raise_on_failure:
        peaks = ", ".join(f"{nm} {x:.3g} N m" for nm, x in
                          zip(res.names, np.abs(res.u).max(axis=0), strict=True))
        raise ManeuverError(f"maneuver optimization failed: IPOPT status '{status}' after "
                            f"{iters} iterations; best iterate kept (largest defect "
                            f"{viol:.3g} rad, peak torques {peaks}); try a longer duration, "
                            "higher limits or more intervals", partial=res)
    return res


def _model_ranges(sc: Spacecraft, names: Sequence[str], rows: Sequence[range],
                  q0: np.ndarray, qT: np.ndarray):
    """The coordinate rows, lower and upper bounds of the hinges' ``limits`` (rad), checked
    at the start and the target; (None, None, None) if no hinge has limits. ``rows[k - 1]`` are
    the coordinates of hinge k."""
    out_rows, lo, hi = [], [], []
    for k, h in enumerate(sc.hinges, start=1):
        if h.limits is None:
            continue
        for j, (row, (a, b)) in enumerate(zip(rows[k - 1], h.limits, strict=True)):
            for label, q in (("start", q0), ("target", qT)):
                if not a <= q[row] <= b:
                    suffix = f".q{j + 1}" if len(h.limits) > 1 else ""
                    raise ModelError(f"{label}.{names[k]}{suffix}",
                                     f"{math.degrees(q[row]):.4g} deg",
                                     f"outside the model's hinge limits [{math.degrees(a):.4g}, "
                                     f"{math.degrees(b):.4g}] deg (hinge[{k - 1}].limits_rad): "
                                     "unreachable within them")
            out_rows.append(row)
            lo.append(a)
            hi.append(b)
    if not out_rows:
        return None, None, None
    return np.array(out_rows), np.array(lo), np.array(hi)


def _spatial_limits(layout, hmax_h: np.ndarray | None, q0: np.ndarray, qT: np.ndarray):
    """Hinge limits as coordinate rows with bounds (revolute and universal angles) and a path
    constraint q_w - cos(limit / 2) |q| >= 0 per ball joint (its rotation angle <= limit)."""
    if hmax_h is None:
        return None, None, None
    rows, lims, balls = [], [], []
    for k in range(1, layout.n):
        lim = float(hmax_h[k - 1])
        qs, c = int(layout.q_start[k]), int(layout.q_count[k])
        if layout.kinds[k] == "spherical":
            balls.append((qs, lim))
        else:
            rows += list(range(qs, qs + c))
            lims += [lim] * c
    for label, q in (("start", q0), ("target", qT)):
        over = _hinge_angles(layout, q[None, :])[0] - hmax_h
        if np.any(over > 1e-12):
            k = int(np.argmax(over)) + 1
            raise ModelError(f"{label}.{layout.body_names[k]}",
                             f"{math.degrees(over[k - 1] + hmax_h[k - 1]):.4g} deg",
                             f"outside the hinge limit {math.degrees(hmax_h[k - 1]):.4g} deg: "
                             "unreachable within the limits")
    path = None
    if balls:
        qs = ca.SX.sym("q", layout.nq)
        c = ca.vertcat(*[qs[s] - math.cos(0.5 * lim) * ca.norm_2(qs[s:s + 4])
                         for s, lim in balls])
        path = (ca.Function("ball_limits", [qs], [c]), np.zeros(len(balls)),
                np.full(len(balls), np.inf))
    if not rows:
        return None, None, path
    return np.array(rows), np.array(lims), path

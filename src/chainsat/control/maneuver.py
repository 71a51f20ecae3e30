"""Optimal rest-to-rest maneuvers on the nonlinear (exact) model, gravity torques included.

The paper's use (2), Sec. VII: torques G_E^0 on the main body (wheels or jets) and servo torques
G_H^(n-1,n) at the hinges steer the chain between attitudes. The problem

    minimize    int_0^T u^T R u dt                      ("torque2")
             or int_0^T sum_a (|u_a w_a| + c u_a^2) dt (+ rho u^2)  ("energy": electrical)
    subject to  the exact planar equations (casadi_model, Eq. (45) plus centripetal terms),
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
import os
import time as _time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import pandas as pd
from scipy.interpolate import CubicHermiteSpline

from ..errors import ModelError, OptionalModule, SimulationError
from ..linear import linearize
from ..model import Spacecraft
from .casadi_model import NLPDynamics, planar_dynamics
from .gramian import LinearSlew, min_duration_within_limits, min_energy_slew
from .results import actuator_table, driven_rates, expand_inputs, label_axes, new_figure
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


def _limits(name: str, value: float | Sequence[float] | None, m: int) -> np.ndarray | None:
    if value is None:
        return None
    arr = np.broadcast_to(np.asarray(value, dtype=float), (m,)).copy()
    if not np.all(arr > 0.0) or np.any(np.isnan(arr)):
        raise ModelError(name, value, "limits must be > 0 (one value or one per entry)")
    return arr


@dataclass
class Replay:
    """The designed torques flown open loop on the exact model (chainsat.simulation)."""

    sim: object
    target: np.ndarray
    omega: float
    names: list[str]
    actuators: list[int]
    u: np.ndarray

    @property
    def final_angle_error(self) -> np.ndarray:
        """phi(T) - phi_target per body, rad."""
        return np.asarray(self.sim.phi)[-1] - self.target

    @property
    def final_rate_error(self) -> np.ndarray:
        """dphi/dt(T) per body (target: rest), rad/s."""
        return np.asarray(self.sim.dphi)[-1]

    def hinge_excursion(self) -> np.ndarray:
        """Largest |phi_n| (rad) of each hinge n = 1..N along the replay's output samples."""
        return np.abs(np.asarray(self.sim.phi)[:, 1:]).max(axis=0)

    def actuators_table(self) -> pd.DataFrame:
        """Per-actuator metrics of the replay (see actuator_table)."""
        rates = driven_rates(len(self.target), self.actuators, self.sim.dphi)
        return actuator_table(self.sim.t, self.u, rates, self.names)


@dataclass
class ManeuverResult:
    """An optimal maneuver: node values of the Hermite-Simpson solution and its diagnostics.

    Attributes
    ----------
    spacecraft : Spacecraft
    t : (N+1,) node times, s.
    phi, dphi, ddphi : (N+1, n) relative angles (rad), rates (rad/s), accelerations (rad/s^2).
    u : (N+1, m) actuator torques at the nodes, N m (linear in between).
    actuators : list of int; names : list of str.
    phi_start, phi_target : (n,) rad.
    objective : str; objective_value : float (SI: N^2 m^2 s or J).
    success : bool; status : str (IPOPT return_status); iterations : int; solve_time : float s.
    max_violation : float
        Largest constraint violation of the returned point (scaled units: rad).
    guess : LinearSlew or None
        The linear closed-form optimum used as initial guess.
    """

    spacecraft: Spacecraft
    t: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray
    ddphi: np.ndarray
    u: np.ndarray
    actuators: list[int]
    names: list[str]
    phi_start: np.ndarray
    phi_target: np.ndarray
    objective: str
    objective_value: float
    success: bool
    status: str
    iterations: int
    solve_time: float
    max_violation: float
    torque_limits: np.ndarray | None = None
    hinge_limits: np.ndarray | None = None
    guess: LinearSlew | None = field(default=None, repr=False)
    loss_coefficient: float = 0.0
    rho: float = 0.0
    quadratic: bool = True
    R: np.ndarray | None = field(default=None, repr=False)
    tol: float = 1e-9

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

    @property
    def duration(self) -> float:
        """T, s."""
        return float(self.t[-1] - self.t[0])

    @property
    def n(self) -> int:
        """Number of bodies."""
        return self.phi.shape[1]

    def control(self, t: np.ndarray | float) -> np.ndarray:
        """Actuator torques (..., m) at times t (s): linear between nodes, as designed."""
        t = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), self.t[0], self.t[-1])
        return np.stack([np.interp(t, self.t, self.u[:, j]) for j in range(self.u.shape[1])],
                        axis=-1)

    def torque_functions(self):
        """(body_torque, hinge_torque) callables f(t, phi, dphi) -> (n,) for the simulator."""
        n = self.n

        def body(t: float, phi: np.ndarray, dphi: np.ndarray) -> np.ndarray:
            return expand_inputs(n, self.actuators, self.control(t)[0])[0]

        def hinge(t: float, phi: np.ndarray, dphi: np.ndarray) -> np.ndarray:
            return expand_inputs(n, self.actuators, self.control(t)[0])[1]

        return body, hinge

    def to_html(self, path: str | os.PathLike | None = None) -> str:
        """Interactive report of the maneuver (the chain animated beside its angles, torques
        with limits and power) as one self-contained HTML page, also written to ``path`` if
        given. Needs ``chainsat[view]``."""
        from ..view import report_html, write_page
        from ..view.sections import maneuver_motion

        page = report_html(self.spacecraft, modes=False, motions=[maneuver_motion(self)],
                           title=f"chainsat maneuver: {self.spacecraft.name}")
        if path is not None:
            write_page(path, page)
        return page

    def view(self, path: str | os.PathLike | None = None):
        """Open :meth:`to_html` in a web browser (written to ``path`` or a temporary file)."""
        from ..view import open_report

        return open_report(self.to_html(), path)

    def sample(self, per_interval: int = 10) -> tuple[np.ndarray, ...]:
        """Dense (t, phi, dphi, u) from the collocation interpolants (cubic Hermite states)."""
        k = np.arange(self.t.size - 1)[:, None] + np.linspace(0, 1, per_interval,
                                                              endpoint=False)[None, :]
        t = np.interp(np.append(k.ravel(), self.t.size - 1), np.arange(self.t.size), self.t)
        phi = CubicHermiteSpline(self.t, self.phi, self.dphi, axis=0)(t)
        dphi = CubicHermiteSpline(self.t, self.dphi, self.ddphi, axis=0)(t)
        return t, phi, dphi, self.control(t)

    def actuators_table(self, per_interval: int = 20) -> pd.DataFrame:
        """Peak torque, RMS torque, peak power, energies per actuator (design, dense samples)."""
        t, _, dphi, u = self.sample(per_interval)
        return actuator_table(t, u, driven_rates(self.n, self.actuators, dphi), self.names)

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
        return Replay(sim, self.phi_target, sc.orbit.rate, self.names, self.actuators,
                      self.control(np.asarray(sim.t)))

    def __repr__(self) -> str:
        peaks = np.max(np.abs(self.u), axis=0) if self.u.size else np.zeros(0)
        torques = ", ".join(f"{nm} {p:.3g}" for nm, p in zip(self.names, peaks, strict=True))
        return (f"ManeuverResult({self.spacecraft.name!r}, {self.objective}, "
                f"T = {self.duration:.4g} s ({self.duration / self.spacecraft.orbit.period:.3g}"
                f" orbit), {self.status} after {self.iterations} iterations; "
                f"peak torque N m: {torques})")

    def _repr_html_(self) -> str:
        from .. import display as d
        from ..plotting import TIME_MIN_LABEL

        table = self.actuators_table()
        rows = [(name, *(d.number(v, ".4g") for v in row)) for name, row in table.iterrows()]

        def draw(ax) -> None:
            t, phi, _, _ = self.sample(10)
            for j, b in enumerate(self.spacecraft.body_names):
                line, = ax.plot(t / 60.0, np.degrees(phi[:, j]), lw=0.9, label=b)
                ax.axhline(np.degrees(self.phi_target[j]), color=line.get_color(), ls="--",
                           lw=0.6)
            ax.set_xlabel(TIME_MIN_LABEL)
            ax.set_ylabel(r"$\phi_p$ (deg)")
            ax.legend(fontsize=6, ncol=4)

        verdict = (f"IPOPT {self.status} ({'success' if self.success else 'FAILED'}) after "
                   f"{self.iterations} iterations; max constraint violation "
                   f"{self.max_violation:.2e}; objective {self.objective_value:.6g}")
        return d.block(
            f"ManeuverResult: {self.spacecraft.name}, {self.objective}-optimal, "
            f"T = {self.duration:.4g} s",
            d.text(verdict), d.table(["actuator", *table.columns], rows), d.figure(draw))

    def summary(self) -> str:
        """Human-readable report of the design."""
        deg = np.degrees
        lines = [
            f"optimal maneuver of {self.spacecraft.name}: {self.objective} objective, "
            f"T = {self.duration:.6g} s ({self.duration / self.spacecraft.orbit.period:.4g} "
            f"orbits), {self.t.size - 1} Hermite-Simpson intervals",
            f"IPOPT: {self.status} ({'success' if self.success else 'FAILED'}) after "
            f"{self.iterations} iterations, {self.solve_time:.2f} s; max constraint violation "
            f"{self.max_violation:.2e}",
            "start  phi_deg = " + np.array2string(deg(self.phi_start), precision=4),
            "target phi_deg = " + np.array2string(deg(self.phi_target), precision=4),
            "design end state: at rest at the target by construction (boundary conditions); "
            "see the replay for the achieved error",
            f"objective value {self.objective_value:.6g} "
            + ("N^2 m^2 s" if self.objective == "torque2" else "(J + rho term)"),
            "", "actuators (design; power = torque x rate of the driven coordinate, orbiting "
            "frame):",
            self.actuators_table().to_string(float_format=lambda x: f"{x:.5g}"),
        ]
        lines += self._end_lines()
        return "\n".join(lines)

    def _end_lines(self) -> list[str]:
        """End torques beside the hold torque; hinge excursions against the limits."""
        fmt = lambda v: "[" + ", ".join(f"{x:+.4g}" for x in v) + "]"  # noqa: E731
        hold = self.hold_torque()
        out = ["", "torques at t = T (N m): " + fmt(self.u[-1])
               + "  (the optimum's last value; the chain is at rest but not in balance)"]
        if hold is None:
            out.append("hold torque at the target: these actuators cannot hold it statically")
        else:
            verdict = ""
            if self.torque_limits is not None:
                ok = bool(np.all(np.abs(hold) <= self.torque_limits))
                verdict = "; within the torque limits" if ok else "; EXCEEDS the torque limits"
            out.append("hold torque at the target (N m): " + fmt(hold) + verdict)
        if self.n > 1:
            exc = np.degrees(self.hinge_excursion())
            text = "largest |hinge angle| between nodes (interpolating cubic), deg: " + fmt(exc)
            if self.hinge_limits is not None:
                over = exc - np.degrees(self.hinge_limits)
                text += f"; worst excursion past the limit {max(float(over.max()), 0.0):.3g} deg"
            out.append(text)
        return out


    def to_xarray(self, per_interval: int = 10):
        """Dense time histories (Hermite interpolants of the solution) with metadata."""
        import xarray as xr

        t, phi, dphi, u = self.sample(per_interval)
        names = self.spacecraft.body_names
        rates = driven_rates(self.n, self.actuators, dphi)
        from ..io.model_file import dumps

        m = len(self.names)
        tl = self.torque_limits if self.torque_limits is not None else np.full(m, np.nan)
        hl = self.hinge_limits if self.hinge_limits is not None else np.full(self.n - 1, np.nan)
        hinges = [f"{names[k - 1]}-{names[k]}" for k in range(1, self.n)]
        data = {
            "phi": (("t", "body"), phi, {"units": "rad", "long_name": "relative angle phi_p"}),
            "theta": (("t", "body"), np.cumsum(phi, axis=1),
                      {"units": "rad", "long_name": "absolute angle phi_0p (Eq. 47)"}),
            "dphi": (("t", "body"), dphi,
                     {"units": "rad/s", "long_name": "relative rate dphi_p/dt"}),
            "torque": (("t", "actuator"), u, {"units": "N m", "long_name": "actuator torque"}),
            "power": (("t", "actuator"), u * rates,
                      {"units": "W", "long_name": "torque x driven rate (orbiting frame)"}),
            "phi_start": ("body", self.phi_start,
                          {"units": "rad", "long_name": "start relative angle (at rest)"}),
            "phi_target": ("body", self.phi_target,
                           {"units": "rad", "long_name": "target relative angle (at rest)"}),
            "torque_limit": ("actuator", np.asarray(tl, float),
                             {"units": "N m", "long_name": "|torque| limit (NaN: none)"}),
            "hinge_limit": ("hinge", np.asarray(hl, float),
                            {"units": "rad", "long_name": "|phi_n| limit (NaN: none)"}),
            "hinge_excursion": ("hinge", self.hinge_excursion(),
                                {"units": "rad", "long_name": "largest |phi_n| along the "
                                 "interpolating cubic (50 samples per interval)"}),
        }
        if self.R is not None:
            data["torque_weight"] = (("actuator", "actuator_2"), self.R,
                                     {"units": "1", "long_name": "R of the torque2 objective"})
        objective_text = {
            "torque2": "minimize integral of u^T R u dt (N^2 m^2 s)",
            "energy": "minimize integral of sum_a (|u_a w_a| + c u_a^2) dt (J), "
                      "w_a the driven rate, c = loss_coefficient, plus rho relative u^2",
        }[self.objective]
        attrs = {
            "title": f"chainsat optimal maneuver of {self.spacecraft.name}",
            "model": self.spacecraft.name,
            "dynamics": "exact planar equations" if self.quadratic
                        else "paper Eq. (45) (no centripetal terms)",
            "objective": self.objective, "objective_definition": objective_text,
            "objective_value": self.objective_value,
            "loss_coefficient_W_per_N2m2": self.loss_coefficient, "rho": self.rho,
            "boundary_conditions": "rest to rest: dphi = 0 at t = 0 and t = T",
            "actuators": ", ".join(self.names),
            "status": self.status, "success": int(self.success),
            "iterations": self.iterations, "max_violation": self.max_violation,
            "ipopt_tol": self.tol,
            "intervals": self.t.size - 1, "duration_s": self.duration,
            "transcription": "Hermite-Simpson collocation, torques linear per interval, "
                             "implicit dynamics; hinge limits at nodes and midpoints",
            "orbit_period_s": self.spacecraft.orbit.period,
            "spacecraft_toml": dumps(self.spacecraft),
        }
        return xr.Dataset(
            data,
            coords={"t": ("t", t, {"units": "s", "long_name": "time t since the start"}),
                    "orbits": ("t", t / self.spacecraft.orbit.period,
                               {"units": "1", "long_name": "orbital angle theta, in orbits"}),
                    "body": ("body", list(names), {"long_name": "body B_p"}),
                    "actuator": ("actuator", list(self.names),
                                 {"long_name": "actuator: body torque G_E or hinge torque G_H"}),
                    "actuator_2": ("actuator_2", list(self.names),
                                   {"long_name": "actuator (second index of R)"}),
                    "hinge": ("hinge", hinges, {"long_name": "hinge O_n"})},
            attrs=attrs)

    def to_pandas(self, per_interval: int = 10) -> pd.DataFrame:
        """Wide table of the dense time histories indexed by t (s)."""
        ds = self.to_xarray(per_interval)
        parts = [ds[v].to_pandas().add_prefix(f"{v}[").add_suffix("]")
                 for v in ("phi", "dphi", "torque", "power")]
        return pd.concat(parts, axis=1)

    def plot(self, replay: Replay | None = None):
        """Angles, rates, torques and power against time (replay dashed if given).

        The target angles (dashed), the hinge-angle limits and the torque limits (dotted) are
        drawn as lines; the title gives the duration.
        """
        from ..plotting import TIME_MIN_LABEL, angle_symbol

        T = self.duration
        fig, ax = new_figure(4, f"{self.spacecraft.name}: {self.objective}-optimal maneuver, "
                                f"T = {T:.4g} s ({T / self.spacecraft.orbit.period:.3g} orbit), "
                                f"{self.status}")
        t, phi, dphi, u = self.sample(10)
        rates = driven_rates(self.n, self.actuators, dphi)
        tm = t / 60.0
        for j, b in enumerate(self.spacecraft.body_names):
            line, = ax[0].plot(tm, np.degrees(phi[:, j]),
                               label=f"{angle_symbol(j, absolute=False)} {b}")
            ax[0].axhline(np.degrees(self.phi_target[j]), color=line.get_color(), ls="--",
                          lw=0.7)
            ax[1].plot(tm, np.degrees(dphi[:, j]), color=line.get_color(), label=b)
            if replay is not None:
                ts = np.asarray(replay.sim.t) / 60.0
                ax[0].plot(ts, np.degrees(np.asarray(replay.sim.phi)[:, j]), "--",
                           color=line.get_color(), lw=0.8)
        if self.hinge_limits is not None:
            for lim in np.unique(np.asarray(self.hinge_limits, dtype=float)):
                if np.isfinite(lim):
                    for sign in (1.0, -1.0):
                        ax[0].axhline(sign * np.degrees(lim), color="k", ls=":", lw=0.9)
        for j, nm in enumerate(self.names):
            line, = ax[2].plot(tm, u[:, j], label=nm)
            if self.torque_limits is not None and np.isfinite(self.torque_limits[j]):
                for sign in (1.0, -1.0):
                    ax[2].axhline(sign * self.torque_limits[j], color=line.get_color(),
                                  ls=":", lw=0.9)
            ax[3].plot(tm, u[:, j] * rates[:, j], label=nm)
        label_axes(ax, [r"$\phi_p$ (deg)", r"$\dot\phi_p$ (deg/s)", "torque $G$ (N m)",
                        "power $P$ (W)"], TIME_MIN_LABEL)
        return fig


# Without CasADi this class is never instantiated: maneuver() stops first, naming the extra.
class _BestIterate(ca.Callback if ca.is_available() else object):
    """IPOPT iteration callback keeping the least-infeasible (then cheapest) iterate."""

    def __init__(self, nx: int, ng: int, lbg: np.ndarray, ubg: np.ndarray,
                 feas_tol: float) -> None:
        ca.Callback.__init__(self)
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
             loss_coefficient: float = 0.0, _hint: bool = True) -> ManeuverResult:
    """Design an optimal rest-to-rest maneuver on the exact nonlinear model with IPOPT.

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

    Returns
    -------
    ManeuverResult
    """
    if objective not in OBJECTIVES:
        raise ModelError("objective", objective, f"must be one of {', '.join(OBJECTIVES)}")
    if not (isinstance(duration, int | float) and math.isfinite(duration) and duration > 0):
        raise ModelError("duration", duration, "must be a finite time > 0 s")
    if not (isinstance(intervals, int) and intervals >= 2):
        raise ModelError("intervals", intervals, "must be an integer >= 2")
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
    if not (np.isfinite(loss_coefficient) and loss_coefficient >= 0.0):
        raise ModelError("loss_coefficient", loss_coefficient, "must be >= 0 W/(N m)^2")
    if R is None:
        R = np.eye(m)
    R = np.asarray(R, dtype=float)
    if R.shape != (m, m) or not np.all(np.linalg.eigvalsh(0.5 * (R + R.T)) > 0):
        raise ModelError("R", R.tolist(), f"must be a {m} x {m} positive definite weight")
    if objective == "energy" and warm_start:
        first = maneuver(sc, phiT, duration, start=phi0, actuators=idx, objective="torque2",
                         torque_limits=umax, hinge_limits=hmax, R=R, intervals=intervals,
                         quadratic=quadratic, tol=tol, max_iter=max_iter,
                         raise_on_failure=raise_on_failure, _hint=_hint)
        return _solve(sc, lin, phi0, phiT, float(duration), idx, act_names, objective, umax,
                      hmax, R, intervals, quadratic, rho, tol, max_iter, raise_on_failure,
                      warm=first, loss=loss_coefficient, hint=_hint)
    return _solve(sc, lin, phi0, phiT, float(duration), idx, act_names, objective, umax, hmax,
                  R, intervals, quadratic, rho, tol, max_iter, raise_on_failure, warm=None,
                  loss=loss_coefficient, hint=_hint)


def _solve(sc, lin, phi0, phiT, T, idx, act_names, objective, umax, hmax, R, N, quadratic,
           rho, tol, max_iter, raise_on_failure, warm, loss=0.0,
           hint: bool = True) -> ManeuverResult:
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
        g_phi[:, 1:] = np.clip(g_phi[:, 1:], -hmax, hmax)

    dyn = planar_dynamics(sc.arrays, quadratic)
    sel = np.zeros((dyn.n_u, m))
    sel[idx, np.arange(m)] = 1.0
    nlp_parts = _collocation(dyn, T, N, sel, uscale, R, objective, rho, loss,
                             g_phi, g_dphi, g_u, phi0, phiT, hmax, umax, t_nodes)
    z, J, Jsi, g, lbg, ubg, lbx, ubx, z0, unpack = nlp_parts
    ng = g.numel()
    nlp = {"x": z, "f": J, "g": g}

    feas_tol = tol / 10.0
    tracker = _BestIterate(z.numel(), ng, lbg, ubg, feas_tol)
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.tol": tol, "ipopt.constr_viol_tol": feas_tol,
            "ipopt.max_iter": int(max_iter), "ipopt.mu_strategy": "adaptive",
            # the NLP is scaled already (rad-sized rows and variables): MUMPS's own scaling
            # only perturbs the pivoting (Table 1 energy: 188 iterations instead of 271)
            "ipopt.mumps_scaling": 0, "ipopt.mumps_permuting_scaling": 0,
            "iteration_callback": tracker, "iteration_callback_ignore_errors": True}
    solver = ca.nlpsol("maneuver", "ipopt", nlp, opts)
    t0 = _time.perf_counter()
    sol = solver(x0=z0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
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
    Xs, Vs, As = unpack(zsol)
    jsi = float(ca.Function("J", [z], [Jsi])(zsol))
    res = ManeuverResult(
        spacecraft=sc, t=t_nodes, phi=Xs[:n].T.copy(), dphi=(Xs[n:] / T).T.copy(),
        ddphi=(As[:, : N + 1] / T**2).T.copy(), u=(Vs * uscale[:, None]).T.copy(),
        actuators=list(idx),
        names=list(act_names), phi_start=phi0, phi_target=phiT, objective=objective,
        objective_value=jsi, success=success, status=status,
        iterations=int(stats.get("iter_count", -1)), solve_time=elapsed, max_violation=viol,
        torque_limits=umax, hinge_limits=hmax, guess=guess_slew, loss_coefficient=float(loss),
        rho=float(rho) if objective == "energy" else 0.0, quadratic=bool(quadratic),
        R=np.asarray(R, float), tol=float(tol))
    if not success and raise_on_failure:
        msg = _failure_message(res, lin, umax) if hint else _failure_message(res, lin, None)
        raise ManeuverError(msg, partial=res)
    return res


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
                 hmax: np.ndarray | None, umax: np.ndarray | None, t_nodes: np.ndarray):
    """Hermite-Simpson transcription with implicit dynamics, in SX.

    Decision variables (time tau = t / T, h = 1 / N): coordinates Q (n_q x N+1), scaled
    velocities W = T v (n_v x N+1), scaled accelerations A = T^2 a at the nodes and the interval
    midpoints (n_v x 2N+1), scaled torques V = u / uscale (m x N+1), and for "energy" the power
    slacks. Constraints: the implicit equations of motion r(q, v, a, u) = 0 at every node and
    midpoint (rows divided by ``dyn.residual_scale / T^2``, so in rad like the defects), the
    Simpson defects of q and W, hinge limits at the midpoint states (the node values are
    bounds), and the power split. No mass-matrix inverse appears: derivatives stay sparse.
    """
    nq, nv, m = dyn.n_q, dyn.n_v, sel.shape[1]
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
        c = dyn.q_equality.map(N + 1)(Q)
        g_list.append(ca.vec(c))
        lb_list.append(np.zeros(c.numel()))
        ub_list.append(np.zeros(c.numel()))
    if hmax is not None:  # between the nodes too: the midpoint of the interpolating cubic
        g_list.append(ca.vec(Qm[1:1 + hmax.size, :]))
        lb_list.append(np.tile(-hmax, N))
        ub_list.append(np.tile(hmax, N))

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
        lbQ[1:1 + hmax.size, :] = -hmax[:, None]
        ubQ[1:1 + hmax.size, :] = hmax[:, None]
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


def _failure_message(res: ManeuverResult, lin, umax: np.ndarray | None) -> str:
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

"""Control requirements in torque, power and energy per actuator (the paper's use 1, Sec. I).

For a class of maneuver or disturbance the estimate gives, per actuator, the peak and RMS
torque, the peak mechanical power and the energy (integral of |P| dt and of u^2 dt), computed
two ways side by side:

* slew (rest-to-rest to given angles in a given time):
  ``linear closed form`` = the minimum-energy control of the linear model (Eq. 57a) from the
  controllability Gramian (:mod:`chainsat.control.gramian`); ``exact optimizer`` = the
  minimum int u^2 maneuver on the nonlinear exact model with IPOPT (:mod:`.maneuver`).
* hold against a constant external torque on some bodies, or hold of an offset attitude
  against gravity, over a given time:
  ``linear closed form`` = the static torque of Eq. (57a) at rest, B_a u = K (phi_h - phi_eq)
  - T^T G_d (no motion, so no mechanical power); ``exact static`` = the same balance with the
  exact gravity-gradient torques at phi_h; ``exact LQR`` = an LQR hold (which does not know the
  disturbance) flown on the exact model from rest at phi_h, so the transient power shows.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..errors import ModelError
from ..linear import linearize
from ..model import Spacecraft
from .gramian import min_energy_slew
from .lqr import hold, lqr, static_hold_torque
from .maneuver import ManeuverResult, _angles, _names_3d, maneuver
from .results import actuator_table, driven_rates, resolution_note
from .statespace import input_names, resolve_actuators

METRICS = ["peak_torque_N_m", "rms_torque_N_m", "peak_power_W", "energy_abs_J",
           "torque2_N2_m2_s"]


@dataclass
class Estimate:
    """Requirement tables of one or more cases.

    Attributes
    ----------
    cases : list of (title, DataFrame)
        Each DataFrame has a (actuator, method) index and the METRICS columns.
    maneuvers : list of ManeuverResult
        The optimizer solutions behind the ``exact optimizer`` rows.
    """

    cases: list[tuple[str, pd.DataFrame]] = field(default_factory=list)
    maneuvers: list[ManeuverResult] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def to_pandas(self) -> pd.DataFrame:
        """All cases in one table indexed by (case, actuator, method)."""
        return pd.concat({title: df for title, df in self.cases}, names=["case"])

    def to_xarray(self):
        """The table as an xarray Dataset (dims case-actuator-method)."""
        return self.to_pandas().to_xarray()

    def summary(self) -> str:
        """Human-readable tables, one per case."""
        out = []
        for title, df in self.cases:
            out += [title, df.to_string(float_format=lambda x: f"{x:.4g}"), ""]
        out += self.notes
        return "\n".join(out).rstrip()

    def plot(self):
        """Bar charts of peak torque and |P| energy per actuator and method, per case."""
        from .results import new_figure

        fig, ax = new_figure(2 * max(1, len(self.cases)), "control requirement estimate")
        fig.get_layout_engine().set(hspace=0.1)
        for c, (title, df) in enumerate(self.cases):
            for r, metric in enumerate(("peak_torque_N_m", "energy_abs_J")):
                a = ax[2 * c + r]
                table = df[metric].unstack("method")
                table.plot.bar(ax=a, rot=0)
                a.set_ylabel({"peak_torque_N_m": "peak torque (N m)",
                              "energy_abs_J": r"energy $\int |P| dt$ (J)"}[metric])
                a.set_title(title, fontsize=8)
                a.grid(True, alpha=0.3)
        return fig


def _rows(table: pd.DataFrame, method: str) -> pd.DataFrame:
    t = table[METRICS].copy()
    t["method"] = method
    return t.set_index("method", append=True)


def _constant_table(u: np.ndarray, duration: float, names: Sequence[str]) -> pd.DataFrame:
    """Metrics of torques held constant at rest: no power, u^2 T."""
    u = np.asarray(u, dtype=float)
    return pd.DataFrame({"peak_torque_N_m": np.abs(u), "rms_torque_N_m": np.abs(u),
                         "peak_power_W": 0.0, "energy_abs_J": 0.0,
                         "torque2_N2_m2_s": u**2 * duration},
                        index=pd.Index(list(names), name="actuator"))


def estimate(sc: Spacecraft, *, slew: Mapping | Sequence[float] | None = None,
             duration: float | None = None,
             hold_torque: Sequence[float] | None = None,
             hold_attitude: Mapping | Sequence[float] | None = None,
             actuators: Sequence[str | int] | str | None = None,
             torque_limits: float | Sequence[float] | None = None, intervals: int = 40,
             lqr_hold: bool = True, samples: int = 400) -> Estimate:
    """Torque, power and energy needed per actuator for a slew and/or a hold.

    Parameters
    ----------
    sc : Spacecraft
    slew : (n,) array or mapping, optional
        Target relative angles of a rest-to-rest slew from equilibrium, rad (a mapping
        {``"phi0"`` | body | index: rad} changes only those angles). A three-dimensional
        model (or names such as ``"B0.roll"``) takes the targets of
        :func:`chainsat.control.maneuver.spatial_coordinates`; the linear closed form is then
        the Gramian optimum of the three-dimensional linear model in its minimal coordinates,
        the holds its statics, and the LQR rows fly :func:`chainsat.control.hold` in three
        dimensions (holds of the equilibrium attitude only).
    duration : float
        Slew time and hold time, s.
    hold_torque : (n,) array, optional
        Constant external torque G_E^p on each body to hold against, N m; for a
        three-dimensional model (n, 3), body components.
    hold_attitude : (n,) array or mapping, optional
        Attitude to hold against gravity (relative rad); default the equilibrium.
    actuators : see :func:`chainsat.control.statespace.resolve_actuators` (default G_E^0 and
        the hinge torques).
    torque_limits : float or (m,), optional
        Torque limits for the optimizer, N m.
    intervals : int
        Hermite-Simpson intervals of the optimizer.
    lqr_hold : bool
        Add the ``exact LQR`` rows for a hold (one closed-loop simulation).
    samples : int
        Samples of the closed-form linear histories.

    Returns
    -------
    Estimate
    """
    if duration is None or not (math.isfinite(duration) and duration > 0):
        raise ModelError("duration", duration, "must be a time > 0 s")
    if slew is None and hold_torque is None and hold_attitude is None:
        raise ModelError("estimate", None, "give a slew, a hold torque or a hold attitude")
    n = sc.n_bodies
    lin = linearize(sc, warn=False)
    if (lin.is_spatial or _names_3d(slew) or _names_3d(hold_attitude)
            or (hold_torque is not None and np.ndim(hold_torque) == 2)):
        lin = lin if lin.is_spatial else linearize(sc, warn=False, spatial=True)
        return _estimate_spatial(sc, lin, slew, duration, hold_torque, hold_attitude, actuators,
                                 torque_limits, intervals, lqr_hold, samples)
    idx = resolve_actuators(sc.body_names, actuators)
    names = [input_names(sc.body_names)[k] for k in idx]
    est = Estimate()
    period = sc.orbit.period
    when = f"{duration:.6g} s ({duration / period:.4g} orbit)"
    if slew is not None:
        target = _angles("slew", slew, lin.phi_eq, sc.body_names)
        change = ", ".join(f"phi{k} {math.degrees(d):+.4g} deg" for k, d in
                           enumerate(target - lin.phi_eq) if d != 0.0) or "no change"
        title = f"slew {change} in {when}, rest to rest"
        lin_slew = min_energy_slew(lin, lin.phi_eq, target, duration, idx)
        t = np.linspace(0.0, duration, samples + 1)
        x = lin_slew.state(t)
        u = lin_slew.control(t)
        lin_table = actuator_table(t, u, driven_rates(n, idx, x[:, n:]), names)
        opt = maneuver(sc, target, duration, start=lin.phi_eq, actuators=idx,
                       torque_limits=torque_limits, intervals=intervals)
        est.maneuvers.append(opt)
        df = pd.concat([_rows(lin_table, "linear closed form"),
                        _rows(opt.actuators_table(), "exact optimizer")]).sort_index(
            level=0, sort_remaining=False)
        est.cases.append((title, df.loc[names]))
    if hold_torque is not None or hold_attitude is not None:
        phi_h = _angles("hold_attitude", hold_attitude, lin.phi_eq, sc.body_names)
        dist = np.zeros(n) if hold_torque is None else np.asarray(hold_torque, dtype=float)
        if dist.shape != (n,):
            raise ModelError("hold_torque", list(dist), f"need {n} body torques in N m")
        parts = []
        if np.any(dist):
            parts.append("external torque " + ", ".join(
                f"{b} {d:+.4g} N m" for b, d in zip(sc.body_names, dist, strict=True) if d))
        if np.any(phi_h != lin.phi_eq):
            parts.append("attitude " + ", ".join(
                f"phi{k} {math.degrees(p):+.4g} deg" for k, p in enumerate(phi_h)
                if p != lin.phi_eq[k]))
        title = f"hold against {' and '.join(parts) or 'nothing'} for {when}"
        u_lin = static_hold_torque(sc, idx, phi_h, dist, linear=True)
        u_ex = static_hold_torque(sc, idx, phi_h, dist)
        frames = [_rows(_constant_table(u_lin, duration, names), "linear closed form"),
                  _rows(_constant_table(u_ex, duration, names), "exact static")]
        if lqr_hold:
            design = lqr(lin, idx, max_torque=max(float(np.abs(u_ex).max()), 1e-6) * 2.0)
            res = hold(sc, design, orbits=duration / period, phi0=phi_h, dphi0_rad_s=np.zeros(n),
                       phi_ref=phi_h, disturbance=dist, saturation=torque_limits,
                       samples_per_orbit=hold_samples(design, period, duration))
            _add_lqr_rows(est, frames, res)
        _add_case(est, title, frames, names)
    return est


def _estimate_spatial(sc: Spacecraft, lin, slew, duration: float, hold_torque, hold_attitude,
                      actuators, torque_limits, intervals: int, lqr_hold: bool,
                      samples: int) -> Estimate:
    """:func:`estimate` on the three-dimensional model (minimal coordinates x about the
    equilibrium; inputs per body axis and per hinge degree of freedom)."""
    from ..dynamics.spatial_linear import to_minimal
    from ..dynamics.system import dynamics_of
    from .maneuver import _affine_inputs, maneuver_spatial, spatial_coordinates
    from .spatial_hold import hold_spatial

    dynamics = dynamics_of(sc, spatial=True)
    model = dynamics.spatial_model
    lay = model.layout
    nq, nv = lay.nq, lay.nv
    idx = resolve_actuators(lin, actuators)
    names = [lin.input_names[k] for k in idx]
    est = Estimate()
    period = sc.orbit.period
    when = f"{duration:.6g} s ({duration / period:.4g} orbit)"
    y_eq = lin.state_eq
    B = lin.B[:, idx]  # generalized force (speed rows) per unit actuator torque

    def describe(q: np.ndarray) -> str:
        from .. import rotations as rt

        att = np.degrees(rt.quat_to_euler321(q[:4]))
        text = f"{lay.body_names[0]} pitch/roll/yaw " + "/".join(f"{a:+.4g}" for a in att)
        h = np.degrees(lay.hinge_coordinates(np.concatenate([q, np.zeros(nv)])))
        if h.size:
            text += ", hinges " + "/".join(f"{a:+.4g}" for a in h)
        return text + " deg"

    if slew is not None:
        q_target = spatial_coordinates(lay, "slew", slew, y_eq[:nq])
        y_target = np.concatenate([q_target, np.zeros(nv)])
        xT = to_minimal(model, y_eq, y_target)[:nv]
        title = f"slew to {describe(q_target)} in {when}, rest to rest"
        lin_slew = min_energy_slew(lin, np.zeros(nv), xT, duration, idx)
        t = np.linspace(0.0, duration, samples + 1)
        x = lin_slew.state(t)
        u = lin_slew.control(t)
        lin_table = actuator_table(t, u, x[:, nv:] @ B, names)
        opt = maneuver_spatial(sc, q_target, duration, start=y_eq[:nq], actuators=idx,
                               torque_limits=torque_limits, intervals=intervals)
        est.maneuvers.append(opt)
        df = pd.concat([_rows(lin_table, "linear closed form"),
                        _rows(opt.actuators_table(), "exact optimizer")]).sort_index(
            level=0, sort_remaining=False)
        est.cases.append((title, df.loc[names]))
    if hold_torque is not None or hold_attitude is not None:
        q_h = spatial_coordinates(lay, "hold_attitude", hold_attitude, y_eq[:nq])
        dist = (np.zeros((lay.n, 3)) if hold_torque is None
                else np.asarray(hold_torque, dtype=float))
        if dist.shape != (lay.n, 3):
            raise ModelError("hold_torque", np.asarray(hold_torque).tolist(),
                             f"need ({lay.n}, 3) body torques (body components) in N m")
        at_eq = bool(np.allclose(q_h, y_eq[:nq], rtol=0.0, atol=1e-15))
        parts = []
        if np.any(dist):
            parts.append("external torque " + ", ".join(
                f"{lay.body_names[k]} {np.array2string(dist[k], precision=4)} N m"
                for k in range(lay.n) if np.any(dist[k])))
        if not at_eq:
            parts.append(describe(q_h))
        title = f"hold against {' and '.join(parts) or 'nothing'} for {when}"
        y_h = np.concatenate([q_h, np.zeros(nv)])
        # linear statics: B_a u = K x_h - (generalized force of the disturbance)
        n_u = 3 * lay.n + nv - 3
        d_full = np.concatenate([dist.ravel(), np.zeros(nv - 3)])
        need = lin.K @ to_minimal(model, y_eq, y_h)[:nv] - lin.B @ d_full
        u_lin = _balance(B, need, names, "linear")
        # exact statics: zero accelerations at rest at the hold attitude
        f0, Bf = _affine_inputs(dynamics.symbolic())(q_h, np.zeros(nv))
        f0, Bf = np.array(f0).ravel(), np.array(Bf)
        u_ex = _balance(Bf[:, idx], -(f0 + Bf @ np.concatenate([d_full[:3 * lay.n],
                                                                 np.zeros(n_u - 3 * lay.n)])),
                        names, "exact")
        frames = [_rows(_constant_table(u_lin, duration, names), "linear closed form"),
                  _rows(_constant_table(u_ex, duration, names), "exact static")]
        if lqr_hold and at_eq:
            design = lqr(lin, idx, max_torque=max(float(np.abs(u_ex).max()), 1e-6) * 2.0)
            res = hold_spatial(sc, design, orbits=duration / period, y0=y_h,
                               disturbance=dist, saturation=torque_limits,
                               samples_per_orbit=hold_samples(design, period, duration))
            _add_lqr_rows(est, frames, res)
        _add_case(est, title, frames, names)
    return est


#: output samples per fastest closed-loop time constant of the LQR hold, and at most this many
#: samples in all (beyond it the figures are flagged as not resolved)
SAMPLES_PER_TIME_CONSTANT = 20
MAX_HOLD_SAMPLES = 200_000


def hold_samples(design, period: float, duration: float) -> int:
    """Output samples per orbit that resolve the hold's fastest closed-loop pole.

    The actuator figures (peak, RMS, energies) are sums over the output samples, so they are
    right only if the samples are closer than the fastest time constant 1 / max|p|: 20 per
    time constant (trapezoid error ~ 1/(12 * 20^2) ~ 2e-4 of a decaying exponential), at
    least the hold's default 400 per orbit, at most :data:`MAX_HOLD_SAMPLES` in the run (then
    :func:`~chainsat.control.results.resolution_note` says so).
    """
    fastest = float(np.max(np.abs(design.poles))) if len(design.poles) else 0.0
    per_orbit = max(400, math.ceil(SAMPLES_PER_TIME_CONSTANT * fastest * period))
    cap = max(400, math.floor(MAX_HOLD_SAMPLES * period / duration))
    return int(min(per_orbit, cap))


def _add_lqr_rows(est, frames: list, res) -> None:
    """The exact LQR hold's actuator rows and its pointing note (planar or 3-D hold)."""
    frames.append(_rows(res.actuators(), "exact LQR"))
    note = resolution_note(res.t, res.design.poles)
    if note:
        est.notes.append(note.replace("note: the actuator", "exact LQR: the actuator", 1))
    err = res.pointing()["max_error_deg"].max()
    est.notes.append(f"exact LQR hold: largest pointing error {err:.3g} deg (the LQR does not "
                     "know the disturbance; weights: 1 deg, max torque 2x static)")


def _add_case(est, title: str, frames: list, names: Sequence[str]) -> None:
    """One hold case: the rows of every route, grouped by actuator in ``names`` order."""
    df = pd.concat(frames).sort_index(level=0, sort_remaining=False)
    est.cases.append((title, df.loc[names]))


def _balance(B: np.ndarray, need: np.ndarray, names: Sequence[str], which: str) -> np.ndarray:
    """Least-squares torques with B u = need; ModelError if they cannot balance it."""
    u, *_ = np.linalg.lstsq(B, need, rcond=None)
    resid = float(np.abs(B @ u - need).max())
    if resid > 1e-9 * max(float(np.abs(need).max()), 1e-300):
        raise ModelError("actuators", list(names), f"cannot hold this attitude statically "
                         f"({which} model: unbalanced {resid:.3g}); add actuators or choose "
                         "another attitude")
    return u

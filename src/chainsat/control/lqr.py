"""Attitude hold: LQR on the linear model (Eq. 57a), flown on the nonlinear exact model.

The gain comes from the state-space form of :mod:`chainsat.control.statespace`
(x = [phi - phi_ref, dphi/dt]) with Bryson-style weights; the closed loop is integrated by
:func:`chainsat.simulation.simulate` on the exact planar equations with per-actuator torque
saturation, and the result reports pointing error, peak torque and control energy.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import control as ct
import numpy as np
import pandas as pd

from ..dynamics import exact
from ..errors import ModelError
from ..linear import LinearModel
from ..model import Spacecraft
from .results import (
    actuator_table,
    driven_rates,
    expand_inputs,
    hold_html,
    label_axes,
    new_figure,
    per_actuator,
    resolution_note,
    wide_table,
)
from .statespace import input_names, resolve_actuators


@dataclass(frozen=True)
class LQRDesign:
    """A state-feedback gain u = -K (x - x_ref) for the chosen actuators.

    Attributes
    ----------
    actuators : list of int
        Indices into u = [G_E^0..G_E^N, G_H^01..G_H^(N-1,N)].
    names : list of str
    K : (m, 2n) gain, N m per (rad, rad/s).
    S : (2n, 2n) Riccati solution.
    poles : (2n,) closed-loop eigenvalues of the linear model, rad/s.
    Q, R : weights used.
    lin : LinearModel
    """

    actuators: list[int]
    names: list[str]
    K: np.ndarray
    S: np.ndarray
    poles: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    lin: LinearModel

    def __repr__(self) -> str:
        p = np.asarray(self.poles)
        names = ", ".join(self.names) if len(self.names) <= 4 else (
            f"{', '.join(self.names[:3])}, ... ({len(self.names)})")
        return (f"LQRDesign({names}; {len(p)} closed-loop poles, slowest Re "
                f"{np.max(p.real):.3g} rad/s, fastest |p| {np.max(np.abs(p)):.3g} rad/s)")

    @property
    def damping_ratios(self) -> np.ndarray:
        """zeta = -Re(p) / |p| of each closed-loop pole."""
        return -self.poles.real / np.abs(self.poles)

    def static_torque(self, sc: Spacecraft, phi_ref: np.ndarray) -> np.ndarray:
        """Actuator torques (N m) that hold ``phi_ref`` at rest in the exact model.

        Solves B_a u = T^T dV/dtheta + k phi (gravity gradient, Eq. 10, and hinge springs)
        in the least-squares sense; raises ModelError if the actuators cannot balance it.
        """
        return static_hold_torque(sc, self.actuators, phi_ref)


def static_hold_torque(sc: Spacecraft, actuators: Sequence[int], phi_ref: np.ndarray,
                       disturbance: np.ndarray | None = None, linear: bool = False) -> np.ndarray:
    """Actuator torques holding the chain at rest at ``phi_ref`` (rad) against gravity.

    Parameters
    ----------
    sc : Spacecraft
    actuators : indices into u.
    phi_ref : (n,) relative angles to hold, rad.
    disturbance : (n,) external torques on each body, N m (G_E^p), to be cancelled.
    linear : bool
        Use the linear stiffness, u from B_a u = K (phi_ref - phi_eq) (Eq. 57a at rest),
        instead of the exact gravity-gradient torques.

    Returns
    -------
    (m,) array, N m. Raises ModelError if no torques of the chosen actuators balance it.
    """
    arrays = sc.arrays
    n = arrays.n
    T = exact.relative_to_absolute(n)
    phi_ref = np.asarray(phi_ref, dtype=float)
    if linear:
        from ..linear import linearize

        lin = linearize(sc, warn=False)
        need = lin.K @ (phi_ref - lin.phi_eq)
    else:
        model = exact.PlanarModel.from_arrays(arrays)
        need = T.T @ exact.gravity_torque_gradient(model, T @ phi_ref) + arrays.k * phi_ref
    if disturbance is not None:
        need = need - T.T @ np.asarray(disturbance, dtype=float)
    B = np.hstack([T.T, np.eye(n)[:, 1:]])[:, list(actuators)]
    u, *_ = np.linalg.lstsq(B, need, rcond=None)
    resid = np.abs(B @ u - need).max()
    if resid > 1e-9 * max(1.0, np.abs(need).max()):
        raise ModelError("actuators", [input_names(sc.body_names)[k] for k in actuators],
                         f"cannot hold this attitude statically (unbalanced torque "
                         f"{resid:.3g} N m); add actuators or choose another attitude")
    return u


def lqr(lin: LinearModel, actuators: Sequence[str | int] | str | None = None, *,
        max_angle: float = np.radians(1.0), max_rate: float | None = None,
        max_torque: float | Sequence[float] = 0.01, Q: np.ndarray | None = None,
        R: np.ndarray | None = None) -> LQRDesign:
    """Linear-quadratic regulator on the linear model for attitude hold.

    Minimizes integral (x^T Q x + u^T R u) dt for x' = A x + B u (see
    :func:`chainsat.control.statespace.to_statespace`). Unless Q and R are given, Bryson's rule:
    Q = diag(1/max_angle^2 (n), 1/max_rate^2 (n)), R = diag(1/max_torque^2).

    Parameters
    ----------
    lin : LinearModel
    actuators : see :func:`chainsat.control.statespace.resolve_actuators` (default: G_E^0 and
        the hinge torques).
    max_angle : float
        Acceptable relative-angle error, rad (default 1 deg).
    max_rate : float, optional
        Acceptable rate error, rad/s (default 10 Omega max_angle: max_angle corrected in
        about a sixtieth of an orbit).
    max_torque : float or (m,) sequence
        Acceptable torque per actuator, N m.
    Q, R : arrays, optional
        Explicit weights (override the Bryson values).

    Returns
    -------
    LQRDesign
    """
    idx = resolve_actuators(lin, actuators)
    m, n = len(idx), lin.n
    A, B = lin.state_matrices()
    B = B[:, idx]
    if max_rate is None:
        max_rate = 10.0 * max_angle * max(lin.omega, 1e-12)
    if Q is None:
        if not (max_angle > 0 and max_rate > 0):
            raise ModelError("max_angle/max_rate", (max_angle, max_rate), "must be > 0")
        Q = np.diag(np.concatenate([np.full(n, max_angle**-2.0), np.full(n, max_rate**-2.0)]))
    if R is None:
        R = np.diag(per_actuator("max_torque", max_torque, m) ** -2.0)
    Q = np.asarray(Q, dtype=float)
    R = np.asarray(R, dtype=float)
    if Q.shape != (2 * n, 2 * n):
        raise ModelError("Q", Q.shape, f"must be {2 * n} x {2 * n}")
    if R.shape != (m, m):
        raise ModelError("R", R.shape, f"must be {m} x {m} (one row per actuator)")
    try:
        K, S, E = ct.lqr(A, B, Q, R)
    except Exception as err:  # python-control raises several types for a failed Riccati
        raise ModelError("actuators", [input_names(lin)[k] for k in idx],
                         f"LQR failed ({err}); is the chain stabilizable from them?") from None
    names = [input_names(lin)[k] for k in idx]
    return LQRDesign(idx, names, np.asarray(K), np.asarray(S), np.asarray(E), Q, R, lin)


@dataclass
class HoldResult:
    """Closed-loop attitude hold on the exact model.

    Attributes
    ----------
    design : LQRDesign
    sim : SimulationResult from :func:`chainsat.simulation.simulate`.
    phi_ref : (n,) held relative angles, rad.
    u : (nt, m) actuator torques as applied (after saturation), N m.
    saturation : (m,) limits, N m, or None.
    """

    design: LQRDesign
    sim: object
    phi_ref: np.ndarray
    u: np.ndarray
    saturation: np.ndarray | None
    disturbance: np.ndarray | None = None
    _table: pd.DataFrame | None = field(default=None, repr=False)

    def __repr__(self) -> str:
        worst = (float(np.max(np.abs(np.degrees(self.pointing_error[-1]))))
                 if len(self.u) else float("nan"))
        return (f"<HoldResult {self.design.lin.body_names[0]}...: {self.sim.orbits[-1]:.3g} "
                f"orbits, {len(self.design.names)} actuators, final worst pointing error "
                f"{worst:.3g} deg>")

    def _repr_html_(self) -> str:
        return hold_html(self, "LQR attitude hold on the exact model")

    @property
    def t(self) -> np.ndarray:
        """Time, s."""
        return np.asarray(self.sim.t)

    @property
    def pointing_error(self) -> np.ndarray:
        """(nt, n) absolute-angle error phi_0p - phi_0p,ref of each body, rad (Eq. 47)."""
        return np.cumsum(np.asarray(self.sim.phi) - self.phi_ref, axis=1)

    def actuators(self) -> pd.DataFrame:
        """Per-actuator peak/RMS torque, peak power and energies (see actuator_table)."""
        if self._table is None:
            rates = driven_rates(len(self.phi_ref), self.design.actuators, self.sim.dphi)
            self._table = actuator_table(self.t, self.u, rates, self.design.names)
        return self._table

    def pointing(self) -> pd.DataFrame:
        """Per body: max, RMS and final |pointing error| in degrees."""
        e = np.degrees(self.pointing_error)
        return pd.DataFrame({
            "max_error_deg": np.abs(e).max(axis=0),
            "rms_error_deg": np.sqrt(np.mean(e**2, axis=0)),
            "final_error_deg": np.abs(e[-1]),
        }, index=pd.Index(self.design.lin.body_names, name="body"))

    def summary(self) -> str:
        """Human-readable report."""
        sat = "none" if self.saturation is None else ", ".join(
            f"{x:g}" for x in self.saturation)
        lines = [f"LQR attitude hold on the exact model, {self.sim.orbits[-1]:.3g} orbits, "
                 f"saturation (N m): {sat}",
                 "closed-loop poles (linear, rad/s): " + ", ".join(
                     f"{p.real:.3e}{p.imag:+.3e}j" for p in self.design.poles),
                 "", "pointing error (absolute angles):",
                 self.pointing().to_string(float_format=lambda x: f"{x:.5g}"),
                 "", "actuators:", self.actuators().to_string(float_format=lambda x: f"{x:.5g}")]
        note = resolution_note(self.t, self.design.poles)
        if note:
            lines.append(note)
        return "\n".join(lines)

    def to_xarray(self):
        """Time histories: angles, rates, pointing error, torques, power."""
        import xarray as xr

        names = self.design.lin.body_names
        rates = driven_rates(len(names), self.design.actuators, self.sim.dphi)
        ds = xr.Dataset(
            {"phi": (("t", "body"), np.asarray(self.sim.phi), {"units": "rad"}),
             "dphi": (("t", "body"), np.asarray(self.sim.dphi), {"units": "rad/s"}),
             "pointing_error": (("t", "body"), self.pointing_error, {"units": "rad"}),
             "torque": (("t", "actuator"), self.u, {"units": "N m"}),
             "power": (("t", "actuator"), self.u * rates, {"units": "W"})},
            coords={"t": ("t", self.t, {"units": "s"}), "body": names,
                    "actuator": self.design.names},
            attrs={"description": "LQR attitude hold, exact model"})
        return ds

    def to_pandas(self) -> pd.DataFrame:
        """Wide table of the time histories, indexed by time (s): one column per variable and
        body (``phi[B0]``) or actuator (``torque[G_E^0]``)."""
        return wide_table(self.to_xarray())

    def plot(self):
        """Pointing error, torques and power against orbits."""
        fig, ax = new_figure(3, "LQR attitude hold (exact model)")
        x = np.asarray(self.sim.orbits)
        for j, b in enumerate(self.design.lin.body_names):
            ax[0].plot(x, np.degrees(self.pointing_error[:, j]), label=b)
        rates = driven_rates(len(self.phi_ref), self.design.actuators, self.sim.dphi)
        for j, nm in enumerate(self.design.names):
            ax[1].plot(x, self.u[:, j], label=nm)
            ax[2].plot(x, self.u[:, j] * rates[:, j], label=nm)
        from ..plotting import THETA_LABEL

        label_axes(ax, [r"pointing error $\phi_{0p} - \phi_{0p,\mathrm{ref}}$ (deg)",
                        "torque $G$ (N m)", "power $P$ (W)"], THETA_LABEL)
        return fig


def feedback_law(design: LQRDesign, phi_ref: np.ndarray, u_ff: np.ndarray,
                 saturation: np.ndarray | None):
    """u(phi, dphi) = sat(u_ff - K [phi - phi_ref, dphi]) for the chosen actuators."""
    K = design.K

    def law(phi: np.ndarray, dphi: np.ndarray) -> np.ndarray:
        u = u_ff - K @ np.concatenate([np.asarray(phi) - phi_ref, np.asarray(dphi)])
        if saturation is not None:
            u = np.clip(u, -saturation, saturation)
        return u

    return law


def hold(sc: Spacecraft, design: LQRDesign, orbits: float = 1.0, *,
         phi0: np.ndarray | None = None, dphi0_rad_s: np.ndarray | None = None,
         dphi0_dtheta: np.ndarray | None = None, phi_ref: np.ndarray | None = None,
         disturbance: np.ndarray | None = None,
         saturation: float | Sequence[float] | None = None, samples_per_orbit: int = 400,
         rtol: float = 1e-9, atol: float = 1e-12) -> HoldResult:
    """Fly an LQR attitude hold on the exact model with actuator saturation.

    Parameters
    ----------
    sc : Spacecraft
    design : LQRDesign
        From :func:`lqr`.
    orbits : float
        Duration in orbits.
    phi0 : (n,) array, optional
        Initial relative angles, rad; default ``sc.initial``.
    dphi0_rad_s, dphi0_dtheta : (n,) array, optional
        Initial relative rates, either in rad/s (the unit of the state space and the LQR
        design) or as d/dtheta, per radian of orbit (the simulator's unit); give at most one.
        Default ``sc.initial``.
    phi_ref : (n,) array, optional
        Attitude to hold (relative, rad); default the linearization point. A static
        feed-forward torque (:func:`static_hold_torque`) holds it against gravity.
    disturbance : (n,) array, optional
        Constant external torques G_E^p on each body, N m (not known to the controller).
    saturation : float or (m,), optional
        Torque limit per actuator, N m.

    Returns
    -------
    HoldResult
        (a :class:`~chainsat.control.spatial_hold.SpatialHoldResult` for a three-dimensional
        design: it flies the exact three-dimensional model from ``sc``'s initial state)
    """
    if design.lin.is_spatial:
        from .spatial_hold import hold_spatial

        if phi0 is not None or dphi0_rad_s is not None or dphi0_dtheta is not None or (
                phi_ref is not None):
            raise ModelError("phi0/dphi0/phi_ref", "three-dimensional design",
                             "give a three-dimensional start as y0 to "
                             "chainsat.control.spatial_hold.hold_spatial")
        return hold_spatial(sc, design, orbits, disturbance=disturbance, saturation=saturation,
                            samples_per_orbit=samples_per_orbit, rtol=rtol, atol=atol)
    from ..model import InitialState
    from ..simulation import Inputs, OutputTimes, Solver, simulate

    n = sc.n_bodies
    phi_ref = design.lin.phi_eq.copy() if phi_ref is None else np.asarray(phi_ref, float)
    sat = per_actuator("saturation", saturation, len(design.actuators))
    u_ff = static_hold_torque(sc, design.actuators, phi_ref)
    law = feedback_law(design, phi_ref, u_ff, sat)
    dist = np.zeros(n) if disturbance is None else np.asarray(disturbance, float)
    cache: dict = {}

    def torques(t: float, phi: np.ndarray, dphi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = (t, phi.tobytes(), dphi.tobytes())
        if cache.get("key") != key:  # body and hinge callables share one evaluation
            cache["key"] = key
            cache["value"] = expand_inputs(n, design.actuators, law(phi, dphi))
        return cache["value"]

    if dphi0_rad_s is not None and dphi0_dtheta is not None:
        raise ModelError("dphi0_rad_s", "given with dphi0_dtheta",
                         "give the initial rates in one unit only")
    dphi0 = dphi0_dtheta
    if dphi0_rad_s is not None:
        dphi0 = np.asarray(dphi0_rad_s, dtype=float) / sc.orbit.rate
    initial = None
    if phi0 is not None or dphi0 is not None:
        initial = InitialState(tuple(np.ravel(np.zeros(n) if phi0 is None else phi0)),
                               tuple(np.ravel(np.zeros(n) if dphi0 is None else dphi0)))
    inputs = Inputs(lambda t, p, d: torques(t, p, d)[0] + dist,
                    lambda t, p, d: torques(t, p, d)[1])
    res = simulate(sc, OutputTimes(orbits, samples_per_orbit), "exact", initial=initial,
                   inputs=inputs, solver=Solver(rtol=rtol, atol=atol))
    u = np.array([law(p, d) for p, d in zip(np.asarray(res.phi), np.asarray(res.dphi),
                                             strict=True)])
    return HoldResult(design, res, phi_ref, u, sat, dist if disturbance is not None else None)

"""LQR attitude hold flown on the exact three-dimensional model, with saturation.

The design is :func:`chainsat.control.lqr.lqr` on the three-dimensional linear model (minimal
coordinates: small rotations of B0 and of spherical hinges, hinge angles); the feedback reads
the same coordinates off the nonlinear state (:func:`chainsat.floquet.to_minimal`), so the
loop is closed on the exact dynamics of :mod:`chainsat.dynamics.articulated`. The inputs are
body torques per axis (body components) and hinge torques per degree of freedom.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..dynamics.spatial_model import SpatialModel
from ..dynamics.system import dynamics_of
from ..errors import ModelError
from ..model import Spacecraft
from .results import (
    actuator_table,
    hold_html,
    label_axes,
    new_figure,
    per_actuator,
    resolution_note,
    wide_table,
)


@dataclass
class SpatialHoldResult:
    """Closed-loop three-dimensional hold.

    Attributes
    ----------
    design : LQRDesign
    sim : SpatialSimulationResult
    u : (nt, m) applied actuator torques (after saturation), N m
    rates : (nt, m) the speed each actuator drives (body angular velocity component about the
        torque's axis, relative to F_t, or the hinge speed), rad/s
    saturation : (m,) limits, N m, or None
    """

    design: object
    sim: object
    u: np.ndarray
    rates: np.ndarray
    saturation: np.ndarray | None
    disturbance: np.ndarray | None = None
    _table: pd.DataFrame | None = field(default=None, repr=False)

    def __repr__(self) -> str:
        worst = float(np.max(self.pointing_error_deg[-1])) if len(self.u) else float("nan")
        return (f"<SpatialHoldResult {self.sim.spacecraft.name}: {self.sim.orbits[-1]:.3g} "
                f"orbits, final worst pointing error {worst:.3g} deg, {self.sim.status}>")

    @property
    def t(self) -> np.ndarray:
        """Time, s."""
        return np.asarray(self.sim.t)

    @property
    def pointing_error_deg(self) -> np.ndarray:
        """(nt, n) each body's rotation angle away from its held attitude, deg."""
        q = self.sim.quaternion
        q_ref = self.sim.layout.quaternions(self.design.lin.state_eq)
        dots = np.abs(np.einsum("tka,ka->tk", q, q_ref))
        return np.degrees(2.0 * np.arccos(np.clip(dots, 0.0, 1.0)))

    def actuators(self) -> pd.DataFrame:
        """Per-actuator peak and RMS torque, peak power and energies."""
        if self._table is None:
            self._table = actuator_table(self.t, self.u, self.rates, self.design.names)
        return self._table

    def pointing(self) -> pd.DataFrame:
        """Per body: max, RMS and final pointing error, deg."""
        e = self.pointing_error_deg
        return pd.DataFrame({"max_error_deg": e.max(axis=0),
                             "rms_error_deg": np.sqrt(np.mean(e**2, axis=0)),
                             "final_error_deg": e[-1]},
                            index=pd.Index(self.sim.spacecraft.body_names, name="body"))

    def summary(self) -> str:
        """Human-readable report."""
        sat = "none" if self.saturation is None else ", ".join(f"{x:g}" for x in self.saturation)
        stable = bool(np.all(np.real(self.design.poles) < 0))
        lines = [f"LQR attitude hold on the exact three-dimensional model, "
                 f"{self.sim.orbits[-1]:.3g} orbits, saturation (N m): {sat}",
                 f"closed loop (linear): {'stable' if stable else 'NOT stable'}, slowest pole "
                 f"{np.max(np.real(self.design.poles)):.3e} rad/s",
                 "", "pointing error (rotation from the held attitude):",
                 self.pointing().to_string(float_format=lambda x: f"{x:.5g}"),
                 "", "actuators:", self.actuators().to_string(float_format=lambda x: f"{x:.5g}")]
        if self.saturation is not None:
            hit = np.any(np.abs(self.u) >= self.saturation * (1 - 1e-12), axis=0)
            lines.append("saturated: " + (", ".join(n for n, h in zip(self.design.names, hit,
                                                                       strict=True) if h)
                                          or "never"))
        note = resolution_note(self.t, self.design.poles)
        if note:
            lines.append(note)
        return "\n".join(lines)

    def to_xarray(self):
        """Time histories: quaternions, pointing error per body, torques and power per
        actuator (CF-style units and long names)."""
        import xarray as xr

        names = list(self.sim.spacecraft.body_names)
        ds = xr.Dataset(
            {"quaternion": (("t", "body", "component"), np.asarray(self.sim.quaternion),
                            {"units": "1", "long_name": "body to orbital frame F_t quaternion, "
                             "scalar first"}),
             "pointing_error": (("t", "body"), np.radians(self.pointing_error_deg),
                                {"units": "rad", "long_name": "rotation from the held "
                                 "attitude"}),
             "torque": (("t", "actuator"), self.u, {"units": "N m",
                                                    "long_name": "applied actuator torque"}),
             "power": (("t", "actuator"), self.u * self.rates,
                       {"units": "W", "long_name": "actuator mechanical power"})},
            coords={"t": ("t", self.t, {"units": "s", "long_name": "time since start"}),
                    "body": names, "component": ["w", "x", "y", "z"],
                    "actuator": list(self.design.names)},
            attrs={"description": "LQR attitude hold, exact three-dimensional model"})
        return ds

    def to_pandas(self) -> pd.DataFrame:
        """Wide table of the time histories, indexed by time (s): one column per variable and
        body (``quaternion[hub,w]``) or actuator (``torque[G_E[hub].x]``)."""
        return wide_table(self.to_xarray())

    def _repr_html_(self) -> str:
        return hold_html(self, "LQR attitude hold on the exact three-dimensional model")

    def plot(self):
        """Pointing error per body and torques against orbits."""
        fig, ax = new_figure(2, "LQR attitude hold (exact three-dimensional model)")
        x = np.asarray(self.sim.orbits)
        for j, b in enumerate(self.sim.spacecraft.body_names):
            ax[0].plot(x, self.pointing_error_deg[:, j], label=b)
        for j, nm in enumerate(self.design.names):
            ax[1].plot(x, self.u[:, j], label=nm)
        from ..plotting import THETA_LABEL

        label_axes(ax, ["pointing error (deg)", "torque (N m)"], THETA_LABEL)
        return fig


def _expand(model: SpatialModel, idx: Sequence[int], u: np.ndarray):
    """Actuator torques -> (body_torque (n, 3), hinge_torque (nv - 3,))."""
    n = model.n
    full = np.zeros(3 * n + model.layout.nv - 3)
    full[list(idx)] = u
    return full[:3 * n].reshape(n, 3), full[3 * n:]


def hold_spatial(sc: Spacecraft, design, orbits: float = 1.0, *,
                 y0: np.ndarray | None = None,
                 disturbance: np.ndarray | None = None,
                 saturation: float | Sequence[float] | None = None,
                 samples_per_orbit: int = 400, rtol: float = 1e-9,
                 atol: float = 1e-12) -> SpatialHoldResult:
    """Fly a three-dimensional LQR hold (see :func:`chainsat.control.hold`).

    Parameters
    ----------
    sc : Spacecraft
    design : LQRDesign
        From :func:`chainsat.control.lqr` on ``chainsat.linearize(sc)`` (three-dimensional).
    orbits : float
    y0 : array, optional
        Initial state (layout of :mod:`chainsat.dynamics.coordinates`); default the model
        file's initial state.
    disturbance : (n, 3) array, optional
        Constant external torques on the bodies (body axes), N m, unknown to the controller.
    saturation : float or (m,), optional
        Torque limit per actuator, N m.
    """
    from ..floquet import to_minimal
    from ..simulation import Inputs, OutputTimes, Solver, simulate

    lin = design.lin
    if not lin.is_spatial:
        raise ModelError("design", "planar", "use chainsat.control.hold for a planar design")
    model = dynamics_of(sc, spatial=True).spatial_model
    y_ref = lin.state_eq
    sat = per_actuator("saturation", saturation, len(design.actuators))
    dist = np.zeros((model.n, 3)) if disturbance is None else np.asarray(disturbance, float)
    if dist.shape != (model.n, 3):
        raise ModelError("disturbance", dist.shape, f"must be ({model.n}, 3), N m")
    K = design.K

    def law(y: np.ndarray) -> np.ndarray:
        u = -K @ to_minimal(model, y_ref, y)
        return u if sat is None else np.clip(u, -sat, sat)

    cache: dict = {}

    def inputs(t: float, y: np.ndarray):
        key = (t, y.tobytes())
        if cache.get("key") != key:
            cache["key"] = key
            cache["value"] = _expand(model, design.actuators, law(y))
        return cache["value"]

    sim = simulate(sc, OutputTimes(orbits, samples_per_orbit), "exact",
                   initial=None if y0 is None else np.asarray(y0, dtype=float),
                   inputs=Inputs(lambda t, y: inputs(t, y)[0] + dist,
                                 lambda t, y: inputs(t, y)[1]),
                   solver=Solver(rtol=rtol, atol=atol), spatial=True)
    u = np.array([law(y) for y in sim.y])
    lay = model.layout
    nv = lay.nv
    # the speed each actuator drives: body torque axes see the body's rate relative to F_t
    w = sim.omega_body.reshape(len(sim.t), -1)
    speeds = np.hstack([w, sim.y[:, lay.nq + 3:lay.nq + nv]])
    rates = speeds[:, list(design.actuators)]
    return SpatialHoldResult(design, sim, u, rates, sat, dist if disturbance is not None
                             else None)

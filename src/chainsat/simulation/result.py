"""The result of a time simulation: trajectory, inputs, diagnostics and exporters."""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Literal

import numpy as np

from ..dynamics import exact
from ..io.atomic import atomic_write_bytes
from .base import SimulationResult

#: ``to_xarray(hinge_loads=None)`` includes the hinge forces up to this many bodies: the
#: Eq. (31) route is the paper's literal O(N^3)-per-sample transcription.
HINGE_LOADS_MAX_BODIES = 12

UNITS = {
    "phi": "rad", "dphi": "rad/s", "phi_abs": "rad", "dphi_abs": "rad/s",
    "ddphi_abs": "rad/s^2", "phi_abs_deg": "degree", "dphi_abs_dtheta": "1",
    "body_torque": "N m", "hinge_torque": "N m", "spring_damper_torque": "N m",
    "jacobi": "J", "hinge_force_t1": "N", "hinge_force_t2": "N",
}


@dataclass(frozen=True, eq=False)
class EnergyBalance:
    """The energy balance of a trajectory (:meth:`SimulationResult.energy_balance`).

    Attributes
    ----------
    t : (m,) sample times, s.
    delta_h : (m,) h(t) - h(0), J.
    work_inputs : (m,) work done by the body and hinge torques from 0 to t, J.
    work_dampers : (m,) work done by the hinge dampers from 0 to t (<= 0), J.
    floor : float
        Energies at or below this are round-off (:attr:`SimulationResult.energy_floor`), J.
    """

    t: np.ndarray
    delta_h: np.ndarray
    work_inputs: np.ndarray
    work_dampers: np.ndarray
    floor: float

    @property
    def work(self) -> np.ndarray:
        """(m,) work of inputs and dampers from 0 to t, J."""
        return self.work_inputs + self.work_dampers

    @property
    def residual(self) -> np.ndarray:
        """(m,) h(t) - h(0) - work(t), J: zero for an energy-consistent trajectory."""
        return self.delta_h - self.work

    @property
    def scale(self) -> float:
        """The largest of max_t |h(t) - h(0)| and max_t |work(t)|, J."""
        if not self.t.size:
            return float("nan")
        return float(max(np.max(np.abs(self.delta_h)), np.max(np.abs(self.work))))

    @property
    def max_residual(self) -> float:
        """max_t |residual(t)|, J."""
        return float(np.max(np.abs(self.residual))) if self.t.size else float("nan")

    @property
    def relative_residual(self) -> float:
        """``max_residual / scale``; NaN if ``scale`` is not above ``floor`` (no energy was
        exchanged, e.g. a damped chain at rest in equilibrium): use ``max_residual``."""
        scale = self.scale
        return self.max_residual / scale if scale > self.floor else float("nan")


@dataclass(frozen=True, eq=False, kw_only=True)
class PlanarSimulationResult(SimulationResult):
    """A simulated trajectory of the planar chain, in the paper's variables.

    Besides the three-dimensional view that every run offers (:class:`SimulationResult`:
    ``quaternion``, ``euler_deg``, ``omega_body``, ``hinge_loads()``), it holds the paper's
    angles and rates, the applied torques and the paper's hinge-force routes (Eq. 31).

    Attributes
    ----------
    phi, dphi : (nt, n) relative angles phi_p (rad) and rates dphi_p/dt (rad/s) (Eq. 47).
    phi_abs, dphi_abs : (nt, n) absolute angles phi_0p from the local vertical (rad), rad/s.
    ddphi_abs : (nt, n) absolute angular accelerations from the model's equations, rad/s^2.
    body_torque : (nt, n) external torques G_E^p as applied, N m.
    hinge_torque : (nt, N) input hinge torques G_H^(n-1,n) as applied, one column per hinge
        O_1..O_N (like the Dataset's ``hinge`` dimension), N m; the hinge springs and dampers
        of the model are in ``spring_damper_torque``. The constructor also accepts the
        (nt, N+1) layout with an unused column 0 (the simulator's input convention) and drops
        that column.
    spring_damper_torque : (nt, N) -k phi_n - d dphi_n/dt per hinge, N m (same layout).
    model : str
        ``paper``, ``exact``, ``inverse-square`` or ``linear``.
    jacobi_values : (nt,) Jacobi integral of the model along the trajectory, J.
    jacobi_reference : float
        The Jacobi integral at rest in equilibrium (J); ``jacobi_drift`` divides by the
        excitation energy h(0) - jacobi_reference.

    The fields of :class:`SimulationResult` (``spacecraft``, ``t``, ``status``, ``message``,
    ``settings``, ``dynamics``) come first.

    Notes
    -----
    The energy diagnostics: :meth:`jacobi_drift` (how far h moved from h(0)) is a conservation
    check only when nothing does work on the chain (:attr:`does_work` is False) and the model
    conserves h (not ``paper``). When inputs or hinge dampers act, :meth:`energy_balance`
    compares the change of h with the work they did along the trajectory.
    """

    phi: np.ndarray
    dphi: np.ndarray
    phi_abs: np.ndarray
    dphi_abs: np.ndarray
    ddphi_abs: np.ndarray
    body_torque: np.ndarray
    hinge_torque: np.ndarray
    spring_damper_torque: np.ndarray
    model: str
    jacobi_values: np.ndarray | None = None
    jacobi_reference: float = 0.0

    def __post_init__(self) -> None:
        n = np.shape(self.phi)[1] if np.ndim(self.phi) == 2 else 0
        for name in ("hinge_torque", "spring_damper_torque"):
            value = np.asarray(getattr(self, name))
            if value.ndim == 2 and n and value.shape[1] == n:  # column 0 is B0's: no hinge
                object.__setattr__(self, name, value[:, 1:])

    # ---- views ----------------------------------------------------------------------------
    def _energy_line(self) -> str:
        if self.does_work:
            rel = self.energy_balance().relative_residual
            return (f"energy balance residual {rel:.2e}" if np.isfinite(rel)
                    else "energy balance: no energy exchanged")
        rel = self.jacobi_drift()
        return (f"Jacobi drift {rel:.2e}" if np.isfinite(rel)
                else f"Jacobi drift {self.jacobi_drift(relative=False):.2e} J")

    def __repr__(self) -> str:
        m = self._valid()
        orbits = float(self.orbits[m - 1]) if m else 0.0
        head = (f"SimulationResult({self.spacecraft.name!r}, {self.model} model, "
                f"{orbits:.4g} orbits, {len(self.t)} samples, {self.status}")
        if not m:
            return head + ")"
        peaks = np.max(np.abs(self.phi_abs_deg[:m]), axis=0)
        j = int(np.argmax(peaks))
        return (f"{head}; max |phi_0p| {peaks[j]:.4g} deg ({self.spacecraft.body_names[j]}); "
                f"{self._energy_line()})")

    def _repr_html_(self) -> str:
        from .. import display as d

        m = self._valid()
        rows = [(b, d.number(np.max(np.abs(self.phi_abs_deg[:m, j])) if m else np.nan),
                 d.number(np.max(np.abs(np.degrees(self.phi[:m, j]))) if m else np.nan),
                 d.number(np.max(np.abs(self.dphi_abs_dtheta[:m, j])) if m else np.nan))
                for j, b in enumerate(self.spacecraft.body_names)]

        def draw(ax) -> None:
            from ..plotting import THETA_LABEL

            for j, b in enumerate(self.spacecraft.body_names[:12]):
                ax.plot(self.orbits[:m], self.phi_abs_deg[:m, j], lw=0.8, label=b)
            ax.set_xlabel(THETA_LABEL)
            ax.set_ylabel(r"$\phi_{0p}$ (deg)")
            ax.legend(fontsize=6, ncol=4)

        verdict = (f"{self.status}: {self.message}" if not self.complete
                   else f"complete; {self._energy_line()}")
        return d.block(
            f"SimulationResult: {self.spacecraft.name}, {self.model} model",
            d.text(verdict),
            d.table(["body", "max |phi_0p| (deg)", "max |phi_p| (deg)",
                     "max |phi'_0p| (rad/rad)"], rows),
            d.figure(draw) if m else "")

    # ---- derived quantities -------------------------------------------------------------
    @property
    def phi_abs_deg(self) -> np.ndarray:
        """Absolute angles phi_0p from the local vertical, deg."""
        return np.degrees(self.phi_abs)

    @property
    def dphi_abs_dtheta(self) -> np.ndarray:
        """Absolute rates d phi_0p / d theta (dimensionless, the paper's phi'_0p)."""
        return self.dphi_abs / self.omega

    @property
    def ddphi(self) -> np.ndarray:
        """Relative angular accelerations d^2 phi_p / dt^2, rad/s^2."""
        return np.diff(self.ddphi_abs, axis=1, prepend=0.0)

    @property
    def states(self) -> np.ndarray:
        """(nt, 2n) states [phi_0p (rad), dphi_0p/dt (rad/s)] of :class:`PlanarDynamics`."""
        return np.hstack([self.phi_abs, self.dphi_abs])

    def _applied_torques(self) -> tuple[np.ndarray, np.ndarray]:
        return self.body_torque, self.hinge_torque

    def jacobi(self) -> np.ndarray:
        """The Jacobi integral h(t) along the trajectory, J (see ``jacobi_values``)."""
        if self.jacobi_values is None:
            from ..dynamics import recursive

            return np.atleast_1d(recursive.jacobi_integral(self.spacecraft.arrays,
                                                           self.phi_abs, self.dphi_abs))
        return self.jacobi_values

    def _valid(self) -> int:
        """Number of leading samples whose state, torques and h are all finite."""
        h = self.jacobi()
        rows = (np.isfinite(h) & np.all(np.isfinite(self.phi_abs), axis=1)
                & np.all(np.isfinite(self.dphi_abs), axis=1)
                & np.all(np.isfinite(self.body_torque), axis=1)
                & np.all(np.isfinite(self.hinge_torque), axis=1))
        bad = np.nonzero(~rows)[0]
        return int(bad[0]) if bad.size else len(rows)

    @property
    def does_work(self) -> bool:
        """True if inputs (body or hinge torques) or hinge dampers act on the chain.

        Decided from the torques as applied (``body_torque``, ``hinge_torque``, any nonzero
        sample) and the model's dampers (any ``damping_N_m_s_per_rad`` > 0). Springs do not
        count: their energy is part of h.
        """
        m = self._valid()
        return bool(np.any(self.body_torque[:m] != 0.0) or np.any(self.hinge_torque[:m] != 0.0)
                    or np.any(self.spacecraft.arrays.d > 0.0))

    def jacobi_drift(self, relative: bool = True) -> float:
        """Largest change of the Jacobi integral from its initial value, max_t |h(t) - h(0)|.

        Parameters
        ----------
        relative : bool
            True (default): divided by the excitation energy h(0) - h_eq (h_eq: h at rest in
            equilibrium), i.e. the fraction of the motion's energy gained or lost. If the
            excitation energy is not above :attr:`energy_floor` (the run starts at rest in
            equilibrium, to round-off) there is nothing to divide by and the result is NaN;
            use ``relative=False``. False: the change itself, J.

        Returns
        -------
        float
            Over the samples up to the first non-finite one (a failed run's last rows may be
            NaN).

        Notes
        -----
        This measures conservation only where h is conserved: the ``exact``,
        ``inverse-square`` and ``linear`` models without inputs or dampers
        (:attr:`does_work` False). With inputs or dampers it is the change they caused, not an
        error: use :meth:`energy_balance`. The ``paper`` model does not conserve the exact h
        even then (it drops the centripetal terms, so dh/dt = theta'^T P'(theta'^2), cubic in
        the rates), and this is the size of that.
        """
        h = self.jacobi()[:self._valid()]
        drift = float(np.max(np.abs(h - h[0]))) if h.size else float("nan")
        if not relative:
            return drift
        scale = self.excitation_energy
        return drift / scale if scale > self.energy_floor else float("nan")

    def energy_balance(self) -> EnergyBalance:
        """h(t) - h(0) against the work done by the inputs and the hinge dampers.

        dh/dt = theta' . Q along any trajectory of the ``exact``, ``inverse-square`` and
        ``linear`` models, with Q the generalized forces of the inputs and dampers (the hinge
        springs are in h). That power is G_E . dphi_0/dt + G_H . dphi/dt - sum_n d_n
        (dphi_n/dt)^2, from the applied torques (``body_torque``, ``hinge_torque``) and the
        rates at the samples; it is integrated with Simpson's rule over the samples (up to the
        first non-finite one), so the residual also holds that quadrature error, which falls
        as the fourth power of the sample spacing. For the ``paper`` model the residual
        includes its own non-conservation of h (see :meth:`jacobi_drift`).

        Returns
        -------
        EnergyBalance
        """
        from scipy.integrate import cumulative_simpson, cumulative_trapezoid

        m = self._valid()
        t = self.t[:m]
        dphi = self.dphi[:m]
        p_in = (np.sum(self.body_torque[:m] * self.dphi_abs[:m], axis=1)
                + np.sum(self.hinge_torque[:m] * dphi[:, 1:], axis=1))
        p_d = -np.sum(self.spacecraft.arrays.d * dphi**2, axis=1)

        def integral(p: np.ndarray) -> np.ndarray:
            if m >= 3:
                return cumulative_simpson(p, x=t, initial=0.0)
            return cumulative_trapezoid(p, x=t, initial=0.0) if m else p

        h = self.jacobi()[:m]
        return EnergyBalance(t=t, delta_h=h - h[0] if m else h, work_inputs=integral(p_in),
                             work_dampers=integral(p_d), floor=self.energy_floor)

    @cached_property
    def hinge_force_eq31(self) -> np.ndarray:
        """(nt, N, 2) force of B_(n-1) on the sub-chain B_n..B_N at hinge O_n from Eq. (31), N.

        Eq. (31) drops the quadratic-rate (centripetal) terms; see
        :func:`chainsat.simulation.hinge_loads.eq31_forces`.
        """
        from .hinge_loads import eq31_forces

        return eq31_forces(self.spacecraft.arrays, self.phi, self.dphi, self.ddphi)

    @cached_property
    def hinge_force_newton_euler(self) -> np.ndarray:
        """(nt, N, 2) the same force from Newton's law of the outboard sub-chain, exact, N."""
        from .hinge_loads import newton_euler_forces

        return newton_euler_forces(self.spacecraft.arrays, self.phi_abs, self.dphi_abs,
                                   self.ddphi_abs)

    def rate_terms(self) -> dict[str, np.ndarray]:
        """The terms of the exact equations along the trajectory, absolute angles, N m.

        ``M theta'' + gyroscopic + quadratic + gravity = Q``: returns (nt, n) arrays
        ``inertia`` (M theta''), ``gyroscopic`` (2 Omega P' theta'), ``quadratic``
        (P'(theta'^2), the centripetal terms the paper model drops) and ``gravity`` (dV/dtheta).
        """
        model = exact.PlanarModel.from_arrays(self.spacecraft.arrays)
        nt, n = self.phi.shape
        out = {k: np.zeros((nt, n)) for k in ("inertia", "gyroscopic", "quadratic", "gravity")}
        for k in range(nt):
            terms = exact.planar_terms(model, self.phi_abs[k], self.dphi_abs[k])
            out["inertia"][k] = terms.M @ self.ddphi_abs[k]
            out["gyroscopic"][k] = terms.gyro @ self.dphi_abs[k]
            out["quadratic"][k] = terms.quadratic
            out["gravity"][k] = terms.gravity
        return out

    def quadratic_term_ratio(self, reference: Literal["inertia", "gravity", "gyroscopic"]
                             = "inertia") -> np.ndarray:
        """|dropped centripetal terms| / |a kept term| per sample (Euclidean norms over bodies).

        Parameters
        ----------
        reference : str
            ``inertia`` (M theta'', which balances the sum of all kept terms), ``gravity`` or
            ``gyroscopic`` (the kept rate terms). Samples where the reference vanishes give NaN.

        Returns
        -------
        (nt,) array
        """
        terms = self.rate_terms()
        if reference not in ("inertia", "gravity", "gyroscopic"):
            raise ValueError(f"reference = {reference!r}: use inertia, gravity or gyroscopic")
        num = np.linalg.norm(terms["quadratic"], axis=1)
        den = np.linalg.norm(terms[reference], axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(den > 0, num / np.where(den > 0, den, 1.0), np.nan)

    def spectrum_peaks(self, count: int = 3,
                       variable: str = "phi_abs_deg") -> list[list[tuple[float, float]]]:
        """Strongest spectral lines per body, (cycles per orbit, amplitude); see
        :func:`chainsat.simulation.analysis.spectrum_peaks`."""
        from .analysis import spectrum_peaks

        return spectrum_peaks(self, count, variable)

    # ---- exporters ------------------------------------------------------------------------
    def to_xarray(self, hinge_loads: bool | None = None):
        """An xarray Dataset with dims (time, body, hinge), units and model settings as attrs.

        Parameters
        ----------
        hinge_loads : bool or None
            Include the hinge constraint forces (Eq. 31 and Newton-Euler), N. None (default):
            only for chains of at most :data:`HINGE_LOADS_MAX_BODIES` (12) bodies, because
            the Eq. (31) route is the paper's literal transcription, O(N^3) per sample
            (73 s for 50 bodies and 200 samples); True forces them for any size, False
            leaves them out. Everything else in the Dataset is O(N) per sample.
        """
        import xarray as xr

        from ..io.model_file import dumps

        tb, th = ("time", "body"), ("time", "hinge")
        data: dict[str, Any] = {
            "phi": (tb, self.phi, {"units": "rad", "long_name": "relative angle phi_p (Eq. 47)"}),
            "dphi": (tb, self.dphi, {"units": "rad/s", "long_name": "relative rate dphi_p/dt"}),
            "phi_abs": (tb, self.phi_abs,
                        {"units": "rad", "long_name": "angle from the local vertical phi_0p"}),
            "dphi_abs": (tb, self.dphi_abs, {"units": "rad/s", "long_name": "dphi_0p/dt"}),
            "ddphi_abs": (tb, self.ddphi_abs, {"units": "rad/s^2", "long_name": "d2phi_0p/dt2"}),
            "phi_abs_deg": (tb, self.phi_abs_deg,
                            {"units": "degree", "long_name": "angle from the local vertical "
                             "phi_0p, in degrees"}),
            "dphi_abs_dtheta": (tb, self.dphi_abs_dtheta,
                                {"units": "1", "long_name": "dphi_0p/dtheta (theta = Omega t)"}),
            "body_torque": (tb, self.body_torque,
                            {"units": "N m", "long_name": "external torque G_E^p"}),
            "hinge_torque": (th, self.hinge_torque,
                             {"units": "N m", "long_name": "input hinge torque G_H^(n-1,n)"}),
            "spring_damper_torque": (th, self.spring_damper_torque,
                                     {"units": "N m", "long_name": "-k phi_n - d dphi_n/dt"}),
            "jacobi": ("time", self.jacobi(), {"units": "J", "long_name": "Jacobi integral h"}),
        }
        if hinge_loads is None:
            hinge_loads = self.n <= HINGE_LOADS_MAX_BODIES
        if hinge_loads and self.n > 1:
            desc = ("force of B_(n-1) on the sub-chain B_n..B_N at hinge O_n")
            for label, F in (("eq31", self.hinge_force_eq31),
                             ("newton_euler", self.hinge_force_newton_euler)):
                for c, axis in enumerate(("t1", "t2")):
                    data[f"hinge_force_{axis}_{label}"] = (
                        th, F[..., c], {"units": "N", "long_name": f"{desc}, {axis} component ("
                                        + ("Eq. 31" if label == "eq31" else "Newton-Euler")
                                        + ")"})
        attrs: dict[str, Any] = {
            "title": f"chainsat simulation of {self.spacecraft.name}",
            "model": self.model,
            "complete": int(self.complete),
            "status": self.status,
            "message": self.message,
            "orbital_rate_rad_s": self.omega,
            "orbit_radius_m": self.spacecraft.orbit.radius,
            "orbit_period_s": self.spacecraft.orbit.period,
            "spacecraft_toml": dumps(self.spacecraft),
        }
        for key, value in self.settings.items():
            if isinstance(value, bool):
                value = int(value)
            elif value is None:
                value = "none"
            elif isinstance(value, list | tuple | np.ndarray):
                value = np.asarray(value, dtype=float)
            attrs[key] = value
        coords = {
            "time": ("time", self.t, {"units": "s", "long_name": "time t since the start"}),
            "orbits": ("time", self.orbits,
                       {"units": "1", "long_name": "orbital angle theta = Omega t, in orbits"}),
            "body": ("body", self.spacecraft.body_names, {"long_name": "body B_p"}),
            "hinge": ("hinge", self.hinge_names,
                      {"long_name": "hinge O_n, named by the bodies B_(n-1)-B_n it joins"}),
        }
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def to_pandas(self):
        """A wide DataFrame indexed by time (s); column names carry the units.

        Columns: ``orbits``, ``phi_abs_deg[B]``, ``dphi_abs_dtheta[B]``, ``phi_rad[B]``,
        ``dphi_rad_s[B]``, ``body_torque_N_m[B]``, ``hinge_torque_N_m[H]``, ``jacobi_J``.
        """
        import pandas as pd

        cols: dict[str, np.ndarray] = {"orbits": self.orbits}
        names = self.spacecraft.body_names
        for j, b in enumerate(names):
            cols[f"phi_abs_deg[{b}]"] = self.phi_abs_deg[:, j]
        for j, b in enumerate(names):
            cols[f"dphi_abs_dtheta[{b}]"] = self.dphi_abs_dtheta[:, j]
        for j, b in enumerate(names):
            cols[f"phi_rad[{b}]"] = self.phi[:, j]
        for j, b in enumerate(names):
            cols[f"dphi_rad_s[{b}]"] = self.dphi[:, j]
        for j, b in enumerate(names):
            cols[f"body_torque_N_m[{b}]"] = self.body_torque[:, j]
        for j, h in enumerate(self.hinge_names):
            cols[f"hinge_torque_N_m[{h}]"] = self.hinge_torque[:, j]
        cols["jacobi_J"] = self.jacobi()
        return pd.DataFrame(cols, index=pd.Index(self.t, name="time_s"))

    def to_csv(self, path: str | os.PathLike) -> None:
        """Write :meth:`to_pandas` as CSV, completely or not at all.

        A first comment line records the model, completeness and the message.
        """
        header = (f"# chainsat simulation model={self.model} complete={int(self.complete)} "
                  f"status={self.status} message={self.message!r}\n")
        text = header + self.to_pandas().to_csv()

        atomic_write_bytes(path, text.encode("utf-8"))

    def plot(self, path: str | os.PathLike | None = None, fig=None):
        """Fig. 3 layout: each body's phi_0p (deg) and dphi_0p/dtheta against orbits.

        Parameters
        ----------
        path : path, optional
            Save the figure there (atomically) as well as returning it.
        """
        from ..plotting import fig3

        return fig3(self, path=path, fig=fig)

"""The result of a time simulation: trajectory, inputs, diagnostics and exporters."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from ..dynamics import exact
from ..io.atomic import atomic_write, atomic_write_bytes, netcdf_engine
from ..model import Spacecraft

UNITS = {
    "phi": "rad", "dphi": "rad/s", "phi_abs": "rad", "dphi_abs": "rad/s",
    "ddphi_abs": "rad/s^2", "phi_abs_deg": "deg", "dphi_abs_dtheta": "1",
    "body_torque": "N m", "hinge_torque": "N m", "spring_damper_torque": "N m",
    "jacobi": "J", "hinge_force_t1": "N", "hinge_force_t2": "N",
}


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """A simulated trajectory of the chain.

    Attributes
    ----------
    t : (nt,) time, s.
    phi, dphi : (nt, n) relative angles phi_p (rad) and rates dphi_p/dt (rad/s) (Eq. 47).
    phi_abs, dphi_abs : (nt, n) absolute angles phi_0p from the local vertical (rad), rad/s.
    ddphi_abs : (nt, n) absolute angular accelerations from the model's equations, rad/s^2.
    body_torque : (nt, n) external torques G_E^p as applied, N m.
    hinge_torque : (nt, n) input hinge torques G_H^(n-1,n) as applied (column 0 zero), N m;
        the hinge springs and dampers of the model are in ``spring_damper_torque``.
    spring_damper_torque : (nt, n) -k phi - d dphi, N m (column 0 zero).
    model : str
        ``paper``, ``exact``, ``inverse-square`` or ``linear``.
    complete : bool
        False if the run stopped early (failure or Ctrl-C); the samples are those computed.
    message : str
        Why the run ended.
    spacecraft : Spacecraft
    status : str
        ``complete``, ``failed`` or ``interrupted``.
    settings : dict
        Model settings (tolerances, method, backend, ...), written as attributes on export.
    jacobi_values : (nt,) Jacobi integral of the model along the trajectory, J.
    jacobi_reference : float
        The Jacobi integral at rest in equilibrium (J); ``jacobi_drift`` divides by the
        excitation energy h(0) - jacobi_reference.
    """

    t: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray
    phi_abs: np.ndarray
    dphi_abs: np.ndarray
    ddphi_abs: np.ndarray
    body_torque: np.ndarray
    hinge_torque: np.ndarray
    spring_damper_torque: np.ndarray
    model: str
    complete: bool
    message: str
    spacecraft: Spacecraft
    status: str = "complete"
    settings: dict[str, Any] = field(default_factory=dict)
    jacobi_values: np.ndarray | None = None
    jacobi_reference: float = 0.0

    # ---- derived quantities -------------------------------------------------------------
    @property
    def omega(self) -> float:
        """Orbital rate Omega, rad/s."""
        return self.spacecraft.orbit.rate

    @property
    def orbits(self) -> np.ndarray:
        """Orbital angle in orbits, Omega t / (2 pi)."""
        return self.omega * self.t / (2.0 * np.pi)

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
    def n(self) -> int:
        """Number of bodies."""
        return self.phi.shape[1]

    @property
    def hinge_names(self) -> list[str]:
        """``B0-B1`` style names of the hinges O_1..O_N."""
        names = self.spacecraft.body_names
        return [f"{names[k - 1]}-{names[k]}" for k in range(1, len(names))]

    def jacobi(self) -> np.ndarray:
        """The Jacobi integral h(t) along the trajectory, J (see ``jacobi_values``)."""
        if self.jacobi_values is None:
            model = exact.PlanarModel.from_arrays(self.spacecraft.arrays)
            return np.array([exact.jacobi_integral(model, a, b)
                             for a, b in zip(self.phi_abs, self.dphi_abs, strict=True)])
        return self.jacobi_values

    def jacobi_drift(self, relative: bool = True) -> float:
        """Largest change of the Jacobi integral from its initial value.

        Parameters
        ----------
        relative : bool
            Divide by the excitation energy h(0) - h_eq (h_eq: at rest in equilibrium), so the
            number is the fraction of the motion's energy gained or lost; ``False`` gives J.

        Notes
        -----
        h is conserved by the ``exact``, ``inverse-square`` and ``linear`` models without
        dampers or inputs; the ``paper`` model does not conserve the exact h (it drops the
        centripetal terms, so dh/dt = theta'^T P'(theta'^2), cubic in the rates).
        """
        h = self.jacobi()
        drift = float(np.max(np.abs(h - h[0])))
        if not relative:
            return drift
        scale = float(h[0] - self.jacobi_reference)
        return drift / scale if scale > 0 else drift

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

    def quadratic_term_ratio(self, reference: str = "inertia") -> np.ndarray:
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
    def to_xarray(self, hinge_loads: bool = True):
        """An xarray Dataset with dims (time, body, hinge), units and model settings as attrs.

        Parameters
        ----------
        hinge_loads : bool
            Include the hinge constraint forces (Eq. 31 and Newton-Euler), N.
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
            "phi_abs_deg": (tb, self.phi_abs_deg, {"units": "deg", "long_name": "phi_0p"}),
            "dphi_abs_dtheta": (tb, self.dphi_abs_dtheta,
                                {"units": "1", "long_name": "dphi_0p/dtheta (theta = Omega t)"}),
            "body_torque": (tb, self.body_torque,
                            {"units": "N m", "long_name": "external torque G_E^p"}),
            "hinge_torque": (th, self.hinge_torque[:, 1:],
                             {"units": "N m", "long_name": "input hinge torque G_H^(n-1,n)"}),
            "spring_damper_torque": (th, self.spring_damper_torque[:, 1:],
                                     {"units": "N m", "long_name": "-k phi_n - d dphi_n/dt"}),
            "jacobi": ("time", self.jacobi(), {"units": "J", "long_name": "Jacobi integral"}),
        }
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
            "time": ("time", self.t, {"units": "s"}),
            "orbits": ("time", self.orbits, {"units": "1", "long_name": "Omega t / 2 pi"}),
            "body": self.spacecraft.body_names,
            "hinge": self.hinge_names,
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
            cols[f"hinge_torque_N_m[{h}]"] = self.hinge_torque[:, j + 1]
        cols["jacobi_J"] = self.jacobi()
        return pd.DataFrame(cols, index=pd.Index(self.t, name="time_s"))

    def to_netcdf(self, path: str | os.PathLike, engine: str | None = None) -> str:
        """Write :meth:`to_xarray` as NetCDF, completely or not at all (temp name, rename).

        Parameters
        ----------
        path : path
        engine : str, optional
            ``h5netcdf`` (NetCDF-4; needs h5py) or ``scipy`` (NetCDF-3 64-bit offset). By
            default h5netcdf when h5py is importable, else scipy.

        Returns
        -------
        str
            The engine used.
        """
        ds = self.to_xarray()
        if engine is None:
            engine = netcdf_engine()
        atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine=engine))
        return engine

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

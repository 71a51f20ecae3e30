"""The result of a three-dimensional simulation: attitudes, rates, hinge loads, energy."""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..dynamics import spatial_model as smod
from ..dynamics.spatial_model import SpatialModel
from .base import SimulationResult


@dataclass(frozen=True, eq=False, kw_only=True)
class SpatialSimulationResult(SimulationResult):
    """Time histories of the three-dimensional chain (roll, pitch and yaw of every body).

    The fields and views of :class:`SimulationResult` (``spacecraft``, ``t``, ``status``,
    ``message``, ``settings``, ``dynamics``; ``quaternion``, ``euler_deg``, ``omega_body``,
    ``hinge_coordinates``, ``hinge_loads()``, ``jacobi()``), and:

    Attributes
    ----------
    y : (nt, size) states in the layout of ``dynamics``: that of
        :mod:`chainsat.dynamics.coordinates`, or for the ``linear`` model the minimal
        coordinates and speeds about the equilibrium (``spatial_states`` maps them).
    model : str
        ``exact`` (gravity gradient, Eq. 4), ``inverse-square`` or ``linear``.
    body_torque, hinge_torque : arrays or None
        The constant applied torques, (n, 3) body components and one per hinge degree of
        freedom, N m (None: none, or callables, which are not recorded).
    environment_loads : (nt, n, 9) array or None
        The environment's wrench on each body at each sample (couple and force in body
        components, point from the reference point; :mod:`chainsat.dynamics.load_field`)
        of a run with the environment in the loop; the hinge loads include it.
    """

    y: np.ndarray
    model: str = "exact"
    body_torque: np.ndarray | None = None
    hinge_torque: np.ndarray | None = None
    environment_loads: np.ndarray | None = None

    def _drift_line(self) -> str:
        if not self.spacecraft.orbit.is_circular:
            return "eccentric orbit: no Jacobi integral"
        rel = self.jacobi_drift()
        return (f"Jacobi drift {rel:.2e}" if np.isfinite(rel)
                else f"Jacobi drift {self.jacobi_drift(relative=False):.2e} J")

    def __repr__(self) -> str:
        orbits = float(self.orbits[-1]) if len(self.t) else 0.0
        head = (f"SpatialSimulationResult({self.spacecraft.name!r}, {self.model} model, "
                f"{orbits:.4g} orbits, {len(self.t)} samples, {self.status}")
        if not len(self.t):
            return head + ")"
        peaks = np.max(np.abs(self.euler_deg), axis=0)  # (n, 3)
        k, j = np.unravel_index(int(np.argmax(peaks)), peaks.shape)
        angle = ("pitch", "roll", "yaw")[j]
        return (f"{head}; max |{angle}| {peaks[k, j]:.4g} deg "
                f"({self.spacecraft.body_names[k]}); {self._drift_line()})")

    def _repr_html_(self) -> str:
        from .. import display as d

        names = self.spacecraft.body_names
        peaks = (np.max(np.abs(self.euler_deg), axis=0) if len(self.t)
                 else np.full((self.n, 3), np.nan))
        rows = [(b, *(d.number(x) for x in peaks[k])) for k, b in enumerate(names)]
        verdict = (f"{self.status}: {self.message}" if not self.complete
                   else f"complete; {self._drift_line()}")
        return d.block(
            f"SpatialSimulationResult: {self.spacecraft.name}, {self.model} model, "
            f"{len(self.t)} samples over {float(self.orbits[-1]) if len(self.t) else 0:.4g} "
            "orbits", d.text(verdict),
            d.table(["body", "max |pitch| (deg)", "max |roll| (deg)", "max |yaw| (deg)"],
                    rows))

    def to_pandas(self):
        """A DataFrame indexed by time (s): each body's pitch, roll and yaw (deg) and body
        rates (rad/s)."""
        import pandas as pd

        cols = {"orbits": self.orbits}
        for k, name in enumerate(self.spacecraft.body_names):
            for j, angle in enumerate(("pitch", "roll", "yaw")):
                cols[f"{angle}_deg[{name}]"] = self.euler_deg[:, k, j]
            for j in range(3):
                cols[f"omega{j + 1}_rad_s[{name}]"] = self.omega_body[:, k, j]
        return pd.DataFrame(cols, index=pd.Index(self.t, name="time_s"))

    @property
    def states(self) -> np.ndarray:
        """(nt, nq + nv) the states ``y``."""
        return self.y

    @property
    def mu(self) -> float:
        """Gravitational parameter of the inverse-square field, m^3/s^2 (0: gravity
        gradient)."""
        return self._dynamics.mu  # type: ignore[attr-defined]

    @property
    def spatial_model(self) -> SpatialModel:
        """The packed model of :mod:`chainsat.dynamics.spatial_model`."""
        return self._dynamics.spatial_model

    def _applied_torques(self):
        env = self.environment_loads
        if env is None:
            return self.body_torque, self.hinge_torque
        shape = (*env.shape[:2], 3)
        bt = np.zeros(shape) if self.body_torque is None else np.broadcast_to(
            self.body_torque, shape)
        return bt + env[..., 0:3], self.hinge_torque

    def _applied_forces(self):
        env = self.environment_loads
        return (None, None) if env is None else (env[..., 3:6], env[..., 6:9])

    @cached_property
    def mass_centres(self) -> np.ndarray:
        """(nt, n, 3) mass-centre positions in F_t about the composite mass centre, m."""
        return np.array([smod.positions(self.spatial_model, y)[2]
                         for y in self.spatial_states])

    def to_xarray(self, hinge_loads: bool | None = True):
        """An xarray Dataset (CF-style units and long names)."""
        import xarray as xr

        sc = self.spacecraft
        lay = self.layout
        coords = {
            "time": ("time", self.t, {"units": "s", "long_name": "time since start"}),
            "state_name": ("state_name", self._dynamics.state_names,
                           {"long_name": "entry of the state vector (rad, rad/s; quaternion "
                            "components 1)"}),
            "orbits": ("time", self.orbits, {"units": "1", "long_name": "time in orbits"}),
            "body": ("body", list(sc.body_names), {"long_name": "body B_p"}),
            "component": ("component", ["w", "x", "y", "z"],
                          {"long_name": "quaternion component"}),
            "axis": ("axis", ["1", "2", "3"], {"long_name": "body axis"}),
            "angle": ("angle", ["pitch", "roll", "yaw"], {"long_name": "3-2-1 angle"}),
            "hinge_dof": ("hinge_dof", lay.minimal_names()[3:],
                          {"long_name": "hinge degree of freedom (rot: rotation-vector "
                           "component of a spherical hinge; q: a hinge angle)"}),
        }
        data = {
            "quaternion": (("time", "body", "component"), self.quaternion,
                           {"units": "1", "long_name": "body to orbital frame F_t quaternion, "
                            "scalar first"}),
            "euler_deg": (("time", "body", "angle"), self.euler_deg,
                          {"units": "degree", "long_name": "3-2-1 angles from F_t: pitch "
                           "about t3, then roll about axis 2, then yaw about axis 1"}),
            "omega_rad_s": (("time", "body", "axis"), self.omega_body,
                            {"units": "rad s-1", "long_name": "angular velocity relative to "
                             "F_t, body components"}),
            "hinge_coordinate": (("time", "hinge_dof"), self.hinge_coordinates,
                                 {"units": "rad", "long_name": "hinge angle per degree of "
                                  "freedom (spherical: rotation vector)"}),
            "jacobi": ("time", self.jacobi(), {"units": "J", "long_name": "Jacobi integral"}),
            "state": (("time", "state_name"), self.y,
                      {"long_name": "state vector (" + (
                          "minimal coordinates and speeds about the equilibrium"
                          if self.model == "linear" else
                          "layout of chainsat.dynamics.coordinates") + ")"}),
        }
        if (hinge_loads is None or hinge_loads) and self.n > 1:  # O(N) a sample: default on
            F, T = self.hinge_loads()
            coords["hinge"] = ("hinge", [lay.hinge_name(k) for k in range(1, self.n)],
                               {"long_name": "hinge O_n, named by the bodies it joins"})
            data["hinge_load_force"] = (("time", "hinge", "axis"), F,
                                        {"units": "N", "long_name": "force of B(n-1) on Bn at "
                                         "hinge On, Bn components"})
            data["hinge_load_torque"] = (("time", "hinge", "axis"), T,
                                         {"units": "N m", "long_name": "torque of B(n-1) on Bn "
                                          "about hinge On (constraint plus applied, springs, "
                                          "dampers), Bn components"})
        # the applied torques, as the planar file's body_torque and hinge_torque
        for name, value, dims, what in (
                ("body_torque", self.body_torque, ("body", "axis"),
                 "applied external torque on each body, body components"),
                ("hinge_torque", self.hinge_torque, ("hinge_dof",),
                 "applied torque per hinge degree of freedom (springs and dampers act "
                 "besides)")):
            if value is None:
                continue
            value = np.asarray(value, dtype=float)
            data[name] = ((("time", *dims) if value.ndim == len(dims) + 1 else dims), value,
                          {"units": "N m", "long_name": what})
        from ..io.model_file import dumps

        attrs = {"title": f"chainsat three-dimensional simulation of {sc.name}",
                 "Conventions": "CF-1.10", "complete": int(self.complete),
                 "status": self.status, "message": self.message,
                 "orbital_rate_rad_s": self.omega, "spacecraft_toml": dumps(sc),
                 **{f"setting_{k}": str(v) for k, v in self.settings.items()}}
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def plot(self, path: str | os.PathLike | None = None):
        """Roll, pitch and yaw of every body against orbits (Fig. 3 layout: one row per
        body), and the body rates."""
        import matplotlib

        if path is not None:
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        n = self.n
        fig, axes = plt.subplots(n, 2, figsize=(11, 1.9 * n + 1), sharex=True, squeeze=False)
        names = ("pitch", "roll", "yaw")
        for k in range(n):
            for j in range(3):
                axes[k, 0].plot(self.orbits, self.euler_deg[:, k, j], label=names[j], lw=0.9)
                axes[k, 1].plot(self.orbits, self.omega_body[:, k, j] / self.omega,
                                label=f"omega_{j + 1}", lw=0.9)
            axes[k, 0].set_ylabel(f"{self.spacecraft.body_names[k]}\nangle (deg)")
            axes[k, 1].set_ylabel(r"$\omega/\Omega$ (rad/rad)")
        axes[0, 0].legend(loc="upper right", fontsize=7, ncol=3)
        axes[0, 1].legend(loc="upper right", fontsize=7, ncol=3)
        from ..plotting import THETA_LABEL

        axes[-1, 0].set_xlabel(THETA_LABEL)
        axes[-1, 1].set_xlabel(THETA_LABEL)
        fig.suptitle(f"{self.spacecraft.name}: three-dimensional response, "
                     f"{self.orbits[-1]:.3g} orbits")
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=110)
            plt.close(fig)
        return fig

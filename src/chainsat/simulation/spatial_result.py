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
    """

    y: np.ndarray
    model: str = "exact"
    body_torque: np.ndarray | None = None
    hinge_torque: np.ndarray | None = None

    def __repr__(self) -> str:
        orbits = self.t[-1] * self.omega / (2 * np.pi) if len(self.t) else 0.0
        return (f"<SpatialSimulationResult {self.spacecraft.name}: {self.n} bodies, "
                f"{len(self.t)} samples over {orbits:.4g} orbits, {self.status}>")

    def _repr_html_(self) -> str:
        peaks = np.max(np.abs(self.euler_deg), axis=0)
        rows = "".join(f"<tr><td>{name}</td>" + "".join(f"<td>{x:.4g}</td>" for x in peaks[k])
                       + "</tr>" for k, name in enumerate(self.spacecraft.body_names))
        return (f"<p><b>{self.spacecraft.name}</b>: three-dimensional run, {len(self.t)} "
                f"samples over {self.orbits[-1]:.4g} orbits, {self.status}</p>"
                "<table><tr><th>body</th><th>max |pitch| deg</th><th>max |roll| deg</th>"
                f"<th>max |yaw| deg</th></tr>{rows}</table>")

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
        return self.body_torque, self.hinge_torque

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
            "state": (("time", "state_index"), self.y,
                      {"long_name": "state vector (" + (
                          "minimal coordinates and speeds about the equilibrium"
                          if self.model == "linear" else
                          "layout of chainsat.dynamics.coordinates") + ")"}),
        }
        if (hinge_loads is None or hinge_loads) and self.n > 1:  # O(N) a sample: default on
            F, T = self.hinge_loads()
            coords["hinge"] = ("hinge", [lay.hinge_name(k) for k in range(1, self.n)],
                               {"long_name": "hinge O_n, named by the bodies it joins"})
            data["hinge_force"] = (("time", "hinge", "axis"), F,
                                   {"units": "N", "long_name": "force of B(n-1) on Bn at hinge "
                                    "On, Bn components"})
            data["hinge_torque"] = (("time", "hinge", "axis"), T,
                                    {"units": "N m", "long_name": "torque of B(n-1) on Bn about "
                                     "hinge On, Bn components"})
        from ..io.model_file import dumps

        attrs = {"title": f"chainsat three-dimensional simulation of {sc.name}",
                 "Conventions": "CF-1.10", "status": self.status, "message": self.message,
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

"""What the planar and the three-dimensional optimal maneuvers have in common as results.

:class:`ManeuverResult` holds the design (node times and torques, objective, IPOPT's verdict,
the limits and settings) and gives the views every maneuver has: a short repr,
``_repr_html_``, :meth:`~ManeuverResult.summary`, :meth:`~ManeuverResult.to_xarray` (one set
of variable names, units and attributes for both kinds, in the conventions of the simulation
files: dimension ``time`` in s with an ``orbits`` coordinate, units ``rad``, ``rad/s``,
``degree``, ``N m``, ``W``, ``J``), ``to_pandas``, ``to_netcdf``, ``plot`` and ``to_html``.
:class:`ManeuverReplay` is the designed torque history flown open loop on a simulator, with
its final errors and the actuators' work beside the change of the Jacobi integral.

The subclasses (:class:`~chainsat.control.maneuver.PlanarManeuverResult`,
:class:`~chainsat.control.maneuver.SpatialManeuverResult` and their replays) add their
coordinates (relative angles; quaternions, Euler angles and hinge coordinates) through a few
hooks: ``sample``, ``actuator_rates``, ``angle_series``, ``_speed_series``,
``_coordinate_data``.
"""

from __future__ import annotations

import math
import os
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
import pandas as pd

from ..model import Spacecraft
from .results import actuator_table, label_axes, new_figure, wide_table

OBJECTIVE_DEFINITIONS = {
    "torque2": "minimize integral of u^T R u dt (N^2 m^2 s)",
    "energy": "minimize integral of sum_a (|u_a w_a| + c u_a^2) dt (J), "
              "w_a the driven rate, c = loss_coefficient, plus rho relative u^2",
}

_TIME_ATTRS = {"units": "s", "long_name": "time t since the start"}
_ORBITS_ATTRS = {"units": "1", "long_name": "orbital angle theta = Omega t, in orbits"}


def _signed(v: np.ndarray) -> str:
    return "[" + ", ".join(f"{x:+.4g}" for x in v) + "]"


@dataclass(eq=False, kw_only=True)
class ManeuverResult(ABC):
    """An optimal rest-to-rest maneuver: what planar and three-dimensional designs share.

    Attributes
    ----------
    spacecraft : Spacecraft
    t : (N+1,) node times, s.
    u : (N+1, m) actuator torques at the nodes, N m (linear in between).
    actuators : list of int
        Indices into the model's inputs; ``names`` : their names.
    objective : str
        ``torque2`` or ``energy``; ``objective_value`` : float, SI (N^2 m^2 s or J).
    success : bool; status : str (IPOPT return_status); iterations : int; solve_time : s.
    max_violation : float
        Largest constraint violation of the returned point (scaled units: rad).
    torque_limits : (m,) N m or None; hinge_limits : (n-1,) rad or None.
    loss_coefficient : float
        c of the ``energy`` objective, W/(N m)^2; ``rho`` its relative torque^2 weight.
    R : (m, m) torque weight of ``torque2``; tol : IPOPT tolerance.
    """

    spacecraft: Spacecraft
    t: np.ndarray
    u: np.ndarray
    actuators: list[int]
    names: list[str]
    objective: str
    objective_value: float
    success: bool
    status: str
    iterations: int
    solve_time: float
    max_violation: float
    torque_limits: np.ndarray | None = None
    hinge_limits: np.ndarray | None = None
    loss_coefficient: float = 0.0
    rho: float = 0.0
    R: np.ndarray | None = field(default=None, repr=False)
    tol: float = 1e-9

    # What the kinds say in titles and files.
    _KIND: ClassVar[str] = ""  # "three-dimensional " for the 3-D model
    _HINGE_WORD: ClassVar[str] = "|hinge angle|"
    _TABLE_VARIABLES: ClassVar[tuple[str, ...]] = ("torque", "power")
    _ANGLE_LABEL: ClassVar[str] = "angle (deg)"
    _SPEED_LABEL: ClassVar[str] = "speed (deg/s)"

    # ---- hooks of the kinds ---------------------------------------------------------------
    @property
    @abstractmethod
    def n(self) -> int:
        """Number of bodies."""
        raise NotImplementedError

    @abstractmethod
    def sample(self, per_interval: int = 10) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                      np.ndarray]:
        """Dense (t, coordinates, speeds, u) from the collocation interpolants."""
        raise NotImplementedError

    @abstractmethod
    def actuator_rates(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """(nt, m) rates (rad/s) of the coordinates the actuators drive, at samples (x, v)
        of :meth:`sample`; the power of actuator a is u_a times its rate."""
        raise NotImplementedError

    @abstractmethod
    def hinge_excursion(self, per_interval: int = 50) -> np.ndarray:
        """Largest rotation (rad) of each hinge along the interpolating cubic."""
        raise NotImplementedError

    @abstractmethod
    def hold_torque(self) -> np.ndarray | None:
        """Torques (N m) of the chosen actuators that hold the target at rest, or None."""
        raise NotImplementedError

    @abstractmethod
    def replay(self, rtol: float = 1e-10, atol: float = 1e-12,
               per_interval: int = 10) -> ManeuverReplay:
        """Fly the torque history open loop on the simulator of the model."""
        raise NotImplementedError

    @abstractmethod
    def angle_series(self, x: np.ndarray) -> list[tuple[str, np.ndarray, float]]:
        """The angles drawn by :meth:`plot` and the HTML report.

        Parameters
        ----------
        x : (nt, ...) coordinates at samples (as :meth:`sample` returns them).

        Returns
        -------
        list of (label, (nt,) values in deg, target in deg)
        """
        raise NotImplementedError

    @abstractmethod
    def _replay_angles(self, replay: ManeuverReplay) -> np.ndarray:
        """(nt, k) the drawn angles along a replay, deg (columns as :meth:`angle_series`)."""
        raise NotImplementedError

    @abstractmethod
    def _speed_series(self, x: np.ndarray, v: np.ndarray) -> list[tuple[str, np.ndarray]]:
        """(label, rad/s at the samples) per drawn speed."""
        raise NotImplementedError

    @abstractmethod
    def _coordinate_data(self, t: np.ndarray, x: np.ndarray, v: np.ndarray
                         ) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
        """(data variables, coordinates, attributes) of the kind's coordinates."""
        raise NotImplementedError

    @abstractmethod
    def _endpoint_lines(self) -> list[str]:
        """Summary lines naming the start and the target."""
        raise NotImplementedError

    def _solver_note(self) -> str:
        """Appended to the summary's IPOPT line."""
        return ""

    # ---- shared ---------------------------------------------------------------------------
    @property
    def duration(self) -> float:
        """T, s."""
        return float(self.t[-1] - self.t[0])

    @property
    def orbits(self) -> float:
        """T in orbits."""
        return self.duration / self.spacecraft.orbit.period

    def control(self, t: np.ndarray | float) -> np.ndarray:
        """Actuator torques (..., m) at times t (s): linear between nodes, as designed."""
        t = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), self.t[0], self.t[-1])
        return np.stack([np.interp(t, self.t, self.u[:, j]) for j in range(self.u.shape[1])],
                        axis=-1)

    def _sample_times(self, per_interval: int) -> np.ndarray:
        """``per_interval`` equal steps in every interval, and the last node."""
        k = np.arange(self.t.size - 1)[:, None] + np.linspace(0, 1, per_interval,
                                                              endpoint=False)[None, :]
        return np.interp(np.append(k.ravel(), self.t.size - 1), np.arange(self.t.size),
                         self.t)

    def actuators_table(self, per_interval: int = 20) -> pd.DataFrame:
        """Peak torque, RMS torque, peak power, energies per actuator (design, dense samples;
        see :func:`chainsat.control.results.actuator_table`)."""
        t, x, v, u = self.sample(per_interval)
        return actuator_table(t, u, self.actuator_rates(x, v), self.names)

    def __repr__(self) -> str:
        peaks = np.max(np.abs(self.u), axis=0) if self.u.size else np.zeros(0)
        if len(peaks) <= 4:
            what = "peak torque N m: " + ", ".join(
                f"{nm} {p:.3g}" for nm, p in zip(self.names, peaks, strict=True))
        else:
            top = np.argsort(peaks)[::-1][:3]
            what = "largest peak torques N m: " + ", ".join(
                f"{self.names[j]} {peaks[j]:.3g}" for j in top)
        return (f"{type(self).__name__}({self.spacecraft.name!r}, {self.objective}, "
                f"T = {self.duration:.4g} s ({self.orbits:.3g} orbit), {self.status} after "
                f"{self.iterations} iterations; {what})")

    def _verdict(self) -> str:
        return (f"IPOPT {self.status} ({'success' if self.success else 'FAILED'}) after "
                f"{self.iterations} iterations; max constraint violation "
                f"{self.max_violation:.2e}; objective {self.objective_value:.6g}")

    def _repr_html_(self) -> str:
        from .. import display as d
        from ..plotting import TIME_MIN_LABEL

        table = self.actuators_table()
        rows = [(name, *(d.number(v, ".4g") for v in row)) for name, row in table.iterrows()]

        def draw(ax) -> None:
            t, x, _, _ = self.sample(10)
            for label, values, target in self.angle_series(x):
                line, = ax.plot(t / 60.0, values, lw=0.9, label=label)
                ax.axhline(target, color=line.get_color(), ls="--", lw=0.6)
            ax.set_xlabel(TIME_MIN_LABEL)
            ax.set_ylabel("angle (deg)")
            ax.legend(fontsize=6, ncol=4)

        return d.block(f"{type(self).__name__}: {self.spacecraft.name}, "
                       f"{self.objective}-optimal, T = {self.duration:.4g} s",
                       d.text(self._verdict()), d.table(["actuator", *table.columns], rows),
                       d.figure(draw))

    def summary(self) -> str:
        """Human-readable report of the design."""
        lines = [
            f"optimal {self._KIND}maneuver of {self.spacecraft.name}: {self.objective} "
            f"objective, T = {self.duration:.6g} s ({self.orbits:.4g} orbits), "
            f"{self.t.size - 1} Hermite-Simpson intervals"
            + (", unit quaternions" if self._KIND else ""),
            f"IPOPT: {self.status} ({'success' if self.success else 'FAILED'}) after "
            f"{self.iterations} iterations, {self.solve_time:.2f} s; max constraint violation "
            f"{self.max_violation:.2e}" + self._solver_note(),
            *self._endpoint_lines(),
            f"objective value {self.objective_value:.6g} "
            + ("N^2 m^2 s" if self.objective == "torque2" else "(J + rho term)"),
            "", "actuators (design; power = torque x rate of the driven coordinate, orbiting "
            "frame):",
            self.actuators_table().to_string(float_format=lambda x: f"{x:.5g}"),
        ]
        return "\n".join(lines + self._end_lines())

    def _end_lines(self) -> list[str]:
        """End torques beside the hold torque; hinge excursions against the limits."""
        hold = self.hold_torque()
        out = ["", "torques at t = T (N m): " + _signed(self.u[-1])
               + "  (the optimum's last value; the chain is at rest but not in balance)"]
        if hold is None:
            out.append("hold torque at the target: these actuators cannot hold it statically")
        else:
            verdict = ""
            if self.torque_limits is not None:
                ok = bool(np.all(np.abs(hold) <= self.torque_limits))
                verdict = "; within the torque limits" if ok else "; EXCEEDS the torque limits"
            out.append("hold torque at the target (N m): " + _signed(hold) + verdict)
        if self.n > 1:
            exc = np.degrees(self.hinge_excursion())
            text = (f"largest {self._HINGE_WORD} between nodes (interpolating cubic), deg: "
                    + _signed(exc))
            if self.hinge_limits is not None:
                over = exc - np.degrees(self.hinge_limits)
                text += f"; worst excursion past the limit {max(float(over.max()), 0.0):.3g} deg"
            out.append(text)
        return out

    def to_xarray(self, per_interval: int = 10, replay: ManeuverReplay | None = None):
        """Dense time histories (the collocation interpolants) and the problem they solve.

        Parameters
        ----------
        per_interval : int
            Samples per collocation interval.
        replay : ManeuverReplay, optional
            Adds the replay's final errors, the actuators' work along it and the change of
            the Jacobi integral (``replay_*`` variables).

        Returns
        -------
        xarray.Dataset
            Dimension ``time`` (s) with the ``orbits`` coordinate, as the simulation files.
            Both kinds: ``torque``, ``power`` (time, actuator), ``torque_limit``,
            ``hinge_limit``, ``hinge_excursion``, ``torque_weight``; the objective, IPOPT's
            verdict, the settings and ``spacecraft_toml`` as attributes. Planar: ``phi``,
            ``phi_abs``, ``phi_abs_deg``, ``dphi``, ``phi_start``, ``phi_target``.
            Three-dimensional: ``coordinate``, ``speed_value``, ``quaternion``, ``euler_deg``,
            ``hinge_coordinate``, ``q_start``, ``q_target``, ``euler_deg_start``,
            ``euler_deg_target``.
        """
        import xarray as xr

        from ..io.model_file import dumps

        t, x, v, u = self.sample(per_interval)
        m, nh = len(self.names), self.n - 1
        none = np.full(m, np.nan)
        tl = self.torque_limits if self.torque_limits is not None else none
        hl = self.hinge_limits if self.hinge_limits is not None else np.full(nh, np.nan)
        data: dict[str, Any] = {
            "torque": (("time", "actuator"), u,
                       {"units": "N m", "long_name": "actuator torque"}),
            "power": (("time", "actuator"), u * self.actuator_rates(x, v),
                      {"units": "W", "long_name": "torque x driven rate (orbiting frame)"}),
            "torque_limit": ("actuator", np.asarray(tl, float),
                             {"units": "N m", "long_name": "|torque| limit (NaN: none)"}),
            "hinge_limit": ("hinge", np.asarray(hl, float),
                            {"units": "rad", "long_name": "hinge rotation limit (NaN: none)"}),
            "hinge_excursion": ("hinge", self.hinge_excursion(),
                                {"units": "rad", "long_name": "largest hinge rotation along "
                                 "the interpolating cubic (50 samples per interval)"}),
        }
        if self.R is not None:
            data["torque_weight"] = (("actuator", "actuator_2"), self.R,
                                     {"units": "1", "long_name": "R of the torque2 objective"})
        period = self.spacecraft.orbit.period
        coords: dict[str, Any] = {
            "time": ("time", t, _TIME_ATTRS), "orbits": ("time", t / period, _ORBITS_ATTRS),
            "body": ("body", list(self.spacecraft.body_names), {"long_name": "body B_p"}),
            "actuator": ("actuator", list(self.names),
                         {"long_name": "actuator: body torque G_E or hinge torque G_H"}),
            "actuator_2": ("actuator_2", list(self.names),
                           {"long_name": "actuator (second index of R)"}),
            "hinge": ("hinge", self._hinge_names(),
                      {"long_name": "hinge O_n, named by the bodies B_(n-1)-B_n it joins"}),
        }
        attrs: dict[str, Any] = {
            "title": f"chainsat optimal {self._KIND}maneuver of {self.spacecraft.name}",
            "model": self.spacecraft.name,
            "objective": self.objective,
            "objective_definition": OBJECTIVE_DEFINITIONS[self.objective],
            "objective_value": self.objective_value,
            "loss_coefficient_W_per_N2m2": self.loss_coefficient, "rho": self.rho,
            "actuators": ", ".join(self.names),
            "status": self.status, "success": int(self.success),
            "iterations": self.iterations, "solve_time_s": self.solve_time,
            "max_violation": self.max_violation, "ipopt_tol": self.tol,
            "intervals": self.t.size - 1, "duration_s": self.duration,
            "orbital_rate_rad_s": self.spacecraft.orbit.rate, "orbit_period_s": period,
        }
        # the kind's coordinates first: the time histories of the coordinates, then torques
        more_data, more_coords, more_attrs = self._coordinate_data(t, x, v)
        data = {**more_data, **data}
        coords.update(more_coords)
        attrs = {**{k: attrs.pop(k) for k in ("title", "model")}, **more_attrs, **attrs}
        if replay is not None:
            data.update(replay.data_variables())
            attrs["replay"] = replay.SIMULATOR
        attrs["spacecraft_toml"] = dumps(self.spacecraft)
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def _hinge_names(self) -> list[str]:
        names = self.spacecraft.body_names
        return [f"{names[k - 1]}-{names[k]}" for k in range(1, self.n)]

    def to_pandas(self, per_interval: int = 10) -> pd.DataFrame:
        """Wide table of the dense time histories indexed by ``time_s``: one column per
        variable and label, e.g. ``torque[G_E[B0]]``."""
        return wide_table(self.to_xarray(per_interval), self._TABLE_VARIABLES)

    def to_netcdf(self, path: str | os.PathLike, per_interval: int = 10,
                  replay: ManeuverReplay | None = None, engine: str | None = None) -> str:
        """Write :meth:`to_xarray` as CF NetCDF, completely or not at all; returns the engine
        (``h5netcdf`` or ``scipy``, see :func:`chainsat.io.netcdf.write`)."""
        from ..io.netcdf import write

        return write(self.to_xarray(per_interval, replay), path, engine=engine)  # type: ignore[arg-type]

    def plot(self, replay: ManeuverReplay | None = None):
        """Angles, speeds, torques and power against time (the replay dotted if given).

        The targets (dashed), the hinge limits and the torque limits (dotted) are drawn as
        lines; the title gives the duration.
        """
        from ..plotting import TIME_MIN_LABEL

        fig, ax = new_figure(4, f"{self.spacecraft.name}: {self.objective}-optimal "
                                f"{'3-D ' if self._KIND else ''}maneuver, T = "
                                f"{self.duration:.4g} s ({self.orbits:.3g} orbit), "
                                f"{self.status}")
        t, x, v, u = self.sample(10)
        tm = t / 60.0
        rep = self._replay_angles(replay) if replay is not None else None
        for j, (label, values, target) in enumerate(self.angle_series(x)):
            line, = ax[0].plot(tm, values, label=label)
            ax[0].axhline(target, color=line.get_color(), ls="--", lw=0.7)
            if rep is not None:
                ax[0].plot(np.asarray(replay.sim.t) / 60.0, rep[:, j], ":",
                           color=line.get_color(), lw=1.0)
        if self.hinge_limits is not None:
            for lim in np.unique(np.asarray(self.hinge_limits, dtype=float)):
                if np.isfinite(lim):
                    for sign in (1.0, -1.0):
                        ax[0].axhline(sign * math.degrees(lim), color="k", ls=":", lw=0.9)
        for label, values in self._speed_series(x, v):
            ax[1].plot(tm, np.degrees(values), label=label)
        rates = self.actuator_rates(x, v)
        for j, nm in enumerate(self.names):
            line, = ax[2].plot(tm, u[:, j], label=nm)
            if self.torque_limits is not None and np.isfinite(self.torque_limits[j]):
                for sign in (1.0, -1.0):
                    ax[2].axhline(sign * self.torque_limits[j], color=line.get_color(),
                                  ls=":", lw=0.9)
            ax[3].plot(tm, u[:, j] * rates[:, j], label=nm)
        label_axes(ax, [self._ANGLE_LABEL, self._SPEED_LABEL, "torque $G$ (N m)",
                        "power $P$ (W)"], TIME_MIN_LABEL)
        return fig

    def to_html(self, path: str | os.PathLike | None = None) -> str:
        """Interactive report of the maneuver (the chain animated beside its angles, torques
        with limits and power) as one self-contained HTML page, also written to ``path`` if
        given. Needs ``chainsat[view]``."""
        from ..hooks import call

        return call("maneuver_html", self, path)

    def view(self, path: str | os.PathLike | None = None):
        """Open :meth:`to_html` in a web browser (written to ``path`` or a temporary file)."""
        from ..hooks import call

        return call("open_report", self.to_html(), path)


@dataclass(eq=False, repr=False)
class ManeuverReplay(ABC):
    """The designed torques of a maneuver flown open loop on a simulator.

    Attributes
    ----------
    sim : SimulationResult or SpatialSimulationResult
    result : ManeuverResult
    u : (nt, m) torques applied at the output samples, N m.
    """

    sim: Any
    result: ManeuverResult
    u: np.ndarray

    SIMULATOR: ClassVar[str] = ""
    _HINGE_DIM: ClassVar[str] = "hinge"

    # ---- hooks of the kinds ---------------------------------------------------------------
    @abstractmethod
    def rates(self) -> np.ndarray:
        """(nt, m) rates the actuators drive along the replay, rad/s."""
        raise NotImplementedError

    @property
    @abstractmethod
    def final_attitude_error(self) -> np.ndarray:
        """(n,) each body's rotation from its target attitude at t = T, rad."""
        raise NotImplementedError

    @property
    @abstractmethod
    def final_hinge_error(self) -> np.ndarray:
        """Hinge coordinates at t = T minus the target's, rad (per degree of freedom)."""
        raise NotImplementedError

    @property
    @abstractmethod
    def final_rate_error(self) -> np.ndarray:
        """Speeds at t = T (target: rest), rad/s."""
        raise NotImplementedError

    @abstractmethod
    def _error_lines(self, tolerance: float) -> list[str]:
        """The kind's lines of :meth:`summary`."""
        raise NotImplementedError

    # ---- shared ---------------------------------------------------------------------------
    def __repr__(self) -> str:
        return (f"{type(self).__name__}({self.result.spacecraft.name!r}, final error "
                f"{math.degrees(self.final_error):.3g} deg, speeds x duration "
                f"{math.degrees(self.rate_drift):.3g} deg; actuator work {self.work():.6g} J, "
                f"Jacobi change {self.jacobi_change:.6g} J)")

    def work(self) -> float:
        """Work of the actuators along the replay, J (trapezoid on the output samples): equal
        to the change of the Jacobi integral when the hinges have no dampers."""
        return float(np.trapezoid(np.sum(self.u * self.rates(), axis=1), self.sim.t))

    def jacobi(self) -> np.ndarray:
        """(nt,) the Jacobi integral along the replay, J: the simulation result's own
        (``SimulationResult.jacobi()``)."""
        return np.asarray(self.sim.jacobi(), dtype=float)

    @property
    def jacobi_change(self) -> float:
        """h(T) - h(0) along the replay, J."""
        h = np.asarray(self.jacobi())
        return float(h[-1] - h[0])

    @property
    def rate_drift(self) -> float:
        """Largest final speed times the duration, rad: how far the residual motion would
        carry a coordinate within one more maneuver time."""
        return float(np.abs(self.final_rate_error).max(initial=0.0)) * self.result.duration

    @property
    def final_error(self) -> float:
        """Largest final error, rad: of a body's attitude or of a hinge coordinate."""
        return max(float(np.max(self.final_attitude_error)),
                   float(np.abs(self.final_hinge_error).max(initial=0.0)))

    def within(self, tolerance: float) -> bool:
        """Whether the replay ends on the target and at rest within ``tolerance`` (rad): the
        final errors, and the final speeds times the duration (:attr:`rate_drift`)."""
        return self.final_error <= tolerance and self.rate_drift <= tolerance

    def actuators_table(self) -> pd.DataFrame:
        """Per-actuator metrics of the replay (see actuator_table)."""
        return actuator_table(np.asarray(self.sim.t), self.u, self.rates(), self.result.names)

    def data_variables(self) -> dict[str, Any]:
        """The ``replay_*`` variables of :meth:`ManeuverResult.to_xarray`."""
        return {
            "replay_attitude_error": ("body", self.final_attitude_error,
                                      {"units": "rad", "long_name": "replay: each body's "
                                       "rotation from its target attitude at t = T"}),
            "replay_hinge_error": (self._HINGE_DIM, self.final_hinge_error,
                                   {"units": "rad", "long_name": "replay: hinge coordinates "
                                    "at t = T minus the target's"}),
            "replay_rate_drift": ((), self.rate_drift,
                                  {"units": "rad", "long_name": "replay: largest final speed "
                                   "times the duration"}),
            "replay_actuator_work": ((), self.work(),
                                     {"units": "J", "long_name": "replay: work of the "
                                      "actuators (trapezoid on the output samples)"}),
            "replay_jacobi_change": ((), self.jacobi_change,
                                     {"units": "J", "long_name": "replay: change of the "
                                      "Jacobi integral h(T) - h(0)"}),
        }

    def summary(self, tolerance: float) -> str:
        """Human-readable report: final errors against ``tolerance`` (rad), the residual
        speeds, and the actuators' work beside the change of the Jacobi integral."""
        lines = [f"open-loop replay on the {self.SIMULATOR}:", *self._error_lines(tolerance),
                 f"  actuator work {self.work():.6g} J, change of the Jacobi integral "
                 f"{self.jacobi_change:.6g} J"]
        return "\n".join(lines)

    def _verdict(self, tolerance: float) -> str:
        return (f"  ({'within' if self.within(tolerance) else 'OUTSIDE'} the tolerance "
                f"{math.degrees(tolerance):g} deg)")

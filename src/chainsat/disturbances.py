"""The disturbance-torque budget: what each environmental source does to each body and what
the attitude control and the hinge drives must supply to hold the chain.

With the chain held at its equilibrium (at rest in the orbiting frame F_t), each source's
loads along the orbit are wrenches on the bodies (a force at a point plus a couple,
:mod:`chainsat.dynamics.loads`). For each source this module reports

- the torque about the composite mass centre (what the bus attitude control must cancel:
  holding B0 takes exactly its negative, the generalized force of B0's rotation);
- the torque on each body about its own mass centre;
- the torque each hinge drive must supply to hold its hinge: by linearity of the equations
  in the loads, the holding torques of a source added to the held state are exactly its
  negative generalized forces there, Q = sum_k Jv_k^T F_k + Jw_k^T M_k (Jv_k, Jw_k the
  Jacobians of body k's mass-centre velocity about the composite mass centre, and of its
  angular velocity, with respect to the speeds; F_k, M_k the force and the moment about
  G_k). The gravity gradient is the field the held state sits in: its holding torques are
  those that cancel the held state's own acceleration (field, springs and the frame's
  inertial terms together), zero at the equilibrium;
- peak, RMS and mean of the magnitudes over the run, and the angular momentum the source
  accumulates over an orbit: ``|integral T dt|`` over each whole orbit of the torque about
  the composite mass centre in non-rotating axes (F_t at t = 0; F_t turns at the orbit's
  rate about t3), the largest over the run's whole orbits (what a wheel set must absorb
  per orbit, cyclic parts cancelled).

The gravity gradient is the dynamics' own field (the paper's Eqs. 4 and 8); the
aerodynamic, solar-pressure and magnetic loads come from the model's environment
(``[environment]``, ``[[surface]]`` plates, residual dipoles) through the same compiled load
field the simulation uses (:mod:`chainsat.dynamics.load_field`), evaluated at the held
state on the environment sampled along the orbit (:func:`chainsat.environment.
environment_samples`); a caller may give any source's loads instead (``loads``).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .errors import ModelError
from .hooks import callable_module
from .model import Spacecraft

__all__ = ["SOURCES", "DisturbanceBudget", "active_sources", "disturbances",
           "environment_loads", "generalized_forces", "gravity_gradient_loads"]

#: The sources of the budget, in report order.
SOURCES = ("gravity_gradient", "aerodynamic", "solar_pressure", "magnetic")


def _frames(model, y):
    from .dynamics import spatial_model as sm

    return sm.positions(model, y)


def gravity_gradient_loads(sc: Spacecraft, y: np.ndarray, nt: int = 1) -> np.ndarray:
    """The gravity-gradient loads on each body at state ``y`` (circular orbit), as wrenches.

    Each body's mass centre G_k (from the composite mass centre, F_t) feels the tidal force
    ``m_k Omega^2 (3 (G_k . t1) t1 - G_k)`` (Eq. 4 less its orbital term) and the torque
    ``3 Omega^2 t1 x I_k t1`` (Eq. 8).

    Parameters
    ----------
    sc : Spacecraft
    y : (size,) array
        A state of the three-dimensional layout.
    nt : int
        Number of (equal) samples to return.

    Returns
    -------
    (nt, n, 9) array
        Couple (body components, N m), force (body components, N), point (the mass centre,
        body frame from the reference point, m).
    """
    from .dynamics.loads import mass_centres
    from .dynamics.system import SpatialDynamics

    model = SpatialDynamics(sc).spatial_model
    C, _, G = _frames(model, y)
    W2 = sc.orbit.rate**2
    t1 = np.array([1.0, 0.0, 0.0])
    m = np.array([b.mass for b in sc.bodies])
    force = m[:, None] * W2 * (3.0 * G[:, :1] * t1 - G)
    inertia = np.array([np.asarray(b.inertia, dtype=float) for b in sc.bodies])
    I_t = np.einsum("kab,kbc,kdc->kad", C, inertia, C)
    couple = 3.0 * W2 * np.cross(t1, I_t @ t1)
    row = np.concatenate([np.einsum("kba,kb->ka", C, couple),
                          np.einsum("kba,kb->ka", C, force), mass_centres(sc)], axis=1)
    return np.broadcast_to(row, (nt, *row.shape)).copy()


def generalized_forces(sc: Spacecraft, y: np.ndarray, wrench: np.ndarray) -> np.ndarray:
    """Generalized forces of wrenches on the bodies at state ``y``, conjugate to the speeds.

    Q_j = sum_k (Jv_k[:, j] . F_k + Jw_k[:, j] . M_k), with Jv_k, Jw_k the Jacobians of body
    k's mass-centre velocity (about the composite mass centre, which is thereby held) and
    angular velocity with respect to the speeds (exactly linear in them), F_k the force and
    M_k = couple + (P_k - G_k) x F_k the moment about G_k, all in F_t. For B0's speeds Q is
    the moment of all the loads about the composite mass centre (B0 components); for a hinge
    degree of freedom, the torque a drive must oppose to hold it.

    Parameters
    ----------
    sc : Spacecraft
    y : (size,) array
        State (three-dimensional layout); its speeds are ignored.
    wrench : (nt, n, 9) array
        Couple (body components, about the mass centre), force (body components) and point
        (body frame from the reference point) on each body.

    Returns
    -------
    (nt, nv) array, N m
    """
    from .dynamics.spatial_linear import body_jacobians
    from .dynamics.system import SpatialDynamics

    model = SpatialDynamics(sc).spatial_model
    wrench = np.asarray(wrench, dtype=float)
    Jw, Jv = body_jacobians(model, y)
    C, H, G = _frames(model, y)
    couple = np.einsum("kab,tkb->tka", C, wrench[..., 0:3])
    force = np.einsum("kab,tkb->tka", C, wrench[..., 3:6])
    P = H + np.einsum("kab,tkb->tka", C, wrench[..., 6:9])
    moment = couple + np.cross(P - G, force)
    return np.einsum("kaj,tka->tj", Jv, force) + np.einsum("kaj,tka->tj", Jw, moment)


@dataclass(frozen=True, eq=False)
class DisturbanceBudget:
    """The disturbance torques of each source along a run (see the module docstring).

    Attributes
    ----------
    name : str
        The spacecraft's name.
    t : (nt,) array
        Sample times, s.
    period : float
        Orbital period, s.
    sources : tuple of str
        The sources computed (a subset of :data:`SOURCES`).
    body_names, hinge_names : lists of str
    torque : (ns, nt, 3) array
        Torque of each source about the composite mass centre, F_t components, N m.
    body_torque : (ns, nt, n, 3) array
        Torque of each source on each body about its mass centre, F_t components, N m.
    hinge_torque : (ns, nt, N) array
        Magnitude of the torque each hinge drive must supply to hold its hinge (the
        degrees of freedom of a universal or ball joint together), N m.
    hinge_dof_torque : (ns, nt, nv - 3) array
        The holding torque per hinge degree of freedom (signed, conjugate to its speed), N m.
    momentum : (ns,) array
        Angular momentum accumulated over an orbit (module docstring), N m s; NaN if the
        run is shorter than an orbit.
    attitude : str
        ``held`` (the chain at its equilibrium) or ``free`` (moving, the loads in the loop).
    """

    name: str
    t: np.ndarray
    period: float
    sources: tuple[str, ...]
    body_names: list[str]
    hinge_names: list[str]
    torque: np.ndarray
    body_torque: np.ndarray
    hinge_torque: np.ndarray
    hinge_dof_torque: np.ndarray
    momentum: np.ndarray
    attitude: str = "held"

    @staticmethod
    def _stats(mag: np.ndarray) -> dict[str, float]:
        """peak, RMS and mean of magnitudes over the samples (last axis: time)."""
        return {"peak": float(np.max(mag)), "rms": float(np.sqrt(np.mean(mag**2))),
                "mean": float(np.mean(mag))}

    def stats(self, source: str) -> dict:
        """The budget of one source: ``torque_N_m`` (about the composite mass centre),
        ``bodies``, ``hinges`` (each {peak, rms, mean} of the magnitude, N m) and
        ``momentum_N_m_s``."""
        s = self.sources.index(source)
        mom = float(self.momentum[s])
        return {
            "torque_N_m": self._stats(np.linalg.norm(self.torque[s], axis=-1)),
            "bodies": {b: self._stats(np.linalg.norm(self.body_torque[s, :, k], axis=-1))
                       for k, b in enumerate(self.body_names)},
            "hinges": {h: self._stats(self.hinge_torque[s, :, k])
                       for k, h in enumerate(self.hinge_names)},
            "momentum_N_m_s": None if not np.isfinite(mom) else mom,
        }

    def to_dict(self) -> dict:
        """Plain-Python form (the CLI's ``--json``)."""
        return {"spacecraft": self.name, "attitude": self.attitude,
                "orbits": float(self.t[-1] / self.period) if len(self.t) else 0.0,
                "momentum_frame": "non-rotating axes, F_t at t = 0; |integral| over each "
                                  "whole orbit, the largest",
                "sources": {s: self.stats(s) for s in self.sources}}

    def __repr__(self) -> str:
        peaks = ", ".join(f"{s} {self.stats(s)['torque_N_m']['peak']:.3g}"
                          for s in self.sources)
        return (f"DisturbanceBudget({self.name}, {self.attitude}, "
                f"{self.t[-1] / self.period:.3g} orbits; peak torque about the mass centre, "
                f"N m: {peaks})")

    def _repr_html_(self) -> str:
        from . import display as d

        rows = []
        for s in self.sources:
            st = self.stats(s)
            hinge_peak = max((v["peak"] for v in st["hinges"].values()), default=0.0)
            rows.append((s, d.number(st["torque_N_m"]["peak"], ".3e"),
                         d.number(st["torque_N_m"]["rms"], ".3e"),
                         d.number(st["torque_N_m"]["mean"], ".3e"),
                         d.number(hinge_peak, ".3e"),
                         d.number(st["momentum_N_m_s"], ".3e")))
        return d.block(f"DisturbanceBudget: {self.name} ({self.attitude})",
                       d.table(["source", "peak (N m)", "RMS (N m)", "mean (N m)",
                                "largest hinge peak (N m)", "momentum/orbit (N m s)"], rows),
                       d.figure(lambda ax: self.plot(ax=ax), size=(5.0, 2.4)))

    def to_pandas(self):
        """A DataFrame indexed by time (s): per source the torque magnitude about the
        composite mass centre and each hinge's holding torque, N m."""
        import pandas as pd

        data = {}
        for i, s in enumerate(self.sources):
            data[f"{s}.torque_N_m"] = np.linalg.norm(self.torque[i], axis=-1)
            for k, b in enumerate(self.body_names):
                data[f"{s}.body[{b}]_N_m"] = np.linalg.norm(self.body_torque[i, :, k], axis=-1)
            for k, h in enumerate(self.hinge_names):
                data[f"{s}.hinge[{h}]_N_m"] = self.hinge_torque[i, :, k]
        return pd.DataFrame(data, index=pd.Index(self.t, name="t_s"))

    def to_xarray(self):
        """An xarray Dataset (CF-style attributes) with dimensions (source, time, body,
        hinge, axis)."""
        import xarray as xr

        axis = ["t1", "t2", "t3"]
        return xr.Dataset(
            {
                "torque": (("source", "time", "axis"), self.torque,
                           {"units": "N m", "long_name": "torque about the composite mass "
                            "centre, F_t components"}),
                "body_torque": (("source", "time", "body", "axis"), self.body_torque,
                                {"units": "N m", "long_name": "torque on each body about its "
                                 "mass centre, F_t components"}),
                "hinge_torque": (("source", "time", "hinge"), self.hinge_torque,
                                 {"units": "N m", "long_name": "magnitude of the torque the "
                                  "hinge drive supplies to hold the hinge"}),
                "momentum": (("source",), self.momentum,
                             {"units": "N m s", "long_name": "angular momentum accumulated "
                              "over an orbit (largest over the whole orbits, non-rotating "
                              "axes)"}),
            },
            coords={"source": ("source", list(self.sources)),
                    "time": ("time", self.t, {"units": "s", "standard_name": "time",
                                              "long_name": "time since the epoch"}),
                    "body": ("body", self.body_names),
                    "hinge": ("hinge", self.hinge_names),
                    "axis": ("axis", axis, {"long_name": "F_t axis (t1 zenith, t2 along "
                                            "track, t3 orbit normal)"})},
            attrs={"Conventions": "CF-1.8", "title": f"disturbance-torque budget of "
                   f"{self.name}", "attitude": self.attitude, "orbital_period_s": self.period},
        )

    def plot(self, path: str | os.PathLike | None = None, ax=None):
        """Torque magnitude about the composite mass centre of each source over the run
        (log scale; a source below 1e-9 of the largest is listed, not drawn); written to
        ``path`` if given."""
        if ax is None:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            fig = Figure(figsize=(7, 3.5), layout="constrained")
            FigureCanvasAgg(fig)
            ax = fig.add_subplot()
        orbits = self.t / self.period
        mags = np.linalg.norm(self.torque, axis=-1)
        floor = 1e-9 * float(np.max(mags, initial=0.0))  # below: round-off, not a torque
        for i, s in enumerate(self.sources):
            label = s.replace("_", " ")
            if np.max(mags[i]) > floor:
                ax.semilogy(orbits, np.where(mags[i] > 0, mags[i], np.nan), label=label)
            else:
                ax.plot([], [], " ", label=f"{label}: below {floor:.1g}")
        ax.set_xlabel("time (orbits)")
        ax.set_ylabel("torque about the mass centre (N m)")
        ax.legend(fontsize="small")
        if path is not None:
            import io

            from .io.atomic import atomic_write_bytes, check_figure_format

            fmt = check_figure_format(path, "path")
            buf = io.BytesIO()
            ax.figure.savefig(buf, format=fmt, dpi=120)
            atomic_write_bytes(path, buf.getvalue())
        return ax


def _orbit_momentum(t: np.ndarray, torque: np.ndarray, period: float, rate: float
                    ) -> float:
    """Largest |integral of T over a whole orbit| in non-rotating axes (F_t at t = 0)."""
    whole = int(np.floor(t[-1] / period * (1 + 1e-12))) if len(t) else 0
    if whole < 1:
        return float("nan")
    c, s = np.cos(rate * t), np.sin(rate * t)
    inertial = np.stack([c * torque[:, 0] - s * torque[:, 1],
                         s * torque[:, 0] + c * torque[:, 1], torque[:, 2]], axis=-1)
    best = 0.0
    for j in range(whole):
        sel = (t >= j * period - 1e-9 * period) & (t <= (j + 1) * period + 1e-9 * period)
        h = np.trapezoid(inertial[sel], t[sel], axis=0)
        best = max(best, float(np.linalg.norm(h)))
    return best


def _residual_holding_torques(dyn, y: np.ndarray) -> np.ndarray:
    """The bus (B0 body components) and hinge torques that hold the chain at rest at ``y``
    against gravity gradient, springs and the frame's inertial terms: ``-M a(y)``, with M
    from the accelerations of unit inputs (linear in them). Zero at an equilibrium."""
    lay = dyn.layout
    n, nv = lay.n, lay.nv
    y = np.array(y, dtype=float)
    y[lay.nq:] = 0.0
    base = dyn.rhs(0.0, y)[lay.nq:]
    cols = []
    for j in range(nv):
        bt, ht = np.zeros((n, 3)), np.zeros(nv - 3)
        if j < 3:
            bt[0, j] = 1.0
        else:
            ht[j - 3] = 1.0
        cols.append(dyn.rhs(0.0, y, bt, ht)[lay.nq:] - base)
    return -np.linalg.solve(np.array(cols).T, base)


def _free_run(sc: Spacecraft, model, orbits: float, samples_per_orbit: int):
    """(t, states, wrenches) of a simulation from the model's initial state with the
    environment's loads in the loop; each source's loads along it by the load field's kernel
    at each sampled state and interpolated environment."""
    from .dynamics import load_field as lf
    from .errors import SimulationError
    from .simulation.options import OutputTimes
    from .simulation.spatial import environment_table, simulate_spatial

    wanted = active_sources(sc)
    res = simulate_spatial(sc, OutputTimes(orbits, int(samples_per_orbit)), progress=False,
                           environment=bool(wanted))
    if res.status != "complete":
        raise SimulationError(f"the free run stopped: {res.message}")
    t, states = np.asarray(res.t, dtype=float), np.asarray(res.y, dtype=float)
    wrenches = {"gravity_gradient": np.array([gravity_gradient_loads(sc, y)[0]
                                              for y in states])}
    if wanted:
        plates, dipoles, table, t0, dt = environment_table(sc, float(t[-1]))
        row = np.zeros(lf.NENV)
        rows = []
        for ti in t:
            lf.environment_at(table, t0, dt, float(ti), row)
            rows.append(row.copy())
        masks = {"aerodynamic": (1.0, 0.0, 0.0), "solar_pressure": (0.0, 1.0, 0.0),
                 "magnetic": (0.0, 0.0, 1.0)}
        for s in wanted:
            wrenches[s] = np.array([lf.wrenches_at(model, y, plates, dipoles, r,
                                                   np.array(masks[s]))
                                    for y, r in zip(states, rows, strict=True)])
    return t, states, wrenches


def active_sources(sc: Spacecraft) -> list[str]:
    """The environment's sources acting on ``sc``
    (:func:`chainsat.dynamics.load_field.active_sources`)."""
    from .dynamics.load_field import active_sources as acting

    return acting(sc)


def environment_loads(sc: Spacecraft, model, y: np.ndarray, t: np.ndarray,
                      skip: set[str] = frozenset()) -> dict[str, np.ndarray]:
    """Each active source's (nt, n, 9) wrenches at the held state ``y`` along times ``t``:
    the load field's kernel (:func:`chainsat.dynamics.load_field.wrenches_at`) on the
    environment sampled at ``t``."""
    from .dynamics import load_field as lf

    wanted = [s for s in active_sources(sc) if s not in skip]
    if not wanted:
        return {}
    from .environment import environment_samples

    table = lf.pack_environment(environment_samples(sc, t))
    plates, dipoles = lf.pack_plates(sc), lf.pack_dipoles(sc)
    masks = {"aerodynamic": (1.0, 0.0, 0.0), "solar_pressure": (0.0, 1.0, 0.0),
             "magnetic": (0.0, 0.0, 1.0)}
    return {s: np.array([lf.wrenches_at(model, y, plates, dipoles, row, np.array(masks[s]))
                         for row in table]) for s in wanted}


def disturbances(sc: Spacecraft, orbits: float = 1.0, attitude: str = "held",
                 samples_per_orbit: int = 180,
                 loads: Mapping[str, np.ndarray] | None = None) -> DisturbanceBudget:
    """The disturbance-torque budget of ``sc`` (module docstring).

    Parameters
    ----------
    sc : Spacecraft
        A circular orbit (the held equilibrium is one of F_t).
    orbits : float
        Length of the run, orbits (> 0).
    attitude : {"held", "free"}
        ``held``: the chain at its equilibrium (the torques needed to hold it). ``free``: a
        simulation from the model's initial state with the environment's loads in the loop
        (:func:`chainsat.simulation.spatial.simulate_spatial`, ``environment=True``); the
        torques are those of each source along that motion, and a hinge's the generalized
        force it puts on the hinge at each state (for the gravity gradient the field's own,
        the frame's inertial terms apart), negated: what a drive would supply to cancel it.
    samples_per_orbit : int
        Samples per orbit (>= 8).
    loads : mapping, optional
        Loads of any source in place of the environment's, {source: (nt, n, 9) wrenches}
        (couple, force, point per body as in :mod:`chainsat.dynamics.loads`) on the times
        ``t = arange(nt) * period / samples_per_orbit``, nt = round(orbits *
        samples_per_orbit) + 1. The gravity gradient is always computed; the other sources
        when the model's environment makes them act (:func:`active_sources`).

    Returns
    -------
    DisturbanceBudget
    """
    from .dynamics import spatial_linear as sl
    from .dynamics.system import SpatialDynamics

    if attitude not in ("held", "free"):
        raise ModelError("attitude", attitude, "must be 'held' (at the equilibrium) or "
                         "'free' (a simulation with the loads in the loop)")
    if not (isinstance(orbits, int | float) and np.isfinite(orbits) and orbits > 0):
        raise ModelError("orbits", orbits, "must be a positive number of orbits")
    if int(samples_per_orbit) < 8:
        raise ModelError("samples_per_orbit", samples_per_orbit, "must be at least 8")
    if not sc.orbit.is_circular:
        raise ModelError("orbit.eccentricity", sc.orbit.eccentricity, "the budget runs on a "
                         "circular orbit (eccentricity 0)")
    if attitude == "free" and loads:
        raise ModelError("loads", sorted(loads)[0], "are for the held budget; the free one "
                         "computes the environment's loads along its own motion")
    period = 2.0 * np.pi / sc.orbit.rate
    dyn = SpatialDynamics(sc)
    model, lay = dyn.spatial_model, dyn.layout
    n = lay.n
    if attitude == "held":
        nt = round(orbits * samples_per_orbit) + 1
        t = np.arange(nt) * period / samples_per_orbit
        y_eq, _ = sl.equilibrium(model)
        states = np.broadcast_to(y_eq, (nt, lay.size))
        given = dict(loads or {})
        unknown = sorted(set(given) - set(SOURCES))
        if unknown:
            raise ModelError("loads", unknown[0], f"must be one of {', '.join(SOURCES)}")
        wrenches = {"gravity_gradient": gravity_gradient_loads(sc, y_eq, nt)}
        wrenches.update(environment_loads(sc, model, y_eq, t, skip=set(given)))
        for s, w in given.items():
            arr = np.asarray(w, dtype=float)
            if arr.shape != (nt, n, 9) or not np.all(np.isfinite(arr)):
                raise ModelError(f"loads[{s}]", f"shape {arr.shape}", f"must be finite, "
                                 f"shape ({nt}, {n}, 9): a wrench per body at each sample")
            wrenches[s] = arr
    else:
        t, states, wrenches = _free_run(sc, model, orbits, samples_per_orbit)
        nt = len(t)
    sources = tuple(s for s in SOURCES if s in wrenches)
    frames = [_frames(model, y) for y in (states[:1] if attitude == "held" else states)]
    C = np.array([f[0] for f in frames])
    H = np.array([f[1] for f in frames])
    G = np.array([f[2] for f in frames])
    hinge_dofs = [list(range(lay.v_start[k] - lay.nq - 3,
                             lay.v_start[k] - lay.nq - 3 + lay.v_count[k]))
                  for k in range(1, n)]
    torque, body_torque, hinge_mag, hinge_dof, momentum = [], [], [], [], []
    residual_hold = _residual_holding_torques(dyn, states[0]) if attitude == "held" else None
    for s in sources:
        w = wrenches[s]
        couple = np.einsum("tkab,tkb->tka", C, w[..., 0:3])
        force = np.einsum("tkab,tkb->tka", C, w[..., 3:6])
        P = H + np.einsum("tkab,tkb->tka", C, w[..., 6:9])
        body_torque.append(couple + np.cross(P - G, force))
        torque.append(np.sum(couple + np.cross(P, force), axis=1))
        if attitude == "free":
            hold = -np.array([generalized_forces(sc, states[i], w[i:i + 1])[0]
                              for i in range(nt)])[:, 3:]
        elif s == "gravity_gradient":  # the field with the frame's inertial terms
            hold = np.broadcast_to(residual_hold[3:], (nt, lay.nv - 3))
        else:
            hold = -generalized_forces(sc, states[0], w)[:, 3:]
        hinge_dof.append(hold)
        hinge_mag.append(np.stack([np.linalg.norm(hold[:, d], axis=-1) for d in hinge_dofs],
                                  axis=-1) if hinge_dofs else np.zeros((nt, 0)))
        momentum.append(_orbit_momentum(t, torque[-1], period, sc.orbit.rate))
    return DisturbanceBudget(sc.name, t, period, sources, list(sc.body_names),
                             dyn.hinge_names, np.array(torque), np.array(body_torque),
                             np.array(hinge_mag), np.array(hinge_dof), np.array(momentum),
                             attitude)


# ``chainsat.disturbances`` is this module and, called, the function (see hooks.callable_module)
callable_module(__name__, disturbances)

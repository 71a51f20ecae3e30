"""Actuator bookkeeping shared by the control results: power, energy, tables, files.

Mechanical power of an actuator is its torque times the rate of the coordinate it drives,
measured in the orbiting frame F_t: a body torque G_E^p drives the absolute angle phi_0p
(power G_E^p dphi_0p/dt; for B0 that is dphi_0/dt), a hinge torque G_H^(n-1,n) drives the hinge
angle phi_n (power G_H dphi_n/dt). The sum over actuators is u^T B^T dphi/dt, the rate of work
of the generalized forces of Eq. (57a). In the inertial frame a body torque also does the work
Omega G_E^p dt (the body turns once per orbit with the frame); hinge torques do not, since the
hinge rate is frame-independent.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import ModelError
from ..io.atomic import atomic_write_bytes
from ..io.netcdf import write as write_netcdf


def driven_rates(n: int, actuators: Sequence[int], dphi: np.ndarray) -> np.ndarray:
    """Rates (rad/s) of the coordinates the actuators drive: (B^T dphi)[:, actuators].

    Parameters
    ----------
    n : int
        Number of bodies.
    actuators : sequence of int
        Indices into u = [G_E^0..G_E^N, G_H^01..G_H^(N-1,N)].
    dphi : (..., n) array
        Relative rates dphi_p/dt, rad/s.
    """
    dphi = np.asarray(dphi, dtype=float)
    absolute = np.cumsum(dphi, axis=-1)  # dphi_0p/dt, Eq. (47)
    full = np.concatenate([absolute, dphi[..., 1:]], axis=-1)
    return full[..., list(actuators)]


def expand_inputs(n: int, actuators: Sequence[int], u_act: np.ndarray) -> tuple[np.ndarray,
                                                                                 np.ndarray]:
    """(body_torque (..., n), hinge_torque (..., n)) from the chosen actuators' torques."""
    u_act = np.asarray(u_act, dtype=float)
    full = np.zeros((*u_act.shape[:-1], 2 * n - 1))
    full[..., list(actuators)] = u_act
    hinge = np.concatenate([np.zeros((*u_act.shape[:-1], 1)), full[..., n:]], axis=-1)
    return full[..., :n], hinge


def _trapz(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    return np.trapezoid(y, t, axis=0)


def resolution_note(t: np.ndarray, poles: np.ndarray) -> str | None:
    """A line for reports when the output samples are too sparse for the closed loop.

    The actuator figures are trapezoidal sums over the output samples; they resolve the
    torque history only if the samples are closer than the fastest closed-loop time constant
    1 / max|p| (poles p in rad/s). Returns None when they are.
    """
    t = np.asarray(t, dtype=float)
    fastest = float(np.max(np.abs(poles))) if len(poles) else 0.0
    if len(t) < 2 or fastest == 0.0:
        return None
    dt = float(np.max(np.diff(t)))
    if dt * fastest <= 1.0:
        return None
    return (f"note: the actuator figures come from output samples {dt:.3g} s apart, coarser "
            f"than the fastest closed-loop time constant {1.0 / fastest:.3g} s, so RMS, power "
            "and energies are not resolved (sample more finely, or slow the design)")


def actuator_table(t: np.ndarray, u: np.ndarray, rates: np.ndarray,
                   names: Sequence[str]) -> pd.DataFrame:
    """Peak and RMS torque, peak power and energies per actuator from sampled histories.

    Parameters
    ----------
    t : (nt,) s; u : (nt, m) N m; rates : (nt, m) rad/s (see :func:`driven_rates`).
    names : m actuator names.

    Returns
    -------
    pandas.DataFrame
        Index: actuator; columns ``peak_torque_N_m``, ``rms_torque_N_m``, ``peak_power_W``,
        ``energy_abs_J`` (integral of |P| dt, what a motor without regeneration spends
        mechanically), ``torque2_N2_m2_s`` (integral of u^2 dt, proportional to resistive
        losses), ``net_work_J`` (integral of P dt). Trapezoidal rule on the samples.
    """
    t = np.asarray(t, dtype=float)
    u = np.asarray(u, dtype=float)
    power = u * rates
    duration = t[-1] - t[0]
    u2 = _trapz(u**2, t)
    df = pd.DataFrame({
        "peak_torque_N_m": np.max(np.abs(u), axis=0),
        "rms_torque_N_m": np.sqrt(u2 / duration) if duration > 0 else np.abs(u[0]),
        "peak_power_W": np.max(np.abs(power), axis=0),
        "energy_abs_J": _trapz(np.abs(power), t),
        "torque2_N2_m2_s": u2,
        "net_work_J": _trapz(power, t),
    }, index=pd.Index(list(names), name="actuator"))
    return df


def write_dataset(ds, path: str | os.PathLike) -> None:
    """Write time histories to ``.nc`` (NetCDF) or ``.csv``, atomically."""
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        atomic_write_bytes(path, csv_text(ds).encode("utf-8"))
        return
    if suffix not in (".nc", ".nc4", ".netcdf"):
        raise ModelError("out", str(path), "must end in .nc (NetCDF) or .csv")

    write_netcdf(ds, path)


def _time_dim(ds) -> str:
    return "t" if "t" in ds.dims else "time"


def wide_table(ds, names: Sequence[str] | None = None) -> pd.DataFrame:
    """The time variables of ``ds`` as one wide table indexed by ``time_s``.

    One column per variable and label, ``phi[B0]`` or ``euler_deg[hub,roll]`` (the labels of
    the variable's other dimensions, comma-separated).

    Parameters
    ----------
    ds : xarray.Dataset
    names : sequence of str, optional
        The variables, in this order (default: every one with a time dimension).
    """
    tdim = _time_dim(ds)
    if names is None:
        names = [name for name, var in ds.data_vars.items() if tdim in var.dims]
    cols = {}
    for name in names:
        if name not in ds:
            continue
        var = ds[name]
        other = [d for d in var.dims if d != tdim]
        v = var.transpose(tdim, *other).values.reshape(ds.sizes[tdim], -1)
        if not other:
            cols[name] = v[:, 0]
            continue
        grids = [[str(x) for x in ds[d].values] for d in other]
        for j, lab in enumerate(np.ndindex(*[len(g) for g in grids])):
            cols[f"{name}[{','.join(g[i] for g, i in zip(grids, lab, strict=True))}]"] = v[:, j]
    return pd.DataFrame(cols, index=pd.Index(ds[tdim].values, name=f"{tdim}_s"))


def csv_text(ds) -> str:
    """A wide CSV of the time histories, with the rest of the dataset in ``#`` header lines.

    One column per time variable and label (``phi[B0]``, :func:`wide_table`); attributes and
    the variables without a time axis (start, target, limits) go in comment lines, so that
    ``pandas.read_csv(path, comment="#")`` reads the table and the file still says what it is.
    """
    tdim = _time_dim(ds)
    head: list[str] = []
    for key, value in ds.attrs.items():
        text = str(value)
        if "\n" in text:
            head.append(f"# {key}:")
            head += [f"#   {line}" for line in text.splitlines()]
        else:
            head.append(f"# {key}: {text}")
    for name, var in ds.data_vars.items():
        if tdim in var.dims:
            continue
        units = var.attrs.get("units", "")
        for idx in np.ndindex(var.shape):
            label = ",".join(str(ds[d].values[i]) for d, i in zip(var.dims, idx, strict=True))
            key = f"{name}[{label}]" if var.dims else name
            head.append(f"# {key} = {float(var.values[idx]):.17g} {units}".rstrip())
    return "\n".join(head) + "\n" + wide_table(ds).to_csv()


def write_figure(fig, path: str | os.PathLike, dpi: int = 120) -> None:
    """Save a matplotlib figure atomically (format from the suffix)."""
    import io

    buf = io.BytesIO()
    fmt = Path(path).suffix.lstrip(".").lower() or "png"
    fig.savefig(buf, format=fmt, dpi=dpi)
    atomic_write_bytes(path, buf.getvalue())


def label_axes(ax, ylabels: Sequence[str], xlabel: str) -> None:
    """Y labels top to bottom, the x label on the last axes, grid and legend on each."""
    for a, label in zip(ax, ylabels, strict=True):
        a.set_ylabel(label)
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, ncol=3)
    ax[-1].set_xlabel(xlabel)


def new_figure(rows: int, title: str):
    """A stand-alone Agg figure (no pyplot state) with ``rows`` stacked axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 2.2 * rows + 0.6), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
    fig.suptitle(title)
    return fig, axes


def per_actuator(name: str, value: float | Sequence[float] | None, m: int) -> np.ndarray | None:
    """``value`` (one number or one per actuator, each > 0) as ``m`` floats; None stays None.

    Raises
    ------
    ModelError
        Naming ``name``, if a value is not finite and positive.
    """
    if value is None:
        return None
    arr = np.broadcast_to(np.asarray(value, dtype=float), (m,)).copy()
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        raise ModelError(name, value, "must be > 0 (one value or one per actuator)")
    return arr


def hold_html(res, title: str) -> str:
    """The HTML view of a hold result: pointing and actuator tables, pointing error plot."""
    from .. import display as d

    point, acts = res.pointing(), res.actuators()
    rows_p = [(name, *(d.number(v, ".4g") for v in row)) for name, row in point.iterrows()]
    rows_a = [(name, *(d.number(v, ".4g") for v in row)) for name, row in acts.iterrows()]
    poles = np.asarray(res.design.poles)
    parts = [d.text(f"{res.sim.orbits[-1]:.3g} orbits; closed loop (linear): slowest Re "
                    f"{np.max(poles.real):.3g} rad/s, fastest |p| {np.max(np.abs(poles)):.3g} "
                    "rad/s"),
             d.table(["body", *point.columns], rows_p),
             d.table(["actuator", *acts.columns], rows_a)]
    note = resolution_note(res.t, poles)
    if note:
        parts.append(d.text(note))
    return d.block(title, *parts)

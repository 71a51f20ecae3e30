"""The natural-response analysis of a sweep: many samples of one model, integrated together.

Planar chains run as one ensemble (:func:`chainsat.fast.ensemble.integrate_many`: the compiled
DOP853 loop, in parallel over the samples, the same numbers as one
:func:`chainsat.fast.integrate` per sample). Three-dimensional models and trees run one
sample at a time through :func:`chainsat.simulate` (the three-dimensional dynamics).

Building the samples is cheap: the base document is parsed once and, for the fields that map
one-to-one onto the kernel's packed arrays (masses, principal moments, in-plane l and c, hinge
springs and dampers, the initial angles and rates), every sample's arrays are written with
array operations. The mapping of each field is not assumed but measured on the model-file
reader itself: a probe sample changes the field and must change exactly one array entry, to
the value (or its radians). A sample whose values pass the reader's own rules for those fields
(kept conservative: a value near a limit is not decided here) is accepted as the reader would
accept it; any other sample, and every sample of a sweep with a field outside that list, goes
through the reader (:func:`chainsat.io.model_file.from_dict`) as before, so an invalid sample
is recorded with the reader's reason.
"""

from __future__ import annotations

import copy
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import model as _limits
from .errors import ChainsatWarning, ModelError, shorten
from .io import model_file
from .model import Spacecraft
from .sweep_paths import _PATH, _set

#: Euler angles of the three-dimensional response, in the order of ``euler_deg``.
EULER = ("pitch", "roll", "yaw")

def _within(lo: float, hi: float) -> Callable[[np.ndarray], np.ndarray]:
    return lambda v: np.isfinite(v) & (v >= lo) & (v <= hi)


def _finite(v: np.ndarray) -> np.ndarray:
    return np.isfinite(v)


# Values the reader surely accepts for a field that moves one packed entry (sufficient, not
# necessary: the margins keep rounding at a limit out of this decision).
_ACCEPT: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "mass_kg": _within(_limits.MASS_RANGE_KG[0] * (1 + 1e-9),
                       _limits.MASS_RANGE_KG[1] * (1 - 1e-9)),
    "inertia_kg_m2": _within(1e-9, _limits.MAX_INERTIA_KG_M2 * (1 - 1e-9)),
    "l_m": _within(-_limits.MAX_LENGTH_M * (1 - 1e-9), _limits.MAX_LENGTH_M * (1 - 1e-9)),
    "c_m": _within(-_limits.MAX_LENGTH_M * (1 - 1e-9), _limits.MAX_LENGTH_M * (1 - 1e-9)),
    "stiffness_N_m_per_rad": _within(0.0, _limits.MAX_HINGE_COEFFICIENT * (1 - 1e-9)),
    "damping_N_m_s_per_rad": _within(0.0, _limits.MAX_HINGE_COEFFICIENT * (1 - 1e-9)),
    "phi_deg": _finite,
    "phi_rad": _finite,
    "dphi_dtheta": _finite,
}


def _field(name: str) -> str | None:
    match = _PATH.match(name)
    return match["field"] if match else None


def _build(doc: dict, names: list[str], row: np.ndarray) -> Spacecraft:
    """One sample through the model-file reader (raises ModelError)."""
    d = copy.deepcopy(doc)
    for name, v in zip(names, row, strict=True):
        _set(d, name, float(v))
    with warnings.catch_warnings():  # the caller has warned about the base model
        warnings.simplefilter("ignore", ChainsatWarning)
        return model_file.from_dict(d)


def _vector(sc: Spacecraft) -> np.ndarray:
    """What the planar kernel reads of a sample: packed properties, initial angles, rates."""
    from .fast.workspace import pack

    n = sc.n_bodies
    init = sc.initial
    phi = np.array(init.phi, dtype=float) if init is not None else np.zeros(n)
    rate = np.array(init.dphi_dtheta, dtype=float) if init is not None else np.zeros(n)
    return np.concatenate([pack(sc.arrays).ravel(), phi, rate])


def _planar(sc: Spacecraft) -> bool:
    return sc.is_chain and not sc.needs_3d


@dataclass(frozen=True)
class Samples:
    """The samples of one chunk, ready to integrate.

    Attributes
    ----------
    status : list of str
        ``"ok"`` or ``"invalid model: <the reader's reason>"`` per sample.
    planar : (k,) bool array
        Samples integrated by the planar ensemble (the others that are ok need 3-D).
    props : (R, n, NPROP) array
        Packed chains of the planar samples, in sample order.
    phi, rate : (R, n) arrays
        Their initial angles (rad) and rates (d/dtheta) as stored in the model.
    absolute : (R,) bool array
        Whether those angles are absolute.
    omega, period : (R,) arrays
        Orbital rates (rad/s) and periods (s).
    crafts : dict
        Sample index -> Spacecraft of the samples that need the three-dimensional model.
    fast : int
        How many samples were built without the reader.
    """

    status: list[str]
    planar: np.ndarray
    props: np.ndarray
    phi: np.ndarray
    rate: np.ndarray
    absolute: np.ndarray
    omega: np.ndarray
    period: np.ndarray
    crafts: dict[int, Spacecraft]
    fast: int

    def y0(self) -> np.ndarray:
        """(R, 2n) initial states [theta, dtheta/dt], as the sweep computes them per sample
        (relative angles summed outward, rates times the orbital rate)."""
        phi, rate = self.phi, self.rate
        ab = self.absolute[:, None]
        phi = np.where(ab, np.diff(phi, axis=1, prepend=0.0), phi)
        rate = np.where(ab, np.diff(rate, axis=1, prepend=0.0), rate)
        return np.hstack([np.cumsum(phi, axis=1), np.cumsum(rate, axis=1) * self.omega[:, None]])


def _probe(doc: dict, names: list[str], row: np.ndarray, base: np.ndarray
           ) -> list[tuple[int, Callable[[np.ndarray], np.ndarray]]] | None:
    """For each name, the entry of :func:`_vector` it sets and how (identity or radians);
    None if some name does not move exactly one entry that way (or is not listed)."""
    slots = []
    for j, name in enumerate(names):
        fld = _field(name)
        if fld not in _ACCEPT:
            return None
        v0 = float(row[j])
        v1 = v0 + max(abs(v0), 1.0) * 2.0**-7
        probe = row.copy()
        probe[j] = v1
        try:
            sc = _build(doc, names, probe)
        except ModelError:
            return None
        if not _planar(sc):
            return None
        moved = np.flatnonzero(_vector(sc) != base)
        if moved.size != 1:
            return None
        got = float(_vector(sc)[moved[0]])
        if got == v1:
            slots.append((int(moved[0]), lambda v: v))
        elif got == math.radians(v1):
            slots.append((int(moved[0]), np.radians))
        else:
            return None
    return slots


def build_samples(doc: dict, names: list[str], values: np.ndarray) -> Samples:
    """Build the samples ``values`` (k, n_params) of the model document ``doc``.

    Parameters
    ----------
    doc : dict
        The parsed base model document.
    names : list of str
        The sweep's parameter names (model-file fields).
    values : (k, n_params) array
        One row per sample.

    Returns
    -------
    Samples
    """
    from .fast.kernels import NPROP

    k = values.shape[0]
    n = len(doc["body"])
    status = ["ok"] * k
    slow: dict[int, Spacecraft] = {}

    def reader(i: int) -> None:
        try:
            slow[i] = _build(doc, names, values[i])
        except ModelError as err:
            status[i] = f"invalid model: {err}"

    i0 = 0
    while i0 < k:  # the first sample the reader accepts is the template
        reader(i0)
        if i0 in slow:
            break
        i0 += 1
    slots = None
    if i0 < k and _planar(slow[i0]):
        template = slow[i0]
        base = _vector(template)
        slots = _probe(doc, names, values[i0], base)
    fast_rows = np.zeros(k, dtype=bool)
    if slots is not None:
        sure = np.ones(k, dtype=bool)
        for j, name in enumerate(names):
            sure &= _ACCEPT[_field(name)](values[:, j])  # type: ignore[index]
        sure[: i0 + 1] = False  # those went through the reader already
        fast_rows = sure
        vec = np.repeat(base[None], k, axis=0)
        for j, (slot, transform) in enumerate(slots):
            vec[:, slot] = transform(values[:, j])
    for i in range(i0 + 1, k):
        if not fast_rows[i]:
            reader(i)
    planar = np.zeros(k, dtype=bool)
    crafts: dict[int, Spacecraft] = {}
    rows: list[np.ndarray] = []
    absolute, omega, period = [], [], []
    for i in range(k):
        if fast_rows[i]:
            planar[i] = True
            rows.append(vec[i])
            absolute.append(bool(template.initial is not None and template.initial.absolute))
            omega.append(template.orbit.rate)
            period.append(template.orbit.period)
        elif i in slow:
            sc = slow[i]
            if _planar(sc):
                planar[i] = True
                rows.append(_vector(sc))
                absolute.append(bool(sc.initial is not None and sc.initial.absolute))
                omega.append(sc.orbit.rate)
                period.append(sc.orbit.period)
            else:
                crafts[i] = sc
    R = len(rows)
    flat = np.array(rows).reshape(R, n * NPROP + 2 * n)
    props = np.ascontiguousarray(flat[:, :n * NPROP].reshape(R, n, NPROP))
    return Samples(status, planar, props, flat[:, n * NPROP:n * NPROP + n],
                   flat[:, n * NPROP + n:], np.array(absolute, dtype=bool),
                   np.array(omega, dtype=float), np.array(period, dtype=float), crafts,
                   int(fast_rows.sum()))


def _threads() -> int | None:
    """numba threads for this chunk: a Dask worker's thread count, one in a process-pool
    child (its siblings use the other cores), else numba's default (all cores)."""
    import multiprocessing
    import sys

    worker = None
    dist = sys.modules.get("distributed")  # a Dask worker has imported it already
    if dist is not None:
        try:
            worker = dist.get_worker()
        except ValueError:
            worker = None
    if worker is not None:
        nthreads = getattr(worker, "nthreads", None) or getattr(
            getattr(worker, "state", None), "nthreads", None)
        return int(nthreads) if nthreads else 1
    if multiprocessing.parent_process() is not None:
        return 1
    return None


def response(doc: dict, names: list[str], values: np.ndarray, options: Any,
             status: list[str]) -> dict[str, np.ndarray]:
    """The sweep's ``response`` variables for samples ``values`` of ``doc``.

    Parameters
    ----------
    doc, names, values
        As in :func:`chainsat.sweep.run_chunk`.
    options : chainsat.sweep.Options
        ``orbits``, ``samples_per_orbit``, ``rtol``, ``atol``.
    status : list of str
        Per-sample status, updated in place; samples not ``"ok"`` on entry are skipped.

    Returns
    -------
    dict
        ``peak_abs_deg`` and ``peak_rel_deg`` (k, n) for planar samples, ``peak_euler_deg``
        (k, n, 3: largest |pitch|, |roll|, |yaw|, the 3-2-1 angles of ``euler_deg``) for
        three-dimensional ones; NaN elsewhere.
    """
    from .errors import SimulationError
    from .fast import integrate
    from .fast.ensemble import Ensemble, integrate_many
    from .simulation import OutputTimes, Solver, simulate

    k = values.shape[0]
    n = len(doc["body"])
    peak_abs = np.full((k, n), np.nan)
    peak_rel = np.full((k, n), np.nan)
    peak_euler = np.full((k, n, 3), np.nan)
    built = build_samples(doc, names, values)
    for i in range(k):
        if status[i] == "ok":
            status[i] = built.status[i]
    index = np.flatnonzero(built.planar)
    keep = np.array([status[i] == "ok" for i in index], dtype=bool)
    nt = max(2, round(options.orbits * options.samples_per_orbit) + 1)
    with np.errstate(over="ignore", invalid="ignore"):
        y0 = built.y0()
    for j in np.flatnonzero(keep & ~np.all(np.isfinite(y0), axis=1)):
        # finite angles and rates whose sums overflow: refused as chainsat.fast.integrate does
        err = ModelError("y0", shorten(y0[j].tolist()), "must be finite")
        status[index[j]] = f"invalid input: {err}"
        keep[j] = False
    for period in np.unique(built.period[keep]):  # one output grid per orbit
        sel = keep & (built.period == period)
        ens = Ensemble(built.props[sel], built.omega[sel], y0[sel])
        t_eval = np.linspace(0.0, options.orbits * period, nt)
        try:
            res = integrate_many(ens, t_eval, options.rtol, options.atol, threads=_threads())
        except ArithmeticError:  # a fault inside one run ends the block: isolate it
            res = None
        for j, i in enumerate(index[sel]):
            if res is None:
                y, code, message = integrate(_chain(ens, j), ens.y0[j], t_eval, options.rtol,
                                             options.atol)
                if code == -4:
                    raise KeyboardInterrupt
                if code != 0:
                    status[i] = f"integration failed: {message}"
                    continue
                theta = y[:, :n]
                peak_abs[i] = np.degrees(np.max(np.abs(theta), axis=0))
                peak_rel[i] = np.degrees(np.max(np.abs(np.diff(theta, axis=1, prepend=0.0)),
                                                axis=0))
                continue
            if res.status[j] != 0:
                reached = t_eval[res.rows[j] - 1]  # worded as chainsat.fast.integrate does
                status[i] = (f"integration failed: {res.message(j)} (stopped after output "
                             f"t = {reached:.6g} s)")
                continue
            peak_abs[i] = np.degrees(res.peak_abs[j])
            peak_rel[i] = np.degrees(res.peak_rel[j])
    times = OutputTimes(options.orbits, options.samples_per_orbit)
    solver = Solver(rtol=options.rtol, atol=options.atol)
    for i, sc in built.crafts.items():
        if status[i] != "ok":
            continue
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ChainsatWarning)
                r = simulate(sc, times, "exact", solver=solver, progress=False, spatial=True)
        except (ModelError, SimulationError, ArithmeticError, ValueError) as err:
            status[i] = f"invalid input: {err}"
            continue
        if r.status == "interrupted":
            raise KeyboardInterrupt
        if not r.complete:
            status[i] = f"integration failed: {r.message}"
            continue
        peak_euler[i] = np.max(np.abs(r.euler_deg), axis=0)
    return {"peak_abs_deg": peak_abs, "peak_rel_deg": peak_rel, "peak_euler_deg": peak_euler}


def _chain(ens: Any, j: int):
    """Run ``j`` of an ensemble as :class:`chainsat.model.ChainArrays` (for one-off runs)."""
    from .model import ChainArrays

    p = ens.props[j]
    return ChainArrays(m=p[:, 0], I33=p[:, 1], Ip=np.stack([p[:, 2:4], p[:, 3:5]], axis=1),
                       l=p[:, 5:7], c=p[:, 7:9], k=p[:, 9], d=p[:, 10],
                       omega=float(ens.omega[j]))

"""Parameter sweeps: grids and Monte Carlo sets over model parameters and initial conditions.

A sweep evaluates every sample of a parameter set and returns one :class:`xarray.Dataset`:

- ``analysis="modes"``: linear modes about the equilibrium, the numbers and verdict of
  ``chainsat.linearize(sample).modes()`` for every sample: ``eigenvalue`` (omega^2/Omega^2
  per mode), ``cycles_per_orbit``, ``damped_cycles_per_orbit`` and ``damping_ratio`` (from
  the full model M x'' + (C + G) x' + K x = 0, hinge dampers and gyroscopic coupling
  included), ``growth_per_rad`` per mode, ``stiffness_min`` (lowest eigenvalue of K,
  N m/rad), ``stability`` (the modal verdict: stable, neutral, gyroscopically stable,
  divergence, flutter) and ``stable``. Planar chains take the batched planar route
  (:func:`chainsat.batch.quadratic_modes`, one mode per body: batched eigenproblems of
  (K, M) and of the state matrices, the gyroscopic G of an equilibrium off the vertical
  included); models that need three dimensions (trees, other hinges, out-of-plane geometry)
  are linearized in three dimensions per sample (:func:`chainsat.linearize`, one mode per
  minimal coordinate, roll-yaw gyroscopic coupling included). Over two grid parameters this
  is a stability map.
- ``analysis="response"``: the natural response of the exact model for ``orbits`` orbits from
  the sample's initial state: ``peak_abs_deg`` and ``peak_rel_deg`` per body (largest |phi_0p|
  and |phi_p| seen) for planar chains, integrated together as one compiled ensemble
  (:mod:`chainsat.sweep_response`, :func:`chainsat.fast.ensemble.integrate_many`: the numbers
  of :func:`chainsat.fast.integrate` per sample); ``peak_pitch_deg``, ``peak_roll_deg`` and
  ``peak_yaw_deg`` per body for three-dimensional models and trees
  (:func:`chainsat.simulation.spatial.simulate_spatial` per sample).
- ``analysis="floquet"``: the one-orbit periodic solution and its Floquet multipliers
  (:func:`chainsat.floquet.floquet`; any model, eccentric orbits): ``floquet_max_multiplier``
  (largest |multiplier|), ``floquet_growth`` (its logarithm: growth per orbit, 0 when stable),
  ``floquet_stable`` and ``floquet_kind`` (stable, parametric resonance, divergence, flutter).
  Over eccentricity and an inertia ratio this is the classic eccentric-orbit pitch chart.

Parameters are named by their field in the model file: ``B1.mass_kg``, ``B1.l_m[0]``,
``B2.c_m[0]``, ``B3.inertia_kg_m2[1]`` (principal moments), ``B1-B2.stiffness_N_m_per_rad`` or
``hinge[1].stiffness_N_m_per_rad`` (the hinge joining B1 and B2), ``orbit.altitude_km``,
``initial.phi_deg[0]``, ``initial.dphi_dtheta[4]``. Every index in brackets is a position
counted from 0, as in the model file's arrays and its error messages: ``hinge[0]`` is the
first ``[[hinge]]`` table, the paper's hinge O_1 between B0 and B1; ``body[2]`` is the third
``[[body]]`` table. Bodies are named by their name, hinges by the two bodies they join (the
labels of the Dataset's ``hinge`` dimension) or by position. Each sample is validated like a
file (rebuilt through the model-file reader, or, for the response of a planar chain, written
into its arrays under the reader's rules: :mod:`chainsat.sweep_response`): an invalid sample
(say a negative mass drawn from a normal law) is recorded with its reason in ``status`` and NaN
results, and the sweep goes on.

Samples run in chunks on local processes by default (the response of a planar chain: in this
process, numba threads over the samples), or on a Dask cluster given its scheduler address;
results do not depend on where they ran (the Monte Carlo draws are made up front).
"""

from __future__ import annotations

import copy
import math
import os
import re
import sys
import warnings
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from multiprocessing import get_context
from typing import Any, Literal, get_args

import numpy as np

from .errors import ChainsatWarning, ModelError, require
from .hooks import callable_module
from .io import model_file
from .model import Spacecraft
from .sweep_paths import _PATH, _set

#: Most samples (grid points or Monte Carlo draws) one sweep runs: its result arrays stay far
#: below a computer's memory, and a longer one is better split (each file is complete).
MAX_SWEEP_SAMPLES = 10**7

Analysis = Literal["modes", "response", "floquet"]
ANALYSES: tuple[str, ...] = get_args(Analysis)
DISTRIBUTIONS = {"uniform": 2, "normal": 2, "lognormal": 2}
#: Units (CF/UDUNITS spelling) and meaning of the model-file fields a sweep can vary.
FIELDS: dict[str, tuple[str, str]] = {
    "mass_kg": ("kg", "mass"),
    "inertia_kg_m2": ("kg m^2", "principal moment of inertia"),
    "l_m": ("m", "vector l from the reference point to the outboard hinge"),
    "c_m": ("m", "vector c from the inboard hinge to the mass centre"),
    "stiffness_N_m_per_rad": ("N m/rad", "hinge spring stiffness"),
    "damping_N_m_s_per_rad": ("N m s/rad", "hinge damping"),
    "rate_rad_s": ("rad/s", "orbital rate Omega"),
    "period_s": ("s", "orbital period"),
    "radius_km": ("km", "orbit radius"),
    "altitude_km": ("km", "orbit altitude"),
    "eccentricity": ("1", "orbit eccentricity"),
    "true_anomaly_deg": ("degree", "true anomaly at t = 0"),
    "phi_deg": ("degree", "initial angle"),
    "phi_rad": ("rad", "initial angle"),
    "dphi_dtheta": ("1", "initial rate dphi/dtheta"),
    "dphi_rad_s": ("rad/s", "initial rate"),
    "axis": ("1", "hinge axis component"),
    "quaternion": ("1", "initial attitude quaternion component"),
    "omega_rad_s": ("rad/s", "initial angular velocity component"),
    "omega_dtheta": ("1", "initial angular velocity component per orbital rate"),
    "attitude_deg": ("degree", "initial attitude angle"),
    "hinge_deg": ("degree", "initial hinge angle"),
    "omega0_rad_s": ("rad/s", "initial angular velocity of B0"),
    "hinge_rate_rad_s": ("rad/s", "initial hinge rate"),
}


@dataclass(frozen=True)
class Options:
    """What each sample computes (picklable, sent to the workers)."""

    analysis: tuple[str, ...]
    orbits: float = 5.0
    samples_per_orbit: int = 100
    rtol: float = 1e-9
    atol: float = 1e-12


def parameter_attrs(name: str) -> dict[str, str]:
    """CF ``units`` and ``long_name`` of a sweep parameter (its model-file field's unit)."""
    match = _PATH.match(name)
    fld = match["field"] if match else name
    unit, meaning = FIELDS.get(fld, (None, fld))
    attrs = {"long_name": f"{meaning} ({name})"}
    if unit is not None:
        attrs["units"] = unit
    return attrs


def _check_names(sc: Spacecraft, names: Sequence[str]) -> None:
    doc = model_file.to_dict(sc)
    for name in names:
        _set(copy.deepcopy(doc), name, 0.0)


def _initial_state(sc: Spacecraft) -> np.ndarray:
    arrays = sc.arrays
    if sc.initial is None:
        return np.zeros(2 * arrays.n)
    phi, rate = sc.initial.relative()
    return np.r_[np.cumsum(phi), np.cumsum(rate) * arrays.omega]


def _equilibrium(sc: Spacecraft) -> np.ndarray:
    """Relative equilibrium angles: zero if the chain hangs on the local vertical."""
    from .dynamics import exact
    from .linear import equilibrium

    arrays = sc.arrays
    model = exact.PlanarModel.from_arrays(arrays)
    g = exact.gravity_torque_gradient(model, np.zeros(arrays.n))
    scale = 3.0 * arrays.omega**2 * (np.max(arrays.I33) + arrays.m.sum() * (
        np.abs(arrays.l).sum() + np.abs(arrays.c).sum()) ** 2)
    if np.max(np.abs(g)) <= 1e-12 * scale:
        return np.zeros(arrays.n)
    return equilibrium(sc)


def _base_model(doc: dict) -> Spacecraft:
    with warnings.catch_warnings():  # the caller has warned about the base model
        warnings.simplefilter("ignore", ChainsatWarning)
        return model_file.from_dict(copy.deepcopy(doc))


def _modes_in_3d(doc: dict) -> bool:
    """Whether a modal sweep of this model needs the three-dimensional linearization (trees,
    hinges other than revolute about t3, out-of-plane geometry); decided on the nominal model,
    so every chunk has the same modes."""
    return _base_model(doc).needs_3d


def _mode_count(doc: dict) -> int:
    """Modes of the model: one per body (planar), one per minimal coordinate (3-D)."""
    base = _base_model(doc)
    if not base.needs_3d:
        return base.n_bodies
    from .dynamics.coordinates import StateLayout

    return StateLayout.from_spacecraft(base).nv


def _spatial_modes(crafts: list[Spacecraft | None], status: list[str], n_modes: int
                   ) -> dict[str, np.ndarray]:
    """Modes of each sample from the three-dimensional linearization (its own equilibrium):
    omega^2 / Omega^2 (negative: divergent), growth per radian of orbit, the lowest eigenvalue
    of K and the verdict (``ModalResult.stability``: stable, neutral, gyroscopically stable,
    divergence, flutter)."""
    from .linear import linearize

    k = len(crafts)
    ev = np.full((k, n_modes), np.nan)
    growth = np.full((k, n_modes), np.nan)
    damped = np.full((k, n_modes), np.nan)
    zeta = np.full((k, n_modes), np.nan)
    kmin = np.full(k, np.nan)
    verdict = np.array([""] * k, dtype=object)
    for i, sc in enumerate(crafts):
        if sc is None or status[i] != "ok":
            continue
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ChainsatWarning)
                lin = linearize(sc, spatial=True, warn=False)
            res = lin.modes()
        except (ModelError, RuntimeError, ValueError, ArithmeticError,
                np.linalg.LinAlgError) as err:
            status[i] = f"modal analysis failed: {err}"
            continue
        if len(res.eigenvalues) != n_modes:
            status[i] = (f"modal analysis failed: {len(res.eigenvalues)} modes, the nominal "
                         f"model has {n_modes}")
            continue
        ev[i], growth[i] = res.eigenvalues, res.growth
        damped[i], zeta[i] = res.damped_cycles_per_orbit, res.damping_ratio
        kmin[i] = float(np.linalg.eigvalsh(0.5 * (lin.K + lin.K.T))[0])
        verdict[i] = res.stability
    return {"eigenvalue": ev, "growth_per_rad": growth, "damped_cycles_per_orbit": damped,
            "damping_ratio": zeta, "stiffness_min": kmin, "stability": verdict}


def _planar_modes(crafts: list[Spacecraft | None], status: list[str], n: int
                  ) -> dict[str, np.ndarray]:
    """Modes of each planar sample about its equilibrium, batched (:func:`chainsat.batch.
    quadratic_modes`): the full linear model with the hinge dampers C and the gyroscopic
    matrix G (nonzero at an equilibrium off the vertical), the numbers and verdict of
    ``chainsat.linearize(sample).modes()``."""
    from . import batch as batch_mod
    from .linear import equilibrium

    k = len(crafts)
    keys = ("eigenvalue", "damped_cycles_per_orbit", "damping_ratio", "growth_per_rad")
    out: dict[str, np.ndarray] = {key: np.full((k, n), np.nan) for key in keys}
    out["stiffness_min"] = np.full(k, np.nan)
    out["stability"] = np.array([""] * k, dtype=object)
    valid = [i for i, sc in enumerate(crafts) if sc is not None]
    if not valid:
        return out
    every = batch_mod.BatchArrays.stack([crafts[i].arrays for i in valid])
    # phi = 0 where the vertical is an equilibrium (as _equilibrium decides, for all samples
    # at once), else the equilibrium search of chainsat.linearize, sample by sample
    g = batch_mod.gravity_gradient(every)
    scale = 3.0 * every.omega**2 * (every.I33.max(axis=1) + every.m.sum(axis=1) * (
        np.abs(every.l).sum(axis=(1, 2)) + np.abs(every.c).sum(axis=(1, 2))) ** 2)
    vertical = np.abs(g).max(axis=1) <= 1e-12 * scale
    phis = np.zeros((len(valid), n))
    keep = []
    for j, i in enumerate(valid):
        if not vertical[j]:
            try:
                phis[j] = equilibrium(crafts[i])
            except (RuntimeError, ValueError, ArithmeticError, np.linalg.LinAlgError) as err:
                status[i] = f"no equilibrium: {err}"
                continue
        keep.append(j)
    good = [valid[j] for j in keep]
    phis = phis[keep]

    def store(rows: list[int], res: batch_mod.BatchModalResult) -> None:
        for key, values in zip(keys, (res.eigenvalues, res.damped_cycles_per_orbit,
                                      res.damping_ratio, res.growth), strict=True):
            out[key][rows] = values
        out["stiffness_min"][rows] = res.stiffness_min
        out["stability"][rows] = res.verdict

    if good:
        b = every.take(np.array(keep))
        try:
            store(good, batch_mod.quadratic_modes(b, phis))
        except np.linalg.LinAlgError:
            for j, i in enumerate(good):  # isolate the bad sample(s)
                try:
                    store([i], batch_mod.quadratic_modes(b.take(slice(j, j + 1)),
                                                         phis[j][None]))
                except np.linalg.LinAlgError as err:
                    status[i] = f"modal analysis failed: {err}"
    return out


def run_chunk(doc: dict, names: list[str], values: np.ndarray, options: Options
              ) -> dict[str, Any]:
    """Evaluate samples ``values`` (k, n_params) of the model document ``doc``.

    Returns per-sample arrays: ``status`` (``"ok"`` or the failure reason) and the analysis
    variables (NaN where the sample failed). Pure function of its arguments.
    """
    k = values.shape[0]
    n = len(doc["body"])
    status = ["ok"] * k
    crafts: list[Spacecraft | None] = []
    # the response analysis builds its own samples (cheaply, see chainsat.sweep_response)
    for i in range(k if set(options.analysis) - {"response"} else 0):
        try:
            d = copy.deepcopy(doc)
            for name, v in zip(names, values[i], strict=True):
                _set(d, name, float(v))
            with warnings.catch_warnings():  # the caller has warned about the base model
                warnings.simplefilter("ignore", ChainsatWarning)
                crafts.append(model_file.from_dict(d))
        except ModelError as err:
            status[i] = f"invalid model: {err}"
            crafts.append(None)
    out: dict[str, Any] = {}
    if "modes" in options.analysis and _modes_in_3d(doc):
        out.update(_spatial_modes(crafts, status, _mode_count(doc)))
    elif "modes" in options.analysis:
        out.update(_planar_modes(crafts, status, n))
    if "response" in options.analysis:
        from .sweep_response import response

        out.update(response(doc, names, values, options, status))
    if "floquet" in options.analysis:
        from .errors import SimulationError
        from .floquet import floquet
        from .simulation.spatial import Solver

        mmax = np.full(k, np.nan)
        kind = np.array([""] * k, dtype=object)
        solver = Solver(rtol=options.rtol, atol=options.atol)
        solved: dict[int, np.ndarray] = {}  # sample -> y0 of its periodic solution
        failed: list[int] = []
        for i, sc in enumerate(crafts):
            if sc is None or status[i] != "ok":
                continue
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", ChainsatWarning)
                    res = floquet(sc, solver, peaks=False)
            except (SimulationError, ModelError, ArithmeticError, ValueError,
                    np.linalg.LinAlgError) as err:
                status[i] = f"periodic solution not found: {err}"
                failed.append(i)
                continue
            solved[i] = res.y0
            mmax[i] = float(np.max(np.abs(res.multipliers)))
            kind[i] = _floquet_kind(res)
        # Shooting from the vertical misses periodic solutions far from it: continue from the
        # nearest solved samples of this chunk, then along e from the circular orbit.
        span = np.ptp(values, axis=0) if k else np.zeros(0)
        span = np.where(span > 0, span, 1.0)
        for i in failed:
            res = _floquet_continued(crafts[i], solver, values, i, solved, span)
            if res is None:
                continue
            status[i] = "ok"
            solved[i] = res.y0
            mmax[i] = float(np.max(np.abs(res.multipliers)))
            kind[i] = _floquet_kind(res)
        out["floquet_max_multiplier"] = mmax
        out["floquet_kind"] = kind
    out["status"] = np.array(status, dtype=object)
    return out


_SCHEDULER = re.compile(r"^(tcp|tls|ucx|ws|wss|inproc)://[^\s/:]+(:\d{1,5})?/?$")


def _floquet_kind(res) -> str:
    kinds = res.kinds()
    return ("stable" if res.stable else "parametric resonance" if "-1" in kinds
            else "divergence" if "+1" in kinds else "flutter")


#: steps of the continuation along the eccentricity from the circular orbit
ECCENTRICITY_STEPS = 8


def _floquet_continued(sc: Spacecraft, solver, values: np.ndarray, i: int,
                       solved: dict[int, np.ndarray], span: np.ndarray):
    """The periodic solution of sample ``i`` by continuation, or None if none is found.

    First from the periodic solutions of the nearest solved samples (distance in parameter
    space scaled by each parameter's spread), then along the eccentricity: e from 0 (the
    vertical, exactly periodic) to the sample's in :data:`ECCENTRICITY_STEPS` steps, each
    shooting started from the previous solution."""
    from dataclasses import replace

    from .errors import SimulationError
    from .floquet import floquet

    errors = (SimulationError, ModelError, ArithmeticError, ValueError, np.linalg.LinAlgError)
    near = sorted(solved, key=lambda j: float(np.sum(((values[j] - values[i]) / span) ** 2)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ChainsatWarning)
        for j in near[:2]:
            try:
                return floquet(sc, solver, peaks=False, guess=solved[j])
            except errors:
                pass
        e = sc.orbit.eccentricity
        if e <= 0.0:
            return None
        guess = None
        try:
            for ek in np.linspace(0.0, e, ECCENTRICITY_STEPS + 1)[1:]:
                step = replace(sc, orbit=replace(sc.orbit, eccentricity=float(ek)))
                res = floquet(step, solver, peaks=False, guess=guess)
                guess = res.y0
        except errors:
            return None
    return res


def check_scheduler(address: str) -> str:
    """A Dask scheduler address ``tcp://HOST:PORT`` (ModelError otherwise)."""
    if not isinstance(address, str) or not _SCHEDULER.match(address):
        raise ModelError("scheduler", address, "must be a Dask scheduler address such as "
                         "tcp://host:8786")
    return address


def _probe(address: str, timeout: float = 5.0) -> None:
    """Open and close a TCP connection to a ``tcp://`` scheduler: a refused or unreachable
    port fails here at once (OSError) instead of after Dask's 30 s connect timeout."""
    import socket

    m = re.match(r"^tcp://([^\s/:]+)(?::(\d{1,5}))?/?$", address)
    if m is None:  # other protocols: leave it to Dask
        return
    with socket.create_connection((m.group(1), int(m.group(2) or 8786)), timeout=timeout):
        pass


def _draw(vary: Mapping[str, Sequence], samples: int, seed: int) -> np.ndarray:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or not (
            0 <= seed <= 2**63 - 1):
        raise ModelError("seed", seed, "must be an integer from 0 to 2**63 - 1")
    rng = np.random.default_rng(seed)
    cols = []
    for name, spec in vary.items():
        if not isinstance(spec, Sequence) or isinstance(spec, str) or not spec:
            raise ModelError(f"vary[{name}]", spec, "must be (law, a, b) with law in "
                             + ", ".join(DISTRIBUTIONS))
        law, *args = spec
        if law not in DISTRIBUTIONS or len(args) != DISTRIBUTIONS[law]:
            raise ModelError(f"vary[{name}]", spec, "must be (law, a, b) with law in "
                             + ", ".join(DISTRIBUTIONS))
        try:
            a, b = (float(x) for x in args)
        except (TypeError, ValueError, OverflowError):
            raise ModelError(f"vary[{name}]", spec, "the law's parameters must be numbers"
                             ) from None
        if not (math.isfinite(a) and math.isfinite(b)):
            raise ModelError(f"vary[{name}]", spec, "the law's parameters must be finite")
        if law == "uniform" and not a < b:
            raise ModelError(f"vary[{name}]", spec, "uniform(lo, hi) needs lo < hi")
        if law in ("normal", "lognormal") and b < 0.0:
            raise ModelError(f"vary[{name}]", spec,
                             f"{law}({'mean, sd' if law == 'normal' else 'mu, sigma'}) needs "
                             "a spread >= 0")
        if law == "uniform":
            cols.append(rng.uniform(a, b, samples))
        elif law == "normal":
            cols.append(rng.normal(a, b, samples))
        else:
            cols.append(rng.lognormal(a, b, samples))
    return np.column_stack(cols) if cols else np.zeros((samples, 0))


def _ignore_sigint() -> None:
    """Worker initializer: Ctrl-C reaches the whole process group, but only the parent
    decides (it ends the workers and keeps what is done)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _end_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the workers now (their chunks are abandoned)."""
    processes = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    for proc in processes:
        proc.join(timeout=1.0)
        if proc.is_alive():
            proc.kill()


def _execute(tasks: list[tuple[int, np.ndarray]], doc: dict, names: list[str], options: Options,
             scheduler: str | None, workers: int | None, progress: bool, total: int
             ) -> tuple[dict[int, dict[str, Any]], bool]:
    """Run the chunks serially, on a local process pool or on a Dask cluster.

    Returns the results of the chunks done, by first sample, and whether Ctrl-C or SIGTERM
    (KeyboardInterrupt) stopped the run: then the workers are ended at once and the chunks
    not finished are missing.
    """
    from tqdm.auto import tqdm

    results: dict[int, dict[str, Any]] = {}
    bar = tqdm(total=total, unit="sample", disable=not progress, file=sys.stderr,
               desc="sweep")
    interrupted = False
    try:
        if scheduler is not None:
            dist = require("distributed", "cluster", "chainsat sweep --scheduler (Dask)")
            Client, dask_completed = dist.Client, dist.as_completed

            try:
                _probe(scheduler)
                client_cm = Client(scheduler, timeout="30s")
            except (OSError, TimeoutError) as err:
                raise ModelError("scheduler", scheduler, f"cannot connect ({err})") from None
            with client_cm as client:
                doc_f = client.scatter(doc, broadcast=True)
                futures = {client.submit(run_chunk, doc_f, names, vals, options,
                                         pure=False): (start, len(vals))
                           for start, vals in tasks}
                try:
                    for fut in dask_completed(futures):
                        start, size = futures[fut]
                        results[start] = fut.result()
                        bar.update(size)
                except KeyboardInterrupt:
                    interrupted = True
                    client.cancel(list(futures))
        elif (workers or os.cpu_count() or 1) <= 1 or len(tasks) <= 1:
            try:
                for start, vals in tasks:
                    results[start] = run_chunk(doc, names, vals, options)
                    bar.update(len(vals))
            except KeyboardInterrupt:
                interrupted = True
        else:
            nproc = min(workers or os.cpu_count() or 1, len(tasks))
            pool = ProcessPoolExecutor(nproc, mp_context=get_context("forkserver"),
                                       initializer=_ignore_sigint)
            try:
                futs = {pool.submit(run_chunk, doc, names, vals, options): (start, len(vals))
                        for start, vals in tasks}
                for fut in as_completed(futs):
                    start, size = futs[fut]
                    results[start] = fut.result()
                    bar.update(size)
            except KeyboardInterrupt:
                interrupted = True
                _end_pool(pool)
            except BaseException:
                _end_pool(pool)
                raise
            else:
                pool.shutdown(wait=True)
    finally:
        bar.close()
    return results, interrupted


def _execute_threads(tasks: list[tuple[int, np.ndarray]], doc: dict, names: list[str],
                     options: Options, workers: int | None, progress: bool, total: int
                     ) -> tuple[dict[int, dict[str, Any]], bool]:
    """Run the chunks in this process, each on ``workers`` numba threads (default all)."""
    import numba

    previous = numba.get_num_threads()
    if workers is not None:
        numba.set_num_threads(max(1, min(int(workers), numba.config.NUMBA_NUM_THREADS)))
    try:
        return _execute(tasks, doc, names, options, None, 1, progress, total)
    finally:
        numba.set_num_threads(previous)


#: Status of a sample an interruption left undone.
NOT_RUN = "not run (interrupted)"


def _not_run(template: dict[str, Any], size: int) -> dict[str, Any]:
    """Placeholder results of ``size`` samples shaped like ``template``'s: NaN numbers,
    empty strings, status :data:`NOT_RUN`."""
    out = {}
    for key, arr in template.items():
        arr = np.asarray(arr)
        shape = (size, *arr.shape[1:])
        if key == "status":
            out[key] = np.array([NOT_RUN] * size, dtype=object)
        elif arr.dtype.kind in "fc":
            out[key] = np.full(shape, np.nan, dtype=arr.dtype)
        elif arr.dtype.kind == "b":
            out[key] = np.zeros(shape, dtype=bool)
        elif arr.dtype.kind in "iu":
            out[key] = np.zeros(shape, dtype=arr.dtype)
        else:
            out[key] = np.full(shape, "", dtype=object)
    return out


def check_sample_count(orbits: float, samples_per_orbit: int) -> None:
    """Refuse a natural response whose output grid (``orbits * samples_per_orbit`` points, each
    sample's integration) would not fit in memory (the limit of one simulation)."""
    from .simulation.options import MAX_SAMPLES

    count = orbits * samples_per_orbit + 1.0
    if not count <= MAX_SAMPLES:
        raise ModelError("orbits * samples_per_orbit", f"{orbits:g} * {samples_per_orbit}",
                         f"{count:.3g} output samples per response; at most {MAX_SAMPLES:.0e}")


def sweep(
    sc: Spacecraft,
    *,
    grid: Mapping[str, Sequence[float]] | None = None,
    vary: Mapping[str, Sequence] | None = None,
    samples: int = 0,
    seed: int = 0,
    analysis: Analysis | Sequence[Analysis] = "modes",
    orbits: float = 5.0,
    samples_per_orbit: int = 100,
    rtol: float = 1e-9,
    atol: float = 1e-12,
    scheduler: str | None = None,
    workers: int | None = None,
    chunk: int | None = None,
    progress: bool = False,
):
    """Run a grid or a Monte Carlo set of samples of ``sc`` and collect one Dataset.

    Parameters
    ----------
    sc : Spacecraft
        The nominal model; every sample is a copy with some fields changed.
    grid : mapping name -> values, optional
        Full factorial grid; the Dataset has one dimension per name.
    vary : mapping name -> (law, a, b), optional
        Monte Carlo laws ("uniform" lo hi, "normal" mean sd, "lognormal" mu sigma of log);
        with ``samples`` draws from ``np.random.default_rng(seed)``, on a ``sample`` dimension.
        Give ``grid`` or ``vary``, not both.
    analysis : "modes", "response" or both
        See the module docstring.
    orbits, samples_per_orbit, rtol, atol : float
        Natural-response length (orbits), output density and tolerances.
    scheduler : str, optional
        Dask scheduler address (``tcp://host:8786``); default local processes.
    workers : int, optional
        Local processes (default: all cores; 1 runs in this process); for the response of a
        planar chain (with or without modes), numba threads in this process.
    chunk : int, optional
        Samples per task (default: a few tasks per worker).
    progress : bool
        Show a progress bar on stderr.

    Returns
    -------
    xarray.Dataset
        Parameter coordinates, the analysis variables, ``status`` per sample (``"ok"`` or the
        reason it failed) and attributes describing the run.
    """
    import xarray as xr

    kinds = (analysis,) if isinstance(analysis, str) else tuple(analysis)
    for a in kinds:
        if a not in ANALYSES:
            raise ModelError("analysis", a, f"must be one of {', '.join(ANALYSES)}")
    if bool(grid) == bool(vary):
        raise ModelError("sweep", None, "give exactly one of grid (a grid) or vary (Monte Carlo)")
    if not (orbits > 0 and math.isfinite(orbits)):
        raise ModelError("orbits", orbits, "must be > 0")
    for label, tol in (("rtol", rtol), ("atol", atol)):
        if not (isinstance(tol, int | float) and math.isfinite(tol) and 0.0 < tol < 1.0):
            raise ModelError(label, tol, "must be a number with 0 < value < 1")
    if isinstance(samples_per_orbit, bool) or not isinstance(
            samples_per_orbit, int | np.integer) or samples_per_orbit < 1:
        raise ModelError("samples_per_orbit", samples_per_orbit, "must be an integer >= 1")
    if workers is not None and (not isinstance(workers, int | np.integer) or workers < 1):
        raise ModelError("workers", workers, "must be an integer >= 1")
    if scheduler is not None:
        check_scheduler(scheduler)
    if "response" in kinds or "floquet" in kinds:
        check_sample_count(orbits, samples_per_orbit)
    if grid:
        names = list(grid)
        axes = [np.asarray(v, dtype=float).ravel() for v in grid.values()]
        for name, ax in zip(names, axes, strict=True):
            if ax.size == 0 or not np.all(np.isfinite(ax)):
                raise ModelError(f"grid[{name}]", list(ax), "must be a non-empty list of numbers")
        points = math.prod(ax.size for ax in axes)
        if points > MAX_SWEEP_SAMPLES:
            raise ModelError("grid", " x ".join(str(ax.size) for ax in axes),
                             f"{points} grid points; a sweep runs at most {MAX_SWEEP_SAMPLES} "
                             "(split it into several)")
        mesh = np.meshgrid(*axes, indexing="ij")
        values = np.column_stack([g.ravel() for g in mesh])
    else:
        if samples < 1:
            raise ModelError("samples", samples, "Monte Carlo needs samples >= 1")
        if samples > MAX_SWEEP_SAMPLES:
            raise ModelError("samples", samples, f"a sweep runs at most {MAX_SWEEP_SAMPLES} "
                             "samples (split it into several)")
        names = list(vary)
        values = _draw(vary, samples, seed)
    _check_names(sc, names)
    options = Options(kinds, float(orbits), int(samples_per_orbit), float(rtol), float(atol))
    doc = model_file.to_dict(sc)
    total = values.shape[0]
    nworkers = 1 if scheduler is None and workers == 1 else (workers or os.cpu_count() or 1)
    # a 3-D modal sample costs ~0.1 s (linearization by complex steps), a planar one ~1 ms
    per_task = 4 if "response" in kinds else 2 if _modes_in_3d(doc) else 64
    # chunks of a few seconds at most: an interruption keeps every chunk done
    size = chunk or max(1, min(per_task * 8, math.ceil(total / (4 * nworkers)), 4096))
    # Planar chains integrate as compiled ensembles, threads over the samples of a chunk
    # (chainsat.sweep_response): in this process, or in large chunks on a cluster. Other
    # models integrate one sample at a time: small chunks spread over processes.
    batched = ("response" in kinds and "floquet" not in kinds and sc.is_chain
               and not sc.needs_3d)
    if "floquet" in kinds and chunk is None:
        # a point costs milliseconds, more near the resonances where Newton fails: chunks of
        # about a second keep the last ones from running on one core while the others idle
        size = min(size, 128)
    if "response" in kinds and chunk is None:
        if not batched:
            size = max(1, min(size, 16))
        elif scheduler is None:
            size = min(2048, total)
        else:
            size = max(1, min(4096, math.ceil(total / (2 * nworkers))))
    tasks = [(s, values[s:s + size]) for s in range(0, total, size)]
    if batched and scheduler is None:
        results, interrupted = _execute_threads(tasks, doc, names, options, workers, progress,
                                                total)
    else:
        results, interrupted = _execute(tasks, doc, names, options, scheduler, workers,
                                        progress, total)
    if not results:  # interrupted before any chunk finished: nothing to keep
        raise KeyboardInterrupt
    template = next(iter(results.values()))
    for start, vals in tasks:  # chunks an interruption left undone: NaN, status says so
        if start not in results:
            results[start] = _not_run(template, len(vals))
    merged = {key: np.concatenate([results[s][key] for s, _ in tasks])
              for key in results[tasks[0][0]]}
    n = sc.n_bodies
    if grid:
        shape = tuple(len(ax) for ax in axes)
        dims: tuple[str, ...] = tuple(names)
        coords: dict[str, Any] = {name: (name, ax, parameter_attrs(name))
                                  for name, ax in zip(names, axes, strict=True)}
    else:
        shape = (total,)
        dims = ("sample",)
        coords = {"sample": ("sample", np.arange(total),
                             {"units": "1", "long_name": "Monte Carlo sample number"})}
        coords.update({name: ("sample", values[:, j], parameter_attrs(name))
                       for j, name in enumerate(names)})
    coords["mode"] = ("mode", np.arange(1, n + 1),
                      {"units": "1", "long_name": "mode number k, lowest frequency first"})
    coords["body"] = ("body", sc.body_names, {"long_name": "body B_p"})
    flag = {"flag_values": np.array([0, 1], dtype=np.int8)}
    data_vars: dict[str, Any] = {
        "status": (dims, merged["status"].reshape(shape).astype(str),
                   {"long_name": "ok, or why the sample failed"}),
    }
    data_vars["ok"] = (dims, (merged["status"] == "ok").reshape(shape),
                       {**flag, "flag_meanings": "failed ok",
                        "long_name": "the sample was evaluated"})
    if "modes" in kinds:
        n_modes = merged["eigenvalue"].shape[-1]  # 3-D: one per minimal coordinate
        coords["mode"] = ("mode", np.arange(1, n_modes + 1),
                          {"units": "1", "long_name": "mode number k, lowest frequency first"})
        ev = merged["eigenvalue"].reshape((*shape, n_modes))
        with np.errstate(invalid="ignore"):
            cyc = np.where(ev >= 0, np.sqrt(np.abs(ev)), np.nan)
        data_vars["eigenvalue"] = ((*dims, "mode"), ev,
                                   {"units": "1", "long_name": "omega_k^2 / Omega^2 of the "
                                    "undamped modes (negative: divergent)"})
        data_vars["cycles_per_orbit"] = ((*dims, "mode"), cyc,
                                         {"units": "1", "long_name": "natural frequency "
                                          "omega_k / Omega, cycles per orbit (NaN: divergent)"})
        data_vars["stiffness_min"] = (dims, merged["stiffness_min"].reshape(shape),
                                      {"units": "N m/rad",
                                       "long_name": "lowest eigenvalue of the stiffness K"})
        verdict = merged["stability"].reshape(shape).astype(str)
        data_vars["stable"] = (dims, verdict == "stable",
                               {**flag, "flag_meanings": "unstable stable",
                                "long_name": "stable: K positive definite and no mode grows"})
        data_vars["stability"] = (dims, verdict,
                                  {"long_name": "modal verdict: stable, neutral, "
                                   "gyroscopically stable, divergence or flutter (empty: "
                                   "failed)"})
        per_mode = {
            "damped_cycles_per_orbit": "damped frequency |Im lambda| / Omega of the full "
                                       "model with dampers and gyroscopic coupling, cycles "
                                       "per orbit (NaN: divergent)",
            "damping_ratio": "damping ratio zeta_k of the full model",
            "growth_per_rad": "growth per radian of orbit (> 0: grows): the real part of the "
                              "mode's leading root of the full model (0: neutral)",
        }
        for key, what in per_mode.items():
            data_vars[key] = ((*dims, "mode"), merged[key].reshape((*shape, n_modes)),
                              {"units": "1", "long_name": what})
        attrs_modes = "three-dimensional" if _modes_in_3d(doc) else "planar"
    if "response" in kinds:
        spatial = merged["peak_euler_deg"].reshape((*shape, n, 3))
        if sc.is_chain and not sc.needs_3d:
            for key, what in (("peak_abs_deg", "largest |phi_0p|, angle from the local "
                                               "vertical"),
                              ("peak_rel_deg", "largest |phi_p|, relative (hinge) angle")):
                data_vars[key] = ((*dims, "body"), merged[key].reshape((*shape, n)),
                                  {"units": "degree", "long_name": f"{what}, in degrees"})
        if not (sc.is_chain and not sc.needs_3d) or np.any(np.isfinite(spatial)):
            # three-dimensional samples: the largest Euler angles of simulate_spatial
            from .sweep_response import EULER

            for j, angle in enumerate(EULER):
                data_vars[f"peak_{angle}_deg"] = ((*dims, "body"), spatial[..., j], {
                    "units": "degree",
                    "long_name": f"largest |{angle}| of the body from the orbital frame "
                                 "(three-dimensional model), in degrees"})
    if "floquet" in kinds:
        mmax = merged["floquet_max_multiplier"].reshape(shape)
        data_vars["floquet_max_multiplier"] = (dims, mmax, {
            "units": "1", "long_name": "largest modulus of the Floquet multipliers of the "
                                       "one-orbit periodic solution"})
        with np.errstate(invalid="ignore", divide="ignore"):
            growth = np.log(mmax)
        data_vars["floquet_growth"] = (dims, growth, {
            "units": "1", "long_name": "log of the largest |Floquet multiplier|: growth per "
                                       "orbit (0 on the unit circle)"})
        data_vars["floquet_stable"] = (dims, mmax <= 1.0 + 1e-6, {
            **flag, "flag_meanings": "unstable stable",
            "long_name": "no Floquet multiplier outside the unit circle"})
        data_vars["floquet_kind"] = (dims, merged["floquet_kind"].reshape(shape).astype(str),
                                     {"long_name": "stable, parametric resonance, divergence "
                                                   "or flutter"})
    done = int(np.count_nonzero(merged["status"] != NOT_RUN))
    attrs = {"title": f"chainsat sweep of {sc.name}", "complete": int(not interrupted),
             "samples_done": done,
             "model": sc.name, "kind": "grid" if grid else "monte carlo",
             "analysis": ",".join(kinds), "parameters": ",".join(names), "seed": int(seed),
             "orbits": float(orbits), "samples_per_orbit": int(samples_per_orbit),
             "rtol": float(rtol), "atol": float(atol), "model_toml": model_file.dumps(sc)}
    if "modes" in kinds:
        attrs["modes"] = attrs_modes
    if vary:
        attrs["laws"] = "; ".join(f"{k}={v[0]}({', '.join(str(x) for x in v[1:])})"
                                  for k, v in vary.items())
    return xr.Dataset(data_vars, coords=coords, attrs=attrs)


def write_netcdf(ds, path: str | os.PathLike) -> str:
    """Write a sweep Dataset as NetCDF completely or not at all; returns the engine used.

    NetCDF-4 through h5netcdf when its h5py backend is importable, else NetCDF-3 (scipy); the
    shared writer of :mod:`chainsat.io.netcdf`.
    """
    from .io.netcdf import write as _write

    return _write(ds, path)


def _axis_label(ds, name: str) -> str:
    """``name (units)`` from the coordinate's CF attributes."""
    units = ds[name].attrs.get("units")
    return f"{name} ({'deg' if units == 'degree' else units})" if units else name


def _stability_map(ds, names: list[str], ax) -> None:
    """Lowest omega^2/Omega^2 over two parameters: a diverging map centred on zero."""
    from matplotlib import colors

    lam = ds["eigenvalue"].isel(mode=0).transpose(names[1], names[0])
    x, y, z = ds[names[0]].values, ds[names[1]].values, lam.values
    finite = z[np.isfinite(z)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (-1.0, 1.0)
    base = colors.LinearSegmentedColormap.from_list(
        "stability", ["#b2182b", "#f7f7f7", "#2166ac"])  # red unstable, blue stable
    if lo < 0.0 < hi:  # both sides: white at zero, each side spans its own range
        cmap, norm = base, colors.TwoSlopeNorm(vcenter=0.0, vmin=lo, vmax=hi)
    else:  # one side only: its half of the map over the data's range, so variation shows
        half = np.linspace(0.55, 1.0, 256) if lo >= 0.0 else np.linspace(0.0, 0.45, 256)
        cmap = colors.ListedColormap(base(half))
        norm = colors.Normalize(lo, hi if hi > lo else lo + abs(lo) * 1e-6 + 1e-12)
    cmap = cmap.with_extremes(bad="0.75")  # failed samples: grey
    mesh = ax.pcolormesh(x, y, z, shading="auto", cmap=cmap, norm=norm)
    ax.figure.colorbar(mesh, ax=ax, label=r"lowest $\omega_1^2/\Omega^2$ (< 0: divergent)")
    if lo < 0.0 < hi and min(z.shape) > 1:
        ax.contour(x, y, z, levels=[0.0], colors="k", linewidths=1.5)
    for label, k in (("stable", np.nanargmax(z) if finite.size else None),
                     ("unstable", np.nanargmin(z) if lo < 0.0 else None)):
        if k is None or (label == "stable" and hi <= 0.0):
            continue
        iy, ix = np.unravel_index(k, z.shape)
        ax.text(x[ix], y[iy], label, ha="center", va="center", fontweight="bold",
                color="k", bbox={"facecolor": "white", "alpha": 0.7, "lw": 0})
    stable = int(ds["stable"].sum())
    ax.set_title(f"{ds.attrs['model']}: stability map, {stable} of {z.size} stable "
                 "(black: boundary)", fontsize="medium")
    ax.set_xlabel(_axis_label(ds, names[0]))
    ax.set_ylabel(_axis_label(ds, names[1]))


#: histogram panels per row of a Monte Carlo figure
HIST_COLUMNS = 4


def plot(ds, ax=None):
    """Stability map (two grid parameters), a line (one) or histograms (Monte Carlo).

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`sweep` result.
    ax : matplotlib Axes, optional
        Draw there (maps and lines); by default a new figure.

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    The map colours the lowest omega^2/Omega^2 with a diverging map centred on zero (blue
    stable, red divergent, each side scaled to its own range), draws the zero contour and
    labels the two sides; if every sample is on one side, that side's half of the map spans
    the data's range. Histograms use numpy's ``auto`` bin rule (the larger of the
    Freedman-Diaconis and Sturges counts), so the bin count follows the sample count.
    """
    import matplotlib.pyplot as plt

    names = [p for p in ds.attrs["parameters"].split(",") if p]
    if ds.attrs["kind"] == "grid" and "floquet_growth" in ds and len(names) == 2:
        fig, ax = plt.subplots(figsize=(6.5, 4.8)) if ax is None else (ax.figure, ax)
        _floquet_map(ds, names, ax)
        return fig
    if ds.attrs["kind"] == "grid" and "eigenvalue" in ds and len(names) == 2:
        fig, ax = plt.subplots(figsize=(6.5, 4.8)) if ax is None else (ax.figure, ax)
        _stability_map(ds, names, ax)
        return fig
    labels = {"cycles_per_orbit": r"$\omega_k/\Omega$ (cycles/orbit)",
              "peak_abs_deg": r"max $|\phi_{0p}|$ (deg)",
              "peak_pitch_deg": "max |pitch| (deg)"}
    peak = "peak_abs_deg" if "peak_abs_deg" in ds else "peak_pitch_deg"  # planar or 3-D
    if ds.attrs["kind"] == "grid" and len(names) == 1:
        fig, ax = plt.subplots(figsize=(6, 4)) if ax is None else (ax.figure, ax)
        var = "cycles_per_orbit" if "cycles_per_orbit" in ds else peak
        dim = "mode" if var == "cycles_per_orbit" else "body"
        for label in ds[dim].values:
            ax.plot(ds[names[0]], ds[var].sel({dim: label}), marker=".",
                    label=f"mode {label}" if dim == "mode" else str(label))
        ax.set_xlabel(_axis_label(ds, names[0]))
        ax.set_ylabel(labels[var])
        ax.grid(True, lw=0.3)
        ax.legend(fontsize="small")
        return fig
    var = peak if peak in ds else "cycles_per_orbit"
    dim = "body" if var == peak else "mode"
    entries = list(ds[dim].values)
    flat = ds[var].stack(_s=[d for d in ds[var].dims if d != dim])
    from matplotlib.ticker import MaxNLocator

    # a grid of panels at most HIST_COLUMNS wide (a page, not one long row)
    cols = min(len(entries), HIST_COLUMNS)
    rows = -(-len(entries) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(2.6 * cols, 2.3 * rows + 0.8), squeeze=False,
                             layout="constrained")
    for j, label in enumerate(entries):
        vals = flat.sel({dim: label}).values
        vals = vals[np.isfinite(vals)]
        a = axes[j // cols, j % cols]
        if vals.size:
            a.hist(vals, bins=np.histogram_bin_edges(vals, bins="auto"))
        a.set_title(f"mode {label}" if dim == "mode" else str(label), fontsize="small")
        a.set_xlabel(labels[var], fontsize="small")  # every panel says its unit
        a.tick_params(labelsize="x-small")
        a.xaxis.set_major_locator(MaxNLocator(4))  # labels that do not run into each other
        a.ticklabel_format(axis="x", useOffset=False)  # values, not "+2.496e1" by the label
    for j in range(len(entries), rows * cols):
        axes[j // cols, j % cols].set_visible(False)
    for r in range(rows):
        axes[r, 0].set_ylabel("samples")
    ok = int(ds["ok"].sum())
    fig.suptitle(f"{ds.attrs['model']}: dispersion over {ok} of {int(ds['ok'].size)} samples")
    return fig


def _floquet_map(ds, names: list[str], ax) -> None:
    """Floquet stability chart: growth per orbit, stable samples white, samples without a
    periodic solution grey, the boundary drawn."""
    import matplotlib

    growth = ds["floquet_growth"].transpose(names[1], names[0]).values
    x, y = ds[names[0]].values, ds[names[1]].values
    shown = np.where(np.isnan(growth) | (growth > 1e-6), growth, 0.0)
    top = float(np.nanmax(shown)) if np.any(np.isfinite(shown)) else 1.0
    cmap = matplotlib.colormaps["Reds"].with_extremes(bad="0.6")
    mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(shown), cmap=cmap, vmin=0.0,
                         vmax=max(top, 1e-6), shading="nearest")
    ax.figure.colorbar(mesh, ax=ax, label="growth per orbit, ln max |multiplier|")
    stable = ds["floquet_stable"].transpose(names[1], names[0]).values.astype(float)
    if 0.0 < np.nanmean(stable) < 1.0:
        ax.contour(x, y, stable, levels=[0.5], colors="k", linewidths=0.8)
    ax.set_xlabel(_axis_label(ds, names[0]))
    ax.set_ylabel(_axis_label(ds, names[1]))
    ax.set_title(f"{ds.attrs['model']}: Floquet stability\n(white: stable; grey: no periodic "
                 "solution found)", fontsize=10)


# ``chainsat.sweep`` is this module (the package imports it only on first use) and, called,
# the function: ``chainsat.sweep(sc, vary=...)``; the helpers stay reachable as
# ``chainsat.sweep.plot`` / ``chainsat.sweep.write_netcdf``, on the function as well.
sweep.plot = plot  # type: ignore[attr-defined]
sweep.write_netcdf = write_netcdf  # type: ignore[attr-defined]


callable_module(__name__, sweep)

"""Ensembles: 10,000 Table 1 ten-orbit runs with dispersed initial states and mass properties.

Peers side by side in one process (``.venv/bin/python bench/ensemble.py``):

- the batched compiled kernel, :func:`chainsat.fast.ensemble.integrate_many`, on all cores;
- the same runs one by one through :func:`chainsat.simulate` (each sample built by the
  model-file reader, as a user's loop would) and through :func:`chainsat.fast.integrate`,
  timed on a subset and scaled to the whole set (the tables say so);
- the same Monte Carlo set as a sweep (:func:`chainsat.sweep`, analysis ``response``): in
  this process, and on a two-worker Dask ``LocalCluster`` (two processes, one thread each).

Same chain, method (DOP853), tolerances (rtol 1e-10, atol 1e-12 on angles and
1e-12 * Omega on rates, as ``chainsat.simulate``; the sweep applies atol to every state
component, as it always has) and 2001 output times for every run. Before a time is quoted the
final states (or the peaks) of the peer are compared with the batched kernel's. Medians over
repeats of wall and CPU time (CPU of this process, plus the Dask workers' own); the load
average is printed with the table, since the box is shared. Rewrites its table in
bench/README.md between the ensemble markers.
"""

from __future__ import annotations

import argparse
import copy
import os
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import common  # noqa: E402

import chainsat  # noqa: E402
from chainsat import fast  # noqa: E402
from chainsat.errors import ChainsatWarning  # noqa: E402
from chainsat.fast.ensemble import Ensemble, integrate_many  # noqa: E402
from chainsat.io import model_file  # noqa: E402
from chainsat.sweep import _draw, _set, sweep  # noqa: E402
from chainsat.sweep_response import build_samples  # noqa: E402

MARK_START = "<!-- bench-ensemble:start -->"
MARK_END = "<!-- bench-ensemble:end -->"
SAMPLES = int(os.environ.get("CHAINSAT_BENCH_SAMPLES", 10_000))  # fewer: a trial run
SUBSET = min(200, SAMPLES)
#: Dispersions: masses and moments about t3 of every outboard body 5 % (1 sigma), every
#: initial relative angle 2.5 +- 0.5 deg, every initial rate 0 +- 0.01 per radian of orbit.
VARY: dict[str, tuple[str, float, float]] = {}
for _k, (_m, _i33) in enumerate([(30.0, 1200.0), (30.0, 1400.0), (30.0, 2400.0),
                                 (30.0, 2400.0)], start=1):
    VARY[f"B{_k}.mass_kg"] = ("normal", _m, 0.05 * _m)
    VARY[f"B{_k}.inertia_kg_m2[2]"] = ("normal", _i33, 0.05 * _i33)
for _k in range(5):
    VARY[f"initial.phi_deg[{_k}]"] = ("normal", 2.5, 0.5)
    VARY[f"initial.dphi_dtheta[{_k}]"] = ("normal", 0.0, 0.01)


def fmt_t(s: float) -> str:
    return f"{s:.2f} s" if s >= 1.0 else f"{s * 1e3:.1f} ms"


def timed(fn, repeat: int, cpu_extra=None):
    """Median wall and CPU time over ``repeat`` calls, and the last result."""
    walls, cpus, result = [], [], None
    for _ in range(repeat):
        extra0 = cpu_extra() if cpu_extra else 0.0
        c0, w0 = time.process_time(), time.perf_counter()
        result = fn()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0 + ((cpu_extra() - extra0) if cpu_extra else 0.0))
    return statistics.median(walls), statistics.median(cpus), result


def run(quick: bool) -> str:
    import numba

    reps = 1 if quick else 3
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ChainsatWarning)
        sc = chainsat.load(common.TABLE1)
    doc = model_file.to_dict(sc)
    names = list(VARY)
    values = _draw(VARY, SAMPLES, 2026)
    n = sc.n_bodies
    omega = sc.orbit.rate
    nt = int(common.ORBITS * common.SAMPLES_PER_ORBIT) + 1
    t_eval = np.linspace(0.0, common.ORBITS * sc.orbit.period, nt)
    atol = np.r_[np.full(n, common.ATOL), np.full(n, common.ATOL * omega)]  # as simulate

    # warm every compiled path once (the disk cache holds them; first calls only load)
    built = build_samples(doc, names, values[:8])
    integrate_many(Ensemble(built.props, built.omega, built.y0()), t_eval, common.RTOL, atol)
    load = os.getloadavg()

    w_build, c_build, built = timed(lambda: build_samples(doc, names, values), reps)
    assert all(s == "ok" for s in built.status) and built.fast == SAMPLES - 1
    ens = Ensemble(built.props, built.omega, built.y0())
    w_ens, c_ens, res = timed(lambda: integrate_many(ens, t_eval, common.RTOL, atol), reps)
    assert np.all(res.status == 0)

    # what the second thread brings now (on a shared box, possibly nothing)
    part = ens.take(slice(0, 1000))
    w_one = timed(lambda: integrate_many(part, t_eval, common.RTOL, atol, threads=1), reps)[0]
    w_two = timed(lambda: integrate_many(part, t_eval, common.RTOL, atol, threads=2), reps)[0]

    # one by one: each sample built by the reader and run through chainsat.simulate
    def reader(i):
        d = copy.deepcopy(doc)
        for name, v in zip(names, values[i], strict=True):
            _set(d, name, float(v))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ChainsatWarning)
            return model_file.from_dict(d)

    subset = np.linspace(0, SAMPLES - 1, SUBSET).astype(int)

    def one_by_one_simulate():
        times = chainsat.OutputTimes(common.ORBITS, common.SAMPLES_PER_ORBIT)
        solver = chainsat.Solver(rtol=common.RTOL, atol=common.ATOL)
        return [chainsat.simulate(reader(i), times, solver=solver, progress=False)
                for i in subset]

    w_sim, c_sim, sims = timed(one_by_one_simulate, reps)
    dev_sim = 0.0
    for r, i in zip(sims, subset, strict=True):
        y = np.r_[r.phi_abs[-1], r.dphi_abs[-1]]
        dev_sim = max(dev_sim, common_dev(y, res.y_end[i], n, omega))

    def one_by_one_fast():
        return [fast.integrate(_chain(ens, i), ens.y0[i], t_eval, common.RTOL, atol)[0][-1]
                for i in subset]

    w_fast, c_fast, finals = timed(one_by_one_fast, reps)
    dev_fast = max(common_dev(y, res.y_end[i], n, omega)
                   for y, i in zip(finals, subset, strict=True))

    # the same set as a sweep, in this process and on a two-worker Dask cluster
    kwargs = {"vary": VARY, "samples": SAMPLES, "seed": 2026, "analysis": "response",
              "orbits": common.ORBITS, "samples_per_orbit": common.SAMPLES_PER_ORBIT,
              "rtol": common.RTOL, "atol": common.ATOL}
    w_sw, c_sw, ds = timed(lambda: sweep(sc, **kwargs), reps)
    ref = integrate_many(ens, t_eval, common.RTOL, common.ATOL)  # the sweep's atol
    dev_sw = float(np.max(np.abs(ds["peak_abs_deg"].values - np.degrees(ref.peak_abs))))
    dask_row = dask_sweep(sc, kwargs, reps, ds)

    scale = SAMPLES / SUBSET
    def ratios(w: float, c: float) -> str:
        return f"{w / w_ens:.1f}x / {c / c_ens:.1f}x"

    rows = [
        [f"chainsat.fast.ensemble.integrate_many ({numba.get_num_threads()} threads, one "
         "compiled call per block)", fmt_t(w_ens), fmt_t(c_ens), "1 / 1", "reference"],
        [f"one by one through chainsat.simulate, each sample built by the model-file reader "
         f"(timed on {SUBSET}, scaled x{scale:.0f})", fmt_t(w_sim * scale),
         fmt_t(c_sim * scale), ratios(w_sim * scale, c_sim * scale), f"{dev_sim:.1e}"],
        [f"one by one through chainsat.fast.integrate (timed on {SUBSET}, scaled "
         f"x{scale:.0f})", fmt_t(w_fast * scale), fmt_t(c_fast * scale),
         ratios(w_fast * scale, c_fast * scale), f"{dev_fast:.1e}"],
        ["chainsat.sweep(analysis=\"response\") in this process (sample building, ensemble, "
         "Dataset; atol on every state)", fmt_t(w_sw), fmt_t(c_sw), ratios(w_sw, c_sw),
         f"peaks {dev_sw:.1e} deg"],
        dask_row(ratios),
    ]
    head = [f"{SAMPLES:,} Table 1 runs, 10 orbits, 2001 outputs each, DOP853 rtol 1e-10",
            "median wall time", "CPU time", "wall / CPU vs integrate_many",
            "final-state deviation (rad)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join([
        f"Machine: {os.cpu_count()} cores; numba {numba.__version__} "
        f"({numba.threading_layer()} threads); load average {load[0]:.1f} (1 min), "
        f"{load[1]:.1f} (5 min) before the runs, {os.getloadavg()[0]:.1f} after "
        "(the box is shared: wall times count the time other processes hold the cores). "
        f"Medians of {reps}.", "",
        "\n".join(lines), "",
        f"Building the {SAMPLES} samples ({len(VARY)} dispersed fields, checked against the "
        f"model-file reader's rules) took {fmt_t(w_build)} wall, {fmt_t(c_build)} CPU; the "
        "integrate_many row excludes it, the sweep rows include it. integrate_many on the "
        f"first 1,000 runs: {fmt_t(w_one)} wall on one thread, {fmt_t(w_two)} on two "
        f"({w_one / w_two:.2f}x).",
    ])


def common_dev(y, ref, n, omega) -> float:
    """Final absolute angles (rad) and rates (per radian of orbit): largest difference."""
    return max(float(np.max(np.abs(y[:n] - ref[:n]))),
               float(np.max(np.abs(y[n:] - ref[n:]))) / omega)


def _chain(ens, i):
    from chainsat.sweep_response import _chain as chain

    return chain(ens, i)


def dask_sweep(sc, kwargs, reps, ds_local):
    try:
        import distributed
    except ImportError as err:
        reason = f"not run: {err}"
        return lambda _r: ["chainsat.sweep on a two-worker Dask LocalCluster", reason, "-",
                           "-", "-"]
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        def workers_cpu() -> float:
            return float(sum(client.run(time.process_time).values()))

        # warm the workers (import, disk-cache load) outside the timing
        sweep(sc, **{**kwargs, "samples": 16}, scheduler=cluster.scheduler_address)
        w, c, ds = timed(lambda: sweep(sc, **kwargs, scheduler=cluster.scheduler_address),
                         reps, cpu_extra=workers_cpu)
    same = bool(np.array_equal(ds["peak_abs_deg"].values, ds_local["peak_abs_deg"].values))
    return lambda ratios: [
        "chainsat.sweep(analysis=\"response\") on a two-worker Dask LocalCluster (2 "
        "processes x 1 thread; cluster start excluded)", fmt_t(w), fmt_t(c),
        ratios(w, c), "peaks identical to the sweep in this process" if same else
        "NOT QUOTED: peaks differ from the sweep in this process"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="one repeat")
    ap.add_argument("--no-write", action="store_true", help="do not update bench/README.md")
    args = ap.parse_args()
    report = run(args.quick)
    print(report)
    if not args.no_write:
        import run as bench_run

        readme = HERE / "README.md"
        readme.write_text(bench_run.write_section(readme.read_text(), MARK_START, MARK_END,
                                                  report))
    return 0


if __name__ == "__main__":
    sys.exit(main())

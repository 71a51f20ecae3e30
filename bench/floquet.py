"""Floquet rows of the benchmark: periodic solutions and multipliers on eccentric orbits.

1. Table 1 at e = 0.1 (``chainsat.floquet``): the batched route (every perturbed flow of a
   Newton iteration in one call of the compiled DOP853 loop, the true anomaly as a state)
   against the central differences of separate flows, stepped by SciPy's DOP853 over the
   compiled right-hand side (the route before the compiled eccentric loop) and by the compiled
   loop one flow at a time. Same tolerances (rtol 1e-11, atol 1e-13); the multipliers of every
   route are matched with the batched ones before a time is quoted.
2. Stability charts (``chainsat.sweep(..., analysis="floquet")``) on a two-worker Dask
   LocalCluster: the single-body pitch chart (eccentricity x I22) and a Table 1 chart. CPU is
   summed over the workers (``Client.run(time.process_time)`` before and after).

Times are CPU-time medians of this process unless said otherwise. Run alone with
``python bench/run.py --floquet-only``.
"""

from __future__ import annotations

import dataclasses
import statistics
import time
import warnings

import numpy as np

import chainsat
from chainsat.examples import path as example_path
from chainsat.floquet import floquet
from chainsat.simulation.spatial import Solver

#: multipliers of a route must match the batched ones to this before its time is quoted
AGREE = 1e-6
SOLVER = {"rtol": 1e-11, "atol": 1e-13}


def _fmt_t(s: float) -> str:
    if s >= 1.0:
        return f"{s:.2f} s"
    return f"{s * 1e3:.1f} ms"


def _table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def table1_eccentric(e: float = 0.1) -> chainsat.Spacecraft:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", chainsat.ChainsatWarning)
        sc = chainsat.load(example_path("table1"))
        return dataclasses.replace(sc, orbit=dataclasses.replace(sc.orbit, eccentricity=e))


def median_cpu(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        c0 = time.process_time()
        fn()
        times.append(time.process_time() - c0)
    return statistics.median(times)


def _match(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance from a multiplier of ``b`` to the nearest one of ``a``."""
    return float(max(np.min(np.abs(a - mu)) for mu in b))


def bench_table1(quick: bool) -> str:
    sc = table1_eccentric()
    reps = 3 if quick else 7
    ref = floquet(sc, Solver(**SOLVER))  # warm: compiled code loaded, first call done
    routes = [("chainsat.floquet, batched perturbed flows in the compiled loop (warm)",
               lambda: floquet(sc, Solver(**SOLVER)), reps),
              ("central differences, one flow per column, SciPy DOP853 stepping over the "
               "compiled rhs", lambda: floquet(sc, Solver(**SOLVER, backend="scipy"),
                                               monodromy="differences"), max(1, reps // 3)),
              ("central differences, one flow per column, compiled loop",
               lambda: floquet(sc, Solver(**SOLVER), monodromy="differences"), reps)]
    rows = []
    base = None
    for name, fn, r in routes:
        res = fn()
        dev = _match(ref.multipliers, res.multipliers)
        if dev > AGREE:
            rows.append([name, f"NOT QUOTED: multipliers differ by {dev:.1e}", "-", "-", "-"])
            continue
        t = median_cpu(fn, r)
        base = base or t
        rows.append([name, _fmt_t(t), f"{t / base:.1f}x", f"{dev:.1e}",
                     f"{res.iterations}"])
    head = ["route (Table 1, e = 0.1, 14 multipliers, rtol 1e-11)", "median CPU",
            "time / batched", "multiplier deviation from batched", "Newton iterations"]
    verdict = ref.verdict()
    return (_table(head, rows) + f"\n\nTable 1 at e = 0.1: {verdict}; residual "
            f"{ref.residual:.1e}, peak pitch {ref.peak_deg[:, 0].max():.2f} deg.")


def _chart(client, sc, grid: dict) -> tuple[float, float, object]:
    from chainsat.sweep import sweep

    cpu0 = sum(client.run(time.process_time).values())
    t0 = time.perf_counter()
    ds = sweep(sc, grid=grid, analysis="floquet", scheduler=client.scheduler.address)
    wall = time.perf_counter() - t0
    cpu = sum(client.run(time.process_time).values()) - cpu0
    return wall, cpu, ds


def bench_charts(quick: bool) -> str:
    import distributed

    single = chainsat.load(example_path("eccentric_resonance"))
    nb = 30 if quick else 100
    nt = 6 if quick else 20
    charts = [(f"single body (eccentric_resonance), {nb} x {nb}: orbit.eccentricity 0..0.3 x "
               "B0.inertia_kg_m2[1] 60..180", single,
               {"orbit.eccentricity": np.linspace(0.0, 0.3, nb),
                "B0.inertia_kg_m2[1]": np.linspace(60.0, 180.0, nb)}),
              (f"Table 1, {nt} x {nt}: orbit.eccentricity 0..0.2 x B4.mass_kg 10..60",
               table1_eccentric(0.0),
               {"orbit.eccentricity": np.linspace(0.0, 0.2, nt),
                "B4.mass_kg": np.linspace(10.0, 60.0, nt)})]
    rows = []
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        # warm the workers (imports, compiled code from the disk cache)
        _chart(client, single, {"orbit.eccentricity": [0.1], "B0.inertia_kg_m2[1]": [80.0]})
        _chart(client, table1_eccentric(0.0), {"orbit.eccentricity": [0.1],
                                                "B4.mass_kg": [30.0]})
        for name, sc, grid in charts:
            wall, cpu, ds = _chart(client, sc, grid)
            total = ds["status"].size
            ok = ds["ok"].values
            stable = int(np.sum(ds["floquet_stable"].values & ok))
            rows.append([name, str(total), _fmt_t(wall), _fmt_t(cpu),
                         f"{cpu / total * 1e3:.1f} ms",
                         f"{stable} / {int(ok.sum()) - stable} / {total - int(ok.sum())}"])
    head = ["chart (sweep --analysis floquet, two Dask worker processes)", "points",
            "wall", "CPU (both workers)", "CPU per point", "stable / unstable / no periodic "
            "solution found"]
    return _table(head, rows)


def run(quick: bool) -> list[tuple[str, str]]:
    """The Floquet sections as (title, markdown) pairs."""
    out = []
    for title, fn in (("Floquet analysis: Table 1 on an orbit of e = 0.1",
                       lambda: bench_table1(quick)),
                      ("Floquet stability charts", lambda: bench_charts(quick))):
        t0 = time.perf_counter()
        text = fn()
        out.append((title, text))
        print(f"### {title} ({time.perf_counter() - t0:.0f} s)\n\n{text}\n", flush=True)
    return out


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    run(ap.parse_args().quick)

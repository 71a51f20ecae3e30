"""Planar modal sweeps: the batched full linear model against per-sample linearize().modes().

Side by side in one process, CPU-time medians (``time.process_time``) over ``--repeat`` rounds:

1. The kernel on 10,000 Table 1 chains (masses and moments about t3 of B1..B4 dispersed by
   5 %, each hinge damper uniform on 0..2 N m s/rad, or none):
   ``chainsat.batch.modes`` (K x = w^2 M x only, the sweep's route before it solved the full
   model), ``chainsat.batch.quadratic_modes`` (M x'' + (C + G) x' + K x = 0) with and
   without dampers, and the loop of ``chainsat.linearize(sc).modes()`` over Spacecraft
   objects (timed on ``--loop`` of them, scaled). Every number of the batched result is
   compared with the loop's before a time is quoted.
2. The whole ``chainsat.sweep(table1, vary=..., analysis="modes", workers=1)`` over the same
   dispersions (every sample built through the model-file reader, its equilibrium checked):
   as it runs now, and with its planar modal step swapped for the symmetric route alone.

Run: ``.venv/bin/python bench/modal_sweep.py`` (``--quick``: 2,000 chains, 3 rounds).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import platform
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import chainsat
from chainsat import batch
from chainsat.examples import path as example_path

# the module (chainsat.sweep, the attribute, is the function)
sweep_mod = importlib.import_module("chainsat.sweep")


def cpu_median(fn, repeat: int) -> tuple[float, object]:
    """Median CPU time of one call over ``repeat`` rounds (s), and the last result."""
    times, result = [], None
    for _ in range(repeat):
        t0 = time.process_time()
        result = fn()
        times.append(time.process_time() - t0)
    return statistics.median(times), result


def fmt(s: float) -> str:
    return f"{s:.2f} s" if s >= 1.0 else f"{s * 1e3:.1f} ms"


def table1() -> chainsat.Spacecraft:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", chainsat.ChainsatWarning)
        return chainsat.load(example_path("table1")).with_initial(None)


def draws(size: int, seed: int = 1) -> dict[str, np.ndarray]:
    """The dispersed fields: masses and I33 of B1..B4 (x 1 +- 5 %), the four dampers."""
    rng = np.random.default_rng(seed)
    return {"mass": rng.normal(1.0, 0.05, (size, 4)), "i33": rng.normal(1.0, 0.05, (size, 4)),
            "damper": rng.uniform(0.0, 2.0, (size, 4))}


def batch_of(sc: chainsat.Spacecraft, x: dict[str, np.ndarray], damped: bool
             ) -> batch.BatchArrays:
    b = batch.BatchArrays.repeat(sc.arrays, x["mass"].shape[0])
    b.m[:, 1:] *= x["mass"]
    b.I33[:, 1:] *= x["i33"]
    if damped:
        b.d[:, 1:] = x["damper"]
    return b


def spacecraft_of(sc: chainsat.Spacecraft, x: dict[str, np.ndarray], i: int, damped: bool
                  ) -> chainsat.Spacecraft:
    bodies = list(sc.bodies)
    for j in range(1, 5):
        b = bodies[j]
        inertia = np.array(b.inertia)
        inertia[2, 2] *= x["i33"][i, j - 1]
        bodies[j] = dataclasses.replace(b, mass=b.mass * x["mass"][i, j - 1],
                                        inertia=tuple(map(tuple, inertia)))
    hinges = tuple(dataclasses.replace(h, damping=float(x["damper"][i, j]) if damped else 0.0)
                   for j, h in enumerate(sc.hinges))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", chainsat.ChainsatWarning)
        return dataclasses.replace(sc, bodies=tuple(bodies), hinges=hinges)


def loop(crafts: list[chainsat.Spacecraft]) -> list:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", chainsat.ChainsatWarning)
        return [chainsat.linearize(sc, warn=False).modes() for sc in crafts]


def deviation(got: batch.BatchModalResult, refs: list) -> float:
    """Largest difference over every number (NaN patterns and verdicts must be equal)."""
    worst = 0.0
    for i, r in enumerate(refs):
        if got.verdict[i] != r.stability or list(got.kinds[i]) != list(r.kinds):
            return float("inf")
        for a, b in ((got.eigenvalues[i], r.eigenvalues),
                     (got.damped_cycles_per_orbit[i], r.damped_cycles_per_orbit),
                     (got.damping_ratio[i], r.damping_ratio), (got.growth[i], r.growth)):
            if not np.array_equal(np.isnan(a), np.isnan(b)):
                return float("inf")
            worst = max(worst, float(np.nanmax(np.abs(a - b), initial=0.0)))
    return worst


def symmetric_route(crafts, status, n):
    """The sweep's planar modal step as it was: K x = w^2 M x, the verdict K > 0."""
    out = {key: np.full((len(crafts), n), np.nan)
           for key in ("eigenvalue", "damped_cycles_per_orbit", "damping_ratio",
                       "growth_per_rad")}
    good = [i for i, sc in enumerate(crafts) if sc is not None]
    phis = [sweep_mod._equilibrium(crafts[i]) for i in good]
    res = batch.modes(batch.BatchArrays.stack([crafts[i].arrays for i in good]),
                      np.array(phis), stiffness=True)
    out["eigenvalue"][good] = res.eigenvalues
    out["stiffness_min"] = np.full(len(crafts), np.nan)
    out["stiffness_min"][good] = res.stiffness_min
    out["stability"] = np.array(["" if np.isnan(x) else "stable" if x > 0 else "divergence"
                                 for x in out["stiffness_min"]], dtype=object)
    return out


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--samples", type=int, default=10_000)
    p.add_argument("--loop", type=int, default=500)
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args(argv)
    size, repeat = (2000, 3) if args.quick else (args.samples, args.repeat)
    k = min(args.loop, size)
    sc = table1()
    x = draws(size)
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; Python "
          f"{platform.python_version()}, numpy {np.__version__}; load average "
          f"{open('/proc/loadavg').read().split()[0]}; CPU-time medians of {repeat} rounds\n")
    rows = []
    for damped in (False, True):
        b = batch_of(sc, x, damped)
        crafts = [spacecraft_of(sc, x, i, damped) for i in range(k)]
        stacked = batch.BatchArrays.stack([c.arrays for c in crafts])
        for f in ("m", "I33", "d"):  # the loop analyses the batch's chains
            np.testing.assert_array_equal(getattr(stacked, f), getattr(b, f)[:k])
        t_sym, _ = cpu_median(lambda b=b: batch.modes(b, stiffness=True), repeat)
        t_full, got = cpu_median(lambda b=b: batch.quadratic_modes(b), repeat)
        t_loop, refs = cpu_median(lambda crafts=crafts: loop(crafts), max(1, repeat // 2))
        t_loop *= size / k
        dev = deviation(got, refs)
        what = "dampers 0..2 N m s/rad" if damped else "no dampers"
        lost = np.isnan(got.damped_cycles_per_orbit) & (got.eigenvalues > 0)
        print(f"{what}: {int(lost.sum())} of {lost.size} modes with positive stiffness have "
              "no damped frequency")
        rows.append(f"| {what} | {fmt(t_sym)} | {fmt(t_full)} | {fmt(t_loop)} "
                    f"| {t_loop / t_full:.0f}x | {dev:.1e} |")
    print(f"| {size} Table 1 chains | batch.modes (K, M only) | batch.quadratic_modes "
          f"(M, C, G, K) | loop of linearize().modes() (timed on {k}, scaled) "
          "| loop / quadratic_modes | largest difference |")
    print("|---|---|---|---|---|---|")
    print("\n".join(rows))

    vary = {f"B{j}.mass_kg": ("normal", sc.bodies[j].mass, 0.05 * sc.bodies[j].mass)
            for j in range(1, 5)}
    vary.update({f"B{j}.inertia_kg_m2[2]": ("normal", sc.bodies[j].inertia[2][2],
                                             0.05 * sc.bodies[j].inertia[2][2])
                 for j in range(1, 5)})
    print(f"\n| chainsat.sweep, {size} samples, workers=1 | full model (now) "
          "| symmetric route only (before) | ratio |")
    print("|---|---|---|---|")
    now = sweep_mod._planar_modes
    for damped in (False, True):
        v = dict(vary)
        if damped:
            v.update({f"hinge[{j}].damping_N_m_s_per_rad": ("uniform", 0.0, 2.0)
                      for j in range(4)})

        def run(v=v):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", chainsat.ChainsatWarning)
                return sweep_mod.sweep(sc, vary=v, samples=size, seed=2, workers=1)

        # alternate the two routes round by round, so drifts of the box's load hit both
        t_now, t_before = [], []
        for _ in range(repeat):
            t, ds = cpu_median(run, 1)
            t_now.append(t)
            sweep_mod._planar_modes = symmetric_route
            try:
                t, old = cpu_median(run, 1)
            finally:
                sweep_mod._planar_modes = now
            t_before.append(t)
        t_now, t_before = statistics.median(t_now), statistics.median(t_before)
        np.testing.assert_allclose(ds["eigenvalue"], old["eigenvalue"], rtol=1e-12)
        what = "dampers 0..2 N m s/rad" if damped else "no dampers"
        print(f"| {len(v)} fields, {what} | {fmt(t_now)} | {fmt(t_before)} "
              f"| {t_now / t_before:.2f} |")


if __name__ == "__main__":
    main()

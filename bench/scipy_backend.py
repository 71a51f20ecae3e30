"""The SciPy-stepped three-dimensional run of ``bench/spatial.py`` alone: the five-body
spherical chain, 10 orbits, ``simulate_spatial(..., Solver(backend="scipy"))``, median CPU
time of warm runs (the row "chainsat simulate_spatial, backend='scipy'" of bench/README.md),
without the peers.

    python bench/scipy_backend.py
"""

from __future__ import annotations

import common
import spatial_problem as sp
from spatial import median_cpu

from chainsat.simulation.spatial import OutputTimes, Solver, simulate_spatial


def main() -> None:
    sc = sp.table1_spherical()
    y0 = sp.table1_initial(sc)
    times = OutputTimes(common.ORBITS, common.SAMPLES_PER_ORBIT)
    solver = Solver(rtol=common.RTOL, atol=common.ATOL, backend="scipy")

    def run():
        return simulate_spatial(sc, times, solver, y0=y0, progress=False)

    assert run().status == "complete"
    cpu, wall = median_cpu(run, 5)
    print(f"simulate_spatial, backend='scipy', five-body spherical chain, {common.ORBITS} "
          f"orbits: {cpu * 1e3:.1f} ms CPU ({wall * 1e3:.1f} ms wall), median of 5")


if __name__ == "__main__":
    main()

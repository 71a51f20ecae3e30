"""One orbit of a long planar boom: the whole process's CPU time and peak memory.

The boom of ``examples/long_boom.py`` (``boom(n, stiffness)``: a hub and n - 1 segments, the
tip hinge turned 1 degree), ``chainsat.simulate(sc, OutputTimes(1, 20))`` (exact model,
compiled backend, the Jacobi integral and accelerations along the samples included). Run it
under ``/usr/bin/time -v`` for the peak resident memory:

    /usr/bin/time -v python bench/planar_long_run.py 10000
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))

from long_boom import boom

import chainsat
from chainsat.simulation import OutputTimes


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 10_000
    stiffness = float(sys.argv[2]) if len(sys.argv) > 2 else 50.0
    sc = boom(n, stiffness)
    start = time.process_time()
    res = chainsat.simulate(sc, OutputTimes(1, 20), progress=False)
    cpu = time.process_time() - start
    assert res.status == "complete", res.message
    print(f"{n} bodies, one orbit: simulate {cpu:.2f} s CPU, {res.settings['backend']} "
          f"backend, Jacobi drift {abs(res.jacobi()[-1] - res.jacobi()[0]):.3g} J")


if __name__ == "__main__":
    main()

"""Scaling table: CPU time and peak memory against the number of bodies, with log-log slopes.

Four analyses of a uniform chain (ten-kilogram rods 1 m long, hinges with a weak spring, the
last hinge turned 1 degree), each size run in its own process under ``/usr/bin/time -v``:
the analysis's own CPU time (measured inside the process), the whole process's (user +
system time, Python's imports and the loading of the cached kernels included) and its peak
memory (maximum resident set). The slopes are the analysis's:

- ``planar-modes``: the lowest 20 modes of the planar chain (``chainsat.fast.lowest_modes``,
  the sparse banded eigenproblem of ``chainsat modes`` for long chains);
- ``planar-simulate``: ``chainsat.simulate``, one orbit, 20 samples (compiled backend, the
  Jacobi integral and the accelerations along the samples included);
- ``spherical-modes``: ``chainsat.linearize(sc).modes()`` of the chain with spherical hinges;
- ``spherical-simulate``: the same chain, ``chainsat.simulate``, one orbit, 20 samples.

    python bench/scaling.py [--sizes 10,100,1000,10000] [--cases ...] [--timeout 300]

A size whose run exceeds ``--timeout`` (wall seconds) ends that case's rows there. The slope
between two sizes is log(ratio of the costs) / log(ratio of the sizes): 1 is linear, 2
quadratic. Run it on a quiet machine; every figure it prints is its own measurement.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import signal
import subprocess
import sys
import warnings

CASES = ("planar-modes", "planar-simulate", "spherical-modes", "spherical-simulate")


def chain(n: int, spherical: bool):
    """n ten-kilogram rods in a row, 1 m long, mass centres at their middles."""
    from chainsat.model import Body, Hinge, Orbit, Spacecraft

    bodies = [Body("b0", 10.0, (0.1, 0.9, 0.9), l=(1.0, 0.0, 0.0))] + [
        Body(f"b{k}", 10.0, (0.1, 0.9, 0.9), l=(1.0, 0.0, 0.0), c=(0.5, 0.0, 0.0))
        for k in range(1, n)]
    kind = "spherical" if spherical else "revolute"
    hinges = tuple(Hinge(kind=kind, stiffness=1e-3) for _ in range(n - 1))
    return Spacecraft(tuple(bodies), hinges, Orbit.from_rate(1e-3), name=f"boom{n}")


def run_case(case: str, n: int) -> None:
    """One measurement, in this process (the child); prints the analysis's CPU time, s."""
    import time

    import numpy as np

    import chainsat
    from chainsat.errors import ChainsatWarning
    from chainsat.simulation import OutputTimes

    warnings.simplefilter("ignore", ChainsatWarning)
    sc = chain(n, case.startswith("spherical"))
    phi = np.zeros(n)
    phi[-1] = np.radians(1.0)
    sc = sc.with_initial(chainsat.InitialState(tuple(phi), tuple(np.zeros(n))))
    start = time.process_time()
    if case == "planar-modes":
        from chainsat.fast import lowest_modes

        res = lowest_modes(sc.arrays, min(20, n - 1))
        assert np.all(np.isfinite(res.eigenvalues))
    elif case == "spherical-modes":
        modes = chainsat.linearize(sc, warn=False).modes()
        assert len(modes.cycles_per_orbit) > 0
    else:
        res = chainsat.simulate(sc, OutputTimes(1, 20), progress=False)
        assert res.status == "complete", res.status
    print(f"analysis-cpu {time.process_time() - start}")


def measure(case: str, n: int, timeout: float) -> tuple[float, float, float] | str:
    """(analysis CPU s, process CPU s, peak MB) of one child process, or why there is
    none."""
    cmd = ["/usr/bin/time", "-v", sys.executable, __file__, "--child", case, str(n)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONWARNINGS": "ignore"},
                            start_new_session=True)
    try:
        stdout, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # time and the measured process with it
        proc.communicate()
        return f"> {timeout:.0f} s wall"
    out = subprocess.CompletedProcess(cmd, proc.returncode, stdout, err)
    if out.returncode != 0:
        last = [line for line in err.splitlines() if line.strip() and ":" in line]
        return "failed: " + (last[0][:60] if last else f"exit {out.returncode}")
    user = float(re.search(r"User time \(seconds\): ([\d.]+)", err).group(1))
    system = float(re.search(r"System time \(seconds\): ([\d.]+)", err).group(1))
    rss = float(re.search(r"Maximum resident set size \(kbytes\): (\d+)", err).group(1))
    analysis = float(re.search(r"analysis-cpu ([\d.e+-]+)", out.stdout).group(1))
    return analysis, user + system, rss / 1024.0


def _slope(a: tuple[int, float], b: tuple[int, float]) -> str:
    return f"{math.log(b[1] / a[1]) / math.log(b[0] / a[0]):.2f}"


def main(argv: list[str] | None = None) -> None:
    """The table, one row per case and size."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="10,100,1000,10000")
    parser.add_argument("--cases", default=",".join(CASES))
    parser.add_argument("--timeout", type=float, default=300.0, help="wall seconds per run")
    parser.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        run_case(args.child[0], int(args.child[1]))
        return
    sizes = [int(s) for s in args.sizes.split(",")]
    print("| case | bodies | analysis CPU | process CPU | peak memory | CPU slope "
          "| memory slope |")
    print("|---|---|---|---|---|---|---|")
    for case in args.cases.split(","):
        prev = None
        for n in sizes:
            got = measure(case, n, args.timeout)
            if isinstance(got, str):
                print(f"| {case} | {n} | {got} | - | - | - | - |", flush=True)
                break
            cpu, process, mb = got
            slopes = ("-", "-") if prev is None else (
                _slope((prev[0], prev[1]), (n, cpu)), _slope((prev[0], prev[2]), (n, mb)))
            print(f"| {case} | {n} | {cpu:.3f} s | {process:.2f} s | {mb:.0f} MB "
                  f"| {slopes[0]} | {slopes[1]} |", flush=True)
            prev = (n, cpu, mb)


if __name__ == "__main__":
    main()

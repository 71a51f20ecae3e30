"""Closed loop against open loop: ten orbits of examples/hub_wheels_pd.toml (the two-wing hub
with three reaction wheels and an attitude PD at 1 Hz), DOP853 rtol 1e-10 atol 1e-12, 2001
outputs. The closed run restarts the compiled loop at each of its 57,000-odd samples; the open
run (``open_loop=True``) integrates the same model with the wheels idle in one go. Times are
medians of this process's CPU time. Run with ``python bench/closed_loop.py``.
"""

from __future__ import annotations

import statistics
import time

import common

import chainsat
from chainsat.simulation.spatial import OutputTimes, simulate_spatial

MODEL = common.ROOT / "examples" / "hub_wheels_pd.toml"


def _cpu(fn, repeat: int = 3) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        start = time.process_time()
        out = fn()
        times.append(time.process_time() - start)
    return statistics.median(times), out


def main() -> None:
    sc = chainsat.load(MODEL)
    times = OutputTimes(common.ORBITS, common.SAMPLES_PER_ORBIT)
    simulate_spatial(sc, OutputTimes(0.01, 200))  # compile / load the kernels
    simulate_spatial(sc, OutputTimes(0.01, 200), open_loop=True)
    closed_s, closed = _cpu(lambda: simulate_spatial(sc, times))
    open_s, opened = _cpu(lambda: simulate_spatial(sc, times, open_loop=True))
    err = closed.pointing_error_deg()
    print(f"{'run':<12} {'CPU time':>10} {'final pointing error':>22}")
    print(f"{'closed loop':<12} {closed_s:>9.2f}s {err[-1]:>20.4g} deg")
    print(f"{'open loop':<12} {open_s:>9.2f}s {opened.pointing_error_deg()[-1]:>20.4g} deg")
    print(f"closed / open: {closed_s / open_s:.2f}")


if __name__ == "__main__":
    main()

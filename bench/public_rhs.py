"""The public right-hand side against the raw kernel entry, side by side.

``chainsat.dynamics_of(sc).rhs(t, y, body_torque, hinge_torque)`` (checked input, a fresh
output array) against ``SpatialModel.rhs(y, data)`` (the hot entry: two arguments, nothing
allocated) on the spherical booms of ``bench/spatial.py``; median CPU time per call.

    python bench/public_rhs.py
"""

from __future__ import annotations

import statistics
import time

import numpy as np
import spatial_problem as sp

import chainsat
from chainsat.dynamics.spatial_model import SpatialModel

SIZES = (5, 50, 500)


def per_call(fns, number: int, repeat: int = 9) -> list[float]:
    """Median CPU time of one call of each of ``fns``, s, the rounds interleaved (so that a
    change of the machine's load between them moves all alike)."""
    times: list[list[float]] = [[] for _ in fns]
    for _ in range(repeat):
        for fn, row in zip(fns, times, strict=True):
            start = time.process_time()
            for _ in range(number):
                fn()
            row.append((time.process_time() - start) / number)
    return [statistics.median(row) for row in times]


def main() -> None:
    print("| bodies | SpatialModel.rhs(y, data) | dynamics_of(sc).rhs(t, y) | ratio "
          "| dynamics_of(sc).rhs(t, y, body_torque, hinge_torque) | ratio |")
    print("|---|---|---|---|---|---|")
    for n in SIZES:
        sc = sp.spherical_boom(n)
        model = SpatialModel.from_spacecraft(sc)
        data = model.create_data()
        y = sp.random_state(model)
        dyn = chainsat.dynamics_of(sc)
        bt, ht = np.zeros((n, 3)), np.zeros(model.layout.nv - 3)
        assert np.array_equal(dyn.rhs(0.0, y, bt, ht), model.rhs(y, data))
        number = max(20, 100_000 // n)
        raw, bare, full = per_call(
            [lambda m=model, y=y, d=data: m.rhs(y, d), lambda f=dyn.rhs, y=y: f(0.0, y),
             lambda f=dyn.rhs, y=y, bt=bt, ht=ht: f(0.0, y, bt, ht)], number)
        print(f"| {n} | {raw * 1e6:.2f} us | {bare * 1e6:.2f} us | {bare / raw:.2f}x "
              f"| {full * 1e6:.2f} us | {full / raw:.2f}x |")


if __name__ == "__main__":
    main()

"""The benchmark problem shared by chainsat and every peer: same chain, tolerance, outputs."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import chainsat
from chainsat.dynamics import exact
from chainsat.model import ChainArrays

ROOT = Path(__file__).resolve().parents[1]
TABLE1 = ROOT / "examples" / "table1.toml"
ORBITS = 10.0
SAMPLES_PER_ORBIT = 200
RTOL = 1e-10
ATOL = 1e-12
#: final absolute angles must agree with chainsat to this (rad) before a time is quoted
AGREE_RAD = 1e-7


@dataclass(frozen=True)
class Problem:
    """Table 1, its Sec. VI initial state in absolute angles and the output times."""

    arrays: ChainArrays
    y0: np.ndarray  # [theta, dtheta/dt]
    t_eval: np.ndarray
    period: float


def table1() -> Problem:
    sc = chainsat.load(TABLE1)
    arrays = sc.arrays
    phi, rate = sc.initial.relative()
    T = exact.relative_to_absolute(arrays.n)
    y0 = np.r_[T @ phi, T @ rate * arrays.omega]
    nt = int(ORBITS * SAMPLES_PER_ORBIT) + 1
    return Problem(arrays, y0, np.linspace(0.0, ORBITS * sc.orbit.period, nt), sc.orbit.period)


def boom(n: int, omega: float = 1.1e-3, springs: bool = False) -> ChainArrays:
    """A chain of n bodies like Table 1's B1 (a long boom hanging along the local vertical)."""
    Ip = np.tile(np.diag([100.0, 1000.0]), (n, 1, 1))
    l = np.tile([1.5, 0.0], (n, 1))
    c = np.tile([0.75, 0.0], (n, 1))
    c[0] = 0.0
    m = np.full(n, 30.0)
    m[0] = 300.0
    k = np.r_[0.0, np.full(n - 1, 50.0 if springs else 0.0)]
    return ChainArrays(m=m, I33=np.full(n, 1200.0), Ip=Ip, l=l, c=c, k=k, d=np.zeros(n),
                       omega=omega)


def median_time(fn: Callable[[], object], repeat: int, number: int = 1) -> tuple[float, object]:
    """Median wall time of ``number`` calls (s per call) over ``repeat`` rounds; last result."""
    times = []
    result = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            result = fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times), result

"""A long boom: thousands of hinged bodies hanging along the local vertical.

Writes the model file (default out/long_boom.toml, 5000 bodies: a 300 kg hub and 1.5 m, 30 kg
segments with hinge springs), loads it back, and computes its lowest modes with the sparse
banded eigenproblem of :mod:`chainsat.fast.sparse_modes` (a dense 5000 x 5000 mass and
stiffness pair would be 400 MB and an O(N^3) solve; the sparse one is O(N)). Then integrates
one orbit of the exact model from a small tip deflection with the O(N) compiled kernel.

Usage::

    python examples/long_boom.py [--bodies 5000] [--stiffness 50] [--out out/long_boom.toml]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import chainsat
from chainsat import fast
from chainsat.model import Body, Hinge, InitialState, Orbit, Spacecraft


def boom(bodies: int, stiffness: float) -> Spacecraft:
    """Hub B0 plus ``bodies - 1`` identical segments along t1 (mass centres on the vertical)."""
    parts = [Body("hub", 300.0, (1000.0, 10000.0, 12000.0), (0.75, 0.0, 0.0))]
    parts += [Body(f"S{k}", 30.0, (100.0, 1000.0, 1200.0),
                   (1.5, 0.0, 0.0) if k < bodies - 1 else (0.0, 0.0, 0.0),  # tip: no hinge out
                   (0.75, 0.0, 0.0))
              for k in range(1, bodies)]
    hinges = [Hinge(stiffness, 0.0) for _ in range(bodies - 1)]
    phi = np.zeros(bodies)
    phi[-1] = np.radians(1.0)  # a 1 deg deflection of the last segment
    return Spacecraft(tuple(parts), tuple(hinges), Orbit("altitude_km", 400.0),
                      InitialState(tuple(phi), tuple(np.zeros(bodies))), name="long_boom")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--bodies", type=int, default=5000)
    ap.add_argument("--stiffness", type=float, default=50.0, help="hinge springs, N m/rad")
    ap.add_argument("--out", default="out/long_boom.toml")
    ap.add_argument("--modes", type=int, default=6)
    args = ap.parse_args()
    sc = boom(args.bodies, args.stiffness)
    chainsat.save(sc, args.out)
    sc = chainsat.load(args.out)
    print(f"wrote and reloaded {args.out}: {sc.n_bodies} bodies, "
          f"{sc.n_bodies * 1.5 / 1000:.2f} km long, {sc.total_mass:.0f} kg")
    t0 = time.perf_counter()
    res = fast.lowest_modes(sc.arrays, k=args.modes)
    t_modes = time.perf_counter() - t0
    print(f"lowest {args.modes} modes ({t_modes:.2f} s, sparse shift-invert eigsh):")
    for j, f in enumerate(res.cycles_per_orbit):
        shape = res.shapes_absolute[:, j]
        nodes = int(np.sum(np.diff(np.sign(shape[np.abs(shape) > 1e-9])) != 0))
        print(f"  mode {j + 1}: {f:.6f} cycles/orbit  ({nodes} nodes along the boom)")
    print("  (a rigid boom librates at sqrt(3) = 1.732051 cycles/orbit in pitch)")
    phi, rate = sc.initial.relative()
    y0 = np.r_[np.cumsum(phi), np.cumsum(rate) * sc.orbit.rate]
    t_eval = np.linspace(0.0, sc.orbit.period, 201)
    t0 = time.perf_counter()
    y, status, message = fast.integrate(sc.arrays, y0, t_eval, 1e-8, 1e-12, True, None, None)
    t_sim = time.perf_counter() - t0
    tip_deg = np.degrees(np.abs(y[:, sc.n_bodies - 1]).max())
    print(f"one orbit of the exact model, O(N) compiled kernel: {t_sim:.2f} s, status {status} "
          f"({message}); peak tip angle {tip_deg:.3f} deg")


if __name__ == "__main__":
    main()

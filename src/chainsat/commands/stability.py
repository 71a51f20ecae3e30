"""``chainsat stability MODEL.toml``: periodic solution and Floquet multipliers."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from ..io.model_file import load
from ._overrides import with_eccentricity
from ._types import BadValue, eccentricity, tolerance


def _rtol(text: str) -> float:
    """The shooting's integrator tolerance, in (0, 1e-3)."""
    value = tolerance(text)
    if value >= 1e-3:
        raise BadValue(text, "must be in (0, 1e-3)")
    return value


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``stability`` subcommand."""
    p = sub.add_parser("stability", help="periodic solution of one orbit and its Floquet "
                                         "multipliers (eccentric orbits; any model)")
    p.add_argument("model", help="TOML model file")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--rtol", type=_rtol, default=1e-11,
                   help="integrator rtol, in (0, 1e-3) (default 1e-11)")
    p.add_argument("--eccentricity", type=eccentricity, metavar="E",
                   help="orbit eccentricity, 0 <= E < 1, in place of the model file's (the "
                        "file's orbit size keeps its meaning)")
    p.add_argument("--monodromy", choices=("batched", "differences"), default="batched",
                   help="all perturbed flows in one compiled integration (default), or one "
                        "integration per central difference")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Shoot for the periodic solution, print it and the verdict."""
    from ..floquet import floquet
    from ..simulation.spatial import Solver

    sc = with_eccentricity(load(args.model), args.eccentricity)
    res = floquet(sc, Solver(rtol=args.rtol, atol=args.rtol * 1e-2),
                  monodromy=args.monodromy, progress=sys.stderr.isatty())  # never into a log
    if args.json:
        print(json.dumps({"model": sc.name, **res.to_dict()}, indent=2))
        return 0
    o = sc.orbit
    print(f"{sc.name}: e = {o.eccentricity:g}, true anomaly at t = 0 "
          f"{np.degrees(o.true_anomaly):g} deg, period {o.period:.2f} s")
    print(f"periodic solution of one orbit: Newton shooting, {res.iterations} iterations, "
          f"residual {res.residual:.2g}")
    print(f"{'body':<12} {'max |pitch|':>12} {'max |roll|':>11} {'max |yaw|':>10}  (deg)")
    for name, row in zip(sc.body_names, res.peak_deg, strict=True):
        print(f"{name:<12} {row[0]:>12.4f} {row[1]:>11.4f} {row[2]:>10.4f}")
    print("Floquet multipliers (modulus, angle deg, kind):")
    for mu, kind in zip(res.multipliers, res.kinds(), strict=True):
        print(f"  {abs(mu):.8f}  {np.degrees(np.angle(mu)):>9.3f}  {kind}")
    print(f"stability: {res.verdict()}")
    return 0

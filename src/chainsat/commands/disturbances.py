"""``chainsat disturbances MODEL.toml``: the disturbance-torque budget of the held chain.

For each source (gravity gradient, aerodynamic, solar pressure, magnetic) the torque about
the composite mass centre, on each body and at each hinge drive (peak, RMS, mean), and the
angular momentum it accumulates over an orbit. Outputs are checked before computing and
written atomically; bad input is one line and exit status 2.
"""

from __future__ import annotations

import argparse
import json

from ._types import orbits, positive_int


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``disturbances`` subcommand."""
    p = sub.add_parser(
        "disturbances", help="disturbance-torque budget: gravity gradient, drag, solar "
                             "pressure, magnetic; per body and per hinge drive",
        description="The torques each environmental source exerts on the spacecraft held at "
                    "its equilibrium, about the composite mass centre, on each body and at "
                    "each hinge drive, and the momentum each accumulates per orbit.")
    p.add_argument("model", help="TOML model file")
    p.add_argument("--orbits", type=orbits, default=1.0, metavar="N",
                   help="length of the run, orbits (default 1)")
    p.add_argument("--attitude", choices=("held", "free"), default="held",
                   help="held at the equilibrium (default; the torques needed to hold it) "
                        "or free (a simulation with the loads in the loop)")
    p.add_argument("--samples-per-orbit", type=positive_int, default=180, metavar="K",
                   help="samples per orbit (default 180)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--plot", metavar="BUDGET.png", help="plot the torques about the mass "
                                                        "centre")
    p.add_argument("--out", metavar="BUDGET.nc", help="write the budget as NetCDF")
    p.set_defaults(func=run)


def _row(name: str, st: dict) -> str:
    return f"  {name:<22} {st['peak']:>11.3e} {st['rms']:>11.3e} {st['mean']:>11.3e}"


def run(args: argparse.Namespace) -> int:
    """Check the outputs, compute the budget, print and write it."""
    from ..disturbances import disturbances
    from ..io.model_file import load
    from ..io.netcdf import format_name as netcdf_format
    from ..io.netcdf import write as write_netcdf
    from ..io.outputs import check_outputs
    from ._output import figure_format, wrote

    check_outputs([("--plot", args.plot, "figure"), ("--out", args.out, "netcdf")])
    sc = load(args.model)
    budget = disturbances(sc, args.orbits, args.attitude, args.samples_per_orbit)
    if args.json:
        print(json.dumps({"model": sc.name, **budget.to_dict()}, indent=2))
    else:
        how = ("chain held at its equilibrium" if args.attitude == "held" else
               "chain moving freely from its initial state, the loads in the loop")
        print(f"{sc.name}: disturbance torques over {args.orbits:g} orbits, {how} (N m; "
              f"momentum per orbit in N m s, non-rotating axes)")
        for s in budget.sources:
            st = budget.stats(s)
            mom = st["momentum_N_m_s"]
            print(f"{s}: momentum per orbit "
                  f"{'n/a (under one orbit)' if mom is None else f'{mom:.3e}'}")
            print(f"  {'':<22} {'peak':>11} {'rms':>11} {'mean':>11}")
            print(_row("about the mass centre", st["torque_N_m"]))
            for b, v in st["bodies"].items():
                print(_row(f"on {b}", v))
            for h, v in st["hinges"].items():
                print(_row(f"drive {h}", v))
    if args.plot:
        budget.plot(args.plot)
        wrote(args.plot, figure_format(args.plot))
    if args.out:
        wrote(args.out, netcdf_format(write_netcdf(budget.to_xarray(), args.out)))
    return 0

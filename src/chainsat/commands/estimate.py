"""``chainsat estimate MODEL --slew phi0=10deg --duration 0.1orbit --hold-torque B0=0.01``.

Per-actuator torque, power and energy requirements (the paper's use 1): the linear model in
closed form next to the exact model (optimizer for slews, static balance and an LQR closed loop
for holds).
"""

from __future__ import annotations

import argparse
import json
import sys

from ..errors import ModelError
from ..io.atomic import atomic_write_bytes
from ..io.model_file import load
from ..io.outputs import EXIT_OUTPUT, Output, check_outputs, write_outputs
from . import _types
from ._output import wrote


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``estimate`` subcommand."""
    p = sub.add_parser("estimate", help="control requirements (torque, power, energy) per "
                                        "actuator: linear closed form vs exact model")
    p.add_argument("model", help="TOML model file")
    p.add_argument("--slew", metavar="ANGLES", help="rest-to-rest slew from equilibrium, "
                                                    "e.g. phi0=10deg; three-dimensional "
                                                    "models as 'chainsat maneuver --to': "
                                                    "B0.roll=5deg")
    p.add_argument("--duration", required=True, type=_types.duration,
                   help="slew and hold time: 0.1orbit, 600s")
    p.add_argument("--hold-torque", metavar="TORQUES",
                   help="constant external torques to hold against, N m: B0=0.01 "
                        "(three-dimensional models: B0.x=0.01, body axes)")
    p.add_argument("--hold-attitude", metavar="ANGLES",
                   help="offset attitude to hold against gravity, e.g. phi1=10deg")
    p.add_argument("--actuators", default="default", help="as for 'chainsat maneuver'")
    p.add_argument("--torque-limit", metavar="LIMITS", help="N m, for the optimizer and LQR")
    p.add_argument("--intervals", type=_types.intervals, default=40,
                   help="optimizer intervals (40)")
    p.add_argument("--no-lqr", action="store_true", help="skip the LQR closed-loop rows")
    p.add_argument("--csv", help="write the table to this CSV file")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Parse, estimate, print."""
    # Control pulls in CasADi and python-control: import on use, not at CLI start-up.
    from ..control.estimate import estimate
    from ..control.parsing import (
        parse_angle_map,
        parse_body_torques,
        parse_duration,
        parse_torque_limits,
    )
    from ..control.statespace import aliases, input_names, resolve_actuators

    sc = load(args.model)
    names = sc.body_names
    if not (args.slew or args.hold_torque or args.hold_attitude):
        raise ModelError("estimate", None, "give --slew, --hold-torque or --hold-attitude")
    duration = parse_duration("--duration", args.duration, sc.orbit.period)
    from ..control.parsing import is_spatial_target

    if (sc.needs_3d or is_spatial_target(args.slew) or is_spatial_target(args.hold_attitude)
            or is_spatial_target(args.hold_torque)):
        return _run_spatial(args, sc, duration)
    slew = parse_angle_map("--slew", args.slew, names) if args.slew else None
    hold_torque = (parse_body_torques("--hold-torque", args.hold_torque, names)
                   if args.hold_torque else None)
    hold_att = (parse_angle_map("--hold-attitude", args.hold_attitude, names)
                if args.hold_attitude else None)
    idx = resolve_actuators(names, args.actuators)
    limits = None
    if args.torque_limit:
        act_names = [input_names(names)[k] for k in idx]
        short = {a: idx.index(k) for a, k in aliases(names).items() if k in idx}
        limits = parse_torque_limits("--torque-limit", args.torque_limit, act_names, short)
    if args.csv and not args.csv.lower().endswith(".csv"):
        raise ModelError("--csv", args.csv, "must end in .csv")
    check_outputs([("--csv", args.csv, "csv")])
    est = estimate(sc, slew=slew, duration=duration, hold_torque=hold_torque,
                   hold_attitude=hold_att, actuators=idx, torque_limits=limits,
                   intervals=args.intervals, lqr_hold=not args.no_lqr)
    return _print(args, sc, est)


def _print(args: argparse.Namespace, sc, est) -> int:
    table = est.to_pandas()
    if args.json:
        rows = table.reset_index().to_dict(orient="records")
        print(json.dumps({"model": sc.name, "rows": rows, "notes": est.notes}, indent=2))
    else:
        print(f"model: {sc.name}; power = torque x rate of the driven coordinate (orbiting "
              "frame); energy_abs = integral |P| dt; torque2 = integral u^2 dt\n")
        print(est.summary())
    if args.csv:
        data = table.to_csv().encode("utf-8")

        def csv(path: str) -> str:
            atomic_write_bytes(path, data)
            return "CSV"

        _, failure = write_outputs([Output("--csv", args.csv, "csv", csv)], None)
        if failure:  # the table is printed above, so nothing is lost
            print(f"chainsat: error: {failure}; the table is printed above", file=sys.stderr)
            return EXIT_OUTPUT
        wrote(args.csv, "CSV")
    return 0


def _spatial_body_torques(text: str, body_names) -> list[list[float]]:
    """``"hub.x=1e-4,hub.z=-2e-4"`` -> (n, 3) body torques, body components, N m."""
    from ..control.parsing import _pairs, parse_torque

    out = [[0.0, 0.0, 0.0] for _ in body_names]
    for key, value in _pairs("--hold-torque", text):
        body, _, axis = key.partition(".")
        if body not in body_names or axis not in ("x", "y", "z"):
            raise ModelError(f"--hold-torque.{key}", value,
                             "use <body>.x|y|z (body axes), e.g. " + f"{body_names[0]}.z=0.01")
        out[list(body_names).index(body)]["xyz".index(axis)] = parse_torque(
            f"--hold-torque.{key}", value)
    return out


def _run_spatial(args: argparse.Namespace, sc, duration: float) -> int:
    """The estimate on the three-dimensional model (targets as for ``chainsat maneuver``)."""
    from ..control.estimate import estimate
    from ..control.parsing import parse_spatial_target
    from ..linear import linearize
    from .maneuver import _spatial_torque_limits

    lin = linearize(sc, warn=False, spatial=True)
    from ..control.statespace import resolve_actuators

    idx = resolve_actuators(lin, args.actuators)
    slew = parse_spatial_target("--slew", args.slew) if args.slew else None
    hold_att = (parse_spatial_target("--hold-attitude", args.hold_attitude)
                if args.hold_attitude else None)
    hold_torque = (_spatial_body_torques(args.hold_torque, sc.body_names)
                   if args.hold_torque else None)
    limits = _spatial_torque_limits(args.torque_limit, lin, idx) if args.torque_limit else None
    if args.csv and not args.csv.lower().endswith(".csv"):
        raise ModelError("--csv", args.csv, "must end in .csv")
    check_outputs([("--csv", args.csv, "csv")])
    est = estimate(sc, slew=slew or None, duration=duration, hold_torque=hold_torque,
                   hold_attitude=hold_att, actuators=idx, torque_limits=limits,
                   intervals=args.intervals, lqr_hold=not args.no_lqr)
    return _print(args, sc, est)

"""``chainsat maneuver MODEL --to phi0=20deg,phi1=-30deg --duration 0.25orbit``: optimal slew.

Designs the rest-to-rest maneuver on the exact nonlinear model (planar, or three-dimensional for
models and targets that need it) with IPOPT, replays the torque history open loop on the
simulator of that model, prints the errors, the actuators' work beside the change of the Jacobi
integral and the per-actuator requirements, and writes the time histories (NetCDF or CSV, with
the replay's errors and energy balance), a figure and an interactive HTML report.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from ..errors import ModelError
from ..io.model_file import load
from ..io.outputs import EXIT_OUTPUT, Output, check_outputs, write_outputs
from ..linear import linearize
from . import _types
from ._output import figure_format, wrote
from ._overrides import with_eccentricity
from ._types import eccentricity


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``maneuver`` subcommand."""
    p = sub.add_parser("maneuver", help="optimal rest-to-rest maneuver on the exact model "
                                        "(CasADi + IPOPT), replayed in the simulator")
    p.add_argument("model", help="TOML model file")
    p.add_argument("--eccentricity", type=eccentricity, metavar="E",
                   help="orbit eccentricity, 0 <= E < 1, in place of the model file's (the "
                        "file's orbit size keeps its meaning), as in simulate and stability"
                        "; optimal maneuvers need E = 0")
    p.add_argument("--to", required=True, metavar="ANGLES",
                   help="target relative angles, e.g. phi0=20deg,phi1=-30deg (others keep "
                        "their start value); three-dimensional models: B0.roll=30deg, "
                        "B0.yaw_deg=-10, B0.quaternion=w:x:y:z, <body>.q1=20deg (hinge angle), "
                        "<ball-jointed body>.pitch|roll|yaw")
    p.add_argument("--from", dest="start", metavar="ANGLES",
                   help="start angles (default: the equilibrium, at rest)")
    p.add_argument("--duration", required=True, type=_types.duration,
                   help="maneuver time: 0.25orbit, 600s, 10min")
    p.add_argument("--actuators", default="default",
                   help="comma-separated: B0 (G_E on B0), H1 or B0-B1 (hinge torque), 'all'; "
                        "default B0 and every hinge (Sec. VII)")
    p.add_argument("--objective", default="torque2",
                   help="torque2 (integral of squared torques) or energy (electrical energy: "
                        "integral of |torque x rate| + loss-coefficient x torque^2)")
    p.add_argument("--loss-coefficient", type=_types.loss_coefficient, default=0.0, metavar="C",
                   help="motor copper loss R/k_t^2 in W/(N m)^2 for --objective energy (0)")
    p.add_argument("--torque-limit", metavar="LIMITS",
                   help="N m, one value for all or per actuator: B0=0.02,H1=0.005")
    p.add_argument("--hinge-limit", metavar="ANGLE",
                   help="|phi_n| limit for every hinge angle, e.g. 60deg")
    p.add_argument("--intervals", type=_types.intervals, default=60,
                   help="collocation intervals (60)")
    p.add_argument("--paper-model", action="store_true",
                   help="optimize on Eq. (45) without the centripetal terms")
    p.add_argument("--no-replay", action="store_true", help="skip the open-loop replay")
    p.add_argument("--tolerance", default="0.01deg",
                   help="replay tolerance for the verdict (0.01deg): on the final angles, and on "
                        "the final rates times the duration (the drift they would cause over "
                        "one maneuver time)")
    p.add_argument("--out", help="time histories: .nc (NetCDF) or .csv")
    p.add_argument("--plot", help="figure: angles, rates, torques, power (.png, .pdf, .svg)")
    p.add_argument("--html", metavar="REPORT.html",
                   help="interactive report: the chain animated beside angles (3-D: B0's "
                        "attitude and the hinge coordinates), torques with limits and power "
                        "(needs the 'view' extra)")
    p.add_argument("--json", action="store_true", help="machine-readable summary")
    p.set_defaults(func=run)


def _format(path: str | Path) -> str:
    """The format ``write_dataset`` writes at ``path``: CSV, or NetCDF-4/3 by engine."""
    from ..io.atomic import netcdf_engine
    from ..io.netcdf import format_name

    return "CSV" if Path(path).suffix.lower() == ".csv" else format_name(netcdf_engine())


def _best_iterate_path(path: str) -> Path:
    p = Path(path)
    return p.with_name(f"{p.stem}.best-iterate{p.suffix}")


def _report(res, replay, tol_rad: float) -> dict:
    """The ``--json`` document of either kind of maneuver (and its replay, if flown)."""
    from ..control.maneuver import SpatialManeuverResult

    table = res.actuators_table()
    hold = res.hold_torque()
    doc: dict = {
        "model": res.spacecraft.name,
        "dynamics": "three-dimensional" if isinstance(res, SpatialManeuverResult) else "planar",
        "objective": res.objective, "status": res.status,
        "success": res.success, "iterations": res.iterations, "solve_time_s": res.solve_time,
        "duration_s": res.duration, "intervals": res.t.size - 1,
        "objective_value": res.objective_value,
    }
    if isinstance(res, SpatialManeuverResult):
        def hinge_deg(q: np.ndarray) -> list[float]:
            return np.degrees(res.hinge_coordinates(q[None])[0]).tolist()

        doc.update({
            "start_attitude_deg": res.attitude_deg(res.q_start).tolist(),
            "target_attitude_deg": res.attitude_deg(res.q_target).tolist(),
            "start_hinge_deg": hinge_deg(res.q_start),
            "target_hinge_deg": hinge_deg(res.q_target),
            "start_q": res.q_start.tolist(), "target_q": res.q_target.tolist()})
    else:
        doc.update({"start_phi_deg": np.degrees(res.phi_start).tolist(),
                    "target_phi_deg": np.degrees(res.phi_target).tolist()})
    doc.update({
        "design_max_defect_rad": res.max_violation,
        "end_torque_N_m": res.u[-1].tolist(),
        "hold_torque_at_target_N_m": None if hold is None else hold.tolist(),
        "hold_within_torque_limits": (None if hold is None or res.torque_limits is None
                                      else bool(np.all(np.abs(hold) <= res.torque_limits))),
        "hinge_excursion_deg": np.degrees(res.hinge_excursion()).tolist(),
        "actuators": {name: {k: float(v) for k, v in row.items()}
                      for name, row in table.iterrows()},
    })
    if replay is None:
        return doc
    if isinstance(res, SpatialManeuverResult):
        doc["replay_final_attitude_error_deg"] = replay.final_attitude_error_deg.tolist()
        doc["replay_final_hinge_error_deg"] = np.degrees(replay.final_hinge_error).tolist()
    else:
        doc["replay_final_angle_error_deg"] = np.degrees(replay.final_angle_error).tolist()
        doc["replay_hinge_excursion_deg"] = np.degrees(replay.hinge_excursion()).tolist()
    doc.update({
        "replay_final_rate_error_deg_s": np.degrees(replay.final_rate_error).tolist(),
        # A rest-to-rest maneuver must also end at rest: a residual rate that would drift
        # a coordinate by more than the tolerance within one maneuver time fails too.
        "replay_rate_drift_deg": math.degrees(replay.rate_drift),
        "replay_within_tolerance": replay.within(tol_rad),
        "tolerance_deg": math.degrees(tol_rad),
        "replay_actuator_work_J": replay.work(),
        "replay_jacobi_change_J": replay.jacobi_change,
    })
    return doc


def _print_report(res, replay, tol_rad: float) -> None:
    """The text report of either kind: the design, then the replay against the tolerance."""
    print(res.summary())
    if replay is not None:
        print("\n" + replay.summary(tol_rad))


def run(args: argparse.Namespace) -> int:
    """Parse, optimize, replay, print, write."""
    # Control pulls in CasADi and python-control: import on use, not at CLI start-up.
    from ..control.maneuver import ManeuverError
    from ..control.parsing import is_spatial_target, parse_angle, parse_duration
    from ..control.results import write_dataset, write_figure

    sc = with_eccentricity(load(args.model), args.eccentricity)
    if not sc.orbit.is_circular:
        raise ModelError("orbit.eccentricity", sc.orbit.eccentricity,
                         "optimal maneuvers are planned on a circular orbit (a constant "
                         "gravity-gradient field); plan it with --eccentricity 0 (same orbit "
                         "size), then see what the eccentricity drives with chainsat simulate "
                         "or chainsat stability --eccentricity "
                         f"{sc.orbit.eccentricity:g}")
    duration = parse_duration("--duration", args.duration, sc.orbit.period)
    spatial = sc.needs_3d or is_spatial_target(args.to) or is_spatial_target(args.start)
    design = (_spatial_design if spatial else _planar_design)(args, sc, duration)
    tol = parse_angle("--tolerance", args.tolerance)
    for path, kinds in ((args.out, (".nc", ".csv")), (args.plot, (".png", ".pdf", ".svg"))):
        if path and Path(path).suffix.lower() not in kinds:
            raise ModelError("--out" if kinds[0] == ".nc" else "--plot", path,
                             f"must end in {' or '.join(kinds)}")
    check_outputs([("--out", args.out, "netcdf"), ("--plot", args.plot, "figure"),
                   ("--html", args.html, "text")])
    if args.html:
        from ..view import check_output_path, require_plotly

        require_plotly()
        check_output_path(args.html, "--html")
    try:
        res = design()
    except ManeuverError as err:
        if args.out and err.partial is not None:
            best = str(_best_iterate_path(args.out))
            partial = err.partial

            def best_iterate(path: str) -> str:
                ds = partial.to_xarray()
                ds.attrs["complete"] = 0  # not a solution
                write_dataset(ds, path)
                return _format(path) + ", best iterate, NOT a solution"

            done, failure = write_outputs([Output("--out", best, "netcdf", best_iterate)],
                                          None)
            for path, fmt in done:
                wrote(path, fmt)
            if failure:
                print(f"chainsat: error: {failure}", file=sys.stderr)
        raise
    replay = None if args.no_replay else res.replay()
    doc = _report(res, replay, tol)
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        _print_report(res, replay, tol)

    def dataset(path: str) -> str:
        write_dataset(res.to_xarray(replay=replay), path)
        return _format(path)

    def figure(path: str) -> str:
        write_figure(res.plot(replay), path)
        return figure_format(path)

    def page(path: str) -> str:
        res.to_html(path)
        return "HTML"

    outputs = [Output(flag, path, kind, write) for flag, path, kind, write in (
        ("--out", args.out, "netcdf", dataset), ("--plot", args.plot, "figure", figure),
        ("--html", args.html, "text", page)) if path]
    if outputs:
        done, failure = write_outputs(outputs,
                                      lambda p: write_dataset(res.to_xarray(replay=replay), p))
        if args.out and not failure:
            _best_iterate_path(args.out).unlink(missing_ok=True)  # from an earlier failed run
        for path, fmt in done:
            wrote(path, fmt)
        if failure:
            print(f"chainsat: error: {failure}", file=sys.stderr)
            return EXIT_OUTPUT
    if replay is not None and not doc["replay_within_tolerance"]:
        print(f"chainsat: the open-loop replay ends outside the tolerance: {args.intervals} "
              "collocation intervals do not resolve this motion (light or fast bodies); raise "
              "--intervals, or bound the hinges with --hinge-limit", file=sys.stderr)
        return 4
    return 0


def _planar_design(args: argparse.Namespace, sc, duration: float):
    """Parse the planar problem (relative angles phi_p); returns the call that solves it."""
    from ..control.maneuver import maneuver
    from ..control.parsing import parse_angle, parse_angle_map, parse_torque_limits
    from ..control.statespace import aliases, input_names, resolve_actuators

    names = sc.body_names
    target = parse_angle_map("--to", args.to, names)
    lin = linearize(sc, warn=False)
    start = lin.phi_eq.copy()
    if args.start:
        for k, v in parse_angle_map("--from", args.start, names).items():
            start[k] = v
    full_target = start.copy()
    for k, v in target.items():
        full_target[k] = v
    idx = resolve_actuators(names, args.actuators)
    act_names = [input_names(names)[k] for k in idx]
    limits = None
    if args.torque_limit:
        short = {a: idx.index(k) for a, k in aliases(names).items() if k in idx}
        limits = parse_torque_limits("--torque-limit", args.torque_limit, act_names, short)
    hinge = parse_angle("--hinge-limit", args.hinge_limit) if args.hinge_limit else None
    return lambda: maneuver(sc, full_target, duration, start=start, actuators=idx,
                            objective=args.objective, torque_limits=limits,
                            hinge_limits=hinge, intervals=args.intervals,
                            quadratic=not args.paper_model,
                            loss_coefficient=args.loss_coefficient)


def _spatial_torque_limits(text: str, lin, idx: list[int]) -> list[float]:
    """One limit for all, or per actuator by full name or group (``hub`` = its three axes,
    ``H1`` or ``hub-boom`` = every degree of freedom of that hinge)."""
    from ..control.parsing import _pairs, parse_torque
    from ..control.statespace import _spatial_groups

    names = lin.input_names
    if "=" not in text:
        value = parse_torque("--torque-limit", text)
        if not value > 0:
            raise ModelError("--torque-limit", text, "must be > 0 N m")
        return [value] * len(idx)
    groups = _spatial_groups(lin)
    out = [math.inf] * len(idx)
    for key, value in _pairs("--torque-limit", text):
        members = [names.index(key)] if key in names else groups.get(key, [])
        members = [k for k in members if k in idx]
        if not members:
            raise ModelError(f"--torque-limit.{key}", value,
                             "not one of the chosen actuators (" + ", ".join(
                                 names[k] for k in idx) + ")")
        v = parse_torque(f"--torque-limit.{key}", value)
        if not v > 0:
            raise ModelError(f"--torque-limit.{key}", value, "must be > 0 N m")
        for k in members:
            out[idx.index(k)] = v
    return out


def _as_typed(err: ModelError, args: argparse.Namespace) -> ModelError:
    """A target or start error as the user typed it: ``--to.hub.rol = '30deg'`` rather than
    the library's ``target.hub.rol = 0.5236`` (radians)."""
    from ..control.parsing import _pairs

    for prefix, flag, text in (("target.", "--to", args.to), ("start.", "--from", args.start)):
        if text and err.field.startswith(prefix):
            key = err.field[len(prefix):]
            typed = dict(_pairs(flag, text))
            if key in typed:
                value = typed[key] if isinstance(err.value, int | float) else err.value
                return ModelError(f"{flag}.{key}", value, err.rule)
    return err


def _spatial_design(args: argparse.Namespace, sc, duration: float):
    """Parse the three-dimensional problem (B0's 3-2-1 angles or quaternion, hinge
    coordinates); returns the call that solves it."""
    from ..control.maneuver import maneuver_spatial
    from ..control.parsing import parse_angle, parse_spatial_target
    from ..control.statespace import resolve_actuators

    if args.paper_model:
        raise ModelError("--paper-model", True, "Eq. (45) is planar; the three-dimensional "
                         "model is always exact")
    target = parse_spatial_target("--to", args.to)
    start = parse_spatial_target("--from", args.start) if args.start else None
    lin = linearize(sc, warn=False, spatial=True)
    idx = resolve_actuators(lin, args.actuators)
    limits = _spatial_torque_limits(args.torque_limit, lin, idx) if args.torque_limit else None
    hinge = parse_angle("--hinge-limit", args.hinge_limit) if args.hinge_limit else None

    def solve():
        try:
            return maneuver_spatial(sc, target, duration, start=start, actuators=idx,
                                    objective=args.objective, torque_limits=limits,
                                    hinge_limits=hinge, intervals=args.intervals,
                                    loss_coefficient=args.loss_coefficient)
        except ModelError as err:
            raise _as_typed(err, args) from None

    return solve

"""``chainsat maneuver MODEL --to phi0=20deg,phi1=-30deg --duration 0.25orbit``: optimal slew.

Designs the rest-to-rest maneuver on the exact nonlinear model with IPOPT, replays the torque
history open loop on the exact simulator, prints the errors and per-actuator requirements, and
writes the time histories (NetCDF or CSV) and a figure.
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
from ._output import figure_format, wrote


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``maneuver`` subcommand."""
    p = sub.add_parser("maneuver", help="optimal rest-to-rest maneuver on the exact model "
                                        "(CasADi + IPOPT), replayed in the simulator")
    p.add_argument("model", help="TOML model file")
    p.add_argument("--to", required=True, metavar="ANGLES",
                   help="target relative angles, e.g. phi0=20deg,phi1=-30deg (others keep "
                        "their start value); three-dimensional models: B0.roll=30deg, "
                        "B0.yaw_deg=-10, B0.quaternion=w:x:y:z, <body>.q1=20deg (hinge angle), "
                        "<ball-jointed body>.pitch|roll|yaw")
    p.add_argument("--from", dest="start", metavar="ANGLES",
                   help="start angles (default: the equilibrium, at rest)")
    p.add_argument("--duration", required=True, help="maneuver time: 0.25orbit, 600s, 10min")
    p.add_argument("--actuators", default="default",
                   help="comma-separated: B0 (G_E on B0), H1 or B0-B1 (hinge torque), 'all'; "
                        "default B0 and every hinge (Sec. VII)")
    p.add_argument("--objective", default="torque2",
                   help="torque2 (integral of squared torques) or energy (electrical energy: "
                        "integral of |torque x rate| + loss-coefficient x torque^2)")
    p.add_argument("--loss-coefficient", type=float, default=0.0, metavar="C",
                   help="motor copper loss R/k_t^2 in W/(N m)^2 for --objective energy (0)")
    p.add_argument("--torque-limit", metavar="LIMITS",
                   help="N m, one value for all or per actuator: B0=0.02,H1=0.005")
    p.add_argument("--hinge-limit", metavar="ANGLE",
                   help="|phi_n| limit for every hinge angle, e.g. 60deg")
    p.add_argument("--intervals", type=int, default=60, help="collocation intervals (60)")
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
                   help="interactive report: the chain animated beside angles, torques with "
                        "limits and power (needs the 'view' extra)")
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
    table = res.actuators_table()
    hold = res.hold_torque()
    doc = {
        "model": res.spacecraft.name, "objective": res.objective, "status": res.status,
        "success": res.success, "iterations": res.iterations, "duration_s": res.duration,
        "intervals": res.t.size - 1, "objective_value": res.objective_value,
        "start_phi_deg": np.degrees(res.phi_start).tolist(),
        "target_phi_deg": np.degrees(res.phi_target).tolist(),
        "design_max_defect_rad": res.max_violation,
        "end_torque_N_m": res.u[-1].tolist(),
        "hold_torque_at_target_N_m": None if hold is None else hold.tolist(),
        "hold_within_torque_limits": (None if hold is None or res.torque_limits is None
                                      else bool(np.all(np.abs(hold) <= res.torque_limits))),
        "hinge_excursion_deg": np.degrees(res.hinge_excursion()).tolist(),
        "actuators": {name: {k: float(v) for k, v in row.items()}
                      for name, row in table.iterrows()},
    }
    if replay is not None:
        err = replay.final_angle_error
        doc["replay_final_angle_error_deg"] = np.degrees(err).tolist()
        doc["replay_final_rate_error_deg_s"] = np.degrees(replay.final_rate_error).tolist()
        # A rest-to-rest maneuver must also end at rest: a residual rate that would drift
        # the angle by more than the tolerance within one maneuver time fails too.
        drift = np.abs(replay.final_rate_error).max() * res.duration
        doc["replay_rate_drift_deg"] = math.degrees(float(drift))
        doc["replay_within_tolerance"] = bool(np.abs(err).max() <= tol_rad and drift <= tol_rad)
        doc["tolerance_deg"] = math.degrees(tol_rad)
        doc["replay_hinge_excursion_deg"] = np.degrees(replay.hinge_excursion()).tolist()
    return doc


def run(args: argparse.Namespace) -> int:
    """Parse, optimize, replay, print, write."""
    # Control pulls in CasADi and python-control: import on use, not at CLI start-up.
    from ..control.maneuver import ManeuverError, maneuver
    from ..control.parsing import parse_angle, parse_angle_map, parse_duration, parse_torque_limits
    from ..control.results import write_dataset, write_figure
    from ..control.statespace import aliases, input_names, resolve_actuators

    sc = load(args.model)
    if not sc.orbit.is_circular:
        raise ModelError("orbit.eccentricity", sc.orbit.eccentricity,
                         "optimal maneuvers need a circular orbit")
    names = sc.body_names
    period = sc.orbit.period
    duration = parse_duration("--duration", args.duration, period)
    from ..control.parsing import is_spatial_target

    if sc.needs_3d or is_spatial_target(args.to) or is_spatial_target(args.start):
        return _run_spatial(args, sc, duration)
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
        check_output_path(args.html)
    try:
        res = maneuver(sc, full_target, duration, start=start, actuators=idx,
                       objective=args.objective, torque_limits=limits, hinge_limits=hinge,
                       intervals=args.intervals, quadratic=not args.paper_model,
                       loss_coefficient=args.loss_coefficient)
    except ManeuverError as err:
        if args.out and err.partial is not None:
            best = _best_iterate_path(args.out)
            write_dataset(err.partial.to_xarray(), best)
            wrote(best, _format(best) + ", best iterate, NOT a solution")
        raise
    replay = None if args.no_replay else res.replay()
    doc = _report(res, replay, tol)
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(res.summary())
        if replay is not None:
            err = np.degrees(replay.final_angle_error)
            verdict = "within" if doc["replay_within_tolerance"] else "OUTSIDE"
            print("\nopen-loop replay on the exact simulator (chainsat.simulation, DOP853, "
                  "rtol 1e-10):")
            print("  final angle error deg = " + np.array2string(err, precision=3)
                  + f"  ({verdict} the tolerance {math.degrees(tol):g} deg)")
            print("  final rate error deg/s = "
                  + np.array2string(np.degrees(replay.final_rate_error), precision=3)
                  + f"  (x duration: {doc['replay_rate_drift_deg']:.3g} deg)")
            if res.n > 1:
                print("  largest |hinge angle| deg = "
                      + np.array2string(np.asarray(doc["replay_hinge_excursion_deg"]),
                                        precision=4))
    def dataset(path: str) -> str:
        write_dataset(res.to_xarray(), path)
        return _format(path)

    def figure(path: str) -> str:
        write_figure(res.plot(replay), path)
        return figure_format(path)

    outputs = []
    if args.out:
        outputs.append(Output("--out", args.out, "netcdf", dataset))
    if args.plot:
        outputs.append(Output("--plot", args.plot, "figure", figure))
    if args.html:
        def page(path: str) -> str:
            res.to_html(path)
            return "HTML"

        outputs.append(Output("--html", args.html, "text", page))
    if outputs:
        done, failure = write_outputs(outputs, lambda p: write_dataset(res.to_xarray(), p))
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


def _report_spatial(res, replay, tol_rad: float) -> dict:
    table = res.actuators_table()
    hold = res.hold_torque()
    doc = {
        "model": res.spacecraft.name, "dynamics": "three-dimensional", "objective": res.objective,
        "status": res.status, "success": res.success, "iterations": res.iterations,
        "solve_time_s": res.solve_time, "duration_s": res.duration,
        "intervals": res.t.size - 1, "objective_value": res.objective_value,
        "start_attitude_deg": res.attitude_deg(res.q_start).tolist(),
        "target_attitude_deg": res.attitude_deg(res.q_target).tolist(),
        "start_hinge_deg": np.degrees(res.hinge_coordinates(res.q_start[None])[0]).tolist(),
        "target_hinge_deg": np.degrees(res.hinge_coordinates(res.q_target[None])[0]).tolist(),
        "start_q": res.q_start.tolist(), "target_q": res.q_target.tolist(),
        "design_max_defect_rad": res.max_violation,
        "end_torque_N_m": res.u[-1].tolist(),
        "hold_torque_at_target_N_m": None if hold is None else hold.tolist(),
        "hinge_excursion_deg": np.degrees(res.hinge_excursion()).tolist(),
        "actuators": {name: {k: float(v) for k, v in row.items()}
                      for name, row in table.iterrows()},
    }
    if replay is not None:
        att = replay.final_attitude_error_deg
        hinge = np.degrees(replay.final_hinge_error)
        drift = float(np.abs(replay.final_rate_error).max()) * res.duration
        jac = replay.sim.jacobi()
        doc["replay_final_attitude_error_deg"] = att.tolist()
        doc["replay_final_hinge_error_deg"] = hinge.tolist()
        doc["replay_final_rate_error_deg_s"] = np.degrees(replay.final_rate_error).tolist()
        doc["replay_rate_drift_deg"] = math.degrees(drift)
        doc["replay_within_tolerance"] = bool(
            max(float(att.max()), float(np.abs(hinge).max(initial=0.0))) <= math.degrees(tol_rad)
            and drift <= tol_rad)
        doc["tolerance_deg"] = math.degrees(tol_rad)
        doc["replay_actuator_work_J"] = replay.work()
        doc["replay_jacobi_change_J"] = float(jac[-1] - jac[0])
    return doc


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


def _run_spatial(args: argparse.Namespace, sc, duration: float) -> int:
    """The three-dimensional maneuver: targets by B0's 3-2-1 angles or quaternion and hinge
    coordinates; replayed on the three-dimensional simulator."""
    from ..control.maneuver import ManeuverError, maneuver_spatial
    from ..control.parsing import parse_angle, parse_spatial_target
    from ..control.results import write_dataset, write_figure
    from ..control.statespace import resolve_actuators

    if args.paper_model:
        raise ModelError("--paper-model", True, "Eq. (45) is planar; the three-dimensional "
                         "model is always exact")
    if args.html:
        raise ModelError("--html", args.html, "the interactive report covers planar "
                         "maneuvers; use --plot or --out")
    target = parse_spatial_target("--to", args.to)
    start = parse_spatial_target("--from", args.start) if args.start else None
    lin = linearize(sc, warn=False, spatial=True)
    idx = resolve_actuators(lin, args.actuators)
    limits = _spatial_torque_limits(args.torque_limit, lin, idx) if args.torque_limit else None
    hinge = parse_angle("--hinge-limit", args.hinge_limit) if args.hinge_limit else None
    tol = parse_angle("--tolerance", args.tolerance)
    for path, kinds in ((args.out, (".nc", ".csv")), (args.plot, (".png", ".pdf", ".svg"))):
        if path and Path(path).suffix.lower() not in kinds:
            raise ModelError("--out" if kinds[0] == ".nc" else "--plot", path,
                             f"must end in {' or '.join(kinds)}")
    check_outputs([("--out", args.out, "netcdf"), ("--plot", args.plot, "figure")])
    try:
        try:
            res = maneuver_spatial(sc, target, duration, start=start, actuators=idx,
                                   objective=args.objective, torque_limits=limits,
                                   hinge_limits=hinge, intervals=args.intervals,
                                   loss_coefficient=args.loss_coefficient)
        except ModelError as err:
            raise _as_typed(err, args) from None
    except ManeuverError as err:
        if args.out and err.partial is not None:
            best = _best_iterate_path(args.out)
            write_dataset(err.partial.to_xarray(), best)
            wrote(best, _format(best) + ", best iterate, NOT a solution")
        raise
    replay = None if args.no_replay else res.replay()
    doc = _report_spatial(res, replay, tol)
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(res.summary())
        if replay is not None:
            verdict = "within" if doc["replay_within_tolerance"] else "OUTSIDE"
            print("\nopen-loop replay on the three-dimensional simulator (simulate_spatial, "
                  "DOP853, rtol 1e-10):")
            print("  final attitude error per body deg = "
                  + np.array2string(replay.final_attitude_error_deg, precision=3)
                  + f"  ({verdict} the tolerance {math.degrees(tol):g} deg)")
            if res.layout.nv > 3:
                print("  final hinge coordinate error deg = "
                      + np.array2string(np.degrees(replay.final_hinge_error), precision=3))
            print(f"  final speeds x duration: {doc['replay_rate_drift_deg']:.3g} deg")
            print(f"  actuator work {doc['replay_actuator_work_J']:.6g} J, change of the "
                  f"Jacobi integral {doc['replay_jacobi_change_J']:.6g} J")

    outputs = []
    if args.out:
        def dataset(path: str) -> str:
            write_dataset(res.to_xarray(), path)
            return _format(path)

        outputs.append(Output("--out", args.out, "netcdf", dataset))
    if args.plot:
        def figure(path: str) -> str:
            write_figure(res.plot(replay), path)
            return figure_format(path)

        outputs.append(Output("--plot", args.plot, "figure", figure))
    if outputs:
        done, failure = write_outputs(outputs, lambda p: write_dataset(res.to_xarray(), p))
        if args.out and not failure:
            _best_iterate_path(args.out).unlink(missing_ok=True)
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

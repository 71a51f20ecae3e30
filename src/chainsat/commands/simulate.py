"""``chainsat simulate MODEL.toml``: integrate the planar equations, write NetCDF/CSV and Fig. 3.

Exit status: 0 complete; 1 the run and its files are complete but an extra report failed
(its error is printed, the other reports still run); 2 bad input, output paths included
(checked before computing; nothing is written); 3 the integration failed (the part computed is
written, marked ``complete = 0``); 5 a requested file could not be written after the run (the
result is kept in a ``chainsat-rescued-*.nc`` file named in the message); 130 interrupted by
Ctrl-C, 143 by SIGTERM (the part computed is written, marked incomplete). The requested files
are written before the summary and the extra reports, so no report can lose a run. Every file
is written completely or not at all (temporary name, then rename).
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics.system import PLANAR_MODELS as MODELS
from ..errors import ModelError, SimulationError
from ..io.model_file import load
from ..io.outputs import EXIT_OUTPUT, Output, check_outputs, write_outputs
from ..simulation.options import METHOD_NAMES, Inputs, OutputTimes, Solver
from . import _types
from ._overrides import with_eccentricity
from ._types import (
    eccentricity,
    floats,
    orbits,
    tolerance,
)

if TYPE_CHECKING:
    from ..simulation import SimulationResult

_floats = floats  # comma-separated numbers, checked item by item


def simulate(*args, **kwargs):
    """:func:`chainsat.simulate`, imported on first use (SciPy stays out of ``--help``)."""
    from ..simulation import simulate as run

    return run(*args, **kwargs)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``simulate`` subcommand."""
    p = sub.add_parser(
        "simulate", help="integrate the equations of motion (time response, Fig. 3)",
        description="Integrate the attitude equations from the model file's initial "
                    "conditions (or those given here) and write the result: the paper's planar "
                    "chain, or in three dimensions (roll, pitch, yaw) for trees, ball joints, "
                    "skew hinges, eccentric orbits and --3d.")
    p.add_argument("model", help="TOML model file")
    p.add_argument("--orbits", type=orbits, default=10.0,
                   help="duration in orbits (10)")
    p.add_argument("--eccentricity", type=eccentricity, metavar="E",
                   help="orbit eccentricity, 0 <= E < 1, in place of the model file's (the "
                        "file's orbit size keeps its meaning); E > 0 runs the "
                        "three-dimensional model")
    p.add_argument("--model", "--dynamics", dest="dynamics", choices=MODELS, default="exact",
                   help="paper: Eq. (45), no quadratic-rate terms; exact: all rate terms, "
                        "gravity gradient; inverse-square: point-mass field at each body's "
                        "true position; linear: Eq. (57). Default exact.")
    p.add_argument("--3d", dest="three_d", action="store_true",
                   help="integrate the three-dimensional model (roll, pitch, yaw) even for a "
                        "planar model; it is the default whenever the model is not planar")
    p.add_argument("--out", metavar="FILE.nc", help="write the full result as NetCDF")
    p.add_argument("--csv", metavar="FILE.csv", help="write the result as CSV")
    p.add_argument("--plot", metavar="FIG.png", help="write a figure laid out like Fig. 3")
    ic = p.add_argument_group(
        "initial conditions (replace the file's [initial] table; an omitted part is zero)")
    angles = ic.add_mutually_exclusive_group()
    angles.add_argument("--phi", metavar="ANGLES",
                        help="angles with units, as for maneuver --to: one per body "
                             "(2.5deg,2.5deg,...) or NAME=VALUE pairs (phi0=2.5deg,B3=0.1rad; "
                             "the others zero)")
    angles.add_argument("--phi-deg", type=_floats, metavar="A,B,...",
                        help="angles in deg, one per body (same as --phi with deg)")
    angles.add_argument("--phi-rad", type=_floats, metavar="A,B,...",
                        help="angles in rad, one per body (same as --phi with rad)")
    rates = ic.add_mutually_exclusive_group()
    rates.add_argument("--dphi-dtheta", type=_floats, metavar="A,B,...",
                       help="rates d/dtheta (dimensionless, theta = Omega t)")
    rates.add_argument("--dphi-rad-s", type=_floats, metavar="A,B,...", help="rates, rad/s")
    ic.add_argument("--angles", choices=("relative", "absolute"), default="relative",
                    help="the given angles/rates are relative (hinge angles, Eq. 47) or "
                         "absolute (from the local vertical, phi_0p); default relative")
    inputs = p.add_argument_group("constant torques (N m)")
    inputs.add_argument("--body-torque", type=_floats, metavar="G0,G1,...",
                        help="external torque G_E^p on each body (three-dimensional model: "
                             "x, y, z in body axes for each body in turn)")
    inputs.add_argument("--hinge-torque", type=_floats, metavar="H1,...,HN",
                        help="hinge torques G_H^(n-1,n) on B_n (reaction on B_(n-1)), one per "
                             "hinge (three-dimensional model: one per hinge degree of freedom)")
    num = p.add_argument_group("integrator")
    num.add_argument("--rtol", type=tolerance, default=1e-10,
                     help="relative tolerance (1e-10)")
    num.add_argument("--atol", type=_types.absolute_tolerance, default=1e-12,
                     help="absolute tolerance, rad and rad per radian of orbit (1e-12)")
    num.add_argument("--method", choices=list(METHOD_NAMES), default="DOP853")
    num.add_argument("--samples-per-orbit", type=_types.samples_per_orbit, default=200)
    num.add_argument("--backend", choices=("auto", "scipy", "compiled"), default="auto",
                     help="auto (default): compiled for exact/paper with DOP853 and constant "
                          "torques, else scipy")
    num.add_argument("--formulation", choices=("auto", "recursive", "dense"), default="auto",
                     help="compiled backend: O(N) recursion or O(N^2) dense form (auto)")
    num.add_argument("--paper-route", choices=("lagrange", "literal"), default="lagrange",
                     help="for --model paper: fast equivalent form or Eq. (45) literally")
    num.add_argument("--linear-solution", choices=("integrate", "modal"), default="integrate",
                     help="for --model linear: integrate, or closed-form modal superposition")
    rep = p.add_argument_group("extra reports (printed after the summary)")
    rep.add_argument("--spectrum", type=_types.count, metavar="K", default=0,
                     help="the K strongest spectral lines of each body's phi_0p, cycles/orbit")
    rep.add_argument("--band", type=_floats, metavar="LO,HI",
                     help="largest spectral amplitude of each body's phi_0p between LO and HI "
                          "cycles/orbit")
    rep.add_argument("--terms", action="store_true",
                     help="size of the quadratic-rate terms (dropped by the paper model) "
                          "relative to the kept terms along the trajectory")
    rep.add_argument("--hinge-loads", action="store_true",
                     help="peak hinge constraint forces, Eq. (31) vs Newton-Euler; also "
                          "puts them in --out for chains of any size (by default only up to "
                          "12 bodies)")
    rep.add_argument("--compare", choices=MODELS, metavar="MODEL",
                     help="also run MODEL from the same state and print the differences")
    p.add_argument("--json", action="store_true",
                   help="print the summary and the extra reports as one JSON document")
    bar = num.add_mutually_exclusive_group()
    bar.add_argument("--progress", dest="progress", action="store_true", default=None,
                     help="always show the progress bar (default: only on a terminal)")
    bar.add_argument("--no-progress", dest="progress", action="store_false")
    p.set_defaults(func=run)


def _initial(args: argparse.Namespace, names: list[str]
             ) -> tuple[np.ndarray | None, np.ndarray | None, str]:
    from ..units import parse_angles

    n = len(names)
    phi = rate = None
    unit = "dtheta"
    if getattr(args, "phi", None) is not None:
        phi = np.zeros(n)
        for k, value in parse_angles("--phi", args.phi, names).items():
            phi[k] = value
    for flag, value, scale in (("--phi-deg", args.phi_deg, math.pi / 180.0),
                               ("--phi-rad", args.phi_rad, 1.0)):
        if value is not None:
            if len(value) != n:
                raise ModelError(flag, value, f"need one value per body ({n})")
            phi = np.array(value) * scale
    for flag, value, u in (("--dphi-dtheta", args.dphi_dtheta, "dtheta"),
                           ("--dphi-rad-s", args.dphi_rad_s, "rad/s")):
        if value is not None:
            if len(value) != n:
                raise ModelError(flag, value, f"need one value per body ({n})")
            rate, unit = np.array(value), u
    if phi is not None and rate is None:
        rate = np.zeros(n)
    if rate is not None and phi is None:
        phi = np.zeros(n)
    return phi, rate, unit


def _torques(args: argparse.Namespace, n: int) -> tuple[np.ndarray | None, np.ndarray | None]:
    body = hinge = None
    if args.body_torque is not None:
        if len(args.body_torque) != n:
            raise ModelError("--body-torque", args.body_torque, f"need one value per body ({n})")
        body = np.array(args.body_torque)
    if args.hinge_torque is not None:
        if len(args.hinge_torque) != n - 1:
            raise ModelError("--hinge-torque", args.hinge_torque,
                             f"need one value per hinge ({n - 1})")
        hinge = np.concatenate([[0.0], args.hinge_torque])
    return body, hinge


def energy_report(res: SimulationResult) -> list[str]:
    """What the Jacobi integral h did, in the terms that apply to the run.

    With inputs or hinge dampers (h is not meant to be conserved): the energy balance, the
    change of h against the work they did, and its residual. Without: the drift of h, as a
    fraction of the excitation energy if there is any, else in J.
    """
    if res.does_work:
        bal = res.energy_balance()
        lines = [f"energy balance (inputs or dampers do work; h is not conserved): "
                 f"h(end) - h(0) = {bal.delta_h[-1]:.4e} J, work done = {bal.work[-1]:.4e} J "
                 f"(inputs {bal.work_inputs[-1]:.4e} J, dampers {bal.work_dampers[-1]:.4e} J)"]
        rel = bal.relative_residual
        if np.isfinite(rel):
            text = (f"energy balance residual max|h - h(0) - work|: {rel:.3e} of "
                    f"max(|h - h(0)|, |work|) = {bal.scale:.3e} J")
        else:
            text = (f"energy balance residual max|h - h(0) - work|: {bal.max_residual:.3e} J "
                    "(no energy was exchanged to compare it with)")
        if res.model == "paper":
            text += "; includes the paper model's own non-conservation of h"
        return [*lines, text]
    rel = res.jacobi_drift()
    if np.isfinite(rel):
        return [f"Jacobi integral drift: {rel:.3e} of the excitation energy "
                f"({res.excitation_energy:.4e} J)"]
    return [f"Jacobi integral drift: {res.jacobi_drift(relative=False):.3e} J (absolute: the "
            f"run starts at rest in equilibrium, so there is no excitation energy, "
            f"h(0) - h_eq = {res.excitation_energy:.3e} J)"]


def summary(res: SimulationResult) -> str:
    """A short report: peaks per body and the Jacobi drift or energy balance."""
    names = res.spacecraft.body_names
    lines = [f"model: {res.model}, {res.orbits[-1]:.4g} orbits, {len(res.t)} samples, "
             f"status: {res.status}",
             f"{'body':<8}{'max|phi_0p| deg':>17}{'max|phi_p| deg':>16}"
             f"{'max|dphi_0p/dtheta|':>21}{'max|dphi_p/dtheta|':>20}"]
    for j, b in enumerate(names):
        lines.append(f"{b:<8}{np.max(np.abs(res.phi_abs_deg[:, j])):>17.4f}"
                     f"{np.max(np.abs(np.degrees(res.phi[:, j]))):>16.4f}"
                     f"{np.max(np.abs(res.dphi_abs_dtheta[:, j])):>21.4f}"
                     f"{np.max(np.abs(res.dphi[:, j])) / res.omega:>20.4f}")
    lines += energy_report(res)
    return "\n".join(lines)


def spectrum_report(res: SimulationResult, count: int) -> str:
    """The strongest lines of each body's phi_0p (Hann window, zero padding)."""
    lines = [f"spectral lines of phi_0p (cycles/orbit: amplitude deg), {count} per body, "
             f"resolution ~{2.0 / res.orbits[-1]:.3g} cycles/orbit:"]
    for b, peaks in zip(res.spacecraft.body_names, res.spectrum_peaks(count), strict=True):
        lines.append(f"{b:<8}" + "  ".join(f"{f:.4f}: {a:.3f}" for f, a in peaks))
    return "\n".join(lines)


def band_report(res: SimulationResult, band: list[float]) -> str:
    """Largest spectral amplitude per body in a frequency band, against its strongest line."""
    from ..simulation.analysis import band_amplitude

    _check_band(band)
    amp = band_amplitude(res, band[0], band[1])
    top = [peaks[0][1] if peaks else 0.0 for peaks in res.spectrum_peaks(1)]
    lines = [f"largest amplitude of phi_0p between {band[0]:g} and {band[1]:g} cycles/orbit "
             "(deg; in brackets: fraction of the body's strongest line):"]
    lines += [f"{b:<8}{a:.4f}  " + (f"({a / t:.2e})" if t > 0 else "(no spectral line: phi_0p "
                                    "is constant)")
              for b, a, t in zip(res.spacecraft.body_names, amp, top, strict=True)]
    return "\n".join(lines)


def _check_band(band: list[float] | None) -> None:
    if band is not None and (len(band) != 2 or not 0.0 <= band[0] < band[1]):
        raise ModelError("--band", band, "must be LO,HI with 0 <= LO < HI (cycles/orbit)")


def terms_report(res: SimulationResult) -> str:
    """How large the centripetal (quadratic-rate) terms are against the kept terms."""
    terms = res.rate_terms()
    rms = {k: float(np.sqrt(np.mean(v**2))) for k, v in terms.items()}
    lines = ["terms of M theta'' + gyroscopic + quadratic + gravity = Q along the trajectory "
             "(RMS over samples and bodies, N m):"]
    lines += [f"  {k:<11}{v:.4e}" for k, v in rms.items()]
    if res.n == 1:
        # P'(theta) couples different bodies only: one body has neither rate term
        lines.append("  one body: no relative rates, so no gyroscopic or quadratic-rate terms; "
                     "the paper and exact models coincide")
        return "\n".join(lines)
    for ref in ("inertia", "gravity", "gyroscopic"):
        q = res.quadratic_term_ratio(ref)
        if rms[ref] == 0.0 or not np.any(np.isfinite(q)):
            lines.append(f"  |quadratic| / |{ref}|: n/a (the {ref} terms are zero along the "
                         "trajectory)")
            continue
        lines.append(f"  |quadratic| / |{ref}|: max {np.nanmax(q):.3e}, median "
                     f"{np.nanmedian(q):.3e}, RMS ratio {rms['quadratic'] / rms[ref]:.3e}")
    return "\n".join(lines)


def hinge_report(res: SimulationResult) -> str:
    """Peak hinge constraint force per hinge, and what Eq. (31) leaves out."""
    if res.n == 1:
        return "one body: no hinges, so no hinge loads"
    F, F31 = res.hinge_force_newton_euler, res.hinge_force_eq31
    lines = [f"{'hinge':<8}{'max|F| N (Newton-Euler)':>26}{'max|F - F_Eq31| N':>20}"]
    for j, h in enumerate(res.hinge_names):
        lines.append(f"{h:<8}{np.max(np.linalg.norm(F[:, j], axis=1)):>26.4e}"
                     f"{np.max(np.linalg.norm(F[:, j] - F31[:, j], axis=1)):>20.4e}")
    lines.append("(the difference is the centripetal term -sum_n m_n sum_k theta_k'^2 R_k v_nk "
                 "that Eq. 31 omits, as the paper model does)")
    return "\n".join(lines)


def compare_report(res: SimulationResult, other: SimulationResult) -> str:
    """Largest differences of phi_0p and of the peaks between two runs."""
    d = np.max(np.abs(other.phi_abs_deg - res.phi_abs_deg), axis=0)
    peak = np.max(np.abs(res.phi_abs_deg), axis=0)
    peak_o = np.max(np.abs(other.phi_abs_deg), axis=0)
    lines = [f"{other.model} vs {res.model}:",
             f"{'body':<8}{'max|diff phi_0p| deg':>22}{'peak ' + other.model:>16}"
             f"{'peak ' + res.model:>16}"]
    for j, b in enumerate(res.spacecraft.body_names):
        lines.append(f"{b:<8}{d[j]:>22.4f}{peak_o[j]:>16.4f}{peak[j]:>16.4f}")
    return "\n".join(lines)


def summary_dict(res: SimulationResult) -> dict:
    """The summary as a JSON-ready dict: run status, peaks per body, energy diagnostics."""
    names = res.spacecraft.body_names
    doc: dict = {"model": res.spacecraft.name, "dynamics": res.model,
                 "three_dimensional": False, "status": res.status,
                 "complete": res.complete, "message": res.message,
                 "orbits": float(res.orbits[-1]) if res.t.size else 0.0, "samples": len(res.t),
                 "bodies": {}}
    m = res._valid()
    peaks = _peaks(res, m)  # the keys every run has (pitch is phi_0p), then the paper's
    for j, b in enumerate(names):
        doc["bodies"][b] = {
            **_peak_keys(peaks[j]),
            "max_abs_phi_0p_deg": float(np.max(np.abs(res.phi_abs_deg[:, j]))),
            "max_abs_phi_p_deg": float(np.max(np.abs(np.degrees(res.phi[:, j])))),
            "max_abs_dphi_0p_dtheta": float(np.max(np.abs(res.dphi_abs_dtheta[:, j]))),
            "max_abs_dphi_p_dtheta": float(np.max(np.abs(res.dphi[:, j])) / res.omega)}
    if res.does_work:
        bal = res.energy_balance()
        doc["energy_balance"] = {"delta_h_J": float(bal.delta_h[-1]),
                                 "work_J": float(bal.work[-1]),
                                 "work_inputs_J": float(bal.work_inputs[-1]),
                                 "work_dampers_J": float(bal.work_dampers[-1]),
                                 "max_residual_J": bal.max_residual,
                                 "relative_residual": _finite_or_none(bal.relative_residual)}
    else:
        doc["jacobi_drift"] = {"relative": _finite_or_none(res.jacobi_drift()),
                               "absolute_J": res.jacobi_drift(relative=False),
                               "excitation_energy_J": res.excitation_energy}
    return doc


def _finite_or_none(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def _json_reports(args: argparse.Namespace, res: SimulationResult, sc) -> dict:
    """The extra reports asked for, as data (the text reports show the same numbers)."""
    from ..simulation.analysis import band_amplitude

    names = res.spacecraft.body_names
    out: dict = {}
    if args.spectrum:
        out["spectrum_cycles_per_orbit_deg"] = {
            b: [[float(f), float(a)] for f, a in peaks]
            for b, peaks in zip(names, res.spectrum_peaks(args.spectrum), strict=True)}
    if args.band:
        amp = band_amplitude(res, args.band[0], args.band[1])
        out["band"] = {"low_cycles_per_orbit": args.band[0],
                       "high_cycles_per_orbit": args.band[1],
                       "max_amplitude_deg": dict(zip(names, amp.tolist(), strict=True))}
    if args.terms:
        out["terms_rms_N_m"] = {k: float(np.sqrt(np.mean(v**2)))
                                for k, v in res.rate_terms().items()}
    if args.hinge_loads and res.n > 1:
        out["hinge_loads"] = spatial_hinge_dict(res)  # the keys every run has
        F, F31 = res.hinge_force_newton_euler, res.hinge_force_eq31
        out["hinge_loads_N"] = {
            h: {"max_force_newton_euler": float(np.max(np.linalg.norm(F[:, j], axis=1))),
                "max_difference_eq31": float(np.max(np.linalg.norm(F[:, j] - F31[:, j],
                                                                    axis=1)))}
            for j, h in enumerate(res.hinge_names)}
    if args.compare and res.complete:
        other = _rerun(args, sc, res, args.compare)
        d = np.max(np.abs(other.phi_abs_deg - res.phi_abs_deg), axis=0)
        out["compare"] = {"model": args.compare,
                          "max_abs_difference_phi_0p_deg": dict(zip(names, d.tolist(),
                                                                    strict=True))}
    return out


def _requested(args: argparse.Namespace) -> list[tuple[str, str | None, str]]:
    return [("--out", args.out, "netcdf"), ("--csv", getattr(args, "csv", None), "csv"),
            ("--plot", args.plot, "figure")]


def _write(args: argparse.Namespace, res) -> tuple[list[dict[str, str]], str | None]:
    """Write the requested files; if one fails, keep the run in a rescue file (io.outputs).

    Returns the ``--json`` file records and None, or the one-line failure message.
    """
    from ..io.netcdf import format_name
    from ._output import figure_format, file_record

    loads = True if getattr(args, "hinge_loads", False) else None

    def netcdf(path: str) -> str:
        if loads is None:
            return format_name(res.to_netcdf(path))
        return format_name(res.to_netcdf(path, hinge_loads=loads))

    def csv(path: str) -> str:
        res.to_csv(path)
        return "CSV"

    def figure(path: str) -> str:
        res.plot(path)
        return figure_format(path)

    outputs = []
    if args.out:
        outputs.append(Output("--out", args.out, "netcdf", netcdf))
    if getattr(args, "csv", None):
        outputs.append(Output("--csv", args.csv, "csv", csv))
    if args.plot:
        outputs.append(Output("--plot", args.plot, "figure", figure))
    if not outputs:
        return [], None
    done, failure = write_outputs(outputs, netcdf)
    return [file_record(path, fmt) for path, fmt in done], failure


def _report(name: str, make) -> bool:
    """Print one report; on failure print why (the run is already written). True if printed."""
    try:
        print(make())
    except Exception as err:  # an optional report must not end the command
        sys.stdout.flush()
        print(f"chainsat: error: the {name} report failed ({type(err).__name__}: {err}); "
              "the run and the requested files are not affected", file=sys.stderr)
        return False
    return True


def _initial_state(args: argparse.Namespace, sc):
    """The initial state the command line gives (--phi, --dphi, --angles), or None."""
    from ..simulation.integrate import _given_state

    phi0, dphi0, unit = _initial(args, sc.body_names)
    return _given_state(sc, phi0, dphi0, args.angles == "absolute", unit)


def _inputs(args: argparse.Namespace, sc) -> dict:
    """The simulate() arguments the command line gives: output times, initial state, torques
    and the solver's method and tolerances."""
    body, hinge = _torques(args, sc.n_bodies)
    return dict(times=OutputTimes(args.orbits, args.samples_per_orbit),
                initial=_initial_state(args, sc), inputs=Inputs(body, hinge),
                solver=Solver(args.method, args.rtol, args.atol))


def _rerun(args: argparse.Namespace, sc, res: SimulationResult, model: str) -> SimulationResult:
    """The same run with another model (for --compare)."""
    return simulate(sc, model=model, progress=args.progress, **_inputs(args, sc))


def run(args: argparse.Namespace) -> int:
    """Load, simulate, write, report; see the module docstring for the exit status."""
    sc = with_eccentricity(load(args.model), args.eccentricity)
    if sc.needs_3d or args.three_d:
        return _run_spatial(args, sc)
    inputs = _inputs(args, sc)
    _check_band(args.band)
    check_outputs(_requested(args))
    status = 0
    try:
        inputs["solver"] = replace(inputs["solver"], backend=args.backend,
                                   formulation=args.formulation)
        res = simulate(sc, model=args.dynamics, progress=args.progress,
                       paper_route=args.paper_route, linear_solution=args.linear_solution,
                       **inputs)
    except SimulationError as err:
        res = err.partial
        if res is None:
            raise
        print(f"chainsat: error: {err}", file=sys.stderr)
        status = 3
    if status == 0 and not res.complete:
        print(f"chainsat: {res.message}", file=sys.stderr)
        status = 130
    # The files first: whatever a report does afterwards, the run is on disk.
    from ._output import wrote

    written, failure = _write(args, res)
    for record in written:
        wrote(record["path"], record["format"], res.complete)
    if failure:
        print(f"chainsat: error: {failure}", file=sys.stderr)
        status = EXIT_OUTPUT
    if args.json:
        import json

        def document() -> str:
            doc = summary_dict(res)
            doc["files"] = written
            doc.update(_json_reports(args, res, sc))
            return json.dumps(doc, indent=2)

        ok = _report("--json", document)
        return 1 if status == 0 and not ok else status
    ok = _report("summary", lambda: summary(res))
    reports = []
    if args.spectrum:
        reports.append(("--spectrum", lambda: spectrum_report(res, args.spectrum)))
    if args.band:
        reports.append(("--band", lambda: band_report(res, args.band)))
    if args.terms:
        reports.append(("--terms", lambda: terms_report(res)))
    if args.hinge_loads:
        reports.append(("--hinge-loads", lambda: hinge_report(res)))
    if args.compare and res.complete:
        def compare() -> str:
            return compare_report(res, _rerun(args, sc, res, args.compare))

        reports.append(("--compare", compare))
    for name, make in reports:
        ok = _report(name, make) and ok
    if status == 0 and not ok:
        status = 1
    return status


def _run_spatial(args: argparse.Namespace, sc) -> int:
    """The three-dimensional run: same flags for time, solver, initial angles and files."""
    if args.dynamics not in ("exact", "inverse-square", "linear"):
        raise ModelError("--model", args.dynamics, "is planar (the paper's Eq. 45); this run is "
                         "three-dimensional: exact, inverse-square or linear")
    for flag, value in (("--csv", args.csv), ("--compare", args.compare),
                        ("--terms", args.terms), ("--spectrum", args.spectrum),
                        ("--band", args.band)):
        if value:
            raise ModelError(flag, value if not isinstance(value, bool) else "on",
                             "is a report of the planar chain's variables; this run is "
                             "three-dimensional (--out writes its NetCDF file)")
    from ..dynamics.coordinates import StateLayout

    layout = StateLayout.from_spacecraft(sc)
    body = hinge = None
    if args.body_torque is not None:  # three components per body, body axes
        if len(args.body_torque) != 3 * sc.n_bodies:
            raise ModelError("--body-torque", args.body_torque,
                             f"the three-dimensional model needs 3 values per body (x, y, z in "
                             f"body axes): {3 * sc.n_bodies}")
        body = np.reshape(args.body_torque, (sc.n_bodies, 3))
    if args.hinge_torque is not None:  # one per hinge degree of freedom
        names = [n.split("[", 1)[1].replace("]", "") for n in layout.speed_names()[3:]]
        if len(args.hinge_torque) != len(names):
            raise ModelError("--hinge-torque", args.hinge_torque,
                             f"the three-dimensional model needs one value per hinge degree of "
                             f"freedom ({len(names)}: {', '.join(names)})")
        hinge = np.array(args.hinge_torque)
    check_outputs(_requested(args))
    try:
        res = simulate(sc, OutputTimes(args.orbits, args.samples_per_orbit), args.dynamics,
                       initial=_initial_state(args, sc), inputs=Inputs(body, hinge),
                       solver=Solver(args.method, args.rtol, args.atol),
                       progress=args.progress, spatial=True,
                       linear_solution=args.linear_solution)
    except SimulationError as err:
        if err.partial is None:
            raise
        res = err.partial
    status = 0 if res.complete else (130 if res.status == "interrupted" else 3)
    if not res.complete:
        print(f"chainsat: {res.message}", file=sys.stderr)
    from ._output import wrote

    written, failure = _write(args, res)
    for record in written:
        wrote(record["path"], record["format"], res.complete)
    if failure:
        print(f"chainsat: error: {failure}", file=sys.stderr)
        status = EXIT_OUTPUT
    if args.json:
        import json

        def document() -> str:
            doc = spatial_summary_dict(res)
            doc["files"] = written
            if args.hinge_loads and res.n > 1:
                doc["hinge_loads"] = spatial_hinge_dict(res)
            return json.dumps(doc, indent=2)

        ok = _report("--json", document)
        return 1 if status == 0 and not ok else status
    ok = _report("summary", lambda: spatial_summary(res, _does_work(res)))
    if args.hinge_loads:
        ok = _report("--hinge-loads", lambda: spatial_hinge_report(res)) and ok
    return 1 if status == 0 and not ok else status


def _peaks(res, m: int | None = None) -> np.ndarray:
    """(n, 4) largest |pitch|, |roll|, |yaw| (deg) and |omega| / Omega of each body, over the
    first ``m`` samples (default all)."""
    euler = np.max(np.abs(res.euler_deg[:m]), axis=0)
    rate = np.max(np.linalg.norm(res.omega_body[:m], axis=-1), axis=0) / res.omega
    return np.column_stack([euler, rate])


def _peak_keys(peak: np.ndarray) -> dict:
    return {"max_abs_pitch_deg": float(peak[0]), "max_abs_roll_deg": float(peak[1]),
            "max_abs_yaw_deg": float(peak[2]), "max_abs_rate_dtheta": float(peak[3])}


def spatial_summary(res, torques: bool) -> str:
    """The three-dimensional run's short report: peak angles per body and the Jacobi drift."""
    sc = res.spacecraft
    orbit = "" if sc.orbit.is_circular else f", orbit e = {sc.orbit.eccentricity:g}"
    lines = [f"{sc.name}: three-dimensional {res.model} model{orbit}, {res.orbits[-1]:.4g} "
             f"orbits, {len(res.t)} samples, {res.status}",
             f"{'body':<10} {'max |pitch|':>12} {'max |roll|':>11} {'max |yaw|':>10}  "
             "(deg, from F_t)"]
    for name, peak in zip(sc.body_names, _peaks(res), strict=True):
        lines.append(f"{name:<10} {peak[0]:>12.4f} {peak[1]:>11.4f} {peak[2]:>10.4f}")
    if sc.orbit.is_circular:
        why = "torques or dampers act" if torques else ""
        rel = res.jacobi_drift()
        note = f" ({why}: not conserved)" if why else ""
        lines.append(f"Jacobi integral drift: {rel:.3g} of the excitation energy{note}"
                     if np.isfinite(rel) else
                     f"Jacobi integral drift: {res.jacobi_drift(relative=False):.3g} J{note} "
                     "(absolute: the run starts at rest in equilibrium)")
    return "\n".join(lines)


def spatial_summary_dict(res) -> dict:
    """:func:`spatial_summary` as a JSON-ready dict."""
    sc = res.spacecraft
    doc: dict = {"model": sc.name, "dynamics": res.model, "three_dimensional": True,
                 "status": res.status, "complete": res.complete, "message": res.message,
                 "orbits": float(res.orbits[-1]) if res.t.size else 0.0,
                 "samples": len(res.t), "bodies": {}}
    for name, peak in zip(sc.body_names, _peaks(res), strict=True):
        doc["bodies"][name] = _peak_keys(peak)
    if sc.orbit.is_circular:
        doc["jacobi_drift"] = {"relative": _finite_or_none(res.jacobi_drift()),
                               "absolute_J": res.jacobi_drift(relative=False),
                               "excitation_energy_J": res.excitation_energy,
                               "conserved": not _does_work(res)}
    return doc


def _does_work(res) -> bool:
    """Whether applied torques or hinge dampers act (then h is not conserved)."""
    dampers = any(np.any(h.damping_per_dof() > 0) for h in res.spacecraft.hinges)
    torques = any(v is not None and np.any(np.asarray(v) != 0.0)
                  for v in (res.body_torque, res.hinge_torque))
    return bool(dampers or torques)


def spatial_hinge_dict(res) -> dict:
    """Peak force and torque magnitude per hinge (B_(n-1) on B_n), N and N m."""
    loads = res.hinge_loads()
    F = np.max(np.linalg.norm(loads.force, axis=-1), axis=0)
    T = np.max(np.linalg.norm(loads.torque, axis=-1), axis=0)
    return {h: {"max_abs_force_N": float(f), "max_abs_torque_N_m": float(t)}
            for h, f, t in zip(loads.hinge_names, F, T, strict=True)}


def spatial_hinge_report(res) -> str:
    """Peak hinge force and torque per hinge (constraint plus applied, springs, dampers)."""
    if res.n == 1:
        return "one body: no hinges, so no hinge loads"
    lines = [f"{'hinge':<16}{'max|F| N':>14}{'max|T| N m':>14}"]
    for h, peak in spatial_hinge_dict(res).items():
        lines.append(f"{h:<16}{peak['max_abs_force_N']:>14.4e}"
                     f"{peak['max_abs_torque_N_m']:>14.4e}")
    lines.append("(what B(n-1) exerts on Bn at On: the force and the torque about On, constraint "
                 "plus applied torque, springs and dampers)")
    return "\n".join(lines)

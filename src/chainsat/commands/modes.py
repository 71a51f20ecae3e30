"""``chainsat modes MODEL.toml``: linear mass/stiffness matrices and the modal table."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from ..errors import ModelError
from ..io.model_file import load
from ..linear import linearize
from ._overrides import with_eccentricity
from ._types import eccentricity, positive_int


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``modes`` subcommand."""
    p = sub.add_parser("modes", help="linear model and modal analysis (cycles per orbit)")
    p.add_argument("model", help="TOML model file")
    p.add_argument("--eccentricity", type=eccentricity, metavar="E",
                   help="orbit eccentricity, 0 <= E < 1, in place of the model file's (the "
                        "file's orbit size keeps its meaning), as in simulate and stability"
                        "; E > 0 has no modes (the vertical is no equilibrium): "
                        "chainsat stability gives the periodic solution instead")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--3d", dest="three_d", action="store_true",
                   help="the three-dimensional modes (roll, pitch, yaw) even for a planar model; "
                        "they are the default whenever the model is not planar")
    p.add_argument("--lowest", type=positive_int, default=10, metavar="K",
                   help=f"chains of more than {SPARSE_ABOVE} bodies: the K lowest modes from "
                        "the sparse banded eigenproblem (10)")
    p.add_argument("--all", dest="dense", action="store_true",
                   help="the full dense modal table for any size (the time it will take is "
                        "printed first for long chains)")
    p.set_defaults(func=run)


#: Above this many bodies ``modes`` solves the sparse banded eigenproblem for the lowest
#: modes instead of the dense analysis (which takes ~11 s at 200 bodies, ~43 s at 500).
SPARSE_ABOVE = 100


def dense_seconds(n: int) -> float:
    """Rough time of the dense modal analysis of n bodies, s (fit to 11 s at 200 bodies and
    43 s at 500 on a 2-core box; grows like n^1.5 there)."""
    return 43.0 * (n / 500.0) ** 1.5


def sparse_report(sc, k: int) -> tuple[str, dict]:
    """The k lowest modes of a long chain by :func:`chainsat.fast.lowest_modes`."""
    from ..fast import lowest_modes
    from ..linear import equilibrium

    arrays = sc.arrays
    n = arrays.n
    k = min(k, n - 1)
    vertical = not (np.any(arrays.l[:, 1]) or np.any(arrays.c[:, 1])
                    or np.any(arrays.Ip[:, 0, 1]))
    phi_eq = np.zeros(n) if vertical else equilibrium(sc)
    theta = np.cumsum(phi_eq)  # T phi of Eq. (47), without the (n, n) matrix T
    res = lowest_modes(arrays, k, theta)
    omega = sc.orbit.rate
    lines = [
        f"model: {sc.name}  ({n} bodies, total mass {sc.total_mass:g} kg)",
        f"orbit: {sc.orbit.kind} = {sc.orbit.value:g}  ->  Omega = {omega:.6e} rad/s, "
        f"period = {sc.orbit.period:.2f} s",
        "",
        f"the {k} lowest modes (undamped) from the sparse banded eigenproblem, O(N); "
        f"--all gives the full dense table (about {dense_seconds(n):.0f} s for {n} bodies)",
        f"{'mode':>4} {'cyc/orbit':>12} {'rad/s':>12} {'period s':>12}",
    ]
    for j, ev in enumerate(res.eigenvalues):
        if ev < 0:
            lines.append(f"{j + 1:>4} divergent (eigenvalue {ev:.4g} Omega^2)")
            continue
        f = float(np.sqrt(ev))
        period = 2 * np.pi / (f * omega) if f > 0 else np.inf
        lines.append(f"{j + 1:>4} {f:>12.6f} {f * omega:>12.5e} {period:>12.1f}")
    stable = bool(res.eigenvalues[0] >= 0)
    lines += ["", "stability: " + ("the lowest mode is not divergent: stable (undamped)" if stable
                                   else "UNSTABLE: a divergent mode")]
    doc = {"model": sc.name, "method": "sparse", "modes": k,
           "eigenvalues_over_omega2": res.eigenvalues.tolist(),
           "cycles_per_orbit": res.cycles_per_orbit.tolist(), "stable": stable,
           "phi_eq_deg": np.degrees(phi_eq).tolist()}
    return "\n".join(lines), doc


def _matrix(title: str, names: list[str], a: np.ndarray, fmt: str = "{:>12.4f}") -> str:
    head = " " * 8 + "".join(f"{n:>12}" for n in names)
    rows = [f"{n:<8}" + "".join(fmt.format(x) for x in row) for n, row in zip(names, a,
                                                                              strict=True)]
    return "\n".join([title, head, *rows])


def report(sc, lin, res) -> str:
    """The human-readable modal report."""
    names = sc.body_names
    out = [
        f"model: {sc.name}  ({sc.n_bodies} bodies, total mass {sc.total_mass:g} kg)",
        f"orbit: {sc.orbit.kind} = {sc.orbit.value:g}  ->  Omega = {sc.orbit.rate:.6e} rad/s, "
        f"period = {sc.orbit.period:.2f} s ({sc.orbit.period / 60:.3f} min), "
        f"radius = {sc.orbit.radius / 1e3:.1f} km",
        "",
        _matrix("mass matrix M = I'^33 (Eq. 46), kg m^2, relative angles phi_p:", names, lin.M),
        "",
        _matrix("stiffness K (Eq. 55, dimensionless-rate form; physical = 3 Omega^2 K), "
                "kg m^2:", names, lin.K_paper),
    ]
    if np.any(lin.phi_eq != 0):
        out += ["", "linearized about the equilibrium phi_deg = "
                + np.array2string(np.degrees(lin.phi_eq), precision=4)]
    out += ["", "modes (lowest first; damped values include hinge dampers and gyroscopic terms):",
            f"{'mode':>4} {'cyc/orbit':>10} {'damped':>10} {'zeta':>8} {'rad/s':>12} "
            f"{'period s':>10}  kinetic-energy share per body"]
    out.append(" " * 60 + " ".join(f"{n:>6}" for n in names))
    growth = res.growth_rate_per_orbit
    for k in range(lin.n):
        shares = " ".join(f"{100 * s:5.1f}%" for s in res.energy_share[k])
        if res.kinds[k] == "divergent":
            efold = 1.0 / (2 * np.pi * growth[k])
            freq = f"{'divergent, e-folds in ' + format(efold, '.3g') + ' orbits':<56}"
            out.append(f"{k + 1:>4} {freq}  {shares}")
            continue
        if res.kinds[k] == "neutral":
            out.append(f"{k + 1:>4} {'neutral, no restoring torque':<56}  {shares}")
            continue
        zeta = round(float(res.damping_ratio[k]), 4) + 0.0  # no "-0.0000" for round-off
        out.append(f"{k + 1:>4} {res.cycles_per_orbit[k]:>10.5f} "
                   f"{res.damped_cycles_per_orbit[k]:>10.5f} {zeta:>8.4f} "
                   f"{res.rad_per_s[k]:>12.5e} {res.period_s[k]:>10.1f}  {shares}")
    out += ["", "mode shapes, absolute angles phi_0p (columns: modes, largest relative entry 1):"]
    out.append(" " * 8 + "".join(f"{k + 1:>10}" for k in range(lin.n)))
    for j, n in enumerate(names):
        out.append(f"{n:<8}" + "".join(f"{x:>10.4f}" for x in res.shapes_absolute[j]))
    out += ["", "mode shapes, relative angles phi_p:"]
    for j, n in enumerate(names):
        out.append(f"{n:<8}" + "".join(f"{x:>10.4f}" for x in res.shapes[j]))
    out += ["", f"stability: {res.verdict()}"]
    return "\n".join(out)


def spatial_report(sc, lin, res) -> str:
    """The human-readable report of the three-dimensional modes."""
    from ..rotations import quat_to_euler321

    att = np.degrees(quat_to_euler321(lin.state_eq[0:4]))
    out = [
        f"three-dimensional modes of {sc.name} ({sc.n_bodies} bodies, {lin.n} degrees of "
        f"freedom; Omega = {sc.orbit.rate:.6e} rad/s, period {sc.orbit.period:.2f} s)",
        f"equilibrium: {sc.body_names[0]} pitch/roll/yaw = "
        f"[{', '.join(f'{x + 0.0:.4f}' for x in att)}] deg"
        + (f", hinge coordinates = [{', '.join(f'{x:.4f}' for x in np.degrees(lin.phi_eq))}] "
           "deg" if lin.n > 3 else ""),
        "coordinates: " + ", ".join(lin.dof_names),
        "",
        "frequencies are the damped ones (what the motion shows; 0 for an overdamped or "
        "divergent mode)",
        f"{'mode':>4} {'cyc/orbit':>10} {'rad/s':>11} {'Hz':>10} {'period s':>10} {'zeta':>8} "
        f"{'growth/rad':>10} {'kind':>12} {'motion':>9}  kinetic-energy share per body",
        " " * 95 + " ".join(f"{n:>6}" for n in sc.body_names),
    ]
    omega = sc.orbit.rate
    for k in range(lin.n):
        shares = " ".join(f"{100 * s:5.1f}%" for s in res.energy_share[k])
        zeta = ("" if np.isnan(res.damping_ratio[k])
                else f"{round(res.damping_ratio[k], 4) + 0.0:.4f}")  # no "-0.0000"
        f = float(res.damped_cycles_per_orbit[k])
        rad = f * omega
        period = f"{2 * np.pi / rad:>10.1f}" if rad > 0 else f"{'-':>10}"
        out.append(f"{k + 1:>4} {f:>10.5f} {rad:>11.4e} {rad / (2 * np.pi):>10.3e} {period} "
                   f"{zeta:>8} {res.growth[k]:>10.3g} {res.kinds[k]:>12} {res.labels[k]:>9}  "
                   f"{shares}")
    out += ["", "mode shapes (magnitude of each complex entry, largest entry 1):"]
    out.append(" " * 22 + "".join(f"{k + 1:>10}" for k in range(lin.n)))
    for j, name in enumerate(lin.dof_names):
        out.append(f"{name:<22}" + "".join(f"{abs(x):>10.4f}" for x in res.complex_shapes[j]))
    out += ["", f"stability: {res.verdict()}"]
    return "\n".join(out)


def run(args: argparse.Namespace) -> int:
    """Load, check, linearize and print."""
    sc = with_eccentricity(load(args.model), args.eccentricity)
    if not sc.orbit.is_circular:
        raise ModelError("orbit.eccentricity", sc.orbit.eccentricity,
                         "on an eccentric orbit the vertical is no equilibrium and there are no "
                         "modes; chainsat stability on the same model"
                         + (f" with --eccentricity {args.eccentricity:g}" if args.eccentricity
                            else "") + " finds its periodic solution and Floquet multipliers")
    spatial_only = sc.needs_3d
    if (sc.n_bodies > SPARSE_ABOVE and not args.dense and not args.three_d
            and not spatial_only):
        text, doc = sparse_report(sc, args.lowest)
        print(json.dumps(doc, indent=2) if args.json else text)
        return 0
    if sc.n_bodies > SPARSE_ABOVE:
        print(f"chainsat: the dense modal analysis of {sc.n_bodies} bodies takes about "
              f"{dense_seconds(sc.n_bodies):.0f} s", file=sys.stderr, flush=True)
    lin = linearize(sc, spatial=spatial_only)
    res = lin.modes()
    lin3 = res3 = None
    if spatial_only or args.three_d:
        lin3 = lin if spatial_only else linearize(sc, spatial=True, warn=False)
        res3 = lin3.modes()
    if args.json:
        doc = res.to_dict()
        doc["model"] = sc.name
        doc["orbit"] = {"rate_rad_s": sc.orbit.rate, "period_s": sc.orbit.period,
                        "radius_m": sc.orbit.radius}
        doc["mass_matrix_kg_m2"] = lin.M.tolist()
        doc["stiffness_K_paper_kg_m2"] = lin.K_paper.tolist()
        doc["stiffness_N_m_per_rad"] = lin.K.tolist()
        doc["phi_eq_deg"] = np.degrees(lin.phi_eq).tolist()
        if res3 is not None:
            # the keys of modes[]: cycles_per_orbit the undamped natural frequency,
            # damped_cycles_per_orbit the oscillation (0 for an overdamped mode)
            doc["modes_3d"] = {
                "cycles_per_orbit": [None if not np.isfinite(x) else float(x)
                                     for x in res3.cycles_per_orbit],
                "damped_cycles_per_orbit": res3.damped_cycles_per_orbit.tolist(),
                "growth_per_rad": res3.growth.tolist(),
                "kind": res3.kinds, "label": res3.labels, "stable": res3.stable,
                "verdict": res3.verdict(), "coordinates": lin3.dof_names,
                "inputs": lin3.input_names,
                "mass_matrix": lin3.M.tolist(), "gyroscopic_matrix": lin3.G.tolist(),
                "damping_matrix": lin3.C.tolist(), "stiffness_matrix": lin3.K.tolist(),
                "equilibrium_state": lin3.state_eq.tolist(),
                "energy_share": res3.energy_share.tolist(),
            }
        print(json.dumps(doc, indent=2))
    elif spatial_only:
        print(spatial_report(sc, lin3, res3))
    else:
        print(report(sc, lin, res))
        if res3 is not None:
            print()
            print(spatial_report(sc, lin3, res3))
    return 0

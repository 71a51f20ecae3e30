"""``chainsat modes MODEL.toml``: linear mass/stiffness matrices and the modal table."""

from __future__ import annotations

import argparse
import json

import numpy as np

from ..dynamics.spatial import modes_3d
from ..io.model_file import load
from ..linear import linearize


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``modes`` subcommand."""
    p = sub.add_parser("modes", help="linear model and modal analysis (cycles per orbit)")
    p.add_argument("model", help="TOML model file")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--3d", dest="three_d", action="store_true",
                   help="also the roll/yaw modes of the three-dimensional chain")
    p.set_defaults(func=run)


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
        if res.eigenvalues[k] < 0:
            efold = 1.0 / (2 * np.pi * growth[k])
            freq = f"{'divergent, e-folds in ' + format(efold, '.3g') + ' orbits':<56}"
            out.append(f"{k + 1:>4} {freq}  {shares}")
            continue
        out.append(f"{k + 1:>4} {res.cycles_per_orbit[k]:>10.5f} "
                   f"{res.damped_cycles_per_orbit[k]:>10.5f} {res.damping_ratio[k]:>8.4f} "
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


def run(args: argparse.Namespace) -> int:
    """Load, check, linearize and print."""
    sc = load(args.model)
    sc.physical_check()
    lin = linearize(sc)
    res = lin.modes()
    if args.json:
        doc = res.to_dict()
        doc["model"] = sc.name
        doc["orbit"] = {"rate_rad_s": sc.orbit.rate, "period_s": sc.orbit.period,
                        "radius_m": sc.orbit.radius}
        doc["mass_matrix_kg_m2"] = lin.M.tolist()
        doc["stiffness_K_paper_kg_m2"] = lin.K_paper.tolist()
        doc["stiffness_N_m_per_rad"] = lin.K.tolist()
        doc["phi_eq_deg"] = np.degrees(lin.phi_eq).tolist()
        if args.three_d:
            freqs, stable3 = modes_3d(sc)
            doc["modes_3d"] = {"cycles_per_orbit": freqs.tolist(), "stable": stable3}
        print(json.dumps(doc, indent=2))
    else:
        print(report(sc, lin, res))
        if args.three_d:
            freqs, stable3 = modes_3d(sc)
            print("\nthree-dimensional chain about the vertical (pitch plane plus roll/yaw), "
                  "cycles per orbit:")
            print("  " + "  ".join(f"{f:.5f}" for f in freqs))
            print("  " + ("no divergent mode" if stable3 else
                          "UNSTABLE: an eigenvalue of the 3-D model has a positive real part"))
    return 0

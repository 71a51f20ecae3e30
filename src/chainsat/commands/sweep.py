"""``chainsat sweep MODEL.toml``: grids and Monte Carlo sets of modes or natural responses."""

from __future__ import annotations

import argparse
import math
import re
import sys

import numpy as np

from ..errors import ModelError
from ..io.model_file import load
from ..io.outputs import EXIT_OUTPUT, Output, check_outputs, write_outputs
from ..sweep import MAX_SWEEP_SAMPLES
from . import _types
from ._types import orbits, seed, tolerance

_LAW = re.compile(r"^\s*(?P<law>[a-z]+)\s*\(\s*(?P<a>[^,()]+)\s*,\s*(?P<b>[^,()]+)\s*\)\s*$")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` subcommand."""
    p = sub.add_parser(
        "sweep", help="grid or Monte Carlo over parameters: stability maps, dispersions",
        description="Run a grid (--grid, repeatable) or a Monte Carlo set (--vary with "
                    "--samples) over model-file fields such as B1.mass_kg, B1.l_m[0], "
                    "B0-B1.stiffness_N_m_per_rad (or hinge[0].stiffness_N_m_per_rad: "
                    "indices count from 0), orbit.altitude_km, initial.phi_deg[0]. "
                    "Results go to one NetCDF file (an xarray Dataset).")
    p.add_argument("model", help="TOML model file")
    p.add_argument("--grid", action="append", default=[], metavar="NAME=START:STOP:COUNT",
                   help="grid axis: evenly spaced values, or NAME=v1,v2,... (repeat for a map)")
    p.add_argument("--vary", action="append", default=[], metavar="NAME=LAW(A,B)",
                   help="Monte Carlo law: uniform(lo,hi), normal(mean,sd), lognormal(mu,sigma)")
    p.add_argument("--samples", type=_types.sweep_samples, default=0,
                   help="Monte Carlo sample count")
    p.add_argument("--seed", type=seed, default=0,
                   help="Monte Carlo seed, 0 to 2**63 - 1 (default 0)")
    p.add_argument("--analysis", choices=["modes", "response", "both", "floquet"],
                   default="modes",
                   help="linear modes (stability), natural response peaks, or the Floquet "
                        "multipliers of the one-orbit periodic solution (eccentric orbits) "
                        "(default modes)")
    resp = p.add_argument_group(
        "natural response (--analysis response, both; the integrator also for floquet)",
        "A sweep runs thousands of integrations, so its defaults are lighter than chainsat "
        "simulate's (10 orbits, 200 samples per orbit, rtol 1e-10). Peaks are maxima over the "
        "output samples: on Table 1 the default grid reads them up to 0.15 % lower than "
        "simulate's would. Give simulate's values to compare with simulate runs. The values "
        "used are recorded in the output file's attributes.")
    resp.add_argument("--orbits", type=orbits, default=5.0,
                      help="response length in orbits (default 5)")
    resp.add_argument("--samples-per-orbit", type=_types.samples_per_orbit, default=100,
                      help="response output points per orbit (default 100; simulate: 200)")
    resp.add_argument("--rtol", type=tolerance, default=1e-9,
                      help="integration rtol (default 1e-9; simulate: 1e-10)")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                   help="run on this Dask scheduler (default: local processes)")
    p.add_argument("--workers", type=_types.workers, default=None,
                   help="local processes, or threads for the response of a planar chain "
                        "(default: cores)")
    p.add_argument("--out", required=True, help="NetCDF output file")
    p.add_argument("--plot", default=None, help="PNG: stability map or histograms")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true",
                   help="print the counts (samples, failures by reason, stable) as JSON")
    p.set_defaults(func=run)


def _grid_axis(text: str) -> tuple[str, np.ndarray]:
    if "=" not in text:
        raise ModelError("--grid", text, "must be NAME=START:STOP:COUNT or NAME=v1,v2,...")
    name, spec = (s.strip() for s in text.split("=", 1))
    try:
        if ":" in spec:
            start, stop, count_text = spec.split(":")
            count = int(count_text)
            if count < 1:
                raise ValueError
            values = None
        else:
            values = np.array([float(v) for v in spec.split(",")])
            count = values.size
    except ValueError:
        raise ModelError("--grid", text, "must be NAME=START:STOP:COUNT (COUNT >= 1) "
                         "or NAME=v1,v2,...") from None
    if count > MAX_SWEEP_SAMPLES:
        raise ModelError("--grid", text, f"{count} values; at most {MAX_SWEEP_SAMPLES} (the "
                         "most samples a sweep runs)")
    if values is None:
        try:
            ends = float(start), float(stop)
        except ValueError:
            ends = (math.nan,)
        if not all(math.isfinite(x) for x in ends):
            raise ModelError("--grid", text, "START and STOP must be finite numbers")
        values = np.linspace(*ends, count)
    return name, values


def _law(text: str) -> tuple[str, tuple[str, float, float]]:
    if "=" not in text:
        raise ModelError("--vary", text, "must be NAME=LAW(A,B)")
    name, spec = (s.strip() for s in text.split("=", 1))
    match = _LAW.match(spec)
    try:
        if match is None:
            raise ValueError
        return name, (match["law"], float(match["a"]), float(match["b"]))
    except ValueError:
        raise ModelError("--vary", text, "must be NAME=LAW(A,B), e.g. B1.mass_kg=normal(30,3)"
                         ) from None


def run(args: argparse.Namespace) -> int:
    """Parse, run the sweep, write the NetCDF file (and the plot).

    Exit status: 0 written; 2 bad input or output paths (checked before any sample runs);
    3 every sample failed (the file is written, with the reasons in ``status``); 5 a file
    could not be written after the sweep (the results are kept in a rescue file named in the
    message); 130/143 interrupted (the samples done are written, the others have status
    "not run (interrupted)" and the file ``complete = 0``; nothing if none was done). Some
    failed samples do not fail the sweep: they are recorded in ``status``.
    """
    from ..sweep import check_scheduler, plot, sweep, write_netcdf

    sc = load(args.model)
    grid = dict(_grid_axis(g) for g in args.grid)
    vary = dict(_law(v) for v in args.vary)
    if args.scheduler is not None:
        check_scheduler(args.scheduler)
    check_outputs([("--out", args.out, "netcdf"), ("--plot", args.plot, "figure")])
    analysis = ("modes", "response") if args.analysis == "both" else args.analysis
    ds = sweep(sc, grid=grid or None, vary=vary or None, samples=args.samples, seed=args.seed,
               analysis=analysis, orbits=args.orbits, samples_per_orbit=args.samples_per_orbit,
               rtol=args.rtol, scheduler=args.scheduler, workers=args.workers,
               progress=not args.no_progress and sys.stderr.isatty())  # never into a log
    from ..io.netcdf import format_name
    from ._output import figure_format, file_record, wrote

    def netcdf(path: str) -> str:
        return format_name(write_netcdf(ds, path))

    def figure(path: str) -> str:
        import io

        import matplotlib

        matplotlib.use("Agg")
        from ..io.atomic import atomic_write_bytes, check_figure_format

        buf = io.BytesIO()
        plot(ds).savefig(buf, format=check_figure_format(path, "--plot"), dpi=120)
        atomic_write_bytes(path, buf.getvalue())
        return figure_format(path)

    outputs = [Output("--out", args.out, "netcdf", netcdf)]
    if args.plot:
        outputs.append(Output("--plot", args.plot, "figure", figure))
    done, failure = write_outputs(outputs, netcdf)
    files = [file_record(path, fmt) for path, fmt in done]
    complete = bool(ds.attrs.get("complete", 1))
    for record in files:
        wrote(record["path"], record["format"], complete)
    doc = counts(ds)
    if args.json:
        import json

        print(json.dumps({**doc, "files": files}, indent=2))
    else:
        text = f"{doc['samples']} samples, {doc['failed']} failed"
        if "stable" in doc:
            text += f", {doc['stable']} stable"
        print(text)
        for reason, count in doc["failures"].items():
            print(f"  {count} x {reason}")
    if failure:
        print(f"chainsat: error: {failure}", file=sys.stderr)
        return EXIT_OUTPUT
    if not complete:
        print(f"chainsat: interrupted after {ds.attrs['samples_done']} of {doc['samples']} "
              "samples; the others are marked 'not run (interrupted)'", file=sys.stderr)
        return 130
    if doc["samples"] and doc["failed"] == doc["samples"]:
        first = next(iter(doc["failures"]))
        print(f"chainsat: error: every sample failed ({first})", file=sys.stderr)
        return 3
    return 0


def counts(ds) -> dict:
    """Samples, failures by reason and (modes) stable samples of a sweep Dataset."""
    status = ds["status"].values.ravel()
    reasons, number = np.unique(status[status != "ok"], return_counts=True)
    doc = {"model": ds.attrs["model"], "kind": ds.attrs["kind"],
           "parameters": [p for p in ds.attrs["parameters"].split(",") if p],
           "samples": int(status.size), "failed": int(number.sum()),
           "failures": {str(r): int(c) for r, c in zip(reasons, number, strict=True)}}
    if "stable" in ds:
        doc["stable"] = int(ds["stable"].sum())
    return doc

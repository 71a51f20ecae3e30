"""Self-contained interactive HTML reports: the model, its modes and its motion.

Needs the optional extra ``chainsat[view]`` (Plotly). The page is one file with every script
inlined; it opens offline in any browser.

Building blocks, from the inside out:

- :func:`~chainsat.view.geometry.planar_pose` (and, for the three-dimensional model,
  :func:`~chainsat.view.geometry.spatial_pose`) returns a
  :class:`~chainsat.view.geometry.ChainPose` (per sample: each body's rotation matrix body ->
  F_t, mass-centre and hinge positions and hinge axes in F_t, m). Every scene is drawn from a
  ChainPose and nothing else, so a three-dimensional model supplies its own ChainPose.
- :class:`~chainsat.view.sections.Motion` is the input of an animated section: times (s), a
  ChainPose at those times, and :class:`~chainsat.view.sections.Panel` s of time histories
  (title, unit, {label: values}). :func:`~chainsat.view.sections.simulation_motion` makes one
  from a simulation; a maneuver adds panels of torques and power to the same.
- :func:`report_html` puts the sections on a page; :func:`write_report` writes it.
"""

from __future__ import annotations

import os
import tempfile
import webbrowser
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..model import Spacecraft
from .geometry import BodyBox, ChainPose, equivalent_box, planar_pose, spatial_pose
from .page import EXTRA_MESSAGE, build_page, check_output_path, require_plotly, write_page
from .sections import Motion, Panel, Section, simulation_motion, spatial_motion

__all__ = [
    "EXTRA_MESSAGE",
    "BodyBox",
    "ChainPose",
    "Motion",
    "Panel",
    "Section",
    "check_output_path",
    "equivalent_box",
    "maneuver_html",
    "open_report",
    "planar_pose",
    "report_html",
    "simulation_motion",
    "spatial_motion",
    "spatial_pose",
    "to_html",
    "view",
    "write_report",
]


def report_html(sc: Spacecraft, *, modal: Any = None, modes: bool = True,
                simulation: Any = None, motions: Sequence[Motion] = (),
                title: str | None = None) -> str:
    """The report page of a spacecraft as one HTML string.

    Parameters
    ----------
    sc : Spacecraft
    modal : ModalResult, optional
        The modes to show; computed from ``linearize(sc)`` when ``modes`` is True and this is
        None.
    modes : bool
        Include the modes section.
    simulation : SimulationResult, optional
        Adds an animated simulation section.
    motions : sequence of Motion
        Further animated sections (e.g. a maneuver with its torque and power panels), each
        built from a generic time history.
    title : str, optional
        Page title (default: ``chainsat report: <name>``).

    Returns
    -------
    str
    """
    require_plotly()
    from ..linear import linearize
    from . import sections as sec

    if not getattr(sc.orbit, "is_circular", True):
        # no equilibrium, hence no modes, on an eccentric orbit: draw the local vertical
        lin = None
        pose = _vertical_pose(sc)
        att = "the local vertical (eccentric orbit: it is no equilibrium)"
    else:
        lin = linearize(sc, warn=False)
        if lin.is_spatial:
            pose = spatial_pose(sc, lin.state_eq)
            att = "equilibrium (three-dimensional model)"
        else:
            phi_eq_abs = np.cumsum(lin.phi_eq)
            pose = planar_pose(sc, phi_eq_abs)
            att = ("equilibrium: φ0p = "
                   + ", ".join(f"{x:.3g}" for x in np.degrees(phi_eq_abs)) + " deg")
    sections = [sec.model_section(sc, pose, att)]
    if lin is None and (modes or modal is not None):
        sections.append(sec.note_section(
            "modes", "Modes", "On an eccentric orbit the vertical is no equilibrium, so there "
            "are no modes; the Floquet analysis (chainsat stability, chainsat.floquet) gives "
            "the stability of its periodic motion."))
    elif modes or modal is not None:
        modal = modal if modal is not None else lin.modes()
        poses = (sec.spatial_mode_pose(sc, modal, lin.state_eq) if lin.is_spatial
                 else sec.planar_mode_pose(sc, modal, phi_eq_abs))
        sections.append(sec.modes_section(sc, modal, poses))
    if simulation is not None:
        motion = (spatial_motion(simulation) if simulation.is_spatial
                  else simulation_motion(simulation))
        sections.append(sec.motion_section(sc, motion, key="simulation"))
    for k, extra in enumerate(motions):
        sections.append(sec.motion_section(sc, extra, key=f"motion{k + 1}"))
    partial = simulation is not None and simulation.status != "complete"
    return build_page(title or f"chainsat report: {sc.name}"
                      + (" (PARTIAL: the simulation did not finish)" if partial else ""),
                      sections)


def _vertical_pose(sc: Spacecraft) -> ChainPose:
    """Every body aligned with F_t (all angles zero)."""
    if sc.is_planar:
        return planar_pose(sc, np.zeros(sc.n_bodies))
    from ..dynamics import spatial_linear as sl
    from ..dynamics.spatial_model import SpatialModel

    y_vertical, _ = sl.equilibrium(SpatialModel.from_spacecraft(sc), max_iter=0)
    return spatial_pose(sc, y_vertical)


def write_report(path: str | os.PathLike, sc: Spacecraft, **kwargs: Any) -> Path:
    """Check ``path``, build :func:`report_html` (same keywords) and write it atomically.

    Returns
    -------
    Path
        Where the page was written.
    """
    check_output_path(path)
    return write_page(path, report_html(sc, **kwargs))


def to_html(sc: Spacecraft, path: str | os.PathLike | None = None, **kwargs: Any) -> str:
    """:func:`report_html` (same keywords), also written to ``path`` when given.

    The path is checked before anything is computed (see :func:`check_output_path`).
    """
    if path is not None:
        check_output_path(path)
    page = report_html(sc, **kwargs)
    if path is not None:
        write_page(path, page)
    return page


def maneuver_html(result: Any, path: str | os.PathLike | None = None) -> str:
    """Report of a maneuver result (the chain animated beside its angles, torques with limits
    and power) as one page, also written to ``path`` when given (checked first)."""
    from .sections import maneuver_motion

    if path is not None:
        check_output_path(path)
    page = report_html(result.spacecraft, modes=False, motions=[maneuver_motion(result)],
                       title=f"chainsat {result._KIND}maneuver: {result.spacecraft.name}")
    if path is not None:
        write_page(path, page)
    return page


def view(sc: Spacecraft, path: str | os.PathLike | None = None, **kwargs: Any) -> Path:
    """Write :func:`report_html` (same keywords) to ``path`` (a temporary file if None) and
    open it in the default web browser; returns the file."""
    if path is not None:
        check_output_path(path)
    return open_report(report_html(sc, **kwargs), path)


def open_report(page: str, path: str | os.PathLike | None = None) -> Path:
    """Write ``page`` to ``path`` (a temporary file if None) and open it in a web browser.

    Returns
    -------
    Path
        The file opened.
    """
    if path is None:
        fd, name = tempfile.mkstemp(prefix="chainsat-", suffix=".html")
        os.close(fd)
        path = name
    p = write_page(path, page)
    webbrowser.open(p.resolve().as_uri())
    return p

"""The sections of the report: the model, its modes and a motion (simulation or maneuver).

Each builder returns a :class:`Section`: its HTML (tables, controls, empty figure divs) and a
JSON-ready payload the page script animates. A motion section is built from a generic
:class:`Motion` (times, a :class:`~chainsat.view.geometry.ChainPose` and panels of time
histories), so a simulation, a maneuver with its torques and power, or a three-dimensional run
all go through :func:`motion_section`.
"""

from __future__ import annotations

import html
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model import Spacecraft
from .geometry import ChainPose, equivalent_box, hinge_labels, planar_pose
from .scene import body_colours, frames_payload, scene_extent, scene_figure, scene_geometry

#: Display limits: the page stays a few MB whatever the run's length.
MAX_FRAMES = 250
MAX_PLOT_POINTS = 2500
#: Mode animation: amplitudes offered (deg, the largest body angle from equilibrium) and
#: phases per cycle (the pose at phase k is the equilibrium plus sin(2 pi k / PHASES) times it).
MODE_AMPLITUDES_DEG = (5.0, 10.0, 20.0)
MODE_PHASES = 16
MAX_MODES = 12


@dataclass(frozen=True)
class Section:
    """One part of the page: its HTML and the data its script needs.

    Attributes
    ----------
    kind : str
        ``model``, ``modes`` or ``motion`` (selects the page script's behaviour).
    key : str
        Unique id prefix of the section's elements.
    html : str
    payload : dict
    """

    kind: str
    key: str
    html: str
    payload: dict[str, Any]


@dataclass(frozen=True)
class Panel:
    """One plot of time histories beside the animation.

    Attributes
    ----------
    title : str
        E.g. ``"angle from the local vertical phi_0p"``.
    unit : str
        Shown on the axis and in the hover text, e.g. ``"deg"``.
    series : dict of str to (nt,) array
        One line per entry (label -> values at the motion's sample times).
    """

    title: str
    unit: str
    series: dict[str, np.ndarray]


@dataclass(frozen=True, eq=False)
class Motion:
    """A time history of the chain to animate: the input of :func:`motion_section`.

    Attributes
    ----------
    t : (nt,) array
        Sample times, s.
    pose : ChainPose
        The chain at those times (``pose.n_samples == nt``); for the planar model from
        :func:`~chainsat.view.geometry.planar_pose`, for a three-dimensional model from its
        own rotation matrices and positions.
    panels : tuple of Panel
        Linked plots (angles, rates, loads, torques, power, ...), values at ``t``.
    omega : float
        Orbital rate, rad/s: the plots' time axis is in orbits, Omega t / 2 pi.
    title : str
    notes : tuple of str
        Lines printed under the title (model, settings, status).
    """

    t: np.ndarray
    pose: ChainPose
    panels: tuple[Panel, ...]
    omega: float
    title: str = "Simulation"
    notes: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size < 1 or self.pose.n_samples != t.size:
            raise ValueError(f"Motion: t has {t.size} samples, pose {self.pose.n_samples}")
        for panel in self.panels:
            for label, values in panel.series.items():
                if np.shape(values) != t.shape:
                    raise ValueError(f"Motion panel {panel.title!r}, series {label!r}: shape "
                                     f"{np.shape(values)}, need {t.shape}")
        object.__setattr__(self, "t", t)


def _esc(text: object) -> str:
    return html.escape(str(text))


def _table(head: list[str], rows: list[list[object]], cls: str = "") -> str:
    th = "".join(f"<th>{_esc(h)}</th>" for h in head)
    body = "".join("<tr>" + "".join(f"<td>{_esc(c)}</td>" for c in row) + "</tr>"
                   for row in rows)
    return f'<table class="{cls}"><thead><tr>{th}</tr></thead><tbody>{body}</tbody></table>'


def _fmt(x: float, spec: str = ".4g") -> str:
    return "—" if not np.isfinite(x) else format(x, spec)


def _no_negative_zero(x: float) -> float:
    """Round-off below the table's 4 decimals printed as 0.0000, not -0.0000."""
    return 0.0 if abs(x) < 5e-5 else x


def _fmts(x: object) -> str:
    """A number, or a per-degree-of-freedom sequence of them."""
    values = np.atleast_1d(np.asarray(x, dtype=float))
    return ", ".join(_fmt(v) for v in values)


def _vec(v: tuple[float, ...]) -> str:
    return "(" + ", ".join(_fmt(x) for x in v) + ")"


def _scene_payload(sc: Spacecraft, pose: ChainPose, title: str = "") -> dict[str, Any]:
    extent = scene_extent(sc, pose)
    points = scene_geometry(sc, pose, axis_length=0.15 * extent)
    decimals = int(max(0, 4 - np.floor(np.log10(extent))))
    return {"figure": scene_figure(sc, points, extent, title),
            "frames": frames_payload(points, decimals), "extent_m": extent}


def model_section(sc: Spacecraft, pose: ChainPose, attitude: str,
                  key: str = "model") -> Section:
    """The model drawn to scale in F_t at one pose, and its numbers.

    Parameters
    ----------
    sc : Spacecraft
    pose : ChainPose
        One sample: the attitude to draw the chain at.
    attitude : str
        Words naming that attitude on the page.
    key : str
        Element id prefix.
    """
    payload = _scene_payload(sc, pose)
    boxes = [equivalent_box(b) for b in sc.bodies]
    rows = []
    notes = []
    for b, box in zip(sc.bodies, boxes, strict=True):
        inertia = np.array(b.inertia)
        sides = 2.0 * box.half_extents
        rows.append([b.name, _fmt(b.mass), _fmt(inertia[0, 0]), _fmt(inertia[1, 1]),
                     _fmt(inertia[2, 2]), _vec(b.l), _vec(b.c),
                     " × ".join(_fmt(s, ".3g") for s in sides)])
        if box.flat:
            notes.append(b.name)
    bodies = _table(["body", "mass kg", "I11 kg m²", "I22 kg m²", "I33 kg m²", "l m (body frame)",
                     "c m (body frame)", "equivalent box m"], rows)
    hinges = _table(["hinge", "joins", "kind", "axes", "on the inboard body at m",
                     "stiffness N m/rad", "damping N m s/rad"],
                    [[f"O{k}", label, h.kind,
                      " ".join(_vec(a) for a in h.axes) or "—",
                      _vec(h.at) if getattr(h, "at", None) is not None else "its l",
                      _fmts(h.stiffness),
                      _fmts(h.damping)]
                     for k, (h, label) in enumerate(zip(sc.hinges, hinge_labels(sc),
                                                        strict=True), start=1)])
    orbit = sc.orbit
    facts = _table(["quantity", "value"], [
        ["bodies", sc.n_bodies], ["total mass", f"{sc.total_mass:g} kg"],
        ["orbit given as", f"{orbit.kind} = {orbit.value:g}"],
        ["orbital rate Ω", f"{orbit.rate:.6e} rad/s"],
        ["period", f"{orbit.period:.2f} s ({orbit.period / 60:.3f} min)"],
        ["radius", f"{orbit.radius / 1e3:.1f} km"],
        *_environment_facts(sc),
        ["drawn at", attitude],
    ])
    note_html = (f'<p class="note">{_esc(", ".join(notes))}: the principal moments violate the '
                 "triangle inequality, so no uniform box has them; drawn 2% thick along the "
                 "axis of the largest moment.</p>" if notes else "")
    body = f"""
<section id="{key}" class="section" data-kind="model">
<h2>Model: {_esc(sc.name)}</h2>
<p class="note">Drawn to scale in the orbital frame F<sub>t</sub> about the composite mass
centre: t1 local vertical, t2 direction of flight, t3 orbit normal. Each body is its
equivalent uniform box (same mass and central inertia), linked from its mass centre to its
hinges; hinge axes in red. Click a legend entry to hide it; drag to turn the view.</p>{note_html}
<div class="row"><div id="{key}-scene" class="scene"></div>
<div class="tables">{facts}{bodies}{hinges}</div></div>
</section>"""
    return Section("model", key, body, payload)


def _environment_facts(sc: Spacecraft) -> list[list[str]]:
    """Rows for the orbit's placement in space and the environment, when the model has
    them (none for a gravity-gradient-only model)."""
    orbit, rows = sc.orbit, []
    if orbit.tle is not None:
        rows.append(["orbit from", "a TLE (SGP4)"])
    if orbit.inclination or orbit.raan or orbit.arg_perigee:
        rows.append(["inclination, RAAN, arg. of perigee",
                     ", ".join(f"{math.degrees(x):.4g}°" for x in
                               (orbit.inclination, orbit.raan, orbit.arg_perigee))])
    if orbit.epoch is not None:
        rows.append(["epoch (t = 0)", orbit.epoch.strftime("%Y-%m-%d %H:%M:%S UTC")])
    if orbit.j2:
        rows.append(["orbit model", "two-body + J2"])
    if not sc.environment.is_off:
        rows.append(["environment", sc.environment.summary])
    if sc.surfaces:
        rows.append(["plates", f"{len(sc.surfaces)}, "
                     f"{sum(p.area for p in sc.surfaces):.4g} m² in all"])
    dipoles = [b.name for b in sc.bodies if any(b.residual_dipole)]
    if dipoles:
        rows.append(["residual dipoles", ", ".join(dipoles)])
    return rows


def _mode_waves(shapes: np.ndarray) -> np.ndarray:
    """(mode, amplitude, phase, coordinate) displacements A Re(s e^(i(2 pi j / P - pi/2)))
    / max|s| (for a real shape s: A sin(2 pi j / P) s / max|s|), rad."""
    shapes = shapes / np.max(np.abs(shapes), axis=0, keepdims=True)
    amps = np.radians(MODE_AMPLITUDES_DEG)
    phase = np.exp(1j * (2.0 * np.pi * np.arange(MODE_PHASES) / MODE_PHASES - np.pi / 2))
    return np.real(amps[None, :, None, None] * phase[None, None, :, None]
                   * shapes.T[:, None, None, :])


def planar_mode_pose(sc: Spacecraft, modal: Any, phi_eq_abs: np.ndarray) -> ChainPose:
    """Poses of the planar modes for :func:`modes_section`, ordered (mode, amplitude, phase):
    absolute angles phi_eq + A sin(2 pi j / MODE_PHASES) s_k / max|s_k| with s_k the mode's
    absolute shape (A is the largest body angle from equilibrium)."""
    n_modes = min(len(modal.eigenvalues), MAX_MODES)
    phi = phi_eq_abs + _mode_waves(modal.shapes_absolute[:, :n_modes])
    return planar_pose(sc, phi.reshape(-1, sc.n_bodies))


def spatial_mode_pose(sc: Spacecraft, modal: Any, state_eq: np.ndarray) -> ChainPose:
    """Poses of the three-dimensional modes for :func:`modes_section`, ordered (mode,
    amplitude, phase): minimal coordinates x = A Re(s_k e^(i(2 pi j / P - pi/2))) / max|s_k|
    about the equilibrium state (complex shapes s_k; A is the largest angle or rotation-vector
    component), mapped to states by
    :func:`chainsat.dynamics.spatial_linear.from_minimal`."""
    from ..dynamics.spatial_linear import from_minimal
    from ..dynamics.spatial_model import SpatialModel
    from .geometry import spatial_pose

    model = SpatialModel.from_spacecraft(sc)
    n_modes = min(len(modal.eigenvalues), MAX_MODES)
    x = _mode_waves(modal.complex_shapes[:, :n_modes])
    states = [from_minimal(model, state_eq, xi) for xi in x.reshape(-1, x.shape[-1])]
    return spatial_pose(sc, np.array(states))


def modes_section(sc: Spacecraft, modal: Any, pose: ChainPose,
                  key: str = "modes") -> Section:
    """The modes table and each mode shape animated about the equilibrium.

    Parameters
    ----------
    sc : Spacecraft
    modal : ModalResult
    pose : ChainPose
        The animation's poses ordered (mode, amplitude, phase) for the lowest
        min(MAX_MODES, modes) modes, :data:`MODE_AMPLITUDES_DEG` and :data:`MODE_PHASES`
        (:func:`planar_mode_pose`, :func:`spatial_mode_pose`).
    """
    n_modes = min(len(modal.eigenvalues), MAX_MODES)
    if pose.n_samples != n_modes * len(MODE_AMPLITUDES_DEG) * MODE_PHASES:
        raise ValueError(f"modes_section: {pose.n_samples} poses, need "
                         f"{n_modes} x {len(MODE_AMPLITUDES_DEG)} x {MODE_PHASES}")
    payload = _scene_payload(sc, pose)
    payload.update(n_modes=n_modes, amplitudes_deg=list(MODE_AMPLITUDES_DEG),
                   phases=MODE_PHASES)
    names = sc.body_names
    rows = []
    for k in range(len(modal.eigenvalues)):
        shares = [f"{100 * s:.1f}%" for s in modal.energy_share[k]]
        if modal.kinds[k] == "divergent":
            freq = [f"divergent ({modal.growth_rate_per_orbit[k]:.3g} /rad)", "—", "—", "—"]
        else:
            freq = [_fmt(modal.cycles_per_orbit[k], ".5f"),
                    _fmt(modal.damped_cycles_per_orbit[k], ".5f"),
                    _fmt(_no_negative_zero(modal.damping_ratio[k]), ".4f"),
                    _fmt(modal.period_s[k], ".1f")]
        kind = [modal.labels[k]] if modal.spatial else []
        rows.append([k + 1, *kind, *freq, *shares, modal.dominant_body(k)])
    table = _table(["mode", *(["kind"] if modal.spatial else []), "cycles/orbit",
                    "damped cyc/orbit", "ζ", "period s", *[f"KE {b}" for b in names],
                    "dominant"], rows, "modes")
    options = "".join(
        f'<option value="{k}">mode {k + 1}: '
        + (f"{modal.cycles_per_orbit[k]:.4f} cyc/orbit" if modal.eigenvalues[k] >= 0
           else "divergent") + "</option>" for k in range(n_modes))
    amp_options = "".join(f'<option value="{j}"{" selected" if a == 10.0 else ""}>{a:g} deg'
                          "</option>" for j, a in enumerate(MODE_AMPLITUDES_DEG))
    more = (f"<p class=\"note\">The {n_modes} lowest of {len(modal.eigenvalues)} modes are "
            "animated.</p>" if n_modes < len(modal.eigenvalues) else "")
    body = f"""
<section id="{key}" class="section" data-kind="modes">
<h2>Modes of the linear model</h2>
<p class="verdict">{_esc(modal.verdict())}</p>
{table}
<p class="note">Mode shapes animated about the equilibrium: the amplitude is the largest
angle of the shape ({"body angle from equilibrium" if not modal.spatial else
"hinge angle or rotation-vector component, minimal coordinates"}); {MODE_PHASES} poses per
cycle, drawn by the same geometry as the model.</p>{more}
<div class="controls">
<label>mode <select id="{key}-mode">{options}</select></label>
<label>amplitude <select id="{key}-amp">{amp_options}</select></label>
<button id="{key}-play" type="button">pause</button>
<label>phase <input id="{key}-phase" type="range" min="0" max="{MODE_PHASES - 1}" value="0"
 step="1"></label>
</div>
<div id="{key}-scene" class="scene wide"></div>
</section>"""
    return Section("modes", key, body, payload)


def _round_sig(a: np.ndarray, digits: int = 6) -> np.ndarray:
    """Values rounded to ``digits`` significant digits (shorter JSON, same plot)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        mag = np.where(np.isfinite(a) & (a != 0), np.floor(np.log10(np.abs(a))), 0.0)
    scale = 10.0 ** (digits - 1 - mag)
    return np.round(a * scale) / scale


def note_section(key: str, title: str, text: str) -> Section:
    """A section of text only (no figure), e.g. why a part of the report is absent."""
    body = (f'<section id="{key}" class="section" data-kind="note"><h2>{_esc(title)}</h2>'
            f'<p class="note">{_esc(text)}</p></section>')
    return Section("note", key, body, {})


def _stride(nt: int, limit: int) -> int:
    return max(1, int(np.ceil(nt / limit)))


def motion_section(sc: Spacecraft, motion: Motion, key: str = "motion",
                   max_frames: int = MAX_FRAMES,
                   max_points: int = MAX_PLOT_POINTS) -> Section:
    """A motion animated with a time slider and play/pause, beside its linked plots.

    Display is downsampled by a stride (every k-th sample, never interpolated, the last
    sample always kept), so each drawn frame is one of the motion's own samples; the page
    says how many are shown.

    Parameters
    ----------
    sc : Spacecraft
        Names, colours and boxes of the bodies.
    motion : Motion
    key : str
        Element id prefix.
    max_frames, max_points : int
        At most this many animation frames and plotted points per line.
    """
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    nt = motion.t.size
    s_frames = _stride(nt, max_frames)
    frames = np.unique(np.r_[np.arange(0, nt, s_frames), nt - 1])
    s_plot = _stride(nt, max_points)
    plot_idx = np.unique(np.r_[np.arange(0, nt, s_plot), nt - 1])
    payload = _scene_payload(sc, motion.pose.take(frames))
    orbits = motion.omega * motion.t / (2.0 * np.pi)
    payload.update(t_s=motion.t[frames].tolist(), orbits=orbits[frames].tolist(),
                   sample_index=frames.tolist())
    panels = motion.panels
    fig = make_subplots(rows=max(1, len(panels)), cols=1, shared_xaxes=True,
                        vertical_spacing=0.04,
                        subplot_titles=[f"{p.title} ({p.unit})" for p in panels])
    colours = dict(zip(sc.body_names, body_colours(sc.n_bodies), strict=True))
    x = _round_sig(orbits[plot_idx]).tolist()
    for r, panel in enumerate(panels, start=1):
        for label, values in panel.series.items():
            colour = colours.get(label.split("-")[-1], None)
            y = _round_sig(np.asarray(values, dtype=float)[plot_idx]).tolist()
            fig.add_trace(go.Scatter(
                x=x, y=y, name=label, mode="lines",
                legendgroup=label, showlegend=r == 1 or label not in colours,
                line={"width": 1.2, **({"color": colour} if colour else {})},
                hovertemplate=f"{label}: %{{y:.5g}} {panel.unit}<br>%{{x:.4f}} orbits"
                              f"<extra></extra>"), row=r, col=1)
        fig.update_yaxes(title_text=panel.unit, exponentformat="e", row=r, col=1)
    fig.update_xaxes(title_text="orbits (Ω t / 2π)", row=max(1, len(panels)), col=1)
    fig.update_layout(height=190 * max(1, len(panels)) + 80, hovermode="x unified",
                      margin={"l": 60, "r": 10, "t": 30, "b": 40},
                      legend={"orientation": "h", "y": -0.08},
                      shapes=[{"type": "line", "xref": "x", "yref": "paper", "x0": x[0],
                               "x1": x[0], "y0": 0, "y1": 1,
                               "line": {"color": "#000", "width": 1, "dash": "dot"}}])
    payload["plots"] = fig.to_plotly_json()
    shown = (f"Display: the animation shows {frames.size} of the {nt} samples (one in "
             f"{s_frames}, the last included), the plots "
             f"{plot_idx.size} of {nt}; the data are the run's own samples, not interpolated.")
    notes = "".join(f'<p class="note">{_esc(t)}</p>' for t in (*motion.notes, shown))
    body = f"""
<section id="{key}" class="section" data-kind="motion">
<h2>{_esc(motion.title)}</h2>{notes}
<div class="controls">
<button id="{key}-play" type="button">play</button>
<label>time <input id="{key}-slider" type="range" min="0" max="{frames.size - 1}" value="0"
 step="1"></label>
<output id="{key}-time" data-t-s="{motion.t[0]!r}">t = 0 s</output>
</div>
<div class="row"><div id="{key}-scene" class="scene"></div>
<div id="{key}-plots" class="plots"></div></div>
</section>"""
    return Section("motion", key, body, payload)


def spatial_motion(res: Any) -> Motion:
    """A :class:`Motion` of a three-dimensional simulation result.

    Panels: each body's pitch, roll and yaw from F_t (3-2-1, deg), its angular rate relative
    to F_t |omega| (deg/s), the hinge forces |F| (constraint plus applied, N) and the Jacobi
    integral h - h(0) (J).
    """
    from .geometry import spatial_pose

    sc = res.spacecraft
    names = sc.body_names
    panels = [Panel(f"{angle} from F_t (3-2-1)", "deg",
                    {b: res.euler_deg[:, k, j] for k, b in enumerate(names)})
              for j, angle in enumerate(("pitch", "roll", "yaw"))]
    rate = np.degrees(np.linalg.norm(res.omega_body, axis=-1))
    panels.append(Panel("rate relative to F_t |ω|", "deg/s",
                        {b: rate[:, k] for k, b in enumerate(names)}))
    if res.n > 1:
        force = np.linalg.norm(res.hinge_loads().force, axis=-1)
        panels.append(Panel("hinge force |F|", "N",
                            {label: force[:, k]
                             for k, label in enumerate(hinge_labels(sc))}))
    h = res.jacobi()
    panels.append(Panel("Jacobi integral h − h(0)", "J", {"h - h(0)": h - h[0]}))
    notes = (*_partial(res), f"three-dimensional model; {res.orbits[-1]:.3g} orbits, "
             f"{res.t.size} samples; status {res.status}: {res.message}")
    return Motion(res.t, spatial_pose(sc, res.spatial_states), tuple(panels), res.omega,
                  "Simulation", notes)


def _partial(res: Any) -> tuple[str, ...]:
    """A first note saying that a run which did not finish shows only part of the motion."""
    if res.status == "complete":
        return ()
    why = "interrupted" if res.status == "interrupted" else "stopped by a failure"
    return (f"PARTIAL RESULT: the simulation was {why}; the motion shown is what was computed "
            "until then, not the whole run requested",)


def simulation_motion(res: Any) -> Motion:
    """A :class:`Motion` of a planar :class:`~chainsat.simulation.SimulationResult`.

    Panels: angles phi_0p (deg), rates dphi_0p/dt (deg/s), hinge constraint forces |F| from
    the Newton-Euler balance of each outboard sub-chain (N; exact, all rate terms) and the
    Jacobi integral h - h(0) (J). Only the samples up to the first non-finite one are used.
    """
    sc = res.spacecraft
    m = res._valid()
    names = sc.body_names
    panels = [
        Panel("angle from the local vertical φ0p", "deg",
              {b: res.phi_abs_deg[:m, j] for j, b in enumerate(names)}),
        Panel("rate dφ0p/dt", "deg/s",
              {b: np.degrees(res.dphi_abs[:m, j]) for j, b in enumerate(names)}),
    ]
    if res.n > 1:
        force = np.linalg.norm(res.hinge_force_newton_euler[:m], axis=-1)
        panels.append(Panel("hinge constraint force |F| (Newton-Euler)", "N",
                            {h: force[:, j] for j, h in enumerate(res.hinge_names)}))
    h = res.jacobi()[:m]
    panels.append(Panel("Jacobi integral h − h(0)", "J", {"h - h(0)": h - h[0]}))
    notes = (*_partial(res), f"model {res.model}; {res.orbits[m - 1]:.3g} orbits, {m} "
             f"samples; status {res.status}: {res.message}")
    return Motion(res.t[:m], planar_pose(sc, res.phi_abs[:m]), tuple(panels), res.omega,
                  "Simulation", notes)


def maneuver_motion(res: Any, per_interval: int = 10) -> Motion:
    """A :class:`Motion` of an optimal maneuver (:class:`~chainsat.control.ManeuverResult`).

    Planar: angles phi_0p (deg) with each body's target as a dotted constant series.
    Three-dimensional: B0's pitch, roll and yaw from F_t and the hinge coordinates (deg), each
    with its target. Both: the actuator torques (N m) with their limits, and the mechanical
    power u x driven rate (W).
    """
    t, x, v, u = res.sample(per_interval)
    if hasattr(res, "layout"):
        pose, angles = _spatial_maneuver_pose(res, x, v)
        title = "B0 attitude (3-2-1 from F_t) and hinge coordinates (targets dotted)"
    else:
        pose, angles = _planar_maneuver_pose(res, x)
        title = "angle from the local vertical φ0p (targets dotted)"
    torques = {a: u[:, j] for j, a in enumerate(res.names)}
    if res.torque_limits is not None:
        for j, a in enumerate(res.names):
            if np.isfinite(res.torque_limits[j]):
                torques[f"{a} limit"] = np.full(t.shape, float(res.torque_limits[j]))
    rates = res.actuator_rates(x, v)
    power = {a: u[:, j] * rates[:, j] for j, a in enumerate(res.names)}
    panels = (Panel(title, "deg", angles),
              Panel("actuator torque G (limits as constants)", "N m", torques),
              Panel("mechanical power P = G × driven rate", "W", power))
    notes = (f"objective {res.objective}, {res.t.size - 1} intervals, duration "
             f"{res.duration:.6g} s; IPOPT status {res.status}",
             f"{per_interval} samples per interval from the collocation interpolants")
    return Motion(t, pose, panels, res.spacecraft.orbit.rate, "Maneuver", notes)


def _planar_maneuver_pose(res: Any, phi: np.ndarray) -> tuple[ChainPose, dict]:
    """The planar chain along the maneuver and its absolute angles with their targets."""
    names = res.spacecraft.body_names
    phi_abs = np.cumsum(phi, axis=1)
    target = np.cumsum(res.phi_target)
    angles = {b: np.degrees(phi_abs[:, j]) for j, b in enumerate(names)}
    angles.update({f"{b} target": np.full(phi.shape[:1], np.degrees(target[j]))
                   for j, b in enumerate(names)})
    return planar_pose(res.spacecraft, phi_abs), angles


def _spatial_maneuver_pose(res: Any, q: np.ndarray, v: np.ndarray) -> tuple[ChainPose, dict]:
    """The three-dimensional chain along the maneuver (its own kinematics) and the angles the
    result draws (:meth:`SpatialManeuverResult.plot`'s first panel) with their targets."""
    from .geometry import spatial_pose

    angles: dict[str, np.ndarray] = {}
    for label, values, target in res.angle_series(q):
        angles[label] = values
        angles[f"{label} target"] = np.full(q.shape[:1], target)
    return spatial_pose(res.spacecraft, np.hstack([q, v])), angles

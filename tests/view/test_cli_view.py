"""``chainsat view``: bad input refused before computing, the page self-contained, the hooks."""

from __future__ import annotations

import json
import os
import re
import sys

import numpy as np
import pytest

import chainsat
from chainsat.cli import main
from chainsat.view import Motion, Panel, planar_pose, report_html
from chainsat.view.page import unpacked

pytest.importorskip("plotly", reason="the view extra (plotly) is not installed")

MODEL = "examples/two_body_sec7.toml"


def _run(capsys, *argv: str) -> tuple[int, str]:
    code = main(["view", *argv])
    return code, capsys.readouterr().err


@pytest.mark.parametrize("name", ["report.txt", "report"])
def test_output_must_be_html(tmp_path, capsys, name):
    code, err = _run(capsys, MODEL, "-o", str(tmp_path / name))
    assert code == 2
    assert err.count("\n") == 1 and "--out" in err and ".html" in err
    assert list(tmp_path.iterdir()) == []


def test_output_that_is_a_directory_or_fifo_is_left_alone(tmp_path, capsys):
    folder = tmp_path / "x.html"
    folder.mkdir()
    code, err = _run(capsys, MODEL, "-o", str(folder))
    assert code == 2 and "is a directory" in err
    if not hasattr(os, "mkfifo"):
        pytest.skip("no FIFOs on this platform")
    fifo = tmp_path / "y.html"
    os.mkfifo(fifo)
    code, err = _run(capsys, MODEL, "-o", str(fifo))
    assert code == 2 and "is a FIFO" in err
    assert fifo.is_fifo()


def test_bad_orbits_are_refused(tmp_path, capsys):
    for value in ("-1", "nan", "0"):
        code, err = _run(capsys, MODEL, "--simulate", value, "-o", str(tmp_path / "r.html"))
        assert code == 2 and "--simulate" in err
    assert not (tmp_path / "r.html").exists()


def test_missing_plotly_names_the_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "plotly", None)  # import plotly now raises ImportError
    code, err = _run(capsys, MODEL, "-o", str(tmp_path / "r.html"))
    assert code == 2
    assert err.count("\n") == 1 and "chainsat[view]" in err
    assert not (tmp_path / "r.html").exists()


def test_page_is_self_contained_and_replaces_a_regular_file(tmp_path, capsys):
    out = tmp_path / "r.html"
    out.write_text("old")
    with pytest.warns(chainsat.NonPhysicalInertiaWarning):
        code, _ = _run(capsys, MODEL, "--simulate", "0.5", "-o", str(out))
    assert code == 0
    page = out.read_text(encoding="utf-8")
    # no external script, stylesheet, image or frame: everything is inline
    assert not re.search(r"<(script|link|img|iframe)[^>]*\s(src|href)=", page)
    data = json.loads(unpacked(page, "chainsat-data"))
    assert [d["kind"] for d in data.values()] == ["model", "modes", "motion"]
    sc = chainsat.load(MODEL)
    res = chainsat.simulate(sc, 0.5)
    assert "Plotly" in unpacked(page, "chainsat-plotly")  # the library itself is inlined
    assert f"of the {res.t.size} samples" in page  # the page says it is downsampled
    assert len(data["simulation"]["t_s"]) <= res.t.size


def test_a_generic_motion_with_torques_gets_its_section():
    """The maneuver hook: any time history with a pose and panels becomes a section."""
    sc = chainsat.load(MODEL)
    t = np.linspace(0.0, 600.0, 31)
    phi = np.outer(np.sin(t / 600.0 * np.pi), [0.2, -0.3])
    torque = Panel("hinge torque", "N m", {"H1": 1e-3 * np.cos(t / 100.0)})
    motion = Motion(t, planar_pose(sc, phi), (torque,), sc.orbit.rate, "Maneuver")
    page = report_html(sc, modes=False, motions=[motion])
    data = json.loads(unpacked(page, "chainsat-data"))
    assert list(data) == ["model", "motion1"]
    assert len(data["motion1"]["frames"]) == t.size
    assert "hinge torque (N m)" in json.dumps(data["motion1"]["plots"])
    with pytest.raises(ValueError, match="H1"):
        Motion(t, planar_pose(sc, phi), (Panel("x", "N m", {"H1": t[:-1]}),), 1.0)


def test_result_methods_write_and_open_the_page(tmp_path, monkeypatch):
    import webbrowser

    sc = chainsat.load(MODEL)
    res = chainsat.simulate(sc, 0.2)
    page = res.to_html(tmp_path / "run.html")
    assert (tmp_path / "run.html").read_text(encoding="utf-8") == page
    kinds = [d["kind"] for d in json.loads(unpacked(page, "chainsat-data")).values()]
    assert kinds == ["model", "modes", "motion"]
    modal_page = chainsat.linearize(sc, warn=False).modes().to_html(sc)
    assert [d["kind"] for d in json.loads(unpacked(modal_page, "chainsat-data")).values()] \
        == ["model", "modes"]
    opened = []
    monkeypatch.setattr(webbrowser, "open", opened.append)
    path = sc.view(tmp_path / "model.html")
    assert opened == [path.resolve().as_uri()] and path.is_file()
    with pytest.raises(chainsat.ModelError, match="html"):
        sc.to_html(tmp_path / "model.png")


def test_eccentric_orbit_page_says_why_it_has_no_modes(tmp_path, capsys):
    out = tmp_path / "ecc.html"
    code, _ = _run(capsys, "examples/eccentric_resonance.toml", "--simulate", "0.2", "-o",
                   str(out))
    assert code == 0
    page = out.read_text(encoding="utf-8")
    assert [d["kind"] for d in json.loads(unpacked(page, "chainsat-data")).values()] \
        == ["model", "motion"]
    assert "no equilibrium, so there are no modes" in page


def test_maneuver_report_has_the_motion_with_targets_and_limits(tmp_path):
    pytest.importorskip("casadi")
    from pathlib import Path

    import chainsat
    from chainsat.cli import main
    from chainsat.view.sections import maneuver_motion

    model = Path(__file__).resolve().parents[2] / "examples" / "two_body_sec7.toml"
    page = tmp_path / "m.html"
    code = main(["maneuver", str(model), "--to", "phi0=20deg,phi1=-30deg", "--duration",
                 "0.25orbit", "--torque-limit", "B0=0.02", "--no-replay", "--html", str(page)])
    assert code == 0 and page.stat().st_size > 100_000
    sc = chainsat.load(model)
    target = np.radians([20.0, -30.0])  # relative angles phi_p, as --to takes them
    res = chainsat.maneuver(sc, target, 0.25 * sc.orbit.period)
    motion = maneuver_motion(res)
    angles = motion.panels[0].series
    # the drawn chain ends at the target: the last absolute angles phi_0p = cumsum(phi_p)
    names = sc.body_names
    expected = np.degrees(np.cumsum(target))
    np.testing.assert_allclose([angles[b][-1] for b in names], expected, atol=1e-6)
    np.testing.assert_allclose(angles[f"{names[1]} target"], expected[1])
    np.testing.assert_allclose(motion.pose.mass_centres.shape[0], motion.t.size)

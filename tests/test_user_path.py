"""The path around the physics: warnings, --quiet, --version, bundled examples, optional extras."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import tomllib
import warnings
from importlib.metadata import version
from pathlib import Path

import numpy as np
import pytest

import chainsat
from chainsat import cli
from chainsat.errors import ChainsatWarning, NonPhysicalInertiaWarning

ROOT = Path(__file__).resolve().parents[1]
TABLE1 = ROOT / "examples" / "table1.toml"


def run(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    full = {k: v for k, v in os.environ.items() if k != "PYTHONWARNINGS"}
    full.update(env or {})
    return subprocess.run([sys.executable, "-m", "chainsat.cli", *args], capture_output=True,
                          text=True, timeout=120, env=full)


def not_rigid_bodies(path: Path) -> list[str]:
    """Bodies whose principal moments break I_a + I_b >= I_c, read from the file directly."""
    doc = tomllib.loads(path.read_text())
    names = []
    for body in doc["body"]:
        i = sorted(body["inertia_kg_m2"])  # Table 1 gives principal moments
        if i[0] + i[1] < i[2]:
            names.append(body["name"])
    return names


def test_cli_prints_one_short_warning_per_kind_naming_the_bodies():
    out = run("modes", str(TABLE1))
    assert out.returncode == 0, out.stderr
    lines = out.stderr.splitlines()
    assert len(lines) == 1, out.stderr  # Table 1 has one kind of doubtful input
    bad = not_rigid_bodies(TABLE1)
    assert len(bad) == 5
    prefix = f"warning: {TABLE1}: "
    assert lines[0].startswith(f"{prefix}bodies {', '.join(bad)}: ")
    message = lines[0][len(prefix):]
    assert "triangle inequality" in message and len(message) <= 160  # two short lines at most


@pytest.mark.parametrize("how", [("-q", "modes"), ("modes", "--quiet"), ("PYTHONWARNINGS",)])
def test_quiet_flag_and_standard_filters_silence_warnings(how):
    env = {"PYTHONWARNINGS": "ignore"} if how == ("PYTHONWARNINGS",) else None
    args = ("modes", "table1") if env else (*how, "table1") if how[0] == "-q" else (
        "modes", "table1", "--quiet")
    out = run(*args, env=env)
    assert out.returncode == 0 and out.stderr == "", out.stderr
    assert out.stdout == run("modes", "table1").stdout


def test_warning_turned_into_error_exits_2_in_one_line():
    out = subprocess.run([sys.executable, "-W", "error::UserWarning", "-m",
                          "chainsat.cli", "modes", str(TABLE1)], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 2
    assert out.stderr.startswith("chainsat: error: bodies B0") and "Traceback" not in out.stderr
    assert len(out.stderr.splitlines()) == 1


def test_python_api_warns_the_same_through_warnings():
    cli_line = run("modes", str(TABLE1)).stderr.strip()
    with pytest.warns(ChainsatWarning) as rec:
        chainsat.load(TABLE1)
    assert len(rec) == 1 and rec[0].category is NonPhysicalInertiaWarning
    assert cli_line == f"warning: {TABLE1}: {rec[0].message}"
    assert rec[0].filename == __file__  # attributed to the caller's line, not to chainsat
    with warnings.catch_warnings():  # and the standard filters silence it
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", ChainsatWarning)
        chainsat.load(TABLE1)


def test_python_api_warns_once_per_model_not_again_for_its_copies():
    with pytest.warns(NonPhysicalInertiaWarning) as rec:  # records every warning given
        sc = chainsat.load(TABLE1)
        start = chainsat.InitialState(np.radians([1.0, 0.0, 0.0, 0.0, 0.0]), [0.0] * 5)
        chainsat.simulate(sc, chainsat.OutputTimes(0.01, 200), initial=start)
        sc.with_initial(start)
    assert [w.category for w in rec].count(NonPhysicalInertiaWarning) == 1
    with pytest.warns(NonPhysicalInertiaWarning) as rec:
        sc.physical_check()  # asked for explicitly: given again
        chainsat.load(TABLE1)  # a model built anew: given again
    assert [w.category for w in rec].count(NonPhysicalInertiaWarning) == 2
    with warnings.catch_warnings():  # and the standard filters still silence it
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", ChainsatWarning)
        chainsat.load(TABLE1).physical_check()


def test_python_api_warns_once_per_line_by_default():
    code = ("import chainsat\nfor _ in range(3):\n    chainsat.load('table1.toml')\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT / "examples", timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stderr.count("NonPhysicalInertiaWarning") == 1


def test_version_matches_the_installed_metadata():
    out = run("--version")
    assert out.returncode == 0
    assert out.stdout.strip() == f"chainsat {version('chainsat')}"


def test_bundled_examples_listed_printed_and_resolved(tmp_path):
    listed = run("example", "--list").stdout.splitlines()
    shipped = sorted(p.stem for p in (ROOT / "src" / "chainsat" / "examples").glob("*.toml"))
    assert [line.split()[0] for line in listed if not line.startswith(" ")] == shipped
    assert all(len(line) <= 100 for line in listed)
    # each description is whole: the words of its comment up to a sentence's end, none cut
    entries = " ".join(listed).split()
    for name, nxt in zip(shipped, [*shipped[1:], None], strict=True):
        words = entries[entries.index(name) + 1:entries.index(nxt) if nxt else None]
        comment = " ".join(line.lstrip("#").strip() for line in
                           (ROOT / "examples" / f"{name}.toml").read_text().splitlines()
                           if line.startswith("#")).split()
        assert words == comment[:len(words)] and words[-1].endswith("."), (name, words)
    text = run("example", "table1").stdout
    assert text == TABLE1.read_text()
    copy = tmp_path / "table1.toml"
    copy.write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ChainsatWarning)
        assert chainsat.load(copy) == chainsat.load(chainsat.examples.path("table1"))
    by_name = run("modes", "table1")
    assert by_name.returncode == 0
    assert by_name.stdout == run("modes", str(TABLE1)).stdout
    assert by_name.stderr.startswith("warning: table1: ")  # named as the user typed it
    bad = run("example", "tabel1")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "table1" in bad.stderr


def test_boom_gimbal_says_where_its_boom_points():
    # t1 is the local vertical pointing outward (docs/derivation.md): the boom, along +t1 from
    # the hub's face, points up, away from the planet
    sc = chainsat.load(chainsat.examples.path("boom_gimbal"))
    hub, boom = sc.bodies[0], sc.bodies[1]
    assert hub.l[0] > 0 and boom.c[0] > 0 and boom.l[0] > 0
    text = chainsat.examples.summary("boom_gimbal")
    assert "up the local vertical" in text and "down" not in text


def test_import_is_light():
    code = ("import sys, chainsat\n"
            "heavy = ['scipy', 'casadi', 'dask', 'distributed', 'control', 'numba', 'xarray',"
            " 'matplotlib', 'pandas', 'sympy']\n"
            "print(' '.join(m for m in heavy if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "", out.stdout + out.stderr


def test_missing_extra_names_it(monkeypatch, capsys):
    for name in [m for m in sys.modules if m == "casadi" or m.startswith("casadi.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "casadi", None)  # import casadi now raises ImportError
    import chainsat.control as control
    import chainsat.dynamics as dynamics

    for package, name in ((control, "maneuver"), (dynamics, "casadi_planar")):
        # re-imported below without casadi
        monkeypatch.delitem(sys.modules, f"{package.__name__}.{name}")
        monkeypatch.setattr(package, name, getattr(package, name))
    code = cli.main(["-q", "maneuver", str(TABLE1), "--to", "phi0=5deg", "--duration",
                     "0.05orbit"])
    err = capsys.readouterr().err
    assert code == 2
    assert err == ("chainsat: error: optimal maneuvers (chainsat maneuver) needs the optional "
                   "dependency 'casadi': pip install 'chainsat[control]'\n")


def test_linearize_warnings_are_single_short_and_say_what_follows():
    """A single body with I11 > I22 on the local vertical diverges in pitch: the gravity-gradient
    stiffness 3 Omega^2 (I22 - I11) < 0 gives exp(t / tau), tau = 1 / (Omega sqrt(3 (I11 - I22)
    / I33)), i.e. 1 / (2 pi sqrt(3 (I11 - I22) / I33)) orbits whatever the orbit."""
    i11, i22, i33 = 300.0, 200.0, 400.0
    sc = chainsat.Spacecraft((chainsat.Body("bus", 100.0, (i11, i22, i33)),), (),
                             chainsat.Orbit("altitude_km", 700.0))
    with pytest.warns(chainsat.UnstableConfigurationWarning) as rec:
        chainsat.linearize(sc)
    assert len(rec) == 1 and rec[0].filename == __file__
    orbits = 1.0 / (2 * np.pi * np.sqrt(3 * (i11 - i22) / i33))
    text = str(rec[0].message)
    assert f"e-folding in {orbits:.3g} orbits" in text and "body bus" in text
    assert len(text) <= 250

    hub = chainsat.Body("hub", 100.0, (200.0, 300.0, 400.0), l=(1.0, 0.0, 0.0))
    arm = chainsat.Body("arm", 10.0, (10.0, 20.0, 25.0), c=(0.5, 0.3, 0.0))  # off the vertical
    sc = chainsat.Spacecraft((hub, arm), (chainsat.Hinge(1.0),), chainsat.Orbit("altitude_km",
                                                                               400.0))
    with pytest.warns(chainsat.NonEquilibriumWarning) as rec:
        lin = chainsat.linearize(sc)
    assert len(rec) == 1 and "(body arm off the local vertical)" in str(rec[0].message)
    # The angles it reports are the ones the model is linearized about.
    shown = str(rec[0].message).split("phi_deg = [")[1].split("]")[0]
    np.testing.assert_allclose([float(x) for x in shown.split(",")], np.degrees(lin.phi_eq),
                               atol=1e-4)


def test_cluster_sweep_without_dask_names_the_extra(monkeypatch, capsys, tmp_path):
    for name in [m for m in sys.modules if m.split(".")[0] in ("distributed", "dask")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed now fails
    out = tmp_path / "s.nc"
    code = cli.main(["-q", "sweep", str(TABLE1), "--grid", "B1.mass_kg=20:40:3", "--scheduler",
                     "tcp://127.0.0.1:9", "--out", str(out), "--no-progress"])
    assert code == 2
    assert capsys.readouterr().err == (
        "chainsat: error: chainsat sweep --scheduler (Dask) needs the optional dependency "
        "'distributed': pip install 'chainsat[cluster]'\n")
    assert not out.exists()


@pytest.mark.parametrize("module,argv", [
    ("plotly", ["view", str(TABLE1), "-o", "{tmp}/v.html"]),
    ("mujoco", ["import", str(ROOT / "examples" / "arm_spacecraft.urdf"), "--orbit",
                "altitude_km=500", "-o", "{tmp}/m.toml"]),
])
def test_a_missing_extra_exits_2_like_the_others(module, argv, monkeypatch, capsys, tmp_path):
    # maneuver and sweep: the two tests above; the same status and one line everywhere
    for name in [m for m in sys.modules if m.split(".")[0] == module]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, module, None)
    code = cli.main(["-q", *[a.replace("{tmp}", str(tmp_path)) for a in argv]])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "pip install 'chainsat[" in err, err
    assert not list(tmp_path.iterdir())


def test_every_repository_example_is_bundled():
    bundled = ROOT / "src" / "chainsat" / "examples"
    for model in sorted((ROOT / "examples").glob("*.toml")):
        assert model.resolve().parent == bundled, (
            f"{model.name} is not shipped: move it to src/chainsat/examples/ and link it back "
            f"(ln -s ../src/chainsat/examples/{model.name} examples/{model.name})")


def test_main_returns_the_status_of_argparse_errors_and_help(capsys):
    assert cli.main(["simulate", str(TABLE1), "--phi-deg"]) == 2  # no value
    assert "expected one argument" in capsys.readouterr().err
    assert cli.main(["modes", "--help"]) == 0
    assert "--quiet" in capsys.readouterr().out


def test_inertia_warning_made_an_error_stays_an_error_for_the_same_bodies():
    sc = chainsat.load(TABLE1)
    bodies = tuple(dataclasses.replace(b) for b in sc.bodies)  # never assembled before
    with warnings.catch_warnings():
        warnings.simplefilter("error", NonPhysicalInertiaWarning)
        for _ in range(2):  # not marked as given when it was raised instead
            with pytest.raises(NonPhysicalInertiaWarning):
                chainsat.Spacecraft(bodies, sc.hinges, sc.orbit, name="copy")
    with pytest.warns(NonPhysicalInertiaWarning):  # and given once it is a warning again
        chainsat.Spacecraft(bodies, sc.hinges, sc.orbit, name="copy")


def test_the_same_flag_names_the_dynamics_in_simulate_and_view():
    parser = cli.build_parser()
    for command in ("simulate", "view"):
        for flag in ("--model", "--dynamics"):  # one name, the other kept as an alias
            extra = ["-o", "v.html"] if command == "view" else []
            args = parser.parse_args([command, str(TABLE1), flag, "paper", *extra])
            assert args.dynamics == "paper"


def test_help_texts_say_what_the_commands_do(capsys):
    assert cli.main(["simulate", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "three dimensions" in text and "Integrate the planar" not in text
    assert cli.main(["import", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "--eccentricity E orbit eccentricity, 0 <= E < 1" in text
    assert cli.main(["--help"]) == 0
    assert "circular orbit." not in capsys.readouterr().out
    code = cli.main(["import", "x.urdf", "--orbit", "altitude_km=500", "--eccentricity", "1.5",
                     "-o", "m.toml"])
    assert code == 2 and "--eccentricity" in capsys.readouterr().err


def test_modes_and_maneuver_take_eccentricity_and_say_what_to_run(capsys):
    assert cli.main(["-q", "modes", str(TABLE1), "--eccentricity", "0.1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "chainsat stability" in err and "--eccentricity 0.1" in err
    ecc = str(ROOT / "examples" / "eccentric_resonance.toml")
    assert cli.main(["-q", "modes", ecc]) == 2 and "chainsat stability" in capsys.readouterr().err
    assert cli.main(["-q", "modes", ecc, "--eccentricity", "0"]) == 0  # the file's e replaced
    assert "stability:" in capsys.readouterr().out
    pytest.importorskip("casadi")
    assert cli.main(["-q", "maneuver", "hub_gimbal", "--to", "hub.roll=5deg", "--duration",
                     "0.1orbit", "--eccentricity", "0.05"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--eccentricity 0" in err and "chainsat simulate" in err


def test_a_small_equilibrium_offset_is_printed_with_its_digits():
    """A mass centre 1 mm off the arm's axis tilts the 3-D equilibrium by a few thousandths of
    a degree: the warning shows those digits (the model linearized about them), no -0.0000."""
    hub = chainsat.Body("hub", 300.0, (200.0, 300.0, 400.0), l=(1.0, 0.0, 0.0))
    arm = chainsat.Body("arm", 10.0, (10.0, 20.0, 25.0), c=(0.5, 0.0, 1e-3))  # out of plane
    sc = chainsat.Spacecraft((hub, arm), (chainsat.Hinge(1.0, kind="spherical"),),
                             chainsat.Orbit("altitude_km", 400.0))
    with pytest.warns(chainsat.NonEquilibriumWarning) as rec:
        lin = chainsat.linearize(sc)
    text = str(rec[0].message)
    assert "-0.0000" not in text and "0.0000," not in text
    from chainsat.rotations import quat_to_euler321

    shown = [float(x) for x in text.split("pitch/roll/yaw = [")[1].split("]")[0].split(",")]
    att = np.degrees(quat_to_euler321(lin.state_eq[0:4]))
    assert np.max(np.abs(att)) > 0
    np.testing.assert_allclose(shown, att, rtol=1e-5, atol=1e-9 * np.max(np.abs(att)))
    assert "hub pitch/roll/yaw" in text  # the base body by its name

"""Every output of every command goes through the one checked, atomic, rescuing writer.

For each file-writing flag of each command (simulate, sweep, view, estimate, maneuver, import):

- a path that cannot be written (a directory, a FIFO, a folder under a regular file, the
  command's own input, directly or through a symbolic link) is refused with one line and exit
  status 2, before anything is computed, and the path is left as it was;
- a full disk (ENOSPC injected into :func:`chainsat.io.atomic.atomic_write`, which every file
  goes through; no real disk is filled) leaves no file and no temporary behind, exits 5 and
  keeps the result in a rescue file named in the one error line.
"""

from __future__ import annotations

import errno
import importlib.util
import os
import shutil
import warnings
from pathlib import Path

import pytest

from chainsat import examples
from chainsat.cli import main
from chainsat.io import atomic

_URDF = """<robot name="arm">
  <link name="base"><inertial><mass value="10"/><origin xyz="0 0 0"/>
    <inertia ixx="1" iyy="2" izz="2.5" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tip"><inertial><mass value="1"/><origin xyz="0.5 0 0"/>
    <inertia ixx="0.1" iyy="0.2" izz="0.25" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="tip"/>
    <origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""

# command -> (needed module, argv with {model}, {out} placeholders, output flags and suffixes)
_COMMANDS = {
    "simulate": (None, ["simulate", "{model}", "--orbits", "0.01", "--samples-per-orbit", "20",
                        "--backend", "scipy", "--no-progress"],
                 {"--out": ".nc", "--csv": ".csv", "--plot": ".png"}),
    "sweep": (None, ["sweep", "{model}", "--grid", "B1.mass_kg=20:30:2", "--workers", "1",
                     "--no-progress"], {"--out": ".nc", "--plot": ".png"}),
    "view": ("plotly", ["view", "{model}", "--no-modes"], {"-o": ".html"}),
    "estimate": ("casadi", ["estimate", "{model}", "--slew", "phi0=1deg", "--duration",
                            "0.1orbit", "--no-lqr", "--intervals", "4"], {"--csv": ".csv"}),
    "maneuver": ("casadi", ["maneuver", "{model}", "--to", "phi0=1deg", "--duration",
                            "0.1orbit", "--intervals", "4", "--no-replay"],
                 {"--out": ".nc", "--plot": ".png", "--html": ".html"}),
    "import": ("mujoco", ["import", "{model}", "--orbit", "altitude_km=500"], {"-o": ".toml"}),
}


def _model(tmp_path: Path, command: str) -> Path:
    if command == "import":
        path = tmp_path / "arm.urdf"
        path.write_text(_URDF, encoding="utf-8")
        return path
    name = "two_body_sec7" if command in ("estimate", "maneuver") else "table1"
    path = tmp_path / f"{name}.toml"
    shutil.copy(examples.path(name), path)
    return path


def _run(capsys, argv: list[str]) -> tuple[int, str]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        code = main(["-q", *argv])
    return code, capsys.readouterr().err


def _need(module: str | None) -> None:
    if module and importlib.util.find_spec(module) is None:
        pytest.skip(f"needs {module}")


_CASES = [(c, flag) for c, (_, _, flags) in _COMMANDS.items() for flag in flags]


@pytest.mark.parametrize(("command", "flag"), _CASES)
def test_unwritable_outputs_are_refused_before_computing(tmp_path, capsys, monkeypatch,
                                                         command, flag):
    module, argv, flags = _COMMANDS[command]
    _need(module)
    model = _model(tmp_path, command)
    before = model.read_bytes()
    suffix = flags[flag]
    folder = tmp_path / f"folder{suffix}"
    folder.mkdir()
    fifo = tmp_path / f"fifo{suffix}"
    os.mkfifo(fifo)
    plain = tmp_path / "plain.txt"
    plain.write_text("a file, not a folder")
    link = tmp_path / f"link{suffix}"
    link.symlink_to(model)
    # the other outputs of the command go to good paths, so only this one can be refused
    others = [a for f, s in flags.items() if f != flag
              for a in (f, str(tmp_path / f"ok{f.strip('-')}{s}"))]
    # nothing may be computed: an analysis that starts fails the test
    monkeypatch.setattr("chainsat.io.atomic.atomic_write",
                        lambda *a, **k: pytest.fail("wrote a file"))
    targets = {folder: ("directory",), fifo: ("FIFO",), plain / f"x{suffix}": ("directory",),
               link: ("is the input",),
               # the input itself: refused as such, or for its suffix by a command that checks
               model: ("is the input", "must end in", "must be a .toml")}
    for target, words in targets.items():
        code, err = _run(capsys, [a.format(model=model) for a in argv]
                         + [flag, str(target), *others])
        lines = err.strip().splitlines()
        assert code == 2, err
        assert len(lines) == 1 and lines[0].startswith("chainsat: error:"), err
        assert any(w.lower() in lines[0].lower() for w in words), (target, err)
    assert model.read_bytes() == before and folder.is_dir() and fifo.is_fifo()
    assert link.is_symlink() and not list(tmp_path.glob("ok*"))


def test_the_input_model_cannot_be_an_output_of_simulate(tmp_path, capsys):
    model = _model(tmp_path, "simulate")
    before = model.read_bytes()
    code, err = _run(capsys, ["simulate", str(model), "--csv", str(model), "--no-progress"])
    assert code == 2 and "is the input MODEL" in err and model.read_bytes() == before


@pytest.mark.parametrize("command", list(_COMMANDS))
def test_full_disk_keeps_the_result_in_a_rescue_file(tmp_path, capsys, monkeypatch, command):
    module, argv, flags = _COMMANDS[command]
    _need(module)
    model = _model(tmp_path, command)
    full = tmp_path / "full"
    full.mkdir()
    here = tmp_path / "cwd"
    here.mkdir()
    monkeypatch.chdir(here)
    real = atomic.atomic_write

    def disk_full(path, writer):
        if Path(path).parent == full:
            def failing(tmp):
                writer(tmp)
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            return real(path, failing)
        return real(path, writer)

    monkeypatch.setattr(atomic, "atomic_write", disk_full)
    outs = [a for f, s in flags.items() for a in (f, str(full / f"out{s}"))]
    code, err = _run(capsys, [a.format(model=model) for a in argv] + outs)
    errors = [ln for ln in err.splitlines() if ln.startswith("chainsat: error:")]
    assert code == 5, err
    assert len(errors) == 1 and "no space left on the device" in errors[0], err
    assert list(full.iterdir()) == []  # nothing half-written, no temporary left
    if command != "estimate":  # a table printed on stdout needs no rescue file
        rescued = list(here.glob("chainsat-rescued-*"))
        assert len(rescued) == 1 and str(rescued[0].name) in errors[0], err
        assert rescued[0].stat().st_size > 0
        if rescued[0].suffix == ".nc":  # one convention for every result file
            import xarray as xr

            with xr.open_dataset(rescued[0]) as ds:
                assert ds.attrs["complete"] == 1


def test_three_dimensional_results_carry_the_complete_attribute(tmp_path, capsys):
    import xarray as xr

    out = tmp_path / "b.nc"
    code, err = _run(capsys, ["simulate", "boom_gimbal", "--orbits", "0.005",
                              "--samples-per-orbit", "20", "--backend", "scipy",
                              "--no-progress", "--out", str(out)])
    assert code == 0, err
    with xr.open_dataset(out) as ds:
        assert ds.attrs["complete"] == 1 and ds.attrs["status"] == "complete"

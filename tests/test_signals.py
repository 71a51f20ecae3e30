"""Ctrl-C and SIGTERM: one line, status 130/143, workers ended, what is done kept.

In-process checks inject the KeyboardInterrupt where a signal would raise it (start-up, a
sweep's second chunk, a simulation that returns interrupted); one subprocess check sends a
real SIGTERM to a two-worker sweep and times its exit.
"""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import chainsat
from chainsat import cli, examples

ROOT = Path(__file__).resolve().parents[1]


def _main(capsys, argv):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        code = cli.main(["-q", *argv])
    return code, capsys.readouterr().err


@pytest.mark.parametrize("where", ["chainsat.cli.build_parser",  # importing the command
                                   "chainsat.commands.modes.load"])  # reading the model
@pytest.mark.parametrize(("signum", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupt_during_start_up_is_one_line(capsys, monkeypatch, where, signum, status):
    def interrupted(*args, **kwargs):
        if signum == signal.SIGTERM:
            cli._on_sigterm(signum, None)  # what the handler does when SIGTERM arrives
        raise KeyboardInterrupt

    monkeypatch.setattr(where, interrupted)
    code, err = _main(capsys, ["modes", "table1"])
    assert code == status, err
    assert err.strip().splitlines() == [
        "chainsat: terminated (SIGTERM)" if status == 143 else "chainsat: interrupted"]


def test_an_interrupted_sweep_keeps_the_chunks_done(monkeypatch):
    import importlib

    sw = importlib.import_module("chainsat.sweep")  # the module (chainsat.sweep: the function)

    real = sw.run_chunk
    calls = []

    def second_interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(sw, "run_chunk", second_interrupted)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = chainsat.load(examples.path("table1"))
        ds = sw.sweep(sc, grid={"B1.mass_kg": np.linspace(20.0, 40.0, 6)}, workers=1, chunk=2)
    status = ds["status"].values
    assert ds.attrs["complete"] == 0 and ds.attrs["samples_done"] == 2
    assert list(status[:2]) == ["ok", "ok"] and set(status[2:]) == {sw.NOT_RUN}
    assert np.all(np.isfinite(ds["eigenvalue"].values[:2]))
    assert np.all(np.isnan(ds["eigenvalue"].values[2:]))


def test_an_interrupted_view_says_the_page_is_partial(tmp_path, capsys, monkeypatch):
    pytest.importorskip("plotly")
    import chainsat.simulation as simulation

    real = simulation.simulate

    def interrupted(sc, orbits, *args, **kwargs):
        res = real(sc, 0.02, *args, **kwargs)
        return dataclasses.replace(res, status="interrupted", message="interrupted (Ctrl-C)")

    monkeypatch.setattr(simulation, "simulate", interrupted)
    out = tmp_path / "r.html"
    code, err = _main(capsys, ["view", "table1", "--no-modes", "--simulate", "400", "-o",
                               str(out)])
    assert code == 130, err
    page = out.read_text(encoding="utf-8")
    assert "PARTIAL RESULT: the simulation was interrupted" in page
    assert "(PARTIAL: the simulation did not finish)" in page
    assert "interrupted" in err


def _children(pid: int) -> set[int]:
    """Every descendant process of ``pid`` (Linux /proc)."""
    found, todo = set(), [pid]
    while todo:
        p = todo.pop()
        for task in Path(f"/proc/{p}/task").glob("*"):
            try:
                kids = (task / "children").read_text().split()
            except OSError:
                continue
            for k in map(int, kids):
                if k not in found:
                    found.add(k)
                    todo.append(k)
    return found


def _signal_and_wait(proc: subprocess.Popen, signum: int, timeout: float) -> tuple[str, float]:
    """Send ``signum``, wait for the exit (a hang guard of ``timeout`` s); stderr and the time
    the exit took."""
    start = time.monotonic()
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=timeout)
    return err.decode(), time.monotonic() - start


def _alive(pids: set[int]) -> list[int]:
    """Those of ``pids`` still running (not zombies), a moment after their parent ended."""
    time.sleep(1.0)
    return [p for p in pids if Path(f"/proc/{p}").exists()
            and "zombie" not in Path(f"/proc/{p}/status").read_text().lower()]


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc")
def test_sigterm_ends_a_two_worker_sweep_and_its_workers(tmp_path):
    out = tmp_path / "s.nc"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.Popen(
        [sys.executable, "-m", "chainsat", "-q", "sweep", "table1", "--vary",
         "B1.mass_kg=uniform(20,40)", "--samples", "400000", "--workers", "2", "--no-progress",
         "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
        cwd=tmp_path)
    try:
        deadline = time.monotonic() + 120
        workers: set[int] = set()
        while time.monotonic() < deadline and len(workers) < 2:  # wait for the pool
            time.sleep(0.2)
            workers = _children(proc.pid)
            assert proc.poll() is None, proc.communicate()
        time.sleep(2.0)
        workers = _children(proc.pid)
        text, took = _signal_and_wait(proc, signal.SIGTERM, 30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 143, text
    assert "Traceback" not in text, text
    assert took < 10.0, took  # about a second unloaded
    alive = _alive(workers)
    assert alive == [], alive
    assert not list(tmp_path.glob(".*.part"))
    if out.exists():  # the chunks done are kept, marked incomplete
        import xarray as xr

        with xr.open_dataset(out) as ds:
            assert ds.attrs["complete"] == 0
            assert 0 < ds.attrs["samples_done"] < 400000


@pytest.mark.parametrize(("signum", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupt_while_the_command_line_loads_is_one_line(capsys, monkeypatch, signum,
                                                             status):
    """The console entry point imports chainsat.cli inside its guard: a signal while those
    modules load is one line and the status, not a traceback."""
    from chainsat import _launch

    class Loading:  # stands for chainsat.cli while its imports run when the signal comes
        def __getattr__(self, name):
            if signum == signal.SIGTERM:
                _launch._on_sigterm(signum, None)  # raises, as the handler does
            raise KeyboardInterrupt

    monkeypatch.setitem(sys.modules, "chainsat.cli", Loading())
    monkeypatch.setattr(_launch, "_terminated", [])
    assert _launch.main() == status
    assert capsys.readouterr().err.strip().splitlines() == [
        "chainsat: terminated (SIGTERM)" if status == 143 else "chainsat: interrupted"]


# Sends the process a real SIGINT the moment it starts importing the named module.
_SIGINT_ON_IMPORT = """
import os, signal, sys
TRIP = sys.argv[1]
class Trip:
    def find_spec(self, name, path=None, target=None):
        if name == TRIP:
            os.kill(os.getpid(), signal.SIGINT)
        return None
sys.meta_path.insert(0, Trip())
sys.argv[1:] = ["-q", "modes", "table1"]
from chainsat._launch import main
raise SystemExit(main())
"""


@pytest.mark.parametrize("module", ["chainsat.cli", "chainsat.io.atomic", "chainsat.commands",
                                    "chainsat.io.model_file", "chainsat.dynamics"])
def test_a_real_sigint_while_modules_load_is_one_line(tmp_path, module):
    """A real SIGINT while the command line's modules, the model reader or the dynamics load
    ends the process with one line and 130, never a traceback."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.run([sys.executable, "-c", _SIGINT_ON_IMPORT, module],
                          capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.strip().splitlines() == ["chainsat: interrupted"], proc.stderr


def _long_urdf(path: Path, links: int) -> Path:
    body = ['<robot name="long">']
    for k in range(links):
        body.append(f'<link name="l{k}"><inertial><mass value="1"/><origin xyz="0 0 0.5"/>'
                    '<inertia ixx="0.1" iyy="0.1" izz="0.01" ixy="0" ixz="0" iyz="0"/>'
                    '</inertial></link>')
        if k:
            body.append(f'<joint name="j{k}" type="revolute"><parent link="l{k - 1}"/>'
                        f'<child link="l{k}"/><origin xyz="0 0 1"/><axis xyz="1 0 0"/>'
                        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')
    body.append("</robot>")
    path.write_text("\n".join(body))
    return path


# Each long-running command with work enough to be still running after the wait below.
_LONG = {
    "simulate-3d": ["simulate", "boom_gimbal", "--orbits", "2000", "--out", "run.nc"],
    "maneuver": ["maneuver", "table1", "--to", "phi0=20deg,phi1=-30deg", "--duration",
                 "0.25orbit", "--intervals", "3000", "--no-replay", "--out", "m.nc"],
    "stability": ["stability", "boom_gimbal", "--eccentricity", "0.2", "--rtol", "1e-13",
                  "--monodromy", "differences"],
    "import": ["import", "long.urdf", "--orbit", "altitude_km=500", "-o", "long.toml"],
}


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc")
@pytest.mark.parametrize("name", list(_LONG))
def test_sigint_stops_each_long_running_command(tmp_path, name):
    """SIGINT two seconds into the work: one line, status 130 within seconds, no traceback,
    no temporary file left, no child process left."""
    if name == "maneuver":
        pytest.importorskip("casadi")
    if name == "import":
        _long_urdf(tmp_path / "long.urdf", 20000)
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "PYTHONWARNINGS": "ignore"}
    proc = subprocess.Popen([sys.executable, "-m", "chainsat", "-q", *_LONG[name]],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
                            cwd=tmp_path)
    try:
        time.sleep(2.0)
        assert proc.poll() is None, ("finished before the signal", proc.communicate())
        children = _children(proc.pid)
        text, took = _signal_and_wait(proc, signal.SIGINT, 60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, text
    assert "Traceback" not in text, text
    lines = [ln for ln in text.splitlines() if ln.startswith("chainsat:")]
    assert len(lines) == 1 and "interrupted" in lines[0], text
    assert took < 15.0, took  # about a second unloaded: a hang guard
    assert not list(tmp_path.glob(".*.part")) and not list(tmp_path.glob("*.part"))
    assert _alive(children) == []

"""Faults during real runs of the command (subprocesses): signals, a full disk, bad targets.

Everything happens in temporary folders: FIFOs, device nodes and the small tmpfs are made by
the tests themselves (the tmpfs inside a private mount namespace, ``unshare -m``, so nothing
is mounted on the host); tests that the system does not permit are skipped with the reason.
"""

from __future__ import annotations

import os
import shutil
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import xarray as xr

from tests.strategies import TABLE1

CLI = [sys.executable, "-W", "ignore", "-m", "chainsat.cli"]
# Spinning B0 at 3000 rad per radian of orbit makes steps tiny: a run long enough to interrupt
# that has produced only a few output samples (so the partial file is small and quick).
SLOW = ["--orbits", "1000", "--samples-per-orbit", "1", "--dphi-dtheta", "3000,0,0,0,0"]


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONWARNINGS"] = "ignore"
    return env


def _lines(text: str) -> list[str]:
    return [ln for ln in text.splitlines() if ln and not ln.startswith("warning:")]


@pytest.mark.parametrize(("sig", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_during_compiled_run_writes_partial_file(tmp_path, sig, status):
    out = tmp_path / "run.nc"
    proc = subprocess.Popen([*CLI, "simulate", str(TABLE1), *SLOW, "--out", str(out),
                             "--progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=tmp_path, env=_env())
    # wait until the compiled loop is running (the progress bar has drawn on stderr), then a
    # little longer so that some samples exist
    seen: list[str] = []
    reader = threading.Thread(target=lambda: seen.extend(iter(
        lambda: proc.stderr.read(1), "")), daemon=True)
    reader.start()
    deadline = time.monotonic() + 120
    while "orbits [" not in "".join(seen) and time.monotonic() < deadline:
        assert proc.poll() is None, "".join(seen)
        time.sleep(0.1)
    time.sleep(1.5)
    proc.send_signal(sig)
    proc.wait(timeout=60)  # a hang guard, not a speed assertion
    reader.join(timeout=10)
    proc.stdout.read()
    stderr = "".join(seen)
    assert proc.returncode == status, stderr
    errors = [ln for ln in _lines(stderr) if ln.startswith("chainsat:")]
    assert len(errors) == 1 and "interrupted; stopped at t =" in errors[0], stderr
    assert "Traceback" not in stderr
    assert "[INCOMPLETE]" in stderr  # the wrote line
    with xr.open_dataset(out) as ds:
        assert ds.attrs["complete"] == 0 and ds.attrs["status"] == "interrupted"
        assert ds.attrs["backend"] == "compiled"  # --progress no longer forces scipy
        assert 1 < ds.sizes["time"] < 1001
    assert [p.name for p in tmp_path.iterdir()] == ["run.nc"]  # no .part left


def _unshare_available() -> str | None:
    if shutil.which("unshare") is None or shutil.which("mount") is None:
        return "unshare/mount not installed"
    probe = subprocess.run(["unshare", "-m", "sh", "-c", "mount -t tmpfs -o size=16k tmpfs "
                            "/mnt 2>&1 || mount -t tmpfs -o size=16k tmpfs /tmp 2>&1"],
                           capture_output=True, text=True)
    if probe.returncode != 0:
        return f"cannot mount a private tmpfs here: {probe.stdout.strip() or probe.stderr}"
    return None


def _in_private_tmpfs(tmp_path: Path, options: str, command: list[str]):
    """Run ``command`` with a fresh tmpfs at tmp_path/'mnt' in a private mount namespace."""
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    script = (f'mount -t tmpfs -o {options} tmpfs "{mnt}" && exec "$@"')
    return subprocess.run(["unshare", "-m", "sh", "-c", script, "sh", *command],
                          capture_output=True, text=True, cwd=tmp_path, env=_env(),
                          timeout=300), mnt


def test_full_disk_keeps_the_result_in_a_rescue_file(tmp_path):
    reason = _unshare_available()
    if reason:
        pytest.skip(reason)
    res, mnt = _in_private_tmpfs(tmp_path, "size=64k", [
        *CLI, "simulate", str(TABLE1), "--orbits", "2", "--out", str(tmp_path / "mnt/x.nc"),
        "--csv", str(tmp_path / "mnt/x.csv"), "--no-progress"])
    assert res.returncode == 5, res.stderr
    errors = [ln for ln in _lines(res.stderr) if ln.startswith("chainsat:")]
    assert len(errors) == 1 and "no space left on the device" in errors[0], res.stderr
    assert "Traceback" not in res.stderr
    kept = Path(errors[0].rsplit("the result is kept in ", 1)[1])
    assert kept.parent == tmp_path  # the working folder
    with xr.open_dataset(kept) as ds:
        assert ds.attrs["complete"] == 1 and ds.sizes["time"] == 401
    assert list(mnt.iterdir()) == []  # the tmpfs went with its namespace; nothing on the host


def test_full_disk_leaves_no_partial_file(tmp_path):
    reason = _unshare_available()
    if reason:
        pytest.skip(reason)
    target = tmp_path / "mnt" / "x.nc"
    script = ["sh", "-c", f'"$@"; echo "status=$?"; ls -A "{tmp_path / "mnt"}"', "sh",
              *CLI, "simulate", str(TABLE1), "--orbits", "2", "--out", str(target),
              "--no-progress"]
    res, _ = _in_private_tmpfs(tmp_path, "size=64k", script)
    listing = res.stdout.split("status=", 1)[1].splitlines()
    assert listing[0] == "5" and listing[1:] == []  # exit 5, and the tmpfs is empty


def test_read_only_folder_is_refused_before_the_run(tmp_path):
    reason = _unshare_available()
    if reason:
        pytest.skip(reason)
    res, _ = _in_private_tmpfs(tmp_path, "ro,size=64k", [
        *CLI, "simulate", str(TABLE1), "--orbits", "50", "--out",
        str(tmp_path / "mnt" / "x.nc"), "--no-progress"])
    assert res.returncode == 2, res.stderr
    assert "cannot create a file" in res.stderr and "Read-only file system" in res.stderr
    assert "model:" not in res.stdout  # nothing was computed


@pytest.mark.parametrize("kind", ["fifo", "device", "directory"])
def test_special_output_paths_are_refused_and_kept(tmp_path, kind):
    node = tmp_path / "node"
    if kind == "fifo":
        os.mkfifo(node)
    elif kind == "device":
        try:
            os.mknod(node, stat.S_IFCHR | 0o600, os.makedev(1, 3))  # like /dev/null, ours
        except PermissionError as err:
            pytest.skip(f"cannot make a device node here: {err}")
    else:
        node.mkdir()
    before = node.lstat().st_mode
    for flag in ("--out", "--csv", "--plot"):
        res = subprocess.run([*CLI, "simulate", str(TABLE1), "--orbits", "0.2", flag,
                              str(node), "--no-progress"], capture_output=True, text=True,
                             cwd=tmp_path, env=_env(), timeout=120)
        assert res.returncode == 2, res.stderr
        errors = _lines(res.stderr)
        assert len(errors) == 1 and flag in errors[0] and "regular file" in errors[0]
        assert node.lstat().st_mode == before
    res = subprocess.run([*CLI, "sweep", str(TABLE1), "--grid", "B1.mass_kg=20,30", "--out",
                          str(node), "--no-progress"], capture_output=True, text=True,
                         cwd=tmp_path, env=_env(), timeout=120)
    assert res.returncode == 2 and "regular file" in res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["node"]

"""A non-editable install in a read-only environment, run by a user whose home is read-only.

The wheel is built from a copy of the sources and installed into a fresh virtual environment
(its dependencies come from the test environment through a ``.pth`` line); the environment
and HOME are then made read-only: by a read-only bind mount in a private mount namespace when
running as root (root ignores permission bits), by permission bits otherwise.
"""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

import chainsat

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


def _tree(path: Path) -> dict[str, int]:
    return {str(p.relative_to(path)): p.stat().st_size for p in path.rglob("*")}


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    base = tmp_path_factory.mktemp("install")
    src = base / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, src / name)
    shutil.copytree(ROOT / "src", src / "src", ignore=shutil.ignore_patterns(
        "__pycache__", "*.egg-info"))
    build = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "-v", "--no-deps", "--no-build-isolation",
         "--wheel-dir", str(base / "dist"), str(src)], capture_output=True, text=True,
        timeout=300)
    assert build.returncode == 0, build.stdout + build.stderr
    venv = base / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    purelib = Path(subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig."
                                   "get_paths()['purelib'])"], capture_output=True, text=True,
                                  check=True).stdout.strip())
    (purelib / "_test_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    wheel = next((base / "dist").glob("chainsat-*.whl"))
    inst = subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install",
                           "--no-deps", "--no-index", "--no-compile", str(wheel)],
                          capture_output=True, text=True, timeout=300)
    assert inst.returncode == 0, inst.stdout + inst.stderr
    home = base / "home"
    home.mkdir()
    work = base / "work"
    work.mkdir()
    return {"base": base, "build": build.stdout + build.stderr, "venv": venv,
            "purelib": purelib, "home": home, "work": work}


def _run_read_only(inst, *args: str, env: dict[str, str] | None = None):
    """Run ``chainsat ARGS`` with the venv and HOME read-only; returns the completed process."""
    venv, home = inst["venv"], inst["home"]
    full_env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "XDG_"))}
    full_env.update(HOME=str(home), **(env or {}))
    cmd = [str(venv / "bin" / "chainsat"), *args]
    if os.geteuid() == 0:
        if shutil.which("unshare") is None:
            pytest.skip("running as root without unshare: cannot make the venv read-only")
        script = ('mount --bind -o ro "$1" "$1" && mount --bind -o ro "$2" "$2" && shift 2 '
                  '&& exec "$@"')
        cmd = ["unshare", "--mount", "sh", "-c", script, "sh", str(venv), str(home), *cmd]
    else:
        for p in [venv, *venv.rglob("*"), home]:
            if p.is_dir() and not p.is_symlink():
                p.chmod(p.stat().st_mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))
    out = subprocess.run(cmd, capture_output=True, text=True, env=full_env, cwd=inst["work"],
                         timeout=600)
    if os.geteuid() == 0 and out.returncode != 0 and "mount" in out.stderr:
        pytest.skip(f"read-only bind mount not permitted here: {out.stderr.strip()}")
    return out


def test_wheel_builds_without_deprecation_and_ships_examples_and_licence(installed):
    assert "deprecated" not in installed["build"].lower(), installed["build"]
    pkg = installed["purelib"] / "chainsat"
    assert (pkg / "examples" / "table1.toml").read_text() == (
        ROOT / "src" / "chainsat" / "examples" / "table1.toml").read_text()
    licence = next(installed["purelib"].glob("chainsat-*.dist-info/licenses/LICENSE"))
    assert licence.read_text() == (ROOT / "LICENSE").read_text()
    meta = next(installed["purelib"].glob("chainsat-*.dist-info/METADATA")).read_text()
    assert "License-Expression: BSD-3-Clause" in meta
    # Heavy optional parts are extras, not base requirements.
    requires = [line for line in meta.splitlines() if line.startswith("Requires-Dist:")]
    base = [r for r in requires if "extra ==" not in r]
    assert not any("casadi" in r or "dask" in r for r in base), base


def test_read_only_install_runs_with_one_line_about_the_cache(installed):
    before = _tree(installed["venv"])
    out = _run_read_only(installed, "simulate", "table1", "--orbits", "0.2", "--out", "run.nc")
    assert out.returncode == 0, out.stderr
    assert (installed["work"] / "run.nc").stat().st_size > 0
    assert "Traceback" not in out.stderr
    lines = [line for line in out.stderr.splitlines() if "numba cache" in line]
    assert len(lines) == 1 and "NUMBA_CACHE_DIR" in lines[0], out.stderr
    assert _tree(installed["venv"]) == before  # nothing written into the environment


def test_numba_cache_dir_is_honoured_and_site_packages_untouched(installed):
    cache = installed["base"] / "numba-cache"
    cache.mkdir()
    cache.chmod(0o777)
    before = _tree(installed["venv"])
    out = _run_read_only(installed, "simulate", "table1", "--orbits", "0.2", "--out", "r2.nc",
                         env={"NUMBA_CACHE_DIR": str(cache)})
    assert out.returncode == 0, out.stderr
    assert "numba cache" not in out.stderr
    assert any(p.suffix == ".nbi" for p in cache.rglob("*"))  # numba's cache index files
    assert _tree(installed["venv"]) == before


def test_installed_cli_version_and_bundled_examples(installed):
    out = _run_read_only(installed, "--version")
    assert out.stdout.strip() == f"chainsat {chainsat.__version__}"
    listed = _run_read_only(installed, "example", "--list")
    assert listed.returncode == 0
    # a name starts each entry; its description's wrapped lines are indented
    assert {line.split()[0] for line in listed.stdout.splitlines()
            if line and not line[0].isspace()} == {
        p.stem for p in (ROOT / "src" / "chainsat" / "examples").glob("*.toml")}
    text = _run_read_only(installed, "example", "table1")
    assert text.stdout == (ROOT / "src" / "chainsat" / "examples" / "table1.toml").read_text()
    modes = _run_read_only(installed, "modes", "table1")
    assert modes.returncode == 0 and "stability: stable" in modes.stdout, modes.stderr


def test_read_only_install_runs_the_three_dimensional_model(installed):
    """The 3-D kernels live outside chainsat.fast; they too must find a cache place (or the
    private one) before numba defines them."""
    out = _run_read_only(installed, "simulate", "hub_gimbal", "--orbits", "0.02",
                         "--samples-per-orbit", "200", "--out", "run3.nc")
    assert out.returncode == 0, out.stderr
    assert (installed["work"] / "run3.nc").stat().st_size > 0
    assert "Traceback" not in out.stderr

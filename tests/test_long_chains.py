"""Long chains: loading is linear in the bodies, and what would not fit in memory is refused in
one line before anything is allocated (checked under an address-space limit in a subprocess).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

from chainsat.model import Body, Hinge, Orbit, Spacecraft

ROOT = Path(__file__).resolve().parents[1]


def _chain_text(n: int) -> str:
    lines = ['name = "long"', "[orbit]", "altitude_km = 700.0"]
    for k in range(n):
        lines += ["[[body]]", f'name = "B{k}"', "mass_kg = 10.0",
                  "inertia_kg_m2 = [1.0, 2.0, 2.5]", "l_m = [1.0, 0.0, 0.0]"]
        if k:
            lines.append("c_m = [0.5, 0.0, 0.0]")
    lines += ["[[hinge]]", "stiffness_N_m_per_rad = 1.0"] * (n - 1)
    return "\n".join(lines) + "\n"


def test_assembling_a_long_chain_is_linear_in_its_bodies():
    n = 20_000
    bodies = tuple(Body(f"B{k}", 10.0, (1.0, 2.0, 2.5), l=(1.0, 0.0, 0.0),
                        c=(0.5, 0.0, 0.0) if k else (0.0, 0.0, 0.0)) for k in range(n))
    hinges = (Hinge(1.0),) * (n - 1)
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = Spacecraft(bodies, hinges, Orbit("altitude_km", 700.0))
    took = time.perf_counter() - start
    # pairwise name checks (list.count) took ~10 s here; a set takes milliseconds
    assert sc.n_bodies == n and took < 2.0, took
    with pytest.raises(ValueError, match="unique"):
        Spacecraft((*bodies[:-1], bodies[0]), hinges, Orbit("altitude_km", 700.0))


@pytest.mark.skipif(not hasattr(os, "fork") or sys.platform != "linux",
                    reason="RLIMIT_AS in a Linux subprocess")
@pytest.mark.parametrize(("argv", "fits"),
                         [(["simulate", "{model}", "--orbits", "0.01", "--no-progress"], True),
                          (["modes", "{model}", "--all"], False)])
def test_dense_steps_that_would_not_fit_are_refused_in_one_line(tmp_path, argv, fits):
    """A 2,500-body planar chain under 1.2 GB: the full modal analysis needs the N x N
    matrices and is refused in one line; the run needs no N x N object and completes."""
    model = tmp_path / "long.toml"
    model.write_text(_chain_text(2500), encoding="utf-8")
    # 2,500 bodies: the planar equations' N x N coefficients need ~1.6 GB; allow 1.2 GB
    limit = int(1.2 * 2**30)
    code = ("import resource, sys\n"
            f"resource.setrlimit(resource.RLIMIT_AS, ({limit}, {limit}))\n"
            "from chainsat.cli import main\n"
            "sys.exit(main(sys.argv[1:]))\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.run([sys.executable, "-c", code, "-q",
                           *(a.format(model=model) for a in argv)],
                          capture_output=True, text=True, env=env, timeout=120, cwd=tmp_path)
    lines = proc.stderr.strip().splitlines()
    if fits:
        assert proc.returncode == 0, proc.stderr
        return
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and "MemoryError" not in proc.stderr
    error = [ln for ln in lines if ln.startswith("chainsat: error:")]
    assert len(error) == 1 and "2500 bodies" in error[0] and "GB" in error[0], proc.stderr

"""The install-time warm-up compiles what a first simulation needs."""

from __future__ import annotations

import subprocess
import sys


def test_warmup_module_runs_and_reports():
    out = subprocess.run([sys.executable, "-m", "chainsat.fast.warmup"], capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "compiled kernels ready" in out.stdout

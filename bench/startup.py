"""Start-up of the command line, as whole processes: medians of wall and CPU time.

Each command runs as a new process (``python -m chainsat ...`` with this checkout's ``src``
first on the path) after one warm-up run; the table gives the median wall time and the median
CPU time (user + system of the child, from ``os.wait4``) over the runs. CPU time is what to
compare on a shared box; wall time is what a user waits on a quiet one.

    python bench/startup.py [--runs 11]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMMANDS = [
    ("python -c pass", ["-c", "pass"]),
    ("python -c 'import chainsat'", ["-c", "import chainsat"]),
    ("chainsat --version", ["-m", "chainsat", "--version"]),
    ("chainsat --help", ["-m", "chainsat", "--help"]),
    ("chainsat modes table1 (warm)", ["-m", "chainsat", "modes", "table1"]),
]


def run_once(args: list[str], env: dict[str, str]) -> tuple[float, float]:
    """(wall, cpu) seconds of one child process."""
    start = time.perf_counter()
    proc = subprocess.Popen([sys.executable, *args], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, env=env, cwd=ROOT)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(args)} exited {proc.returncode}")
    return wall, usage.ru_utime + usage.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=11, help="counted runs per command")
    runs = parser.parse_args().runs
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    print("| command | median wall (s) | median CPU (s) | runs |\n|---|---|---|---|")
    for label, args in COMMANDS:
        run_once(args, env)  # warm-up: the OS file cache, numba's disk cache
        walls, cpus = zip(*(run_once(args, env) for _ in range(runs)), strict=True)
        print(f"| {label} | {statistics.median(walls):.3f} | {statistics.median(cpus):.3f} "
              f"| {runs} |", flush=True)


if __name__ == "__main__":
    main()

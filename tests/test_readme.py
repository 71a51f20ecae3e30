"""The README's Python blocks run on their own, each in a fresh interpreter, as a reader pastes
them: every name they use is bound in the block, and they finish in seconds."""

from __future__ import annotations

import builtins
import os
import re
import subprocess
import symtable
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BLOCKS = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)


def unbound_names(code: str) -> set[str]:
    """Global names a block reads but neither binds nor imports (nor are builtins)."""
    table = symtable.symtable(code, "README.md", "exec")
    bound, used = set(), set()

    def walk(t: symtable.SymbolTable) -> None:
        for sym in t.get_symbols():
            if t.get_type() == "module" and (sym.is_assigned() or sym.is_imported()):
                bound.add(sym.get_name())
            if sym.is_referenced() and (sym.is_global() or t.get_type() == "module"):
                used.add(sym.get_name())
        for child in t.get_children():
            walk(child)

    walk(table)
    return used - bound - set(dir(builtins))


def test_there_are_blocks_and_each_binds_what_it_uses():
    assert len(BLOCKS) >= 3
    for i, code in enumerate(BLOCKS):
        assert not unbound_names(code), f"README block {i + 1} uses {unbound_names(code)}"


@pytest.mark.parametrize("i", range(len(BLOCKS)))
def test_block_runs_alone_in_seconds(i, tmp_path):
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "MPLBACKEND": "Agg",
           "PYTHONWARNINGS": "ignore"}
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", BLOCKS[i]], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=600)
    elapsed = time.perf_counter() - t0
    assert out.returncode == 0, out.stderr[-2000:]
    assert elapsed < 120, f"README block {i + 1} took {elapsed:.0f} s"

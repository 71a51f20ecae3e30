"""The floors of the package go one way (docs/architecture.md).

The import graph of ``src/chainsat`` is read with ``ast`` from the source, every import
statement counted wherever it stands (module level, inside functions, under
``TYPE_CHECKING``): a lazy import is a dependency all the same. ``from . import x`` counts as an
import of the submodule ``x`` when there is one. The check: no cycle, and no arrow from a
module to one on a higher floor; every module sits on a floor of the table below.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "chainsat"

#: The floors, lowest first: a module may import its own floor and the ones below. A module is
#: on the floor of the longest prefix that names it ("" is the package root, the facade).
FLOORS: list[tuple[str, tuple[str, ...]]] = [
    ("ground", ("_version", "errors", "units", "planets", "rotations", "display", "model",
                "environment", "hooks", "numba_cache", "io.atomic", "io.netcdf", "plotting")),
    ("dynamics", ("dynamics", "fast")),
    ("formats", ("io.model_file",)),
    ("analyses", ("linear", "modal", "simulation", "floquet", "control", "sweep",
                  "sweep_paths", "sweep_response", "batch", "disturbances")),
    ("edge", ("", "_providers", "io", "view", "commands", "cli", "_launch", "__main__", "examples",
              "fast.warmup")),
]


def modules(package: Path = PACKAGE) -> dict[str, tuple[Path, bool]]:
    """Dotted name -> (file, is a package) of every module under ``package``."""
    found = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        if is_package:
            parts.pop()
        found[".".join(parts)] = (path, is_package)
    return found


def import_graph(mods: dict[str, tuple[Path, bool]]) -> dict[str, set[str]]:
    """Module -> the package modules it imports (anywhere in its source)."""
    graph: dict[str, set[str]] = {name: set() for name in mods}
    for name, (path, is_package) in mods.items():
        here = name if is_package else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    parts = here.split(".")
                    if node.level > len(parts):
                        raise ImportError(f"{path}:{node.lineno}: relative import beyond "
                                          "the package")
                    base = ".".join(parts[:len(parts) - node.level + 1]
                                    + ([node.module] if node.module else []))
                else:
                    base = node.module or ""
                for alias in node.names:
                    sub = f"{base}.{alias.name}"
                    targets.append(sub if sub in mods else base)
            for target in targets:
                while target and target not in mods:  # chainsat.x.y.name -> chainsat.x.y
                    target = target.rpartition(".")[0]
                if target and target != name:
                    graph[name].add(target)
    return graph


def floor_of(module: str) -> int | None:
    """Index in :data:`FLOORS` of the floor holding ``module`` (None: on no floor)."""
    name = module.removeprefix("chainsat").removeprefix(".")
    best: tuple[int, int] | None = None
    for level, (_, prefixes) in enumerate(FLOORS):
        for prefix in prefixes:
            if name == prefix or (prefix and name.startswith(prefix + ".")):
                if best is None or len(prefix) > best[1]:
                    best = (level, len(prefix))
    return None if best is None else best[0]


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            for child in children:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                    break
                if child in on_stack:
                    low[node] = min(low[node], index[child])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        found.append(sorted(component))
    return found


def upward_arrows(graph: dict[str, set[str]]) -> list[tuple[str, str]]:
    """(importer, imported) pairs where the imported module sits on a higher floor."""
    floors = {m: floor_of(m) for m in graph}
    return [(a, b) for a in sorted(graph) for b in sorted(graph[a])
            if None not in (floors[a], floors[b]) and floors[b] > floors[a]]  # type: ignore


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    return import_graph(modules())


def test_the_walk_sees_lazy_relative_and_submodule_imports(tmp_path):
    pkg = tmp_path / "chainsat"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "low.py").write_text("def f():\n    from .sub import deep\n")
    (pkg / "sub" / "__init__.py").write_text("from .. import low\n")
    (pkg / "sub" / "deep.py").write_text("from ..low import f\nimport chainsat.sub\n")
    g = import_graph(modules(pkg))
    assert g["chainsat.low"] == {"chainsat.sub.deep"}  # lazy, and the submodule itself
    assert g["chainsat.sub"] == {"chainsat.low"}  # `from .. import low` is the module
    assert g["chainsat.sub.deep"] == {"chainsat.low", "chainsat.sub"}
    assert cycles(g) == [["chainsat.low", "chainsat.sub", "chainsat.sub.deep"]]


def test_every_module_sits_on_a_floor(graph):
    assert [m for m in graph if floor_of(m) is None] == []


def test_no_import_cycle(graph):
    assert cycles(graph) == []


def test_no_upward_import(graph):
    assert upward_arrows(graph) == []


if __name__ == "__main__":  # python tests/test_layers.py [src/chainsat]: the counts
    import sys

    g = import_graph(modules(Path(sys.argv[1]) if len(sys.argv) > 1 else PACKAGE))
    loops = cycles(g)
    print(f"{len(g)} modules, {sum(map(len, g.values()))} import arrows; "
          f"{len(loops)} cycles (largest {max(map(len, loops), default=0)} modules); "
          f"{len(upward_arrows(g))} upward arrows")
    for a, b in upward_arrows(g):
        print(f"  up: {a} -> {b}")

"""Every public name is in the API reference, and every call the docs and messages show exists."""

from __future__ import annotations

import functools
import importlib
import inspect
import re
from pathlib import Path

import chainsat

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "chainsat"


def resolve(path: str):
    """The object at a dotted path, importing modules as far as they go (as mkdocstrings does,
    so ``chainsat.control.maneuver.maneuver`` is the function in the module, not the function's
    attribute)."""
    parts = path.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        return functools.reduce(getattr, parts[cut:], obj)
    raise ImportError(path)


def texts() -> dict[str, str]:
    files = [*sorted((ROOT / "docs").glob("*.md")), ROOT / "README.md", *sorted(SRC.rglob("*.py"))]
    return {str(p.relative_to(ROOT)): p.read_text() for p in files}


def test_every_public_name_is_in_the_api_reference():
    paths = re.findall(r"^::: ([\w.]+)", (ROOT / "docs" / "api.md").read_text(), flags=re.M)
    documented = [resolve(p) for p in paths]
    missing = []
    for name in chainsat.__all__:
        obj = getattr(chainsat, name)
        if any(obj is d for d in documented):
            continue
        if inspect.ismodule(obj) and (any(p.startswith(obj.__name__ + ".") for p in paths)):
            continue  # a module whose members are documented one by one
        if any(inspect.ismodule(d) and getattr(d, name, None) is obj for d in documented):
            continue  # a member of a module documented whole (chainsat.errors)
        missing.append(name)
    assert not missing, f"not in docs/api.md: {missing}"


def test_floquet_is_both_the_documented_call_and_the_module():
    from chainsat.floquet import FloquetResult, floquet

    assert callable(chainsat.floquet)
    assert chainsat.floquet.floquet is floquet and chainsat.floquet.FloquetResult is FloquetResult
    assert chainsat.floquet.__call__.__doc__  # help() on the call says what it is


def test_every_call_shown_in_docs_and_messages_exists():
    bad = []
    for where, text in texts().items():
        for m in re.finditer(r"\bchainsat\.([A-Za-z_][\w.]*\w)\(", text):
            try:  # as typed after ``import chainsat``, else through the module path
                obj = functools.reduce(getattr, m.group(1).split("."), chainsat)
            except AttributeError:
                try:
                    obj = resolve("chainsat." + m.group(1))
                except (ImportError, AttributeError):
                    obj = None
            ok = callable(obj)
            if not ok:
                bad.append(f"{where}: {m.group(0)}")
        # a bare top-level name (``chainsat.floquet``): a package attribute or a submodule
        for m in re.finditer(r"(?<![\w/.])chainsat\.([A-Za-z_]\w*)\b(?![.(/\w-])", text):
            if not hasattr(chainsat, m.group(1)) and not (SRC / m.group(1)).exists() \
                    and not (SRC / f"{m.group(1)}.py").exists():
                bad.append(f"{where}: chainsat.{m.group(1)}")
    assert not bad, bad


def test_every_model_file_key_is_in_the_format_page():
    from chainsat.io import model_file as mf

    page = (ROOT / "docs" / "model-format.md").read_text()
    keys = set().union(mf._TOP, mf._ORBIT, mf._BODY, mf._HINGE, mf._INITIAL,
                       getattr(mf, "_ENVIRONMENT", ()), getattr(mf, "_SURFACE", ()))
    missing = sorted(k for k in keys if not re.search(rf"(?<![\w]){re.escape(k)}(?![\w])", page))
    assert not missing, f"model-file keys not in docs/model-format.md: {missing}"


def test_the_format_pages_full_example_is_a_model():
    import warnings

    page = (ROOT / "docs" / "model-format.md").read_text()
    block = re.findall(r"```toml\n(.*?)```", page, flags=re.S)[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", chainsat.ChainsatWarning)  # Table 1's inertias
        sc = chainsat.loads(block)
    assert sc.n_bodies == 2 and sc.surfaces and sc.orbit.epoch is not None

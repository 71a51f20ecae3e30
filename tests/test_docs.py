"""The documentation holds: the site builds without a warning, the Python page's code runs."""

from __future__ import annotations

import re
import subprocess
import sys
import warnings
from pathlib import Path

import chainsat

ROOT = Path(__file__).resolve().parents[1]


def test_docs_build_strict_without_warnings(tmp_path):
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--config-file",
                          str(ROOT / "mkdocs.yml"), "--site-dir", str(tmp_path / "site")],
                         capture_output=True, text=True, timeout=300)
    log = out.stdout + out.stderr
    assert out.returncode == 0, log
    assert "WARNING" not in log, log
    api = (tmp_path / "site" / "api.html").read_text()
    # The numpy docstrings became parameter tables (one of Body's fields, as its docstring says).
    assert "Principal moments of inertia" in api and "Mass m_p, kg" in api
    assert_works_from_disk(tmp_path / "site")


def assert_works_from_disk(site: Path) -> None:
    """Opened as files (file://, no server, no network), every page finds what it loads and
    what it links: files, not directories (a browser lists a directory instead of its
    index.html), nothing from the network, no script a page from disk may not run."""
    pages = sorted(p for p in site.rglob("*.html") if p.name != "404.html")  # a server's
    assert len(pages) > 10
    problems = []
    for page in pages:
        html = page.read_text()
        for tag, attr, url in re.findall(r"<(script|link|img|a)\b[^>]*?\b(src|href)=\"([^\"]*)\"",
                                         html):
            if url.startswith(("#", "mailto:")) or (tag == "a" and url.startswith("http")):
                continue  # anchors and outbound links the reader follows on purpose
            if re.match(r"[a-z]+:|//", url):
                problems.append(f"{page.name}: <{tag}> loads {url} from the network")
                continue
            target = (page.parent / url.split("#")[0].split("?")[0]).resolve()
            if not target.is_file():
                problems.append(f"{page.name}: <{tag} {attr}={url}> is not a file")
        if "new Worker(" in html or "highlight.min.js" in html:
            problems.append(f"{page.name}: needs a server or a CDN")
    for script in site.rglob("*.js"):
        if "new Worker(" in script.read_text(errors="replace"):
            problems.append(f"{script.relative_to(site)} starts a web worker")
    assert not problems, problems[:20]
    # the code blocks are highlighted at build time (Pygments spans, stylesheet shipped)
    assert '<span class="kn">import</span>' in (site / "python.html").read_text()
    assert (site / "css" / "pygments.css").is_file()


def test_python_page_runs_and_prints_what_it_says(tmp_path, monkeypatch, capsys):
    page = (ROOT / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", page, flags=re.S)
    printed = re.findall(r"```text\n(.*?)```", page, flags=re.S)
    assert blocks and printed
    monkeypatch.chdir(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the page's own model is physical: no warning at all
        exec(compile(blocks[0], "python.md", "exec"), {})
    assert capsys.readouterr().out == printed[0]
    assert (tmp_path / "hub_arm.nc").stat().st_size > 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        namespace: dict = {}
        exec(compile(blocks[1], "python.md", "exec"), namespace)  # the filter silences Table 1
    assert namespace["sc"] == chainsat.load(chainsat.examples.path("table1"))
    for block in blocks[2:]:  # the later examples assert what they show
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            exec(compile(block, "python.md", "exec"), {})

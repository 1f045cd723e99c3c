"""The documentation site builds with warnings as errors, quickly, and holds what it promises:
the method notes, the notebooks with their figures, and an API page for every module.

The build runs ``mkdocs build --strict`` in a subprocess into a temporary folder (the working
tree is not written to). The notebooks are rendered from their stored outputs, not executed.
"""

import importlib.util
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("mkdocs")
pytest.importorskip("mkdocstrings")
pytest.importorskip("mkdocs_jupyter")

ROOT = Path(__file__).resolve().parents[1]
BUILD_TIME_LIMIT_S = 60.0  # measured about 6 s on an idle 2-core machine
METHOD_NOTES = ("imu-drift-correction", "depth-repair", "rate-alignment", "confidence-fusion")


def _load_hook(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "docs" / "hooks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """(folder of the built site, seconds the build took, its log)."""
    out = tmp_path_factory.mktemp("site")
    before = set(ROOT.iterdir())
    start = time.perf_counter()
    run = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
                         cwd=ROOT, capture_output=True, text=True, timeout=600)
    elapsed = time.perf_counter() - start
    assert run.returncode == 0, run.stderr[-4000:]
    assert set(ROOT.iterdir()) == before, "the build wrote into the working tree"
    print(f"mkdocs build --strict: {elapsed:.1f} s")
    return out, elapsed, run.stderr


def test_site_builds_strict_within_the_time_limit(site):
    out, elapsed, _ = site
    assert (out / "index.html").is_file()
    assert elapsed < BUILD_TIME_LIMIT_S


def test_every_module_has_an_api_page(site):
    out, _, _ = site
    hook = _load_hook("api_pages")
    modules = hook.module_names(hook.package_dirs())
    assert "limbtrack.evaluation.figure_style" in modules and "limbtrack.sensors" in modules
    missing = []
    for module in modules:
        parts = module.split(".")
        page, index = out / "reference" / Path(*parts[:-1]) / f"{parts[-1]}.html", out / "reference" / Path(*parts) / "index.html"
        found = page if page.is_file() else index
        if not found.is_file() or f'id="{module}"' not in found.read_text(encoding="utf-8"):
            missing.append(module)
    assert missing == []


def test_api_page_shows_the_docstrings(site):
    out, _, _ = site
    html = (out / "reference" / "limbtrack" / "evaluation" / "figure_style.html").read_text(encoding="utf-8")
    assert "save_figure" in html and "300 dpi PNG and a vector PDF" in html


NOTEBOOK_FIGURES = {"01": 2, "02": 3, "03": 2, "04": 3, "05": 2}  # as tests/test_notebooks.py pins them
EMBEDDED_PNG = re.compile(r'<img[^>]+src="data:image/png;base64,')


def test_notebook_pages_show_their_figures_and_link_the_method_notes(site):
    out, _, _ = site
    pages = {p.stem[:2]: p for p in (out / "notebooks").glob("*.html")}
    assert set(NOTEBOOK_FIGURES) <= set(pages)
    for number, least in NOTEBOOK_FIGURES.items():
        html = pages[number].read_text(encoding="utf-8")
        assert len(EMBEDDED_PNG.findall(html)) >= least, f"notebook {number} is published without its figures"
        notes = re.findall(r'href="\.\./(methods/[^"#]+\.html)', html)
        assert notes, f"notebook {number} links no method note"
        for note in notes:
            assert (out / note).is_file(), f"notebook {number} links a missing {note}"
        assert "../docs/methods/" not in html  # every repository link was turned into a site link


def test_method_notes_are_built(site):
    out, _, _ = site
    for note in METHOD_NOTES:
        html = (out / "methods" / f"{note}.html").read_text(encoding="utf-8")
        assert "eq." in html


DOCSTRING_REMARKS = ("Could not parse line", "Could not find cross-reference target")


def test_no_docstring_remark_at_any_level(site):
    """The build logs no remark about a docstring, not even as info: none is downgraded, none is made."""
    _, _, log = site
    remarks = [line for line in log.splitlines() if any(r in line for r in DOCSTRING_REMARKS)]
    assert remarks == []

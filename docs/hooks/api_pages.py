"""MkDocs hook: the API reference, one page per module, generated from the package list at build time.

The repository's folders install as ``limbtrack.<folder>`` through setuptools' ``package-dir``
mapping (``pyproject.toml``), a layout that a static reader of the source tree (griffe, behind
mkdocstrings) cannot see. ``on_config`` therefore lays out the installed tree in a temporary
folder (``limbtrack/`` holding the facade and one link per mapped folder) and points the
mkdocstrings Python handler at it; ``on_files`` adds a page ``reference/<module path>.md`` for
every module of every mapped package, so a module or package added to the mapping appears
without editing the site's configuration.

``mkdocs build --strict`` fails on every warning, those about docstrings included (a numpy-style
section line griffe cannot parse, a bracket that Markdown reads as a cross-reference): the
docstrings are written so that there are none.
"""

from __future__ import annotations

import atexit
import shutil
import tempfile
import tomllib
from pathlib import Path

from mkdocs.plugins import event_priority
from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[2]
TOP = "limbtrack"
REFERENCE = "reference"
_source_dir: Path | None = None


def package_dirs(root: Path = ROOT) -> dict[str, Path]:
    """``{package: folder}`` from ``[tool.setuptools] package-dir`` of ``root/pyproject.toml``."""
    with open(root / "pyproject.toml", "rb") as f:
        mapping = tomllib.load(f)["tool"]["setuptools"]["package-dir"]
    return {name: (root / folder).resolve() for name, folder in mapping.items()}


def module_names(packages: dict[str, Path]) -> list[str]:
    """Every importable module of the mapped packages, packages first, in name order."""
    names = set()
    for package, folder in packages.items():
        for path in folder.rglob("*.py"):
            parts = path.relative_to(folder).with_suffix("").parts
            if "__pycache__" in parts or any(p.startswith(".") for p in parts):
                continue
            if parts[-1] == "__init__":
                parts = parts[:-1]
            elif parts[-1].startswith("_"):
                continue
            names.add(".".join((package, *parts)))
    return sorted(names, key=lambda n: n.split("."))


def installed_layout(packages: dict[str, Path]) -> Path:
    """A temporary folder holding ``limbtrack/`` as installed: links to each mapped folder."""
    target = Path(tempfile.mkdtemp(prefix="limbtrack-api-"))
    atexit.register(shutil.rmtree, target, ignore_errors=True)
    top = target / TOP
    top.mkdir()
    for item in packages[TOP].iterdir():
        if item.suffix == ".py":
            (top / item.name).symlink_to(item)
    for name, folder in packages.items():
        if name != TOP:
            (top / name.split(".", 1)[1].replace(".", "/")).symlink_to(folder, target_is_directory=True)
    return target


@event_priority(100)  # before mkdocstrings reads its handlers' configuration
def on_config(config):
    """Point mkdocstrings' Python handler at the installed layout."""
    global _source_dir
    _source_dir = installed_layout(package_dirs())
    handler = config.plugins["mkdocstrings"].config.handlers.setdefault("python", {})
    handler["paths"] = [str(_source_dir)]
    return config


def page_text(module: str) -> str:
    """The Markdown of one module's reference page."""
    return f"# `{module}`\n\n::: {module}\n"


def on_files(files, config):
    """Add ``reference/limbtrack/.../<module>.md`` (or ``index.md`` for a package) for every module."""
    packages = package_dirs()
    for module in module_names(packages):
        parts = module.split(".")
        is_package = any(module == name for name in packages) or (
            packages.get(".".join(parts[:2])) is not None
            and (packages[".".join(parts[:2])].joinpath(*parts[2:]) / "__init__.py").exists()
        )
        uri = "/".join([REFERENCE, *parts, "index.md"] if is_package else [REFERENCE, *parts[:-1], parts[-1] + ".md"])
        files.append(File.generated(config, uri, content=page_text(module)))
    return files


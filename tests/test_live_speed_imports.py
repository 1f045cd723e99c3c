"""The lazy exports of ``limbtrack.sensors`` and ``limbtrack.preprocessing`` and what the live path imports.

Both packages import the modules behind their names on first access (PEP 562). Checked here: every
name of ``__all__`` is the object its module defines; the ``TYPE_CHECKING`` imports (what the API
reference and type checkers read) list exactly the lazy table; a submodule sharing a name with one
of its functions (``sensors.wrist_stream``) leaves the package attribute the function, whichever is
imported first; and the live command's modules load neither the simulators nor the loaders nor
scipy.signal at import.
"""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = {"limbtrack.sensors": ROOT / "sensors" / "__init__.py",
            "limbtrack.preprocessing": ROOT / "preprocessing" / "__init__.py"}


def run_python(code: str) -> str:
    """stdout of ``code`` run in a fresh interpreter (the import state of this one left alone)."""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT.parent)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


@pytest.mark.parametrize("package", sorted(PACKAGES))
def test_every_exported_name_is_its_modules_object(package):
    pkg = importlib.import_module(package)
    for name in pkg.__all__:
        value = getattr(pkg, name)
        if name in pkg._OWNER:
            assert value is getattr(importlib.import_module(f"{package}.{pkg._OWNER[name]}"), name), name
        assert name in dir(pkg)
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        getattr(pkg, "not_a_name")


@pytest.mark.parametrize("package", sorted(PACKAGES))
def test_the_static_imports_list_the_lazy_table(package):
    tree = ast.parse(PACKAGES[package].read_text())
    guarded = next(node for node in tree.body if isinstance(node, ast.If)
                   and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING")
    static: dict[str, tuple[str, ...]] = {}
    for node in guarded.body:
        assert isinstance(node, ast.ImportFrom) and node.level == 1
        static[node.module] = static.get(node.module, ()) + tuple(a.name for a in node.names)
    assert static == importlib.import_module(package)._EXPORTS
    # and every lazy name is public
    assert set(importlib.import_module(package)._OWNER) <= set(importlib.import_module(package).__all__)


def test_star_import_gives_every_name():
    out = run_python("from limbtrack.sensors import *; from limbtrack.preprocessing import *; "
                     "import limbtrack.sensors as s, limbtrack.preprocessing as p; "
                     "print(all(n in globals() for n in s.__all__ + p.__all__))")
    assert out == "True"


def test_a_submodule_named_like_its_function_leaves_the_function():
    out = run_python("import sys, limbtrack.sensors.wrist_stream; "
                     "from limbtrack.sensors.wrist_stream import kinect_variance; "
                     "module = sys.modules['limbtrack.sensors.wrist_stream']; "
                     "print(limbtrack.sensors.wrist_stream is module.wrist_stream, callable(kinect_variance))")
    assert out == "True True"


def test_the_live_modules_do_not_import_simulators_loaders_or_scipy_signal():
    out = run_python(
        "import sys, limbtrack.tracking, limbtrack.evaluation.commands.live, limbtrack.evaluation.fusion_runner; "
        "print(' '.join(sorted(m for m in ('limbtrack.sensors.imu_sim', 'limbtrack.sensors.kinect_sim', "
        "'limbtrack.sensors.depth_sim', 'limbtrack.sensors.loaders', 'limbtrack.sensors.calibration', "
        "'limbtrack.preprocessing.time_offset', 'limbtrack.preprocessing.depth_repair', 'scipy.signal', 'scipy.io') "
        "if m in sys.modules)) or 'none')")
    assert out == "none"

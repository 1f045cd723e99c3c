"""The one namespace and the import direction of DESIGN.md, checked on the source text of every module.

Every package is ``limbtrack.<folder>``: preprocessing and estimators never import sensors,
tracking, assessment or evaluation; assessment imports only preprocessing; sensors never imports
tracking, assessment or evaluation; tracking never imports evaluation, assessment or the
simulators of sensors. No module imports a folder by its bare top-level name.
"""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("estimators", "preprocessing", "sensors", "tracking", "assessment", "evaluation")
SIMULATORS = {"sensors.imu_sim", "sensors.kinect_sim", "sensors.depth_sim", "sensors.motion_sampling", "sensors.noise"}
FORBIDDEN = {
    "preprocessing": {"sensors", "estimators", "tracking", "assessment", "evaluation"},
    "estimators": {"sensors", "tracking", "assessment", "evaluation"},
    "assessment": {"sensors", "estimators", "tracking", "evaluation"},
    "sensors": {"tracking", "assessment", "evaluation"},
    "tracking": {"assessment", "evaluation", *SIMULATORS},
    "evaluation": set(),
}
# ``limbtrack.preprocessing.imu_trajectory`` is the DESIGN.md contract name of a sensors-level
# function; preprocessing/__init__.py resolves it lazily from the facade ``limbtrack``, never
# from ``limbtrack.sensors`` (see its docstring).


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(["limbtrack", *parts])


def _imports(path: Path) -> tuple[set[str], set[str]]:
    """(limbtrack-relative module names imported, bare top-level names of our folders imported)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    module = _module_name(path)
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    absolute: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            absolute.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
                absolute.add(target)
                absolute.update(f"{target}.{alias.name}" for alias in node.names)
            elif node.module:
                absolute.add(node.module)
                absolute.update(f"{node.module}.{alias.name}" for alias in node.names)
        elif (  # importlib.import_module("pkg.mod") and __import__("pkg") count too
            isinstance(node, ast.Call)
            and getattr(node.func, "attr", getattr(node.func, "id", None)) in {"import_module", "__import__"}
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
            and not node.args[0].value.startswith(".")
        ):
            absolute.add(node.args[0].value)
    ours = {name.removeprefix("limbtrack.") for name in absolute if name.startswith("limbtrack.")}
    bare = {name.split(".")[0] for name in absolute} & set(PACKAGES)
    return ours, bare


def _sources(folders):
    return [p for folder in folders if (ROOT / folder).is_dir() for p in sorted((ROOT / folder).rglob("*.py"))]


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_import_direction(package):
    offenders = {}
    for path in _sources([package]):
        ours, _ = _imports(path)
        bad = sorted(
            name for name in ours
            if any(name == f or name.startswith(f + ".") for f in FORBIDDEN[package])
        )
        if bad:
            offenders[str(path.relative_to(ROOT))] = bad
    assert offenders == {}


def test_no_module_imports_a_folder_by_its_bare_name():
    folders = [*PACKAGES, "limbtrack", "tests", "benchmarks"]
    offenders = {str(p.relative_to(ROOT)): sorted(_imports(p)[1]) for p in _sources(folders)}
    assert {k: v for k, v in offenders.items() if v} == {}


def test_the_checker_sees_relative_and_absolute_imports(tmp_path, monkeypatch):
    """The rules above can fail: a hand-written module with each kind of import is read right."""
    fake_root = tmp_path
    (fake_root / "preprocessing").mkdir()
    module = fake_root / "preprocessing" / "bad.py"
    module.write_text("from ..sensors import model\nfrom limbtrack.evaluation import cli\nimport sensors\n")
    monkeypatch.setattr(sys.modules[__name__], "ROOT", fake_root)
    ours, bare = _imports(module)
    assert {"sensors", "sensors.model", "evaluation", "evaluation.cli"} <= ours
    assert bare == {"sensors"}


def test_importing_preprocessing_and_estimators_loads_no_higher_layer():
    code = (
        "import sys, limbtrack.preprocessing, limbtrack.estimators; "
        "print(sorted(m for m in sys.modules if m.split('.')[:2] in "
        "(['limbtrack', 'sensors'], ['limbtrack', 'evaluation'], ['limbtrack', 'tracking'])))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("cwd", ["repo", "elsewhere"])
def test_the_folders_are_not_importable_by_their_bare_names(cwd, tmp_path):
    """Only ``limbtrack`` is installed: ``import sensors`` fails, from the repository root too."""
    where = ROOT if cwd == "repo" else tmp_path
    for name in ("sensors", "preprocessing", "estimators", "evaluation"):
        out = subprocess.run([sys.executable, "-c", f"import {name}"], capture_output=True, text=True, cwd=where)
        assert out.returncode != 0
        assert "ImportError" in out.stderr or "ModuleNotFoundError" in out.stderr


def test_facade_names_and_version(tmp_path):
    code = (
        "import limbtrack as lt, importlib.metadata as md; "
        "assert lt.__version__ == md.version('limbtrack'); "
        "assert lt.load_broad is lt.sensors.load_broad and lt.compare is lt.evaluation.compare; "
        "assert lt.imu_trajectory is lt.preprocessing.imu_trajectory is lt.sensors.imu_trajectory; "
        "assert lt.GatedKalman is lt.estimators.GatedKalman; print(lt.__version__)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    cli = subprocess.run([sys.executable, "-m", "limbtrack.evaluation.cli", "--version"], capture_output=True, text=True, cwd=tmp_path)
    assert cli.returncode == 0 and cli.stdout.strip() == f"limbtrack {out.stdout.strip()}"


def test_the_distribution_installs_one_top_level_name():
    """``top_level.txt`` of the installed distribution lists ``limbtrack`` and nothing else, and the
    editable finder maps exactly the package folders under it."""
    import importlib.metadata as md

    dist = md.distribution("limbtrack")
    assert dist.read_text("top_level.txt").split() == ["limbtrack"]
    code = (
        "import importlib.util as u; "
        "print(*[u.find_spec('limbtrack.' + p).submodule_search_locations[0] for p in "
        f"{list(PACKAGES)!r}])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd="/")
    assert [Path(p).resolve() for p in out.stdout.split()] == [ROOT / p for p in PACKAGES]

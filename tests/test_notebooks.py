"""The research notebooks: each runs top to bottom without error in under a minute, draws every
figure it promises, states its purpose and data first, and cites method notes that exist.

Notebooks are executed with the inline backend of Jupyter (what a reader's kernel uses), so a
figure that is drawn shows up as an ``image/png`` output; a code cell tagged ``figure`` must have
one. ``EXPECTED_FIGURES`` pins how many such cells each notebook has (notebook 03 shows figs. 8
and 9, notebook 04 all three variants of fig. 11, ...), so a tag cannot silently go missing. The
notebooks are also stored executed, since the docs site renders their stored outputs: the stored
outputs of the tagged cells are checked too.
"""

import re
import time
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
CELL_TIMEOUT_S = 300  # a hang guard, far above any cell's normal run time
RUN_TIME_LIMIT_S = 60.0
INLINE_BACKEND = "module://matplotlib_inline.backend_inline"
FIGURE_TAG = "figure"
EXPECTED_FIGURES = {  # notebook stem prefix -> code cells tagged as drawing a figure
    "01": 2,  # figs. 4 and 5
    "02": 3,  # fig. 6, its close-up, a real frame: depth in mm with a colour bar
    "03": 2,  # figs. 8 and 9
    "04": 3,  # fig. 11: wrist-raise-bmi160, wrist-raise-mpu6050, broad-14
    "05": 2,  # comparison of RMSE and of RMSE during occlusions
}
LINK = re.compile(r"\]\((?P<target>[^)#\s]+)(?:#[^)]*)?\)")


def figure_cells(notebook) -> list:
    return [c for c in notebook.cells if c.cell_type == "code" and FIGURE_TAG in c.metadata.get("tags", [])]


def images(cell) -> int:
    return sum("image/png" in o.get("data", {}) for o in cell.get("outputs", []))


def cell_label(cell) -> str:
    return cell.source.strip().splitlines()[-1][:80]


@pytest.fixture(scope="module", params=NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def executed(request, tmp_path_factory):
    """(path, the notebook executed afresh with the inline backend, seconds it took)."""
    path = request.param
    monkeypatch = pytest.MonkeyPatch()
    monkeypatch.setenv("MPLBACKEND", INLINE_BACKEND)
    notebook = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(notebook, timeout=CELL_TIMEOUT_S, kernel_name="python3",
                                     resources={"metadata": {"path": str(path.parent)}})
    start = time.perf_counter()
    try:
        client.execute()
    finally:
        monkeypatch.undo()
    elapsed = time.perf_counter() - start
    print(f"{path.name}: executed in {elapsed:.1f} s")
    return path, notebook, elapsed


def test_notebook_executes_without_error_in_under_a_minute(executed):
    path, notebook, elapsed = executed
    errors = [o for c in notebook.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"]
    assert errors == []
    assert elapsed < RUN_TIME_LIMIT_S, f"{path.name} took {elapsed:.0f} s"


def test_every_figure_cell_draws_an_image(executed):
    path, notebook, _ = executed
    cells = figure_cells(notebook)
    assert len(cells) == EXPECTED_FIGURES.get(path.stem[:2], len(cells))
    blank = [cell_label(c) for c in cells if images(c) == 0]
    assert blank == [], f"{path.name}: no figure drawn by {blank}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_stored_notebook_carries_its_figures(path):
    """The docs site renders the stored outputs: every figure cell is stored with its image."""
    notebook = nbformat.read(path, as_version=4)
    cells = figure_cells(notebook)
    assert len(cells) == EXPECTED_FIGURES.get(path.stem[:2], len(cells))
    blank = [cell_label(c) for c in cells if images(c) == 0]
    assert blank == [], (f"{path.name} is stored without the figure of {blank}; re-run "
                         f"jupyter nbconvert --to notebook --execute --inplace {path.relative_to(ROOT)}")


PAPER_NOTEBOOKS = [p for p in NOTEBOOKS if p.stem[:2] in EXPECTED_FIGURES]


@pytest.mark.parametrize("path", PAPER_NOTEBOOKS, ids=[p.stem for p in PAPER_NOTEBOOKS])
def test_first_cell_states_purpose_and_data_and_cites_notes_that_exist(path):
    first = nbformat.read(path, as_version=4).cells[0]
    assert first.cell_type == "markdown"
    assert "**Purpose.**" in first.source and "**Data.**" in first.source
    targets = [m["target"] for m in LINK.finditer(first.source) if not m["target"].startswith("http")]
    notes = [t for t in targets if "docs/methods/" in t]
    assert notes, f"{path.name} cites no method note"
    for target in targets:
        assert (path.parent / target).resolve().is_file(), f"{path.name} links to a missing {target}"


def test_every_paper_notebook_is_there():
    assert sorted(p.stem[:2] for p in PAPER_NOTEBOOKS) == sorted(EXPECTED_FIGURES)

"""``limbtrack compare``: files written, output folder checked first, writes that cannot be half done."""

import importlib

import pandas as pd
import pytest

from limbtrack.evaluation import cli
from limbtrack.evaluation.cli_io import write_atomic
from limbtrack.evaluation.commands import compare as command


def test_writes_results_summary_and_figures(tmp_path, capsys):
    out = tmp_path / "run"
    code = cli.main(["compare", "--scenario", "z-line-occlusion-bmi160", "--seeds", "1", "--workers", "1",
                     "--estimator", "confidence", "gated-kalman", "kinect-hold", "--out", str(out), "--quiet"])
    assert code == 0
    table = pd.read_csv(out / "results.csv")
    assert list(table.columns) == ["scenario", "seed", "estimator", "metric", "value"]
    assert set(table.estimator) == {"confidence", "gated-kalman", "kinect-hold"}
    summary = (out / "summary.md").read_text()
    assert "**confidence** (paper)" in summary and "7.8" in summary and "1.2" in summary
    # the summary's RMSE for the paper's fusion is the one in results.csv
    rmse = table.query("estimator == 'confidence' and metric == 'rmse_mm'").value.item()
    assert f"{rmse:.1f}" in summary
    figures = sorted(p.name for p in (out / "figures").iterdir())
    pngs = ["comparison_occluded_rmse.png", "comparison_rmse.png", "fig9_occlusion.png"]
    assert figures == sorted(pngs + [p.replace(".png", ".pdf") for p in pngs])  # a vector PDF beside each PNG
    assert not [p for p in out.rglob("*") if ".tmp" in p.name]
    assert "![fig9_occlusion](figures/fig9_occlusion.png)" in summary
    assert "results.csv" in capsys.readouterr().out
    # a second run that draws no figure removes the first run's, so none passes for its own
    assert cli.main(["compare", "--scenario", "utd-a9_s1_t1", "--seeds", "1", "--workers", "1", "--estimator",
                     "kinect-hold", "--out", str(out), "--quiet", "--no-figures"]) == 0
    assert list((out / "figures").iterdir()) == []


def test_unwritable_output_folder_fails_before_any_work(tmp_path, monkeypatch, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    ran = []
    harness = importlib.import_module("limbtrack.evaluation.compare")  # the module (the package's name is the function)

    monkeypatch.setattr(harness, "compare", lambda *a, **k: ran.append(1))
    code = cli.main(["compare", "--scenario", "x-move-bmi160", "--seeds", "1", "--out", str(blocker / "out")])
    assert code == 2 and ran == []
    assert f"{blocker} is a file, not a folder" in capsys.readouterr().err


def test_unknown_scenario_is_a_clean_error_listing_valid_names(tmp_path, capsys):
    code = cli.main(["compare", "--scenario", "nope", "--out", str(tmp_path)])
    assert code == 2
    err = capsys.readouterr().err
    assert "unknown name 'nope'" in err and "z-line-occlusion-bmi160" in err and "broad-14" in err


def test_interrupted_write_leaves_neither_file_nor_temporary(tmp_path):
    target = tmp_path / "results.csv"

    def write_then_fail(tmp):
        tmp.write_text("half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_atomic(target, write_then_fail)
    assert list(tmp_path.iterdir()) == []


def test_atomic_write_replaces_an_existing_file(tmp_path):
    target = tmp_path / "summary.md"
    target.write_text("old")
    write_atomic(target, lambda tmp: tmp.write_text("new"))
    assert target.read_text() == "new" and len(list(tmp_path.iterdir())) == 1


def test_scheduler_without_a_cluster_is_a_clean_error():
    pytest.importorskip("distributed")
    from limbtrack.evaluation.executors import make_executor

    with pytest.raises(ValueError, match="cannot connect to the Dask scheduler"):
        with make_executor(scheduler="tcp://127.0.0.1:1", connect_timeout=1.0):
            pass


def test_summary_names_the_command_that_repeats_the_run():
    args = cli.build_parser().parse_args(["compare", "--scenario", "x-move", "--seeds", "2", "--out", "o d"])
    assert command.command_line(args) == "limbtrack compare --scenario x-move --seeds 2 --out 'o d'"


def test_an_interrupted_harness_carries_the_cases_it_finished(monkeypatch):
    """In Python (e.g. Ctrl-C in Jupyter) the KeyboardInterrupt comes back with ``partial``."""
    harness = importlib.import_module("limbtrack.evaluation.compare")
    real, calls = harness.run_case, []

    def stop_at_the_third_case(scenario, seed, estimators, utd_root=None):
        calls.append(seed)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(scenario, seed, estimators, utd_root)

    monkeypatch.setattr(harness, "run_case", stop_at_the_third_case)
    with pytest.raises(KeyboardInterrupt) as info:
        harness.compare("utd-a9_s1_t1", ["kinect-hold"], seeds=4, workers=1)
    partial = info.value.partial
    assert list(partial.columns) == ["scenario", "seed", "estimator", "metric", "value"]
    assert sorted(partial.seed.unique()) == [0, 1] and calls == [0, 1, 2]  # the 4th case never started


def test_local_pool_kills_its_workers_when_the_block_ends_in_an_exception():
    import os
    import time
    from pathlib import Path

    from limbtrack.evaluation.executors import local_pool

    start = time.monotonic()
    with pytest.raises(RuntimeError):
        with local_pool(2) as pool:
            pids = {pool.submit(os.getpid).result() for _ in range(4)}
            pool.submit(time.sleep, 60)
            raise RuntimeError("stop")
    assert time.monotonic() - start < 10  # not the 60 s of the sleeping task
    assert pids and not [p for p in pids if Path(f"/proc/{p}").exists()]  # killed and reaped

"""``compare(utd_root=)`` / ``limbtrack compare --utd-root DIR``: the real group from a UTD-MHAD
folder the project does not ship (here a folder built from shipped files, so the cases can be
checked against the shipped ones)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from limbtrack.evaluation.compare import compare
from limbtrack.evaluation.harness_scenarios import build_case, resolve_scenarios, utd_case
from limbtrack.sensors.loaders.utd_mhad import utd_mhad_paths

from cli_subprocess import one_error_line, run


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A UTD-MHAD folder with two wrist trials and a thigh trial (action 22: a wrist trial's files
    under that name)."""
    root = tmp_path_factory.mktemp("utd")
    (root / "Inertial").mkdir()
    (root / "Skeleton").mkdir()
    for stem, name in (("a9_s1_t1", "a9_s1_t1"), ("a16_s1_t1", "a16_s1_t1"), ("a9_s1_t1", "a22_s1_t1")):
        paths = utd_mhad_paths(stem)
        shutil.copy(paths.inertial, root / "Inertial" / f"{name}_inertial.mat")
        shutil.copy(paths.skeleton, root / "Skeleton" / f"{name}_skeleton.mat")
    return root


def test_the_real_group_is_the_folders_wrist_trials(folder):
    assert resolve_scenarios(None, folder) == ("utd-a9_s1_t1", "utd-a16_s1_t1")  # the thigh trial left out
    assert resolve_scenarios(["real"], folder) == ("utd-a9_s1_t1", "utd-a16_s1_t1")
    assert resolve_scenarios(["synthetic"], folder) == resolve_scenarios(["synthetic"])
    with pytest.raises(ValueError, match="unknown name 'utd-a10_s1_t1'"):  # shipped, but not in the folder
        resolve_scenarios(["utd-a10_s1_t1"], folder)
    case, shipped = build_case("utd-a9_s1_t1", 1, folder), utd_case("a9_s1_t1", 1)
    assert np.array_equal(case.truth_pos, shipped.truth_pos) and np.array_equal(case.truth_t, shipped.truth_t)


def test_compare_runs_the_folders_trials(folder):
    table = compare(["real"], ["kinect-hold", "robust"], seeds=1, workers=1, utd_root=str(folder))
    rmse = table[table.metric == "rmse_mm"].set_index(["scenario", "estimator"]).value
    assert set(rmse.index.get_level_values(0)) == {"utd-a9_s1_t1", "utd-a16_s1_t1"}
    # robust bridges the held-out stretches of these two trials below holding: seed 0 measured 0.49x and
    # 0.87x kinect-hold (0.43x and 0.74x over 5 seeds); strict, no tolerance
    for scenario in ("utd-a9_s1_t1", "utd-a16_s1_t1"):
        assert rmse[(scenario, "robust")] < rmse[(scenario, "kinect-hold")]


def test_a_folder_without_trials_is_refused_at_the_command_line(tmp_path):
    line = one_error_line(run("compare", "--utd-root", str(tmp_path), "--out", str(tmp_path / "out")), "compare")
    assert "no Inertial/ and Skeleton/" in line
    (tmp_path / "Inertial").mkdir()
    (tmp_path / "Skeleton").mkdir()
    line = one_error_line(run("compare", "--utd-root", str(tmp_path), "--out", str(tmp_path / "out")), "compare")
    assert "no right-wrist trial" in line

"""The shipped datasets/ folder: its location, and that each SOURCE.md lists exactly the files
shipped, with their sha256 (so a changed or missing data file is caught)."""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import pytest

from limbtrack import sensors
from limbtrack.sensors.datasets import DATASETS_ENV

FOLDERS = ("broad", "kinect-imu-skip", "rgbd-frames", "utd-mhad")


def test_root_is_the_repository_folder():
    root = sensors.datasets_root()
    assert root == Path(sensors.__file__).resolve().parent.parent / "datasets"
    assert all((root / f / "SOURCE.md").is_file() for f in FOLDERS)


@pytest.mark.parametrize("folder", FOLDERS)
def test_source_md_lists_exactly_the_shipped_files(folder):
    base = sensors.dataset_path(folder)
    listed = dict(
        (Path(p), h) for h, p in re.findall(r"^([0-9a-f]{64})  \./(.+)$", (base / "SOURCE.md").read_text(), re.M)
    )
    shipped = {p.relative_to(base) for p in base.rglob("*") if p.is_file() and p.name != "SOURCE.md"}
    assert set(listed) == shipped
    for rel, digest in listed.items():
        assert hashlib.sha256((base / rel).read_bytes()).hexdigest() == digest, rel


def test_total_size_small():
    total = sum(p.stat().st_size for p in sensors.datasets_root().rglob("*") if p.is_file())
    # the shipped data stay small: about 22.5 MB, of which 17.8 MB are the five BROAD trials the
    # semi-real and fault cases need (3.3-3.9 MB each); a sixth trial or a larger file fails this
    assert total < 25e6


def test_environment_override(tmp_path, monkeypatch):
    (tmp_path / "utd-mhad").mkdir()
    monkeypatch.setenv(DATASETS_ENV, str(tmp_path))
    assert sensors.datasets_root() == tmp_path.resolve()
    assert sensors.dataset_path("utd-mhad") == tmp_path.resolve() / "utd-mhad"
    with pytest.raises(FileNotFoundError, match=f"set {DATASETS_ENV}"):
        sensors.dataset_path("broad", "data_mat")
    assert sensors.shipped_utd_mhad_trials() == []  # the empty folder holds no trials


def test_missing_path_message():
    with pytest.raises(FileNotFoundError, match="not found under the datasets folder"):
        sensors.dataset_path("no-such-dataset")
    assert not sensors.dataset_path("no-such-dataset", must_exist=False).exists()

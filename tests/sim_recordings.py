"""A simulated recording written as the CSV pair the CLI reads, for the CLI tests."""

from __future__ import annotations

from pathlib import Path

from limbtrack.evaluation.cli import main
from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.sensors import write_csv
from limbtrack.sensors.imu_sim import simulate_imu
from limbtrack.sensors.kinect_sim import simulate_kinect


def write_recording(d: Path, scenario: str, seed: int):
    """``d/imu.csv`` and ``d/kinect.csv`` of scenario ``scenario`` at ``seed`` (default IMU and
    Kinect presets, the scenario's occlusions); returns (the scenario, the IMU's truth)."""
    sc = make_scenario(scenario, seed)
    imu, imu_truth = simulate_imu(sc.motion, seed=seed)
    joints, _ = simulate_kinect(sc.motion, occlusions=sc.occlusions, seed=seed)
    write_csv(imu, d / "imu.csv")
    write_csv(joints, d / "kinect.csv")
    return sc, imu_truth


def calibrate(d: Path) -> Path:
    """``limbtrack calibrate`` of ``d``'s pair into ``d/cal.json`` (asserting success); returns its path."""
    assert main(["calibrate", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"),
                 "--out", str(d / "cal.json")]) == 0
    return d / "cal.json"

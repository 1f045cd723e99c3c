"""``limbtrack simulate``: the files it writes hold the scenario's truth and the simulators' output."""

from __future__ import annotations

import json

import numpy as np
import pytest
from matplotlib.image import imread

from limbtrack.evaluation.cli import main
from limbtrack.evaluation.scenarios import SCENARIO_NAMES, make_scenario
from limbtrack.sensors import ImuRecording, JointStream, Trajectory, read_csv, simulate_imu, simulate_kinect

RTOL = 1e-8
"""write_csv keeps 9 significant digits, so values read back agree to a relative 5e-9."""


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim") / "z-occ"
    code = main(["simulate", "--scenario", "z-line-occlusion", "--out", str(out), "--seed", "2",
                 "--imu-preset", "mpu6050", "--kinect-preset", "v1"])
    assert code == 0
    return out


def test_truth_csv_is_the_scenario_trajectory(written):
    truth = read_csv(written / "truth.csv")
    motion = make_scenario("z-line-occlusion", seed=2).motion
    assert isinstance(truth, Trajectory)
    assert truth.t == pytest.approx(motion.t, abs=1e-9)
    assert truth.pos == pytest.approx(motion.pos, rel=RTOL, abs=1e-9)
    assert truth.quat == pytest.approx(motion.quat, rel=RTOL, abs=1e-9)
    # the move: 300 mm nominal toward the camera (earth -y), varied a little by seed 2
    assert 0.28 < motion.pos[0, 1] - truth.pos[-1, 1] < 0.32


def test_imu_csv_is_the_simulated_recording(written):
    imu = read_csv(written / "imu.csv")
    assert isinstance(imu, ImuRecording)
    motion = make_scenario("z-line-occlusion", seed=2).motion
    expected, truth = simulate_imu(motion, "mpu6050", fs=100.0, seed=2)
    assert len(imu) == len(expected) == int(motion.t[-1] * 100) + 1
    assert imu.acc == pytest.approx(expected.acc, rel=RTOL, abs=1e-9)
    assert imu.gyr == pytest.approx(expected.gyr, rel=RTOL, abs=1e-9)
    # at rest the accelerometer's gravity reading is g up to the realised gains and biases
    rest = imu.t < 0.5
    predicted = truth.specific_force[rest] @ truth.acc_gain.T + truth.acc_bias[rest]
    # residual is white noise (σ = 400 µg·√50 ≈ 0.028 m/s²) averaged over 50 samples, plus rounding
    assert np.abs(imu.acc[rest].mean(axis=0) - predicted.mean(axis=0)).max() < 4 * 0.028 / np.sqrt(50) + 0.003


def test_kinect_csv_is_the_simulated_joint_stream(written):
    kinect = read_csv(written / "kinect.csv")
    assert isinstance(kinect, JointStream)
    sc = make_scenario("z-line-occlusion", seed=2)
    expected, truth = simulate_kinect(sc.motion, "v1", sc.occlusions, seed=2)
    assert kinect.joints == expected.joints and "WristRight" in kinect.joints
    assert kinect.t == pytest.approx(truth.t + 0.100, rel=RTOL)  # v1 latency 100 ms
    assert np.array_equal(kinect.state, expected.state)
    lost = kinect.state == 0
    assert np.isnan(kinect.positions[lost]).all()
    assert kinect.positions[~lost] == pytest.approx(expected.positions[~lost], rel=RTOL, abs=1e-9)
    wrist = kinect.index("WristRight")
    (a, b), = sc.occlusions
    inside = (truth.t >= a) & (truth.t < b)
    assert (kinect.state[inside, wrist] != 2).any()  # the occlusion shows in the file
    tracked = (kinect.state[:, wrist] == 2) & ~inside
    # tracked wrist frames outside the occlusion sit within 5σ of the truth (v1 σ ≤ 2 cm at 2.3 m)
    assert np.abs(kinect.positions[tracked, wrist] - truth.positions[tracked, wrist]).max() < 5 * 0.02


def test_overview_png_is_a_real_figure(written):
    image = imread(written / "overview.png")
    assert image.ndim == 3 and image.shape[0] > 500 and image.shape[1] > 500
    rgb = (image[..., :3] * 255).astype(np.uint32)
    colours = np.unique(rgb[..., 0] << 16 | rgb[..., 1] << 8 | rgb[..., 2])
    assert len(colours) > 50  # lines, shading and text, not a blank canvas


def test_scenario_json_records_the_intervals_and_presets(written):
    meta = json.loads((written / "scenario.json").read_text())
    sc = make_scenario("z-line-occlusion", seed=2)
    assert meta["scenario"] == "z-line-occlusion" and meta["seed"] == 2
    assert [tuple(r) for r in meta["rests"]] == list(sc.rests)
    assert [tuple(o) for o in meta["occlusions"]] == list(sc.occlusions)
    assert meta["params"]["distance"] == sc.params["distance"]
    assert (meta["imu_preset"], meta["kinect_preset"], meta["kinect_latency"]) == ("mpu6050", "v1", 0.1)


@pytest.mark.parametrize("name", [n for n in SCENARIO_NAMES if n != "z-line-occlusion"])  # that one: fixture
def test_every_scenario_runs(tmp_path, name):
    assert main(["simulate", "--scenario", name, "--out", str(tmp_path)]) == 0
    for f in ("truth.csv", "imu.csv", "kinect.csv", "overview.png"):
        assert (tmp_path / f).stat().st_size > 1000


def test_unknown_names_list_the_valid_ones(tmp_path, capsys):
    assert main(["simulate", "--scenario", "x_move", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "unknown scenario 'x_move'" in err and "x-move, z-line, z-line-occlusion, wrist-raise, reach-return" in err
    assert main(["simulate", "--scenario", "x-move", "--out", str(tmp_path), "--kinect-preset", "v3"]) == 2
    assert "choose one of: v1, v2" in capsys.readouterr().err
    assert main(["simulate", "--scenario", "x-move", "--out", str(tmp_path), "--imu-preset", "mpu"]) == 2
    assert "bmi160" in capsys.readouterr().err
    assert not (tmp_path / "truth.csv").exists()  # nothing written on bad input

"""``imu_trajectory`` end to end on simulated recordings, and the ``limbtrack imu-track`` command."""

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from limbtrack.evaluation.cli import main
from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.sensors import read_csv, write_csv
from limbtrack.sensors.imu_sim import simulate_imu
from limbtrack.sensors.imu_tracking import imu_trajectory
from limbtrack.sensors.loaders.utd_mhad import shipped_utd_mhad_trials, utd_mhad_paths


@pytest.fixture(scope="module")
def x_move():
    """The paper protocol (scenario x-move, 300 mm) seen by a simulated BMI160 at 100 Hz."""
    scenario = make_scenario("x-move", seed=0)
    recording, truth = simulate_imu(scenario.motion, "bmi160", 100.0, seed=0)
    return recording, truth


def _moved(track, truth):
    """|final displacement| error (m): the paper's measure, independent of the unknown heading."""
    return abs(np.linalg.norm(track.pos[-1]) - np.linalg.norm(truth.pos[-1] - truth.pos[0]))


@pytest.mark.parametrize("method, tolerance", [("zupt", 0.004), ("paper", 0.012)])
def test_final_displacement_against_the_truth(x_move, method, tolerance):
    recording, truth = x_move
    track = imu_trajectory(recording, method)
    # tolerances: about the 95th percentile over 60 seeds in benchmarks/imu_drift.py
    # (zupt 3.4 mm, paper 10.8 mm for the BMI160 preset)
    assert _moved(track, truth) < tolerance
    assert track.pos.shape == (len(recording), 3) and np.all(track.pos[0] == 0)


def test_naive_integration_drifts(x_move):
    recording, truth = x_move
    assert _moved(imu_trajectory(recording, "naive"), truth) > _moved(imu_trajectory(recording, "zupt"), truth)


def test_the_contract_alias_is_the_same_function():
    from limbtrack import preprocessing
    from limbtrack import sensors

    assert preprocessing.imu_trajectory is sensors.imu_trajectory


def test_paper_method_needs_rest_at_both_ends():
    # the wrist raise cut mid-raise: the sensor is turning at the first sample
    scenario = make_scenario("wrist-raise", seed=0)
    recording, _ = simulate_imu(scenario.motion, "bmi160", 100.0, seed=0)
    moving = recording.slice(2.0, recording.t[-1] + 1)
    with pytest.raises(ValueError, match="does not start at rest"):
        imu_trajectory(moving, "paper")
    track = imu_trajectory(moving, "zupt")  # zupt dead-reckons the start back from the final rest
    assert np.all(np.isfinite(track.pos))


def test_sampling_gap_raises(x_move):
    recording, _ = x_move
    keep = np.ones(len(recording), bool)
    keep[200:210] = False  # 0.1 s lost
    gappy = replace(recording, t=recording.t[keep], acc=recording.acc[keep], gyr=recording.gyr[keep],
                    saturated=recording.saturated[keep])
    with pytest.raises(ValueError, match="sampling gap"):
        imu_trajectory(gappy, "zupt")


def test_saturated_samples_raise_unless_allowed(x_move):
    recording, _ = x_move
    sat = np.zeros(len(recording), bool)
    sat[220] = True
    clipped = replace(recording, saturated=sat)
    with pytest.raises(ValueError, match="full-scale"):
        imu_trajectory(clipped, "zupt")
    assert np.all(np.isfinite(imu_trajectory(clipped, "zupt", allow_saturated=True).pos))


def test_unknown_method_and_misplaced_parameters_raise(x_move):
    recording, _ = x_move
    with pytest.raises(ValueError, match="method"):
        imu_trajectory(recording, "kalman")
    with pytest.raises(ValueError, match="method='paper'"):
        imu_trajectory(recording, "zupt", f_min=0.1)


def test_cli_csv_round_trip(x_move, tmp_path):
    recording, truth = x_move
    src = write_csv(recording, tmp_path / "imu.csv")
    before = src.read_bytes()
    out = tmp_path / "track.csv"
    assert main(["imu-track", str(src), "--format", "csv", "--method", "zupt", "--out", str(out)]) == 0
    table = pd.read_csv(out)
    assert list(table.columns) == ["t", "x", "y", "z"]
    track = read_csv(out)
    assert _moved(track, truth) < 0.004  # as the API test above
    assert src.read_bytes() == before  # input untouched


def test_cli_errors_are_clean(tmp_path, capsys):
    assert main(["imu-track", str(tmp_path / "none.csv"), "--format", "csv", "--out", str(tmp_path / "o.csv")]) == 2
    assert "no such file" in capsys.readouterr().err
    joints = tmp_path / "joints.csv"
    joints.write_text("t,x,y,z,state\n0,0,0,1,2\n0.1,0,0,1,2\n")
    assert main(["imu-track", str(joints), "--format", "csv", "--out", str(tmp_path / "o.csv")]) == 2
    assert "not an IMU table" in capsys.readouterr().err


@pytest.mark.skipif(not shipped_utd_mhad_trials(), reason="no UTD-MHAD trial shipped")
def test_cli_utd_mhad_finds_the_skeleton_by_stem(tmp_path, capsys):
    stem = shipped_utd_mhad_trials()[0]  # a 3 s gesture that moves from its first sample to its last
    src = str(utd_mhad_paths(stem).inertial)
    out = tmp_path / "utd.csv"
    # no rest at all: zupt refuses with a clear error instead of inventing one, in the CLI's terms
    assert main(["imu-track", src, "--format", "utd-mhad", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--method zupt needs a rest" in err and "--rest-threshold" in err and "--method naive" in err
    assert "method='naive'" not in err and "min_rest" not in err  # no Python spellings the CLI lacks
    # naive runs but drifts beyond an arm's reach in 3 s: refused unless the user raises --max-reach
    assert main(["imu-track", src, "--format", "utd-mhad", "--method", "naive", "--out", str(out)]) == 2
    assert "beyond an arm's reach" in capsys.readouterr().err and not out.exists()
    assert main(["imu-track", src, "--method", "naive", "--max-reach", "100", "--out", str(out)]) == 0  # auto format
    assert list(pd.read_csv(out).columns) == ["t", "x", "y", "z"]


def test_streaming_tracker_agrees_with_the_batch_form(x_move):
    from limbtrack.preprocessing.zero_velocity import estimate_rest_reference
    from limbtrack.sensors.imu_tracking import StreamingImuTracker

    recording, truth = x_move
    _, gyro_bias = estimate_rest_reference(recording.acc, recording.gyr, recording.fs)
    stream = StreamingImuTracker(recording.fs, gyro_bias=gyro_bias)
    out = [stream.update(t, a, w) for t, a, w in zip(recording.t, recording.acc, recording.gyr)]
    assert out[: stream.delay] == [None] * stream.delay and stream.delay == 53  # 0.53 s at 100 Hz
    emitted = [o for o in out if o is not None] + stream.flush()
    np.testing.assert_array_equal([e[0] for e in emitted], recording.t)
    final = emitted[-1][1]
    batch = imu_trajectory(recording, "zupt").pos[-1]
    # the stream's bias and gravity are running rest means and its AHRS starts from one sample's
    # tilt: it lands within 3 mm of the batch result and, like it, within 4 mm of the truth
    assert np.linalg.norm(final - batch) < 0.003
    assert abs(np.linalg.norm(final) - np.linalg.norm(truth.pos[-1] - truth.pos[0])) < 0.004

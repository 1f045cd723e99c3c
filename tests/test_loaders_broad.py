"""BROAD loader on the shipped trials 14 and 16; expected numbers read by hand with
scipy.io.loadmat(..., squeeze_me=True) and from datasets/broad/SOURCE.md."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.io

from limbtrack import sensors
from limbtrack.sensors.loaders import broad

FS = 285.7142857142857  # sampling_rate stored in both files (= 2000 / 7)


@pytest.fixture(scope="module")
def trial14():
    return sensors.load_broad_trial(sensors.broad_trial_path(14))


@pytest.fixture(scope="module")
def trial16():
    return sensors.load_broad_trial(sensors.broad_trial_path(16))


def test_load_broad_contract(trial14):
    imu, truth = sensors.load_broad(sensors.broad_trial_path(14))
    assert isinstance(imu, sensors.ImuRecording) and isinstance(truth, sensors.Trajectory)
    assert len(imu) == 55402 and len(truth) == 55402 - 5  # 5 opt_pos rows are NaN
    np.testing.assert_array_equal(imu.acc, trial14.imu.acc)


def test_rate_duration_and_first_values(trial14):
    imu = trial14.imu
    assert trial14.fs == pytest.approx(FS, rel=1e-12) and imu.fs == trial14.fs
    assert imu.duration == pytest.approx(55401 / FS, rel=1e-12)  # 193.9 s
    assert imu.duration == pytest.approx(193.9, abs=0.05)  # SOURCE.md rounds to 0.1 s
    # imu_acc[0] and opt_pos[0] of trial 14, read with scipy (printed to 8 decimals, hence 1e-8)
    np.testing.assert_allclose(imu.acc[0], [0.09094129, 0.03151121, 9.80709713], atol=1e-8)
    np.testing.assert_allclose(trial14.truth.pos[0], [0.09504355, -0.56182406, 1.22379571], atol=1e-8)
    assert imu.mag is not None and imu.mag.shape == (55402, 3)
    # at rest |acc| is gravity in m/s² (SOURCE.md: 9.82); 0.05 covers the sensor's bias
    rest_norm = np.median(np.linalg.norm(imu.acc[trial14.rest], axis=1))
    assert rest_norm == pytest.approx(9.82, abs=0.05)


def test_position_gaps_match_source(trial14, trial16):
    g14, g16 = trial14.gaps["opt_pos"], trial16.gaps["opt_pos"]
    # SOURCE.md: opt_pos NaN rows 0.01% (trial 14) and 0.04% (trial 16); by hand: rows 3241-3245 and 1674-1697
    assert (g14.count, g14.n_gaps, g14.longest) == (5, 1, 5)
    assert g14.runs.tolist() == [[3241, 3246]]
    assert round(100 * g14.fraction, 2) == 0.01
    assert (g16.count, g16.n_gaps, g16.longest) == (24, 1, 24)
    assert g16.runs.tolist() == [[1674, 1698]]
    assert round(100 * g16.fraction, 2) == 0.04
    assert g14.times[0, 0] == pytest.approx(3241 / FS) and g14.longest_s == pytest.approx(5 / FS)
    assert "5 of 55402 samples missing" in str(g14)


def test_truth_skips_gap_rows_only(trial14):
    truth = trial14.truth
    assert np.all(np.isfinite(truth.pos))
    assert 3241 / FS not in truth.t and 3240 / FS in truth.t
    np.testing.assert_array_equal(truth.t, trial14.t[trial14.position_valid])


def test_orientation_kept_with_its_mask(trial14, trial16):
    # SOURCE.md: opt_quat NaN in 7.0% (trial 14) and 6.1% (trial 16), all outside the movement phase
    q14, q16 = trial14.gaps["opt_quat"], trial16.gaps["opt_quat"]
    assert (q14.count, q16.count) == (3867, 3268)
    assert round(100 * q14.fraction, 1) == 7.0 and round(100 * q16.fraction, 1) == 6.1
    assert not (trial14.movement & ~trial14.quat_valid).any()
    assert trial14.quat.shape == (55402, 4) and np.isnan(trial14.quat[0]).all()
    valid = trial14.quat[trial14.quat_valid]
    np.testing.assert_allclose(np.linalg.norm(valid, axis=1), 1.0, atol=1e-6)  # stored as unit quaternions
    ori = trial14.orientation_truth()
    assert len(ori) == int((trial14.quat_valid & trial14.position_valid).sum())
    assert ori.quat is not None and np.all(np.isfinite(ori.quat))


def test_rest_phases_match_source(trial14, trial16):
    # SOURCE.md (start s, length s), rounded to 0.1 s
    expected14 = [(0, 42.1), (72.6, 9.0), (103.4, 10.2), (133.5, 10.8), (165.3, 28.6)]
    got = trial14.rest_intervals()
    np.testing.assert_allclose(np.column_stack([got[:, 0], got[:, 1] - got[:, 0]]), expected14, atol=0.051)
    got16 = trial16.rest_intervals()
    np.testing.assert_allclose(np.column_stack([got16[:, 0], got16[:, 1] - got16[:, 0]]), [(0, 35.3), (147.5, 39.3)], atol=0.051)
    # the rest phases are still: SOURCE.md gives the 95th percentile of |gyro| as 0.009 rad/s
    p95 = np.percentile(np.linalg.norm(trial14.imu.gyr[trial14.rest], axis=1), 95)
    assert p95 == pytest.approx(0.009, abs=0.001)


def test_fast_trial_peaks(trial16):
    # SOURCE.md: |acc| up to 97 m/s², |gyro| up to 10.5 rad/s (rounded)
    assert np.max(np.linalg.norm(trial16.imu.acc, axis=1)) == pytest.approx(97, abs=1)
    assert np.max(np.linalg.norm(trial16.imu.gyr, axis=1)) == pytest.approx(10.5, abs=0.1)


def test_groups_from_trials_json(trial14):
    assert trial14.groups == ("all_trials", "undisturbed", "translation", "slow", "with_breaks")
    assert "three breaks" in trial14.description


def test_bad_inputs(tmp_path):
    with pytest.raises(FileNotFoundError, match="no BROAD trial 99"):
        sensors.broad_trial_path(99)
    with pytest.raises(FileNotFoundError, match="no such file"):
        sensors.load_broad(tmp_path / "nope.mat")
    partial = tmp_path / "partial.mat"
    scipy.io.savemat(partial, {"imu_acc": np.zeros((4, 3))})
    with pytest.raises(ValueError, match="no variable 'imu_gyr'"):
        sensors.load_broad(partial)
    data = sensors.broad_trial_path(16).read_bytes()
    cut = tmp_path / "cut.mat"
    cut.write_bytes(data[:100_000])
    with pytest.raises(ValueError, match="cannot be read as a MATLAB .mat file"):
        sensors.load_broad(cut)


def test_inconsistent_lengths(tmp_path):
    n = 10
    contents = {v: np.ones((n, 3)) * 9.81 for v in ("imu_acc", "imu_gyr", "imu_mag", "opt_pos")}
    contents.update(opt_quat=np.tile([1.0, 0, 0, 0], (n - 1, 1)), movement=np.zeros(n, np.uint8), sampling_rate=100.0)
    contents["opt_pos"] = np.ones((n, 3))
    path = tmp_path / "short.mat"
    scipy.io.savemat(path, contents)
    with pytest.raises(ValueError, match="opt_quat has 9 samples but imu_acc has 10"):
        broad.load_broad_trial(path)


def test_input_file_not_modified(trial14):
    path = sensors.broad_trial_path(14)
    before = path.read_bytes()
    sensors.load_broad(path)
    assert path.read_bytes() == before
    assert not trial14.position.flags.writeable


def test_runs_and_gap_report_hand_cases():
    from limbtrack.sensors.loaders.intervals import gap_report, true_runs

    mask = np.array([True, True, False, True, False, False, True])
    assert true_runs(mask).tolist() == [[0, 2], [3, 4], [6, 7]]
    assert true_runs(np.zeros(3, bool)).shape == (0, 2)
    values = np.array([[0.0, 1], [np.nan, 1], [np.inf, 0], [1, 1], [1, np.nan]])
    report = gap_report(values, t=np.arange(5) * 0.5, fs=2.0, field="x")
    assert (report.count, report.n_gaps, report.longest, report.longest_s) == (3, 2, 2, 1.0)
    assert report.runs.tolist() == [[1, 3], [4, 5]] and report.times.tolist() == [[0.5, 1.0], [2.0, 0.5]]
    assert report.fraction == pytest.approx(0.6)
    clean = gap_report(np.ones((4, 3)), t=np.arange(4.0), fs=1.0, field="y")
    assert (clean.count, clean.n_gaps, clean.longest, clean.longest_s) == (0, 0, 0, 0.0)

"""Kinect v2 + phone IMU skip session on the shipped files; expected numbers read by hand with
scipy.io.loadmat (metadata_skip.mat) and matio.load_from_mat (accgyro_skip.mat)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.io

from limbtrack import sensors
from limbtrack.sensors.loaders import skip_session


@pytest.fixture(scope="module")
def session():
    return sensors.load_skip_session()


def test_joint_stream_shape_and_names(session):
    j = session.joints
    assert j.positions.shape == (360, 25, 3) and j.state.shape == (360, 25)
    assert j.joints == sensors.KINECT_V2_JOINTS
    assert j.joints[0] == "SpineBase" and j.index("WristRight") == 10 and j.index("HandRight") == 11
    assert j.joints[20] == "SpineShoulder" and j.joints[24] == "ThumbRight"


def test_tracked_frames_and_states(session):
    j = session.joints
    assert session.body_slot == 0
    assert int(session.body_tracked.sum()) == 344  # SOURCE.md: 344 of 360 frames
    assert np.flatnonzero(~session.body_tracked).tolist() == list(range(16))  # frames 0-15 have no body
    assert (j.state[:16] == sensors.NOT_TRACKED).all() and np.isnan(j.positions[:16]).all()
    # SOURCE.md: 8438 tracked and 162 inferred joint states over the tracked frames
    assert int((j.state == sensors.TRACKED).sum()) == 8438
    assert int((j.state == sensors.INFERRED).sum()) == 162
    # metadata[16].JointPositions[10, :, 0] and JointTrackingState[5:8, 0] (inferred left arm)
    np.testing.assert_allclose(j.positions[16, 10], [0.243631005287, 0.123704344034, 2.924252510071], atol=1e-12)
    assert j.state[16, 5:8].tolist() == [1, 1, 1] and j.state[16, 10] == 2


def test_kinect_rate_and_span(session):
    j = session.joints
    # AbsTime seconds of frames 0 and 359: 32.07590341568 and 44.075725793839 (same minute)
    assert j.t[0] == 0.0
    assert j.t[-1] == pytest.approx(44.075725793839 - 32.07590341568, abs=1e-6)  # 1e-6: AbsTime printed to 12 digits
    assert j.fs == pytest.approx(1 / 0.0331, rel=0.01)  # SOURCE.md: median interval 0.0331 s, about 30 Hz
    assert np.all(np.diff(j.t) > 0)


def test_phone_streams_on_their_own_time_bases(session):
    acc, gyr = session.acc, session.gyr
    assert acc.values.shape == (793, 3) and gyr.values.shape == (405, 3)
    # first rows of the timetables: Acceleration at 17:47:28.752, AngularVelocity at 17:47:28.791
    assert acc.t[0] == 0.0 and gyr.t[0] == pytest.approx(0.039, abs=1e-9)
    np.testing.assert_allclose(acc.values[0], [0.428562, 8.159439, 7.173028], atol=1e-6)
    np.testing.assert_allclose(gyr.values[0], [1.706758, 0.771523, 0.147219], atol=1e-6)
    assert acc.t[-1] == pytest.approx(60.412 - 28.752, abs=1e-9)  # 17:48:00.412
    assert gyr.t[-1] == pytest.approx(60.717 - 28.752, abs=1e-9)  # 17:48:00.717
    assert acc.fs == pytest.approx(50, rel=0.01)  # median interval 0.020 s
    assert gyr.fs == pytest.approx(12.6, rel=0.01)  # intervals 0.079-0.080 s
    assert acc.mean_rate < 30  # slow stretches at 12.6 Hz pull the mean down to about 25 Hz
    assert np.median(np.linalg.norm(acc.values, axis=1)) > 9.0  # m/s² including gravity


def test_clock_offset_explicit(session):
    # Kinect first frame 17:47:32.07590341568 (PC clock) minus first phone sample 17:47:28.752 (phone clock)
    assert session.wall_clock_offset == pytest.approx(32.07590341568 - 28.752, abs=1e-6)
    assert str(session.kinect_start).startswith("2022-01-20T17:47:32.0759")
    assert str(session.phone_start) == "2022-01-20T17:47:28.752000000"
    on_phone = session.kinect_times_on_phone_clock()
    np.testing.assert_allclose(on_phone - session.joints.t, session.wall_clock_offset)
    # SOURCE.md: the IMU span contains the Kinect span
    assert session.acc.t[0] <= on_phone[0] and on_phone[-1] <= session.acc.t[-1]


def test_gyro_interpolation_helper(session):
    rec = session.imu_with_gyro_interpolated_onto_acc_times()
    assert rec.t[0] >= session.gyr.t[0] and rec.t[-1] <= session.gyr.t[-1]
    assert len(rec) == 792  # the first acc sample (t = 0) precedes the first gyro sample (0.039 s)
    # a gyro sample time that is also an acc time must give the gyro value itself
    common = np.intersect1d(np.round(rec.t, 6), np.round(session.gyr.t, 6))
    assert common.size > 0
    k = int(np.flatnonzero(np.isclose(rec.t, common[0], atol=1e-9))[0])
    g = int(np.flatnonzero(np.isclose(session.gyr.t, common[0], atol=1e-9))[0])
    np.testing.assert_allclose(rec.gyr[k], session.gyr.values[g], atol=1e-12)


def test_missing_files_and_wrong_variables(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such file"):
        sensors.load_skip_session(metadata_path=tmp_path / "none.mat")
    wrong = tmp_path / "wrong.mat"
    scipy.io.savemat(wrong, {"frames": np.zeros(3)})
    with pytest.raises(ValueError, match="no variable 'metadata'"):
        sensors.load_skip_session(metadata_path=wrong)
    with pytest.raises(ValueError, match="no variable 'Acceleration'"):
        sensors.load_skip_session(accgyro_path=wrong)


def test_truncated_and_empty_timetable_file(tmp_path):
    data = sensors.dataset_path("kinect-imu-skip", "data", "accgyro_skip.mat").read_bytes()
    cut = tmp_path / "cut.mat"
    cut.write_bytes(data[: len(data) // 3])
    with pytest.raises(ValueError, match="cannot be read as a MATLAB .mat file"):
        skip_session.read_phone_timetables(cut)
    empty = tmp_path / "empty.mat"
    empty.write_bytes(b"")
    with pytest.raises(ValueError, match="the file is empty"):
        skip_session.read_phone_timetables(empty)


def test_bad_body_slot():
    with pytest.raises(ValueError, match="body_slot: 7 is outside 0..5"):
        sensors.load_skip_session(body_slot=7)

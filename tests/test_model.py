"""The data model: validation messages, immutability, and pandas round trips."""

import numpy as np
import pandas as pd
import pytest

from limbtrack.sensors import STANDARD_GRAVITY, ImuRecording, JointStream, Motion, Trajectory


def _imu_arrays(n: int = 50, fs: float = 100.0):
    t = np.arange(n) / fs
    acc = np.tile([0.1, -0.2, STANDARD_GRAVITY], (n, 1))
    gyr = np.tile([0.01, 0.02, -0.03], (n, 1))
    return t, acc, gyr


def test_imu_recording_fields_rate_and_copy():
    t, acc, gyr = _imu_arrays(fs=50.0)
    rec = ImuRecording(t, acc, gyr)
    assert rec.fs == pytest.approx(50.0)
    assert len(rec) == 50
    assert rec.duration == pytest.approx(49 / 50)
    assert not rec.saturated.any()
    # the stored arrays are copies: writing the caller's array leaves the recording unchanged
    acc[0, 0] = 123.0
    assert rec.acc[0, 0] == 0.1
    with pytest.raises(ValueError):
        rec.acc[0, 0] = 5.0  # read-only


def test_constructors_leave_caller_arrays_untouched_and_writable():
    t, acc, gyr = _imu_arrays()
    before = [a.copy() for a in (t, acc, gyr)]
    ImuRecording(t, acc, gyr)
    for a, b in zip((t, acc, gyr), before):
        np.testing.assert_array_equal(a, b)
        assert a.flags.writeable
    pos = np.full((5, 2, 3), 2.0)
    pos[1, 0] = np.nan
    state = np.full((5, 2), 2)
    state[1, 0] = 0
    pos_before, state_before = pos.copy(), state.copy()
    JointStream(np.arange(5) / 30, pos, ["a", "b"], state)
    np.testing.assert_array_equal(pos, pos_before)
    np.testing.assert_array_equal(state, state_before)


@pytest.mark.parametrize(
    "t, message",
    [
        (np.array([0.0, 0.02, 0.01]), "not sorted"),
        (np.array([0.0, 0.01, 0.01]), "duplicated timestamp"),
        (np.array([0.0, np.nan, 0.02]), "timestamp 1 is nan"),
        (np.array([]), "empty input"),
    ],
)
def test_bad_timestamps_are_named(t, message):
    n = t.size
    with pytest.raises(ValueError, match=message):
        ImuRecording(t, np.tile([0, 0, 9.81], (n, 1)), np.zeros((n, 3)))


def test_nan_mismatched_lengths_and_shapes_are_named():
    t, acc, gyr = _imu_arrays()
    bad = acc.copy()
    bad[7, 1] = np.inf
    with pytest.raises(ValueError, match="acc: sample 7 holds NaN or inf"):
        ImuRecording(t, bad, gyr)
    with pytest.raises(ValueError, match="gyr: has 49 samples but t has 50"):
        ImuRecording(t, acc, gyr[:-1])
    with pytest.raises(ValueError, match=r"acc: expected shape \(N, 3\)"):
        ImuRecording(t, acc[:, :2], gyr)


def test_units_in_g_or_deg_per_s_are_refused_with_the_fix():
    t, acc, gyr = _imu_arrays()
    with pytest.raises(ValueError, match="in g, not m/s².*multiply by 9.80665"):
        ImuRecording(t, acc / STANDARD_GRAVITY, gyr)
    fast = gyr.copy()
    fast[10] = [0.0, 0.0, 120.0]  # 120 deg/s written as if it were rad/s
    with pytest.raises(ValueError, match="deg/s.*deg2rad"):
        ImuRecording(t, acc, fast)


def test_joint_stream_nan_only_where_not_tracked_and_mm_refused():
    t = np.arange(4) / 30
    pos = np.full((4, 1, 3), 2.0)
    pos[2, 0] = np.nan
    with pytest.raises(ValueError, match="NaN/inf but its state is 2"):
        JointStream(t, pos, ["WristRight"])
    with pytest.raises(ValueError, match="millimetres: divide by 1000"):
        JointStream(t, np.full((4, 1, 3), 2000.0), ["WristRight"])
    with pytest.raises(ValueError, match="state: values must be 0"):
        JointStream(t, np.ones((4, 1, 3)), ["WristRight"], np.full((4, 1), 3))
    with pytest.raises(KeyError, match="known joints: WristRight"):
        JointStream(t, np.ones((4, 1, 3)), ["WristRight"]).index("Head")


def test_joint_stream_frame_round_trip_keeps_nan_and_states():
    t = np.array([0.0, 0.033, 0.067])
    pos = np.arange(18, dtype=float).reshape(3, 2, 3) / 10 + 1
    state = np.array([[2, 2], [0, 1], [2, 2]])
    pos[1, 0] = np.nan
    js = JointStream(t, pos, ["WristRight", "ElbowRight"], state)
    frame = js.to_frame()
    assert list(frame.columns) == ["t", "joint", "x", "y", "z", "state"]
    assert len(frame) == 6
    back = JointStream.from_frame(frame)
    assert back.joints == ("WristRight", "ElbowRight")
    np.testing.assert_array_equal(back.state, state)
    np.testing.assert_array_equal(back.positions, js.positions)  # NaN compare equal here
    np.testing.assert_array_equal(back.joint("ElbowRight").positions[:, 0], pos[:, 1])


def test_imu_and_trajectory_frame_round_trips():
    t, acc, gyr = _imu_arrays()
    sat = np.zeros(t.size, bool)
    sat[3] = True
    rec = ImuRecording(t, acc, gyr, mag=np.ones((t.size, 3)), saturated=sat)
    back = ImuRecording.from_frame(rec.to_frame())
    np.testing.assert_array_equal(back.acc, rec.acc)
    np.testing.assert_array_equal(back.mag, rec.mag)
    np.testing.assert_array_equal(back.saturated, sat)

    cov = np.tile(np.diag([1e-4, 2e-4, 3e-4]), (t.size, 1, 1))
    cov[:, 0, 1] = cov[:, 1, 0] = 5e-5
    quat = np.tile([1.0, 0, 0, 0], (t.size, 1))
    traj = Trajectory(t, np.c_[t, 2 * t, 3 * t], cov=cov, quat=quat, name="x")
    back = Trajectory.from_frame(traj.to_frame())
    np.testing.assert_array_equal(back.cov, cov)
    np.testing.assert_array_equal(back.quat, quat)
    # linear interpolation of a linear track is exact; outside the span it is NaN
    np.testing.assert_allclose(traj.at([0.105]), [[0.105, 0.21, 0.315]])
    assert np.isnan(traj.at([10.0])).all()


def test_from_frame_names_missing_columns_and_empty_tables():
    with pytest.raises(ValueError, match=r"missing column\(s\) \['gz'\]"):
        ImuRecording.from_frame(pd.DataFrame({c: [0.0] for c in ["t", "ax", "ay", "az", "gx", "gy"]}))
    with pytest.raises(ValueError, match="empty input"):
        Trajectory.from_frame(pd.DataFrame(columns=["t", "x", "y", "z"]))


def test_motion_validates_unit_quaternions_and_gives_truth():
    t = np.arange(3) / 1000
    z = np.zeros((3, 3))
    quat = np.tile([1.0, 0, 0, 0], (3, 1))
    m = Motion(t, z + 1, z, z, quat, z, joints={"WristRight": z + 1}, name="demo")
    truth = m.truth()
    assert truth.name == "demo truth"
    np.testing.assert_array_equal(truth.pos, z + 1)
    with pytest.raises(ValueError, match="unit norm"):
        Motion(t, z, z, z, quat * 2, z)


def test_a_drifting_estimate_far_from_the_origin_is_a_valid_trajectory():
    # a naive double integral of a biased IMU drifts to hundreds of metres; that is a result,
    # not a unit error, so Trajectory keeps it (JointStream, bounded by the camera, refuses it)
    t = np.arange(3.0)
    traj = Trajectory(t, np.c_[t * 500, t, t])
    assert traj.pos[-1, 0] == 1000.0


def test_a_duplicated_joint_timestamp_is_shown_as_a_plain_number():
    import pandas as pd

    frame = pd.DataFrame({"t": [0.5, 0.54, 0.54], "joint": ["A"] * 3, "x": 0.0, "y": 0.0, "z": 2.0, "state": 2})
    with pytest.raises(ValueError, match=r"^t: duplicated timestamp 0.54 for joint 'A'; drop the duplicate rows$"):
        JointStream.from_frame(frame)

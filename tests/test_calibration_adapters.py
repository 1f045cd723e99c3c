"""Fusion-ready wrist streams (sensors.wrist_stream) from the simulators, CSV files and UTD-MHAD."""

import numpy as np
import pytest

from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.preprocessing.frame_alignment import rotation_angle
from limbtrack.sensors import default_camera_pose, simulate_imu, simulate_kinect, write_csv
from limbtrack.sensors.joint_lifting import kinect_noise_variance
from limbtrack.sensors.kinect_sim import KINECT_PRESETS
from limbtrack.sensors.orientation import EarthFrameImu
from limbtrack.sensors.wrist_stream import (
    wrist_stream,
    wrist_stream_from_csv,
    wrist_stream_from_simulation,
    wrist_stream_from_utd_mhad,
)

REACH = dict(repetitions=3, rest_before=0.8, rest_between=0.5, rest_after=0.6)  # about 10.5 s


@pytest.fixture(scope="module")
def reach():
    sc = make_scenario("reach-return", **REACH)
    imu, truth = simulate_imu(sc.motion, "bmi160", fs=100.0, seed=0)
    joints, ktruth = simulate_kinect(sc.motion, "v2", seed=1)
    return sc, imu, truth, joints, ktruth


def test_auto_puts_the_imu_on_the_kinect_clock_in_the_camera_frame(reach):
    sc, imu, truth, joints, ktruth = reach
    ideal = EarthFrameImu(t=truth.t, quat=truth.quat, lin_acc=truth.lin_acc, rest=np.zeros(truth.t.size, bool))
    ws = wrist_stream(ideal, joints)
    # the Kinect stamps frames at capture + 60 ms latency: the IMU must be shifted by that (5 ms target)
    assert ws.offset == pytest.approx(ktruth.latency, abs=5e-3)
    # with the true earth frame the rotation is the camera pose's (2 deg target)
    assert np.degrees(rotation_angle(ws.rotation, default_camera_pose().rotation)) < 2.0
    np.testing.assert_allclose(ws.acc, truth.lin_acc @ ws.rotation.T)
    assert ws.joint.joints == ("WristRight",) and ws.joint.variance is not None


def test_none_uses_the_given_or_default_frame_and_clock(reach):
    _, imu, _, joints, _ = reach
    ws = wrist_stream(imu, joints, calibrate="none")
    assert ws.offset == 0.0 and ws.calibration is None
    np.testing.assert_array_equal(ws.rotation, default_camera_pose().rotation)
    ws2 = wrist_stream(imu, joints, calibrate="none", offset=0.06)
    np.testing.assert_allclose(ws2.t_imu, imu.t + 0.06)
    with pytest.raises(ValueError, match="do not overlap"):
        wrist_stream(imu, joints, calibrate="none", offset=500.0)
    with pytest.raises(ValueError, match="calibrate"):
        wrist_stream(imu, joints, calibrate="maybe")


def test_unreliable_calibration_raises_unless_allowed():
    sc = make_scenario("z-line")       # motion along one axis: the rotation about it is unobservable
    with pytest.raises(ValueError, match="unreliable"):
        wrist_stream_from_simulation(sc.motion)
    ws = wrist_stream_from_simulation(sc.motion, allow_unreliable=True)
    assert not ws.calibration.reliable


def test_csv_streams_get_the_kinect_noise_variance(tmp_path, reach):
    _, imu, _, joints, _ = reach
    wrist = joints.joint("WristRight")
    bare = type(wrist)(t=wrist.t, positions=wrist.positions, joints=wrist.joints, state=wrist.state)  # no variance
    imu_csv = write_csv(imu, tmp_path / "imu.csv")
    kin_csv = write_csv(bare, tmp_path / "kinect.csv")
    ws = wrist_stream_from_csv(imu_csv, kin_csv, calibrate="none")
    expected = kinect_noise_variance(np.abs(bare.positions[:, 0, 2]), bare.state[:, 0], KINECT_PRESETS["v2"])
    tracked = bare.state[:, 0] != 0
    np.testing.assert_allclose(ws.joint.variance[tracked, 0], expected[tracked], rtol=1e-6)  # CSV keeps 9 digits
    with pytest.raises(ValueError, match="not an IMU table"):
        wrist_stream_from_csv(kin_csv, kin_csv)


def test_utd_mhad_adapter():
    ws = wrist_stream_from_utd_mhad("a9_s1_t1", cutoff=2.0, allow_unreliable=True)
    # benchmarks/calibration.py finds 6 ms for this trial (r = 0.98): its skeleton and IMU spans agree
    assert abs(ws.offset) < 0.05
    assert ws.calibration.vector_r > 0.9
    with pytest.raises(ValueError, match="thigh"):
        wrist_stream_from_utd_mhad("a23_s1_t1")

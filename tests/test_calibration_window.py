"""The windowed displacement calibration (sensors.calibration.calibrate_by_windows): recordings
without rests, where the acceleration fit is all the rest-anchored domains leave."""

import numpy as np
import pytest

from limbtrack.preprocessing.frame_alignment import rotation_angle
from limbtrack.sensors import JointStream
from limbtrack.sensors.calibration import calibrate_by_windows, calibrate_imu_to_kinect, window_lag_scan
from limbtrack.sensors.orientation import EarthFrameImu

from test_calibration import POSE, _streams


@pytest.fixture(scope="module")
def reach():
    return _streams(repetitions=3, rest_before=0.8, rest_between=0.5, rest_after=0.6)


def test_window_fit_recovers_offset_and_rotation(reach):
    _, _, kinect, expected_offset, ideal = reach  # ideal: the true linear acceleration, no rest flags
    cal = calibrate_by_windows(ideal, kinect, initial_offset=expected_offset + 0.05, max_offset=0.2)
    # the same targets as the acceleration fit's (5 ms, 2 deg); the only error source is the
    # simulated Kinect v2's joint noise, which 10 s of windows average down well below both
    assert cal.domain == "window"
    assert cal.offset == pytest.approx(expected_offset, abs=5e-3)
    assert np.degrees(rotation_angle(cal.rotation, POSE.rotation)) < 2.0
    # the scan's score peaks at the offset: most of the windowed displacement explained (measured
    # 0.85: within 1 s windows a reach's displacement shape is a few cm, of which the Kinect v2's
    # few-mm joint noise is the unexplained part), and well above any lag 0.1 s away
    assert cal.time.peak > 0.8 and cal.time.margin > 0.1
    assert cal.time.overlap == pytest.approx(kinect.t[-1] - kinect.t[0], abs=1.0)


def test_lag_scan_is_the_residual_minimum(reach):
    _, _, kinect, expected_offset, ideal = reach
    j = kinect.index("WristRight")
    scan = window_lag_scan(ideal, kinect.t, np.asarray(kinect.positions[:, j]), expected_offset, 0.1)
    best = scan.lags[np.nanargmax(scan.correlation)]
    assert abs(best - expected_offset) <= 0.01 + 1e-9  # the grid's own resolution (step 0.02 s)
    far = np.abs(scan.lags - expected_offset) > 0.08
    assert np.all(scan.correlation[far] < scan.peak - 0.05)  # a wrong lag explains visibly less


def test_auto_without_rests_keeps_the_smaller_stated_uncertainty(reach):
    _, _, kinect, _, ideal = reach
    cal = calibrate_imu_to_kinect(ideal, kinect)
    accel = calibrate_imu_to_kinect(ideal, kinect, domain="acceleration")
    window = calibrate_imu_to_kinect(ideal, kinect, domain="window")
    stds = {"acceleration": accel.frame.angle_std_deg, "window": window.frame.angle_std_deg}
    assert cal.domain == min(stds, key=stds.get)
    assert "window" in cal.domain_reason and "acceleration" in cal.domain_reason


def test_gappy_kinect_falls_back_to_the_window_fit(reach):
    # every other 0.4 s of the joint missing: the acceleration grid's guards leave too little,
    # the windows (of tracked frames, each losing its own line) still fit
    _, _, kinect, expected_offset, ideal = reach
    positions = np.array(kinect.positions)
    gaps = (np.floor(np.asarray(kinect.t) / 0.4) % 2) == 1
    positions[gaps] = np.nan
    state = np.array(kinect.state)
    state[gaps] = 0
    gappy = JointStream(t=kinect.t, positions=positions, joints=kinect.joints, state=state, name="gappy")
    cal = calibrate_imu_to_kinect(ideal, gappy, initial_offset=expected_offset, max_offset=0.1)
    assert cal.domain == "window"
    assert np.degrees(rotation_angle(cal.rotation, POSE.rotation)) < 3.0  # half the frames: a wider bound


def test_still_streams_are_refused_or_flagged(reach):
    _, _, kinect, _, ideal = reach
    still_imu = EarthFrameImu(t=ideal.t, quat=ideal.quat, lin_acc=np.zeros_like(ideal.lin_acc), rest=ideal.rest)
    with pytest.raises(ValueError, match="too little motion"):
        calibrate_by_windows(still_imu, kinect)
    rng = np.random.default_rng(3)
    j = kinect.index("WristRight")
    positions = np.array(kinect.positions)
    positions[:, j] = positions[0, j] + rng.normal(0, 0.004, (positions.shape[0], 3))  # jitter only
    noise = JointStream(t=kinect.t, positions=positions, joints=kinect.joints, state=kinect.state, name="noise")
    cal = calibrate_by_windows(ideal, noise)
    assert any("too little motion" in p for p in cal.problems)

"""IMU-to-Kinect calibration (sensors.calibration) on simulated streams with known offset and rotation."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.preprocessing.frame_alignment import rotation_angle
from limbtrack.preprocessing.rotations import to_rotation
from limbtrack.sensors import CameraPose, ImuRecording, JointStream, default_camera_pose, simulate_imu, simulate_kinect
from limbtrack.sensors.calibration import ACC_BIAS_STD, FUSION_MAX_ROTATION_ERROR_DEG, calibrate_imu_to_kinect
from limbtrack.sensors.orientation import EarthFrameImu, earth_frame_imu

CLOCK_SHIFT = 0.237  # s, the IMU clock runs ahead of the scenario's
BASE = default_camera_pose()
POSE = CameraPose(rotation=Rotation.from_euler("zyx", [20, 8, -5], degrees=True).as_matrix() @ BASE.rotation,
                  origin=BASE.origin)


def _streams(name="reach-return", seed=0, **params):
    sc = make_scenario(name, seed=seed, **params)
    imu, truth = simulate_imu(sc.motion, "bmi160", fs=100.0, seed=seed)
    shifted = ImuRecording(t=imu.t + CLOCK_SHIFT, acc=imu.acc, gyr=imu.gyr, fs=imu.fs)
    kinect, ktruth = simulate_kinect(sc.motion, "v2", seed=seed + 100, pose=POSE)
    ideal = EarthFrameImu(t=truth.t + CLOCK_SHIFT, quat=truth.quat, lin_acc=truth.lin_acc,
                          rest=np.zeros(truth.t.size, dtype=bool))
    return shifted, truth, kinect, ktruth.latency - CLOCK_SHIFT, ideal


@pytest.fixture(scope="module")
def reach():
    # about 10.5 s: the "10 s arm movement"
    return _streams(repetitions=3, rest_before=0.8, rest_between=0.5, rest_after=0.6)


def test_ideal_earth_frame_meets_the_targets(reach):
    _, _, kinect, expected_offset, ideal = reach
    cal = calibrate_imu_to_kinect(ideal, kinect)
    # the targets: 5 ms and 2 deg (measured 1.3 ms and 1.2 deg for this seed; the
    # only error source here is the Kinect's joint noise)
    assert cal.offset == pytest.approx(expected_offset, abs=5e-3)
    assert np.degrees(rotation_angle(cal.rotation, POSE.rotation)) < 2.0
    assert cal.vector_r > 0.95 and cal.domain == "acceleration"
    # but a stated std of about 1.5 deg cannot guarantee 2 deg at 95 %: flagged, not confident
    # (over 20 seeds this frame misses 2 deg on 6, benchmarks/calibration.py "ideal")
    assert cal.frame.reliable and cal.frame.angle_bound_deg(0.95) > 2.0
    assert not cal.reliable and not cal.rotation_reliable and cal.offset_reliable
    assert any("error bound" in p for p in cal.problems)
    assert calibrate_imu_to_kinect(ideal, kinect, max_rotation_error_deg=FUSION_MAX_ROTATION_ERROR_DEG).reliable


def test_full_pipeline_from_body_frame_readings(reach):
    imu, truth, kinect, expected_offset, _ = reach
    earth = earth_frame_imu(imu)
    cal = calibrate_imu_to_kinect(earth, kinect)
    # the rotation the data define: camera <- true earth <- the IMU's estimated earth frame
    # (whose heading is that of its initial orientation), over the first rest
    expected = (POSE.rotation @ to_rotation(truth.quat[:50]).mean().as_matrix()
                @ to_rotation(earth.quat[:50]).mean().as_matrix().T)
    assert cal.offset == pytest.approx(expected_offset, abs=5e-3)  # target: 5 ms (measured 0.8 ms)
    err = np.degrees(rotation_angle(cal.rotation, expected))
    # without the accelerometer-bias fit (this earth frame carries no bias response): measured
    # 2.1 deg for this seed (0.5-3.0 over seeds 0-4, benchmarks/calibration.py "no bias fit"): the
    # IMU's accelerometer bias adds to the Kinect noise; the fit's stated uncertainty
    # (about 1.8 deg) must cover the error within 2 sigma
    assert err < 2 * cal.frame.angle_std_deg
    assert err < 3.0


def test_one_axis_motion_is_flagged_not_answered():
    # z-line: the wrist moves along the optical axis only; the rotation about it is unobservable
    _, _, kinect, _, ideal = _streams("z-line")
    cal = calibrate_imu_to_kinect(ideal, kinect)
    assert not cal.reliable
    assert cal.frame.condition < 0.01
    with pytest.raises(ValueError, match="unreliable"):
        cal.require_reliable()


def test_streams_that_do_not_overlap_raise(reach):
    _, truth, kinect, _, ideal = reach
    late = EarthFrameImu(t=ideal.t + 100.0, quat=ideal.quat, lin_acc=ideal.lin_acc, rest=ideal.rest)
    with pytest.raises(ValueError, match="overlap"):
        calibrate_imu_to_kinect(late, kinect)


def test_untracked_or_unknown_joint_raises(reach):
    _, _, kinect, _, ideal = reach
    with pytest.raises(ValueError, match="not in this stream"):
        calibrate_imu_to_kinect(ideal, kinect, joint="KneeLeft")
    state = np.array(kinect.state)
    state[:, kinect.index("WristRight")] = 0
    lost = JointStream(t=kinect.t, positions=kinect.positions, joints=kinect.joints, state=state)
    with pytest.raises(ValueError, match="tracked in fewer than"):
        calibrate_imu_to_kinect(ideal, lost)


def test_a_still_arm_is_flagged_too_weak():
    from limbtrack.sensors import Motion

    t = np.arange(0, 8, 0.001)
    n = t.size
    still = Motion(t=t, pos=np.tile([0.2, 0.0, 1.0], (n, 1)), vel=np.zeros((n, 3)), acc=np.zeros((n, 3)),
                   quat=np.tile([1.0, 0, 0, 0], (n, 1)), gyr=np.zeros((n, 3)), name="still")
    imu, truth = simulate_imu(still, "bmi160", fs=100.0, seed=0)
    kinect, _ = simulate_kinect(still, "v2", seed=1)
    cal = calibrate_imu_to_kinect(imu, kinect)       # noise only: a result, flagged
    assert not cal.reliable
    assert any("too little motion" in p for p in cal.problems)
    exact = EarthFrameImu(t=truth.t, quat=truth.quat, lin_acc=truth.lin_acc, rest=np.ones(truth.t.size, bool))
    with pytest.raises(ValueError, match="too little motion"):  # a constant signal: nothing to correlate
        calibrate_imu_to_kinect(exact, kinect)


def test_offset_can_be_trusted_when_only_the_rotation_is_not(reach):
    _, _, kinect, expected_offset, ideal = reach
    # demand a rotation to 0.1 deg, which 10 s of Kinect noise cannot give (stated 1.2 deg)
    cal = calibrate_imu_to_kinect(ideal, kinect, max_angle_std_deg=0.1)
    assert not cal.reliable and not cal.rotation_reliable
    assert cal.offset_reliable
    assert cal.offset == pytest.approx(expected_offset, abs=5e-3)  # the 5 ms target


def _expected_rotation(truth, earth):
    """camera <- true earth <- the IMU's estimated earth frame, over the first rest (0.5 s)."""
    return (POSE.rotation @ to_rotation(truth.quat[:50]).mean().as_matrix()
            @ to_rotation(earth.quat[:50]).mean().as_matrix().T)


@pytest.mark.parametrize("seed", [0, 1])
def test_fitting_the_accelerometer_bias_meets_the_rotation_target(seed, reach):
    # seeds 0 and 1 are the two of benchmarks/calibration.py's five that missed 2 deg without the
    # bias fit (measured 2.1 and 3.0 deg; with it 1.4 and 1.7 deg)
    imu, truth, kinect, expected_offset, _ = reach if seed == 0 else _streams(
        seed=seed, repetitions=3, rest_before=0.8, rest_between=0.5, rest_after=0.6)
    earth = earth_frame_imu(imu, bias_response=True)
    cal = calibrate_imu_to_kinect(earth, kinect)
    plain = calibrate_imu_to_kinect(earth, kinect, acc_bias_std=None)
    expected = _expected_rotation(truth, earth)
    err = np.degrees(rotation_angle(cal.rotation, expected))
    assert err < 2.0  # the target
    assert err < np.degrees(rotation_angle(plain.rotation, expected)) - 0.5  # the bias was what kept it out
    assert err < 2 * cal.frame.angle_std_deg  # the stated uncertainty (1.5-1.8 deg) covers the error
    assert cal.frame.reliable and plain.acc_bias is None
    assert cal.offset == pytest.approx(expected_offset, abs=5e-3)  # the offset target holds too
    # the fitted bias against the simulated one, on the axes the motion reveals (posterior std
    # below half the prior's; a reach turns the sensor about one axis, whose bias stays unseen):
    # within 3 posterior sigma
    true_bias = truth.acc_bias.mean(axis=0)
    seen = cal.acc_bias_std < 0.5 * ACC_BIAS_STD
    assert seen.sum() >= 2
    np.testing.assert_array_less(np.abs(cal.acc_bias - true_bias)[seen], 3 * cal.acc_bias_std[seen])


def test_a_recording_given_as_readings_gets_the_bias_fit(reach):
    imu, truth, kinect, _, _ = reach
    cal = calibrate_imu_to_kinect(imu, kinect)
    assert cal.acc_bias is not None and cal.acc_bias.shape == (3,)
    assert calibrate_imu_to_kinect(earth_frame_imu(imu), kinect).acc_bias is None  # no response, no bias fit
    with pytest.raises(ValueError, match="acc_bias_std"):
        calibrate_imu_to_kinect(imu, kinect, acc_bias_std=-0.1)
    earth = earth_frame_imu(imu, bias_response=True)
    cut = replace(earth, acc_bias_response=earth.acc_bias_response[:-1])
    with pytest.raises(ValueError, match="acc_bias_response"):
        calibrate_imu_to_kinect(cut, kinect)


def test_one_axis_motion_stays_flagged_with_the_bias_fit():
    imu, _, kinect, _, _ = _streams("z-line")
    cal = calibrate_imu_to_kinect(earth_frame_imu(imu, bias_response=True), kinect)
    assert cal.acc_bias is not None
    assert not cal.reliable and not cal.rotation_reliable
    assert cal.frame.condition < 0.01 and cal.frame.angle_std_deg > 10  # measured 0.000 and 108 deg


def _true_rests(t, rests):
    mask = np.zeros(t.size, dtype=bool)
    for a, b in rests:
        mask |= (t >= a) & (t < b)
    return mask


def test_velocity_domain_recovers_the_rotation_when_the_recording_has_rests():
    # reach-return with the true linear acceleration and its true rests: the ZUPT velocity is then
    # exact, and the velocity fit sees only the Kinect's differentiated noise
    sc = make_scenario("reach-return", seed=0, repetitions=3, rest_before=0.8, rest_between=0.5, rest_after=0.6)
    _, truth, kinect, expected_offset, ideal = _streams(repetitions=3, rest_before=0.8, rest_between=0.5,
                                                        rest_after=0.6)
    # the true acceleration carries no accelerometer bias: its bias response is zero (which lets
    # "auto" weigh the velocity fit, as it does for any earth frame with a response)
    with_rests = replace(ideal, rest=_true_rests(truth.t, sc.rests), acc_bias_response=np.zeros((truth.t.size, 3, 3)))
    cal = calibrate_imu_to_kinect(with_rests, kinect, domain="velocity")
    assert cal.domain == "velocity" and set(cal.fits) == {"velocity"}
    err = np.degrees(rotation_angle(cal.rotation, POSE.rotation))
    # the target (measured 1.66 deg, stated std 1.77 deg at the 2 Hz velocity cutoff; the
    # acceleration fit gives 1.17 and 1.23 here, so "auto" keeps acceleration)
    assert err < 2.0
    assert cal.offset == pytest.approx(expected_offset, abs=5e-3)  # the offset search is the same
    both = calibrate_imu_to_kinect(with_rests, kinect, domain="auto")
    assert set(both.fits) == {"acceleration", "velocity", "position"}
    smaller = min(both.fits, key=lambda d: both.fits[d].angle_std_deg)
    assert both.domain == smaller and smaller in both.domain_reason


def test_a_recording_without_rests_falls_back_to_acceleration_and_says_so(reach):
    _, _, kinect, _, ideal = reach  # the ideal frame has no rest at all (like UTD-MHAD's trials)
    cal = calibrate_imu_to_kinect(ideal, kinect, domain="auto")
    assert cal.domain == "acceleration" and set(cal.fits) == {"acceleration"}
    assert "no motion between two rests" in cal.domain_reason
    with pytest.raises(ValueError, match="no motion between two rests"):
        calibrate_imu_to_kinect(ideal, kinect, domain="velocity")
    with pytest.raises(ValueError, match="domain"):
        calibrate_imu_to_kinect(ideal, kinect, domain="position")


REACH = dict(repetitions=3, rest_before=0.8, rest_between=0.5, rest_after=0.6)


def test_position_domain_is_exact_on_exact_streams(reach):
    # the true linear acceleration with its true rests (an exact ZUPT position) against the
    # Kinect's noise-free joint on the Kinect's clock: the displacement pairs then differ only by
    # the rotation, the IMU's interpolation between samples and the offset's error (0.2 ms here)
    sc = make_scenario("reach-return", seed=0, **REACH)
    _, truth, _, expected_offset, ideal = reach
    _, ktruth = simulate_kinect(sc.motion, "v2", seed=100, pose=POSE)
    clean = JointStream(t=ktruth.t + ktruth.latency, positions=ktruth.positions, joints=ktruth.joints)
    with_rests = replace(ideal, rest=_true_rests(truth.t, sc.rests), acc_bias_response=np.zeros((truth.t.size, 3, 3)))
    cal = calibrate_imu_to_kinect(with_rests, clean, domain="position")
    assert cal.domain == "position" and set(cal.fits) == {"position"}
    # measured 2e-5 deg: 0.01 deg leaves room for the offset's sub-millisecond error times the
    # wrist's speed, and would catch a segment paired at the wrong start or a shift applied twice
    assert np.degrees(rotation_angle(cal.rotation, POSE.rotation)) < 0.01
    assert cal.offset == pytest.approx(expected_offset, abs=5e-3)


@pytest.mark.parametrize("seed", [0, 1])
def test_position_domain_wins_when_the_rests_bound_each_movement(seed, reach):
    # the simulated IMU (bias, noise, gains) with the scenario's true rests, which include the
    # 0.3 s holds between reach and return, against the noisy Kinect v2 joint
    imu, truth, kinect, _, _ = reach if seed == 0 else _streams(seed=seed, **REACH)
    sc = make_scenario("reach-return", seed=seed, **REACH)
    earth = earth_frame_imu(imu, rest=_true_rests(truth.t, sc.rests), bias_response=True)
    cal = calibrate_imu_to_kinect(earth, kinect)
    expected = _expected_rotation(truth, earth)
    assert set(cal.fits) == {"acceleration", "velocity", "position"}
    stds = {d: f.angle_std_deg for d, f in cal.fits.items()}
    # measured: position 1.25 / 1.29 deg against acceleration 1.37 / 1.85 deg
    assert cal.domain == "position" == min(stds, key=stds.get) and "position" in cal.domain_reason
    err = np.degrees(rotation_angle(cal.rotation, expected))
    assert err < 2.0  # the target (measured 1.20 and 0.77 deg)
    # the stated uncertainty covers the error: within 3 stated sigma of the largest axis
    assert err < 3 * cal.frame.angle_std_deg
    assert cal.acc_bias is not None and cal.acc_bias.shape == (3,)


def test_position_domain_widens_its_uncertainty_when_the_rests_miss_the_holds(reach):
    # the detector's own rests miss the 0.3 s holds, so each segment is a whole reach and return
    # (2.7 s) and the ZUPT displacement's orientation-dependent errors grow over the hold; the
    # slow part of the residual then sets the effective sample count, and "auto" keeps acceleration
    imu, truth, kinect, _, _ = reach
    earth = earth_frame_imu(imu, bias_response=True)
    cal = calibrate_imu_to_kinect(earth, kinect)
    assert cal.domain == "acceleration"
    position = cal.fits["position"]
    err = np.degrees(rotation_angle(position.rotation, _expected_rotation(truth, earth)))
    # measured error 4.4 deg with a stated std of 6.6 deg: the stated std must exceed the
    # acceleration fit's (1.47 deg) and the error must stay within 3 of it
    assert position.angle_std_deg > cal.fits["acceleration"].angle_std_deg
    assert err < 3 * position.angle_std_deg


def test_position_domain_needs_rests(reach):
    _, _, kinect, _, ideal = reach
    with pytest.raises(ValueError, match="domain='position'.*no motion between two rests"):
        calibrate_imu_to_kinect(ideal, kinect, domain="position")

"""sensors.session_calibration: a session's camera-frame gravity as a prior on one recording's tilt."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from limbtrack.evaluation.cli import main
from limbtrack.preprocessing.frame_alignment import RotationFit
from limbtrack.preprocessing.time_offset import TimeOffset
from limbtrack.sensors.calibration import ImuKinectCalibration, rotation_bound_problems
from limbtrack.sensors.calibration_file import Calibration
from limbtrack.sensors.loaders.utd_mhad import UTD_MAX_OFFSET, utd_mhad_paths
from limbtrack.sensors.session_calibration import (
    SessionGravity,
    apply_session_gravity,
    session_gate_z2,
    tilt_of,
)

DEG = np.pi / 180


def fitted(rotation, axes, std_deg, problems=()):
    """An ImuKinectCalibration whose rotation fit states covariance axes diag(std²) axesᵀ."""
    std = np.asarray(std_deg, dtype=float) * DEG
    order = np.argsort(std)
    axes = np.asarray(axes, dtype=float)[:, order]
    frame = RotationFit(rotation=rotation, singular_values=np.ones(3), condition=0.5, angle_std=std[order],
                        weakest_axis=axes[:, -1], residual_rms=0.1, n=100, axes=axes)
    time = TimeOffset(offset=0.0, peak=0.9, margin=0.5, at_edge=False, overlap=5.0, lags=np.zeros(1),
                      correlation=np.zeros(1))
    return ImuKinectCalibration(offset=0.0, rotation=rotation, time=time, frame=frame, vector_r=0.9,
                                magnitude_r=0.9, joint="WristRight", problems=tuple(problems), domain="window",
                                domain_reason="window")


def session_around(up_rotation, k, tilt_std_deg, rng):
    """k recordings sharing ``up_rotation``'s up, each with its own heading and a tilt error of
    ``tilt_std_deg`` per axis."""
    return SessionGravity.from_rotations([
        up_rotation @ Rotation.from_rotvec(np.r_[rng.normal(0, tilt_std_deg * DEG, 2), rng.uniform(-np.pi, np.pi)])
        .as_matrix() for _ in range(k)])


def test_tilt_of_is_the_small_angle_error_that_turns_up_onto_the_target():
    # rotation I (up = e_z); target tilted by θ about +y: d = (sin θ, 0, cos θ), y = (d_y, -d_x) = (0, -sin θ),
    # and R exp(-[(0, -θ, 0)]×) = R_y(θ) maps e_z onto the target
    theta = 0.3
    target = np.array([np.sin(theta), 0.0, np.cos(theta)])
    np.testing.assert_allclose(tilt_of(np.eye(3), target), [0.0, -np.sin(theta)], atol=1e-12)
    np.testing.assert_allclose(Rotation.from_rotvec([0.0, theta, 0.0]).as_matrix() @ [0, 0, 1], target, atol=1e-12)


def test_a_weak_tilt_is_set_by_the_session_and_the_heading_kept():
    # the fit: identity, 15 deg tilt std, 0.5 deg heading std; the session: 20 recordings whose up is
    # 20 deg about +y within 0.05 deg. The iterated update must give R_y(20 deg) (heading about z kept)
    rng = np.random.default_rng(0)
    truth = Rotation.from_rotvec([0.0, 20 * DEG, 0.0]).as_matrix()
    session = session_around(truth, 20, 0.05, rng)
    update = apply_session_gravity(fitted(np.eye(3), np.eye(3), [15, 15, 0.5]), session)
    assert update.applied and update.recordings == 20
    err = Rotation.from_matrix(truth.T @ update.calibration.rotation).magnitude() / DEG
    assert err < 0.1  # 0.05 deg per-axis session noise over 20 recordings, the 0.5 deg heading std: well under 0.1
    assert update.correction_deg == pytest.approx(20.0, abs=0.1)
    np.testing.assert_allclose(update.calibration.frame.rotation, update.calibration.rotation)
    # the posterior tilt std is the session's (0.05 deg x sqrt(1 + 1/20)), the heading's stays 0.5 deg
    assert np.max(update.calibration.frame.angle_std) / DEG == pytest.approx(0.5, abs=0.01)
    assert "tilt from the session's 20 other recordings" in update.calibration.domain_reason


def test_the_prior_corrects_the_heading_through_a_weak_axis_that_mixes_it_with_tilt():
    """Monte Carlo: the fit's weak axis (12 deg) is half tilt, half heading; the session (10
    recordings whose up spreads 1 deg about the camera's, as this recording's own true up does)
    fixes the tilt, and through the correlation the heading error shrinks too; the posterior's
    stated covariance stays honest (chi-square(3) mean 3)."""
    rng = np.random.default_rng(1)
    weak = np.array([1.0, 0.0, 1.0]) / np.sqrt(2)
    axes = np.column_stack([[0.0, 1.0, 0.0], np.array([-1.0, 0.0, 1.0]) / np.sqrt(2), weak])
    std = np.array([3.0, 2.0, 12.0])
    cov = axes @ np.diag((std * DEG) ** 2) @ axes.T
    before, after, heading_before, heading_after, z2 = [], [], [], [], []
    for _ in range(400):
        camera = Rotation.from_rotvec(rng.normal(0, 0.5, 3)).as_matrix()
        session = session_around(camera, 10, 1.0, rng)
        truth = camera @ Rotation.from_rotvec(np.r_[rng.normal(0, DEG, 2), 0.0]).as_matrix()
        e = rng.multivariate_normal(np.zeros(3), cov)
        estimate = truth @ Rotation.from_rotvec(e).as_matrix()  # e = log(R_trueᵀ R̂)
        update = apply_session_gravity(fitted(estimate, axes, std), session)
        assert update.applied
        post = Rotation.from_matrix(truth.T @ update.calibration.rotation).as_rotvec()
        frame = update.calibration.frame
        z2.append(np.sum((post @ frame.axes / frame.angle_std) ** 2))
        before.append(np.linalg.norm(e)), after.append(np.linalg.norm(post))
        heading_before.append(abs(e[2])), heading_after.append(abs(post[2]))
    # the weak axis carries 12 deg of which half is tilt: the error must fall well below it
    assert np.mean(after) < 0.5 * np.mean(before)
    assert np.mean(heading_after) < 0.5 * np.mean(heading_before)
    # 400 draws: chi-square(3)'s mean has a standard error of 0.12; the session's sample covariance
    # of 10 recordings makes the prior itself uncertain, so a band of ±0.6 (5 standard errors)
    assert np.mean(z2) == pytest.approx(3.0, abs=0.6)


def test_a_recording_that_disagrees_with_its_session_keeps_its_own_rotation():
    # a confident fit (0.5 deg) whose up is 30 deg from a tight session: z² far above the gate
    rng = np.random.default_rng(2)
    session = session_around(Rotation.from_rotvec([30 * DEG, 0.0, 0.0]).as_matrix(), 8, 0.5, rng)
    cal = fitted(np.eye(3), np.eye(3), [0.5, 0.5, 0.5])
    update = apply_session_gravity(cal, session)
    assert not update.applied and update.z2 > session_gate_z2(8) and update.correction_deg == 0.0
    np.testing.assert_array_equal(update.calibration.rotation, cal.rotation)
    assert "disagrees" in update.calibration.domain_reason


def test_the_error_bound_is_judged_again_on_the_posterior():
    # a fit flagged for its 95 % bound (15 deg tilt std) loses the flag once the session fixes the tilt
    rng = np.random.default_rng(3)
    cal = fitted(np.eye(3), np.eye(3), [15, 15, 0.5])
    flagged = fitted(np.eye(3), np.eye(3), [15, 15, 0.5], problems=rotation_bound_problems(cal.frame, 5.0, "window fit"))
    assert flagged.problems
    update = apply_session_gravity(flagged, session_around(np.eye(3), 12, 0.2, rng), max_rotation_error_deg=5.0)
    assert update.applied and update.calibration.problems == ()


def test_a_session_needs_five_recordings_with_a_rotation():
    rotations = [np.eye(3)] * 4 + [np.full((3, 3), np.nan)]
    with pytest.raises(ValueError, match="at least 5"):
        SessionGravity.from_rotations(rotations)


def test_calibrate_session_option_writes_the_prior_into_the_file(tmp_path, capsys):
    """limbtrack calibrate --session on UTD-MHAD trials of subject 1 (real recordings, one camera):
    the file records how many recordings set the tilt and the innovation; bad sessions are refused."""
    others = ("a9_s1_t2", "a10_s1_t1", "a2_s1_t1", "a3_s1_t1", "a18_s1_t1")
    imu_file = {s: str(utd_mhad_paths(s).inertial) for s in ("a9_s1_t1", *others)}
    for stem in others:
        assert main(["calibrate", "--format", "utd-mhad", "--imu", imu_file[stem],
                     "--out", str(tmp_path / f"{stem}.json")]) == 0
    session = [str(tmp_path / f"{s}.json") for s in others]
    args = ["calibrate", "--format", "utd-mhad", "--imu", imu_file["a9_s1_t1"]]
    capsys.readouterr()
    assert main(args + ["--out", str(tmp_path / "own.json")]) == 0
    assert main(args + ["--out", str(tmp_path / "with.json"), "--session", *session]) == 0
    out = capsys.readouterr().out
    assert "tilt from the session's 5 other recordings" in out
    own, with_session = Calibration.load(tmp_path / "own.json"), Calibration.load(tmp_path / "with.json")
    assert own.session_recordings == 0 and own.session_z2 is None
    assert with_session.session_recordings == 5 and with_session.session_z2 < session_gate_z2(5)
    # the prior only narrows: the stated 95 % bound cannot grow
    assert with_session.rotation_bound_deg <= own.rotation_bound_deg
    again = Calibration.from_dict(with_session.to_dict())
    assert again.session_recordings == 5 and again.session_z2 == with_session.session_z2
    # four files are too few; the output may not be one of the session's files
    assert main(args + ["--out", str(tmp_path / "x.json"), "--session", *session[:4]]) == 2
    assert "at least 5" in capsys.readouterr().err and not (tmp_path / "x.json").exists()
    assert main(args + ["--out", session[0], "--session", *session]) == 2
    assert "inputs are never written" in capsys.readouterr().err


def test_the_gate_is_hotelling_for_few_recordings_and_chi_square_for_many():
    # F(2, 8) at 99.9 % is 18.49 (tables): Hotelling 2 * 9 / 8 * 18.49 = 41.6, over the prior's 9 / 6: 27.7;
    # chi-square(2) at 99.9 %: -2 ln(0.001) = 13.82
    assert session_gate_z2(10) == pytest.approx(27.7, abs=0.05)
    assert session_gate_z2(100_000) == pytest.approx(-2 * np.log(0.001), abs=0.01)
    with pytest.raises(ValueError, match="at least 5"):
        session_gate_z2(4)


@pytest.mark.parametrize("edit", [dict(session_recordings=-1), dict(session_recordings="5"),
                                  dict(session_recordings=True), dict(session_z2=-0.5), dict(session_z2="high")])
def test_a_malformed_session_field_is_named(edit):
    data = Calibration.given(fs=100.0).to_dict()
    data.update(edit)
    with pytest.raises(ValueError, match=next(iter(edit))):
        Calibration.from_dict(data)


def test_a_recording_whose_own_fit_cannot_see_the_tilt_gets_it_from_the_session():
    """z-line-occlusion (motion along one line, simulated IMU and Kinect v2): the fit leaves the
    rotation about the line open and its camera-frame up lands far off; five session recordings
    whose up is within 1 deg per axis of the camera's bring it within their spread."""
    from limbtrack.evaluation.scenarios import make_scenario
    from limbtrack.sensors.calibration_file import estimate_calibration
    from limbtrack.sensors.imu_sim import simulate_imu
    from limbtrack.sensors.kinect_sim import default_camera_pose, simulate_kinect

    camera = np.asarray(default_camera_pose().rotation)
    up = camera @ [0.0, 0.0, 1.0]
    sc = make_scenario("z-line-occlusion", 2)
    imu, _ = simulate_imu(sc.motion, seed=0)
    joints, _ = simulate_kinect(sc.motion, occlusions=sc.occlusions, seed=0)
    session = session_around(camera, 5, 1.0, np.random.default_rng(0))
    own = estimate_calibration(imu, joints)
    refined = estimate_calibration(imu, joints, session=session)
    angle = lambda cal: np.degrees(np.arccos(np.clip(up @ cal.rotation[:, 2], -1, 1)))  # noqa: E731
    assert angle(own) > 30  # the fit alone: tens of degrees off (91 deg at this seed)
    assert refined.session_recordings == 5
    # the session's mean up is off by its 1 deg spread over sqrt(5) per axis, about 0.6 deg: 2 deg is 3 sigma
    assert angle(refined) < 2.0


def test_calibrate_session_gives_each_recording_the_others_prior():
    """Six UTD-MHAD subject-1 trials (one camera): each result is its fit with the other five's
    gravity (the same as estimate_calibration given that session), and the refined camera-frame ups
    spread less than the recordings' own."""
    from limbtrack.sensors import load_utd_mhad_trial
    from limbtrack.sensors.calibration_file import estimate_calibration
    from limbtrack.sensors.calibration_file import calibrate_session

    stems = ("a9_s1_t1", "a9_s1_t2", "a10_s1_t1", "a2_s1_t1", "a3_s1_t1", "a18_s1_t1")
    recordings = [load_utd_mhad_trial(s) for s in stems]
    kwargs = dict(max_offset=UTD_MAX_OFFSET)  # as limbtrack calibrate --format utd-mhad
    refined = calibrate_session(recordings, **kwargs)
    own = [estimate_calibration(imu, joints, **kwargs) for imu, joints in recordings]
    assert [c.session_recordings for c in refined] == [5] * 6
    others = SessionGravity.from_rotations([c.rotation for c in own[1:]])
    np.testing.assert_allclose(refined[0].rotation, estimate_calibration(*recordings[0], session=others, **kwargs).rotation)
    spread = lambda cals: SessionGravity.from_rotations([c.rotation for c in cals]).spread_deg  # noqa: E731
    assert spread(refined) < spread(own)
    with pytest.raises(ValueError, match="at least 6"):
        calibrate_session(recordings[:5], **kwargs)

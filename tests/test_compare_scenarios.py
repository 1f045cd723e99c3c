"""Harness scenarios: frames, truths and hold-outs checked against the data they come from."""

import numpy as np
import pytest
from scipy.ndimage import uniform_filter1d
from scipy.spatial.transform import Rotation

from limbtrack.evaluation.harness_scenarios import (
    DEFAULT_SCENARIOS,
    HARNESS_SCENARIOS,
    build_case,
    chordal_mean_rotation,
    holdout_stretches,
    kinect_acceleration_rotation,
    orientation_rotation,
    resolve_scenarios,
)
from limbtrack.sensors import JointStream, load_utd_mhad_trial
from limbtrack.sensors.kinect_sim import CLEAN
from limbtrack.sensors.orientation import EarthFrameImu


def _clean_kinect_error(case):
    """3-D RMS (m) of the clean Kinect wrist samples against the truth at their capture times."""
    inp = case.inputs
    clean = (case.artefact == CLEAN) & np.all(np.isfinite(inp.kinect_pos), axis=1)
    truth = case.truth_at(inp.t_kinect[clean] - inp.kinect_latency)
    ok = np.all(np.isfinite(truth), axis=1)
    return float(np.sqrt(np.mean(np.sum((inp.kinect_pos[clean][ok] - truth[ok]) ** 2, axis=1))))


def test_synthetic_truth_and_kinect_share_the_camera_frame():
    case = build_case("z-line-occlusion-mpu6050", 1)
    # Kinect v2 noise at 2.5 m is about 6-7 mm per axis (noise_std of the v2 preset), so ~12 mm in 3-D;
    # a frame or time mismatch would give the 0.3 m move or more
    assert _clean_kinect_error(case) < 0.02
    assert case.occlusions and case.occluded(np.array([np.mean(case.occlusions[0])]))[0]


def test_semi_real_kinect_is_simulated_in_the_optical_frame():
    case = build_case("broad-16", 0)
    assert case.group == "semi-real" and case.dense_truth
    assert _clean_kinect_error(case) < 0.02  # same noise bound as above: the stream sits on the optical truth
    assert len(case.occlusions) >= 2  # one in every ~5 s of movement


def test_semi_real_imu_rotation_agrees_with_the_optical_orientation():
    from limbtrack.evaluation.harness_scenarios import broad_case

    a = broad_case(14, 0)
    b = broad_case(14, 0, alignment="oracle-orientation")
    if not a.alignment.startswith("calibration"):
        pytest.skip("the IMU-to-Kinect calibration (sensors.calibration) is not available")
    # the calibration (from the accelerations) and the optical orientation rotate the IMU's
    # acceleration the same way, within 5 degrees overall
    lin_a, lin_b = a.inputs.lin_acc, b.inputs.lin_acc
    cos = np.sum(lin_a * lin_b) / np.sqrt(np.sum(lin_a**2) * np.sum(lin_b**2))
    assert cos > np.cos(np.radians(5.0))


def test_optical_orientation_case_matches_the_optical_acceleration():
    from limbtrack.evaluation.harness_scenarios import broad_case

    case = broad_case(14, 0, optical_orientation=True)
    assert case.inputs.earth_to_camera is None and case.alignment.endswith("optical orientation")
    # the optical orientation puts the specific force into the optical frame, gravity removed: it
    # follows the optical positions' second derivative (both smoothed over 9 samples, 95 ms);
    # measured 0.13 m/s² RMS on this slow trial. 0.3 m/s² is below what a 2 deg rotation error
    # alone would leave (g sin 2 deg = 0.34 m/s² of gravity)
    t, lin = case.inputs.t_imu, case.inputs.lin_acc
    truth = case.truth_at(t)
    ok = np.all(np.isfinite(truth), axis=1)
    acc = np.gradient(np.gradient(truth[ok], t[ok], axis=0), t[ok], axis=0)
    smooth, lin_s = (uniform_filter1d(x, 9, axis=0)[5:-5] for x in (acc, lin[ok]))
    assert np.sqrt(np.mean(np.sum((lin_s - smooth) ** 2, axis=1))) < 0.3
    assert np.abs(np.mean(lin[ok], axis=0)).max() < 0.1  # measured 0.014 m/s²: no gravity left in


def test_real_case_holds_out_kinect_samples_and_scores_on_them():
    imu, joints = load_utd_mhad_trial("a9_s1_t1")
    case = build_case("utd-a9_s1_t1", 0)
    j = joints.index("WristRight")
    held = np.isin(joints.t, case.truth_t)
    assert held.sum() == case.truth_t.size > 0
    np.testing.assert_array_equal(case.truth_pos, joints.positions[held, j])  # the raw samples, untouched
    assert np.all(np.isnan(case.inputs.kinect_pos[held]))  # hidden from the estimators
    assert np.all(case.inputs.kinect_state[held] == 0)
    assert np.all(np.isfinite(case.inputs.kinect_pos[~held]))
    assert np.all(case.occluded(case.truth_t))


def test_holdout_stretches_fit_inside_the_span_without_overlap():
    t = np.linspace(0.0, 4.0, 77)
    for seed in range(5):
        stretches = holdout_stretches(t, seed, n=3, length=0.4, margin=0.3)
        assert len(stretches) == 3
        starts = [a for a, _ in stretches]
        assert starts == sorted(starts)
        for (a, b), nxt in zip(stretches, stretches[1:] + ((np.inf, np.inf),)):
            assert 0.3 <= a and b <= 4.0 - 0.3 + 1e-12 and b - a == pytest.approx(0.4) and b < nxt[0]
    assert holdout_stretches(np.linspace(0, 0.5, 10), 0) == ()  # too short for any


def test_orientation_rotation_recovers_a_known_heading_offset():
    rng = np.random.default_rng(3)
    est = Rotation.random(50, random_state=rng)
    offset = Rotation.from_euler("z", 37.0, degrees=True) * Rotation.from_euler("x", 3.0, degrees=True)
    true = offset * est
    to_wxyz = lambda r: np.roll(r.as_quat(), 1, axis=1)  # noqa: E731
    R = orientation_rotation(to_wxyz(true), to_wxyz(est))
    np.testing.assert_allclose(R, offset.as_matrix(), atol=1e-12)


def test_chordal_mean_of_one_rotation_is_itself():
    R = Rotation.from_euler("xyz", [10, -20, 30], degrees=True).as_matrix()
    np.testing.assert_allclose(chordal_mean_rotation(np.stack([R, R])), R, atol=1e-12)


def test_kinect_acceleration_rotation_recovers_the_camera_rotation():
    t = np.arange(0.0, 4.0, 0.01)
    p_earth = np.stack([0.2 * np.sin(2 * t), 0.15 * np.cos(3 * t), 0.1 * np.sin(5 * t)], axis=1)
    a_earth = np.stack([-0.8 * np.sin(2 * t), -1.35 * np.cos(3 * t), -2.5 * np.sin(5 * t)], axis=1)
    R = Rotation.from_euler("zyx", [120, 10, -35], degrees=True).as_matrix()
    tk = t[::3]
    joints = JointStream(t=tk, positions=(p_earth[::3] @ R.T)[:, None, :], joints=("WristRight",))
    earth = EarthFrameImu(t=t, quat=np.tile([1.0, 0, 0, 0], (t.size, 1)), lin_acc=a_earth, rest=np.zeros(t.size, bool))
    got = kinect_acceleration_rotation(earth, joints)
    # second differences at 33 Hz of motion up to 5 rad/s and one-interval IMU means: about 1 deg of error
    angle = np.degrees(Rotation.from_matrix(got @ R.T).magnitude())
    assert angle < 2.0


def test_resolve_groups_base_names_and_defaults():
    assert resolve_scenarios(None) == DEFAULT_SCENARIOS
    assert resolve_scenarios(["x-move"]) == ("x-move-mpu6050", "x-move-bmi160")
    assert set(resolve_scenarios("semi-real")) == {"broad-14", "broad-16", "broad-21", "broad-24", "broad-27"}
    faults = resolve_scenarios("faults")
    assert len(faults) == 10 and not set(faults) & set(DEFAULT_SCENARIOS)  # faults run on demand only
    real = resolve_scenarios("real")
    assert len(real) == 31 and all(HARNESS_SCENARIOS[n][0] == "real" for n in real)
    assert resolve_scenarios(["x-move-bmi160", "x-move"]) == ("x-move-bmi160", "x-move-mpu6050")
    assert {HARNESS_SCENARIOS[n][0] for n in DEFAULT_SCENARIOS} == {"synthetic", "semi-real", "real"}
    with pytest.raises(ValueError, match="valid names are the groups synthetic, semi-real, real, faults, all"):
        resolve_scenarios(["walking"])


def test_gate_decisions_line_up_with_the_kinect_samples_they_judged():
    from limbtrack.evaluation.estimator_runs import run_estimator
    from limbtrack.sensors.kinect_sim import JUMP

    case = build_case("z-line-occlusion-bmi160", 0)
    result = run_estimator("gated-kalman", case)
    jumps = (case.artefact == JUMP) & result.decided
    clean = (case.artefact == CLEAN) & result.decided
    assert jumps.any() and clean.sum() > 50
    # a jump moves the wrist by 0.15-0.40 m, tens of innovation sigmas (about 1 cm): the 99.9 % gate
    # rejects it; clean samples sit within the gate. Decisions shifted by even one sample would
    # reject clean neighbours and accept jumps instead.
    assert result.rejected[jumps].all()
    assert result.rejected[clean].mean() < 0.02

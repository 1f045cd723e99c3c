"""Orientation adapter: frame convention (z up, [0, 0, +g] at rest), rotation tracking, gyro bias."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from limbtrack.preprocessing.rotations import from_rotation, rotate, to_rotation
from limbtrack.sensors import ImuRecording
from limbtrack.sensors.orientation import earth_frame_imu, tilt_quaternion

FS = 100.0
G = 9.81


def _turning_sensor(n=600, rate=np.pi / 2, start=200, stop=300, gyro_bias=(0.0, 0.0, 0.0), seed=0):
    """A tilted, still sensor that turns about earth z at ``rate`` rad/s for samples [start, stop)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    tilt = Rotation.from_euler("xyz", [20.0, -10.0, 0.0], degrees=True)
    omega = np.zeros(n)
    omega[start:stop] = rate
    yaw = np.concatenate([[0.0], np.cumsum(omega[1:]) / FS])  # rectangle rule, as the AHRS steps
    truth = Rotation.from_euler("z", yaw[:, None]) * tilt  # body to earth
    gyr = np.outer(omega, tilt.inv().apply([0.0, 0.0, 1.0])) + np.asarray(gyro_bias)
    acc = truth.inv().apply(np.tile([0.0, 0.0, G], (n, 1))) + rng.normal(0, 0.005, (n, 3))
    return ImuRecording(t=t, acc=acc, gyr=gyr + rng.normal(0, 0.001, (n, 3)), fs=FS), from_rotation(truth)


def test_at_rest_the_rotated_specific_force_is_plus_g_on_z():
    rec, _ = _turning_sensor()
    earth = earth_frame_imu(rec)
    f = rotate(earth.quat, np.array(rec.acc))
    still = earth.rest
    assert still[:150].all() and still[-150:].all()
    # 0.01 m/s²: a few times the 0.005 m/s² noise rotated by a tilt that follows it
    np.testing.assert_allclose(f[still].mean(axis=0), [0.0, 0.0, G], atol=0.01)
    np.testing.assert_allclose(earth.lin_acc[still].mean(axis=0), 0.0, atol=0.01)
    assert earth.gravity == pytest.approx(G, abs=2e-3)


def test_a_known_rotation_is_tracked():
    rec, truth = _turning_sensor()
    earth = earth_frame_imu(rec)
    # heading is unobservable without a magnetometer: compare rotations relative to the first sample
    rel_est = to_rotation(earth.quat[0]).inv() * to_rotation(earth.quat)
    rel_true = to_rotation(truth[0]).inv() * to_rotation(truth)
    err = np.degrees((rel_est.inv() * rel_true).magnitude())
    assert np.degrees(rel_true[-1].magnitude()) == pytest.approx(90.0, abs=0.5)
    # 0.5°: 1 s of gyro-only integration of 0.001 rad/s noise plus the AHRS's first-sample step
    assert err.max() < 0.5


def test_gyro_bias_is_measured_at_the_rests():
    bias = np.array([0.05, -0.03, 0.02])  # rad/s, ~3 °/s: a 90° turn would drift 3° in 1 s without it
    rec, truth = _turning_sensor(gyro_bias=bias)
    earth = earth_frame_imu(rec)
    np.testing.assert_allclose(earth.gyro_bias[0], bias, atol=1e-3)  # rest means of 1e-3 noise
    rel_est = to_rotation(earth.quat[0]).inv() * to_rotation(earth.quat[-1])
    rel_true = to_rotation(truth[0]).inv() * to_rotation(truth[-1])
    assert np.degrees((rel_est.inv() * rel_true).magnitude()) < 0.5


def test_tilt_quaternion_maps_the_force_to_up():
    f = np.array([1.0, -2.0, 5.0])
    q = tilt_quaternion(f)
    np.testing.assert_allclose(rotate(q, f), [0, 0, np.linalg.norm(f)], atol=1e-12)
    np.testing.assert_allclose(rotate(tilt_quaternion([0, 0, -1.0]), [0, 0, -1.0]), [0, 0, 1], atol=1e-12)
    with pytest.raises(ValueError, match="zero vector"):
        tilt_quaternion(np.zeros(3))


def test_tilt_matches_the_truth_throughout():
    rec, truth = _turning_sensor()
    earth = earth_frame_imu(rec)
    # the earth's "up" seen in the body frame (heading-free): 0.2° (noise of a 1 s rest mean,
    # 0.005/9.81 rad per sample, and 1 s of gyro noise during the turn)
    up_est = to_rotation(earth.quat).inv().apply([0.0, 0.0, 1.0])
    up_true = to_rotation(truth).inv().apply([0.0, 0.0, 1.0])
    angle = np.degrees(np.arccos(np.clip(np.sum(up_est * up_true, axis=1), -1, 1)))
    assert angle.max() < 0.2


def test_bad_options_raise():
    rec, _ = _turning_sensor(n=200)
    with pytest.raises(ValueError, match="acc_feedback"):
        earth_frame_imu(rec, acc_feedback="sometimes")
    with pytest.raises(ValueError, match="rest"):
        earth_frame_imu(rec, rest=np.ones(5, bool))


def test_recording_is_not_modified():
    rec, _ = _turning_sensor(n=200)
    acc = rec.acc.copy()
    earth_frame_imu(rec)
    assert np.array_equal(rec.acc, acc)


def test_long_motion_keeps_a_weak_accelerometer_pull():
    # still sensor, but the mask says 30 s of motion between two 2 s rests, and a 0.01 rad/s gyro
    # bias about x appears only in that stretch (the rests cannot measure it)
    n = 3400
    t = np.arange(n) / FS
    rest = (t < 2.0) | (t >= 32.0)
    acc = np.tile([0.0, 0.0, G], (n, 1))
    gyr = np.zeros((n, 3))
    gyr[~rest, 0] = 0.01
    rec = ImuRecording(t=t, acc=acc, gyr=gyr, fs=FS)

    def tilt_at_end_of_motion(**kw):
        q = earth_frame_imu(rec, rest=rest, **kw).quat[np.flatnonzero(~rest)[-1]]
        return np.degrees(np.arccos(np.clip(to_rotation(q).apply([0.0, 0.0, 1.0])[2], -1, 1)))

    # gyro alone integrates the bias: 0.01 rad/s for 30 s = 17.2°
    assert tilt_at_end_of_motion(gyro_only_max=60.0) == pytest.approx(17.2, abs=0.2)
    # with the default weak pull (gain 0.2) the tilt settles where the pull balances the bias: a
    # few degrees (tolerance: the steady state of imufusion's complementary filter, about 3°)
    assert tilt_at_end_of_motion() < 4.0


# --- start of a recording: the first rest's tilt belongs to that rest, and a recording with no rest


def _tilt_error_deg(quat_est, quat_true):
    """Angle (deg) between the estimated and true earth "up" seen in the body frame (heading-free)."""
    up_est = to_rotation(quat_est).inv().apply([0.0, 0.0, 1.0])
    up_true = to_rotation(quat_true).inv().apply([0.0, 0.0, 1.0])
    return np.degrees(np.arccos(np.clip(np.sum(up_est * up_true, axis=-1), -1, 1)))


def _wrist_raise(seed=0):
    from limbtrack.evaluation.scenarios import make_scenario
    from limbtrack.sensors.imu_sim import simulate_imu

    scenario = make_scenario("wrist-raise", seed)
    rec, truth = simulate_imu(scenario.motion, "bmi160", fs=FS, seed=seed)
    return scenario, rec, truth


# bmi160's accelerometer offset is drawn within ±40 mg (3σ): at a rest it tilts the apparent
# gravity by up to 0.04 rad = 2.3°, which no estimator without the bias can see; 1° more covers
# the 1 % gyro scale error over the 90° raise carried through and the gyro noise
BMI160_TILT_BOUND_DEG = 3.3


@pytest.mark.parametrize("seed", [0, 1])
def test_a_rest_missing_at_the_start_does_not_lend_its_tilt_to_the_start(seed):
    # the mask holds only the final rest (arm raised to horizontal): the hanging arm's tilt at the
    # start must come from carrying that rest back through the raise, not from copying it (90° off)
    scenario, rec, truth = _wrist_raise(seed)
    t = np.asarray(rec.t)
    (a, b), = scenario.rests[1:]
    rest = (t >= a + 0.05) & (t <= b - 0.05)
    earth = earth_frame_imu(rec, rest=rest)
    assert earth.rest_found
    tilt = _tilt_error_deg(earth.quat, truth.quat)
    assert tilt[0] < BMI160_TILT_BOUND_DEG and tilt.max() < BMI160_TILT_BOUND_DEG
    # the vertical linear acceleration is heading-free: a 90° tilt error would leak g (9.8 m/s²)
    # into it; left are the g error of the biased rest norm (≤ 0.4 m/s²) and the horizontal
    # acceleration (≤ 1 m/s²) times the tilt error (0.06 rad)
    assert np.abs(earth.lin_acc[:, 2] - truth.lin_acc[:, 2]).max() < 0.5


def test_a_recording_that_starts_in_motion_is_carried_back_from_its_first_rest():
    # wrist-raise cut 0.8 s into the raise: motion first, then the final rest
    scenario, rec, truth = _wrist_raise(0)
    t = np.asarray(rec.t)
    cut = int(np.searchsorted(t, scenario.rests[0][1] + 0.8))
    part = ImuRecording(t=t[cut:] - t[cut], acc=rec.acc[cut:], gyr=rec.gyr[cut:], fs=FS)
    earth = earth_frame_imu(part)
    assert earth.rest_found and not earth.rest[0]
    tilt = _tilt_error_deg(earth.quat, truth.quat[cut:])
    # the hanging-to-horizontal tilt at the cut differs from the final rest's by tens of degrees;
    # carried back, the start is as good as the rest itself (bound above)
    assert _tilt_error_deg(truth.quat[cut], truth.quat[-1]) > 30.0
    assert tilt[0] < BMI160_TILT_BOUND_DEG


def test_a_recording_without_rest_starts_from_the_accelerometer_and_says_so():
    # only the raise itself, 0.3 s in to 0.3 s before its end: the arm moves from first sample to last
    scenario, rec, truth = _wrist_raise(0)
    t = np.asarray(rec.t)
    lo = int(np.searchsorted(t, scenario.rests[0][1] + 0.3))
    hi = int(np.searchsorted(t, scenario.rests[1][0] - 0.3))
    part = ImuRecording(t=t[lo:hi] - t[lo], acc=rec.acc[lo:hi], gyr=rec.gyr[lo:hi], fs=FS)
    earth = earth_frame_imu(part)
    assert not earth.rest_found and not earth.rest.any()  # no rest is invented
    # the initial tilt is that of the mean specific force over the first init_window (0.1 s):
    # wrong by the angle the mean linear acceleration there makes with g, plus the accelerometer
    # offset (2.3°) and the turn within the window (its mean rate times half the window, 0.05 s)
    window = slice(lo, lo + int(round(0.1 * FS)))
    lin = np.linalg.norm(np.asarray(truth.lin_acc)[window].mean(axis=0))
    turn = np.degrees(np.linalg.norm(np.asarray(rec.gyr)[window].mean(axis=0))) * 0.05
    bound = np.degrees(np.arcsin(lin / 9.81)) + 2.3 + turn
    assert 1.0 < bound < 10.0  # the case is informative: a real linear acceleration at the start
    assert _tilt_error_deg(earth.quat[0], truth.quat[lo]) < bound


def test_a_real_trial_that_moves_throughout_has_no_rest():
    from limbtrack.sensors import load_utd_mhad_trial

    imu, _ = load_utd_mhad_trial("a9_s1_t1")  # moves from the first sample to the last (SOURCE.md)
    earth = earth_frame_imu(imu)
    assert not earth.rest_found and not earth.rest.any()
    # the first sample's estimated up agrees with the accelerometer's mean over init_window
    # (0.1 s) to within imufusion's one update step of gyroscope and weak pull (0.5°)
    f0 = np.asarray(imu.acc)[: int(round(0.1 * imu.fs))].mean(axis=0)
    up_body = to_rotation(earth.quat[0]).inv().apply([0.0, 0.0, 1.0])
    step = np.degrees(np.linalg.norm(imu.gyr[0])) / imu.fs
    assert np.degrees(np.arccos(np.clip(up_body @ f0 / np.linalg.norm(f0), -1, 1))) < 0.5 + step
    with pytest.raises(ValueError, match="init_window"):
        earth_frame_imu(imu, init_window=0.0)


def test_bias_response_predicts_the_error_a_known_accelerometer_bias_leaves():
    # a sensor that turns in place has no linear acceleration, so everything in its lin_acc is
    # error; a constant accelerometer bias turns with the sensor, and acc_bias_response @ b must
    # predict what it leaves, through the turn and the slow tilt correction at the rest after it
    rec, _ = _turning_sensor()
    bias = np.array([0.3, -0.2, 0.15])  # m/s², about 30 mg: a consumer part's zero-g offset
    biased = ImuRecording(t=rec.t, acc=rec.acc + bias, gyr=rec.gyr, fs=rec.fs)
    earth = earth_frame_imu(biased, bias_response=True)
    assert earth.acc_bias_response.shape == (rec.t.size, 3, 3)
    assert earth_frame_imu(biased).acc_bias_response is None  # only on request
    rms = lambda x: float(np.sqrt(np.mean(np.sum(x**2, axis=1))))
    left = earth.lin_acc - np.einsum("nij,j->ni", earth.acc_bias_response, bias)
    assert rms(earth.lin_acc) > 0.2  # the bias's error (measured 0.29 m/s² RMS, 0.54 at most)
    # what remains is the readings' white noise (0.005 m/s² per axis: 0.009 RMS of 3 axes,
    # measured 0.009); 0.02 allows for the AHRS's departure from linearity at 0.36 m/s²
    assert rms(left) < 0.02

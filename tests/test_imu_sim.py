"""IMU simulator: datasheet noise statistics, bias processes, gains, saturation, quantisation,
timing, mounting, truth consistency, seeding and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.preprocessing.rotations import angle_between, from_rotation, rotate, to_rotation
from limbtrack.sensors import STANDARD_GRAVITY as G
from limbtrack.sensors import Motion
from limbtrack.sensors.imu_sim import IMU_PRESETS, quantise, simulate_imu

IDEAL = dict(acc_noise_density=0.0, gyr_noise_density=0.0, acc_turn_on_bias=0.0, gyr_turn_on_bias=0.0,
             acc_bias_instability=0.0, gyr_bias_instability=0.0, acc_random_walk=0.0, gyr_random_walk=0.0,
             acc_scale_error=0.0, gyr_scale_error=0.0, acc_cross_axis=0.0, gyr_cross_axis=0.0, jitter=0.0)
"""Overrides that switch every error term off (quantisation and range stay)."""


def static_motion(duration: float, fs: float, quat=(1.0, 0.0, 0.0, 0.0), acc=None, gyr=None) -> Motion:
    """A motionless sensor (or one with the given acc/gyr arrays) sampled at ``fs``."""
    t = np.arange(int(round(duration * fs)) + 1) / fs
    n = t.size
    return Motion(t=t, pos=np.zeros((n, 3)), vel=np.zeros((n, 3)),
                  acc=np.zeros((n, 3)) if acc is None else acc,
                  quat=np.tile(quat, (n, 1)), gyr=np.zeros((n, 3)) if gyr is None else gyr)


def white_only(preset: str) -> dict:
    """Overrides keeping only the white noise of ``preset``."""
    spec = IMU_PRESETS[preset]
    return {**IDEAL, "acc_noise_density": spec.acc_noise_density, "gyr_noise_density": spec.gyr_noise_density}


def allan_deviation(y: np.ndarray, fs: float, tau: float) -> np.ndarray:
    """Non-overlapping Allan deviation of ``y`` (N, 3) at averaging time ``tau``, per axis."""
    m = int(round(tau * fs))
    k = y.shape[0] // m
    means = y[: k * m].reshape(k, m, -1).mean(axis=1)
    return np.sqrt(0.5 * np.mean(np.diff(means, axis=0) ** 2, axis=0))


def test_preset_figures_are_the_datasheet_numbers_in_si():
    mpu, bmi = IMU_PRESETS["mpu6050"], IMU_PRESETS["bmi160"]
    # MPU-6050 PS-MPU-6000A-00 rev 3.4: 0.005 °/s/√Hz, 400 µg/√Hz, ±20 °/s ZRO, ±50 mg, ±3 %, ±2 %
    assert mpu.gyr_noise_density == pytest.approx(0.005 * np.pi / 180)
    assert mpu.acc_noise_density == pytest.approx(400e-6 * 9.80665)
    assert mpu.gyr_turn_on_bias == pytest.approx(np.deg2rad(20))
    assert mpu.acc_turn_on_bias == pytest.approx(0.050 * 9.80665)
    assert (mpu.acc_scale_error, mpu.gyr_scale_error, mpu.acc_cross_axis) == (0.03, 0.03, 0.02)
    # ±8 g -> 4096 LSB/g; ±1000 °/s -> 32.768 LSB/(°/s) (datasheet rounds to 32.8)
    assert mpu.acc_lsb == pytest.approx(9.80665 / 4096)
    assert np.rad2deg(mpu.gyr_lsb) == pytest.approx(1 / 32.768)
    # BMI160 BST-BMI160-DS000-07: 180 µg/√Hz, 0.007 °/s/√Hz, ±40 mg, ±3 °/s
    assert bmi.acc_noise_density == pytest.approx(180e-6 * 9.80665)
    assert bmi.gyr_noise_density == pytest.approx(0.007 * np.pi / 180)
    assert bmi.acc_turn_on_bias == pytest.approx(0.040 * 9.80665)
    assert bmi.gyr_turn_on_bias == pytest.approx(np.deg2rad(3))
    assert bmi.acc_lsb == pytest.approx(9.80665 / 8192)  # ±4 g


def test_static_reading_is_plus_g_on_the_up_axis():
    rec, truth = simulate_imu(static_motion(2.0, 1000.0), "bmi160", fs=100.0, **IDEAL)
    lsb = IMU_PRESETS["bmi160"].acc_lsb
    assert np.abs(rec.acc - [0.0, 0.0, G]).max() <= lsb / 2  # quantisation only
    assert np.abs(rec.gyr).max() == 0.0
    # body y pointing up (a +90° rotation about body x maps body y to earth z)
    q = from_rotation(to_rotation([1.0, 0.0, 0.0, 0.0]) * to_rotation([np.cos(np.pi / 4), np.sin(np.pi / 4), 0, 0]))
    rec, _ = simulate_imu(static_motion(2.0, 1000.0, quat=q), "bmi160", fs=100.0, **IDEAL)
    assert np.abs(rec.acc - [0.0, G, 0.0]).max() <= lsb / 2 + 1e-12


@pytest.mark.parametrize("preset", ["mpu6050", "bmi160"])
@pytest.mark.parametrize("fs", [100.0, 400.0])
def test_white_noise_std_matches_density_times_root_half_rate(preset, fs):
    duration = 150.0 if fs == 400.0 else 600.0
    rec, _ = simulate_imu(static_motion(duration, fs), preset, fs=fs, seed=11, **white_only(preset))
    spec = IMU_PRESETS[preset]
    n = len(rec)
    for data, density, lsb, mean in ((rec.acc, spec.acc_noise_density, spec.acc_lsb, [0, 0, G]),
                                     (rec.gyr, spec.gyr_noise_density, spec.gyr_lsb, [0, 0, 0])):
        # expected: white part N·√(fs/2), plus uniform rounding noise LSB²/12
        expected = np.sqrt(density**2 * fs / 2 + lsb**2 / 12)
        measured = np.sqrt(np.mean((data - mean) ** 2, axis=0))
        # sample std of n normal draws has relative std 1/√(2n); allow 4 of those
        assert np.abs(measured / expected - 1).max() < 4 / np.sqrt(2 * n), (data is rec.acc, measured, expected)


@pytest.mark.parametrize("preset", ["mpu6050", "bmi160"])
def test_allan_deviation_of_the_white_part_at_one_second(preset):
    fs = 100.0
    rec, _ = simulate_imu(static_motion(600.0, fs), preset, fs=fs, seed=5, **white_only(preset))
    spec = IMU_PRESETS[preset]
    for data, density, lsb in ((rec.gyr, spec.gyr_noise_density, spec.gyr_lsb),
                               (rec.acc - [0, 0, G], spec.acc_noise_density, spec.acc_lsb)):
        adev = allan_deviation(data, fs, 1.0)
        # white noise: σ_A(τ) = σ/√(fs·τ) = N/√(2τ) (one-sided density, Nyquist bandwidth);
        # rounding adds white LSB²/12 per sample (3 % of σ_A for the MPU-6050 gyro)
        expected = np.sqrt(density**2 / 2 + lsb**2 / 12 / fs) / np.sqrt(1.0)
        # K = 599 differences per axis, pooled over 3 axes: the relative std of σ_A² is √(3/K)
        # (adjacent differences correlate at -1/2), of σ_A half that; allow 4 of those
        k = 3 * 599
        pooled = np.sqrt(np.mean(adev**2))
        assert abs(pooled / expected - 1) < 4 * 0.5 * np.sqrt(3 / k)


def test_bias_random_walk_grows_as_k_squared_t():
    k_gyr, k_acc = 2e-4, 1e-3
    rec, truth = simulate_imu(static_motion(600.0, 100.0), "bmi160", fs=100.0, seed=3,
                              **{**IDEAL, "gyr_random_walk": k_gyr, "acc_random_walk": k_acc})
    for bias, k in ((truth.gyr_bias, k_gyr), (truth.acc_bias, k_acc)):
        assert np.abs(bias[0]).max() == 0.0  # a Wiener process starts at zero
        for lag_s, n_tol in ((1.0, 4.0), (10.0, 4.0)):
            lag = int(lag_s * 100)
            inc = bias[lag::lag] - bias[:-lag:lag]  # non-overlapping increments
            var = np.mean(inc**2)
            # var of a mean of m squared normals: relative std √(2/m)
            assert abs(var / (k**2 * lag_s) - 1) < n_tol * np.sqrt(2 / inc.size), (lag_s, var)
    # the readings carry exactly that bias (oracle check): reading - truth - bias is rounding
    assert np.abs(rec.gyr - truth.rate - truth.gyr_bias).max() <= IMU_PRESETS["bmi160"].gyr_lsb / 2 + 1e-12


def test_bias_instability_is_a_gauss_markov_process_with_the_stated_std_and_correlation():
    sigma, tau_c = 1e-3, 2.0
    _, truth = simulate_imu(static_motion(1200.0, 100.0), "bmi160", fs=100.0, seed=9,
                            **{**IDEAL, "gyr_bias_instability": sigma, "bias_correlation_time": tau_c})
    b = truth.gyr_bias
    # about T/(2τ) = 300 independent stretches per axis, 900 pooled: the std is good to ~1/√(2·900)
    # for independent draws; correlation inflates that, so allow 10 %
    assert np.sqrt(np.mean(b**2)) == pytest.approx(sigma, rel=0.10)
    lag = int(tau_c * 100)
    rho = np.mean(b[lag:] * b[:-lag]) / np.mean(b**2)
    assert rho == pytest.approx(np.exp(-1.0), abs=0.08)  # e^(-lag/τ) at lag τ


def test_turn_on_bias_scale_factor_and_cross_axis_are_fixed_per_run_and_seen_in_the_readings():
    spec = IMU_PRESETS["mpu6050"]
    terms = {**IDEAL, "acc_turn_on_bias": spec.acc_turn_on_bias, "acc_scale_error": spec.acc_scale_error,
             "acc_cross_axis": spec.acc_cross_axis}
    rec, truth = simulate_imu(static_motion(5.0, 1000.0), "mpu6050", fs=100.0, seed=21, **terms)
    gain, bias = truth.acc_gain, truth.acc_bias
    assert np.ptp(bias, axis=0).max() == 0.0  # turn-on bias is constant over the run
    expected = gain @ [0.0, 0.0, G] + bias[0]
    assert np.abs(rec.acc - expected).max() <= spec.acc_lsb / 2 + 1e-12
    diag, off = np.diag(gain) - 1, gain[~np.eye(3, dtype=bool)]
    assert np.abs(diag).max() <= 0.03 and np.abs(off).max() <= 0.02 and np.abs(bias).max() <= spec.acc_turn_on_bias
    # over many runs the draws have σ = bound / 3 (the datasheet ± read as 3σ)
    draws = np.array([simulate_imu(static_motion(0.1, 1000.0), "mpu6050", fs=100.0, seed=s, **terms)[1].acc_gain
                      for s in range(200)])
    scale = (np.diagonal(draws, axis1=1, axis2=2) - 1).ravel()
    # 600 draws: the std of a clipped normal (clip at 3σ removes 0.3 %) is good to ~1/√1200 = 3 %
    assert np.std(scale) == pytest.approx(0.03 / 3, rel=0.12)


def test_saturation_clips_at_full_scale_and_flags_the_samples():
    fs_truth = 1000.0
    t = np.arange(2001) / fs_truth
    acc = np.zeros((t.size, 3))
    acc[:, 0] = 60.0 * np.sin(2 * np.pi * t)  # beyond ±4 g = ±39.2 m/s²
    gyr = np.zeros((t.size, 3))
    gyr[:, 2] = 12.0 * np.sin(2 * np.pi * t)  # beyond ±500 °/s = ±8.73 rad/s
    motion = static_motion(2.0, fs_truth, acc=acc, gyr=gyr)
    rec, truth = simulate_imu(motion, "bmi160", fs=100.0, **IDEAL)
    spec = IMU_PRESETS["bmi160"]
    assert rec.acc[:, 0].max() == pytest.approx(spec.acc_range - spec.acc_lsb)  # code +32767
    assert rec.acc[:, 0].min() == pytest.approx(-spec.acc_range)  # code -32768
    assert rec.gyr[:, 2].max() == pytest.approx(spec.gyr_range - spec.gyr_lsb)
    over = (np.abs(truth.specific_force[:, 0]) >= spec.acc_range) | (np.abs(truth.rate[:, 2]) >= spec.gyr_range)
    assert over.any() and np.array_equal(rec.saturated, over)
    inside = ~over
    assert np.abs(rec.acc[inside] - truth.specific_force[inside]).max() <= spec.acc_lsb / 2 + 1e-12


def test_quantisation_rounds_to_the_lsb():
    lsb = 8.0 / 2**15
    values = np.array([[0.4 * lsb, 0.6 * lsb, -1.49 * lsb], [3.2, -3.2, 100.0]])
    out, sat = quantise(values, 8.0, 16)
    assert out[0] == pytest.approx([0.0, lsb, -lsb])
    assert out[1] == pytest.approx([np.round(3.2 / lsb) * lsb, -np.round(3.2 / lsb) * lsb, 8.0 - lsb])
    assert sat.tolist() == [False, True]
    rec, _ = simulate_imu(make_scenario("wrist-raise").motion, "mpu6050", fs=100.0, seed=1)
    codes = rec.gyr / IMU_PRESETS["mpu6050"].gyr_lsb
    assert np.abs(codes - np.round(codes)).max() < 1e-6  # every reading is a whole number of LSB


def test_readings_follow_the_motion_when_errors_are_off():
    sc = make_scenario("wrist-raise")
    rec, truth = simulate_imu(sc.motion, "mpu6050", fs=200.0, **IDEAL)
    spec = IMU_PRESETS["mpu6050"]
    # specific force = R_s←e (a - g), so rotating back and removing gravity gives lin_acc
    assert np.abs(rotate(truth.quat, truth.specific_force) - [0, 0, G] - truth.lin_acc).max() < 1e-9
    assert np.abs(rec.acc - truth.specific_force).max() <= spec.acc_lsb / 2 + 1e-12
    assert np.abs(rec.gyr - truth.rate).max() <= spec.gyr_lsb / 2 + 1e-12
    # hanging arm at rest: the IMU's x axis points down, so it reads -g on x
    assert rec.acc[0] == pytest.approx([-G, 0.0, 0.0], abs=spec.acc_lsb)
    # the truth is the scenario at the sample instants (1 kHz truth, linear interpolation)
    assert np.abs(truth.pos - sc.motion.pos[::5]).max() < 1e-12
    assert len(rec) == int(sc.motion.t[-1] * 200) + 1 and rec.fs == 200.0


def test_timing_jitter_moves_the_true_instants_not_the_stamps():
    jitter = 1e-3
    rec, truth = simulate_imu(static_motion(100.0, 1000.0), "bmi160", fs=100.0, seed=4, **{**IDEAL, "jitter": jitter})
    assert np.allclose(np.diff(rec.t), 0.01, atol=1e-12)
    offset = truth.t - rec.t
    # 10001 Gaussian draws (clipped at 4.5σ): std good to ~1/√20000 = 0.7 %; allow 4 %
    assert np.std(offset[1:-1]) == pytest.approx(jitter, rel=0.04)
    assert np.abs(offset).max() <= 0.45 / 100.0 and np.all(np.diff(truth.t) > 0)


def test_mounting_tilt_rotates_the_sensor_against_the_wrist():
    tilt = np.deg2rad(5.0)
    rec, truth = simulate_imu(static_motion(2.0, 1000.0), "bmi160", fs=100.0, seed=2, **{**IDEAL, "mounting_tilt": tilt})
    assert float(to_rotation(truth.mounting).magnitude()) == pytest.approx(tilt)
    assert np.allclose(angle_between(truth.quat, np.tile([1.0, 0, 0, 0], (len(rec), 1))), tilt)
    g_dir = rec.acc.mean(axis=0) / np.linalg.norm(rec.acc.mean(axis=0))
    # the gravity reading leaves body z by at most the tilt (exactly the tilt's out-of-z part)
    expected = to_rotation(truth.mounting).inv().apply([0.0, 0.0, 1.0])
    assert g_dir == pytest.approx(expected, abs=1e-3)


def test_seeding_is_reproducible():
    motion = make_scenario("x-move").motion
    a, ta = simulate_imu(motion, "mpu6050", seed=8)
    b, tb = simulate_imu(motion, "mpu6050", seed=8)
    c, _ = simulate_imu(motion, "mpu6050", seed=9)
    assert np.array_equal(a.acc, b.acc) and np.array_equal(a.gyr, b.gyr) and np.array_equal(ta.acc_bias, tb.acc_bias)
    assert not np.array_equal(a.acc, c.acc)
    # switching one term off leaves the other terms' draws unchanged
    d, td = simulate_imu(motion, "mpu6050", seed=8, acc_noise_density=0.0)
    assert np.array_equal(td.acc_bias, ta.acc_bias) and np.array_equal(d.gyr, a.gyr)


def test_caller_motion_is_not_modified():
    motion = make_scenario("z-line").motion
    before = motion.acc.copy()
    simulate_imu(motion, "bmi160", seed=1)
    assert np.array_equal(motion.acc, before)


def test_truth_sampling_interpolates_inside_the_span_and_refuses_outside():
    from limbtrack.sensors.motion_sampling import continuous_quat, sample_motion

    sc = make_scenario("wrist-raise")
    mid = sample_motion(sc.motion, np.array([2.0005]))
    # halfway between two 1 kHz samples: the mean of the neighbours (linear), to rounding
    assert mid.pos[0] == pytest.approx(0.5 * (sc.motion.pos[2000] + sc.motion.pos[2001]), abs=1e-12)
    assert float(angle_between(mid.quat[0], sc.motion.quat[2000])) == pytest.approx(
        0.5 * float(angle_between(sc.motion.quat[2000], sc.motion.quat[2001])), rel=1e-6)
    with pytest.raises(ValueError, match="outside the motion's span"):
        sample_motion(sc.motion, np.array([0.5, sc.motion.t[-1] + 0.1]))
    q = np.array([[1.0, 0, 0, 0], [-0.99, -0.141, 0, 0], [0.98, 0.199, 0, 0]])
    fixed = continuous_quat(q)
    assert fixed[1] == pytest.approx([0.99, 0.141, 0, 0]) and fixed[2] == pytest.approx(q[2])
    assert q[1, 0] == -0.99  # the input is not modified


def test_bad_input_fails_clearly():
    motion = static_motion(1.0, 100.0)
    with pytest.raises(ValueError, match="unknown IMU preset 'bmi16'; choose one of: bmi160, mpu6050"):
        simulate_imu(motion, "bmi16")
    with pytest.raises(ValueError, match=r"unknown override\(s\) \['acc_noise'\]"):
        simulate_imu(motion, acc_noise=1.0)
    with pytest.raises(ValueError, match="exceeds the truth's 100 Hz"):
        simulate_imu(motion, fs=200.0)
    with pytest.raises(ValueError, match="seed"):
        simulate_imu(motion, seed=-2)
    with pytest.raises(ValueError, match="acc_noise_density"):
        simulate_imu(motion, acc_noise_density=-1.0)

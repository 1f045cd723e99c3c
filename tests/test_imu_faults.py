"""Causal IMU fault detection (preprocessing.imu_faults): hand-built signals and real BROAD trials."""

import numpy as np
import pytest

from limbtrack.preprocessing.imu_faults import FAULT_REASONS, ImuFaultDetector, imu_fault_flags, imu_fault_reasons

G = np.array([0.0, 0.0, 9.81])
FS = 200.0


def arm_motion(duration=6.0, fs=FS):
    """Gravity plus a 1 Hz, 3 m/s² arm-like oscillation and a 0.5 rad/s turn: no fault anywhere."""
    t = np.arange(int(duration * fs)) / fs
    acc = G + 3.0 * np.stack([np.sin(2 * np.pi * t), np.cos(2 * np.pi * t), 0 * t], axis=1)
    gyr = np.stack([0.5 * np.sin(2 * np.pi * 0.5 * t), 0 * t, 0 * t], axis=1)
    return t, acc, gyr


def reason_names(codes):
    return [FAULT_REASONS[c] for c in codes]


def test_clean_arm_motion_is_trusted():
    t, acc, gyr = arm_motion()
    assert imu_fault_flags(t, acc, gyr, fs=FS).all()


def test_tap_is_flagged_at_its_sample_and_for_the_hold_only():
    t, acc, gyr = arm_motion()
    k = 400
    acc[k] += [60.0, -40.0, 80.0]  # a 108 m/s² one-sample knock (BROAD trial 24 reaches 166 m/s²)
    codes = imu_fault_reasons(t, acc, gyr, fs=FS, hold_s=0.05)
    assert codes[:k].tolist() == [0] * k  # causal: nothing before the tap
    assert FAULT_REASONS[codes[k]] == "shock"
    bad = np.flatnonzero(codes != 0)
    # the high-pass rings for a few samples above the threshold, then the 0.05 s hold (10 samples)
    assert bad[-1] - k <= 10 + 5, reason_names(codes[k:k + 20])
    assert codes[k + 20:].tolist() == [0] * (t.size - k - 20)


def test_vibration_is_flagged_while_it_lasts():
    t, acc, gyr = arm_motion()
    on = (t >= 2.0) & (t < 4.0)
    acc[on, 0] += 5.0 * np.sin(2 * np.pi * 80.0 * t[on])  # a motor at 80 Hz, RMS 3.5 m/s² (> 2.0)
    codes = imu_fault_reasons(t, acc, gyr, fs=FS, distrust_vibration=True)
    # EMA of squares, tau 0.25 s, from 0 to 12.5 (m/s²)²: crosses 2.0² after 0.25 ln(1/(1-4/12.5)) = 0.10 s;
    # after the end it decays below 2.0² after 0.25 ln(12.5/4) = 0.28 s, then the 0.05 s hold
    inside = (t >= 2.15) & (t < 4.0)
    assert np.all(codes[inside] != 0)
    assert np.all(codes[t < 2.0] == 0)
    assert np.all(codes[t >= 4.4] == 0)
    assert FAULT_REASONS[codes[np.flatnonzero(inside)[0]]] == "vibration"
    # by default vibration is reported but trusted (no hold after it)
    flags = imu_fault_flags(t, acc, gyr, fs=FS)
    assert flags.all()
    assert np.array_equal(imu_fault_reasons(t, acc, gyr, fs=FS) == FAULT_REASONS.index("vibration"),
                          codes == FAULT_REASONS.index("vibration"))


def test_saturation_at_the_range_only():
    t, acc, gyr = arm_motion(1.0)
    acc[50, 1] = -20.0   # at the ±20 m/s² range: clipped
    acc[120, 1] = 19.9   # 0.5 % below it: a real reading (the tolerance is 0.2 %)
    gyr[150, 2] = 4.0    # at the gyro's ±4 rad/s range
    codes = imu_fault_reasons(t, acc, gyr, fs=FS, acc_range=20.0, gyr_range=4.0, shock_acc=1e3,
                              vibration_rms=1e3, hold_s=0.0)  # the 20 m/s² steps are not what is tested here
    assert np.flatnonzero(codes != 0).tolist() == [50, 150]
    assert {FAULT_REASONS[codes[50]], FAULT_REASONS[codes[150]]} == {"saturation"}


def test_loader_saturation_mask_is_honoured():
    t, acc, gyr = arm_motion(1.0)
    sat = np.zeros(t.size, dtype=bool)
    sat[30] = True
    codes = imu_fault_reasons(t, acc, gyr, fs=FS, saturated=sat, hold_s=0.02)
    assert FAULT_REASONS[codes[30]] == "saturation"
    assert np.flatnonzero(codes != 0).tolist() == [30, 31, 32, 33, 34]  # hold 0.02 s = 4 samples


def test_gaps_repeats_jumps_and_nan():
    t, acc, gyr = arm_motion(2.0)
    keep = np.ones(t.size, dtype=bool)
    keep[100:103] = False  # 3 samples lost
    t, acc, gyr = t[keep].copy(), acc[keep].copy(), gyr[keep].copy()
    t[200] = t[199]        # a repeated stamp
    t[300:] -= 0.5         # the clock jumps back 0.5 s
    acc[350] = np.nan
    codes = imu_fault_reasons(t, acc, gyr, fs=FS, hold_s=0.0)
    names = reason_names(codes)
    assert names[100] == "gap" and names[200] == "gap" and names[300] == "gap"
    assert names[350] == "non-finite" and names[351] == "gap"  # the sample after a NaN follows a 2-period hole
    assert np.flatnonzero(codes != 0).tolist() == [100, 200, 201, 300, 350, 351]


def test_causal_and_inputs_untouched():
    t, acc, gyr = arm_motion(3.0)
    acc[200] += 100.0
    acc[300:, 2] += 4 * np.sin(2 * np.pi * 70 * t[300:])
    copies = (t.copy(), acc.copy(), gyr.copy())
    full = imu_fault_reasons(t, acc, gyr, fs=FS)
    for cut in (150, 201, 320, 450):
        np.testing.assert_array_equal(imu_fault_reasons(t[:cut], acc[:cut], gyr[:cut], fs=FS), full[:cut])
    for a, b in zip((t, acc, gyr), copies):
        np.testing.assert_array_equal(a, b)


def test_bad_parameters_are_named():
    with pytest.raises(ValueError, match="fs"):
        ImuFaultDetector(0.0)
    with pytest.raises(ValueError, match="acc_range"):
        ImuFaultDetector(100.0, acc_range=-1.0)
    with pytest.raises(ValueError, match="gap_periods"):
        ImuFaultDetector(100.0, gap_periods=1.0)
    with pytest.raises(ValueError, match="acc"):
        imu_fault_flags(np.arange(5.0), np.zeros((5, 2)), np.zeros((5, 3)))


@pytest.fixture(scope="module")
def broad():
    from limbtrack.sensors.loaders import broad_trial_path, load_broad_trial

    return {n: load_broad_trial(broad_trial_path(n)) for n in (16, 24, 27)}


def _movement_codes(trial):
    codes = imu_fault_reasons(trial.t, trial.imu.acc, trial.imu.gyr, fs=trial.fs)
    return codes, np.asarray(trial.movement, dtype=bool)


def test_real_broad_undisturbed_fast_trial_is_trusted(broad):
    # trial 16: the fastest undisturbed translations (|acc| up to 97 m/s²); a false alarm rate
    # above 0.1 % of the movement would throw away real arm motion
    codes, move = _movement_codes(broad[16])
    assert np.mean(codes[move] != 0) < 1e-3


def test_real_broad_tapped_trial_shows_shocks(broad):
    # trial 24: the IMU is tapped during the movement; the taps are broadband shocks
    codes, move = _movement_codes(broad[24])
    shocks = np.flatnonzero(codes == FAULT_REASONS.index("shock"))
    assert shocks.size >= 20
    assert np.all(move[shocks])  # every shock inside the movement phase, where the taps are
    assert np.mean(codes[~move] != 0) < 1e-3  # and no alarm in the rests


def test_real_broad_vibration_trial_is_mostly_vibration(broad):
    # trial 27: a phone vibrates on the IMU throughout the movement (0.25 s RMS median 3.6 m/s²)
    codes, move = _movement_codes(broad[27])
    assert np.mean(codes[move] == FAULT_REASONS.index("vibration")) > 0.5
    assert np.mean(codes[~move] != 0) < 0.01

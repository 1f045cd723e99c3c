"""The AHRS settings' acceleration recovery: after ``rejection_timeout`` s of a rejected
accelerometer at a rest the AHRS takes the accelerometer again; in motion it never does."""

import imufusion
import numpy as np
import pytest

from limbtrack.sensors.orientation import MOTION_REJECTION_TIMEOUT, ahrs_settings

FS = 100.0


def tilt_error_after(settings: imufusion.AhrsSettings, seconds: float, start_tilt_deg: float = 30.0) -> float:
    """deg between the AHRS's gravity and a still, level sensor's after ``seconds`` of samples, the
    AHRS started ``start_tilt_deg`` off about x (beyond the 10 deg rejection threshold)."""
    ahrs = imufusion.Ahrs()
    ahrs.set_settings(settings)
    half = np.radians(start_tilt_deg) / 2
    ahrs.set_quaternion(np.array([np.cos(half), np.sin(half), 0.0, 0.0]))
    ahrs.skip_startup()
    for _ in range(int(seconds * FS)):
        ahrs.update_no_magnetometer(np.zeros(3), np.array([0.0, 0.0, 1.0]))
    w, x, y, z = ahrs.get_quaternion()
    up = np.array([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)])  # body z in earth
    return float(np.degrees(np.arccos(np.clip(up[2] / np.linalg.norm(up), -1.0, 1.0))))


def test_at_a_rest_the_ahrs_recovers_after_the_timeout():
    rest = ahrs_settings(FS, gain=0.5, acceleration_rejection=10.0, rejection_timeout=5.0, gyroscope_range=2000.0)
    # rejected (30 deg > 10 deg) for the 5 s timeout, then recovered at gain 0.5 (a time constant of
    # about 2 s: 2.5 deg at 10 s, measured); by 20 s under 0.5 deg. With the timeout given in samples
    # (500 at 100 Hz, read as 500 s) it stays at 30 deg
    assert tilt_error_after(rest, 4.0) == pytest.approx(30.0, abs=0.5)
    assert tilt_error_after(rest, 20.0) < 0.5
    samples = ahrs_settings(FS, gain=0.5, acceleration_rejection=10.0, rejection_timeout=5.0 * FS, gyroscope_range=2000.0)
    assert tilt_error_after(samples, 20.0) == pytest.approx(30.0, abs=0.5)


def test_in_motion_there_is_no_recovery():
    pull = ahrs_settings(FS, gain=0.2, acceleration_rejection=10.0, rejection_timeout=MOTION_REJECTION_TIMEOUT,
                         gyroscope_range=2000.0)
    assert tilt_error_after(pull, 20.0) == pytest.approx(30.0, abs=0.5)

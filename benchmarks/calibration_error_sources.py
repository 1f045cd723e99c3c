"""Where the synthetic calibration's rotation error comes from: the earth frame's drift or the IMU's errors.

Run: ``python benchmarks/calibration_error_sources.py [--seeds N]``. For the reach-return
movements of ``benchmarks/calibration.py`` (same IMU, Kinect, camera pose and clock shift) it prints
per seed

1. the estimated earth frame (``earth_frame_imu``, its own rests) against the simulator's true
   orientation, relative to the first rest (``R_true(t) R_est(t)^T`` against its mean over the
   first 0.5 s): the largest heading change (rotation about z) and the largest tilt change (deg)
   over the recording, and the largest error of the gyro bias measured at the rests (deg/s);
2. the rotation error (deg) of ``calibrate_imu_to_kinect`` against the rotation the data define,
   without the accelerometer-bias fit (``acc_bias_std=None``) on the default IMU and on the same
   IMU with one error source switched off in the simulator (accelerometer turn-on bias;
   accelerometer scale and cross-axis errors; all gyroscope offset, scale and cross-axis
   errors), and with the bias fit (the default) on the default IMU.

A source whose removal brings the error to that of the bias fit is the one that matters.
"""

from __future__ import annotations

import argparse

import numpy as np

from calibration import CLOCK_SHIFT, REACH, camera_pose  # benchmarks/calibration.py (this directory is on sys.path when run)
from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.preprocessing.frame_alignment import rotation_angle
from limbtrack.preprocessing.rotations import to_rotation
from limbtrack.sensors import ImuRecording, simulate_imu, simulate_kinect
from limbtrack.sensors.calibration import calibrate_imu_to_kinect
from limbtrack.sensors.orientation import earth_frame_imu

SOURCES = {
    "default IMU": {},
    "no acc bias": {"acc_turn_on_bias": 0.0},
    "no acc scale/cross": {"acc_scale_error": 0.0, "acc_cross_axis": 0.0},
    "no gyro errors": {"gyr_turn_on_bias": 0.0, "gyr_scale_error": 0.0, "gyr_cross_axis": 0.0},
}


def frame_drift(truth, earth) -> tuple[float, float]:
    """Largest heading and tilt change (deg) of the estimated earth frame relative to the first 0.5 s."""
    err = to_rotation(truth.quat) * to_rotation(earth.quat).inv()
    first = to_rotation(truth.quat[:50]).mean() * to_rotation(earth.quat[:50]).mean().inv()
    change = err * first.inv()
    up = change.apply([0.0, 0.0, 1.0])
    tilt = np.degrees(np.arccos(np.clip(up[:, 2], -1.0, 1.0)))
    xyzw = change.as_quat()
    heading = np.degrees(2 * np.arctan2(xyzw[:, 2], xyzw[:, 3]))  # the twist about z
    heading = (heading + 180.0) % 360.0 - 180.0
    return float(np.max(np.abs(heading))), float(np.max(tilt))


def calibration_error(motion, kinect, pose, seed: int, overrides: dict, fit_bias: bool) -> float:
    """Rotation error (deg) against camera <- true earth <- estimated earth frame (first 0.5 s)."""
    imu, truth = simulate_imu(motion, "bmi160", fs=100.0, seed=seed, **overrides)
    shifted = ImuRecording(t=imu.t + CLOCK_SHIFT, acc=imu.acc, gyr=imu.gyr, fs=imu.fs)
    earth = earth_frame_imu(shifted, bias_response=fit_bias)
    cal = calibrate_imu_to_kinect(earth, kinect, **({} if fit_bias else {"acc_bias_std": None}))
    expected = (pose.rotation @ to_rotation(truth.quat[:50]).mean().as_matrix()
                @ to_rotation(earth.quat[:50]).mean().as_matrix().T)
    return float(np.degrees(rotation_angle(cal.rotation, expected)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    args = parser.parse_args()
    pose = camera_pose()
    print("1. estimated earth frame against the truth, relative to the first rest; 2. rotation error (deg)")
    print(f"{'seed':>4} {'heading':>8} {'tilt':>6} {'gyro bias':>9} | no bias fit: "
          + " ".join(f"{k:>18}" for k in SOURCES) + " | bias fit")
    table = []
    for seed in range(args.seeds):
        sc = make_scenario("reach-return", seed=seed, **REACH)
        imu, truth = simulate_imu(sc.motion, "bmi160", fs=100.0, seed=seed)
        earth = earth_frame_imu(ImuRecording(t=imu.t + CLOCK_SHIFT, acc=imu.acc, gyr=imu.gyr, fs=imu.fs))
        heading, tilt = frame_drift(truth, earth)
        bias_err = float(np.degrees(np.max(np.abs(earth.gyro_bias - truth.gyr_bias))))
        kinect, _ = simulate_kinect(sc.motion, "v2", seed=seed + 100, pose=pose)
        errors = [calibration_error(sc.motion, kinect, pose, seed, o, False) for o in SOURCES.values()]
        errors.append(calibration_error(sc.motion, kinect, pose, seed, {}, True))
        table.append(errors)
        print(f"{seed:>4} {heading:8.2f} {tilt:6.2f} {bias_err:9.3f} |              "
              + " ".join(f"{e:18.2f}" for e in errors[:-1]) + f" | {errors[-1]:8.2f}")
    errs = np.array(table)
    print("within 2 deg: " + ", ".join(f"{k} {np.sum(errs[:, i] <= 2)}/{len(errs)}" for i, k in enumerate(SOURCES))
          + f", bias fit {np.sum(errs[:, -1] <= 2)}/{len(errs)}")


if __name__ == "__main__":
    main()

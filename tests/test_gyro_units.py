"""Gyro in deg/s told from rad/s by the rate a still accelerometer leaves (``rest_tilt_rate``), on
every shipped recording both ways, on hand-built cases and through the command line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.sensors import ImuRecording, broad_trial_path, load_broad, load_skip_session, simulate_imu
from limbtrack.sensors.imu_sim import IMU_PRESETS
from limbtrack.sensors.loaders import load_utd_mhad
from limbtrack.sensors.validation import (DEG_PER_S_SCALE_LIMIT, MAX_PLAUSIBLE_RATE, REST_ACC_STD, REST_RATE_LIMIT,
                                          STANDARD_GRAVITY, TILT_MIN_CORRELATION, check_rate_units,
                                          rest_tilt_rate, tilt_rate_scale)

LIMBTRACK = str(Path(sys.executable).with_name("limbtrack"))
UTD_SHARED = Path("/work/shared/datasets/utd-mhad")
FS = 100.0


def shipped_recordings() -> list[tuple[str, object]]:
    """(kind, ImuRecording) of every shipped recording in rad/s: the 215 UTD-MHAD trials of the
    shared set (else the repository's), the 5 BROAD trials and the skip session."""
    from limbtrack.sensors.loaders import shipped_utd_mhad_trials, utd_mhad_paths

    out = []
    if (UTD_SHARED / "Inertial").is_dir():
        for p in sorted((UTD_SHARED / "Inertial").glob("*_inertial.mat")):
            out.append(("utd-mhad", load_utd_mhad(p, UTD_SHARED / "Skeleton" / p.name.replace("_inertial", "_skeleton"))[0]))
    else:
        for stem in shipped_utd_mhad_trials():
            paths = utd_mhad_paths(stem)
            out.append(("utd-mhad", load_utd_mhad(paths.inertial, paths.skeleton)[0]))
    out += [("broad", load_broad(broad_trial_path(n))[0]) for n in (14, 16, 21, 24, 27)]
    out.append(("skip", load_skip_session().imu_with_gyro_interpolated_onto_acc_times()))
    return out


@pytest.fixture(scope="module")
def recordings():
    return shipped_recordings()


def still_case(gyr_rate: np.ndarray, seconds: float = 3.0, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(acc, gyr, t): a still accelerometer (gravity along z, 0.01 m/s² noise per axis) and a constant rate."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(seconds * FS)) / FS
    acc = np.array([0.0, 0.0, STANDARD_GRAVITY]) + rng.normal(0.0, 0.01, (t.size, 3))
    gyr = np.asarray(gyr_rate, dtype=float) + rng.normal(0.0, 0.001, (t.size, 3))
    return acc, gyr, t


def test_the_rate_perpendicular_to_gravity_is_measured_and_a_turn_about_gravity_is_not():
    # hand-derived: a constant rate (0.3, 0.4, w_z) with gravity along z leaves |(0.3, 0.4)| = 0.5
    # perpendicular to it, whatever w_z (a turn about gravity does not tilt the sensor); the
    # tolerance 0.005 covers the 0.001 rad/s noise per axis
    for wz in (0.0, 2.0):
        rate, spread, n = rest_tilt_rate(*still_case([0.3, 0.4, wz]))
        assert abs(rate - 0.5) < 0.005 and n > 0 and spread < REST_ACC_STD
    # a steady turn about gravity at 2 rad/s with a still accelerometer is accepted as rad/s
    acc, gyr, t = still_case([0.0, 0.0, 2.0])
    check_rate_units(gyr, acc=acc, t=t)
    # the same still sensor reading 0.6 perpendicular to gravity cannot be rad/s
    acc, gyr, t = still_case([0.6, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"gyr: where the accelerometer is still .* perpendicular to gravity is 0\.60.*deg/s"):
        check_rate_units(gyr, acc=acc, t=t)


def test_no_still_window_no_verdict():
    acc, gyr, t = still_case([0.0, 0.0, 0.0])
    moving = acc + np.random.default_rng(1).normal(0.0, 1.0, acc.shape)  # 1.7 m/s² of spread: not still
    assert rest_tilt_rate(moving, 100.0 * np.ones_like(gyr), t)[2] == 0
    assert np.isnan(rest_tilt_rate(moving, gyr, t)[0])


def test_every_shipped_recording_in_rad_per_s_passes_with_a_margin(recordings):
    still, largest = {}, {}
    for kind, rec in recordings:  # each was built (the constructor ran check_rate_units); the margin:
        rate, _, n = rest_tilt_rate(rec.acc, rec.gyr, rec.t)
        if n:
            still[kind] = still.get(kind, 0) + 1
            largest[kind] = max(largest.get(kind, 0.0), rate)
            # the limit is 6x the largest measured (0.081 rad/s, UTD-MHAD): at least 5x here
            assert rate < REST_RATE_LIMIT / 5, (rec.name, rate)
    assert still.get("broad") == 5  # BROAD's rests are still
    print("recordings with a still window:", still, "largest rate there, rad/s:",
          {k: round(v, 3) for k, v in largest.items()})  # quoted by sensors/validation.py (pytest -s)


def test_simulated_gyros_in_rad_per_s_pass_at_every_seed():
    # the presets' offsets reach 15 deg/s (mpu6050): 0.26 rad/s, under the 0.5 limit
    motion = make_scenario("x-move").motion
    largest = {}
    for preset in IMU_PRESETS:
        for seed in range(10):
            imu = simulate_imu(motion, preset, seed=seed)[0]  # built: the check ran
            rate = rest_tilt_rate(imu.acc, imu.gyr, imu.t)[0]
            assert rate < REST_RATE_LIMIT
            largest[preset] = max(largest.get(preset, 0.0), rate)
    print("simulated x-move, largest rest rate, rad/s:", {k: round(v, 3) for k, v in largest.items()})


def test_the_same_recordings_in_deg_per_s_are_refused(recordings):
    caught = {}
    for kind, rec in recordings:
        deg = np.rad2deg(rec.gyr)
        rate_rad, _, n = rest_tilt_rate(rec.acc, rec.gyr, rec.t)
        rate_deg, _, _ = rest_tilt_rate(rec.acc, deg, rec.t)
        if n:  # the statistic is linear in the rate: deg/s reads 180/pi times rad/s; rel 1e-6: the
            # window means come from running sums and the rate from a difference of two of them
            assert rate_deg == pytest.approx(np.degrees(rate_rad), rel=1e-6)
        k, r, _ = tilt_rate_scale(rec.acc, deg, rec.t)
        tilt = abs(r) >= TILT_MIN_CORRELATION and abs(k) < DEG_PER_S_SCALE_LIMIT
        rest = rate_deg > REST_RATE_LIMIT
        with pytest.raises(ValueError, match="deg/s"):
            check_rate_units(deg, acc=rec.acc, t=rec.t)
        count = caught.setdefault(kind, {"n": 0, "refused": 0, "peak": 0, "rest": 0, "tilt": 0, "rest or tilt": 0})
        for key, hit in (("n", True), ("refused", True), ("peak", np.abs(deg).max() > MAX_PLAUSIBLE_RATE),
                         ("rest", rest), ("tilt", tilt), ("rest or tilt", rest or tilt)):
            count[key] += bool(hit)
    assert sum(c["refused"] for c in caught.values()) == len(recordings)
    print("in deg/s:", caught)  # sensors/validation.py quotes these counts (pytest -s)


def test_a_slow_translation_in_deg_per_s_is_caught_only_by_its_rest():
    # x-move: a pure translation; its simulated bmi160 gyro (seed 1) reads 1.9 deg/s at the peak
    # and never tilts the sensor, so neither the peak test nor the tilt test can tell
    imu = simulate_imu(make_scenario("x-move").motion, "bmi160", seed=1)[0]
    deg = np.rad2deg(imu.gyr)
    assert np.abs(deg).max() < MAX_PLAUSIBLE_RATE
    assert abs(tilt_rate_scale(imu.acc, deg, imu.t)[1]) < TILT_MIN_CORRELATION
    with pytest.raises(ValueError, match="where the accelerometer is still"):
        ImuRecording(t=imu.t, acc=imu.acc, gyr=deg)


def test_imu_track_refuses_it_with_one_line(tmp_path):
    imu = simulate_imu(make_scenario("x-move").motion, "bmi160", seed=1)[0]
    frame = imu.to_frame()
    for c in ("gx", "gy", "gz"):
        frame[c] = np.rad2deg(frame[c])
    src = tmp_path / "imu_deg.csv"
    frame.to_csv(src, index=False)
    result = subprocess.run([LIMBTRACK, "imu-track", str(src), "--out", str(tmp_path / "o.csv")],
                            capture_output=True, text=True, timeout=120)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1 and "Traceback" not in result.stderr
    assert "imu_deg.csv" in lines[0] and "deg/s" in lines[0] and "deg2rad" in lines[0]
    assert not (tmp_path / "o.csv").exists()

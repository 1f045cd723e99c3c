"""IMU drift: naive double integration, the paper's method (eq. 3-15) and ZUPT, against ground truth.

Run: ``python benchmarks/imu_drift.py [--seeds 100] [--skip-broad] [--skip-speed]``.

Prints three tables:

1. **Paper protocol** (scenario ``x-move``: rest, 300 mm along x, rest; paper section 4.1) over
   ``--seeds`` seeds for each IMU preset at 100 Hz. The error is the paper's measure, the
   final displacement magnitude against the truth, | |d_est| - |d_true| | (mm): it needs no
   heading (unobservable without a magnetometer) and is blind to the tilt that an accelerometer
   bias at rest is indistinguishable from. The 3-D vector error without any alignment is
   printed beside it. The oracle floor is computed in the same run: the true orientation
   (``ImuTruth.quat``) and the true accelerometer bias (``ImuTruth.acc_bias``) remove gravity
   and bias exactly, and velocity is zeroed at both true rests (ZUPT integration with linear
   velocity-drift removal, no bias estimation): what is left is the sensor's noise plus its
   scale-factor and cross-axis errors, which no estimator here knows either. Ratios are medians
   over the oracle's median; the paper reports 7.8 mm on its own hardware. A last row,
   ``noise``, also undoes the true gain matrix (``ImuTruth.acc_gain``): the white-noise and
   bias-drift part alone, for reference (not the floor of the ratios).
2. **BROAD trials 14 and 16** against the optical truth: position error at each rest phase
   after the first, and its growth over each motion segment, for naive, paper and zupt.
3. **Speed**: ``imu_trajectory(method="zupt")`` on a 10-minute 100 Hz recording, against an
   anchor measured in the same run (two cumulative trapezoids over the same (N, 3) array).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.integrate import cumulative_trapezoid
from scipy.spatial.transform import Rotation

from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.preprocessing.rotations import rotate, to_rotation
from limbtrack.preprocessing.zero_velocity import ZeroVelocityParams
from limbtrack.preprocessing.zupt import rest_intervals, zupt_integrate
from limbtrack.sensors import ImuRecording, load_broad_trial
from limbtrack.sensors.imu_sim import simulate_imu
from limbtrack.sensors.imu_tracking import imu_trajectory, integrate_earth_frame
from limbtrack.sensors.loaders.broad import broad_trial_path
from limbtrack.sensors.orientation import earth_frame_imu
from limbtrack.sensors.validation import STANDARD_GRAVITY

METHODS = ("naive", "paper", "zupt")
PAPER_ERROR_MM = 7.8
UP = np.array([0.0, 0.0, 1.0])


def _rest_mask(t: np.ndarray, rests) -> np.ndarray:
    mask = np.zeros(t.size, bool)
    for a, b in rests:
        mask |= (t >= a) & (t <= b)
    return mask


def paper_protocol(seeds: int, preset: str, fs: float = 100.0) -> dict[str, dict[str, np.ndarray]]:
    """Errors (m) per method over ``seeds`` seeds: {"magnitude": ..., "vector": ...} per method."""
    out = {m: {"magnitude": [], "vector": []} for m in (*METHODS, "oracle", "noise")}
    for seed in range(seeds):
        scenario = make_scenario("x-move", seed)
        rec, truth = simulate_imu(scenario.motion, preset, fs, seed)
        d_true = truth.pos[-1] - truth.pos[0]
        finals = {}
        earth = earth_frame_imu(rec)
        for method in METHODS:
            finals[method] = integrate_earth_frame(earth, fs, method)[1][-1]
        lin = rotate(truth.quat, np.array(rec.acc) - truth.acc_bias) - STANDARD_GRAVITY * UP
        rests = _rest_mask(rec.t, scenario.rests)
        finals["oracle"] = zupt_integrate(rec.t, lin, rests, estimate_bias=False)[1][-1]
        # for reference only: the gain (scale-factor and cross-axis) errors undone as well
        calibrated = np.linalg.solve(truth.acc_gain, (np.array(rec.acc) - truth.acc_bias).T).T
        lin = rotate(truth.quat, calibrated) - STANDARD_GRAVITY * UP
        finals["noise"] = zupt_integrate(rec.t, lin, rests, estimate_bias=False)[1][-1]
        for method, d in finals.items():
            out[method]["magnitude"].append(abs(np.linalg.norm(d) - np.linalg.norm(d_true)))
            out[method]["vector"].append(np.linalg.norm(d - d_true))
    return {m: {k: np.array(v) for k, v in errs.items()} for m, errs in out.items()}


def print_paper_protocol(seeds: int) -> None:
    print(f"== Paper protocol: scenario x-move (300 mm along x), {seeds} seeds per preset, 100 Hz ==")
    print("error = | |d_est| - |d_true| | at the end (the paper's measure); vec = 3-D error, no alignment")
    print(f"{'preset':8s} {'method':7s} {'median mm':>10s} {'p95 mm':>8s} {'x floor':>8s} "
          f"{'vec med':>8s} {'vec p95':>8s}   paper reports")
    for preset in ("mpu6050", "bmi160"):
        errs = paper_protocol(seeds, preset)
        floor = np.median(errs["oracle"]["magnitude"])
        for method in ("naive", "paper", "zupt", "oracle", "noise"):
            mag, vec = errs[method]["magnitude"] * 1000, errs[method]["vector"] * 1000
            note = f"{PAPER_ERROR_MM} mm" if method == "paper" else ""
            print(f"{preset:8s} {method:7s} {np.median(mag):10.2f} {np.percentile(mag, 95):8.2f} "
                  f"{np.median(mag) / (floor * 1000):8.2f} {np.median(vec):8.2f} {np.percentile(vec, 95):8.2f}   {note}")
    print()


def _mean_rotation(quat: np.ndarray) -> Rotation:
    return to_rotation(quat).mean()


def _zupt_with_optical_orientation(trial, rest: np.ndarray, runs: np.ndarray) -> list[np.ndarray]:
    """Errors (3,) m at each later rest of ZUPT whose gravity removal uses the optical orientation."""
    index = np.maximum.accumulate(np.where(trial.quat_valid, np.arange(trial.t.size), 0))
    quat = np.array(trial.quat)[index]
    quat[~np.all(np.isfinite(quat), axis=1)] = [1.0, 0.0, 0.0, 0.0]  # before the first valid sample
    acc = np.array(trial.imu.acc)
    gravity = float(np.median(np.linalg.norm(acc[rest], axis=1)))
    _, pos = zupt_integrate(trial.t, rotate(quat, acc) - gravity * UP, rest)
    first = slice(*runs[0])
    pos = pos - pos[first].mean(axis=0) + np.nanmean(trial.position[first], axis=0)
    errors = []
    for a, b in runs[1:]:
        ok = trial.position_valid[a:b]
        errors.append(pos[a:b][ok].mean(axis=0) - trial.position[a:b][ok].mean(axis=0))
    return errors


def broad_table(number: int) -> None:
    trial = load_broad_trial(broad_trial_path(number))
    fs = trial.fs
    runs = rest_intervals(trial.rest)
    first = slice(*runs[0])
    earth = earth_frame_imu(trial.imu)
    # rigid alignment from the first rest only (no fit to the trajectory, the same for every
    # method): rotation = optical orientation (opt_quat, IMU -> ENU) times the inverse of the
    # estimated one, both averaged over the first rest; origin = mean optical position there.
    valid = trial.quat_valid[first]
    align = _mean_rotation(trial.quat[first][valid]) * _mean_rotation(earth.quat[first][valid]).inv()
    tilt = np.degrees(np.arccos(np.clip(align.apply(UP) @ UP, -1, 1)))
    yaw = np.degrees(align.as_euler("ZYX")[0])
    origin_true = np.nanmean(trial.position[first], axis=0)
    print(f"-- BROAD trial {trial.name} ({trial.t[-1]:.0f} s at {fs:.1f} Hz; {len(runs)} rest phases from the "
          f"movement mask; detected rests: {len(rest_intervals(earth.rest))}) --")
    print(f"alignment: rotation opt_quat * q_est^-1 averaged over the first rest (yaw {yaw:.1f} deg, "
          f"tilt {tilt:.2f} deg), translation to the optical mean position of the first rest")
    header = "  ".join(f"rest@{trial.t[a]:.0f}s" for a, _ in runs[1:])
    print(f"{'method':7s} error at each later rest (m): {header}")
    rows = {}
    for method in METHODS:
        try:
            _, pos = integrate_earth_frame(earth, fs, method)
        except ValueError as err:
            print(f"{method:7s} not applicable: {err}")
            continue
        aligned = align.apply(pos - pos[first].mean(axis=0)) + origin_true
        errors = []
        for a, b in runs[1:]:
            ok = trial.position_valid[a:b]
            errors.append(aligned[a:b][ok].mean(axis=0) - trial.position[a:b][ok].mean(axis=0))
        rows[method] = np.array(errors)
        print(f"{method:7s} " + "  ".join(f"{np.linalg.norm(e):10.2f}" for e in errors))
    reference = _zupt_with_optical_orientation(trial, earth.rest, runs)
    print("reference, not a method (zupt on the detected rests with opt_quat as the orientation, NaN gaps held "
          "at the last valid sample):\n        " + "  ".join(f"{np.linalg.norm(e):10.2f}" for e in reference))
    print(f"{'method':7s} drift per motion segment, |error change| (m) and per second of motion (m/s):")
    for method, errors in rows.items():
        prev = np.zeros(3)
        cells = []
        for (a, _), (_, b_prev), e in zip(runs[1:], runs[:-1], errors):
            seconds = trial.t[a] - trial.t[b_prev - 1]
            cells.append(f"{np.linalg.norm(e - prev):8.2f} ({np.linalg.norm(e - prev) / seconds:.3f}/s over {seconds:.0f} s)")
            prev = e
        print(f"{method:7s} " + "  ".join(cells))
    zupt_wins = all(np.linalg.norm(rows["zupt"][k]) < min(np.linalg.norm(rows[m][k]) for m in rows if m != "zupt")
                    for k in range(len(runs) - 1)) if "zupt" in rows else False
    print(f"zupt beats the other methods at every rest: {zupt_wins}")
    print()


def _ten_minutes(fs: float = 100.0) -> ImuRecording:
    """600 s at ``fs``: z-line recordings (scenario seeds 0, 1, ...: rest, 300 mm move with a
    wobbling hand, rest) laid end to end, all from one simulated BMI160 (sensor seed 0, so the
    turn-on biases carry over); building one 10-minute arm scenario at 1 kHz would take minutes."""
    acc, gyr, total, seed = [], [], 0, 0
    while total < 600 * fs:
        rec, _ = simulate_imu(make_scenario("z-line", seed).motion, "bmi160", fs, 0)
        acc.append(rec.acc)
        gyr.append(rec.gyr)
        total += len(rec)
        seed += 1
    n = int(600 * fs)
    return ImuRecording(t=np.arange(n) / fs, acc=np.concatenate(acc)[:n], gyr=np.concatenate(gyr)[:n], fs=fs,
                        name="10 min of z-line cycles")


def speed() -> None:
    print("== Speed: imu_trajectory(method='zupt') on a 10-minute recording at 100 Hz ==")
    rec = _ten_minutes()
    imu_trajectory(rec.slice(0.0, 20.0), "zupt")  # warm-up: numba compilation (cached on disk)
    acc = np.array(rec.acc)

    def best(fn, repeats=3):
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            fn()
            times.append(time.perf_counter() - start)
        return min(times)

    anchor = best(lambda: cumulative_trapezoid(cumulative_trapezoid(acc, rec.t, axis=0, initial=0), rec.t, axis=0, initial=0))
    zupt = best(lambda: imu_trajectory(rec, "zupt"))
    orient = best(lambda: earth_frame_imu(rec))
    print(f"{len(rec)} samples ({rec.duration:.0f} s): zupt batch {zupt:.3f} s (target < 1 s; of which orientation "
          f"{orient:.3f} s); anchor (naive double integral) {anchor * 1000:.2f} ms; ratio {zupt / anchor:.0f}x")
    for fs in (100.0, 285.714):
        delay = ZeroVelocityParams().delay(fs)
        print(f"streaming delay at {fs:g} Hz: {delay} samples = {delay / fs:.3f} s")
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=100, help="seeds per preset (default 100)")
    parser.add_argument("--skip-broad", action="store_true")
    parser.add_argument("--skip-speed", action="store_true")
    args = parser.parse_args()
    print_paper_protocol(args.seeds)
    if not args.skip_broad:
        print("== BROAD: real IMU (myon aktos-t) against OptiTrack ==")
        for number in (14, 16):
            broad_table(number)
    if not args.skip_speed:
        speed()


if __name__ == "__main__":
    main()

"""IMU-to-Kinect calibration (time offset and rotation) on synthetic and real recordings.

Run: ``python benchmarks/calibration.py [--seeds N] [--skip-real]``. Prints

1. synthetic 10 s reach-return movements (3 repetitions, bmi160 IMU at 100 Hz, Kinect v2 at
   30 Hz with its 60 ms latency, a camera yawed 20 deg, pitched 8 deg and rolled -5 deg from
   the default pose, the IMU clock 0.237 s ahead): the offset error (ms) and the rotation
   error (deg) against the truth, with the earth frame from ``earth_frame_imu`` using its own
   rest detection (the default calibration: accelerometer bias fitted with the rotation,
   ``domain="auto"``; the same forced to ``domain="acceleration"``, ``"velocity"`` and
   ``"position"``; and without the bias fit, ``acc_bias_std=None``), using the scenario's true
   rests (``"auto"``, and forced to ``"position"``), the ideal
   earth frame (the simulator's true linear acceleration, no rests, so acceleration only) and
   the ideal frame with the true rests (an exact ZUPT velocity); for the bias fit, the fitted
   accelerometer bias against the simulator's (its posterior std says which axes the motion
   reveals). Per row: the stated std (largest axis), the 95 % error bound
   (``RotationFit.angle_bound_deg``), ``z2`` (the error's squared Mahalanobis length under the
   stated covariance: chi-square with 3 degrees of freedom, mean 3, when the stated uncertainty
   is honest) and the domain used; per earth frame, how many misses beyond 2 deg the result
   flags as unreliable and the mean z2;
2. a motion along one axis (z-line), which cannot fix the rotation about that axis: the
   quality figures that flag it (detected rests with the bias fit, and the ideal earth frame);
3. every UTD-MHAD wrist trial shipped: the offset found, the quality figures, and the
   agreement r of the aligned accelerations against the naive alignment (offset 0: both
   streams span the trial, as the loader stamps them; rotation fitted at that offset); the
   calibration's r has its fitted accelerometer bias removed, so the summary also gives r
   with the calibrated offset and rotation alone (no bias correction), which the naive r
   does not get;
4. the skip session (phone on the trunk against SpineBase): the correlation over every offset
   that keeps the Kinect's 12 s inside the phone's 31.6 s, and its value at the nominal
   wall-clock offset and at the authors' lag of 94 samples read at 30, 50 and 25 Hz.

Targets (issue 6): offset within 5 ms and rotation within 2 deg on the synthetic movements.

Measured (``--seeds 20 --skip-real``): the default calibration keeps the acceleration fit on all
20 seeds (the velocity fit's stated uncertainty, median 2.0 deg, is larger than the
acceleration fit's 1.5 deg on every seed: a reach's velocity points along the reach far more
than its acceleration does, Wahba condition 0.05 against 0.13, and the weakest axis, the reach
direction, is the same for both); forced, the velocity fit is within 2 deg on 9/20 against
15/20. Both stated uncertainties match the errors (mean z2 3.0 velocity, 4.0 acceleration).
The 95 % bound is 2.6-3.8 deg on every seed, so every result is flagged: all 5 misses (up to
3.1 deg) and the 15 hits, which 10 s of this movement cannot tell apart from misses.
The position fit (ZUPT displacement against the joint's positions, per motion segment) never
wins with the detected rests: the detector misses the 0.3 s holds between reach and return,
so each segment spans a whole reach and return, and the ZUPT displacement's slow errors widen
its stated std to 3-7 deg (errors 3.1-9.0 deg, mean z2 11: still optimistic, but far above
the acceleration fit's). With the true rests, which bound each reach and each return, forced
position is within 2 deg on 17/20 (stated std median 1.34 deg, mean z2 2.8), and "auto" picks
it on 12/20: 16/20 within 2 deg, stated std median 1.31 deg (acceleration alone: 15/20,
1.44 deg); the ideal frame with its true rests 15/20 (acceleration alone 14/20).
Timing: the median wall time of one calibration against an anchor (a float64 sort of 10^6
values) measured in the same run.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np
from scipy.spatial.transform import Rotation

from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.preprocessing.frame_alignment import rotation_angle, wahba_rotation
from limbtrack.preprocessing.rotations import to_rotation
from limbtrack.sensors import (
    CameraPose,
    ImuRecording,
    default_camera_pose,
    load_skip_session,
    load_utd_mhad_trial,
    shipped_utd_mhad_trials,
    simulate_imu,
    simulate_kinect,
)
from limbtrack.sensors.calibration import ERROR_CONFIDENCE, agreement, aligned_accelerations, calibrate_imu_to_kinect
from limbtrack.sensors.loaders.utd_mhad import WRIST_ACTIONS, parse_stem
from limbtrack.sensors.orientation import EarthFrameImu, earth_frame_imu

REACH = dict(repetitions=3, rest_before=0.8, rest_between=0.5, rest_after=0.6)  # about 10.5 s
CLOCK_SHIFT = 0.237  # s added to the IMU's timestamps (its clock runs ahead)
CAMERA_TILT = Rotation.from_euler("zyx", [20, 8, -5], degrees=True).as_matrix()


def camera_pose() -> CameraPose:
    """The benchmark's camera: the default pose turned by ``CAMERA_TILT`` (yaw 20, pitch 8, roll -5 deg)."""
    base = default_camera_pose()
    return CameraPose(rotation=CAMERA_TILT @ base.rotation, origin=base.origin)


def _rest_mask(t: np.ndarray, rests) -> np.ndarray:
    mask = np.zeros(t.size, dtype=bool)
    for a, b in rests:
        mask |= (t >= a) & (t < b)
    return mask


def synthetic(seeds: int, scenario: str = "reach-return", params: dict | None = None) -> list[dict]:
    """Calibrate simulated streams with known offset and rotation; one row per seed and earth frame."""
    rows = []
    pose = camera_pose()
    for seed in range(seeds):
        sc = make_scenario(scenario, seed=seed, **(REACH if params is None else params))
        imu, truth = simulate_imu(sc.motion, "bmi160", fs=100.0, seed=seed)
        shifted = ImuRecording(t=imu.t + CLOCK_SHIFT, acc=imu.acc, gyr=imu.gyr, fs=imu.fs, name=imu.name)
        kinect, ktruth = simulate_kinect(sc.motion, "v2", seed=seed + 100, pose=pose)
        expected_offset = ktruth.latency - CLOCK_SHIFT
        detected = earth_frame_imu(shifted, bias_response=True)
        ideal = EarthFrameImu(t=truth.t + CLOCK_SHIFT, quat=truth.quat, lin_acc=truth.lin_acc,
                              rest=np.zeros(truth.t.size, dtype=bool))
        true_rests = earth_frame_imu(shifted, rest=_rest_mask(truth.t, sc.rests), bias_response=True)
        frames = {
            "detected rests": (detected, {}),
            "acc domain": (detected, {"domain": "acceleration"}),
            "vel domain": (detected, {"domain": "velocity"}),
            "pos domain": (detected, {"domain": "position"}),
            "no bias fit": (detected, {"acc_bias_std": None}),
            "true rests": (true_rests, {}),
            "true rests pos": (true_rests, {"domain": "position"}),
            "ideal": (ideal, {}),
            # the true rests and a zero bias response (the true acceleration has no bias error), so
            # that "auto" weighs the velocity fit of an exact ZUPT velocity too
            "ideal+rests": (replace(ideal, rest=_rest_mask(truth.t, sc.rests),
                                    acc_bias_response=np.zeros((truth.t.size, 3, 3))), {}),
        }
        for label, (earth, options) in frames.items():
            # the rotation the data define: camera <- true earth <- the IMU's own earth frame, taken
            # over the first rest (the estimated frame's heading is that of its initial orientation)
            first = slice(0, 50)
            r_true_from_est = (to_rotation(truth.quat[first]).mean().as_matrix()
                               @ to_rotation(earth.quat[first]).mean().as_matrix().T)
            expected_rotation = pose.rotation @ r_true_from_est
            t0 = time.perf_counter()
            cal = calibrate_imu_to_kinect(earth, kinect, **options)
            elapsed = time.perf_counter() - t0
            rows.append(dict(
                seed=seed, frame=label, duration=float(sc.motion.t[-1] - sc.motion.t[0]),
                offset_error_ms=(cal.offset - expected_offset) * 1e3,
                rotation_error_deg=np.degrees(rotation_angle(cal.rotation, expected_rotation)),
                z2=_error_z2(cal, expected_rotation), domain=cal.domain,
                bound_deg=cal.frame.angle_bound_deg(ERROR_CONFIDENCE) if cal.frame else float("nan"),
                stated_std_deg=cal.frame.angle_std_deg if cal.frame else float("nan"),
                condition=cal.frame.condition if cal.frame else float("nan"),
                peak=cal.time.peak, vector_r=cal.vector_r, reliable=cal.reliable, seconds=elapsed,
                problems=cal.problems, acc_bias=cal.acc_bias, acc_bias_std=cal.acc_bias_std,
                true_acc_bias=truth.acc_bias.mean(axis=0),
            ))
    return rows


def _error_z2(cal, expected_rotation: np.ndarray) -> float:
    """Squared Mahalanobis length of the rotation error under the stated covariance (chi-square
    with 3 degrees of freedom, mean 3, when the stated uncertainty is honest)."""
    if cal.frame is None or cal.frame.axes is None:
        return float("nan")
    error = Rotation.from_matrix(np.asarray(expected_rotation).T @ cal.rotation).as_rotvec()  # frame A (earth)
    z = (error @ cal.frame.axes) / cal.frame.angle_std
    return float(z @ z)


def utd_mhad(cutoff: float) -> list[dict]:
    """Calibrate every shipped UTD-MHAD wrist trial; compare with the naive alignment (offset 0)."""
    rows = []
    for stem in shipped_utd_mhad_trials():
        if parse_stem(stem)[0] not in WRIST_ACTIONS:
            continue
        imu, joints = load_utd_mhad_trial(stem)
        earth = earth_frame_imu(imu, bias_response=True)
        cal = calibrate_imu_to_kinect(earth, joints, cutoff=cutoff)
        a_e, p_c = aligned_accelerations(earth, joints, 0.0, np.eye(3), cutoff=cutoff)
        naive_rotation = wahba_rotation(a_e, p_c).rotation
        naive_vec, naive_mag = agreement(a_e @ naive_rotation.T, p_c)
        uncorrected_vec = agreement(*aligned_accelerations(earth, joints, cal.offset, cal.rotation, cutoff=cutoff))[0]
        rows.append(dict(
            trial=stem, duration=imu.duration, offset_ms=cal.offset * 1e3,
            magnitude_offset_ms=cal.magnitude_time.offset * 1e3, peak=cal.time.peak, margin=cal.time.margin,
            condition=cal.frame.condition, std_deg=cal.frame.angle_std_deg, vector_r=cal.vector_r,
            magnitude_r=cal.magnitude_r, naive_vector_r=naive_vec, naive_magnitude_r=naive_mag,
            uncorrected_vector_r=uncorrected_vec,
            reliable=cal.reliable, offset_reliable=cal.offset_reliable, domain=cal.domain,
        ))
    return rows


def skip_session(cutoff: float) -> dict:
    """The skip session: search every offset at which the Kinect's 12 s lie inside the phone's 31.6 s."""
    s = load_skip_session()
    earth = earth_frame_imu(s.imu_with_gyro_interpolated_onto_acc_times(), bias_response=True)
    lo = float(s.joints.t[-1] - earth.t[-1])   # t_kinect = t_phone + offset, full overlap for lo <= offset <= hi
    hi = float(s.joints.t[0] - earth.t[0])
    out = {"wall": s.wall_clock_offset, "range": (lo, hi)}
    for signal in ("vector", "magnitude"):
        cal = calibrate_imu_to_kinect(earth, s.joints, joint="SpineBase", initial_offset=0.5 * (lo + hi),
                                      max_offset=0.5 * (hi - lo), cutoff=cutoff, signal=signal)
        r, lags = cal.time.correlation, cal.time.lags + 0.5 * (lo + hi)
        maxima = [q for q in range(1, r.size - 1)
                  if np.isfinite(r[q]) and r[q] >= r[q - 1] and r[q] >= r[q + 1] and r[q] > cal.time.peak - 0.03]
        candidates = {"wall clock": -s.wall_clock_offset, "94 samples at 30 Hz": -94 / 30, "94 at 50 Hz": -94 / 50,
                      "94 at 25 Hz": -94 / 25.02}
        at = {k: (v, float(np.interp(v, lags, np.nan_to_num(r, nan=-1.0)))) for k, v in candidates.items()}
        out[signal] = dict(cal=cal, near_peaks=[(float(lags[q]), float(r[q])) for q in maxima], at=at)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="synthetic seeds")
    parser.add_argument("--skip-real", action="store_true", help="only the synthetic part")
    parser.add_argument("--utd-cutoff", type=float, default=2.0,
                        help="Hz, low-pass for the 2-4 s UTD-MHAD trials (1 Hz would leave too little after the edge guards)")
    args = parser.parse_args()

    values = np.random.default_rng(0).random(1_000_000)
    t0 = time.perf_counter()
    for _ in range(5):
        np.sort(values)
    anchor = (time.perf_counter() - t0) / 5

    print("1. synthetic reach-return, target |offset error| <= 5 ms and rotation error <= 2 deg")
    print(f"{'seed':>4} {'earth frame':>15} {'T s':>5} {'off err ms':>10} {'rot err deg':>11} {'stated std':>10} "
          f"{'bound95':>7} {'z2':>6} {'domain':>12} {'cond':>5} {'peak':>5} {'r':>5} reliable")
    rows = synthetic(args.seeds)
    for row in rows:
        print(f"{row['seed']:>4} {row['frame']:>15} {row['duration']:5.1f} {row['offset_error_ms']:10.2f} "
              f"{row['rotation_error_deg']:11.2f} {row['stated_std_deg']:10.2f} {row['bound_deg']:7.2f} {row['z2']:6.2f} "
              f"{row['domain']:>12} {row['condition']:5.2f} {row['peak']:5.2f} {row['vector_r']:5.2f} {row['reliable']}")
    for row in rows:
        if row["frame"] == "detected rests":
            print(f"   seed {row['seed']}: fitted accelerometer bias {np.round(row['acc_bias'], 3).tolist()} "
                  f"± {np.round(row['acc_bias_std'], 3).tolist()} m/s², simulated {np.round(row['true_acc_bias'], 3).tolist()}")
    for label in ("detected rests", "acc domain", "vel domain", "pos domain", "no bias fit", "true rests",
                  "true rests pos", "ideal", "ideal+rests"):
        sel = [r for r in rows if r["frame"] == label]
        off = np.array([abs(r["offset_error_ms"]) for r in sel])
        rot = np.array([r["rotation_error_deg"] for r in sel])
        misses = rot > 2
        flagged = sum(not r["reliable"] for r, m in zip(sel, misses) if m)
        domains = {d: sum(r["domain"] == d for r in sel) for d in ("acceleration", "velocity", "position")}
        print(f"   {label:>15}: |offset error| median {np.median(off):.2f} max {off.max():.2f} ms "
              f"({np.sum(off <= 5)}/{off.size} within 5 ms); rotation error median {np.median(rot):.2f} "
              f"max {rot.max():.2f} deg ({np.sum(rot <= 2)}/{rot.size} within 2 deg); stated std median "
              f"{np.median([r['stated_std_deg'] for r in sel]):.2f} deg, reliable {sum(r['reliable'] for r in sel)}/{len(sel)}, "
              f"misses > 2 deg flagged {flagged}/{misses.sum()}; error z2 mean {np.mean([r['z2'] for r in sel]):.2f} "
              f"(3 when the stated uncertainty is honest); domains {domains}")
    seconds = np.median([r["seconds"] for r in rows])
    print(f"   one calibration (earth frame given): {seconds * 1e3:.0f} ms = {seconds / anchor:.1f} x anchor "
          f"(np.sort of 1e6 float64, {anchor * 1e3:.1f} ms)")

    print("\n2. motion along one axis (z-line): the rotation about it is not observable")
    for row in synthetic(2, "z-line", {}):
        if row["frame"] in ("detected rests", "ideal"):
            print(f"   seed {row['seed']} {row['frame']:>14}: condition {row['condition']:.3f}, stated std {row['stated_std_deg']:.1f} deg, "
                  f"reliable {row['reliable']}: {'; '.join(row['problems'])[:160]}")

    if args.skip_real:
        return
    print(f"\n3. UTD-MHAD wrist trials (cutoff {args.utd_cutoff:g} Hz); naive = offset 0, rotation fitted there")
    print(f"{'trial':>10} {'T s':>5} {'offset ms':>9} {'|a| ms':>8} {'peak':>5} {'margin':>6} {'cond':>5} {'std deg':>7} "
          f"{'r vec':>6} {'naive':>6} {'r |a|':>6} {'naive':>6} reliable (offset)")
    utd = utd_mhad(args.utd_cutoff)
    for r in utd:
        print(f"{r['trial']:>10} {r['duration']:5.2f} {r['offset_ms']:9.1f} {r['magnitude_offset_ms']:8.1f} {r['peak']:5.2f} "
              f"{r['margin']:6.2f} {r['condition']:5.2f} {r['std_deg']:7.1f} {r['vector_r']:6.2f} {r['naive_vector_r']:6.2f} "
              f"{r['magnitude_r']:6.2f} {r['naive_magnitude_r']:6.2f} {r['reliable']} ({r['offset_reliable']})")
    vec = np.array([r["vector_r"] for r in utd])
    naive = np.array([r["naive_vector_r"] for r in utd])
    mag = np.array([r["magnitude_r"] for r in utd])
    naive_mag = np.array([r["naive_magnitude_r"] for r in utd])
    uncorrected = np.array([r["uncorrected_vector_r"] for r in utd])
    offs = np.array([r["offset_ms"] for r in utd])
    print(f"   {len(utd)} trials: vector r median {np.median(vec):.3f} (naive {np.median(naive):.3f}), "
          f">= naive in {np.sum(vec >= naive - 1e-9)}/{len(utd)}; magnitude r median {np.median(mag):.3f} "
          f"(naive {np.median(naive_mag):.3f}), >= naive in {np.sum(mag >= naive_mag - 1e-9)}/{len(utd)}")
    print(f"   vector r with the calibrated offset and rotation but no accelerometer-bias correction: median "
          f"{np.median(uncorrected):.3f}, >= naive in {np.sum(uncorrected >= naive - 1e-9)}/{len(utd)}")
    print(f"   offsets: median {np.median(offs):.1f} ms, |offset| <= 150 ms in {np.sum(np.abs(offs) <= 150)}/{len(utd)}; "
          f"reliable {sum(r['reliable'] for r in utd)}/{len(utd)}, offset alone reliable "
          f"{sum(r['offset_reliable'] for r in utd)}/{len(utd)}; rotation fitted on acceleration in "
          f"{sum(r['domain'] == 'acceleration' for r in utd)}/{len(utd)} (the velocity and position fits need motion between two rests)")
    good = [r for r in utd if r["offset_reliable"]]
    if good:
        print(f"   offset-reliable trials: offsets median {np.median([r['offset_ms'] for r in good]):.1f} ms, range "
              f"{min(r['offset_ms'] for r in good):.1f} .. {max(r['offset_ms'] for r in good):.1f} ms; vector r median "
              f"{np.median([r['vector_r'] for r in good]):.3f} (naive {np.median([r['naive_vector_r'] for r in good]):.3f})")
    print("   (the search maximises the vector r itself, so r >= naive is expected by construction; the magnitude r"
          " is a rotation-free cross-check)")

    print("\n4. skip session (phone on the trunk, Kinect SpineBase; Kinect time = phone time + offset)")
    sk = skip_session(cutoff=3.0)
    lo, hi = sk["range"]
    print(f"   searched offsets {lo:.2f} .. {hi:.2f} s (the Kinect's span inside the phone's); nominal wall-clock "
          f"offset {-sk['wall']:.3f} s")
    for signal in ("vector", "magnitude"):
        cal = sk[signal]["cal"]
        print(f"   {signal:>9}: best {cal.offset:+.3f} s, peak r {cal.time.peak:.2f}, margin {cal.time.margin:.2f}, "
              f"reliable {cal.reliable}; {len(sk[signal]['near_peaks'])} peaks within 0.03 of it, e.g. "
              + ", ".join(f"{lag:+.2f} s: {r:.2f}" for lag, r in sk[signal]["near_peaks"][:6]))
        print("              r at " + ", ".join(f"{k} ({t:+.3f} s) {r:.2f}" for k, (t, r) in sk[signal]["at"].items()))
    print("   problems (vector): " + "; ".join(sk["vector"]["cal"].problems))


if __name__ == "__main__":
    main()

"""Joint lifting from raw, paper-repaired and improved-repaired depth, against the truth.

Run: ``python benchmarks/joint_lifting.py [--seeds N] [--stride K] [--skip-real]``.

Synthetic part: the wrist-raise and z-line-occlusion scenarios rendered by
``sensors.depth_sim`` (Kinect v2, 512x424, default pose) at 30 Hz (every ``stride``-th frame),
with the renderer's holes. The renderer's holes rarely fall on the wrist's own pixel (about 3 %
of frames), so a pole (radius 4 cm, 0.8 m tall) stands 1.2 m from the camera just beside the
wrist's line of sight during the occlusion interval (z-line-occlusion) or the middle 60 % of
the raise (wrist-raise): its IR shadow band (about 11 px wide) falls across the wrist, and at
times the pole itself hides it. 2-D joints are the true projections plus 1 px Gaussian noise; each is
lifted (``sensors.joint_lifting.lift_sequence``) from the raw depth and from
``preprocessing.repair_depth(method="paper"|"improved", roi=frame.roi)``.

Fairness: the three sources are lifted with the same ``LiftParams`` and the same
``measured`` masks, ``raw > 0`` of each frame (the pixels the sensor measured). For the raw depth
that mask is every valid pixel, exactly what the lifter assumes without one, so raw depth has no
repaired pixels by definition; for the repaired frames it tells the lifter which depths are the
repair's guesses (repaired-only clusters must continue the joint's path, and a joint on
repaired pixels is inferred, never tracked). Printed per scenario
and depth source: the median and 90th-percentile 3-D wrist error (mm) over the frames where the
wrist was lifted, the dropout rate (wrist not tracked), the same on the frames where the wrist's
own pixel is a hole in the raw depth, and the share of tracked states.

Real part: the shipped UTD-MHAD depth clips (Kinect v1, 320x240, background removed) with their
skeleton's wrist projected into the depth image (``KINECT_V1_DEPTH``): the lifted depth against
the skeleton's own z, with and without repair (masks ``raw > 0`` as above), over each source's
lifted frames, over the frames all sources lifted, and over the frames only repair let the
lifter lift (the raw depth's patch was empty). The skip session ships no depth frames; its SDK
depth-joint indices are compared with the projection of its 3-D joints (preset and fitted
intrinsics, ``sensors.camera_fit.fit_pinhole``).

Target (issue 6): on frames where the wrist's pixel is a hole, the improved repair's median
error at least 2x lower than the raw depth's.
Timing: median lift time per frame against an anchor (a float64 sort of one 512x424 frame).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.preprocessing.depth_repair import repair_depth
from limbtrack.sensors import KINECT_V1_DEPTH, KINECT_V2_DEPTH, load_utd_mhad_depth, load_utd_mhad_trial, project
from limbtrack.sensors.camera_fit import fit_pinhole
from limbtrack.sensors.datasets import dataset_path
from limbtrack.sensors.loaders._files import read_mat
from limbtrack.evaluation.occluders import pole_intervals, shadowing_pole
from limbtrack.sensors.depth_sim import render_depth_sequence
from limbtrack.sensors.joint_lifting import LiftParams, lift_sequence
from limbtrack.sensors.kinect_sim import KINECT_PRESETS
from limbtrack.sensors.model import NOT_TRACKED, TRACKED

SOURCES = ("raw", "paper", "improved")
WRIST = "WristRight"


def synthetic(name: str, seed: int, stride: int, pixel_std: float = 1.0):
    """Lift the wrist of one rendered scenario from the three depth sources; returns per-frame arrays."""
    sc = make_scenario(name, seed=seed)
    times = np.arange(sc.motion.t[0], sc.motion.t[-1], stride / 30.0)
    frames = render_depth_sequence(sc.motion, times, seed=seed, props=shadowing_pole(sc, pole_intervals(sc)))
    joints = tuple(frames[0].joints_cam)
    truth = np.stack([[f.joints_cam[j] for j in joints] for f in frames])  # (M, J, 3)
    rng = np.random.default_rng(seed + 7)
    uv = np.stack([project(truth[k], KINECT_V2_DEPTH) for k in range(len(frames))])
    uv = uv + rng.normal(0.0, pixel_std, uv.shape)
    w = joints.index(WRIST)
    pix = np.round(uv[:, w]).astype(int)
    hole = np.array([f.observed[r, c] == 0 for f, (c, r) in zip(frames, pix)])
    depths = {"raw": [f.observed for f in frames]}
    for method in ("paper", "improved"):
        depths[method] = [repair_depth(f.observed, method, roi=f.roi) for f in frames]
    params = LiftParams(pixel_std=pixel_std, spec=KINECT_PRESETS["v2"])
    measured = [f.observed > 0 for f in frames]   # the same masks for every source (module docstring)
    out = {}
    for src in SOURCES:
        t0 = time.perf_counter()
        stream = lift_sequence(times, uv, depths[src], KINECT_V2_DEPTH, joints, params=params, measured=measured)
        elapsed = (time.perf_counter() - t0) / len(frames)
        err = np.linalg.norm(stream.positions[:, w] - truth[:, w], axis=1)
        out[src] = dict(err=err, state=stream.state[:, w], var=stream.variance[:, w], seconds=elapsed)
    return out, hole


def _summary(err: np.ndarray, state: np.ndarray, sel: np.ndarray) -> tuple[float, float, float, float]:
    lifted = sel & (state != NOT_TRACKED)
    e = err[lifted] * 1e3
    med = float(np.median(e)) if e.size else float("nan")
    p90 = float(np.percentile(e, 90)) if e.size else float("nan")
    drop = float(np.mean(state[sel] == NOT_TRACKED)) if sel.any() else float("nan")
    tracked = float(np.mean(state[sel] == TRACKED)) if sel.any() else float("nan")
    return med, p90, drop, tracked


def utd_mhad_depth(stem: str) -> dict[str, tuple[float, float, float, int, int]]:
    """Lifted wrist depth against the skeleton's own z on a UTD-MHAD clip, per depth source.

    Returns per source: (median |dz| mm over its lifted frames, median dz mm, median |dz| mm over
    the frames every source lifted, median |dz| mm over the frames it lifted and the raw depth did
    not (the frames repair recovers), frames not tracked, frames)."""
    clip = load_utd_mhad_depth(dataset_path("utd-mhad", "Depth", f"{stem}_depth.mat"))
    _, joints = load_utd_mhad_trial(stem)
    n = min(len(clip), len(joints))
    skel = joints.positions[:n]
    uv = np.stack([project(skel[k], KINECT_V1_DEPTH) for k in range(n)])
    w = joints.index(WRIST)
    params = LiftParams(spec=KINECT_PRESETS["v1"])
    measured = [clip[k] > 0 for k in range(n)]
    dz = {}
    lost = {}
    for src in SOURCES:
        depths = [clip[k] if src == "raw" or not clip[k].any() else repair_depth(clip[k], src) for k in range(n)]
        stream = lift_sequence(joints.t[:n], uv, depths, KINECT_V1_DEPTH, joints.joints, params=params,
                               measured=measured)
        dz[src] = (stream.positions[:, w, 2] - skel[:, w, 2]) * 1e3
        lost[src] = int(np.sum(stream.state[:, w] == NOT_TRACKED))
    common = np.all([np.isfinite(d) for d in dz.values()], axis=0)
    out = {}
    for src, d in dz.items():
        ok = np.isfinite(d)
        recovered = ok & ~np.isfinite(dz["raw"])
        out[src] = (_median(np.abs(d[ok])), _median(d[ok]), _median(np.abs(d[common])),
                    _median(np.abs(d[recovered])), lost[src], n)
    return out


def _median(x: np.ndarray) -> float:
    return float(np.median(x)) if x.size else float("nan")


def skip_session_pixels() -> tuple[float, float, object]:
    """The skip session's SDK depth-joint indices against the projection of its 3-D joints:
    RMS px with the Kinect v2 preset, and with intrinsics fitted to the pairs."""
    frames = read_mat(dataset_path("kinect-imu-skip", "data", "metadata_skip.mat"), "skip metadata",
                      squeeze_me=True, struct_as_record=False)["metadata"]
    pts, pix = [], []
    for f in frames:
        if np.atleast_1d(f.IsBodyTracked)[0]:
            state = np.asarray(f.JointTrackingState)[:, 0]
            pts.append(np.asarray(f.JointPositions, float)[state == TRACKED, :, 0])
            pix.append(np.asarray(f.DepthJointIndices, float)[state == TRACKED, :, 0])
    pts, pix = np.concatenate(pts), np.concatenate(pix)
    nominal = float(np.sqrt(np.mean(np.sum((project(pts, KINECT_V2_DEPTH) - pix) ** 2, axis=1))))
    fitted, rms = fit_pinhole(pts, pix, 512, 424, name="skip-session Kinect v2 (fitted)")
    return nominal, rms, fitted


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3, help="seeds per scenario")
    parser.add_argument("--stride", type=int, default=2, help="render every stride-th 30 Hz frame")
    parser.add_argument("--skip-real", action="store_true", help="only the synthetic part")
    args = parser.parse_args()

    pixels = np.random.default_rng(0).random(512 * 424)
    t0 = time.perf_counter()
    for _ in range(20):
        np.sort(pixels)
    anchor = (time.perf_counter() - t0) / 20

    print("3-D wrist error (mm, over frames where the wrist was lifted), dropout = wrist not tracked")
    header = (f"{'scenario':>17} {'depth':>9} | {'all: med':>8} {'p90':>6} {'drop':>6} {'tracked':>7} | "
              f"{'hole frames':>11} {'med':>7} {'p90':>6} {'drop':>6}")
    print(header)
    seconds = []
    for name in ("wrist-raise", "z-line-occlusion"):
        runs = [synthetic(name, seed, args.stride) for seed in range(args.seeds)]
        hole = np.concatenate([h for _, h in runs])
        medians = {}
        for src in SOURCES:
            err = np.concatenate([r[src]["err"] for r, _ in runs])
            state = np.concatenate([r[src]["state"] for r, _ in runs])
            seconds += [r[src]["seconds"] for r, _ in runs]
            a = _summary(err, state, np.ones(err.size, bool))
            h = _summary(err, state, hole)
            medians[src] = h[0]
            print(f"{name:>17} {src:>9} | {a[0]:8.1f} {a[1]:6.1f} {a[2]:6.1%} {a[3]:7.1%} | "
                  f"{int(hole.sum()):>5}/{hole.size:<5} {h[0]:7.1f} {h[1]:6.1f} {h[2]:6.1%}")
        ratio = medians["raw"] / medians["improved"]
        print(f"{'':>17} hole frames: raw / improved median error = {ratio:.2f} (target >= 2), "
              f"raw / paper = {medians['raw'] / medians['paper']:.2f}")
    per_frame = float(np.median(seconds))
    print(f"lift time per frame (11 joints): {per_frame * 1e3:.2f} ms = {per_frame / anchor:.1f} x anchor "
          f"(np.sort of 512x424 float64, {anchor * 1e3:.2f} ms)")

    if args.skip_real:
        return
    print("\nUTD-MHAD depth clips (Kinect v1): lifted wrist z against the skeleton's z")
    print(f"{'trial':>10} {'depth':>9} {'median |dz| mm':>15} {'median dz mm':>13} {'|dz| common':>12} "
          f"{'|dz| recovered':>15} {'not tracked':>12}")
    for stem in ("a1_s1_t1", "a3_s1_t1", "a9_s1_t1", "a16_s1_t1"):
        for src, (mad, bias, common, recovered, lost, n) in utd_mhad_depth(stem).items():
            print(f"{stem:>10} {src:>9} {mad:15.1f} {bias:13.1f} {common:12.1f} {recovered:15.1f} {lost:>6}/{n:<5}")
    print("   (|dz| common: over the frames all three sources lifted; |dz| recovered: over the frames the raw depth "
          "did not lift; the skeleton's z is the SDK's joint, itself an estimate)")
    nominal, rms, fitted = skip_session_pixels()
    print("\nskip session (Kinect v2; no depth frames shipped, so nothing to lift): SDK depth-joint indices "
          "against the projection of the SDK's 3-D joints")
    print(f"   KINECT_V2_DEPTH preset: RMS {nominal:.2f} px; fitted pinhole: RMS {rms:.3f} px with fx {fitted.fx:.2f}, "
          f"fy {fitted.fy:.2f}, cx {fitted.cx:.2f}, cy {fitted.cy:.2f}")


if __name__ == "__main__":
    main()

"""``limbtrack fuse``: fuse an IMU recording with a Kinect joint stream into one wrist trajectory.

Inputs (``--format csv``, default): ``--imu`` a CSV in the IMU's body frame (t, ax, ay, az m/s²,
gx, gy, gz rad/s); ``--kinect`` a joint CSV in the camera frame (t, [joint,] x, y, z m, [state]);
``--format utd-mhad`` reads a UTD-MHAD ``*_inertial.mat`` / ``*_skeleton.mat`` pair, ``--format
skip`` the skip session's phone ``accgyro_*.mat`` / Kinect ``metadata_*.mat`` (the phone is on the
trunk: joint ``SpineBase``), ``--format broad`` a BROAD trial's IMU with the joints from a CSV
(BROAD has no Kinect); see ``evaluation.commands.recordings``.
Output: ``--out`` a CSV with columns t, x, y, z (m, camera frame), sx, sy, sz (1-sigma, m) and
source (both, imu, kinect, none) at the IMU times (Kinect clock) from the first Kinect fix on and,
between them, at each Kinect frame's time (the live pipeline's output for the frame as it arrives;
``--imu-rate-only`` leaves those rows out; the IMU-time rows are the same either way).
``--smooth`` (offline) writes instead the estimator's run RTS-smoothed over the whole recording,
at the IMU times (the harness's ``<estimator>-rts``): the track ``limbtrack assess`` is best fed
with for a recorded session (its peak speeds and smoothness are not those of a causal filter's
corrections when the Kinect comes back; ``docs/assessment.md``).

The recordings are replayed through the live pipeline (``tracking.LiveTracker``, via
``evaluation.fusion_runner.replay``): causal orientation, rest detection, IMU integration and
estimator, so ``limbtrack live --speed 0`` with the same calibration writes the same file.

Calibration (time offset, ``R_cam←earth``, gyro bias): ``--calibration CAL.json`` (written by
``limbtrack calibrate``, reused for a session's recordings), else ``--calibrate auto`` (the
default: estimated from these recordings, ``sensors.calibration_file.estimate_calibration``;
refused, naming the reasons, when the recording cannot determine it, including a rotation error
bound (95 %) above 5 deg), or ``--calibrate none`` with an explicit ``--rotation`` (``identity``,
``kinect-default`` or nine numbers; shared clocks). After fusing, a track that disagrees with its
own Kinect input where the Kinect tracks the joint (median distance of its IMU-rate rows above
``DISAGREEMENT_FACTOR`` times the Kinect's noise) is reported as a warning with the likely cause.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .recordings import RECORDING_FORMATS, add_recording_arguments, given_paths, read_recordings

DISAGREEMENT_FACTOR = 3.0
"""The fused track's median distance from its tracked Kinect input may reach this many Kinect noise
sigmas (3-D) before ``fuse`` warns: a consistent fusion stays within about one sigma of the
measurements it fuses, and a wrong rotation puts the track hundreds of mm away (issue 16: 339 mm
against 10 mm). The median, not the RMS: a gated estimator rightly rejects the Kinect's confident
jumps during occlusions (0.15-0.4 m on the simulated z-line occlusion, where a correct fusion
measured 98 mm RMS but stays near its fixes elsewhere)."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``fuse`` parser (its options are added on first use: ``cli_io.CommandParser``)."""
    subparsers.add_parser(
        "fuse",
        help="fuse an IMU recording (body frame) with Kinect joints (camera frame) into t,x,y,z,sx,sy,sz,source",
        description=__doc__.split("\n\n")[0],
        arguments=add_arguments,
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``fuse`` options."""
    add_recording_arguments(parser)
    parser.add_argument("--out", required=True, type=Path, metavar="OUT.csv", help="output trajectory CSV")
    add_fusion_arguments(parser)
    parser.add_argument("--refine-offset", action="store_true",
                        help="offline: refine the calibration's time offset on this recording by the fusion's own "
                             "innovations (evaluation.offset_refinement; a few replays of the recording): for fast "
                             "movements, where a few ms of clock error matter")
    parser.add_argument("--smooth", action="store_true",
                        help="offline: RTS-smooth the estimator's run over the whole recording (kalman, gated-kalman, "
                             "robust) and write that track at the IMU times: the track to assess a recorded session "
                             "with (limbtrack assess); live cannot write it")
    parser.set_defaults(func=run)


def add_fusion_arguments(parser: argparse.ArgumentParser) -> None:
    """The estimator and calibration options shared by ``fuse`` and ``live``."""
    from limbtrack.tracking.estimator_drivers import ESTIMATORS, RECOMMENDED_ESTIMATOR

    parser.add_argument("--estimator", default=RECOMMENDED_ESTIMATOR, choices=ESTIMATORS.names,
                        help="fusion estimator (default robust: estimators.RobustFusion, fault-tolerant)")
    parser.add_argument("--calibration", type=Path, default=None, metavar="CAL.json",
                        help="calibration file from limbtrack calibrate (offset, rotation, gyro bias)")
    parser.add_argument("--calibrate", default=None, choices=("auto", "none"),
                        help="without --calibration: auto (default) estimates offset and rotation; "
                             "none takes shared clocks and an explicit --rotation")
    parser.add_argument("--rotation", default=None, metavar="R",
                        help="with --calibrate none: earth-to-camera rotation identity, kinect-default or r11,...,r33")
    parser.add_argument("--rest-lookahead", action="store_true",
                        help="detect rests with 0.53 s of look-ahead (each output that much later; slightly "
                             "more accurate) instead of the zero-delay detector")
    parser.add_argument("--imu-rate-only", action="store_true",
                        help="write only the outputs at the IMU times, not also one per Kinect frame at its arrival")
    parser.add_argument("--kinect-latency", type=float, default=0.0, metavar="S",
                        help="Kinect capture-to-timestamp delay in seconds, compensated by the Kalman estimators "
                             "(default 0; a calibration's offset already holds it)")


def parse_rotation(text: str):
    """The (3, 3) earth-to-camera rotation named or spelled out by ``--rotation``."""
    import numpy as np

    from limbtrack.sensors.calibration_file import check_rotation
    from limbtrack.sensors.kinect_sim import default_camera_pose

    if text == "identity":
        return np.eye(3)
    if text == "kinect-default":
        return np.array(default_camera_pose().rotation, dtype=float)
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 9:
        raise ValueError(f"--rotation: expected identity, kinect-default or nine comma-separated numbers, got {text!r}")
    return check_rotation(np.array(values).reshape(3, 3), name=f"--rotation {text!r}")


def resolve_calibration(args: argparse.Namespace, imu, joints, joint: str, command: str):
    """The ``Calibration`` the options ask for (file, estimated, or given); prints a one-line summary."""
    from limbtrack.sensors.calibration_file import Calibration, estimate_calibration

    if args.calibration is not None:
        if args.calibrate is not None or args.rotation is not None:
            raise ValueError("--calibration: the file holds the offset and rotation; drop --calibrate and --rotation")
        cal = Calibration.load(args.calibration)
        if not cal.reliable:
            print(f"limbtrack {command}: warning: {args.calibration} is flagged: {'; '.join(cal.problems)}", file=sys.stderr)
        return cal
    mode = args.calibrate or "auto"
    if mode == "none":
        if args.rotation is None:
            raise ValueError("--calibrate none: give the earth-to-camera rotation with --rotation (identity, "
                             "kinect-default or nine numbers), or use --calibrate auto or --calibration CAL.json; "
                             "a wrong rotation puts the fused track hundreds of mm off")
        return Calibration.given(rotation=parse_rotation(args.rotation), fs=float(imu.fs), joint=joint)
    if args.rotation is not None:
        raise ValueError("--rotation: only used with --calibrate none; --calibrate auto estimates the rotation")
    if args.kinect_latency != 0:
        raise ValueError("--kinect-latency: --calibrate auto finds an offset that already holds the latency; leave it at 0")
    cal = estimate_calibration(imu, joints, joint=joint, **RECORDING_FORMATS[args.format].calibration_kwargs())
    if not cal.reliable:
        accept_flagged_calibration(cal, args.estimator, command)
    print(f"limbtrack {command}: calibration offset {1e3 * cal.offset:+.1f} ms (IMU to Kinect clock), rotation from "
          f"the {cal.domain} fit within {cal.rotation_bound_deg:.1f} deg (95 %)")
    return cal


def accept_flagged_calibration(cal, estimator: str, command: str) -> None:
    """Let a flagged estimated calibration feed ``estimator`` (a ``tracking.ESTIMATORS`` name) with
    a warning on stderr when ``usable_flagged_calibration`` allows it; else ``ValueError`` naming
    the calibration's problems and the fixes (and ``--estimator robust`` where that one would take it)."""
    from limbtrack.tracking.estimator_drivers import ESTIMATORS, RECOMMENDED_ESTIMATOR

    cls = ESTIMATORS.cls(estimator)
    limit = rotation_prior_limit(cls)
    std = calibration_rotation_std(cal)
    if not usable_flagged_calibration(cal, cls):
        default = ESTIMATORS.cls(RECOMMENDED_ESTIMATOR)
        hint = (f"; --estimator {RECOMMENDED_ESTIMATOR} carries the rotation's error in its state and fuses a "
                f"calibration uncertain to {rotation_prior_limit(default):g} deg"
                if limit is None and usable_flagged_calibration(cal, default) else "")
        where = ""
        if limit is not None and cal.offset_at_edge:
            where = "the time offset is not determined (its best lag lies at the edge of the search); "
        elif limit is not None:
            where = (f"rotation uncertainty {std:.1f} deg exceeds the {limit:g} deg that {estimator}'s "
                     "rotation-error state takes; ")
        raise ValueError("IMU-to-Kinect calibration is unreliable: " + where + "; ".join(cal.problems)
                         + ". Record a calibration movement (several seconds of varied wrist motion along more "
                         "than one direction, in view of the Kinect), or give --calibration / --calibrate none "
                         "--rotation" + hint)
    print(f"limbtrack {command}: warning: the calibration is flagged ({'; '.join(cal.problems)}); fused with "
          f"{estimator}, whose rotation-error state starts from its {std:.1f} deg uncertainty and refines it "
          f"online (taken up to {limit:g} deg)", file=sys.stderr)


def rotation_prior_limit(estimator_cls: type) -> float | None:
    """deg, the widest calibration rotation σ the estimator class's rotation-error state is
    measured to absorb (its ``max_rotation_prior_deg``); None for an estimator without that state."""
    limit = getattr(estimator_cls, "max_rotation_prior_deg", None)
    return None if limit is None else float(limit)


def calibration_rotation_std(cal) -> float:
    """deg, a calibration's rotation σ about its weakest axis (inf when it states none)."""
    import math

    if cal.rotation_std_deg is None:
        return math.inf
    return float(max(cal.rotation_std_deg))


def usable_flagged_calibration(cal, estimator_cls: type) -> bool:
    """True when an estimated calibration that raised quality flags may still feed ``estimator_cls``:
    the class carries the rotation's error in its state (``max_rotation_prior_deg``), the
    calibration's rotation σ is finite and within it, and its offset is determined (not at the
    edge of the search: no state absorbs a wrong offset). An estimator without that state takes
    only a reliable calibration (the rotation error would pass straight into its track)."""
    limit = rotation_prior_limit(estimator_cls)
    return limit is not None and not cal.offset_at_edge and calibration_rotation_std(cal) <= limit


def kinect_disagreement(traj, joints, joint: str, kinect_model: str = "v2") -> tuple[float, float]:
    """(median distance m of the fused track from its tracked Kinect positions, the Kinect's 3-D noise
    sigma m: the joints' own variance, else ``kinect_model``'s (``sensors.kinect_sim.KINECT_PRESETS``)
    at their depth)."""
    import numpy as np

    from limbtrack.sensors.model import NOT_TRACKED
    from limbtrack.sensors.wrist_stream import kinect_variance
    from limbtrack.sensors.kinect_sim import KINECT_PRESETS

    one = joints.joint(joint)
    pos = np.asarray(one.positions[:, 0, :], dtype=float)
    ok = (np.asarray(one.state[:, 0]) != NOT_TRACKED) & np.all(np.isfinite(pos), axis=1)
    ok &= (one.t >= traj.t[0]) & (one.t <= traj.t[-1])
    if ok.sum() < 3:
        return float("nan"), float("nan")
    fused = np.stack([np.interp(one.t[ok], traj.t, traj.pos[:, a]) for a in range(3)], axis=1)
    rmse = float(np.median(np.linalg.norm(fused - pos[ok], axis=1)))
    var = one.variance[:, 0] if one.variance is not None else kinect_variance(one, KINECT_PRESETS[kinect_model])[:, 0]
    noise = float(np.sqrt(3.0 * np.nanmedian(var[ok])))  # 3-D: isotropic variance on each axis
    return rmse, noise


def warn_if_disagreeing(traj, joints, joint: str, command: str, kinect_model: str = "v2") -> None:
    """The issue-16 check: warn when the fused track is far from its own tracked Kinect input
    (its noise from ``kinect_model``'s preset where the joints carry no variance)."""
    rmse, noise = kinect_disagreement(traj, joints, joint, kinect_model)
    if rmse > DISAGREEMENT_FACTOR * noise:
        print(f"limbtrack {command}: warning: the fused track is {1e3 * rmse:.0f} mm (median) from its own Kinect input "
              f"where the Kinect tracks {joint} ({DISAGREEMENT_FACTOR:g}x the Kinect's {1e3 * noise:.0f} mm noise); "
              "likely cause: a wrong IMU-to-camera rotation or time offset (use --calibrate auto or a calibration "
              "of this session), or IMU and Kinect files from different sessions", file=sys.stderr)


def calibrated_recordings(args: argparse.Namespace, command: str):
    """(imu, joints, joint, Calibration) from the options: the files read and calibrated."""
    if not args.kinect_latency >= 0:
        raise ValueError(f"--kinect-latency: must be >= 0 s, got {args.kinect_latency}")
    imu, joints, joint = read_recordings(args.imu, args.kinect, args.format, args.joint)
    cal = resolve_calibration(args, imu, joints, joint, command)
    if getattr(args, "refine_offset", False):  # a fuse option (offline); live has none
        cal = refine_calibration_offset(cal, imu, joints, joint, args.format, command, args.kinect_latency)
    return imu, joints, joint, cal


def refine_calibration_offset(cal, imu, joints, joint: str, recording_format: str, command: str,
                              kinect_latency: float = 0.0):
    """``cal`` with its offset refined on the recording by the recommended estimator's innovations
    (``evaluation.offset_refinement.refined_calibration``, the format's noise profile); prints the
    shift, and warns on stderr when the walk stopped at its limit."""
    from limbtrack.estimators.robust_profiles import estimator_profile
    from limbtrack.evaluation.offset_refinement import refined_calibration
    from limbtrack.tracking.estimator_drivers import ESTIMATORS, RECOMMENDED_ESTIMATOR

    params = estimator_profile(ESTIMATORS.cls(RECOMMENDED_ESTIMATOR), RECORDING_FORMATS[recording_format].profile,
                               calibration_rotation_std(cal))
    refined, found = refined_calibration(cal, imu, joints, joint=joint, estimator=RECOMMENDED_ESTIMATOR,
                                         kinect_latency=kinect_latency, **params)
    print(f"limbtrack {command}: offset refined by {RECOMMENDED_ESTIMATOR}'s innovations by {1e3 * found.shift:+.1f} ms "
          f"to {1e3 * refined.offset:+.1f} ms (innovation score {found.score_before:.3f} -> {found.score_at_shift:.3f}, "
          f"{found.shifts.size} replays)")
    if found.at_edge:
        print(f"limbtrack {command}: warning: the offset refinement stopped at its limit of "
              f"{1e3 * max(abs(float(d)) for d in found.shifts):.0f} ms: the calibration's offset may be further off; check that "
              "both files are of one session and re-run limbtrack calibrate", file=sys.stderr)
    return refined


def fused_inputs(args: argparse.Namespace, command: str):
    """(FusionInputs, joints, joint, Calibration) from the options: the files read and calibrated."""
    from limbtrack.evaluation.fusion_runner import recording_inputs

    imu, joints, joint, cal = calibrated_recordings(args, command)
    return recording_inputs(imu, joints, cal, joint=joint, kinect_latency=args.kinect_latency), joints, joint, cal


def fusion_params(args: argparse.Namespace, cal) -> dict:
    """The estimator's keyword arguments for this recording: the noise profile of its ``--format``
    (``estimators.robust_profiles``) and the calibration's stated rotation uncertainty."""
    from limbtrack.estimators.robust_profiles import estimator_profile
    from limbtrack.tracking.estimator_drivers import ESTIMATORS

    return estimator_profile(ESTIMATORS.cls(args.estimator), RECORDING_FORMATS[args.format].profile,
                             calibration_rotation_std(cal))


def output_trajectory(traj, name: str):
    """The written track: t, x, y, z, sx, sy, sz, source (no covariance columns)."""
    from limbtrack.sensors import Trajectory

    return Trajectory(t=traj.t, pos=traj.pos, sigma=traj.sigma, source=traj.source, name=name)


def fused_samples(traj):
    """The rows of a written track as ``FusedSample``-like records (t, position, sigma, source)."""
    from types import SimpleNamespace

    return (SimpleNamespace(t=t, position=p, sigma=s, source=src)
            for t, p, s, src in zip(traj.t, traj.pos, traj.sigma, traj.source))


def write_track(path: str, traj) -> None:
    """Write ``traj`` to the CSV ``path`` in the rows ``limbtrack live`` writes
    (``evaluation.track_sinks``): complete or not at all (the sink aborts on any error)."""
    from limbtrack.evaluation.track_sinks import CsvFileSink

    sink = CsvFileSink(path)
    try:
        sink.write(fused_samples(traj))
    except BaseException:
        sink.abort()
        raise
    sink.close()


def smoothed_track(args: argparse.Namespace):
    """(the offline RTS-smoothed track of ``args.estimator`` on the recordings, joints, joint): the
    harness's ``<estimator>-rts`` (``evaluation.smoothers``) on these files. The IMU is turned into
    the earth frame by the offline adapter (``sensors.orientation.earth_frame_imu``, the frame the
    calibration's rotation is fitted in), put on the Kinect clock with the calibration's offset and
    rotated into the camera frame; ``source`` is ``both`` where a tracked Kinect frame came within
    the live pipeline's ``kinect_fresh`` before the sample, else ``imu``."""
    from dataclasses import replace

    import numpy as np

    from limbtrack.evaluation.fusion_runner import camera_frame_inputs, run_offline
    from limbtrack.evaluation.smoothers import SMOOTHED_ESTIMATORS
    from limbtrack.sensors import Trajectory
    from limbtrack.sensors.orientation import earth_frame_imu
    from limbtrack.tracking.live_tracker import KINECT_FRESH

    if args.estimator not in SMOOTHED_ESTIMATORS:
        raise ValueError(f"--smooth: RTS smoothing needs a Kalman-family estimator ({', '.join(SMOOTHED_ESTIMATORS)}), "
                         f"got --estimator {args.estimator}")
    if args.rest_lookahead:
        raise ValueError("--rest-lookahead: a live-pipeline option; --smooth sees the whole recording")
    imu, joints, joint, cal = calibrated_recordings(args, "fuse")
    earth = earth_frame_imu(imu)
    shifted = replace(imu, t=np.asarray(imu.t, dtype=float) + cal.offset)
    inputs = camera_frame_inputs(replace(earth, t=shifted.t), joints, joint=joint, rotation=np.asarray(cal.rotation),
                                 kinect_latency=args.kinect_latency, recording=shifted, causal_orientation=True,
                                 gyro_bias=np.asarray(cal.gyro_bias))
    traj, _ = run_offline(args.estimator, inputs, smooth=True, **fusion_params(args, cal))
    fixes = inputs.t_kinect[(inputs.kinect_state != 0) & np.all(np.isfinite(inputs.kinect_pos), axis=1)]
    last = np.searchsorted(fixes, traj.t, side="right") - 1
    near = (last >= 0) & (traj.t - fixes[np.clip(last, 0, None)] <= KINECT_FRESH)
    sigma = np.sqrt(np.clip(np.einsum("kii->ki", traj.cov), 0, None))
    out = Trajectory(t=traj.t, pos=traj.pos, sigma=sigma, source=np.where(near, "both", "imu"),
                     name=f"{args.estimator}-rts")
    return out, joints, joint


def run(args: argparse.Namespace) -> int:
    """Read both files, calibrate, replay through the live pipeline (or, with ``--smooth``, smooth the
    estimator's run offline), write the trajectory; returns 0."""
    from limbtrack.evaluation.fusion_runner import replay

    from ..cli_io import check_output_file

    check_output_file(args.out, inputs=given_paths(args.imu, args.kinect), suffix=".csv")
    if args.smooth:
        out, joints, joint = smoothed_track(args)
        write_track(args.out, out)
        print(f"limbtrack fuse: {len(out)} samples ({out.name}, offline: RTS-smoothed over the whole recording) "
              f"written to {args.out}")
        warn_if_disagreeing(out, joints, joint, "fuse", RECORDING_FORMATS[args.format].kinect_model)
        return 0
    inputs, joints, joint, cal = fused_inputs(args, "fuse")
    result = replay(args.estimator, inputs, tracker_params={"rest_lookahead": args.rest_lookahead,
                                                            "kinect_outputs": not args.imu_rate_only},
                    **fusion_params(args, cal))
    out = output_trajectory(result.trajectory, args.estimator)
    write_track(args.out, out)
    print(f"limbtrack fuse: {len(out)} samples ({args.estimator}) written to {args.out}")
    # judged on the IMU-rate rows: a row a Kinect frame released at its arrival sits on that frame's
    # fix, and the check interpolates the track at the frames' times
    warn_if_disagreeing(result.imu_rate_trajectory, joints, joint, "fuse", RECORDING_FORMATS[args.format].kinect_model)
    return 0

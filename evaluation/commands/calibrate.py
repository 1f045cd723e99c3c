"""``limbtrack calibrate``: a session's IMU-to-Kinect calibration, written once and reused.

Reads ``--imu`` and ``--kinect`` (``--format csv``, ``utd-mhad``, ``skip`` or ``broad``, as
``limbtrack fuse``: ``evaluation.commands.recordings``), fits
the time offset, the rotation from the IMU's earth frame to the camera frame and the
accelerometer bias (``sensors.calibration_file.estimate_calibration``, over
``sensors.calibration.calibrate_imu_to_kinect``), measures the gyro bias at rest, and writes
``--out CAL.json``: a versioned JSON file (``sensors.calibration_file``) with the values, their
uncertainties and the fit's quality flags. A calibration the data cannot determine is written
with its problems listed and a warning (exit 0), unless ``--require-reliable`` (exit 2, no file).
``limbtrack fuse --calibration CAL.json`` and ``limbtrack live --calibration CAL.json`` use it.
``--session A.json B.json C.json ...``: the calibrations of the session's other recordings (one
fixed camera); their camera-frame gravity is a prior on this recording's tilt
(``sensors.session_calibration``), refused with a warning when this recording disagrees.
``--refine-offset``: the fitted offset refined by the fusion's own innovations on the recording
(``evaluation.offset_refinement``), the shift written as ``offset_refined_s``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .fuse import refine_calibration_offset
from .recordings import RECORDING_FORMATS, add_recording_arguments, given_paths, read_recordings


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``calibrate`` parser (its options are added on first use: ``cli_io.CommandParser``)."""
    subparsers.add_parser(
        "calibrate",
        help="estimate the IMU-to-Kinect time offset, rotation and biases; write a calibration JSON",
        description=__doc__.split("\n\n")[0],
        arguments=add_arguments,
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``calibrate`` options."""
    add_recording_arguments(parser)
    parser.add_argument("--out", required=True, type=Path, metavar="CAL.json", help="calibration file to write")
    parser.add_argument("--max-rotation-error", type=float, default=None, metavar="DEG",
                        help="rotation error bound (95 %%) above which the calibration is flagged (default 5 deg)")
    parser.add_argument("--session", nargs="+", type=Path, default=None, metavar="CAL.json",
                        help="calibration files of at least 5 other recordings of this session (same camera "
                             "placement), written by limbtrack calibrate: their camera-frame gravity sets this "
                             "recording's tilt, leaving it the heading (sensors.session_calibration)")
    parser.add_argument("--refine-offset", action="store_true",
                        help="refine the fitted time offset by the fusion's own innovations on this recording "
                             "(evaluation.offset_refinement; a few replays): for fast movements, where a few ms "
                             "of clock error matter; the shift is written as offset_refined_s")
    parser.add_argument("--require-reliable", action="store_true",
                        help="refuse (exit 2, no file) instead of writing a flagged calibration")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Read, fit, write; returns 0."""
    from limbtrack.sensors.calibration_file import Calibration, estimate_calibration
    from limbtrack.sensors.session_calibration import SessionGravity, session_gate_z2

    from ..cli_io import check_output_file

    session_files = list(args.session or [])
    check_output_file(args.out, inputs=given_paths(args.imu, args.kinect) + session_files, suffix=".json")
    if args.max_rotation_error is not None and not args.max_rotation_error > 0:
        raise ValueError(f"--max-rotation-error: must be a positive number of degrees, got {args.max_rotation_error}")
    session = None
    if session_files:
        try:
            session = SessionGravity.from_rotations([Calibration.load(p).rotation for p in session_files])
        except ValueError as err:
            raise ValueError(f"--session: {err}") from None
    imu, joints, joint = read_recordings(args.imu, args.kinect, args.format, args.joint)
    cal = estimate_calibration(imu, joints, joint=joint, max_rotation_error_deg=args.max_rotation_error,
                               session=session, **RECORDING_FORMATS[args.format].calibration_kwargs())
    if args.require_reliable and not cal.reliable:
        raise ValueError("calibration is unreliable: " + "; ".join(cal.problems) + "; record several seconds of "
                         "varied wrist motion along more than one direction, in view of the Kinect")
    if args.refine_offset:
        cal = refine_calibration_offset(cal, imu, joints, joint, args.format, "calibrate")
    cal.save(args.out)
    bound = "n/a" if cal.rotation_bound_deg is None else f"{cal.rotation_bound_deg:.1f} deg"
    print(f"limbtrack calibrate: offset {1e3 * cal.offset:+.1f} ms, rotation ({cal.domain} fit) within {bound} (95 %), "
          f"written to {args.out}")
    if session is not None and cal.session_recordings:
        print(f"limbtrack calibrate: tilt from the session's {cal.session_recordings} other recordings "
              f"(their up spreads {session.spread_deg:.1f} deg; z² {cal.session_z2:.1f})")
    elif session is not None:
        print(f"limbtrack calibrate: warning: this recording's tilt disagrees with the session's (z² {cal.session_z2:.1f} > "
              f"{session_gate_z2(len(session.ups)):.1f}, the 99.9 % gate): has the camera moved? Its own rotation is "
              "written", file=sys.stderr)
    if not cal.reliable:
        print(f"limbtrack calibrate: warning: flagged: {'; '.join(cal.problems)}", file=sys.stderr)
    return 0

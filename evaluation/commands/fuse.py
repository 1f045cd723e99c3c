"""``limbtrack fuse``: fuse an IMU recording with a Kinect joint stream into one wrist trajectory.

Inputs: ``--imu`` a CSV in the IMU's body frame (t, ax, ay, az m/s², gx, gy, gz rad/s);
``--kinect`` a joint CSV in the camera frame (t, [joint,] x, y, z m, [state]).
Output: ``--out`` a CSV with columns t, x, y, z (m, camera frame) at the IMU times from the
first Kinect fix on.

Calibration: ``--calibrate none`` (the default) takes the clocks as shared and the rotation
from the IMU's earth frame (z up, heading of the first rest) to the camera frame as given by
``--rotation``: ``identity`` (default), ``kinect-default`` (the simulator's default camera pose,
``sensors.kinect_sim.default_camera_pose``) or nine comma-separated numbers, row by row.
``--calibrate auto`` finds both from the data (``sensors.calibration.calibrate_imu_to_kinect``:
cross-correlation of the IMU's earth-frame acceleration with the joint's second derivative, then
a Wahba fit of the rotation on accelerations or, when the recording has rests and that is better
determined, on ZUPT velocities) and refuses, naming the reasons, when the recording cannot
determine them, including a rotation error bound (95 %) above
``sensors.calibration.FUSION_MAX_ROTATION_ERROR_DEG`` (5 deg). The offset it finds puts the IMU on the Kinect's timestamps, so it already holds
the Kinect's latency (``--kinect-latency`` must stay 0) and the output times are the Kinect's.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from dataclasses import replace

from limbtrack.sensors import ImuRecording, JointStream, Trajectory, read_csv, write_csv
from limbtrack.sensors.calibration import ERROR_CONFIDENCE, FUSION_MAX_ROTATION_ERROR_DEG, calibrate_imu_to_kinect
from limbtrack.sensors.kinect_sim import default_camera_pose
from limbtrack.sensors.orientation import earth_frame_imu

from ..fusion_runner import ESTIMATOR_NAMES, camera_frame_inputs, run_fusion


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``fuse`` parser."""
    parser = subparsers.add_parser(
        "fuse",
        help="fuse an IMU CSV (body frame) with a Kinect joint CSV (camera frame) into t,x,y,z",
        description=__doc__.split("\n\n")[0],
    )
    parser.add_argument("--imu", required=True, type=Path, metavar="IMU.csv", help="IMU recording, body frame")
    parser.add_argument("--kinect", required=True, type=Path, metavar="JOINT.csv", help="Kinect joints, camera frame")
    parser.add_argument("--out", required=True, type=Path, metavar="OUT.csv", help="output trajectory t,x,y,z (m)")
    parser.add_argument("--estimator", default="gated-kalman", choices=ESTIMATOR_NAMES,
                        help="fusion estimator (default gated-kalman)")
    parser.add_argument("--calibrate", default="none", choices=("auto", "none"),
                        help="none: shared clocks and --rotation (default); auto: estimate the time offset and rotation")
    parser.add_argument("--rotation", default="identity", metavar="R",
                        help="earth-to-camera rotation: identity, kinect-default, or r11,r12,...,r33")
    parser.add_argument("--joint", default=None, metavar="NAME",
                        help="joint carrying the IMU (default WristRight, or the only joint in the file)")
    parser.add_argument("--kinect-latency", type=float, default=0.0, metavar="S",
                        help="Kinect capture-to-timestamp delay in seconds, compensated by the Kalman estimators (default 0)")
    parser.set_defaults(func=run)


def parse_rotation(text: str) -> np.ndarray:
    """The (3, 3) earth-to-camera rotation named or spelled out by ``--rotation``."""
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
    rot = np.array(values).reshape(3, 3)
    if not np.allclose(rot @ rot.T, np.eye(3), atol=1e-6) or np.linalg.det(rot) < 0:
        raise ValueError(f"--rotation: {text!r} is not a rotation matrix (rows must be orthonormal, det +1)")
    return rot


def _pick_joint(stream: JointStream, joint: str | None) -> str:
    if joint is not None:
        stream.index(joint)
        return joint
    if "WristRight" in stream.joints:
        return "WristRight"
    if len(stream.joints) == 1:
        return stream.joints[0]
    raise ValueError(f"--joint: the file holds joints {', '.join(stream.joints)}; say which one carries the IMU")


def run(args: argparse.Namespace) -> int:
    """Read both files, fuse, write the trajectory; returns 0."""
    auto = args.calibrate == "auto"
    if auto and args.rotation != "identity":
        raise ValueError("--rotation: only used with --calibrate none; --calibrate auto estimates the rotation")
    if auto and args.kinect_latency != 0:
        raise ValueError("--kinect-latency: --calibrate auto finds an offset that already holds the latency; leave it at 0")
    rotation = None if auto else parse_rotation(args.rotation)
    if not args.kinect_latency >= 0:
        raise ValueError(f"--kinect-latency: must be >= 0 s, got {args.kinect_latency}")
    imu = read_csv(args.imu)
    if not isinstance(imu, ImuRecording):
        raise ValueError(f"{args.imu}: not an IMU file (expected columns t, ax, ay, az, gx, gy, gz)")
    joints = read_csv(args.kinect)
    if isinstance(joints, Trajectory):
        joints = JointStream(t=joints.t, positions=joints.pos[:, None, :], joints=("joint",), name=joints.name)
    if not isinstance(joints, JointStream):
        raise ValueError(f"{args.kinect}: not a joint file (expected columns t, x, y, z and optionally joint, state)")
    joint = _pick_joint(joints, args.joint)
    earth = earth_frame_imu(imu, bias_response=auto)  # the response lets the calibration fit the accelerometer bias
    if auto:
        calibration = calibrate_imu_to_kinect(earth, joints, joint=joint,
                                              max_rotation_error_deg=FUSION_MAX_ROTATION_ERROR_DEG).require_reliable()
        earth = replace(earth, t=calibration.to_kinect_clock(earth.t))
        rotation = calibration.rotation
        print(f"limbtrack fuse: calibration offset {1e3 * calibration.offset:+.1f} ms "
              f"(IMU to Kinect clock), aligned-acceleration r = {calibration.vector_r:.3f}, rotation from the "
              f"{calibration.domain} fit within {calibration.frame.angle_bound_deg(ERROR_CONFIDENCE):.1f} deg "
              f"({100 * ERROR_CONFIDENCE:g} %)")
    inputs = camera_frame_inputs(earth, joints, joint=joint, rotation=rotation, kinect_latency=args.kinect_latency)
    result = run_fusion(args.estimator, inputs)
    out = Trajectory(t=result.trajectory.t, pos=result.trajectory.pos, name=args.estimator)
    write_csv(out, args.out)
    print(f"limbtrack fuse: {len(out)} samples ({args.estimator}) written to {args.out}")
    return 0

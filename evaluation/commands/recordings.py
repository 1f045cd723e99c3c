"""Reading the two recordings a fusion command takes (``fuse``, ``calibrate``, ``live``).

``--format csv`` (default): ``--imu`` an IMU CSV (t, ax, ay, az m/s², gx, gy, gz rad/s, body
frame) and ``--kinect`` a joint CSV (t[, joint], x, y, z m[, state], camera frame); a .mat file
or an image given as CSV is told by its content (``sensors.read_csv``). ``--format utd-mhad``:
``--imu`` a UTD-MHAD ``*_inertial.mat`` and ``--kinect`` its ``*_skeleton.mat``
(``sensors.load_utd_mhad``). BROAD trials (``--format broad``) and the skip session (``--format
skip``) carry no Kinect joint stream of the wrist, so they cannot be fused or calibrated against
the Kinect: the error says so and names the commands that read them.
"""

from __future__ import annotations

from pathlib import Path

FORMATS = ("csv", "utd-mhad", "broad", "skip")


def add_recording_arguments(parser) -> None:
    """``--imu``, ``--kinect``, ``--format`` and ``--joint``."""
    parser.add_argument("--imu", required=True, type=Path, metavar="IMU", help="IMU recording, body frame")
    parser.add_argument("--kinect", required=True, type=Path, metavar="JOINTS", help="Kinect joints, camera frame")
    parser.add_argument("--format", default="csv", choices=FORMATS,
                        help="file format of --imu and --kinect (default csv; utd-mhad: the .mat pair)")
    parser.add_argument("--joint", default=None, metavar="NAME",
                        help="joint carrying the IMU (default WristRight, or the only joint in the file)")


def pick_joint(stream, joint: str | None) -> str:
    """The joint carrying the IMU: the one named, else WristRight, else the file's only joint."""
    if joint is not None:
        if joint not in stream.joints:
            raise ValueError(f"--joint: {joint!r} is not in the Kinect file; it holds {', '.join(stream.joints)}")
        return joint
    if "WristRight" in stream.joints:
        return "WristRight"
    if len(stream.joints) == 1:
        return stream.joints[0]
    raise ValueError(f"--joint: the file holds joints {', '.join(stream.joints)}; say which one carries the IMU")


def read_recordings(imu_path: Path, kinect_path: Path, fmt: str, joint: str | None):
    """(ImuRecording, JointStream, joint name) from the two files in format ``fmt``."""
    from limbtrack.sensors import ImuRecording, JointStream, Trajectory, read_csv

    if fmt == "csv":
        imu = read_csv(imu_path)
        if not isinstance(imu, ImuRecording):
            raise ValueError(f"{imu_path}: not an IMU file (expected columns t, ax, ay, az, gx, gy, gz)")
        joints = read_csv(kinect_path)
        if isinstance(joints, Trajectory):
            joints = JointStream(t=joints.t, positions=joints.pos[:, None, :], joints=("joint",), name=joints.name)
        if not isinstance(joints, JointStream):
            raise ValueError(f"{kinect_path}: not a joint file (expected columns t, x, y, z and optionally joint, state)")
    elif fmt == "utd-mhad":
        from limbtrack.sensors import load_utd_mhad

        for p in (imu_path, kinect_path):
            if not Path(p).is_file():
                raise FileNotFoundError(f"{p}: no such file")
        imu, joints = load_utd_mhad(imu_path, kinect_path)
    elif fmt in ("broad", "skip"):
        what = "BROAD trials hold an IMU and optical truth" if fmt == "broad" else "the skip session's Kinect tracks the trunk"
        raise ValueError(f"--format {fmt}: {what}, no Kinect wrist stream to fuse or calibrate against; "
                         "use limbtrack imu-track for the IMU alone, or give a joint CSV with --format csv")
    else:
        raise ValueError(f"--format: expected one of {', '.join(FORMATS)}, got {fmt!r}")
    return imu, joints, pick_joint(joints, joint)

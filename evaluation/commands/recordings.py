"""Reading the two recordings a fusion command takes (``fuse``, ``calibrate``, ``live``).

``--format`` names where each stream comes from (``RECORDING_FORMATS``):

- ``csv`` (default): ``--imu`` an IMU CSV (t, ax, ay, az m/s², gx, gy, gz rad/s, body frame) and
  ``--kinect`` a joint CSV (t[, joint], x, y, z m[, state], camera frame); a .mat file or an
  image given as CSV is told by its content (``sensors.read_csv``).
- ``utd-mhad``: ``--imu`` a UTD-MHAD ``*_inertial.mat`` and ``--kinect`` its ``*_skeleton.mat``
  (Kinect v1, 20 joints; without ``--kinect`` the skeleton is taken from beside the inertial file
  or from ../Skeleton). The IMU is worn on the right wrist (actions 1-21) or the right thigh.
- ``skip``: ``--imu`` the skip session's ``accgyro_*.mat`` (phone IMU) and ``--kinect`` its
  ``metadata_*.mat`` (Kinect v2, 25 joints; without ``--kinect`` the one beside the IMU file).
  The phone is worn on the trunk, so the joint defaults to ``SpineBase`` (the joint the
  recording's authors compare it with). The two files carry the PC's and the phone's wall clocks;
  the IMU times are put on the Kinect's time base by the nominal wall-clock offset
  (``SkipSession.wall_clock_offset``), and a calibration's offset is relative to that.
- ``broad``: ``--imu`` a BROAD trial ``.mat``. BROAD holds an IMU and optical truth but no Kinect,
  so ``--kinect`` is a joint CSV of the same session (as for ``csv``), in its camera frame and
  on the BROAD trial's clock (t = sample index / 285.714 Hz).

A missing ``--kinect`` that the format cannot find, and a file of the wrong kind, are refused
naming what is missing or what the file is, and the fix.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Callable

if TYPE_CHECKING:  # annotations only: the command modules import no numpy at load time
    from limbtrack.sensors import ImuRecording, JointStream


def read_joint_csv(path: Path) -> JointStream:
    """The ``JointStream`` of a joint CSV (t[, joint], x, y, z[, state]); a track CSV becomes one joint."""
    from limbtrack.sensors import JointStream, Trajectory, read_csv

    joints = read_csv(path)
    if isinstance(joints, Trajectory):
        joints = JointStream(t=joints.t, positions=joints.pos[:, None, :], joints=("joint",), name=joints.name)
    if not isinstance(joints, JointStream):
        raise ValueError(f"{path}: not a joint file (expected columns t, x, y, z and optionally joint, state)")
    return joints


def read_csv_pair(imu_path: Path, kinect_path: Path) -> tuple[ImuRecording, JointStream]:
    """``--format csv``: the IMU CSV and the joint CSV."""
    from limbtrack.sensors import ImuRecording, read_csv

    imu = read_csv(imu_path)
    if not isinstance(imu, ImuRecording):
        raise ValueError(f"{imu_path}: not an IMU file (expected columns t, ax, ay, az, gx, gy, gz)")
    return imu, read_joint_csv(kinect_path)


def read_utd_mhad_pair(imu_path: Path, kinect_path: Path) -> tuple[ImuRecording, JointStream]:
    """``--format utd-mhad``: a trial's ``*_inertial.mat`` and ``*_skeleton.mat``."""
    from limbtrack.sensors import load_utd_mhad

    return load_utd_mhad(imu_path, kinect_path)


THIGH_JOINTS = ("HipRight", "KneeRight")
"""The Kinect joints at the ends of the right thigh, where UTD-MHAD's actions 22-27 wore the IMU."""


def check_utd_mhad_joint(imu_path: Path, joint: str) -> None:
    """Refuse to fuse a UTD-MHAD trial whose IMU was worn on the right thigh (actions 22-27, told by
    the file's ``a<action>_s<subject>_t<trial>`` name) with a joint off the thigh: the wrist would
    be given the thigh's motion. A renamed file (no such name) is not checked."""
    from limbtrack.sensors.loaders.utd_mhad import imu_placement, parse_stem

    stem = Path(imu_path).name.removesuffix("_inertial.mat")
    try:
        action = parse_stem(stem)[0]
    except ValueError:
        return
    if imu_placement(action) == "right thigh" and joint not in THIGH_JOINTS:
        raise ValueError(f"--imu {Path(imu_path).name}: UTD-MHAD action {action} was recorded with the IMU on the "
                         f"right thigh, not at {joint}; pass --joint {THIGH_JOINTS[1]} or --joint {THIGH_JOINTS[0]} "
                         "(the joints at the thigh's ends, the sensor between them)")


def utd_mhad_calibration_params() -> dict:
    """A UTD-MHAD trial's calibration: the offset searched within ±``UTD_MAX_OFFSET`` (its streams
    share start and end; ``sensors.loaders.utd_mhad``), not the default ±1 s."""
    from limbtrack.sensors.loaders.utd_mhad import UTD_MAX_OFFSET

    return {"max_offset": UTD_MAX_OFFSET}


def read_skip_pair(imu_path: Path, kinect_path: Path) -> tuple[ImuRecording, JointStream]:
    """``--format skip``: the phone IMU with its times moved onto the Kinect's time base by the
    nominal wall-clock offset, and the Kinect v2 skeleton."""
    from limbtrack.sensors import ImuRecording
    from limbtrack.sensors.loaders import load_skip_session

    session = load_skip_session(metadata_path=kinect_path, accgyro_path=imu_path)
    phone = session.imu_with_gyro_interpolated_onto_acc_times()
    imu = ImuRecording(t=phone.t - session.wall_clock_offset, acc=phone.acc, gyr=phone.gyr,
                       name=f"{phone.name}, on the Kinect's time base by the wall clocks")
    return imu, session.joints


def read_broad_pair(imu_path: Path, kinect_path: Path) -> tuple[ImuRecording, JointStream]:
    """``--format broad``: the BROAD trial's IMU and the joints of a CSV."""
    from limbtrack.sensors.file_kinds import binary_kind
    from limbtrack.sensors.imu_files import read_imu_file

    kind = binary_kind(kinect_path)
    if kind is not None:
        raise ValueError(f"--kinect {kinect_path}: is {kind}; with --format broad the joints come from a CSV "
                         "(t, [joint,] x, y, z m, [state]), since a BROAD trial holds no Kinect joints")
    return read_imu_file(imu_path, "broad"), read_joint_csv(kinect_path)


def utd_mhad_skeleton_beside(imu_path: Path) -> Path:
    """The trial's ``*_skeleton.mat`` found from its ``*_inertial.mat``."""
    from limbtrack.sensors.imu_files import utd_mhad_skeleton_path

    return utd_mhad_skeleton_path(imu_path)


def skip_metadata_beside(imu_path: Path) -> Path:
    """The skip session's ``metadata_*.mat`` beside its ``accgyro_*.mat``."""
    from limbtrack.sensors.imu_files import skip_metadata_path

    return skip_metadata_path(imu_path)


@dataclass(frozen=True)
class RecordingFormat:
    """One ``--format``: what ``--imu`` and ``--kinect`` hold and how both are read.

    read : ``(imu_path, kinect_path) -> (ImuRecording, JointStream)``, the IMU on the joints' clock
        up to a calibration offset. find_kinect : ``imu_path -> kinect_path`` when the format can
        find the joint file from the IMU file, else None (then ``--kinect`` is required).
    default_joint : the joint carrying the IMU when ``--joint`` is not given.
    profile : the sensors' noise profile (``estimators.robust_profiles``) the fusion runs with.
    check_joint : ``(imu_path, joint) -> None``, raising ``ValueError`` when the recording says the
        IMU was not worn at that joint; None: nothing to check.
    kinect_model : the ``sensors.kinect_sim.KINECT_PRESETS`` noise model of the joints where they
        carry no variance (the fused track's disagreement check).
    calibration_params : ``() -> dict``, keyword arguments the format's recordings give
        ``sensors.calibration_file.estimate_calibration`` (e.g. the offset search range); None: none.
    """

    imu: str
    kinect: str
    read: Callable[[Path, Path], tuple]
    find_kinect: Callable[[Path], Path] | None = None
    default_joint: str = "WristRight"
    profile: str = "default"
    check_joint: Callable[[Path, str], None] | None = None
    kinect_model: str = "v2"
    calibration_params: Callable[[], dict] | None = None

    def calibration_kwargs(self) -> dict:
        """``calibration_params()``, or no arguments."""
        return {} if self.calibration_params is None else dict(self.calibration_params())


RECORDING_FORMATS = {
    "csv": RecordingFormat("an IMU CSV (t, ax, ay, az, gx, gy, gz)", "a joint CSV (t, [joint,] x, y, z, [state])",
                           read_csv_pair),
    "utd-mhad": RecordingFormat("a UTD-MHAD *_inertial.mat", "its *_skeleton.mat (found beside it or in ../Skeleton)",
                                read_utd_mhad_pair, find_kinect=utd_mhad_skeleton_beside, profile="utd-mhad",
                                check_joint=check_utd_mhad_joint, kinect_model="v1",
                                calibration_params=utd_mhad_calibration_params),
    "skip": RecordingFormat("the skip session's accgyro_*.mat", "its metadata_*.mat (found beside it)",
                            read_skip_pair, find_kinect=skip_metadata_beside, default_joint="SpineBase"),
    "broad": RecordingFormat("a BROAD trial .mat", "a joint CSV of the same session (BROAD holds no Kinect)",
                             read_broad_pair, profile="broad"),
}
"""The ``--format`` values and their readers."""

FORMATS = tuple(RECORDING_FORMATS)


def add_recording_arguments(parser) -> None:
    """``--imu``, ``--kinect``, ``--format`` and ``--joint``."""
    parser.add_argument("--imu", required=True, type=Path, metavar="IMU", help="IMU recording, body frame")
    parser.add_argument("--kinect", default=None, type=Path, metavar="JOINTS",
                        help="Kinect joints, camera frame (utd-mhad, skip: found beside --imu when not given)")
    parser.add_argument("--format", default="csv", choices=FORMATS,
                        help="where the streams come from (default csv: two CSVs; utd-mhad: the trial's "
                             "inertial and skeleton .mat; skip: the skip session's accgyro and metadata .mat; "
                             "broad: a BROAD trial's IMU .mat with the joints from a CSV)")
    parser.add_argument("--joint", default=None, metavar="NAME",
                        help="joint carrying the IMU (default WristRight, SpineBase for skip, or the only joint in the file)")


def pick_joint(stream, joint: str | None, default: str = "WristRight") -> str:
    """The joint carrying the IMU: the one named, else ``default``, else the file's only joint."""
    if joint is not None:
        if joint not in stream.joints:
            raise ValueError(f"--joint: {joint!r} is not in the Kinect file; it holds {', '.join(stream.joints)}")
        return joint
    if default in stream.joints:
        return default
    if len(stream.joints) == 1:
        return stream.joints[0]
    raise ValueError(f"--joint: the file holds joints {', '.join(stream.joints)}; say which one carries the IMU")


def given_paths(imu_path: Path, kinect_path: Path | None) -> list[Path]:
    """The input files named on the command line (for the output check: never written)."""
    return [p for p in (imu_path, kinect_path) if p is not None]


def kinect_file(imu_path: Path, kinect_path: Path | None, fmt: str) -> Path:
    """``kinect_path``, or the joint file the format finds from ``imu_path``; refused when neither."""
    spec = RECORDING_FORMATS[fmt]
    if kinect_path is not None:
        return Path(kinect_path)
    if spec.find_kinect is None:
        raise ValueError(f"--kinect: missing; --format {fmt} reads the IMU from {spec.imu} and the joints from "
                         f"{spec.kinect}: give it with --kinect JOINTS")
    return spec.find_kinect(Path(imu_path))


def check_imu_kind(imu_path: Path, fmt: str) -> None:
    """Refuse an ``--imu`` file whose content contradicts ``--format``: a text table for a MATLAB
    format or the reverse, an image, or a shipped file that holds no IMU (``sensors.imu_files``)."""
    from limbtrack.sensors.imu_files import detect_imu_format

    try:
        found = detect_imu_format(imu_path)
    except ValueError as err:
        raise ValueError(f"--imu {err}") from None
    if (found == "csv") != (fmt == "csv"):
        what = "a text table (CSV)" if found == "csv" else "a MATLAB .mat file"
        raise ValueError(f"--imu {imu_path}: is {what}, not {RECORDING_FORMATS[fmt].imu}; use --format {found}")


def read_recordings(imu_path: Path, kinect_path: Path | None, fmt: str, joint: str | None):
    """(ImuRecording, JointStream, joint name) from the two files in format ``fmt``
    (``RECORDING_FORMATS``); ``kinect_path`` None: found from ``imu_path`` where the format can."""
    if fmt not in RECORDING_FORMATS:
        raise ValueError(f"--format: expected one of {', '.join(FORMATS)}, got {fmt!r}")
    require_file(imu_path, "--imu")
    check_imu_kind(Path(imu_path), fmt)
    kinect_path = kinect_file(imu_path, kinect_path, fmt)
    require_file(kinect_path, "--kinect")
    spec = RECORDING_FORMATS[fmt]
    imu, joints = spec.read(Path(imu_path), kinect_path)
    picked = pick_joint(joints, joint, spec.default_joint)
    if spec.check_joint is not None:
        spec.check_joint(Path(imu_path), picked)
    return imu, joints, picked


def require_file(path: Path, option: str) -> None:
    """Refuse a missing file (or a folder) given as ``option``."""
    if not Path(path).is_file():
        raise FileNotFoundError(f"{option} {path}: no such file" + (" (it is a folder)" if Path(path).is_dir() else ""))

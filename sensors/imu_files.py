"""One IMU recording from a file in any shipped format, the format told by the file's content.

``read_imu_file(path, fmt="auto")`` reads

- ``csv``: the project's IMU CSV (t, ax, ay, az m/s², gx, gy, gz rad/s; ``sensors.csv_io``);
- ``broad``: a BROAD trial ``.mat`` (its IMU part; ``sensors.loaders.load_broad``);
- ``utd-mhad``: a UTD-MHAD ``*_inertial.mat`` (its ``*_skeleton.mat`` is looked up beside it or
  in the sibling ``Skeleton`` folder: the loader reads both files of a trial);
- ``skip``: the phone recording ``accgyro_*.mat`` of the Kinect+phone skip session (its
  ``metadata_*.mat`` beside it), acceleration and gyro linearly interpolated onto a uniform grid
  at the acceleration's median rate (50 Hz) over the gyro's span (``skip_uniform_imu``): the phone
  delivers stretches at 50 Hz and at 12.6 Hz, and the IMU integrators refuse a recording with
  gaps. Over the slow stretches the grid carries no content above about 6 Hz.

``auto`` tells text from MATLAB by the first bytes (``sensors.file_kinds``) and the MATLAB kinds
apart by their names (``*_inertial.mat``, ``accgyro_*.mat``, else BROAD). A format given that the
content contradicts (a .mat file as ``csv``, a CSV as ``broad``, an image as anything) is refused
naming what the file is and the format to use.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from limbtrack.preprocessing.time_offset import resample_on_grid

from .csv_io import read_csv
from .file_kinds import binary_kind, is_mat_file
from .loaders import load_broad, load_skip_session, load_utd_mhad
from .model import ImuRecording

IMU_FORMATS = ("auto", "csv", "broad", "utd-mhad", "skip")
"""Values of ``fmt`` (``--format`` on the command line)."""


NOT_IMU_FILES = (  # (name test, what the file is, where its IMU is)
    (lambda n: n.endswith("_skeleton.mat"), "a UTD-MHAD skeleton (Kinect joints)", "the *_inertial.mat of the trial"),
    (lambda n: n.endswith("_depth.mat"), "a UTD-MHAD depth clip", "the *_inertial.mat of the trial"),
    (lambda n: n.startswith("metadata_"), "the skip session's Kinect metadata", "the accgyro_*.mat beside it"),
)


def mat_format(path: Path) -> str:
    """The IMU format of a MATLAB file by its name: utd-mhad, skip or broad; ``ValueError`` for
    the non-IMU files of the shipped datasets (skeletons, depth clips, Kinect metadata)."""
    for is_it, what, imu in NOT_IMU_FILES:
        if is_it(path.name):
            raise ValueError(f"{path}: is {what}, not an IMU recording; its IMU is {imu}")
    if path.name.endswith("_inertial.mat"):
        return "utd-mhad"
    if path.name.startswith("accgyro_"):
        return "skip"
    return "broad"


def detect_imu_format(path: str | Path) -> str:
    """csv, broad, utd-mhad or skip for the file at ``path``; ``ValueError`` for an image or other binary."""
    path = Path(path)
    kind = binary_kind(path)
    if kind is None:
        return "csv"
    if is_mat_file(kind):
        return mat_format(path)
    raise ValueError(f"{path}: is {kind}, not an IMU recording (a CSV table or a BROAD, UTD-MHAD or skip .mat)")


def utd_mhad_skeleton_path(inertial: Path) -> Path:
    """The ``*_skeleton.mat`` of the same trial as ``inertial`` (beside it or in ../Skeleton)."""
    if not inertial.name.endswith("_inertial.mat"):
        raise ValueError(f"{inertial}: a UTD-MHAD inertial file is named aA_sS_tT_inertial.mat")
    name = inertial.name.removesuffix("_inertial.mat") + "_skeleton.mat"
    for candidate in (inertial.with_name(name), inertial.parent.parent / "Skeleton" / name):
        if candidate.is_file():
            return candidate
    raise FileNotFoundError(
        f"{inertial}: its skeleton file {name} is neither beside it nor in {inertial.parent.parent / 'Skeleton'}; "
        "the UTD-MHAD loader reads both files of a trial"
    )


def skip_metadata_path(accgyro: Path) -> Path:
    """The ``metadata_*.mat`` beside the skip session's ``accgyro_*.mat``."""
    name = "metadata_" + accgyro.name.removeprefix("accgyro_")
    candidate = accgyro.with_name(name)
    if not candidate.is_file():
        raise FileNotFoundError(f"{accgyro}: its Kinect metadata file {name} is not beside it; "
                                "the skip-session loader reads both files")
    return candidate


def skip_uniform_imu(session) -> ImuRecording:
    """The skip session's phone IMU (``SkipSession``) on a uniform grid at the acceleration's
    median rate: acc (m/s²) and gyro (rad/s) linearly interpolated; t s from ``phone_start``."""
    phone = session.imu_with_gyro_interpolated_onto_acc_times()
    dt = 1.0 / round(session.acc.fs)
    grid = resample_on_grid(phone.t, np.hstack([phone.acc, phone.gyr]), dt)
    return ImuRecording(t=grid.t, acc=grid.values[:, :3], gyr=grid.values[:, 3:], fs=1.0 / dt,
                        name=f"skip phone, uniform {1.0 / dt:g} Hz (interpolated)")


def read_imu_file(path: str | Path, fmt: str = "auto") -> ImuRecording:
    """The IMU recording in ``path`` of format ``fmt`` (one of ``IMU_FORMATS``); see the module doc."""
    path = Path(path)
    if fmt not in IMU_FORMATS:
        raise ValueError(f"format: must be one of {', '.join(IMU_FORMATS)}, got {fmt!r}")
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file" + (" (it is a folder)" if path.is_dir() else ""))
    found = detect_imu_format(path)
    if fmt == "auto":
        fmt = found
    elif (fmt == "csv") != (found == "csv"):
        said = "a text table (CSV)" if found == "csv" else "a MATLAB .mat file"
        raise ValueError(f"{path}: is {said}, not {fmt} data; use --format {found} (or --format auto)")
    if fmt == "csv":
        recording = read_csv(path)
        if not isinstance(recording, ImuRecording):
            raise ValueError(f"{path}: not an IMU table (needs columns t, ax, ay, az, gx, gy, gz; "
                             f"this one reads as a {type(recording).__name__})")
        return recording
    if fmt == "broad":
        return load_broad(path)[0]
    if fmt == "utd-mhad":
        return load_utd_mhad(path, utd_mhad_skeleton_path(path))[0]
    return skip_uniform_imu(load_skip_session(metadata_path=skip_metadata_path(path), accgyro_path=path))


__all__ = ["IMU_FORMATS", "detect_imu_format", "read_imu_file", "skip_uniform_imu", "utd_mhad_skeleton_path",
           "skip_metadata_path"]

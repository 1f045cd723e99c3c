"""``limbtrack imu-track``: an IMU recording in, its earth-frame trajectory (t, x, y, z in m) out.

Formats of ``IN``:

- ``csv``: the project's IMU CSV (t, ax, ay, az in m/s², gx, gy, gz in rad/s);
- ``broad``: a BROAD trial ``.mat`` (its IMU part; the optical truth is not used);
- ``utd-mhad``: a UTD-MHAD ``*_inertial.mat``; the matching ``*_skeleton.mat`` is looked up by
  stem beside it or in the sibling ``Skeleton`` folder (the loader reads both files of a trial).

The trajectory is in the earth frame (z up, heading of the first rest), origin at the first
sample (``sensors.imu_tracking.imu_trajectory``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from limbtrack.sensors import ImuRecording, load_broad, load_utd_mhad, read_csv, write_csv
from limbtrack.sensors.imu_tracking import METHODS, imu_trajectory
from limbtrack.sensors.model import Trajectory

FORMATS = ("csv", "broad", "utd-mhad")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``imu-track`` parser."""
    parser = subparsers.add_parser(
        "imu-track",
        help="integrate an IMU recording into a trajectory (CSV t,x,y,z in m)",
        description=__doc__.split("\n\n")[0],
    )
    parser.add_argument("input", type=Path, metavar="IN", help="IMU recording file")
    parser.add_argument("--format", required=True, choices=FORMATS, help="format of IN")
    parser.add_argument("--method", default="zupt", choices=METHODS,
                        help="paper (eq. 3-15), zupt (zero-velocity updates) or naive (default zupt)")
    parser.add_argument("--out", required=True, type=Path, metavar="OUT.csv", help="output trajectory CSV")
    parser.add_argument("--allow-saturated", action="store_true",
                        help="integrate saturated samples instead of stopping with an error")
    parser.set_defaults(func=run)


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


def read_recording(path: Path, fmt: str) -> ImuRecording:
    """The IMU recording in ``path`` of format ``fmt`` (one of ``FORMATS``)."""
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    if fmt == "csv":
        recording = read_csv(path)
        if not isinstance(recording, ImuRecording):
            raise ValueError(f"{path}: not an IMU table (needs columns t, ax, ay, az, gx, gy, gz)")
        return recording
    if fmt == "broad":
        return load_broad(path)[0]
    if fmt == "utd-mhad":
        return load_utd_mhad(path, utd_mhad_skeleton_path(path))[0]
    raise ValueError(f"--format: must be one of {FORMATS}, got {fmt!r}")


def run(args: argparse.Namespace) -> int:
    recording = read_recording(args.input, args.format)
    track = imu_trajectory(recording, args.method, allow_saturated=args.allow_saturated)
    write_csv(Trajectory(t=track.t, pos=track.pos, name=track.name), args.out)
    print(f"{args.out}: {len(track)} samples, method {args.method}, "
          f"final displacement {1000 * float(((track.pos[-1] ** 2).sum()) ** 0.5):.1f} mm")
    return 0

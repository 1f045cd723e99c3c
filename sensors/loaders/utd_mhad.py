"""UTD-MHAD: wrist inertial sensor (InvenSense MPU-9150) and Kinect v1 skeleton.

Files (``datasets/utd-mhad/SOURCE.md``): ``aA_sS_tT_inertial.mat`` holds ``d_iner`` (N, 6), acc
x, y, z in g then gyro x, y, z in deg/s, at a nominal 50 Hz; ``aA_sS_tT_skeleton.mat`` holds
``d_skel`` (20, 3, F), 20 Kinect v1 joints x (x, y, z) in metres in the camera frame.

Timing: the skeleton frame count does not fit a 30 Hz Kinect (N / F is 2.4-4.5, not 1.67), and
both streams cover the same interval. The IMU sample ``i`` is at ``t_i = i / 50`` s; with
``T = (N - 1) / 50`` s the span of the IMU timestamps (``ImuRecording.duration``), the skeleton
frame ``k`` is at ``t_k = k T / F`` s (linear time normalisation over the trial).

Saturation: the values are raw int16 counts over 4096 LSB/g (±8 g) and 32.75 LSB/(deg/s)
(±1000 deg/s); a sample with any axis at the int16 limit (|count| >= 32767) is flagged.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..datasets import dataset_path
from ..model import ImuRecording, JointStream
from ..validation import STANDARD_GRAVITY
from ._files import existing_file, mat_variable, numeric_array, read_mat

UTD_MHAD_FS = 50.0
"""Hz, nominal rate of the UTD-MHAD inertial sensor."""

ACC_LSB_PER_G = 4096.0
"""MPU-9150 accelerometer sensitivity at the ±8 g range (the raw counts behind ``d_iner``)."""

GYR_LSB_PER_DPS = 32.75
"""Gyroscope counts per deg/s in ``d_iner`` (±1000 deg/s range; 32768 counts = 1000.55 deg/s)."""

FULL_SCALE_COUNTS = 32767.0
"""int16 limit; a count with ``|count| >= FULL_SCALE_COUNTS`` is at the clip."""

UTD_MHAD_ACTIONS = {
    1: "swipe left", 2: "swipe right", 3: "wave", 4: "clap", 5: "throw", 6: "arm cross",
    7: "basketball shoot", 8: "draw X", 9: "draw circle CW", 10: "draw circle CCW",
    11: "draw triangle", 12: "bowling", 13: "boxing", 14: "baseball swing", 15: "tennis swing",
    16: "arm curl", 17: "tennis serve", 18: "push", 19: "knock", 20: "catch",
    21: "pickup and throw", 22: "jog", 23: "walk", 24: "sit to stand", 25: "stand to sit",
    26: "lunge", 27: "squat",
}
"""Action number -> name (UTD-MHAD numbering)."""

UTD_MAX_OFFSET = 0.2
"""s, the IMU-to-Kinect offset search on a UTD-MHAD trial, ±0.2 s about the shared start: the
streams share start and end, but the Kinect v1 skeleton lags its capture by tens of ms and the
trials' offsets found by the windowed fit spread over about ±0.1 s."""

WRIST_ACTIONS = range(1, 22)
"""Actions recorded with the IMU on the right wrist; for 22-27 it is on the right thigh."""

_STEM = re.compile(r"^a(\d+)_s(\d+)_t(\d+)$")


@dataclass(frozen=True)
class UtdMhadPaths:
    """The files of one trial (they need not all exist)."""

    inertial: Path
    skeleton: Path
    depth: Path


def parse_stem(stem: str) -> tuple[int, int, int]:
    """``"a9_s1_t1"`` -> (action 9, subject 1, trial 1)."""
    match = _STEM.match(stem)
    if not match:
        raise ValueError(f"trial {stem!r}: expected a UTD-MHAD stem like 'a9_s1_t1' (action, subject, trial)")
    action, subject, trial = (int(g) for g in match.groups())
    if action not in UTD_MHAD_ACTIONS:
        raise ValueError(f"trial {stem!r}: action {action} is not a UTD-MHAD action (1-27)")
    return action, subject, trial


def imu_placement(action: int) -> str:
    """Where the IMU was worn for ``action``: ``"right wrist"`` (1-21) or ``"right thigh"`` (22-27)."""
    if action not in UTD_MHAD_ACTIONS:
        raise ValueError(f"action {action}: not a UTD-MHAD action (1-27)")
    return "right wrist" if action in WRIST_ACTIONS else "right thigh"


def utd_mhad_paths(stem: str, root: str | Path | None = None) -> UtdMhadPaths:
    """Inertial, skeleton and depth paths of trial ``stem`` under ``root`` (default: the shipped
    ``datasets/utd-mhad``)."""
    parse_stem(stem)
    root = dataset_path("utd-mhad") if root is None else Path(root)
    return UtdMhadPaths(
        inertial=root / "Inertial" / f"{stem}_inertial.mat",
        skeleton=root / "Skeleton" / f"{stem}_skeleton.mat",
        depth=root / "Depth" / f"{stem}_depth.mat",
    )


def shipped_utd_mhad_trials(root: str | Path | None = None) -> list[str]:
    """Stems of the trials with both an inertial and a skeleton file, sorted by (action, subject, trial)."""
    root = dataset_path("utd-mhad") if root is None else Path(root)
    stems = [p.name[: -len("_inertial.mat")] for p in (root / "Inertial").glob("a*_s*_t*_inertial.mat")]
    have = [s for s in stems if _STEM.match(s) and (root / "Skeleton" / f"{s}_skeleton.mat").is_file()]
    return sorted(have, key=parse_stem)


def kinect_v1_joint_name(raw: str) -> str:
    """A joint-order-file name in Kinect SDK style: ``right_wrist`` -> ``WristRight``,
    ``shoulder_center`` -> ``ShoulderCenter``, ``head`` -> ``Head`` (the Kinect v2 names of the
    same joints, so code that asks for ``"WristRight"`` works with either sensor)."""
    words = [w for w in raw.strip().lower().split("_") if w]
    if not words:
        raise ValueError(f"joint name {raw!r}: empty")
    if words[0] in ("left", "right") and len(words) > 1:
        words = words[1:] + words[:1]
    return "".join(w.capitalize() for w in words)


def read_joint_order(path: str | Path) -> tuple[str, ...]:
    """The 20 joint names, in row order of ``d_skel``, from ``Skeleton_joint_order.txt``.

    The file numbers the joints ``1. head;`` ... ``20. right_foot;``; names are converted with
    ``kinect_v1_joint_name``.
    """
    path = existing_file(path, "UTD-MHAD Skeleton_joint_order.txt")
    entries = re.findall(r"^\s*(\d+)\.\s*([A-Za-z_]+)\s*;", path.read_text(encoding="utf-8", errors="replace"), re.M)
    numbers = [int(n) for n, _ in entries]
    if numbers != list(range(1, len(numbers) + 1)) or len(numbers) != 20:
        raise ValueError(
            f"{path}: expected 20 numbered joints '1. head;' ... '20. right_foot;', found numbers {numbers}"
        )
    return tuple(kinect_v1_joint_name(name) for _, name in entries)


def skeleton_times(n_imu: int, n_frames: int, fs: float = UTD_MHAD_FS) -> np.ndarray:
    """Skeleton frame times (F,) s: ``t_k = k T / F`` with ``T = (n_imu - 1) / fs`` the span of the
    IMU timestamps ``t_i = i / fs``."""
    if n_imu < 2 or n_frames < 1:
        raise ValueError(f"skeleton_times: need at least two IMU samples and one frame, got {n_imu} and {n_frames}")
    return np.arange(n_frames) * ((n_imu - 1) / fs) / n_frames


def saturation_mask(
    acc_g: np.ndarray,
    gyr_dps: np.ndarray,
    acc_lsb_per_g: float = ACC_LSB_PER_G,
    gyr_lsb_per_dps: float = GYR_LSB_PER_DPS,
    full_scale_counts: float = FULL_SCALE_COUNTS,
) -> np.ndarray:
    """(N,) bool: samples where any acc (N, 3, g) or gyro (N, 3, deg/s) axis sits at the clip.

    A value is clipped when its raw count ``|value| * lsb`` reaches ``full_scale_counts`` (half an
    LSB of slack absorbs the rounding of the stored values).
    """
    at_clip = full_scale_counts - 0.5
    acc_clip = np.abs(np.asarray(acc_g, dtype=float)) * acc_lsb_per_g >= at_clip
    gyr_clip = np.abs(np.asarray(gyr_dps, dtype=float)) * gyr_lsb_per_dps >= at_clip
    return acc_clip.any(axis=1) | gyr_clip.any(axis=1)


def _read_inertial(path: str | Path) -> np.ndarray:
    what = "UTD-MHAD inertial .mat (variable d_iner, N x 6)"
    contents = read_mat(path, what)
    return numeric_array(mat_variable(contents, "d_iner", path, what), "d_iner", path, 2, (6,)).astype(float)


def _read_skeleton(path: str | Path) -> np.ndarray:
    what = "UTD-MHAD skeleton .mat (variable d_skel, 20 x 3 x F)"
    contents = read_mat(path, what)
    skel = numeric_array(mat_variable(contents, "d_skel", path, what), "d_skel", path, 3)
    if skel.shape[:2] != (20, 3):
        raise ValueError(f"{path}: variable 'd_skel' has shape {skel.shape}; expected (20, 3, F)")
    return np.transpose(skel.astype(float), (2, 0, 1))


def load_utd_mhad(
    inertial_path: str | Path,
    skeleton_path: str | Path,
    joint_order_path: str | Path | None = None,
) -> tuple[ImuRecording, JointStream]:
    """Load one UTD-MHAD trial as an IMU recording and a Kinect v1 joint stream.

    Parameters
    ----------
    inertial_path : ``*_inertial.mat`` (``d_iner`` (N, 6): acc g, gyro deg/s).
    skeleton_path : ``*_skeleton.mat`` (``d_skel`` (20, 3, F), m).
    joint_order_path : ``Skeleton_joint_order.txt``; default: the one beside the skeleton file,
        else the shipped one.

    A very short trial (N < 2 samples) raises ``ValueError``; a pair whose aA_sS_tT stems differ too.

    Returns
    -------
    imu : ``ImuRecording``, ``t = i / 50`` s (N,), acc (N, 3) m/s² (g x 9.80665), gyr (N, 3) rad/s,
        ``fs = 50``, ``saturated`` (N,) at the ±8 g / ±1000 deg/s clip.
    joints : ``JointStream``, ``t_k = k T / F`` s with ``T = (N - 1) / 50`` = ``imu.duration`` (F,),
        positions (F, 20, 3) m in the camera frame, joint names from the joint-order file
        (``WristRight`` is column 10).
        The release stores no tracking states, so every joint is marked tracked.
    """
    name = Path(inertial_path).name.removesuffix("_inertial.mat")
    other = Path(skeleton_path).name.removesuffix("_skeleton.mat")
    if _STEM.match(name) and _STEM.match(other) and name != other:
        raise ValueError(
            f"{inertial_path} and {skeleton_path} are from different trials ({name} vs {other}); "
            "pass the inertial and skeleton files of the same aA_sS_tT trial"
        )
    raw = _read_inertial(inertial_path)
    skel = _read_skeleton(skeleton_path)
    if joint_order_path is None:
        beside = Path(skeleton_path).with_name("Skeleton_joint_order.txt")
        joint_order_path = beside if beside.is_file() else dataset_path("utd-mhad", "Skeleton", "Skeleton_joint_order.txt")
    joints = read_joint_order(joint_order_path)
    n = raw.shape[0]
    imu = ImuRecording(
        t=np.arange(n) / UTD_MHAD_FS,
        acc=raw[:, :3] * STANDARD_GRAVITY,
        gyr=np.deg2rad(raw[:, 3:]),
        fs=UTD_MHAD_FS,
        saturated=saturation_mask(raw[:, :3], raw[:, 3:]),
        name=name,
    )
    stream = JointStream(t=skeleton_times(n, skel.shape[0]), positions=skel, joints=joints, name=name)
    return imu, stream


def load_utd_mhad_trial(stem: str, root: str | Path | None = None) -> tuple[ImuRecording, JointStream]:
    """``load_utd_mhad`` for trial ``stem`` (e.g. ``"a9_s1_t1"``) under ``root`` (default: shipped data)."""
    paths = utd_mhad_paths(stem, root)
    if not paths.inertial.is_file():
        known = shipped_utd_mhad_trials(paths.inertial.parent.parent)
        raise FileNotFoundError(
            f"{paths.inertial}: no such file; trials available there: {', '.join(known) or 'none'}"
        )
    return load_utd_mhad(paths.inertial, paths.skeleton)


__all__ = [
    "UTD_MHAD_FS",
    "UTD_MHAD_ACTIONS",
    "UTD_MAX_OFFSET",
    "WRIST_ACTIONS",
    "UtdMhadPaths",
    "parse_stem",
    "imu_placement",
    "utd_mhad_paths",
    "shipped_utd_mhad_trials",
    "kinect_v1_joint_name",
    "read_joint_order",
    "skeleton_times",
    "saturation_mask",
    "load_utd_mhad",
    "load_utd_mhad_trial",
]

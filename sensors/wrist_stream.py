"""Fusion-ready wrist streams: the IMU in the camera frame on the Kinect's clock, and the Kinect
joint with its variance and tracking state.

``wrist_stream(imu, joints, calibrate="auto"|"none")`` is the one adapter; the loaders below
feed it from UTD-MHAD, the skip session, CSV files and the simulators.

- ``calibrate="auto"``: ``sensors.calibration.calibrate_imu_to_kinect`` finds the offset and
  the rotation (its rotation error bound checked against ``FUSION_MAX_ROTATION_ERROR_DEG``,
  5 deg, unless ``max_rotation_error_deg`` is given); an unreliable calibration raises
  ``ValueError`` with its reasons unless ``allow_unreliable=True`` (then it is returned and
  flagged in ``calibration.problems``).
- ``calibrate="none"``: nothing is estimated. The offset is ``offset`` (default 0 s: the streams
  already share a clock) and the rotation ``rotation`` (default: the default camera pose's
  ``R_cam←earth``, a level camera facing the subject, ``sensors.kinect_sim.default_camera_pose``).

The joint keeps the stream's own variance where it has one; otherwise (UTD-MHAD, the skip
session, CSV) the variance comes from the Kinect noise model (``KinectSpec.noise_std`` at the
joint's depth, inferred joints scaled by ``inferred_noise_factor``), as the lift does.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .calibration import FUSION_MAX_ROTATION_ERROR_DEG, ImuKinectCalibration, calibrate_imu_to_kinect
from .csv_io import read_csv
from .joint_lifting import kinect_noise_variance
from .kinect_sim import KINECT_PRESETS, KinectSpec, default_camera_pose, simulate_kinect
from .imu_sim import simulate_imu
from .model import NOT_TRACKED, ImuRecording, JointStream, Motion
from .orientation import EarthFrameImu, earth_frame_imu

CALIBRATE_MODES = ("auto", "none")


@dataclass(frozen=True, eq=False)
class WristStream:
    """Both sensors of one wrist on the Kinect's clock, in the camera frame.

    t_imu : (N,) s, IMU sample times on the Kinect's clock (``t_imu_raw + offset``).
    acc : (N, 3) m/s², the IMU's linear acceleration (gravity removed) in the camera frame.
    quat : (N, 4) [w, x, y, z] the IMU's orientation, sensor to *IMU earth* frame.
    rest : (N,) bool zero-velocity mask of the IMU.
    rotation : (3, 3) ``R_cam←earth`` used. offset : s added to the IMU's timestamps.
    joint : one-joint ``JointStream`` (camera frame, Kinect clock) with ``variance`` and ``state``.
    calibration : the ``ImuKinectCalibration`` for ``"auto"``, None for ``"none"``.
    source : label.
    """

    t_imu: np.ndarray
    acc: np.ndarray
    quat: np.ndarray
    rest: np.ndarray
    rotation: np.ndarray
    offset: float
    joint: JointStream
    calibration: ImuKinectCalibration | None
    source: str = ""


def kinect_variance(joints: JointStream, spec: KinectSpec) -> np.ndarray:
    """(M, J) m² isotropic variance of every joint from the Kinect noise model at its depth;
    NaN where not tracked."""
    z = np.abs(np.nan_to_num(np.asarray(joints.positions[..., 2], dtype=float), nan=1.0))
    return np.where(joints.state == NOT_TRACKED, np.nan, kinect_noise_variance(z, joints.state, spec))


def wrist_stream(
    imu: ImuRecording | EarthFrameImu,
    joints: JointStream,
    joint: str = "WristRight",
    calibrate: str = "auto",
    offset: float | None = None,
    rotation: np.ndarray | None = None,
    spec: KinectSpec | str = "v2",
    allow_unreliable: bool = False,
    source: str = "",
    **calibration_params: float,
) -> WristStream:
    """Put an IMU and a Kinect joint on one clock and in one frame.

    imu : body-frame readings (turned into the earth frame with ``earth_frame_imu``, with its
        accelerometer-bias response for ``"auto"``) or an ``EarthFrameImu``. joints : the Kinect stream. joint : the joint wearing the IMU.
    calibrate : ``"auto"`` or ``"none"`` (module docstring). offset, rotation : used by
        ``"none"``; with ``"auto"`` an ``offset`` is the nominal offset the search is centred on.
    spec : Kinect noise model for joints without a variance (``"v1"``, ``"v2"`` or a spec).
    allow_unreliable : return a flagged calibration instead of raising.
    **calibration_params : passed to ``calibrate_imu_to_kinect`` (``max_offset``, ``cutoff``...).
    """
    if calibrate not in CALIBRATE_MODES:
        raise ValueError(f"calibrate: must be one of {CALIBRATE_MODES}, got {calibrate!r}")
    spec = KINECT_PRESETS[spec] if isinstance(spec, str) else spec
    # the accelerometer-bias response lets the calibration fit the bias with the rotation
    earth = imu if isinstance(imu, EarthFrameImu) else earth_frame_imu(imu, bias_response=calibrate == "auto")
    one = joints.joint(joint) if joint in joints.joints else None
    if one is None:
        raise ValueError(f"joint {joint!r} not in the Kinect stream; it has {', '.join(joints.joints)}")
    if one.variance is None:
        one = replace(one, variance=kinect_variance(one, spec))
    cal = None
    if calibrate == "auto":
        if rotation is not None:
            raise ValueError("rotation: only used with calibrate='none' ('auto' estimates it)")
        # the fusion tolerates a wider rotation error than the calibration's own 2 deg target
        calibration_params.setdefault("max_rotation_error_deg", FUSION_MAX_ROTATION_ERROR_DEG)
        cal = calibrate_imu_to_kinect(earth, joints, joint=joint, initial_offset=0.0 if offset is None else offset,
                                      **calibration_params)
        if not allow_unreliable:
            cal.require_reliable()
        offset_used, rot = cal.offset, cal.rotation
    else:
        if calibration_params:
            raise ValueError(f"calibrate='none' takes no calibration parameters, got {sorted(calibration_params)}")
        offset_used = 0.0 if offset is None else float(offset)
        rot = default_camera_pose().rotation if rotation is None else np.asarray(rotation, dtype=float)
        if rot.shape != (3, 3) or not np.allclose(rot @ rot.T, np.eye(3), atol=1e-6) or np.linalg.det(rot) < 0:
            raise ValueError("rotation: expected a (3, 3) proper rotation matrix R_cam_from_earth")
        t_k = joints.t
        if earth.t[-1] + offset_used < t_k[0] or earth.t[0] + offset_used > t_k[-1]:
            raise ValueError(
                f"the IMU ([{earth.t[0]:.2f}, {earth.t[-1]:.2f}] s + offset {offset_used:g} s) and the Kinect "
                f"([{t_k[0]:.2f}, {t_k[-1]:.2f}] s) do not overlap in time; give the offset between their clocks "
                "or use calibrate='auto'"
            )
    acc = np.asarray(earth.lin_acc, dtype=float) @ np.asarray(rot).T
    return WristStream(t_imu=np.asarray(earth.t, dtype=float) + offset_used, acc=acc, quat=np.asarray(earth.quat),
                       rest=np.asarray(earth.rest, dtype=bool), rotation=np.asarray(rot), offset=float(offset_used),
                       joint=one, calibration=cal, source=source)


def wrist_stream_from_utd_mhad(stem: str, root: str | Path | None = None, **params) -> WristStream:
    """UTD-MHAD trial ``stem`` (wrist actions 1-21), Kinect v1 noise model. ``params`` go to ``wrist_stream``
    (the 2-4 s trials need ``cutoff=2.0`` or so; calibrations of so short trials are usually flagged)."""
    from .loaders.utd_mhad import WRIST_ACTIONS, load_utd_mhad_trial, parse_stem

    if parse_stem(stem)[0] not in WRIST_ACTIONS:
        raise ValueError(f"{stem}: the IMU is on the thigh in actions 22-27; pick a wrist action (1-21)")
    imu, joints = load_utd_mhad_trial(stem, root)
    params.setdefault("spec", "v1")
    return wrist_stream(imu, joints, source=f"utd-mhad {stem}", **params)


def wrist_stream_from_skip_session(**params) -> WristStream:
    """The skip session: phone IMU (on the trunk) against SpineBase, centred on the wall-clock offset."""
    from .loaders.skip_session import load_skip_session

    s = load_skip_session()
    params.setdefault("joint", "SpineBase")
    params.setdefault("offset", -s.wall_clock_offset)
    return wrist_stream(s.imu_with_gyro_interpolated_onto_acc_times(), s.joints, source="skip session", **params)


def wrist_stream_from_csv(imu_path: str | Path, kinect_path: str | Path, **params) -> WristStream:
    """IMU CSV (t, ax..gz, body frame) and joint CSV (``t[, joint], x, y, z[, state][, var]``, camera frame)."""
    imu = read_csv(imu_path)
    joints = read_csv(kinect_path)
    if not isinstance(imu, ImuRecording):
        raise ValueError(f"{imu_path}: not an IMU table (columns t, ax, ay, az, gx, gy, gz)")
    if not isinstance(joints, JointStream):
        raise ValueError(f"{kinect_path}: not a joint table (columns t[, joint], x, y, z[, state])")
    if "joint" not in params and len(joints.joints) == 1:
        params["joint"] = joints.joints[0]
    return wrist_stream(imu, joints, source=f"csv {Path(imu_path).name} + {Path(kinect_path).name}", **params)


def wrist_stream_from_simulation(motion: Motion, imu_preset: str = "bmi160", kinect_preset: str = "v2",
                                 seed: int = 0, imu_fs: float = 100.0, occlusions=(), pose=None,
                                 **params) -> WristStream:
    """Simulated IMU and Kinect of ``motion`` (``simulate_imu``, ``simulate_kinect``), then ``wrist_stream``."""
    imu, _ = simulate_imu(motion, imu_preset, fs=imu_fs, seed=seed)
    joints, _ = simulate_kinect(motion, kinect_preset, occlusions=occlusions, seed=seed + 1, pose=pose)
    params.setdefault("spec", kinect_preset)
    return wrist_stream(imu, joints, source=f"simulated {motion.name}", **params)


__all__ = [
    "CALIBRATE_MODES",
    "WristStream",
    "kinect_variance",
    "wrist_stream",
    "wrist_stream_from_utd_mhad",
    "wrist_stream_from_skip_session",
    "wrist_stream_from_csv",
    "wrist_stream_from_simulation",
]

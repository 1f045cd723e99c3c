"""Data model, loaders for real recordings, sensor simulators and sensor adapters.

The names below are imported from their modules on first access (PEP 562): importing one module
of the package (``limbtrack.sensors.orientation``, say) does not import the others (the
simulators, the loaders with scipy.io, the calibration).
"""

from __future__ import annotations

import sys
import types
from typing import TYPE_CHECKING

from limbtrack.lazy_exports import export_dir, export_loader, export_owners

if __name__ != "limbtrack.sensors":  # the folder imported as a top-level package, e.g. from the repo root
    raise ImportError("this folder is the package limbtrack.sensors: import it as 'limbtrack.sensors' "
                      f"(after 'pip install -e .'), not as '{__name__}'")


_EXPORTS = {
    "csv_io": ("read_csv", "write_csv"),
    "model": (
        "INFERRED", "NOT_TRACKED", "TRACKED", "ImuRecording", "JointStream", "Motion", "Trajectory",
        "nominal_rate",
    ),
    "validation": ("STANDARD_GRAVITY",),
    "imu_sim": ("IMU_PRESETS", "ImuSpec", "ImuTruth", "simulate_imu"),
    "kinect_sim": (
        "KINECT_PRESETS", "CameraPose", "KinectSpec", "KinectTruth", "default_camera_pose",
        "simulate_kinect",
    ),
    "camera": ("KINECT_V1_DEPTH", "KINECT_V2_DEPTH", "CameraIntrinsics", "back_project", "project"),
    "depth_sim": ("HOLE_NAMES", "DepthFrame", "render_depth_frame", "render_depth_sequence"),
    "datasets": ("DATASETS_ENV", "dataset_path", "datasets_root"),
    "loaders": (
        "KINECT_V2_JOINTS", "BroadTrial", "SkipSession", "broad_trial_path", "load_broad",
        "load_broad_trial", "load_skip_session", "load_utd_mhad", "load_utd_mhad_depth",
        "load_utd_mhad_trial", "read_depth_png", "read_nyu_depth", "read_sun_depth", "read_tum_depth",
        "shipped_utd_mhad_trials",
    ),
    "orientation": ("EarthFrameImu", "earth_frame_imu"),
    "imu_tracking": ("StreamingImuTracker", "imu_trajectory"),
    "calibration": ("ImuKinectCalibration", "calibrate_imu_to_kinect"),
    "session_calibration": ("SessionGravity", "apply_session_gravity"),
    "joint_lifting": ("LiftParams", "lift_frame", "lift_sequence"),
    "wrist_stream": ("WristStream", "wrist_stream"),
}
"""Module of this package -> the names it exports here."""

if TYPE_CHECKING:  # the same names for static readers (type checkers, the API reference's griffe)
    from .csv_io import read_csv, write_csv
    from .model import INFERRED, NOT_TRACKED, TRACKED, ImuRecording, JointStream, Motion, Trajectory, nominal_rate
    from .validation import STANDARD_GRAVITY
    from .imu_sim import IMU_PRESETS, ImuSpec, ImuTruth, simulate_imu
    from .kinect_sim import KINECT_PRESETS, CameraPose, KinectSpec, KinectTruth, default_camera_pose, simulate_kinect
    from .camera import KINECT_V1_DEPTH, KINECT_V2_DEPTH, CameraIntrinsics, back_project, project
    from .depth_sim import HOLE_NAMES, DepthFrame, render_depth_frame, render_depth_sequence
    from .datasets import DATASETS_ENV, dataset_path, datasets_root
    from .loaders import (
        KINECT_V2_JOINTS,
        BroadTrial,
        SkipSession,
        broad_trial_path,
        load_broad,
        load_broad_trial,
        load_skip_session,
        load_utd_mhad,
        load_utd_mhad_depth,
        load_utd_mhad_trial,
        read_depth_png,
        read_nyu_depth,
        read_sun_depth,
        read_tum_depth,
        shipped_utd_mhad_trials,
    )
    from .orientation import EarthFrameImu, earth_frame_imu
    from .imu_tracking import StreamingImuTracker, imu_trajectory
    from .calibration import ImuKinectCalibration, calibrate_imu_to_kinect
    from .session_calibration import SessionGravity, apply_session_gravity
    from .joint_lifting import LiftParams, lift_frame, lift_sequence
    from .wrist_stream import WristStream, wrist_stream

__all__ = [
    "ImuRecording",
    "JointStream",
    "Trajectory",
    "Motion",
    "TRACKED",
    "INFERRED",
    "NOT_TRACKED",
    "STANDARD_GRAVITY",
    "nominal_rate",
    "read_csv",
    "write_csv",
    "DATASETS_ENV",
    "dataset_path",
    "datasets_root",
    "KINECT_V2_JOINTS",
    "BroadTrial",
    "SkipSession",
    "broad_trial_path",
    "load_broad",
    "load_broad_trial",
    "load_skip_session",
    "load_utd_mhad",
    "load_utd_mhad_depth",
    "load_utd_mhad_trial",
    "read_depth_png",
    "read_nyu_depth",
    "read_sun_depth",
    "read_tum_depth",
    "shipped_utd_mhad_trials",
    "IMU_PRESETS",
    "ImuSpec",
    "ImuTruth",
    "simulate_imu",
    "KINECT_PRESETS",
    "CameraPose",
    "KinectSpec",
    "KinectTruth",
    "default_camera_pose",
    "simulate_kinect",
    "CameraIntrinsics",
    "KINECT_V1_DEPTH",
    "KINECT_V2_DEPTH",
    "project",
    "back_project",
    "DepthFrame",
    "HOLE_NAMES",
    "render_depth_frame",
    "render_depth_sequence",
    "EarthFrameImu",
    "earth_frame_imu",
    "imu_trajectory",
    "StreamingImuTracker",
    "ImuKinectCalibration",
    "calibrate_imu_to_kinect",
    "SessionGravity",
    "apply_session_gravity",
    "LiftParams",
    "lift_frame",
    "lift_sequence",
    "WristStream",
    "wrist_stream",
]


_OWNER = export_owners(_EXPORTS)
"""Exported name -> the module of this package that defines it."""


__getattr__ = export_loader(__name__, _OWNER)  # an exported name imported from its module on first access
__dir__ = export_dir(__name__, __all__)


class _Package(types.ModuleType):
    """This package's module type: the import system binds each imported submodule as an attribute
    of its package, and where a submodule shares its name with a function it exports
    (``wrist_stream``) the attribute stays the function, as the eager imports left it."""

    def __setattr__(self, name: str, value) -> None:
        if isinstance(value, types.ModuleType) and _OWNER.get(name) == name and value.__name__ == f"{__name__}.{name}":
            value = getattr(value, name)
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package

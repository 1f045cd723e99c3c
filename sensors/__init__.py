"""Data model, loaders for real recordings, sensor simulators and sensor adapters."""

if __name__ != "limbtrack.sensors":  # the folder imported as a top-level package, e.g. from the repo root
    raise ImportError("this folder is the package limbtrack.sensors: import it as 'limbtrack.sensors' "
                      f"(after 'pip install -e .'), not as '{__name__}'")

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
    "LiftParams",
    "lift_frame",
    "lift_sequence",
    "WristStream",
    "wrist_stream",
]

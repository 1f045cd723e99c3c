"""The live pipeline: raw IMU samples, skeleton or depth frames pushed in, fused track out; causal, bounded memory."""

if __name__ != "limbtrack.tracking":  # the folder imported as a top-level package, e.g. from the repo root
    raise ImportError("this folder is the package limbtrack.tracking: import it as 'limbtrack.tracking' "
                      f"(after 'pip install -e .'), not as '{__name__}'")

from .estimator_drivers import ESTIMATORS, AlignedDriver, EstimatorKind, EstimatorRegistry, KalmanDriver
from .imu_stage import AhrsParams, CausalImuStage, ImuStep
from .live_tracker import FusedSample, LiveTracker, TrackerStats
from .stream_guard import StreamCounts, StreamGuard

__all__ = ["ESTIMATORS", "AhrsParams", "AlignedDriver", "CausalImuStage", "EstimatorKind", "EstimatorRegistry",
           "FusedSample", "ImuStep", "KalmanDriver", "LiveTracker", "StreamCounts", "StreamGuard", "TrackerStats"]

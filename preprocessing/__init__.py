"""Signal and image algorithms: IMU integration and drift correction, depth repair, rate alignment."""

if __name__ != "limbtrack.preprocessing":  # the folder imported as a top-level package, e.g. from the repo root
    raise ImportError("this folder is the package limbtrack.preprocessing: import it as 'limbtrack.preprocessing' "
                      f"(after 'pip install -e .'), not as '{__name__}'")

from .rate_alignment import AlignedSample, StreamingAligner, align_rates, interpolate_between
from .zero_velocity import ZeroVelocityDetector, detect_zero_velocity
from .zupt import StreamingZupt, ZuptIntegrator, zupt_integrate
from .time_offset import TimeOffset, estimate_time_offset
from .frame_alignment import RotationFit, wahba_rotation
from .depth_metrics import HOLE_TYPE_NAMES, RepairScores, mse, repair_table, score_repair, zero_count
from .depth_repair import PAPER_INSIDE, PAPER_OUTSIDE, PixelFilterParams, repair_depth

__all__ = [
    "AlignedSample", "StreamingAligner", "align_rates", "interpolate_between",
    "ZeroVelocityDetector", "detect_zero_velocity",
    "StreamingZupt", "ZuptIntegrator", "zupt_integrate",
    "TimeOffset", "estimate_time_offset",
    "RotationFit", "wahba_rotation",
    "HOLE_TYPE_NAMES", "RepairScores", "mse", "repair_table", "score_repair", "zero_count",
    "PAPER_INSIDE", "PAPER_OUTSIDE", "PixelFilterParams", "repair_depth",
    "imu_trajectory",
]


def __getattr__(name: str):
    """``limbtrack.preprocessing.imu_trajectory``: the DESIGN.md contract name, kept as an alias.

    The function returns a ``Trajectory`` and needs the orientation adapter, so it lives in
    ``limbtrack.sensors.imu_tracking`` and the facade (``limbtrack.imu_trajectory``) is its
    home. This alias asks the facade for it on first access only: importing this package never
    imports ``sensors``, and no algorithm here depends on it.
    """
    if name == "imu_trajectory":
        import importlib

        return importlib.import_module("limbtrack").imu_trajectory
    raise AttributeError(f"module 'limbtrack.preprocessing' has no attribute {name!r}")

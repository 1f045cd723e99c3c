"""Signal and image algorithms: IMU integration and drift correction, depth repair, rate alignment.

The names below are imported from their modules on first access (PEP 562): importing one module
of the package (``limbtrack.preprocessing.zero_velocity``, say) does not import the others (scipy.signal
with the time-offset estimate, the depth repair).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from limbtrack.lazy_exports import export_dir, export_loader, export_owners

if __name__ != "limbtrack.preprocessing":  # the folder imported as a top-level package, e.g. from the repo root
    raise ImportError("this folder is the package limbtrack.preprocessing: import it as 'limbtrack.preprocessing' "
                      f"(after 'pip install -e .'), not as '{__name__}'")

_EXPORTS = {
    "rate_alignment": ("AlignedSample", "StreamingAligner", "align_rates", "interpolate_between"),
    "zero_velocity": ("ZeroVelocityDetector", "detect_zero_velocity"),
    "zupt": ("StreamingZupt", "ZuptIntegrator", "zupt_integrate"),
    "time_offset": ("TimeOffset", "estimate_time_offset"),
    "frame_alignment": ("RotationFit", "wahba_rotation"),
    "depth_metrics": ("HOLE_TYPE_NAMES", "RepairScores", "mse", "repair_table", "score_repair", "zero_count"),
    "depth_repair": ("PAPER_INSIDE", "PAPER_OUTSIDE", "PixelFilterParams", "repair_depth"),
}
"""Module of this package -> the names it exports here."""

_OWNER = export_owners(_EXPORTS)
"""Exported name -> the module of this package that defines it."""

if TYPE_CHECKING:  # the same names for static readers (type checkers, the API reference's griffe)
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
    """An exported name, imported from its module on first access and then kept as an attribute.

    ``limbtrack.preprocessing.imu_trajectory``: the DESIGN.md contract name, kept as an alias.
    The function returns a ``Trajectory`` and needs the orientation adapter, so it lives in
    ``limbtrack.sensors.imu_tracking`` and the facade (``limbtrack.imu_trajectory``) is its
    home. This alias asks the facade for it on first access only: importing this package never
    imports ``sensors``, and no algorithm here depends on it.
    """
    if name == "imu_trajectory":
        return importlib.import_module("limbtrack").imu_trajectory
    return _load(name)


_load = export_loader(__name__, _OWNER)
__dir__ = export_dir(__name__, __all__)

"""Clinical kinematic metrics of a wrist track (movements, SPARC, LDLJ, velocity peaks, joint angles): pure functions on arrays."""

if __name__ != "limbtrack.assessment":  # the folder imported as a top-level package, e.g. from the repo root
    raise ImportError("this folder is the package limbtrack.assessment: import it as 'limbtrack.assessment' "
                      f"(after 'pip install -e .'), not as '{__name__}'")

from .angle_spread import angle_spread, joint_noise_sigma  # noqa: E402
from .joint_angles import ANGLE_COLUMNS, elbow_flexion_deg, shoulder_angles_deg, skeleton_angles, trunk_axes  # noqa: E402
from .matching import match_by_overlap  # noqa: E402
from .movement_metrics import METRICS, movement_metrics  # noqa: E402
from .segmentation import DEFAULT_PARAMS, DRINKING_TASK, Movement, Segmentation, SegmentationParams, segment_movements  # noqa: E402
from .session import Assessment, assess_track, assess_windows, uniform_track  # noqa: E402
from .smoothness import ldlj, n_velocity_peaks, sparc, velocity_peaks  # noqa: E402
from .uncertainty import DEFAULT_ERROR_CORRELATION_S, gauss_markov_errors, metric_spread  # noqa: E402

__all__ = ["ANGLE_COLUMNS", "METRICS", "DEFAULT_PARAMS", "DRINKING_TASK", "DEFAULT_ERROR_CORRELATION_S", "Assessment",
           "Movement", "Segmentation", "SegmentationParams", "assess_track", "assess_windows", "uniform_track", "segment_movements",
           "movement_metrics", "match_by_overlap", "sparc", "ldlj", "velocity_peaks", "n_velocity_peaks",
           "elbow_flexion_deg", "shoulder_angles_deg", "skeleton_angles", "trunk_axes", "gauss_markov_errors",
           "metric_spread", "angle_spread", "joint_noise_sigma"]

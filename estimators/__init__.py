"""Fusion estimators: pure math on arrays, filterpy-compatible classes."""

if __name__ != "limbtrack.estimators":  # the folder imported as a top-level package, e.g. from the repo root
    raise ImportError("this folder is the package limbtrack.estimators: import it as 'limbtrack.estimators' "
                      f"(after 'pip install -e .'), not as '{__name__}'")

from .bayesian import BayesianFusion, bayesian_fusion
from .confidence import confidence_distance, confidence_distance_3d, rolling_std, RollingStd
from .confidence_fusion import ConfidenceDecision, ConfidenceFusion
from .consistency import average_nees_inside, chi2_bounds, nees, nis
from .gated_kalman import GateDecision, GatedKalman
from .kalman import KalmanBaseline
from .robust_fusion import RobustFusion
from .smoothing import rts_smooth
from .support import FailureHysteresis, distance_matrix, sensor_support, support, support_matrix

ESTIMATORS = {
    "bayesian": BayesianFusion,
    "confidence": ConfidenceFusion,
    "kalman": KalmanBaseline,
    "gated-kalman": GatedKalman,
    "robust": RobustFusion,
}
"""CLI names of the estimator classes."""

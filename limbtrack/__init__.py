"""limbtrack: track the arm in upper-limb rehabilitation by fusing a wrist-worn IMU with Kinect joints.

The one import namespace of the toolkit. Its packages live in the repository's top-level folders
and install as ``limbtrack.sensors`` (data model, loaders, simulators, adapters),
``limbtrack.preprocessing`` (signal and image algorithms), ``limbtrack.estimators`` (fusion
estimators), ``limbtrack.tracking`` (the causal live pipeline), ``limbtrack.assessment``
(clinical kinematic metrics) and ``limbtrack.evaluation`` (scenarios, harness, figures, CLI).

This module is a thin facade: ``__version__`` and the names a notebook reaches for first, each
imported on first access (PEP 562), so ``import limbtrack`` and ``limbtrack --help`` stay fast::

    import limbtrack as lt
    imu, truth = lt.load_broad(path)
    track = lt.imu_trajectory(imu, method="zupt")
"""

from __future__ import annotations

import importlib
from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("limbtrack")
except PackageNotFoundError:  # a source tree that was never installed
    __version__ = "0+unknown"

_FACADE = {
    "ImuRecording": "sensors",
    "JointStream": "sensors",
    "Trajectory": "sensors",
    "read_csv": "sensors",
    "write_csv": "sensors",
    "load_broad": "sensors",
    "load_broad_trial": "sensors",
    "load_utd_mhad": "sensors",
    "load_utd_mhad_trial": "sensors",
    "load_skip_session": "sensors",
    "imu_trajectory": "sensors",
    "calibrate_imu_to_kinect": "sensors",
    "repair_depth": "preprocessing",
    "BayesianFusion": "estimators",
    "ConfidenceFusion": "estimators",
    "KalmanBaseline": "estimators",
    "GatedKalman": "estimators",
    "compare": "evaluation",
    "make_scenario": "evaluation",
}
"""Facade name -> the limbtrack package that defines it."""

_PACKAGES = ("sensors", "preprocessing", "estimators", "tracking", "assessment", "evaluation")

__all__ = ["__version__", *_FACADE, *_PACKAGES]


def __getattr__(name: str):
    """Import a facade name (or a sub-package) from its package on first access."""
    if name in _FACADE:
        value = getattr(importlib.import_module(f".{_FACADE[name]}", __name__), name)
    elif name in _PACKAGES:
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module 'limbtrack' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)

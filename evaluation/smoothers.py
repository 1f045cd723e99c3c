"""Offline smoothers of the harness: ``<estimator>-rts`` for every Kalman-family estimator.

Fixed-interval Rauch-Tung-Striebel smoothing (``estimators.smoothing.rts_smooth``, with the
control term ``B u`` the IMU drives the filters with) over the filter's run on the IMU time grid
(``evaluation.fusion_runner.run_offline``: each Kinect frame at its capture time, a step of its own
between the IMU steps, as the live pipeline applies it). A smoother sees the whole recording, so it is offline: the harness compares it
with ``kinect-interp`` (offline), as it compares the causal filters with ``kinect-hold``.
"""

from __future__ import annotations

from typing import Any

from limbtrack.sensors import Trajectory

from .fusion_runner import FusionInputs, run_offline

SMOOTHED_ESTIMATORS = ("kalman", "gated-kalman", "robust")
"""The Kalman-family estimators that get an ``-rts`` smoother."""
SUFFIX = "-rts"
SMOOTHER_NAMES = tuple(f"{name}{SUFFIX}" for name in SMOOTHED_ESTIMATORS)
"""Harness names of the smoothers (offline)."""


def base_estimator(name: str) -> str:
    """``"robust-rts"`` -> ``"robust"``; ``ValueError`` for a name that is not a smoother."""
    if name not in SMOOTHER_NAMES:
        raise ValueError(f"smoother: expected one of {', '.join(SMOOTHER_NAMES)}, got {name!r}")
    return name.removesuffix(SUFFIX)


def smoothed_trajectory(name: str, inputs: FusionInputs, **params: Any) -> tuple[Trajectory, Any]:
    """(RTS-smoothed trajectory named ``name``, the estimator after its forward run) for smoother
    ``name`` (one of ``SMOOTHER_NAMES``) on ``inputs``; ``params`` go to the estimator."""
    traj, est = run_offline(base_estimator(name), inputs, smooth=True, **params)
    return Trajectory(t=traj.t, pos=traj.pos, cov=traj.cov, name=name), est


__all__ = ["SMOOTHED_ESTIMATORS", "SMOOTHER_NAMES", "base_estimator", "smoothed_trajectory"]

"""The spread of the skeleton columns (joint angles, trunk displacement) from the Kinect joint noise.

The model: every tracked joint coordinate carries independent white noise with a 1-sigma
``σ_j`` (m) per joint, the same on each axis (the frame-to-frame jitter of a Kinect skeleton).
Draws of the whole skeleton
with that noise added (a parametric bootstrap) are turned into angles and per-movement columns
exactly as the skeleton itself (``joint_angles.skeleton_angles``, ``joint_angles.movement_angles``);
a column's spread is its standard deviation over the draws.

``σ_j`` is given, or estimated from the skeleton itself (``joint_noise_sigma``): for white noise
of variance σ² the second difference ``x[k+1] - 2 x[k] + x[k-1]`` has variance 6 σ², and its
median absolute deviation is robust to the frames where the joint accelerates; a joint's σ is
the median over its three axes of ``1.4826 MAD / sqrt(6)``. Movement still adds to the second
differences (about ``a / fs²``, 2 mm at 2 m/s² and 30 Hz), so the estimate errs on the large side
while the arm moves fast for much of the recording.

Limits: the noise of neighbouring frames and of a joint's axes is taken as independent; the
Kinect's systematic errors (a bone-length bias, a wrist pulled toward the body) are no part of it
and are not seen by the spread; draws add noise to a skeleton that already holds one noise
realisation, so a range of motion (a max minus a min) comes out slightly larger in the draws than
in the skeleton, while its spread is that of the measurement.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from .joint_angles import ANGLE_COLUMNS, movement_angles, skeleton_angles
from .uncertainty import std_over_draws

MAD_TO_SIGMA = 1.4826
"""Scale from the median absolute deviation to the standard deviation of a normal variable."""


def joint_noise_sigma(joints: Mapping[str, np.ndarray]) -> dict[str, float]:
    """{joint: σ m} per joint of ``joints`` {name: (M, 3) m, NaN where not tracked}, estimated from
    the second differences of its finite frames (module docstring); NaN with fewer than 5 frames."""
    out = {}
    for name, p in joints.items():
        p = np.asarray(p, dtype=float)
        p = p[np.all(np.isfinite(p), axis=1)]
        if len(p) < 5:
            out[name] = float("nan")
            continue
        d2 = p[2:] - 2 * p[1:-1] + p[:-2]
        mad = np.median(np.abs(d2 - np.median(d2, axis=0)), axis=0)
        out[name] = float(np.median(MAD_TO_SIGMA * mad / np.sqrt(6.0)))
    return out


def angle_spread(skeleton_t: np.ndarray, joints: Mapping[str, np.ndarray], intervals: np.ndarray, side: str = "right",
                 joint_sigma: float | Mapping[str, float] | None = None, n_draws: int = 40, seed: int = 0) -> np.ndarray:
    """(n, len(ANGLE_COLUMNS)) standard deviation over ``n_draws`` draws of each movement's skeleton
    columns (deg; mm for the trunk), for movements ``intervals`` (n, 2) onset and offset s.

    skeleton_t : (M,) s; joints : {name: (M, 3) m}; joint_sigma : one σ in m for every joint, a
    {joint: σ m} mapping, or None to estimate it (``joint_noise_sigma``). NaN where a column is
    undefined in fewer than 2 draws.
    """
    if n_draws < 2:
        raise ValueError(f"n_draws: need at least 2 draws for a spread, got {n_draws}")
    if joint_sigma is None:
        joint_sigma = joint_noise_sigma(joints)
    sigmas = {n: float(joint_sigma[n] if isinstance(joint_sigma, Mapping) else joint_sigma) for n in joints}
    bad = [n for n, s in sigmas.items() if not (np.isnan(s) or s >= 0)]
    if bad:
        raise ValueError(f"joint_sigma: a 1-sigma in m must be >= 0 (joints {', '.join(bad)})")
    intervals = np.asarray(intervals, dtype=float).reshape(-1, 2)
    rng = np.random.default_rng(seed)
    values = np.full((n_draws, len(intervals), len(ANGLE_COLUMNS)), np.nan)
    for d in range(n_draws):
        drawn = {n: np.asarray(p, dtype=float) + np.nan_to_num(sigmas[n]) * rng.standard_normal(np.shape(p))
                 for n, p in joints.items()}
        angles = skeleton_angles(drawn, side)
        for i, (a, b) in enumerate(intervals):
            row = movement_angles(skeleton_t, angles, a, b)
            values[d, i] = [row[c] for c in ANGLE_COLUMNS]
    return std_over_draws(values)


__all__ = ["MAD_TO_SIGMA", "joint_noise_sigma", "angle_spread"]

"""Rotations of rigid segments built from elementary rotations, with exact rates.

A segment's orientation is a product of factors, each either a constant rotation matrix or an
elementary rotation about a fixed axis of the preceding frame by a ``Profile`` angle:
``R(t) = F_1(t) F_2(t) ... F_n(t)``. For such a chain the body-frame angular velocity is

    ω_b = Σ_k C_kᵀ e_k θ_k',      C_k = F_{k+1} ... F_n,

and the body-frame angular acceleration is

    α_b = Σ_k [C_kᵀ e_k θ_k'' - ω_{C_k} × (C_kᵀ e_k θ_k')],

with ω_{C_k} the body rate of the tail C_k. A point fixed in the segment at ``v`` moves with
velocity ``R (ω_b × v)`` and acceleration ``R (α_b × v + ω_b × (ω_b × v))``. Everything is in
closed form, so the scenario truth is consistent to rounding error.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence, Union

import numpy as np
from scipy.spatial.transform import Rotation

from limbtrack.preprocessing.rotations import from_rotation
from limbtrack.sensors.motion_sampling import continuous_quat

from .motion_profiles import Profile

Factor = Union[np.ndarray, tuple[Sequence[float], Profile]]
"""A chain factor: a constant (3, 3) rotation matrix, or ``(axis, angle_profile)`` (rad)."""


@dataclass(frozen=True)
class SegmentMotion:
    """Orientation of a segment over time.

    Attributes
    ----------
    rot : (N, 3, 3) rotation matrices, segment frame to earth frame.
    omega : (N, 3) rad/s, angular velocity in the segment (body) frame.
    alpha : (N, 3) rad/s², angular acceleration in the segment (body) frame.
    """

    rot: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray

    def point(self, v: Sequence[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Earth-frame offset, velocity and acceleration of the point ``v`` (3,) m fixed in
        the segment frame, relative to the segment's (stationary) origin; each (N, 3)."""
        v = np.broadcast_to(np.asarray(v, dtype=float), self.omega.shape)
        w_cross_v = np.cross(self.omega, v)
        body_acc = np.cross(self.alpha, v) + np.cross(self.omega, w_cross_v)
        return (
            np.einsum("nij,nj->ni", self.rot, v),
            np.einsum("nij,nj->ni", self.rot, w_cross_v),
            np.einsum("nij,nj->ni", self.rot, body_acc),
        )

    def quat(self) -> np.ndarray:
        """(N, 4) quaternions [w, x, y, z], segment to earth, sign-continuous in time."""
        return continuous_quat(from_rotation(Rotation.from_matrix(self.rot)))


def chain(n: int, factors: Sequence[Factor]) -> SegmentMotion:
    """Orientation, body rate and body angular acceleration of ``F_1 F_2 ... F_n`` at ``n`` times.

    Parameters
    ----------
    n : number of samples (every profile must have ``n`` values).
    factors : constant (3, 3) rotation matrices or ``(axis, Profile)`` pairs, angle in rad;
        axes are unit vectors of the frame the factor acts in (normalised here).
    """
    rot = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    omega = np.zeros((n, 3))
    alpha = np.zeros((n, 3))
    for factor in reversed(list(factors)):
        if isinstance(factor, tuple):
            axis, angle = factor
            axis = np.asarray(axis, dtype=float)
            norm = np.linalg.norm(axis)
            if axis.shape != (3,) or norm == 0:
                raise ValueError(f"axis: expected a non-zero 3-vector, got {axis!r}")
            axis = axis / norm
            if angle.value.shape != (n,):
                raise ValueError(f"angle profile: expected {n} samples, got {angle.value.shape}")
            axis_in_tail = np.einsum("nji,j->ni", rot, axis)  # C_kᵀ e_k
            rate_term = axis_in_tail * angle.rate[:, None]
            alpha = alpha + axis_in_tail * angle.accel[:, None] - np.cross(omega, rate_term)
            omega = omega + rate_term
            step = Rotation.from_rotvec(axis[None, :] * angle.value[:, None]).as_matrix()
            rot = step @ rot
        else:
            matrix = np.asarray(factor, dtype=float)
            if matrix.shape != (3, 3) or not np.allclose(matrix @ matrix.T, np.eye(3), atol=1e-9):
                raise ValueError("constant factor: expected a (3, 3) rotation matrix")
            rot = matrix[None, :, :] @ rot
    return SegmentMotion(rot=rot, omega=omega, alpha=alpha)

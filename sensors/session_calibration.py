"""A session's camera-frame gravity direction as a prior on one recording's calibration.

Recordings made with one fixed camera share the direction of gravity in the camera frame: the
third column of ``R_cam←earth`` (the IMU's earth frame has z up, ``sensors.orientation``), the
camera-frame "up" ``u = R e_z``. Only the heading (the rotation about up) is left to each
recording. A short recording's own fit (``sensors.calibration.calibrate_imu_to_kinect``) can be
weak about any axis, tilt included; the session's other recordings tell its tilt.

The update is a Kalman update of the fit's small-angle error (``RotationFit``'s convention:
``e = log(R_trueᵀ R̂)``, frame earth, covariance ``C = axes diag(angle_std²) axesᵀ``):

- each other recording j gives its up ``u_j = R̂_j e_z``; in this recording's earth frame
  ``d_j = R̂ᵀ u_j ≈ e_z + e_z × e = (-e_y, e_x, 1)`` when the up is shared, so
  ``y_j = (d_j,y, -d_j,x) = H e`` with ``H = [I₂ 0]`` (rad);
- the session predicts ``y`` as the mean ``ȳ`` of the ``y_j``, with the ``K`` recordings'
  sample covariance times ``prior_inflation(K)`` as ``S`` (a new member of the population: it
  covers the others' own fit errors and any real spread, e.g. sensor placement, without a model
  of them);
- ``ê = C Hᵀ (H C Hᵀ + S)⁻¹ ȳ``, ``C⁺ = C - C Hᵀ (H C Hᵀ + S)⁻¹ H C``, ``R⁺ = R̂ exp(-[ê]×)``;
  the step is iterated (``ê ← K (ȳ(R̂ exp(-[ê]×)) + H ê)``, the residual tilt re-measured at the
  corrected rotation) until it settles, since a weak fit's tilt can be far from small.
  Through the off-diagonal terms of ``C`` the heading moves too when the fit's weak axis mixes
  tilt and heading.

The innovation's ``z² = ȳᵀ (H C Hᵀ + S)⁻¹ ȳ`` is about chi-square with 2 degrees of freedom
when the recording belongs to the session (heavier-tailed for few recordings: ``session_gate_z2``);
above the gate the recording disagrees with its session (the camera moved, another placement)
and its own fit is kept. ``S`` is the spread of the other recordings' fitted ups, so when that
spread is their own fit error rather than a real one the posterior is conservative.

``sensors.calibration_file.calibrate_session`` does it for a whole session at once: each
recording with the others' prior.

On UTD-MHAD (2 subjects, one camera each) the prior is consistent: the leave-one-out z² has a
mean of 1.70 over the shipped trials and 1.63 over the unshipped ones (``benchmarks/real_fusion.py``'s
session row, which also gives the fusion's figures with it, ``docs/fusion.md``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np
from scipy.spatial.transform import Rotation
from scipy.stats import f as f_distribution

from .calibration import (
    FUSION_MAX_ROTATION_ERROR_DEG,
    ImuKinectCalibration,
    rotation_bound_problems,
    without_bound_problem,
)

SESSION_GATE_CONFIDENCE = 0.999
"""the share of a session's recordings the innovation gate accepts (``session_gate_z2``)."""
MIN_SESSION_RECORDINGS = 5
"""other recordings needed for the session's 2×2 tilt covariance to be estimated and its inverse
to be unbiased (``SessionGravity.tilt_prior``: K - 4 > 0)."""
MAX_ITERATIONS = 20
"""re-linearisations of the update (iterated Kalman update): a weak fit's tilt may be tens of
degrees off, where one linear step leaves part of the correction undone."""
_TILT = np.eye(3)[:2]  # H: the tilt components (x, y) of the earth-frame rotation error


def tilt_of(rotation: np.ndarray, up_camera: np.ndarray) -> np.ndarray:
    """(2,) rad, the small-angle earth-frame rotation error ``(e_x, e_y)`` of ``rotation`` (3, 3)
    ``R_cam←earth`` that would put its up ``R e_z`` onto ``up_camera`` (3,): ``d = Rᵀ u``,
    ``(d_y, -d_x)``."""
    d = np.asarray(rotation, dtype=float).T @ np.asarray(up_camera, dtype=float)
    d = d / np.linalg.norm(d)
    return np.array([d[1], -d[0]])


def prior_inflation(recordings: int) -> float:
    """The factor on K recordings' sample covariance of the tilt that makes the session's prior
    for a new recording honest: ``1 + 1/K`` (the mean's own error) times ``(K-1)/(K-p-2)``, p = 2
    (the inverse of a sample covariance is biased high by that factor, Wishart: without it the
    posterior's chi-square(3) mean came out 4.6 instead of 3 at K = 10,
    ``tests/test_session_calibration.py``)."""
    return (1.0 + 1.0 / recordings) * (recordings - 1) / (recordings - 4)


def session_gate_z2(recordings: int, confidence: float = SESSION_GATE_CONFIDENCE) -> float:
    """The innovation ``z²`` above which a recording is taken not to share the camera of a session
    of ``recordings`` (K) others: the ``confidence`` quantile of a new member's Hotelling T² against
    K samples, ``p (K-1) / (K-p) F(p, K-p)`` with p = 2, divided by the covariance's
    ``(K-1)/(K-p-2)`` of ``prior_inflation`` (the innovation is computed with it). The fit's own
    ``C`` in the innovation only widens it, so the gate errs towards applying. Tends to
    chi-square(2)'s 13.8 as K grows; 27.7 at K = 10."""
    if recordings < MIN_SESSION_RECORDINGS:
        raise ValueError(f"session gravity: {recordings} recording(s); at least {MIN_SESSION_RECORDINGS} are needed")
    p = 2
    return float(p * (recordings - p - 2) / (recordings - p) * f_distribution.ppf(confidence, p, recordings - p))


@dataclass(frozen=True)
class SessionGravity:
    """The camera-frame up ``R e_z`` of each of a session's recordings, ``ups`` (K, 3) unit vectors."""

    ups: np.ndarray

    def __post_init__(self) -> None:
        ups = np.asarray(self.ups, dtype=float)
        if ups.ndim != 2 or ups.shape[1] != 3 or not np.all(np.isfinite(ups)):
            raise ValueError(f"session gravity: expected (K, 3) finite up vectors, got shape {ups.shape}")
        if len(ups) < MIN_SESSION_RECORDINGS:
            raise ValueError(f"session gravity: {len(ups)} recording(s) with a rotation; at least "
                             f"{MIN_SESSION_RECORDINGS} are needed to estimate the session's tilt spread: calibrate "
                             "more of the session's recordings (limbtrack calibrate) and give them all")
        object.__setattr__(self, "ups", ups / np.linalg.norm(ups, axis=1, keepdims=True))

    @classmethod
    def from_rotations(cls, rotations: Sequence[np.ndarray]) -> "SessionGravity":
        """From the recordings' ``R_cam←earth`` (each (3, 3)); rotations with NaN are skipped."""
        ups = [np.asarray(r, dtype=float)[:, 2] for r in rotations if np.all(np.isfinite(r))]
        return cls(ups=np.array(ups).reshape(-1, 3))

    @property
    def up(self) -> np.ndarray:
        """(3,) the session's mean camera-frame up (unit)."""
        mean = self.ups.mean(axis=0)
        return mean / np.linalg.norm(mean)

    @property
    def spread_deg(self) -> float:
        """RMS angle (deg) of the recordings' ups about their mean."""
        cos = np.clip(self.ups @ self.up, -1.0, 1.0)
        return float(np.degrees(np.sqrt(np.mean(np.arccos(cos) ** 2))))

    def tilt_prior(self, rotation: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The session's prediction of a new recording's tilt error in the frame of its
        ``rotation`` (3, 3): mean ``ȳ`` (2,) rad and covariance ``S`` (2, 2) rad² (module docstring)."""
        y = np.array([tilt_of(rotation, u) for u in self.ups])
        return y.mean(axis=0), np.cov(y.T) * prior_inflation(len(y))


@dataclass(frozen=True)
class SessionUpdate:
    """The result of ``apply_session_gravity``.

    calibration : the recording's calibration with the session prior applied (``applied``), else its own.
    z2 : the innovation's statistic; gate_z2 : its gate (``session_gate_z2``); applied : ``z2 <= gate_z2``.
    correction_deg : angle of the applied correction ``ê`` (0 when not applied).
    recordings : K, the session recordings the prior came from.
    """

    calibration: ImuKinectCalibration
    z2: float
    gate_z2: float
    applied: bool
    correction_deg: float
    recordings: int


def apply_session_gravity(cal: ImuKinectCalibration, session: SessionGravity,
                          max_rotation_error_deg: float = FUSION_MAX_ROTATION_ERROR_DEG,
                          gate_z2: float | None = None) -> SessionUpdate:
    """The session's tilt prior applied to one recording's fitted calibration (module docstring).

    ``cal`` must carry its ``RotationFit`` (``frame``); the result's ``rotation``, ``frame.rotation``,
    ``frame.angle_std`` and ``frame.axes`` are the posterior's and ``domain_reason`` says so; the
    rotation error bound is judged again on the posterior against ``max_rotation_error_deg`` (the
    fit's other quality flags stay). An unobservable axis (infinite std) is taken as π rad.
    ``session`` must not hold this recording.
    """
    frame = cal.frame
    if frame is None or not np.all(np.isfinite(cal.rotation)):
        raise ValueError("session gravity: the recording's calibration has no fitted rotation to refine; "
                         "calibrate it first (its problems: " + "; ".join(cal.problems) + ")")
    axes = np.eye(3) if frame.axes is None else np.asarray(frame.axes, dtype=float)
    std = np.minimum(np.asarray(frame.angle_std, dtype=float), np.pi)
    cov = axes @ np.diag(std ** 2) @ axes.T
    y_mean, y_cov = session.tilt_prior(cal.rotation)
    innovation_cov = _TILT @ cov @ _TILT.T + y_cov
    z2 = float(y_mean @ np.linalg.solve(innovation_cov, y_mean))
    k = len(session.ups)
    gate_z2 = session_gate_z2(k) if gate_z2 is None else float(gate_z2)
    if not z2 <= gate_z2:
        kept = replace(cal, domain_reason=f"{cal.domain_reason}; session gravity not applied: this recording's tilt "
                                          f"disagrees with the {k} others' (z² {z2:.1f} > {gate_z2:.1f})")
        return SessionUpdate(calibration=kept, z2=z2, gate_z2=gate_z2, applied=False, correction_deg=0.0, recordings=k)
    gain = cov @ _TILT.T @ np.linalg.inv(innovation_cov)
    error = gain @ y_mean
    for _ in range(MAX_ITERATIONS):  # iterated update: re-linearised at the corrected rotation
        residual = session.tilt_prior(cal.rotation @ Rotation.from_rotvec(-error).as_matrix())[0]
        step = gain @ (residual + _TILT @ error) - error
        error = error + step
        if np.linalg.norm(step) < 1e-9:
            break
    posterior = cov - gain @ _TILT @ cov
    posterior = 0.5 * (posterior + posterior.T)
    variances, new_axes = np.linalg.eigh(posterior)
    rotation = np.asarray(cal.rotation, dtype=float) @ Rotation.from_rotvec(-error).as_matrix()
    new_frame = replace(frame, rotation=rotation, angle_std=np.sqrt(np.maximum(variances, 0.0)),
                        axes=new_axes, weakest_axis=new_axes[:, -1])
    problems = without_bound_problem(cal.problems) + tuple(
        rotation_bound_problems(new_frame, max_rotation_error_deg, f"{cal.domain} fit with the session's tilt"))
    updated = replace(cal, rotation=rotation, frame=new_frame, problems=problems,
                      domain_reason=f"{cal.domain_reason}; tilt from the session's {k} other recordings "
                                    f"(z² {z2:.1f}, corrected {np.degrees(np.linalg.norm(error)):.1f} deg)")
    return SessionUpdate(calibration=updated, z2=z2, gate_z2=gate_z2, applied=True,
                         correction_deg=float(np.degrees(np.linalg.norm(error))), recordings=k)


__all__ = ["MIN_SESSION_RECORDINGS", "SESSION_GATE_CONFIDENCE", "SessionGravity", "SessionUpdate",
           "apply_session_gravity", "prior_inflation", "session_gate_z2", "tilt_of"]

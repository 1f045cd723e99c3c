"""Rotation between two frames from paired vectors (Wahba's problem, solved by SVD as in Kabsch).

Given paired vectors ``a_i`` in frame A and ``b_i`` in frame B (e.g. the wrist's linear
acceleration in the IMU's earth frame and the second derivative of the Kinect wrist joint in the
camera frame, at the same instants), find the proper rotation ``R`` (B from A) minimising

    L(R) = 1/2 sum_i w_i |b_i - R a_i|^2.                                          (Wahba 1965)

With the attitude profile matrix ``B = sum_i w_i b_i a_i^T = U S V^T`` (SVD), the minimiser is
``R = U diag(1, 1, d) V^T`` with ``d = det(U) det(V)`` (Markley 1988, "Attitude determination
using vector observations and the singular value decomposition").

How well the data fix R: with the signed singular values ``s1 >= s2 >= s3' = d s3``, the
rotation error about the principal axes has variances proportional to ``1/(s1 + s2)``,
``1/(s1 + s3')`` and ``1/(s2 + s3')`` (Markley 1988). Vectors all along one axis give
``s2 = s3 = 0``: the rotation about that axis is undetermined. ``condition = (s2 + s3') /
(s1 + s2)``, in [0, 1], is the ratio of the weakest to the strongest of those constraints: 0 when
some rotation is unobservable, 1 for an isotropic spread of directions. ``angle_std`` turns the
residual into a standard deviation (rad) per principal axis: with the residual variance per
component ``sigma^2 = 2 L / (3 N - 3)`` (unit weights) and the information matrix
``J = (n_eff / N) sum_i w_i (|a_i|^2 I - a_i a_i^T) / sigma^2`` (in frame A),
``angle_std = sqrt(eig(J^-1))``.
Samples of a low-passed signal are not independent; ``effective_samples`` (default the number of
samples) lets the caller count them correctly (e.g. the duration times twice the filter cutoff).

Linear nuisance term. When the vectors of frame A carry a systematic error that is linear in a
few unknown parameters ``beta`` (P,) with known per-sample regressors ``G_i`` (3, P) (e.g. an
accelerometer bias, whose effect on an earth-frame acceleration turns with the sensor), the
model becomes ``b_i ≈ R (a_i + G_i beta)``, with a zero-mean Gaussian prior of standard
deviation ``beta_std`` on each parameter. The fit is the maximum a posteriori (R, beta) of

    L(R, beta) = (kappa / (2 sigma^2)) sum_i w_i |b_i - R (a_i + G_i beta)|^2 + 1/2 sum_p (beta_p / beta_std_p)^2,

with ``kappa = n_eff / N``, found by block coordinate descent: R by the SVD solution above for
the corrected vectors ``c_i = a_i + G_i beta``; beta by the regularised normal equations
``(kappa/sigma^2 sum w G^T G + Lambda) beta = kappa/sigma^2 sum w G^T (R^T b_i - a_i)``,
``Lambda = diag(beta_std^-2)``; sigma^2 re-estimated from the residual at each round. The
rotation's uncertainty is then marginal over beta: with ``C_i = [c_i]x`` (cross-product
matrix) the information of (rotation angles in frame A, beta) is

    H = (kappa / sigma^2) sum_i w_i [[C_i^T C_i, -C_i^T G_i], [-G_i^T C_i, G_i^T G_i]] + diag(0, Lambda),

and ``angle_std`` comes from the eigenvalues of the Schur complement
``H_rr - H_rb H_bb^-1 H_br`` (the information left for the rotation once beta is unknown), so a
nuisance that trades off against the rotation widens the stated uncertainty. Without
regressors H_rr alone is the information above and the fit is the plain one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.stats import chi2

from .time_offset import pooled_pearson

MIN_CONDITION = 0.1
"""Default minimum ``condition`` for a reliable rotation."""
MAX_ANGLE_STD_DEG = 2.0
"""Default maximum per-axis rotation standard deviation (degrees) for a reliable rotation."""


@dataclass(frozen=True)
class RotationFit:
    """The rotation ``rotation`` (3, 3), B from A (``b ≈ rotation @ a``), and its quality.

    singular_values : (3,) signed ``s1, s2, s3'`` of the attitude profile matrix.
    condition : ``(s2 + s3') / (s1 + s2)`` in [0, 1]; near 0 when the vectors cannot fix the rotation.
    angle_std : (3,) rad, rotation standard deviation about the principal axes (ascending);
        inf for an unobservable axis.
    weakest_axis : (3,) unit vector in frame A about which the rotation is least determined.
    residual_rms : RMS of ``|b_i - R a_i|`` (units of the vectors).
    n : number of vector pairs. problems : reasons the fit is not reliable (empty when it is).
    nuisance : (P,) the fitted ``beta`` of the linear nuisance term (None without regressors).
    nuisance_std : (P,) posterior standard deviation of each ``beta_p`` (None without regressors).
    axes : (3, 3) principal axes of the rotation error in frame A, column i the axis of
        ``angle_std[i]`` (the last column is ``weakest_axis``): the error rotation vector
        ``e = log(R_true^T rotation)`` (frame A, rad) has the stated covariance
        ``axes @ diag(angle_std**2) @ axes.T``, so ``sum((e @ axes / angle_std)**2)`` is
        chi-square with 3 degrees of freedom when the uncertainty is honest.
    """

    rotation: np.ndarray
    singular_values: np.ndarray
    condition: float
    angle_std: np.ndarray
    weakest_axis: np.ndarray
    residual_rms: float
    n: int
    problems: tuple[str, ...] = field(default=())
    nuisance: np.ndarray | None = None
    nuisance_std: np.ndarray | None = None
    axes: np.ndarray | None = None

    @property
    def reliable(self) -> bool:
        """True when no quality check failed."""
        return not self.problems

    @property
    def angle_std_deg(self) -> float:
        """Largest per-axis rotation standard deviation, degrees."""
        return float(np.degrees(np.max(self.angle_std)))

    def angle_bound_deg(self, confidence: float = 0.95) -> float:
        """Degrees that the rotation error angle stays below with probability ``confidence``.

        The error rotation vector is Gaussian with variances ``angle_std**2`` about the principal
        axes, so its squared angle is a weighted sum of chi-square variables; its quantile is
        taken from the scaled chi-square with the same mean and variance (Satterthwaite 1946):
        ``c chi2_nu`` with ``c = sum l^2 / sum l`` and ``nu = (sum l)^2 / sum l^2``, l the variances.
        Infinite when an axis is unobservable.
        """
        if not 0 < confidence < 1:
            raise ValueError(f"confidence: must lie in (0, 1), got {confidence!r}")
        var = np.asarray(self.angle_std, dtype=float) ** 2
        if not np.all(np.isfinite(var)):
            return float("inf")
        total = float(var.sum())
        if total == 0:
            return 0.0
        scale = float((var**2).sum()) / total
        return float(np.degrees(np.sqrt(scale * chi2.ppf(confidence, total / scale))))


def wahba_rotation(
    a: np.ndarray,
    b: np.ndarray,
    weights: np.ndarray | None = None,
    effective_samples: float | None = None,
    min_condition: float = MIN_CONDITION,
    max_angle_std_deg: float = MAX_ANGLE_STD_DEG,
    regressors: np.ndarray | None = None,
    regressor_std: float | np.ndarray | None = None,
) -> RotationFit:
    """Solve Wahba's problem ``b_i ≈ R a_i`` (or ``b_i ≈ R (a_i + G_i beta)``) for the proper rotation R (3, 3).

    Parameters
    ----------
    a, b : (N, 3) paired vectors in frames A and B (rows with NaN are dropped). Not centred:
        a rotation maps zero to zero, and the vectors' means carry information too.
    weights : (N,) non-negative, default 1.
    effective_samples : independent samples behind the N pairs (for ``angle_std``); default N.
    min_condition, max_angle_std_deg : reliability thresholds.
    regressors : optional (N, 3, P) ``G_i`` of a linear nuisance term in frame A (units of ``a``
        per unit of ``beta``); fitted jointly with R (module docstring). Rows with NaN are dropped.
    regressor_std : prior standard deviation of ``beta``, scalar or (P,), > 0; required with
        ``regressors`` (the prior keeps directions the data cannot see at zero).

    Raises ``ValueError`` for mismatched shapes, a missing or non-positive ``regressor_std``, or
    fewer than 2 usable pairs.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3 or a.shape != b.shape:
        raise ValueError(f"wahba_rotation: a and b must both be (N, 3), got {a.shape} and {b.shape}")
    w = np.ones(a.shape[0]) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != (a.shape[0],) or np.any(w < 0) or not np.all(np.isfinite(w)):
        raise ValueError(f"wahba_rotation: weights must be ({a.shape[0]},) finite and >= 0")
    g, prior = _check_regressors(regressors, regressor_std, a.shape[0])
    keep = np.all(np.isfinite(a), axis=1) & np.all(np.isfinite(b), axis=1) & (w > 0)
    if g is not None:
        keep &= np.all(np.isfinite(g), axis=(1, 2))
        g = g[keep]
    a, b, w = a[keep], b[keep], w[keep]
    if a.shape[0] < 2:
        raise ValueError(f"wahba_rotation: need at least 2 finite vector pairs, got {a.shape[0]}")
    n = a.shape[0]
    kappa = float(n if effective_samples is None else effective_samples) / n
    n_par = 0 if g is None else g.shape[2]
    dof = max(3 * n - 3 - n_par, 1)

    beta = np.zeros(n_par)
    corrected = a
    rotation, signed = _weighted_svd_rotation(corrected, b, w)
    if g is not None:
        gtg = np.einsum("n,nkp,nkq->pq", w, g, g)
        for _ in range(_MAX_ROUNDS):
            sigma2 = max(_residual_variance(b, corrected, rotation, w, dof), _TINY * float(np.mean(b**2)))
            target = b @ rotation - a  # R^T b_i - a_i
            rhs = np.einsum("n,nkp,nk->p", w, g, target) * kappa / sigma2
            beta_new = np.linalg.solve(gtg * kappa / sigma2 + np.diag(prior), rhs)
            step = float(np.max(np.abs(beta_new - beta)))
            beta = beta_new
            corrected = a + np.einsum("nkp,p->nk", g, beta)
            rotation, signed = _weighted_svd_rotation(corrected, b, w)
            if step <= 1e-9 * (1.0 + float(np.max(np.abs(beta)))):
                break
    strongest = signed[0] + signed[1]
    condition = float(max(signed[1] + signed[2], 0.0) / strongest) if strongest > 0 else 0.0

    resid = b - corrected @ rotation.T
    sigma2 = _residual_variance(b, corrected, rotation, w, dof)
    # information times sigma^2 (so that sigma^2 = 0, exact data, stays finite)
    cross = _cross_matrices(corrected)  # C_i = [c_i]x, (N, 3, 3)
    info_rot = kappa * np.einsum("n,nki,nkj->ij", w, cross, cross)  # sum w C^T C = sum w (|c|^2 I - c c^T)
    nuisance_std = None
    if g is not None:
        info_mix = -kappa * np.einsum("n,nki,nkp->ip", w, cross, g)
        info_par = kappa * gtg + sigma2 * np.diag(prior)
        full = np.block([[info_rot, info_mix], [info_mix.T, info_par]])
        nuisance_std = np.sqrt(np.maximum(sigma2 * np.diag(np.linalg.pinv(full, hermitian=True))[3:], 0.0))
        # Schur complement: the information left for the rotation with beta unknown
        info_rot = info_rot - info_mix @ np.linalg.pinv(info_par, hermitian=True) @ info_mix.T
    eigval, eigvec = np.linalg.eigh(info_rot)
    tiny = 1e-12 * max(float(eigval[-1]), 1e-300)
    with np.errstate(divide="ignore"):
        angle_var = np.where(eigval > tiny, sigma2 / np.maximum(eigval, tiny), np.inf)
    weakest = eigvec[:, 0]
    order = np.argsort(angle_var, kind="stable")
    angle_std = np.sqrt(angle_var[order])
    axes = eigvec[:, order]

    problems = []
    if condition < min_condition:
        problems.append(
            f"Wahba condition {condition:.3f} < {min_condition:g}: the vectors span too few directions to fix "
            f"the rotation about {np.round(weakest, 2).tolist()} (frame A); move along more than one axis"
        )
    if np.degrees(angle_std[-1]) > max_angle_std_deg:
        problems.append(
            f"rotation uncertainty {np.degrees(angle_std[-1]):.1f} deg > {max_angle_std_deg:g} deg about the weakest axis"
        )
    return RotationFit(
        rotation=rotation, singular_values=signed, condition=condition, angle_std=angle_std,
        weakest_axis=weakest, residual_rms=float(np.sqrt(np.mean(np.sum(resid**2, axis=1)))),
        n=int(n), problems=tuple(problems),
        nuisance=None if g is None else beta, nuisance_std=nuisance_std, axes=axes,
    )


_MAX_ROUNDS = 200
"""Most rounds of the block coordinate descent (R, then beta) of the nuisance fit."""
_TINY = 1e-24
"""Floor of the residual variance, relative to the mean square of b (exact data)."""


def _check_regressors(regressors, regressor_std, n: int) -> tuple[np.ndarray | None, np.ndarray | None]:
    """(G (N, 3, P), prior precisions (P,)) or (None, None); ValueError for bad shapes or priors."""
    if regressors is None:
        return None, None
    g = np.asarray(regressors, dtype=float)
    if g.ndim != 3 or g.shape[:2] != (n, 3) or g.shape[2] < 1:
        raise ValueError(f"wahba_rotation: regressors must be ({n}, 3, P) with P >= 1, got {g.shape}")
    if regressor_std is None:
        raise ValueError("wahba_rotation: regressors need regressor_std, the prior standard deviation of the "
                         "nuisance parameters (> 0), so that directions the data cannot see stay at zero")
    std = np.broadcast_to(np.asarray(regressor_std, dtype=float), (g.shape[2],))
    if not (np.all(np.isfinite(std)) and np.all(std > 0)):
        raise ValueError(f"wahba_rotation: regressor_std must be finite and > 0, got {regressor_std}")
    return g, 1.0 / std**2


def _weighted_svd_rotation(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Markley's SVD solution for ``b ≈ R a`` with weights: (R (3, 3), signed singular values (3,))."""
    u, s, vt = np.linalg.svd((b * w[:, None]).T @ a)  # attitude profile B = sum w b a^T
    d = float(np.sign(np.linalg.det(u) * np.linalg.det(vt))) or 1.0
    return u @ np.diag([1.0, 1.0, d]) @ vt, np.array([s[0], s[1], d * s[2]])


def _residual_variance(b: np.ndarray, a: np.ndarray, rotation: np.ndarray, w: np.ndarray, dof: int) -> float:
    """Per-component residual variance of ``b ≈ R a`` (weighted mean square scaled to ``dof``)."""
    loss = float(np.sum(w * np.sum((b - a @ rotation.T) ** 2, axis=1)))
    return loss / float(np.sum(w)) * a.shape[0] / dof


def _cross_matrices(c: np.ndarray) -> np.ndarray:
    """(N, 3, 3) cross-product matrices ``[c_i]x`` (``[c]x v = c x v``)."""
    out = np.zeros(c.shape[:1] + (3, 3))
    out[:, 0, 1], out[:, 0, 2] = -c[:, 2], c[:, 1]
    out[:, 1, 0], out[:, 1, 2] = c[:, 2], -c[:, 0]
    out[:, 2, 0], out[:, 2, 1] = -c[:, 1], c[:, 0]
    return out


def rotation_invariant_score(a: np.ndarray, b: np.ndarray) -> float:
    """Agreement of paired vectors in two frames, whatever the rotation between them.

    a (K, 3) in frame B, b (K, 3) in frame A (the order of ``time_offset`` scores: reference
    first). Fits ``a ≈ R b`` (Wahba, unweighted) and returns the pooled Pearson r of the
    components of ``a`` and ``R b``: 1 for vectors equal up to a rotation and a scale.
    """
    rotation = _svd_rotation(np.asarray(b, dtype=float), np.asarray(a, dtype=float))
    return pooled_pearson(a, np.asarray(b, dtype=float) @ rotation.T)


def _svd_rotation(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The proper rotation R minimising sum |dst - R src|^2 (Markley's SVD solution)."""
    return _weighted_svd_rotation(src, dst, np.ones(src.shape[0]))[0]


def rotation_angle(r1: np.ndarray, r2: np.ndarray) -> float:
    """Angle (rad) of the rotation ``r1^T r2`` between two (3, 3) rotation matrices."""
    c = (np.trace(np.asarray(r1).T @ np.asarray(r2)) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


__all__ = ["RotationFit", "wahba_rotation", "rotation_invariant_score", "rotation_angle", "MIN_CONDITION", "MAX_ANGLE_STD_DEG"]

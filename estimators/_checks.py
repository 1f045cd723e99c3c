"""Input checks shared by the estimators: measurement vectors and covariances.

Every check returns a new float array (the caller's is never modified) and raises ``ValueError``
naming the argument, the problem and the fix.
"""

from __future__ import annotations

import math

import numpy as np


def as_column(z: np.ndarray, dim: int, name: str = "z", allow_nan: bool = False, copy: bool = True) -> np.ndarray:
    """``z`` of shape (dim,), (dim, 1) or (1, dim) as a (dim, 1) float column: a new array, or
    with ``copy=False`` possibly a view of the caller's (for a value that is read, never stored).

    filterpy 2.0.0 leaves a 1-D ``z`` unreshaped when ``H`` is passed, which silently
    broadcasts ``z - Hx`` to (dim, dim); the estimators reshape here instead of relying on it.
    """
    arr = np.array(z, dtype=float, copy=True) if copy else np.asarray(z, dtype=float)
    if arr.size != dim or arr.ndim > 2 or (arr.ndim == 2 and 1 not in arr.shape):
        raise ValueError(f"{name}: expected {dim} values, shape ({dim},) or ({dim}, 1), got shape {arr.shape}")
    arr = arr.reshape(dim, 1)
    # a scan of the few values as Python floats: several times cheaper than np.isfinite + all
    if not allow_nan and not all(map(math.isfinite, arr.ravel().tolist())):
        raise ValueError(f"{name}: holds NaN or inf; pass z=None to skip a missing measurement")
    return arr


def as_spd(cov: np.ndarray, dim: int, name: str) -> np.ndarray:
    """A (dim, dim) symmetric positive-definite covariance as a new float array; a scalar
    means ``scalar * I``."""
    arr = np.array(cov, dtype=float, copy=True)
    if arr.ndim == 0:
        arr = np.eye(dim) * float(arr)
    if arr.shape != (dim, dim):
        raise ValueError(f"{name}: expected a ({dim}, {dim}) covariance or a scalar, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: holds NaN or inf")
    if not np.allclose(arr, arr.T, rtol=1e-9, atol=1e-12 * max(1.0, float(np.abs(arr).max()))):
        raise ValueError(f"{name}: not symmetric; use (C + C.T) / 2")
    try:
        np.linalg.cholesky(arr)
    except np.linalg.LinAlgError:
        raise ValueError(f"{name}: not positive definite (an eigenvalue is <= 0); variances must be > 0") from None
    return arr


def check_dt(dt: float, name: str = "dt") -> float:
    """A finite, strictly positive time step in seconds."""
    dt = float(dt)
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(
            f"{name}: time step must be finite and > 0 s, got {dt}; time went backwards or repeated: "
            "sort the samples and drop duplicates"
        )
    return dt

"""Rauch-Tung-Striebel smoothing of a linear Kalman filter's output, with a control input.

For the model ``x[k+1] = F[k+1] x[k] + c[k+1] + w``, ``w ~ N(0, Q[k+1])``, where
``c = B u`` is the known control term, the RTS recursion runs backwards from the last step::

    x⁻[k+1] = F[k+1] x[k] + c[k+1]
    P⁻[k+1] = F[k+1] P[k] F[k+1]ᵀ + Q[k+1]
    G[k]    = P[k] F[k+1]ᵀ P⁻[k+1]⁻¹
    xs[k]   = x[k] + G[k] (xs[k+1] - x⁻[k+1])
    Ps[k]   = P[k] + G[k] (Ps[k+1] - P⁻[k+1]) G[k]ᵀ

``filterpy.kalman.KalmanFilter.rts_smoother`` has no control term (it uses ``F x[k]`` as the
prediction), so a filter driven by IMU acceleration needs this form.
"""

from __future__ import annotations

import numpy as np


def rts_smooth(xs: np.ndarray, Ps: np.ndarray, Fs: np.ndarray, Qs: np.ndarray,
               controls: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """RTS smoother over a filtered sequence.

    Parameters
    ----------
    xs : (n, dim_x) or (n, dim_x, 1) filtered (posterior) means.
    Ps : (n, dim_x, dim_x) filtered covariances.
    Fs : (n, dim_x, dim_x) transition into step k (``Fs[0]`` is unused).
    Qs : (n, dim_x, dim_x) process noise of the transition into step k (``Qs[0]`` unused).
    controls : (n, dim_x) or (n, dim_x, 1) control term ``B u`` of the transition into step k,
        or None for no control.

    Returns
    -------
    (xs_smooth, Ps_smooth, gains): same shapes as ``xs`` and ``Ps``; gains (n, dim_x, dim_x).
    Inputs are not modified.
    """
    xs = np.asarray(xs, dtype=float)
    shape = xs.shape
    x = xs.reshape(shape[0], -1).copy()
    n, dim = x.shape
    P = np.array(Ps, dtype=float, copy=True)
    Fs, Qs = np.asarray(Fs, dtype=float), np.asarray(Qs, dtype=float)
    for name, arr in (("Ps", P), ("Fs", Fs), ("Qs", Qs)):
        if arr.shape != (n, dim, dim):
            raise ValueError(f"{name}: expected shape ({n}, {dim}, {dim}), got {arr.shape}")
    c = np.zeros((n, dim)) if controls is None else np.asarray(controls, dtype=float).reshape(n, dim)
    gains = np.zeros((n, dim, dim))
    for k in range(n - 2, -1, -1):
        F = Fs[k + 1]
        x_pred = F @ x[k] + c[k + 1]
        P_pred = F @ P[k] @ F.T + Qs[k + 1]
        G = np.linalg.solve(P_pred.T, (P[k] @ F.T).T).T  # P F' P_pred^-1
        x[k] = x[k] + G @ (x[k + 1] - x_pred)
        P[k] = P[k] + G @ (P[k + 1] - P_pred) @ G.T
        P[k] = (P[k] + P[k].T) / 2.0
        gains[k] = G
    return x.reshape(shape), P, gains


__all__ = ["rts_smooth", "smooth_recorded_run"]


def smooth_recorded_run(estimator: object, Xs: np.ndarray, Ps: np.ndarray, Fs: np.ndarray | None = None,
                        Qs: np.ndarray | None = None,
                        controls: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, None]:
    """``rts_smooth`` of a ``batch_filter`` output, filterpy's ``rts_smoother`` signature and order.

    Without ``Fs``/``Qs``/``controls`` the ones the estimator's last ``batch_filter`` recorded
    (``Fs_``, ``Qs_``, ``controls_``: the control term ``B u`` included, which filterpy's smoother
    ignores) are used. Returns (x, P, gains, None): filterpy's order, no predicted covariances.
    """
    if Fs is None:
        if not hasattr(estimator, "Fs_") or len(estimator.Fs_) != len(Xs):
            raise ValueError("rts_smoother: give Fs and Qs, or call batch_filter on the same steps first")
        Fs, Qs = estimator.Fs_, estimator.Qs_
        controls = estimator.controls_ if controls is None else controls
    if Qs is None:
        raise ValueError("rts_smoother: Qs is required with Fs")
    xs, ps, gains = rts_smooth(Xs, Ps, Fs, Qs, controls)
    return xs, ps, gains, None

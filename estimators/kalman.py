"""Kalman baseline: IMU acceleration as the control input, Kinect positions as measurements.

State, per axis, ordered by axis (``[px, vx, py, vy, pz, vz]``, or with an acceleration-bias
state ``[px, vx, bx, py, vy, by, pz, vz, bz]``), in the frame of the measurements (the camera
frame). The control input ``u`` (3,) m/s² is the linear acceleration (gravity removed) in the
same frame at IMU rate. Per axis, with the bias ``b`` the IMU adds to the true acceleration::

    p[k+1] = p + v·dt + (u - b)·dt²/2
    v[k+1] = v + (u - b)·dt
    b[k+1] = b

    F = [[1, dt, -dt²/2], [0, 1, -dt], [0, 0, 1]],   B = [dt²/2, dt, 0]ᵀ

Process noise: white acceleration noise of σ_a (m/s², per IMU sample) enters through ``B``,
``Q_a = σ_a² B Bᵀ``, and the bias walks with spectral density σ_b² (m²/s⁵), ``Q_b = σ_b² dt``.
Measurements: ``z = H x + v`` with ``H`` picking the positions, ``R = σ_z² I`` (m²).

The class *is* a ``filterpy.kalman.KalmanFilter`` (x, P, F, Q, H, R, B, predict, update,
x_prior/x_post, log_likelihood, likelihood, mahalanobis), so it works with
``filterpy.common.Saver`` and inside ``filterpy.kalman.IMMEstimator``. It adds a per-call
``dt`` to ``predict`` (variable IMU intervals) and checks its inputs: ``z`` is always reshaped to
(3, 1) here, never left to filterpy 2.0.0, which does not reshape a 1-D ``z`` when ``H`` is given.
"""

from __future__ import annotations

import numpy as np
from filterpy.kalman import KalmanFilter

from ._checks import as_column, as_spd, check_dt
from .smoothing import smooth_recorded_run


class KalmanBaseline(KalmanFilter):
    """Per-axis constant-velocity Kalman filter driven by IMU acceleration.

    Parameters
    ----------
    dt : s, nominal IMU interval (``predict`` without ``dt`` uses it).
    accel_std : m/s², σ_a of the control input's error per sample.
    meas_std : m, σ_z of a Kinect position.
    estimate_bias : add a per-axis acceleration-bias state (dim_x 9; 6 without). An earth-frame
        IMU acceleration carries a bias of tenths of a m/s² (sensor bias and tilt error), which
        a white-noise model cannot absorb: without the state the filter is inconsistent.
    bias_walk : m/s^2.5, σ_b, bias random-walk density (only with ``estimate_bias``); the
        earth-frame bias changes as the wrist turns, so it must be allowed to walk.
    bias_std0 : m/s², initial σ of the bias.
    x0 : (3,) m initial position (velocity and bias start at 0).
    pos_std0, vel_std0 : m, m/s, initial σ of position and velocity.

    The defaults (σ_a 0.1 m/s², σ_z 6 mm, σ_b 0.04) suit a BMI160-class IMU at 100 Hz with a
    Kinect v2 at 2.5 m: on the simulated scenarios they give an average NEES near its
    expected value 3 (tests/test_consistency.py).

    Attributes beyond filterpy's
    ----------------------------
    order : states per axis (2 or 3). pos_index, vel_index, bias_index : their rows in ``x``.
    dt : the interval of the current ``F``, ``B``, ``Q``.
    """

    def __init__(self, dt: float = 0.01, accel_std: float = 0.1, meas_std: float = 0.006,
                 estimate_bias: bool = True, bias_walk: float = 0.04, bias_std0: float = 0.2,
                 x0: np.ndarray | None = None, pos_std0: float = 0.05, vel_std0: float = 0.1) -> None:
        self.order = 3 if estimate_bias else 2
        super().__init__(dim_x=3 * self.order, dim_z=3, dim_u=3)
        for name, val in (("accel_std", accel_std), ("meas_std", meas_std), ("bias_walk", bias_walk),
                          ("bias_std0", bias_std0), ("pos_std0", pos_std0), ("vel_std0", vel_std0)):
            if not (np.isfinite(val) and val > 0):
                raise ValueError(f"{name}: must be a finite standard deviation > 0, got {val}")
        self.accel_std, self.meas_std = float(accel_std), float(meas_std)
        self.bias_walk, self.estimate_bias = float(bias_walk), bool(estimate_bias)
        o = self.order
        self.pos_index = np.arange(3) * o
        self.vel_index = self.pos_index + 1
        self.bias_index = self.pos_index + 2 if estimate_bias else np.zeros(0, dtype=int)
        # flat indices (9,) of the position block of P: one array, so filterpy's Saver.to_array takes it
        self._pos_flat = (self.pos_index[:, None] * self.dim_x + self.pos_index[None, :]).ravel()
        self._build_templates()
        self.dt = np.nan
        self.set_dt(dt)
        self.H = np.zeros((3, self.dim_x))
        self.H[np.arange(3), self.pos_index] = 1.0
        self.R = np.eye(3) * self.meas_std**2
        self.x = np.zeros((self.dim_x, 1))
        if x0 is not None:
            self.x[self.pos_index] = as_column(x0, 3, "x0")
        var0 = np.zeros(self.dim_x)
        var0[self.pos_index], var0[self.vel_index] = pos_std0**2, vel_std0**2
        var0[self.bias_index] = bias_std0**2
        self.P = np.diag(var0)
        self.x_prior, self.P_prior = self.x.copy(), self.P.copy()
        self.x_post, self.P_post = self.x.copy(), self.P.copy()

    # -- model -----------------------------------------------------------------------------
    def _build_templates(self) -> None:
        """F, B and Q as polynomials in dt, stacked so ``set_dt`` is one small product.

        Per axis: F = I + dt·F1 + dt²·F2 (F1: p←v 1, v←b -1; F2: p←b -1/2);
        B = dt·B1 + dt²·B2 (B1: v←u 1; B2: p←u 1/2);
        Q = σa² B Bᵀ + σb² dt on b = dt⁴·σa² B2B2ᵀ + dt³·σa²(B2B1ᵀ + B1B2ᵀ) + dt²·σa² B1B1ᵀ + dt·σb².
        Row k of ``_poly`` holds the coefficient of dt^k of [F, B, Q] flattened.
        """
        o, n = self.order, self.dim_x
        eye3 = np.eye(3)
        f1, f2 = np.zeros((o, o)), np.zeros((o, o))
        f1[0, 1] = 1.0
        if o == 3:
            f1[1, 2], f2[0, 2] = -1.0, -0.5
        b1, b2 = np.zeros((o, 1)), np.zeros((o, 1))
        b1[1, 0], b2[0, 0] = 1.0, 0.5
        F1, F2, B1, B2 = (np.kron(eye3, m) for m in (f1, f2, b1, b2))
        sa2 = self.accel_std**2
        Q1 = np.zeros((n, n))
        Q1[self.bias_index, self.bias_index] = self.bias_walk**2
        zF, zB = np.zeros((n, n)), np.zeros((n, 3))
        coeffs = [
            (np.eye(n), zB, zF),
            (F1, B1, Q1),
            (F2, B2, sa2 * B1 @ B1.T),
            (zF, zB, sa2 * (B2 @ B1.T + B1 @ B2.T)),
            (zF, zB, sa2 * B2 @ B2.T),
        ]
        self._poly = np.array([np.concatenate([m.ravel() for m in c]) for c in coeffs])
        self._split = (n * n, n * n + 3 * n)

    def set_dt(self, dt: float) -> None:
        """Set ``F``, ``B`` and ``Q`` for an interval of ``dt`` s (skipped when it equals the
        current interval to 1e-9 relative, e.g. time stamps differenced in floating point).

        New arrays each time (never modified in place), so earlier references stay valid.
        """
        if abs(dt - self.dt) <= 1e-9 * abs(dt):
            return
        dt = check_dt(dt)
        dt2 = dt * dt
        m = np.array((1.0, dt, dt2, dt2 * dt, dt2 * dt2)) @ self._poly
        n, (a, b) = self.dim_x, self._split
        self.F, self.B, self.Q = m[:a].reshape(n, n), m[a:b].reshape(n, 3), m[b:].reshape(n, n)
        self.dt = dt

    # -- filterpy contract -------------------------------------------------------------------
    def predict(self, u: np.ndarray | None = None, B: np.ndarray | None = None, F: np.ndarray | None = None,
                Q: np.ndarray | float | None = None, dt: float | None = None) -> None:
        """Propagate by one IMU interval: ``x = F x + B u``, ``P = F P Fᵀ + Q``.

        Parameters
        ----------
        u : (3,) or (3, 1) m/s², linear acceleration in the measurement frame; None for zero.
        B, F, Q : override the model matrices for this call (filterpy semantics).
        dt : s, this interval; rebuilds F, B, Q when it differs from the current one.
        """
        if dt is not None:
            self.set_dt(dt)
        if u is not None:
            u = as_column(u, 3, "u", copy=False)
        super().predict(u=u, B=B, F=F, Q=Q)

    def update(self, z: np.ndarray | None, R: np.ndarray | float | None = None, H: np.ndarray | None = None) -> None:
        """Kalman update with a position ``z`` (3,) or (3, 1) m; ``z=None`` skips.

        ``R`` (3, 3) m² or scalar and ``H`` (3, dim_x) override ``self.R``/``self.H`` once.
        """
        if z is None:
            super().update(None)
            return
        z = as_column(z, 3, "z")
        R = self.R if R is None else as_spd(R, 3, "R")
        H = self.H if H is None else self._check_H(H)
        y = z - H @ self.x
        self._update_with(z, y, H @ self.P @ H.T + R, R, H)

    def _check_H(self, H: np.ndarray) -> np.ndarray:
        H = np.asarray(H, dtype=float)
        if H.shape != (3, self.dim_x):
            raise ValueError(f"H: expected shape (3, {self.dim_x}), got {H.shape}")
        return H

    def _update_with(self, z: np.ndarray, y: np.ndarray, S: np.ndarray, R: np.ndarray, H: np.ndarray,
                     SI: np.ndarray | None = None) -> None:
        """filterpy's update equations, given the innovation ``y = z - Hx`` and ``S = HPHᵀ + R``
        (and ``SI = S⁻¹`` when already computed)::

            K = P Hᵀ S⁻¹,   x = x + K y,   P = (I - KH) P (I - KH)ᵀ + K R Kᵀ   (Joseph form)
        """
        self._log_likelihood = self._likelihood = self._mahalanobis = None
        self.y, self.S = y, S
        self.SI = self.inv(S) if SI is None else SI
        self.K = self.P @ H.T @ self.SI
        self.x = self.x + self.K @ y
        I_KH = self._I - self.K @ H
        P = I_KH @ self.P @ I_KH.T + self.K @ R @ self.K.T
        self.P = (P + P.T) * 0.5
        self.z = z  # a fresh array from as_column, never the caller's
        self.x_post, self.P_post = self.x.copy(), self.P.copy()

    def batch_filter(self, zs: list, us: list | np.ndarray | None = None, dts: np.ndarray | None = None,
                     Rs: list | None = None, saver: object | None = None, _extras: dict | None = None,
                     **_filterpy_only: object):
        """predict(u, dt) then update(z) for every step; ``zs[k]`` None skips.

        Parameters
        ----------
        zs : n entries, each (3,), (3, 1) or None.
        us : n controls (3,) m/s², or None.
        dts : (n,) s intervals before each step, or None for ``self.dt``.
        Rs : n measurement covariances or None.
        saver : ``filterpy.common.Saver``; ``save()`` after each step.

        Returns
        -------
        (means (n, dim_x, 1), covariances (n, dim_x, dim_x), means_prior, covariances_prior),
        as filterpy's ``batch_filter``. Also keeps ``Fs_``, ``Qs_``, ``controls_`` for ``rts_smoother``.
        """
        if _filterpy_only:
            raise ValueError(f"batch_filter: unsupported argument(s) {sorted(_filterpy_only)}; pass us=, dts=, Rs=")
        n = len(zs)
        for name, seq in (("us", us), ("dts", dts), ("Rs", Rs)):
            if seq is not None and len(seq) != n:
                raise ValueError(f"{name}: has {len(seq)} entries but zs has {n}; give one per step")
        dim = self.dim_x
        means, covs = np.zeros((n, dim, 1)), np.zeros((n, dim, dim))
        means_p, covs_p = np.zeros((n, dim, 1)), np.zeros((n, dim, dim))
        # kept local during the run (a Saver deep-copies __dict__ at every step), stored after it
        Fs, Qs, controls = np.zeros((n, dim, dim)), np.zeros((n, dim, dim)), np.zeros((n, dim, 1))
        for k in range(n):
            u = None if us is None else us[k]
            self.predict(u=u, dt=None if dts is None else dts[k])
            Fs[k], Qs[k] = self.F, self.Q
            if u is not None:
                controls[k] = self.B @ as_column(u, 3, "u")
            means_p[k], covs_p[k] = self.x, self.P
            self._batch_update(k, zs[k], None if Rs is None else Rs[k], _extras or {})
            means[k], covs[k] = self.x, self.P
            if saver is not None:
                saver.save()
        self.Fs_, self.Qs_, self.controls_ = Fs, Qs, controls
        return means, covs, means_p, covs_p

    def _batch_update(self, k: int, z: np.ndarray | None, R: np.ndarray | None, extras: dict) -> None:
        """The update of step ``k`` in ``batch_filter`` (subclasses use ``extras``)."""
        self.update(z, R=R)

    def rts_smoother(self, Xs: np.ndarray, Ps: np.ndarray, Fs: np.ndarray | None = None, Qs: np.ndarray | None = None,
                     controls: np.ndarray | None = None, inv: object = None):
        """RTS smoothing (``estimators.smoothing.rts_smooth``) of the output of ``batch_filter``.

        Without ``Fs``, ``Qs``, ``controls`` the ones recorded by the last ``batch_filter`` are
        used (they include the control term ``B u``, which filterpy's smoother ignores).
        Returns (x, P, gains, None) in filterpy's order (no predicted covariances).
        """
        return smooth_recorded_run(self, Xs, Ps, Fs, Qs, controls)

    @property
    def position(self) -> np.ndarray:
        """(3,) m, the current position estimate."""
        return self.x[self.pos_index, 0]  # fancy indexing: a new array

    @property
    def position_cov(self) -> np.ndarray:
        """(3, 3) m², the current position covariance."""
        return self.P.ravel().take(self._pos_flat).reshape(3, 3)  # a new array


__all__ = ["KalmanBaseline"]

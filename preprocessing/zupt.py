"""Zero-velocity-update (ZUPT) integration of earth-frame linear acceleration.

Between two rests the velocity is known to be zero at both ends. Per motion segment:

1. the accelerometer bias is re-estimated at each rest as the mean residual linear
   acceleration there, and interpolated linearly in time between rest centres (held constant
   before the first and after the last), so a bias that drifts linearly is removed exactly;
2. the bias-corrected acceleration is integrated (trapezoid) from v = 0 at the last rest sample;
3. the velocity drift is removed linearly so that v = 0 again at the first sample of the next
   rest: v(t) -= v(t_b)·(t - t_a)/(t_b - t_a);
4. the velocity is integrated to position, which is then held through the rest.

Edges without a bounding rest are never given one:

- a recording that *starts in motion* is integrated backwards from the first rest (v = 0 there,
  that rest's bias), so its first samples are dead-reckoned without drift removal;
- a recording that *ends in motion* is integrated forwards from the last rest (v = 0 there, that
  rest's bias), again without drift removal;
- a recording with *no rest at all* raises ``ValueError``: nothing anchors the velocity.

Positions are relative to the first sample (pos[0] = 0), as in the paper's x(0) = 0.
``ZuptIntegrator`` is the sample-by-sample core of the online forms and ``StreamingZupt`` the
online form with its own detector (see their docstrings for what they emit and when);
``sensors.imu_tracking.StreamingImuTracker`` adds online orientation.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from scipy.integrate import cumulative_trapezoid

from .zero_velocity import ZeroVelocityDetector


def rest_intervals(rest: np.ndarray) -> np.ndarray:
    """Runs of True in ``rest`` (N,) bool as a (K, 2) int array of [start, stop) sample indices."""
    rest = np.asarray(rest, dtype=bool)
    edges = np.diff(np.concatenate([[0], rest.astype(np.int8), [0]]))
    return np.stack([np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)], axis=1)


def _check(t: np.ndarray, lin_acc: np.ndarray, rest: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.asarray(t, dtype=float)
    lin_acc = np.asarray(lin_acc, dtype=float)
    rest = np.asarray(rest, dtype=bool)
    n = t.size
    if t.ndim != 1 or n < 2:
        raise ValueError(f"t: need a 1-D array of at least 2 timestamps, got shape {t.shape}")
    if lin_acc.shape != (n, 3):
        raise ValueError(f"lin_acc: expected shape ({n}, 3) m/s², got {lin_acc.shape}")
    if rest.shape != (n,):
        raise ValueError(f"rest: expected shape ({n},) bool, got {rest.shape}")
    if not np.all(np.isfinite(lin_acc)):
        raise ValueError("lin_acc: NaN or inf samples; drop or interpolate them first")
    return t, lin_acc, rest


def _integrate(t: np.ndarray, values: np.ndarray) -> np.ndarray:
    return cumulative_trapezoid(values, t, axis=0, initial=0.0)


def zupt_integrate(
    t: np.ndarray, lin_acc: np.ndarray, rest: np.ndarray, estimate_bias: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Velocity (N, 3) m/s and position (N, 3) m by ZUPT integration (see the module docstring).

    Offline: each segment's drift removal and bias interpolation use the *next* rest, and a start
    in motion is integrated backwards; the live pipeline uses ``ZuptIntegrator`` (causal) instead.

    Parameters
    ----------
    t : (N,) s.
    lin_acc : (N, 3) m/s², earth-frame linear acceleration (gravity removed).
    rest : (N,) bool zero-velocity mask (e.g. ``detect_zero_velocity``).
    estimate_bias : re-estimate the bias at each rest (True) or take ``lin_acc`` as bias-free.
    """
    t, lin_acc, rest = _check(t, lin_acc, rest)
    runs = rest_intervals(rest)
    if runs.shape[0] == 0:
        raise ValueError(
            "rest: the recording has no rest (zero-velocity) sample, so nothing anchors the velocity; "
            "record a still moment or relax the detector (threshold, min_rest); method='naive' integrates "
            "without any anchor (and drifts)"
        )
    n = t.size
    if estimate_bias:
        centres = np.array([t[a:b].mean() for a, b in runs])
        means = np.array([lin_acc[a:b].mean(axis=0) for a, b in runs])
        bias = np.stack([np.interp(t, centres, means[:, k]) for k in range(3)], axis=1)
    else:
        bias = np.zeros((n, 3))
    vel = np.zeros((n, 3))
    pos = np.zeros((n, 3))
    first, last = runs[0, 0], runs[-1, 1] - 1
    if first > 0:  # starts in motion: integrate backwards from the first rest sample
        seg = slice(0, first + 1)
        v = _integrate(t[seg], lin_acc[seg] - bias[seg])
        vel[seg] = v - v[-1]
        p = _integrate(t[seg], vel[seg])
        pos[seg] = p - p[-1]
    for i, (a, b) in enumerate(runs):
        pos[a:b] = pos[a]
        if i + 1 < len(runs):  # motion segment from the last sample of rest i to the first of rest i+1
            lo, hi = b - 1, runs[i + 1, 0]
            seg = slice(lo, hi + 1)
            ts = t[seg]
            frac = ((ts - ts[0]) / (ts[-1] - ts[0]))[:, None]
            v = _integrate(ts, lin_acc[seg] - bias[seg])
            vel[seg] = v - v[-1] * frac
            pos[seg] = pos[lo] + _integrate(ts, vel[seg])
    if last < n - 1:  # ends in motion: integrate forwards from the last rest sample
        seg = slice(last, n)
        vel[seg] = _integrate(t[seg], lin_acc[seg] - bias[seg])
        pos[seg] = pos[last] + _integrate(t[seg], vel[seg])
    return vel, pos - pos[0]


class ZuptIntegrator:
    """Sample-by-sample ZUPT integration given the rest decisions: the core of the streaming forms.

    ``step(t, lin_acc, rest)`` takes one sample in time order (s, (3,) m/s² earth-frame linear
    acceleration, bool) and returns its position (3,) m relative to the first sample:

    - in motion: dead reckoning from the last rest (v = 0 there) with that rest's bias; before
      the first rest, from v = 0 at the first sample with zero bias (a stream cannot look back).
      These positions are provisional: the velocity drift is unknown until the next rest.
    - at a rest: the segment's endpoint is corrected as the batch form corrects it (linear
      velocity-drift removal, whose effect on the endpoint is -v_end·Δt/2), then held; the bias
      is the running mean of the linear acceleration over the current rest.

    At rests this agrees with ``zupt_integrate`` whenever the bias is the same at both ends of
    a segment; the batch form additionally interpolates a changing bias.
    """

    def __init__(self) -> None:
        # the state as Python floats, one per axis: numpy's elementwise arithmetic on (3,) arrays, written
        # out per axis in the same order (each value bit-identical), without a dozen tiny-array calls per sample
        self._t_prev: float | None = None
        self._a_prev = [0.0, 0.0, 0.0]
        self._vel = [0.0, 0.0, 0.0]
        self._pos = [0.0, 0.0, 0.0]
        self._bias = [0.0, 0.0, 0.0]
        self._rest_sum = [0.0, 0.0, 0.0]
        self._rest_count = 0
        self._in_rest = False
        self._seg_start: float | None = None

    def step(self, t: float, lin_acc: np.ndarray, rest: bool) -> np.ndarray:
        """Position (3,) m of this sample; see the class docstring."""
        lin_acc = np.asarray(lin_acc, dtype=float)
        if lin_acc.shape != (3,) or not all(map(math.isfinite, lin_acc.tolist())):
            raise ValueError(f"lin_acc: expected one finite sample of shape (3,), got {lin_acc!r}")
        if self._t_prev is not None and t <= self._t_prev:
            raise ValueError(f"t: samples must arrive in increasing time; got {t} after {self._t_prev}")
        a = lin_acc.tolist()
        if rest:
            if not self._in_rest:
                if self._seg_start is not None and self._t_prev is not None:
                    self._advance(t, a)
                    span = t - self._seg_start
                    self._pos = [p - v * span / 2.0 for p, v in zip(self._pos, self._vel)]
                self._rest_sum = [0.0, 0.0, 0.0]
                self._rest_count = 0
            self._in_rest = True
            self._vel = [0.0, 0.0, 0.0]
            self._rest_sum = [r + x for r, x in zip(self._rest_sum, a)]
            self._rest_count += 1
            self._bias = [r / self._rest_count for r in self._rest_sum]
        else:
            if self._in_rest:
                self._seg_start = self._t_prev
            self._in_rest = False
            if self._t_prev is not None:
                self._advance(t, a)
        self._t_prev, self._a_prev = float(t), a
        return np.array(self._pos)

    def _advance(self, t: float, a: list[float]) -> None:
        """v += dt/2 ((a_prev - b) + (a - b)); p += dt/2 (v_old + v_new), per axis."""
        half = 0.5 * (t - self._t_prev)
        v_new = [v + half * ((ap - b) + (x - b)) for v, ap, x, b in zip(self._vel, self._a_prev, a, self._bias)]
        self._pos = [p + half * (v + vn) for p, v, vn in zip(self._pos, self._vel, v_new)]
        self._vel = v_new


class StreamingZupt:
    """Online ZUPT: positions emitted sample by sample with a fixed delay.

    Each ``update`` takes one sample: time (s), body-frame specific force (3,) m/s² and angular
    rate (3,) rad/s for the zero-velocity detector, and the earth-frame linear acceleration
    (3,) m/s². Once the detector has decided the sample ``delay`` steps back, that sample's
    ``(t, pos)`` is returned (pos (3,) m, relative to the first sample); before that, None.
    ``flush()`` returns the samples still pending at the end.

    The delay is exactly ``delay`` samples (``delay / fs`` s), the detector's
    (``ZeroVelocityDetector.delay``: half the window + min_motion - 1 + min_rest - 1 + margin
    samples, 0.53 s with the defaults at any rate); there is no other look-ahead. What the
    positions are, in motion and at rests, is ``ZuptIntegrator``'s.
    """

    def __init__(self, fs: float, gyro_bias: np.ndarray | None = None, **params: float):
        self.detector = ZeroVelocityDetector(fs, gyro_bias=gyro_bias, **params)
        self.delay = self.detector.delay
        self._pending: deque[tuple[float, np.ndarray]] = deque()
        self._integrator = ZuptIntegrator()

    def update(self, t: float, acc: np.ndarray, gyr: np.ndarray, lin_acc: np.ndarray) -> tuple[float, np.ndarray] | None:
        """Feed one sample; return ``(t, pos)`` for the sample ``delay`` steps back, or None."""
        lin_acc = np.asarray(lin_acc, dtype=float)
        if lin_acc.shape != (3,) or not all(map(math.isfinite, lin_acc.tolist())):
            raise ValueError(f"lin_acc: expected one finite sample of shape (3,), got {lin_acc!r}")
        if self._pending and t <= self._pending[-1][0]:
            raise ValueError(f"t: samples must arrive in increasing time; got {t} after {self._pending[-1][0]}")
        self._pending.append((float(t), lin_acc.copy()))
        decision = self.detector.update(acc, gyr)
        if decision is None:
            return None
        ts, a = self._pending.popleft()
        return ts, self._integrator.step(ts, a, decision)

    def flush(self) -> list[tuple[float, np.ndarray]]:
        """``(t, pos)`` for every sample still pending at the end of the recording."""
        out = [(ts, self._integrator.step(ts, a, d)) for (ts, a), d in zip(list(self._pending), self.detector.flush())]
        self._pending.clear()
        return out

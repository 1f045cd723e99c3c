"""Rate alignment of a fast stream (IMU) to the sample times of a slow one (Kinect), paper eq. 17.

Each slow sample at ``t2`` falls between two fast samples ``t1 < t2 <= t3``; the fast signal is
linearly interpolated to ``t2`` (eq. 17)::

    x2 = x1 * (t3 - t2) / (t3 - t1) + x3 * (t2 - t1) / (t3 - t1)

Two forms give the same numbers:

- ``align_rates`` (batch): all fast samples known, every slow time at once.
- ``StreamingAligner`` (event-triggered): slow samples wait in a queue; each fast arrival closes
  the interval that brackets them and releases them, interpolated. The wait between a slow
  sample's time stamp and the fast arrival that releases it is recorded (``AlignedSample.wait``).

Slow samples outside the span of the fast samples cannot be bracketed: ``align_rates`` returns
NaN for them, and ``StreamingAligner`` holds them until a later fast sample brackets them (or,
for those before the first fast sample, drops them and counts them in ``dropped_``).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np


def interpolation_weight(t1: float, t2: float, t3: float) -> float:
    """Weight of the later sample in eq. 17: ``(t2 - t1) / (t3 - t1)``, in [0, 1] for t1 <= t2 <= t3."""
    return (t2 - t1) / (t3 - t1)


def interpolate_between(t1: float, x1: np.ndarray, t3: float, x3: np.ndarray, t2: float) -> np.ndarray:
    """Eq. 17: the value at ``t2`` on the line through ``(t1, x1)`` and ``(t3, x3)``.

    Parameters
    ----------
    t1, t3 : s, bracketing times, ``t1 < t3``.
    x1, x3 : (D,) values at ``t1`` and ``t3`` (any unit).
    t2 : s, the query time.

    Returns
    -------
    (D,) ``x1·(t3 - t2)/(t3 - t1) + x3·(t2 - t1)/(t3 - t1)``.
    """
    w = interpolation_weight(t1, t2, t3)
    return np.asarray(x1, dtype=float) * (1.0 - w) + np.asarray(x3, dtype=float) * w


def _check_times(t: np.ndarray, name: str) -> np.ndarray:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise ValueError(f"{name}: expected a non-empty 1-D array of times in seconds, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError(f"{name}: holds NaN or inf; drop those samples first")
    if np.any(np.diff(t) <= 0):
        bad = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise ValueError(
            f"{name}: time does not increase strictly (sample {bad + 1} at {t[bad + 1]!r} s after "
            f"{t[bad]!r} s); sort the samples and drop duplicates first"
        )
    return t


def align_rates(t_fast: np.ndarray, x_fast: np.ndarray, t_slow: np.ndarray) -> np.ndarray:
    """Batch eq. 17: the fast signal linearly interpolated at every slow sample time.

    Parameters
    ----------
    t_fast : (N,) s, strictly increasing (the IMU's sample times).
    x_fast : (N,) or (N, D) values at ``t_fast`` (e.g. IMU positions, m).
    t_slow : (M,) s, strictly increasing (the Kinect's sample times).

    Returns
    -------
    (M,) or (M, D) float array, NaN where ``t_slow`` lies outside ``[t_fast[0], t_fast[-1]]``.
    A slow time equal to a fast time takes that fast sample exactly.
    """
    t_fast = _check_times(t_fast, "t_fast")
    t_slow = _check_times(t_slow, "t_slow")
    x = np.asarray(x_fast, dtype=float)
    one_d = x.ndim == 1
    x2 = x[:, None] if one_d else x
    if x2.ndim != 2 or x2.shape[0] != t_fast.size:
        raise ValueError(f"x_fast: expected shape ({t_fast.size},) or ({t_fast.size}, D), got {x.shape}")
    if not np.all(np.isfinite(x2)):
        raise ValueError("x_fast: holds NaN or inf; interpolate or drop those samples first")
    out = np.full((t_slow.size, x2.shape[1]), np.nan)
    inside = (t_slow >= t_fast[0]) & (t_slow <= t_fast[-1])
    if t_fast.size == 1:
        out[inside] = x2[0]
    else:
        # index of t3: the first fast sample with t3 >= t2; t1 is the one before it
        k3 = np.clip(np.searchsorted(t_fast, t_slow[inside], side="left"), 1, t_fast.size - 1)
        k1 = k3 - 1
        w = interpolation_weight(t_fast[k1], t_slow[inside], t_fast[k3])[:, None]
        out[inside] = x2[k1] * (1.0 - w) + x2[k3] * w
    return out[:, 0] if one_d else out


@dataclass(frozen=True)
class AlignedSample:
    """A slow sample released by the streaming aligner.

    Attributes
    ----------
    t : s, the slow sample's time stamp.
    fast : (D,) the fast signal interpolated at ``t`` (eq. 17).
    payload : whatever was pushed with the slow sample (e.g. the Kinect position).
    released_at : s, time stamp of the fast sample whose arrival released it.
    wait : s, ``max(released_at - t, 0)``: how long the sample waited for its bracketing fast sample.
    """

    t: float
    fast: np.ndarray
    payload: Any
    released_at: float
    wait: float


class StreamingAligner:
    """Event-triggered eq. 17: each fast arrival releases the slow samples it brackets.

    Parameters
    ----------
    history : number of recent fast samples kept, so a slow sample that arrives *late* (its time
        stamp already bracketed by stored fast samples) is released at once. Must be >= 2.

    Attributes
    ----------
    dropped_ : number of slow samples dropped because they came before the first fast sample.
    pending : slow samples waiting for a fast sample at or after their time stamp.

    Examples
    --------
    >>> a = StreamingAligner()
    >>> a.push_fast(0.00, [0.0]) + a.push_slow(0.004, "k0")
    []
    >>> [float(s.fast[0]) for s in a.push_fast(0.01, [1.0])]
    [0.4]
    """

    def __init__(self, history: int = 64) -> None:
        if int(history) < 2:
            raise ValueError(f"history: need at least 2 fast samples to interpolate, got {history}")
        self.history = int(history)
        self._fast: deque[tuple[float, np.ndarray]] = deque(maxlen=self.history)
        self.pending: deque[tuple[float, Any]] = deque()
        self._last_slow = -np.inf
        self._n_fast = 0
        self.dropped_ = 0

    def _check_time(self, t: float, last: float, stream: str) -> float:
        t = float(t)
        if not np.isfinite(t):
            raise ValueError(f"{stream} time stamp is {t}; time stamps must be finite seconds")
        if t <= last:
            raise ValueError(
                f"{stream} time went backwards or repeated ({t!r} s after {last!r} s); "
                "push each stream's samples in strictly increasing time order"
            )
        return t

    def push_fast(self, t: float, x: np.ndarray) -> list[AlignedSample]:
        """A fast (IMU) sample ``x`` (D,) at ``t`` s arrives; returns the slow samples it releases."""
        last = self._fast[-1][0] if self._fast else -np.inf
        t = self._check_time(t, last, "fast-stream")
        x = np.array(x, dtype=float, ndmin=1)
        if not np.all(np.isfinite(x)):
            raise ValueError(f"fast-stream sample at {t} s holds NaN or inf; drop it instead of pushing it")
        if self._fast and x.shape != self._fast[-1][1].shape:
            raise ValueError(f"fast-stream sample shape changed from {self._fast[-1][1].shape} to {x.shape}")
        self._fast.append((t, x))
        self._n_fast += 1
        released = []
        while self.pending and self.pending[0][0] <= t:
            ts, payload = self.pending.popleft()
            released.append(self._release(ts, payload, released_at=t))
        return released

    def push_slow(self, t: float, payload: Any = None) -> list[AlignedSample]:
        """A slow (Kinect) sample at ``t`` s arrives; returns it at once if already bracketed."""
        t = self._check_time(t, self._last_slow, "slow-stream")
        self._last_slow = t
        if not self._fast or t < self._fast[0][0]:
            if self._n_fast > len(self._fast):
                raise ValueError(
                    f"slow sample at {t} s is older than the {self.history} stored fast samples; "
                    "raise history or push the slow stream with less delay"
                )
            self.dropped_ += 1
            return []
        if t <= self._fast[-1][0]:
            return [self._release(t, payload, released_at=t)]
        self.pending.append((t, payload))
        return []

    def _release(self, t: float, payload: Any, released_at: float) -> AlignedSample:
        times = np.fromiter((f[0] for f in self._fast), dtype=float, count=len(self._fast))
        k3 = int(np.searchsorted(times, t, side="left"))
        if times[k3] == t or k3 == 0:
            fast = self._fast[k3][1].copy()
        else:
            (t1, x1), (t3, x3) = self._fast[k3 - 1], self._fast[k3]
            fast = interpolate_between(t1, x1, t3, x3, t)
        return AlignedSample(t=t, fast=fast, payload=payload, released_at=released_at, wait=max(released_at - t, 0.0))


__all__ = ["interpolation_weight", "interpolate_between", "align_rates", "AlignedSample", "StreamingAligner"]

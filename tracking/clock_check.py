"""Was a gap in the IMU's timestamps a loss of samples or a jump of the IMU's clock?

From the timestamps alone the two look alike: the stamps step forward by ``g`` s more than one
sample period. After a **loss** the later samples are stamped right; after a forward **clock
jump** nothing was lost and every later sample carries a stamp ``g`` s ahead of its time: the
sample stamped ``T`` was measured at ``T - g``. Fusing the jumped stream as stamped puts the IMU's motion
``g`` s behind the Kinect's for the rest of the session (the harness's ``imu-clock-jump`` fault:
0.25 s).

``ClockJumpTest`` tells them apart with the Kinect. The IMU samples since the stream resumed
span ``w`` s; under each hypothesis they cover a window of Kinect capture times: ``[gap_end,
gap_end + w]`` as stamped (shift 0), ``[gap_end - g, gap_end - g + w]`` with the jump (shift
``g``: the sample stamped ``T`` belongs to ``T - g``). In each window the Kinect positions are
fitted with the IMU's double-integrated linear acceleration plus a free position and velocity per
axis (the run's start is not known). A free constant acceleration as well (for the
accelerometer's bias) let the quadratic absorb most of a smooth reach's shape over 0.3-1 s, and
the harness's drop and jump cases then took 0.8-1.4 s to decide instead of 0.6-0.7 s; a bias
enters both fits alike. The hypothesis whose mean squared residual is ``ratio`` times smaller
wins, once ``w`` reaches ``min_window`` s with ``min_frames`` tracked frames in each window; the
two fits have the same number of free parameters and windows of the same length, so the ratio is
an F statistic: with 8 frames each (18 degrees of freedom per fit) a ratio of 4 has a chance of
0.26 % between equal fits, either way. While the arm is still both fits are alike and the test
waits; after ``max_window`` s undecided it keeps the stamps (shift 0). Until it decides, the
stamps stand and the test is ``suspect`` of them while the stamped fit's residual is over
``LEAN`` = 1.5 times the shifted one's (by chance about 20 % of looks between equal fits): the
tracker then distrusts the IMU. The jump hypothesis needs the Kinect frames of the gap itself, so
the tracker hands the test the frames it kept (``frames``). A jump found is taken off every later
IMU sample by ``LiveTracker`` (``TrackerStats.clock_shifts``).

Units: s on the Kinect clock (the calibration's offset applied), m, m/s², camera frame.
"""

from __future__ import annotations

from typing import Iterable

import numpy as np

MIN_GAP_S = 0.1
"""s, the shortest stamp gap (beyond one sample period) that is tested: a few dropped samples
are not worth the test (a jump that small moves a fused position by less than the Kinect's noise
at arm speeds)."""
MAX_TESTED_GAP_S = 5.0
"""s, the longest stamp gap tested (the tracker keeps this much of the Kinect's past for the jump
hypothesis); a longer one is taken as a loss."""
LEAN = 1.5
"""Residual ratio (stamped over shifted) above which an undecided test counts the stamped IMU as
suspect (``ClockJumpTest.suspect``)."""
NOISE_FLOOR = 1e-3
"""m, 1-sigma added to both fits' residuals per coordinate, so that noise-free positions at rest
compare as equal instead of as a ratio of two tiny numbers."""


class ClockJumpTest:
    """A running two-hypothesis test after one IMU stamp gap (module docstring).

    gap_end : s, the first sample's time after the gap, as stamped (Kinect clock). gap : s, the
    stamps' step beyond one sample period (the jump, if it was one). frames : the tracked Kinect
    frames already seen, (capture time s, position (3,) m) pairs (those of the gap are used).
    min_window, max_window : s of IMU after the gap before a decision / before giving up.
    ratio : residual ratio that decides. min_frames : tracked Kinect frames in each window.
    """

    def __init__(self, gap_end: float, gap: float, frames: Iterable[tuple[float, np.ndarray]] = (),
                 min_window: float = 0.3, max_window: float = 3.0, ratio: float = 4.0, min_frames: int = 8) -> None:
        if not gap > 0:
            raise ValueError(f"gap: must be > 0 s, got {gap}")
        self.gap_end = float(gap_end)
        self.gap = float(gap)
        self.min_window = float(min_window)
        self.max_window = float(max_window)
        self.ratio = float(ratio)
        self.min_frames = int(min_frames)
        self._t: list[float] = []
        self._acc: list[np.ndarray] = []
        start = self.gap_end - self.gap - 0.1
        kept = [(float(t), np.asarray(z, dtype=float)) for t, z in frames if t >= start]
        self._kt: list[float] = [t for t, _ in kept]
        self._kz: list[np.ndarray] = [z for _, z in kept]
        self.residuals: tuple[float, float] | None = None  # (shift 0, shift gap), m² per coordinate, the last fit's
        self.shift: float | None = None

    @property
    def decided(self) -> bool:
        return self.shift is not None

    @property
    def suspect(self) -> bool:
        """True while the evidence so far leans to the jump (the stamped fit's residual over
        ``LEAN`` times the shifted one's): the stamped IMU is then not to be trusted."""
        return self.residuals is not None and self.residuals[0] > LEAN * self.residuals[1]

    def add_imu(self, t: float, lin_acc: np.ndarray) -> None:
        """One IMU step: t s as stamped (Kinect clock), lin_acc (3,) m/s², camera frame."""
        self._t.append(float(t))
        self._acc.append(np.asarray(lin_acc, dtype=float))

    def add_kinect(self, t_capture: float, z: np.ndarray) -> float | None:
        """One tracked Kinect position (3,) m at its capture time s; returns the decided shift (s)
        once there is one, else None."""
        if self.shift is None:
            self._kt.append(float(t_capture))
            self._kz.append(np.asarray(z, dtype=float))
            self.shift = self._decide()
        return self.shift

    def _decide(self) -> float | None:
        if not self._t:
            return None
        span = self._t[-1] - self.gap_end
        if span < self.min_window:
            return None
        t, acc = np.asarray(self._t), np.asarray(self._acc)
        kt, kz = np.asarray(self._kt), np.asarray(self._kz)
        rss = []
        for shift in (0.0, self.gap):
            inside = (kt >= self.gap_end - shift) & (kt <= self.gap_end - shift + span)
            if inside.sum() < self.min_frames:
                return 0.0 if span >= self.max_window else None
            rss.append(self._residual(t - shift, acc, kt[inside], kz[inside]))
        self.residuals = (rss[0], rss[1])
        if rss[0] > self.ratio * rss[1]:
            return self.gap
        if rss[1] > self.ratio * rss[0] or span >= self.max_window:
            return 0.0
        return None

    def _residual(self, t: np.ndarray, acc: np.ndarray, kt: np.ndarray, kz: np.ndarray) -> float:
        """m², mean squared residual per coordinate of the (K, 3) positions ``kz`` at ``kt`` fitted by
        the double integral of ``acc`` (N, 3) at ``t`` plus a per-axis line, with the noise floor."""
        use = (t >= kt[0] - 0.05) & (t <= kt[-1] + 0.05)
        t, acc = t[use], acc[use]
        dt = np.diff(t)[:, None]
        vel = np.vstack([np.zeros((1, 3)), np.cumsum(0.5 * (acc[1:] + acc[:-1]) * dt, axis=0)])
        pos = np.vstack([np.zeros((1, 3)), np.cumsum(0.5 * (vel[1:] + vel[:-1]) * dt, axis=0)])
        d = np.column_stack([np.interp(kt, t, pos[:, i]) for i in range(3)])
        h = kt - kt[0]
        design = np.column_stack([np.ones_like(h), h])
        coef, *_ = np.linalg.lstsq(design, kz - d, rcond=None)
        r = kz - d - design @ coef
        return float(np.mean(r * r)) + NOISE_FLOOR ** 2


__all__ = ["ClockJumpTest", "MAX_TESTED_GAP_S", "MIN_GAP_S", "NOISE_FLOOR"]

"""``LiveTracker``: raw IMU samples and Kinect skeleton or depth frames pushed in, fused wrist out.

Stages, each causal:

1. a ``StreamGuard`` per stream (NaN/inf, duplicate and backward timestamps rejected and counted,
   reordering within ``reorder_window``, clock jumps reported): nothing bad is raised out of
   ``push_*``;
2. the IMU stage (``CausalImuStage``: streaming rest detection, imufusion AHRS, gravity removal,
   the calibration's rotation and offset, the causal ZUPT track), which releases each sample as
   it arrives (the zero-delay rest detector), or ``delay_s`` = 0.53 s later with
   ``rest_lookahead=True``. ``push_imu_linear`` is the second IMU
   entry point (earth-frame linear acceleration known, e.g. simulated oracle-orientation cases);
3. the estimator and its driver (``tracking.estimator_drivers``), created at the first tracked
   Kinect frame (``x0`` there). IMU steps and Kinect frames reach it merged in time order, as
   the offline event loop had them (a Kinect frame waits until the IMU stage has released a
   sample after it; IMU first at equal times).

Each ``push_*`` returns the ``FusedSample``s released by it: one per IMU step once the
estimator runs (t s on the Kinect clock, position (3,) m camera frame, cov (3, 3) m², source),
and one per Kinect frame at its arrival (``kinect_outputs``, the default: the frame is fused as it
arrives and its correction leaves at once, ``FusedSample.on_kinect``; the paper's fusion, whose
eq. 17 waits for the IMU sample after the frame, and the look-ahead detector release it with the
next IMU step instead), or while the IMU is silent. ``flush()`` ends the streams.

Sources (``FusedSample.source``): the estimator's own ``source_`` where it has one; otherwise
"both" when a tracked Kinect position reached the estimator within ``kinect_fresh`` s before the
output and the IMU sample was trusted, "imu" when only the IMU did, "kinect" for outputs made from
Kinect frames while the IMU is silent (no IMU sample for ``imu_timeout`` s beyond the stage's
delay), "none" when neither (an untrusted IMU sample and no recent Kinect position).

A gap in the IMU's stamps (over ``clock_check.MIN_GAP_S`` beyond one period, ``check_clock``): a
loss of samples or a forward jump of the IMU's clock? ``tracking.clock_check.ClockJumpTest`` decides
on the Kinect frames after it and before it (the tracker keeps the valid frames of the last
``MAX_TESTED_GAP_S`` + 1 s); while the evidence leans to a jump (``ClockJumpTest.suspect``) the IMU
is distrusted (``imu_ok`` False for estimators that take it); a jump found moves every later IMU sample back by it (``TrackerStats.clock_shifts``,
``clock_shift_s``). In a replay of stamped files the moved IMU then runs that much behind the
Kinect: the Kinect frames wait for it (the silence limit grows by the shift) and the outputs
resume once the IMU passes the last output; the samples that would go back in time are dropped
(``stats.imu.late``).

A sensor stopping: without Kinect frames the IMU keeps predicting and the covariance grows;
without IMU samples for ``imu_timeout`` s (beyond the IMU stage's delay) the pending IMU samples
are flushed, the Kinect frames are fused with zero acceleration (Kalman family) or with the IMU
reading missing (paper's fusion), and a new IMU stage starts when the IMU comes back.

Latency of a Kinect frame (``TrackerStats``): the stream time it waited for the IMU stage to
release the sample after it (one IMU period, plus the rest detector's delay ``delay_s`` with
``rest_lookahead=True``, plus eq. 17's bracket for the paper's fusion) and the wall-clock time of its own processing. Memory is bounded: the IMU
stage holds ``delay`` samples, the Kinect queue at most ``max_pending_kinect`` frames (the
oldest dropped and counted beyond), the latency record the last ``LATENCY_WINDOW`` frames, the
estimator's decision log the last ``MAX_DECISIONS`` to ``2 MAX_DECISIONS`` records.
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from limbtrack.preprocessing.imu_faults import ImuFaultDetector
from limbtrack.sensors.calibration_file import Calibration
from limbtrack.sensors.model import NOT_TRACKED

from .clock_check import MAX_TESTED_GAP_S, MIN_GAP_S, ClockJumpTest
from .estimator_drivers import ESTIMATORS, AlignedDriver, KinectOutput
from .imu_stage import AhrsParams, CausalImuStage, ImuStep
from .stream_guard import StreamCounts, StreamGuard

SOURCES = ("both", "imu", "kinect", "none")
LATENCY_WINDOW = 4096
"""Kinect frames whose latency the status keeps (p50/p99 over them)."""
MAX_DECISIONS = 4096
"""Estimator decision records a live tracker keeps (``LiveTracker(max_decisions=...)``)."""
KINECT_FRESH = 0.2
"""s, how long a tracked Kinect position counts as current for an output's ``source``
(``LiveTracker(kinect_fresh=...)``)."""


class GivenImuFlags:
    """A fault "detector" that replays flags computed beforehand (``FusionInputs.imu_ok``): the
    i-th accepted IMU sample gets ``flags[i]``."""

    def __init__(self, flags: Sequence[bool]) -> None:
        self.flags = np.asarray(flags, dtype=bool)
        self._next = 0

    def push(self, t: float, acc: Any, gyr: Any) -> bool:
        ok = bool(self.flags[self._next]) if self._next < self.flags.size else True
        self._next += 1
        return ok


@dataclass(frozen=True, eq=False)
class FusedSample:
    """One fused output: t (s, Kinect clock), position (3,) m camera frame, cov (3, 3) m², source.

    on_kinect : True for the output a Kinect frame releases at its arrival, between the IMU-rate
    outputs (``LiveTracker(kinect_outputs=True)``, the default); False for the IMU-rate outputs and
    for those of frames fused while the IMU is silent (the only outputs then).
    """

    t: float
    position: np.ndarray
    cov: np.ndarray
    source: str
    on_kinect: bool = False

    @property
    def sigma(self) -> np.ndarray:
        """(3,) m, 1-sigma per axis (computed once: the file, UDP and trajectory sinks all read it;
        kept in the instance's ``__dict__`` without ``functools.cached_property``'s lock)."""
        sigma = self.__dict__.get("_sigma")
        if sigma is None:
            sigma = np.sqrt(np.maximum(np.asarray(self.cov).diagonal(), 0.0))
            object.__setattr__(self, "_sigma", sigma)
        return sigma


@dataclass
class KinectRecord:
    """A processed Kinect frame: t s (arrival), wait s (stream), compute s (wall), position (3,) m."""

    t: float
    wait: float
    compute: float
    position: np.ndarray


@dataclass
class TrackerStats:
    """Counts and latencies of a tracker (bounded)."""

    imu: StreamCounts
    kinect: StreamCounts
    depth_rejected: int = 0
    unreadable: int = 0
    kinect_overflow: int = 0
    outputs: int = 0
    imu_silences: int = 0
    clock_tests: int = 0
    clock_shifts: int = 0
    clock_shift_s: float = 0.0
    wait: deque = field(default_factory=lambda: deque(maxlen=LATENCY_WINDOW))
    compute: deque = field(default_factory=lambda: deque(maxlen=LATENCY_WINDOW))

    @property
    def dropped(self) -> int:
        """Samples not used: rejected by the guards, bad depth frames, unreadable input (e.g. a
        malformed stream line, counted by the source), Kinect queue overflow."""
        return self.imu.rejected + self.kinect.rejected + self.depth_rejected + self.unreadable + self.kinect_overflow

    def latency_percentiles(self, q: Sequence[float] = (50, 99)) -> np.ndarray:
        """Kinect frame latency (stream wait + compute) percentiles, s (NaN before any frame)."""
        if not self.wait:
            return np.full(len(q), np.nan)
        return np.percentile(np.asarray(self.wait) + np.asarray(self.compute), q)


class LiveTracker:
    """The causal streaming pipeline (module docstring).

    Parameters
    ----------
    calibration : ``sensors.calibration_file.Calibration`` (offset, rotation, gyro bias, fs).
    estimator : a registered name (``tracking.estimator_drivers.ESTIMATORS``, built at the first
        fix with ``estimator_params``) or an estimator object already built.
    joint : the Kinect joint wearing the IMU. joints : names of the rows of ``push_kinect``'s
        (J, 3) positions and ``push_depth``'s pixels (a (3,) position needs none).
    fs : Hz, the IMU's nominal rate (default the calibration's).
    kinect_latency : s, capture-to-arrival delay of the Kinect (Kalman family compensates it).
    reorder_window, clock_jump : s, of the stream guards. check_clock : test each IMU stamp gap
        for a clock jump (module docstring). imu_timeout : s of IMU silence (beyond
        the stage's delay) after which Kinect frames are fused without it. kinect_fresh : s (source rule).
    max_pending_kinect : Kinect frames queued at most. record_kinect : keep every ``KinectRecord``
        (``kinect_records``; unbounded, for replays). ahrs, detector_params : the IMU stage's settings.
    intrinsics, depth_method, bone_lengths : ``push_depth``'s camera, ``repair_depth`` method and
        bone lengths for the lift's plausibility test. fault_detector : an object with
        ``push(t, acc, gyr) -> bool`` (True = trusted) called on every raw IMU sample; by default
        ``preprocessing.imu_faults.ImuFaultDetector(fs)`` for estimators whose class sets
        ``accepts_imu_faults``, none otherwise.
    rest_lookahead : True: the rest detector with look-ahead (``ZeroVelocityDetector``, the batch
        decisions, each sample released ``delay_s`` = 0.53 s late at the defaults); False: the
        zero-delay detector (``ZeroLagRestDetector``: each sample released at once, rests found
        ``min_rest`` later). See ``CausalImuStage``.
    kinect_outputs : True (default): with the zero-lag detector and a Kalman-family estimator,
        each Kinect frame captured after the last IMU step is fused as it arrives and releases an
        output of its own at its capture time (``on_kinect``), between the IMU-rate outputs, which
        do not change: the issue's Kinect frame -> output latency. A frame captured at or before
        the last IMU step (at that step's own time, or older by a ``kinect_latency``) corrects the
        past and is carried by the next step's output, as with False: one output per IMU step
        only (a Kinect frame is fused just before the IMU step after it, so its effect reaches
        the outputs up to one IMU period later).
    on_output : called with each ``FusedSample`` as it is made (the estimator then holds its state;
        e.g. a ``filterpy.common.Saver``'s ``save``).
    max_decisions : without ``record_kinect``, the estimator's decision log (``decisions_``) keeps
        the latest this many records (bounded memory; a replay keeps them all for its figures).
    anchor_track : the paper's fusion reads the IMU-only track shifted so that it starts at the
        first Kinect fix (True); False when the track comes anchored from outside (``track=``).
    """

    def __init__(self, calibration: Calibration, estimator: str | Any = "gated-kalman", joint: str = "WristRight",
                 joints: Sequence[str] | None = None, fs: float | None = None, estimator_params: dict | None = None,
                 kinect_latency: float = 0.0, reorder_window: float = 0.0, clock_jump: float = 1.0,
                 imu_timeout: float = 0.25, kinect_fresh: float = KINECT_FRESH, max_pending_kinect: int = 256,
                 record_kinect: bool = False, ahrs: AhrsParams = AhrsParams(), detector_params: dict | None = None,
                 intrinsics: Any = None, depth_method: str = "improved", bone_lengths: dict | None = None,
                 fault_detector: Any = None, on_output: Any = None, anchor_track: bool = True,
                 max_decisions: int = MAX_DECISIONS, rest_lookahead: bool = False,
                 kinect_outputs: bool = True, check_clock: bool = True) -> None:
        if not isinstance(calibration, Calibration):
            raise ValueError(f"calibration: expected a sensors.calibration_file.Calibration, got {type(calibration).__name__}")
        fs = calibration.fs if fs is None else fs
        if fs is None or not (np.isfinite(fs) and fs > 0):
            raise ValueError("fs: the IMU's sample rate is needed (Hz); pass fs= or use a calibration that records fs_hz")
        if isinstance(estimator, str):
            self.kind = ESTIMATORS.kind(estimator)
            self.estimator_name = estimator
        else:
            self.kind = ESTIMATORS.kind_of(estimator)
            self.estimator_name = type(estimator).__name__
        if not kinect_latency >= 0:
            raise ValueError(f"kinect_latency: must be >= 0 s, got {kinect_latency}")
        self.calibration = calibration
        self.fs = float(fs)
        self.joint = joint
        self.joints = None if joints is None else tuple(joints)
        if self.joints is not None and joint not in self.joints:
            raise ValueError(f"joint {joint!r} not in joints ({', '.join(self.joints)})")
        self.kinect_latency = float(kinect_latency)
        self.imu_timeout = float(imu_timeout)
        self.kinect_fresh = float(kinect_fresh)
        self.record_kinect = record_kinect
        self.kinect_records: list[KinectRecord] = []
        self.decision_times: list[float] = []
        self._estimator_params = dict(estimator_params or {})
        self._prebuilt = None if isinstance(estimator, str) else estimator
        self._ahrs = ahrs
        self._detector_params = dict(detector_params or {})
        self.rest_lookahead = bool(rest_lookahead)
        self.kinect_outputs = bool(kinect_outputs)
        self.check_clock = bool(check_clock)
        self._clock_test: ClockJumpTest | None = None
        self._imu_shift = 0.0  # s taken off the stage's step times: the clock jumps found
        self._imu_previous: float | None = None  # the previous accepted raw IMU time (IMU clock)
        # valid Kinect frames (capture time, position) of the last MAX_TESTED_GAP_S + 1 s, for a clock test
        self._recent_frames: deque[tuple[float, np.ndarray]] = deque()
        self._imu_guard = StreamGuard(reorder_window, clock_jump)
        self._kinect_guard = StreamGuard(reorder_window, clock_jump)
        self.stats = TrackerStats(imu=self._imu_guard.counts, kinect=self._kinect_guard.counts)
        self.stage = self._new_stage()
        self.fault_detector = fault_detector if fault_detector is not None else self._default_fault_detector()
        self._on_output = on_output
        self._anchor_track = bool(anchor_track)
        self._max_decisions = int(max_decisions)
        self.estimator: Any = None
        self.driver: Any = None
        self._pending: deque[tuple[float, np.ndarray, int, float]] = deque()
        self._max_pending = int(max_pending_kinect)
        self._last_step: ImuStep | None = None
        self._raw_newest = -np.inf  # newest raw IMU time, Kinect clock
        self._last_kinect_used = -np.inf
        self._imu_silent = False
        self._reanchor = False
        self._intrinsics = intrinsics
        self._depth_method = depth_method
        self._bone_lengths = bone_lengths
        self._lift_previous: np.ndarray | None = None
        self._lift_time: float | None = None

    # --- inputs -----------------------------------------------------------------------------

    @property
    def delay_s(self) -> float:
        """s, how late the IMU stage releases a sample (the rest detector's delay)."""
        return self.stage.delay_s

    def push_imu(self, t: float, acc: Any, gyr: Any, track: Any = None) -> list[FusedSample]:
        """One raw IMU sample: t s (IMU clock), acc (3,) m/s² specific force, gyr (3,) rad/s, body frame.

        ``track`` (3,) m, camera frame: see ``push_imu_linear`` (offline variants only)."""
        sample = self._imu_sample(acc, gyr)
        if sample is None:
            return self._reject_imu(t)
        given = None if track is None else np.array(track, dtype=float)
        return self._imu_released(self._imu_guard.push(t, (sample[0], sample[1], None, given, None)))

    def push_imu_linear(self, t: float, lin_acc: Any, acc: Any = None, gyr: Any = None, rest: bool | None = None,
                        track: Any = None) -> list[FusedSample]:
        """Second IMU entry point: the earth-frame linear acceleration ``lin_acc`` (3,) m/s² is known
        (orientation known, e.g. simulated oracle-orientation cases; no AHRS). The raw ``acc``/``gyr``
        (body frame) drive the rest detector; without them the caller's ``rest`` flag is used as is
        (no detector, no delay: causal only if the caller's flags are). ``track`` (3,) m, camera
        frame: an IMU-only position from outside replacing the causal ZUPT track (offline variants;
        anchoring is then the caller's)."""
        try:
            lin = np.array(lin_acc, dtype=float)
        except (TypeError, ValueError):
            lin = np.full(3, np.nan)
        if acc is None and gyr is None:
            if rest is None:
                raise ValueError("push_imu_linear: give the raw acc and gyr (for the rest detector) or the rest flag")
            sample: tuple | None = (None, None)
        else:
            sample = self._imu_sample(acc, gyr)
        if sample is None or lin.shape != (3,) or not all(map(math.isfinite, lin.tolist())):
            return self._reject_imu(t)
        given = None if track is None else np.array(track, dtype=float)
        return self._imu_released(self._imu_guard.push(t, (sample[0], sample[1], lin, given, rest)))

    def push_kinect(self, t: float, positions: Any, states: Any) -> list[FusedSample]:
        """One skeleton frame: t s (Kinect clock, arrival), positions (J, 3) m for ``joints`` or (3,)
        for the tracked joint (NaN where not tracked), states (J,) or scalar 0/1/2."""
        z, state = self._joint_of(positions, states)
        if z is None:
            self.stats.kinect.nonfinite += 1
            return []
        out: list[FusedSample] = []
        for tk, (zk, sk) in self._kinect_guard.push(t, (z, state)):
            if len(self._pending) == self._max_pending:
                self._pending.popleft()
                self.stats.kinect_overflow += 1
            self._pending.append((tk, zk, sk, time.perf_counter()))
        out += self._check_imu_silence()
        out += self._drain_kinect(self._last_step.t if self._last_step is not None else -np.inf, strict=True)
        if self.kinect_outputs and self._can_fuse_at_arrival():
            # in time order after the last IMU step: fused now, each with an output at its capture time;
            # a frame captured at or before the last IMU step (its own time, or a Kinect latency) stays
            # queued: its correction belongs to that step's past, and the next step's output carries it;
            # after a clock jump was taken off the IMU (a replay of stamped files: the IMU then runs
            # behind the Kinect), so does a frame captured beyond the next IMU sample's time
            while (self._pending and self._pending[0][0] - self.kinect_latency > self._last_step.t
                   and (not self._imu_shift or self._pending[0][0] - self.kinect_latency <= self._raw_newest + 1.5 / self.fs)):
                tk, zk, sk, _ = self._pending.popleft()
                out += self._kinect_frame(tk, zk, sk, without_imu=False)
                out.append(self._output(self.driver.t, self._source(tk, self._last_step.ok), on_kinect=True))
        return out

    def _can_fuse_at_arrival(self) -> bool:
        """A Kinect frame can be fused as it arrives (``kinect_outputs``) when the IMU stage holds no
        sample back (zero-lag detector, past the start-up), an IMU step has reached a Kalman-family
        estimator (the paper's fusion waits for the IMU sample that brackets the frame, eq. 17) and
        the IMU is not silent (then frames are fused without it anyway)."""
        return (self.stage.delay == 0 and self._last_step is not None and self.driver is not None
                and not isinstance(self.driver, AlignedDriver) and not self._imu_silent)

    def push_depth(self, t: float, depth: Any, joint_pixels: Any) -> list[FusedSample]:
        """One depth frame: t s, depth (H, W) uint16 mm (0 = hole), joint_pixels (J, 2) px [u, v] for
        ``joints``; repaired (``preprocessing.repair_depth``), lifted (``sensors.joint_lifting.lift_frame``,
        measured pixels outranking repaired ones), then fused as a skeleton frame. A frame that
        cannot be read (shape, dtype, pixels) is counted in ``stats.depth_rejected``."""
        from limbtrack.preprocessing import repair_depth
        from limbtrack.sensors.camera import KINECT_V2_DEPTH
        from limbtrack.sensors.joint_lifting import lift_frame

        if self.joints is None:
            raise ValueError("push_depth: give LiveTracker(joints=...) the names of the joint_pixels rows")
        intrinsics = KINECT_V2_DEPTH if self._intrinsics is None else self._intrinsics
        try:
            raw = np.asarray(depth)
            repaired = repair_depth(raw, method=self._depth_method)
            elapsed = None if self._lift_time is None else float(t) - self._lift_time
            lifted = lift_frame(np.asarray(joint_pixels, dtype=float), repaired, intrinsics, self.joints,
                                bone_lengths=self._bone_lengths, previous=self._lift_previous, elapsed=elapsed,
                                measured=raw > 0)
        except (ValueError, TypeError):
            self.stats.depth_rejected += 1
            return []
        tracked = lifted.state != NOT_TRACKED
        if self._lift_previous is None:
            self._lift_previous = np.full((len(self.joints), 3), np.nan)
        self._lift_previous = np.where(tracked[:, None], lifted.positions, self._lift_previous)
        self._lift_time = float(t)
        return self.push_kinect(t, lifted.positions, lifted.state)

    def flush(self) -> list[FusedSample]:
        """End of the streams: held and pending samples processed; the tracker is then spent."""
        out = self._imu_released(self._imu_guard.flush())
        for tk, (zk, sk) in self._kinect_guard.flush():
            self._pending.append((tk, zk, sk, time.perf_counter()))
        out += self._on_steps(self.stage.flush())
        out += self._drain_kinect(np.inf, strict=False)
        return out

    # --- internals --------------------------------------------------------------------------

    def _default_fault_detector(self) -> Any:
        est_cls = type(self._prebuilt) if self._prebuilt is not None else ESTIMATORS.cls(self.estimator_name)
        if not getattr(est_cls, "accepts_imu_faults", False):
            return None
        return ImuFaultDetector(self.fs)

    def _new_stage(self) -> CausalImuStage:
        cal = self.calibration
        return CausalImuStage(self.fs, rotation=cal.rotation, offset=cal.offset, gyro_bias=cal.gyro_bias,
                              ahrs=self._ahrs, rest_lookahead=self.rest_lookahead, **self._detector_params)

    @staticmethod
    def _imu_sample(acc: Any, gyr: Any) -> tuple[np.ndarray, np.ndarray] | None:
        try:
            a = np.array(acc, dtype=float)
            w = np.array(gyr, dtype=float)
        except (TypeError, ValueError):
            return None
        # the six values scanned as Python floats: several times cheaper than np.isfinite + all
        if a.shape != (3,) or w.shape != (3,) or not all(map(math.isfinite, a.tolist() + w.tolist())):
            return None
        return a, w

    def _reject_imu(self, t: Any) -> list[FusedSample]:
        return self._imu_released(self._imu_guard.push(t, None, finite=False))

    def _joint_of(self, positions: Any, states: Any) -> tuple[np.ndarray | None, int]:
        try:
            p = np.array(positions, dtype=float)
            s = np.array(states)
        except (TypeError, ValueError):
            return None, NOT_TRACKED
        if p.shape == (3,):
            z, state = p, s
        elif p.ndim == 2 and p.shape[1] == 3 and self.joints is not None and p.shape[0] == len(self.joints):
            j = self.joints.index(self.joint)
            z, state = p[j], (s[j] if s.ndim == 1 and s.size == p.shape[0] else None)
        else:
            return None, NOT_TRACKED
        try:
            state = int(state)
        except (TypeError, ValueError):
            return None, NOT_TRACKED
        if state not in (0, 1, 2):
            return None, NOT_TRACKED
        if not all(map(math.isfinite, z.tolist())):  # three Python floats: cheaper than np.isfinite + all
            z, state = np.full(3, np.nan), NOT_TRACKED
        return z, state

    def _trusted(self, t: float, acc: np.ndarray | None, gyr: np.ndarray | None) -> bool:
        """The IMU fault detector's verdict on one sample (True without a detector; a detector that
        needs the raw readings is not asked about a sample without them)."""
        if self.fault_detector is None or (acc is None and not isinstance(self.fault_detector, GivenImuFlags)):
            return True
        return bool(self.fault_detector.push(t, acc, gyr))

    def _imu_released(self, released: list) -> list[FusedSample]:
        out: list[FusedSample] = []
        for t, (acc, gyr, lin, track, rest) in released:
            t_kinect = t + self.calibration.offset - self._imu_shift
            if self._imu_silent:
                if t_kinect <= self._driver_time():
                    self.stats.imu.late += 1
                    continue
                self._imu_silent = False
                self.stage = self._new_stage()
                self._reanchor = True
            if self.check_clock and self._imu_previous is not None:
                gap = t - self._imu_previous - 1.0 / self.fs
                if MIN_GAP_S < gap <= MAX_TESTED_GAP_S:
                    self._clock_test = ClockJumpTest(t_kinect, gap, self._recent_frames)
                    self.stats.clock_tests += 1
            self._imu_previous = t
            self._raw_newest = t_kinect
            ok = self._trusted(t, acc, gyr)
            if lin is None:
                steps = self.stage.push(t, acc, gyr, ok, track)
            elif acc is None:
                steps = self.stage.push_decided(t, lin, bool(rest), ok, track)
            else:
                steps = self.stage.push_linear(t, acc, gyr, lin, ok, track)
            out += self._on_steps(steps)
        return out

    def _driver_time(self) -> float:
        return -np.inf if self.driver is None else float(self.driver.t)

    def _on_steps(self, steps: list[ImuStep]) -> list[FusedSample]:
        out: list[FusedSample] = []
        for step in steps:
            if self._imu_shift or self._clock_test is not None:
                step = self._retimed(step)
                if step is None:
                    continue
            out += self._drain_kinect(step.t, strict=True)
            self._last_step = step
            if self.driver is None:
                continue
            if self._reanchor and self._anchor_track and isinstance(self.driver, AlignedDriver):  # a new stage's track starts at 0
                self.driver.anchor_track(step.track, self.driver.position)
            self._reanchor = False
            start = time.perf_counter()
            released = self.driver.imu(step)
            self._note_decisions(step.t, released or ())
            if released:
                self._record(released, time.perf_counter() - start, self._raw_newest)
            out.append(self._output(step.t, self._source(step.t, step.ok)))
        return out

    def _retimed(self, step: ImuStep) -> ImuStep | None:
        """The step on the Kinect clock with the clock jumps found taken off, distrusted while a
        clock test runs (and fed to it) while it is ``suspect``; None for a step at or before the last
        step or Kinect frame fused (the samples a jump found moves back over those: dropped, counted late)."""
        step = step._replace(t=step.t - self._imu_shift)
        if self._clock_test is not None:
            self._clock_test.add_imu(step.t, step.lin_acc)
            if self._clock_test.suspect:
                step = step._replace(ok=False)
        last = max(self._last_step.t if self._last_step is not None else -np.inf, self._driver_time())
        if step.t <= last:
            self.stats.imu.late += 1
            return None
        return step

    def _keep_frame(self, t_capture: float, z: np.ndarray) -> None:
        """A valid (tracked or inferred) Kinect position kept for clock tests (the last ``MAX_TESTED_GAP_S`` + 1 s) and
        given to the running one; its decision applied."""
        frames = self._recent_frames
        frames.append((t_capture, z))
        while frames[0][0] < t_capture - MAX_TESTED_GAP_S - 1.0:
            frames.popleft()
        if self._clock_test is None:
            return
        shift = self._clock_test.add_kinect(t_capture, z)
        if shift is None:
            return
        self._clock_test = None
        if shift > 0:
            self._imu_shift += shift
            self._raw_newest -= shift
            self.stats.clock_shifts += 1
            self.stats.clock_shift_s = self._imu_shift

    def _drain_kinect(self, before: float, strict: bool) -> list[FusedSample]:
        """Process the queued Kinect frames with t < ``before`` (<= when not ``strict``)."""
        out: list[FusedSample] = []
        while self._pending and (self._pending[0][0] < before or (not strict and self._pending[0][0] <= before)):
            tk, z, state, pushed = self._pending.popleft()
            out += self._kinect_frame(tk, z, state, without_imu=False)
        return out

    def _kinect_frame(self, tk: float, z: np.ndarray, state: int, without_imu: bool) -> list[FusedSample]:
        start = time.perf_counter()
        valid = state != NOT_TRACKED and all(map(math.isfinite, z.tolist()))
        if self.driver is None:
            if not valid:
                return []
            self._start(tk, z)
        if without_imu:
            released = self.driver.kinect_without_imu(tk, z, state)
        else:
            released = self.driver.kinect(tk, z, state)
        self._note_decisions(tk, released if isinstance(self.driver, AlignedDriver) else ())
        if valid:
            self._last_kinect_used = tk
            if self.check_clock:
                self._keep_frame(tk - self.kinect_latency, z)
        now = max(self._raw_newest, tk)
        self._record(released, time.perf_counter() - start, now)
        if without_imu:  # the filter stands at the frame's capture time: the output is at its arrival
            return [self._output(tk, "kinect", extrapolate=True)]
        return []

    def _start(self, tk: float, z: np.ndarray) -> None:
        if self._prebuilt is not None:
            est = self._prebuilt
        else:
            est = self.kind.make(1.0 / self.fs, np.array(z, dtype=float), **self._estimator_params)
        self.estimator = est
        self.driver = self.kind.driver(est, tk - self.kinect_latency, self.kinect_latency)
        if isinstance(self.driver, AlignedDriver):
            if self._anchor_track:
                self.driver.anchor_track(None if self._last_step is None else self._last_step.track, z)
            else:
                self.driver.anchor = np.zeros(3)
            if self._last_step is not None:  # the IMU step at or before the fix brackets it (eq. 17)
                self.driver.imu(self._last_step)

    def _check_imu_silence(self) -> list[FusedSample]:
        """Kinect frames beyond the IMU's silence limit: flush the stage, fuse them without the IMU."""
        if not self._pending or not math.isfinite(self._raw_newest):
            return []  # no IMU sample yet: the frames wait (bounded queue)
        out: list[FusedSample] = []
        if not self._imu_silent:
            if self._pending[-1][0] <= self._raw_newest + self.imu_timeout + self._imu_shift:
                return out
            self._imu_silent = True
            self.stats.imu_silences += 1
            out += self._on_steps(self.stage.flush())
            out += self._drain_kinect(self._last_step.t if self._last_step is not None else -np.inf, strict=False)
        while self._pending:
            tk, z, state, _ = self._pending.popleft()
            if self.driver is not None and tk - self.kinect_latency < self.driver.t:
                self.stats.kinect.late += 1
                continue
            out += self._kinect_frame(tk, z, state, without_imu=True)
        return out

    def _note_decisions(self, t: float, released: list[KinectOutput] = ()) -> None:
        """Stamp the estimator's new decision records: with the Kinect frames just fused (one record
        each, eq. 17's releases), else with the time of the sample that led to them."""
        if not self.record_kinect:
            return
        log = getattr(self.estimator, "decisions_", None)
        if log is None:
            return
        new = log.count - len(self.decision_times)
        stamps = [k.t for k in released][:new]
        self.decision_times.extend(stamps + [t] * (new - len(stamps)))

    def _record(self, released: list[KinectOutput], compute: float, now: float) -> None:
        for k in released:
            wait = max(now - k.t, 0.0)  # includes eq. 17's bracket wait (k.wait) and the stage's delay
            self.stats.wait.append(wait)
            self.stats.compute.append(compute)
            if self.record_kinect:
                self.kinect_records.append(KinectRecord(k.t, wait, compute, k.position))

    def _source(self, t: float, imu_ok: bool) -> str:
        own = getattr(self.estimator, "source_", None)
        if own in SOURCES:
            return own
        kinect = t - self._last_kinect_used <= self.kinect_fresh
        if imu_ok:
            return "both" if kinect else "imu"
        return "kinect" if kinect else "none"

    def _output(self, t: float, source: str, on_kinect: bool = False, extrapolate: bool = False) -> FusedSample:
        """The output at ``t`` s: the estimator's position and covariance, or with ``extrapolate``
        the driver's ``position_at(t)`` (the state is older than ``t``)."""
        self.stats.outputs += 1
        if extrapolate:
            position, cov = self.driver.position_at(t)
        else:
            position, cov = self.driver.position, self.driver.position_cov
        sample = FusedSample(t=float(t), position=np.asarray(position, dtype=float),
                             cov=np.asarray(cov, dtype=float), source=source, on_kinect=on_kinect)
        if self._on_output is not None:
            self._on_output(sample)
        if not self.record_kinect:
            log = getattr(self.estimator, "decisions_", None)
            if log is not None and log.count > 2 * self._max_decisions:
                log.keep_last(self._max_decisions)  # amortised: trimmed once per max_decisions records
        return sample


__all__ = ["FusedSample", "GivenImuFlags", "KINECT_FRESH", "KinectRecord", "LATENCY_WINDOW", "LiveTracker", "SOURCES", "TrackerStats"]

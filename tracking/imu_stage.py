"""The live pipeline's IMU stage: one raw sample in, one camera-frame IMU step out, causally.

Each raw body-frame sample (t s, specific force (3,) m/s², angular rate (3,) rad/s) goes through,
in order:

1. the streaming zero-velocity detector, SHOE with the carried reference, hysteresis and
   run-length rules. By default ``preprocessing.zero_velocity.ZeroLagRestDetector``: each sample
   is decided as it arrives, from it and the samples before it, and leaves the stage at once
   (``delay`` 0; only the stream's first ``init_window`` s wait for the initial tilt). With
   ``rest_lookahead=True`` it is ``ZeroVelocityDetector`` (the batch form's decisions), which
   decides a sample ``delay`` samples after it arrived (0.53 s with the defaults at any rate), so
   the stage releases each sample that late; the delay is part of every output's latency
   (``CausalImuStage.delay_s``). Either way its gyro bias is the calibration's (a session
   constant, ``Calibration.gyro_bias``), never one estimated from the samples to come;
2. orientation, the imufusion AHRS (ENU, z up) one sample at a time: the initial tilt is that of
   the mean specific force over the first ``init_window`` s (those samples wait in the stage's
   buffer once, at the start), the accelerometer corrects the tilt at rests
   (gain ``gain``), motion up to ``gyro_only_max`` s is integrated from the gyroscope alone and
   longer motion, or motion before the first rest, keeps a weak pull (``motion_gain``) with
   imufusion's acceleration rejection; the gyro bias is the running mean rate over the current
   rest (the calibration's before the first); g is the running mean of |acc| over rests, and
   before the first rest the stage's ``gravity`` (standard gravity by default). Not the initial
   window's |acc|: on a recording that starts in motion it is not g (9.66-13.82 m/s², median
   10.42, over the shipped UTD-MHAD right-wrist trials: ``python benchmarks/real_fusion.py
   --profile-grid``), and the difference stayed in every vertical linear acceleration up to the
   first rest (the offline adapter takes the quietest windows' g, or standard gravity). Unlike the offline adapter (``sensors.orientation.earth_frame_imu``)
   nothing is interpolated between rests, carried back, or chosen by a segment's length;
3. gravity removed, rotated into the camera frame with the calibration's ``R_cam←earth``;
4. the IMU-only position track: ``preprocessing.zupt.ZuptIntegrator``, causal ZUPT (dead
   reckoning from the last rest with that rest's bias; at a rest's first sample the segment's
   endpoint takes the linear velocity-drift correction, then is held: no backward correction,
   no bias interpolated toward a future rest).

``push_linear`` is the second entry point (``push_decided`` a third, rest flags supplied), for recordings whose orientation is known (simulated
"oracle-orientation" cases): the earth-frame linear acceleration comes with the raw sample, step 2
is skipped, and the raw sample still drives the rest detector.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import NamedTuple

import imufusion
import numpy as np

from limbtrack.preprocessing.zero_velocity import STANDARD_GRAVITY, ZeroLagRestDetector, ZeroVelocityDetector
from limbtrack.preprocessing.zupt import ZuptIntegrator
from limbtrack.sensors.orientation import MOTION_REJECTION_TIMEOUT, ahrs_settings, tilt_quaternion


class ImuStep(NamedTuple):
    """One decided IMU sample, Kinect clock, camera frame (an immutable record: a named tuple, the
    cheapest to make once per sample).

    t : s. lin_acc : (3,) m/s² linear acceleration (gravity removed). rest : zero-velocity flag.
    track : (3,) m, the causal ZUPT position relative to the stage's first sample.
    ok : False where the IMU fault detector distrusted the raw sample.
    """

    t: float
    lin_acc: np.ndarray
    rest: bool
    track: np.ndarray
    ok: bool = True


@dataclass(frozen=True)
class AhrsParams:
    """Settings of the stage's AHRS (units in brackets; ``sensors.orientation.earth_frame_imu``'s meaning).

    gain [-] at rests; motion_gain [-] in long motion and before the first rest; gyro_only_max [s];
    acceleration_rejection [deg]; rejection_timeout [s] (at rests; none in motion); gyroscope_range [deg/s]; init_window [s].
    """

    gain: float = 0.5
    motion_gain: float = 0.2
    gyro_only_max: float = 5.0
    acceleration_rejection: float = 10.0
    rejection_timeout: float = 5.0
    gyroscope_range: float = 2000.0
    init_window: float = 0.1


class CausalImuStage:
    """Raw IMU samples in, ``ImuStep``s out ``delay`` samples later (0 by default; module docstring).

    Parameters
    ----------
    fs : Hz, nominal sample rate (detector windows, AHRS period).
    rotation : (3, 3) ``R_cam←earth``. offset : s added to IMU timestamps (Kinect clock).
    gyro_bias : (3,) rad/s, the detector's and the AHRS's gyro bias before the first rest.
    gravity : m/s², the g removed before the first rest (then the rests' own; default standard gravity).
    ahrs : ``AhrsParams``. **detector_params : fields of ``ZeroVelocityParams``.
    rest_lookahead : True: ``ZeroVelocityDetector`` (the batch decisions, ``delay`` samples late);
        False: ``ZeroLagRestDetector`` (``delay`` 0: each sample leaves the stage as it arrives,
        but for the first ``init_window`` s of the stream, which wait for the initial tilt).
    """

    def __init__(self, fs: float, rotation: np.ndarray | None = None, offset: float = 0.0,
                 gyro_bias: np.ndarray | None = None, ahrs: AhrsParams = AhrsParams(),
                 rest_lookahead: bool = False, gravity: float = STANDARD_GRAVITY, **detector_params: float) -> None:
        if not (np.isfinite(gravity) and 5.0 < gravity < 15.0):
            raise ValueError(f"gravity: expected a local g in m/s² (about 9.81), got {gravity}")
        self.fs = float(fs)
        self.prior_gravity = float(gravity)
        self.rotation = np.eye(3) if rotation is None else np.array(rotation, dtype=float)
        self.offset = float(offset)
        bias = np.zeros(3) if gyro_bias is None else np.array(gyro_bias, dtype=float)
        detector = ZeroVelocityDetector if rest_lookahead else ZeroLagRestDetector
        self.detector = detector(fs, gyro_bias=bias, **detector_params)
        self.delay = self.detector.delay
        self.ahrs_params = ahrs
        self._settings = {
            "rest": ahrs_settings(fs, ahrs.gain, ahrs.acceleration_rejection, ahrs.rejection_timeout, ahrs.gyroscope_range),
            "pull": ahrs_settings(fs, ahrs.motion_gain, ahrs.acceleration_rejection, MOTION_REJECTION_TIMEOUT,
                                  ahrs.gyroscope_range),
        }
        self._init_n = max(2, int(round(ahrs.init_window * fs)))
        self._pending: deque[tuple] = deque()  # (t, acc, gyr, lin_acc | None, ok, track | None), undecided
        self._decided: deque[tuple] = deque()  # the same + rest, decided, waiting for the initial tilt
        self._ahrs: imufusion.Ahrs | None = None
        self._mode = ""
        # the AHRS's gyro bias and the rest sums as Python floats, one per axis (``_orientation_step``)
        self._bias = bias.tolist()
        self._rest_gyr, self._rest_norm, self._rest_count = [0.0, 0.0, 0.0], 0.0, 0
        self._gravity = 0.0
        self._seen_rest = False
        self._motion_start: float | None = None
        self._t_prev: float | None = None
        self._integrator = ZuptIntegrator()
        self._mode_in: str | None = None

    @property
    def delay_s(self) -> float:
        """s, the detector's delay: how late each sample leaves the stage."""
        return self.delay / self.fs

    def push(self, t: float, acc: np.ndarray, gyr: np.ndarray, ok: bool = True,
             track: np.ndarray | None = None) -> list[ImuStep]:
        """One raw sample (t s on the IMU clock, (3,) m/s², (3,) rad/s), finite, in time order;
        returns the steps decided by it (zero or one). ``track``: see ``push_linear``."""
        return self._push(t, acc, gyr, None, ok, track)

    def push_linear(self, t: float, acc: np.ndarray, gyr: np.ndarray, lin_acc: np.ndarray, ok: bool = True,
                    track: np.ndarray | None = None) -> list[ImuStep]:
        """Like ``push`` with the earth-frame linear acceleration ``lin_acc`` (3,) m/s² known (no AHRS).

        ``track`` (3,) m, camera frame: an IMU-only position supplied from outside (e.g. an offline
        drift-corrected track) that replaces the causal ZUPT track in the step."""
        return self._push(t, acc, gyr, np.array(lin_acc, dtype=float), ok, track)

    def push_decided(self, t: float, lin_acc: np.ndarray, rest: bool, ok: bool = True,
                     track: np.ndarray | None = None) -> list[ImuStep]:
        """Third entry point, for replays whose rest flags come with the samples (e.g. hand-built
        fusion inputs): no detector, no delay; causal only if the caller's flags are."""
        self._check_mode("decided")
        return [self._process(float(t), None, None, np.array(lin_acc, dtype=float), bool(ok), track, bool(rest))]

    def _check_mode(self, mode: str) -> None:
        if self._mode_in is None:
            self._mode_in = mode
        elif self._mode_in != mode:
            raise ValueError(f"CausalImuStage: {mode!r} samples cannot follow {self._mode_in!r} ones in one stream; "
                             "use one entry point")

    def flush(self) -> list[ImuStep]:
        """The samples still pending, decided with the detector's end-of-recording rules."""
        decisions = self.detector.flush()
        while self._pending:
            self._decided.append((*self._pending.popleft(), decisions.pop(0)))
        out = []
        while self._decided:
            out.append(self._process(*self._decided.popleft()))
        return out

    def _push(self, t, acc, gyr, lin_acc, ok, track=None) -> list[ImuStep]:
        mode = "raw" if lin_acc is None else "linear"
        if mode != self._mode_in:
            self._check_mode(mode)
        if self.delay == 0 and not self._pending and not self._decided and (self._ahrs is not None or lin_acc is not None):
            # the zero-lag detector past the start-up: the sample is decided and processed at once
            # (what the queues below do for it, without them); nothing keeps the arrays, so the
            # caller's are read in place (a copy only to make them contiguous float ones)
            acc = np.ascontiguousarray(acc, dtype=float)
            gyr = np.ascontiguousarray(gyr, dtype=float)
            return [self._process(float(t), acc, gyr, lin_acc, bool(ok), track, self.detector.update(acc, gyr))]
        acc = np.array(acc, dtype=float)  # copies: the queues keep them
        gyr = np.array(gyr, dtype=float)
        self._pending.append((float(t), acc, gyr, lin_acc, bool(ok), track))
        decision = self.detector.update(acc, gyr)
        if decision is not None:
            self._decided.append((*self._pending.popleft(), decision))
        if self._ahrs is None and lin_acc is None and len(self._decided) + len(self._pending) < self._init_n:
            return []  # start-up only: the initial tilt needs the first init_window s of samples
        out = []
        while self._decided:
            out.append(self._process(*self._decided.popleft()))
        return out

    def _process(self, t: float, acc: np.ndarray, gyr: np.ndarray, lin_acc: np.ndarray | None, ok: bool,
                 given_track: np.ndarray | None, rest: bool) -> ImuStep:
        if lin_acc is None:
            lin_acc = self._orientation_step(t, acc, gyr, rest)
        R = self.rotation
        track = R @ self._integrator.step(t, lin_acc, rest) if given_track is None else np.array(given_track, dtype=float)
        self._t_prev = t
        return ImuStep(t + self.offset, R @ lin_acc, bool(rest), track, ok)  # positional: the cheapest call

    def _orientation_step(self, t: float, acc: np.ndarray, gyr: np.ndarray, rest: bool) -> np.ndarray:
        """AHRS update for one decided sample ((3,) m/s², (3,) rad/s); returns the earth-frame linear
        acceleration (3,) m/s².

        The per-axis arithmetic runs on Python floats: numpy's elementwise operations on (3,)
        arrays written out per axis in the same order (each value bit-identical, ``np.degrees``
        being x · (180/π)), without a dozen tiny-array calls per sample."""
        if self._ahrs is None:
            self._start_ahrs(acc)
        a = acc.tolist()
        w = gyr.tolist()
        if rest:
            if self._motion_start is not None or not self._seen_rest:
                self._rest_gyr, self._rest_norm, self._rest_count = [0.0, 0.0, 0.0], 0.0, 0
            self._seen_rest = True
            self._motion_start = None
            self._rest_gyr = [r + x for r, x in zip(self._rest_gyr, w)]
            self._rest_norm += math.sqrt(acc.dot(acc))  # np.linalg.norm's arithmetic for a (3,) vector
            self._rest_count += 1
            self._bias = [r / self._rest_count for r in self._rest_gyr]
            self._gravity = self._rest_norm / self._rest_count
            mode = "rest"
        elif not self._seen_rest:
            mode = "pull"
        else:
            if self._motion_start is None:
                self._motion_start = t
            mode = "pull" if t - self._motion_start > self.ahrs_params.gyro_only_max else "gyro"
        ahrs = self._ahrs
        if mode != self._mode and mode != "gyro":
            ahrs.set_settings(self._settings[mode])
        self._mode = mode
        fs = self.fs
        dt = 1.0 / fs if self._t_prev is None else t - self._t_prev
        # set at every sample, even when unchanged: imufusion's set_sample_period is not idempotent
        # (skipping repeated calls changed the BROAD-16 replay's output)
        ahrs.set_sample_period(float(dt) if abs(dt * fs - 1.0) > 0.01 else 1.0 / fs)
        g = self._gravity
        feedback = (a[0] / g, a[1] / g, a[2] / g) if mode != "gyro" else (0.0, 0.0, 0.0)
        b0, b1, b2 = self._bias
        ahrs.update_no_magnetometer([(w[0] - b0) * DEGREES_PER_RADIAN, (w[1] - b1) * DEGREES_PER_RADIAN,
                                     (w[2] - b2) * DEGREES_PER_RADIAN], feedback)
        x, y, z = rotate_xyz(ahrs.get_quaternion().tolist(), a)
        return np.array([x, y, z - g])  # minus g·UP: UP is the z axis

    def _start_ahrs(self, acc: np.ndarray) -> None:
        """The AHRS at the initial tilt: that of the mean specific force over the first ``init_window``
        s (``acc``, the first decided sample, and the samples waiting behind it)."""
        waiting = [d[1] for d in self._decided] + [p[1] for p in self._pending]
        window = [acc] + waiting[: self._init_n - 1]
        mean = np.mean(window, axis=0)
        self._ahrs = imufusion.Ahrs()
        self._ahrs.set_settings(self._settings["pull"])
        self._ahrs.set_quaternion(tilt_quaternion(mean))
        self._ahrs.skip_startup()
        self._mode = "pull"
        self._gravity = self.prior_gravity


DEGREES_PER_RADIAN = 180.0 / math.pi
"""``np.degrees``'s factor (numpy computes x · (180/π) in double precision)."""


def rotate_xyz(quat: list[float], v: list[float]) -> tuple[float, float, float]:
    """One vector [x, y, z] rotated by one quaternion [w, x, y, z] (normalised here), Python floats
    in and out: v' = v + 2w (u x v) + 2 u x (u x v), u the vector part."""
    w, x, y, z = quat
    n = (w * w + x * x + y * y + z * z) ** 0.5
    w, x, y, z = w / n, x / n, y / n, z / n
    vx, vy, vz = v
    cx, cy, cz = y * vz - z * vy, z * vx - x * vz, x * vy - y * vx
    dx, dy, dz = y * cz - z * cy, z * cx - x * cz, x * cy - y * cx
    return vx + 2.0 * (w * cx + dx), vy + 2.0 * (w * cy + dy), vz + 2.0 * (w * cz + dz)


def rotate_one(quat: np.ndarray, v: np.ndarray) -> np.ndarray:
    """One vector (3,) rotated by one quaternion [w, x, y, z] (normalised here): body to earth.

    The same rotation as ``preprocessing.rotations.rotate`` for a single sample, written out
    (v' = v + 2w (u x v) + 2 u x (u x v), u the vector part) because building a scipy
    ``Rotation`` costs about 100 µs per sample, a third of the stage's budget.
    """
    return np.array(rotate_xyz(np.asarray(quat, dtype=float).tolist(), np.asarray(v, dtype=float).tolist()))


__all__ = ["AhrsParams", "CausalImuStage", "DEGREES_PER_RADIAN", "ImuStep", "rotate_one", "rotate_xyz"]

"""IMU trajectory: a recording in, a ``Trajectory`` in the earth frame (z up) out.

``imu_trajectory(recording, method)`` composes the orientation adapter
(``sensors.orientation.earth_frame_imu``: rests, gyro bias, gravity removal) with one of the
array-level integrators in ``preprocessing``:

- ``"naive"``: plain double integration (``preprocessing.imu_integration.naive_integrate``);
- ``"paper"``: the paper's section 1, eq. 3-15 (``preprocessing.imu_integration.paper_integrate``);
  it assumes v = 0 at both ends, so the recording must start and end at rest;
- ``"zupt"``: zero-velocity updates (``preprocessing.zupt.zupt_integrate``).

Bad input: a sampling gap (longer than ``max_gap_periods`` sample periods) and saturated
samples raise ``ValueError`` (``allow_saturated=True`` integrates them anyway); the paper's
method raises when the recording does not start and end at rest, zupt when it has no rest;
a recording too short for the frequency band raises from ``preprocessing.frequency_integration``.

``StreamingImuTracker`` is the online form of ``method="zupt"``: body-frame samples in,
earth-frame positions out with a fixed delay.
"""

from __future__ import annotations

from collections import deque

import imufusion
import numpy as np

from limbtrack.preprocessing.imu_integration import naive_integrate, paper_integrate
from limbtrack.preprocessing.sample_checks import MAX_GAP_PERIODS, check_sample_times, check_unsaturated
from limbtrack.preprocessing.rotations import rotate
from limbtrack.preprocessing.zero_velocity import ZeroVelocityDetector
from limbtrack.preprocessing.zupt import ZuptIntegrator, zupt_integrate

from .model import Trajectory
from .orientation import MOTION_REJECTION_TIMEOUT, UP, EarthFrameImu, ahrs_settings, earth_frame_imu, tilt_quaternion

METHODS = ("naive", "paper", "zupt")
PAPER_KEYS = ("f_min", "f_max", "a_limit", "da_limit", "v_limit")


def integrate_earth_frame(earth: EarthFrameImu, fs: float, method: str = "zupt", **paper_params: float) -> tuple[np.ndarray, np.ndarray]:
    """(velocity, position), each (N, 3) in m/s and m, of an ``EarthFrameImu`` by ``method``."""
    if method == "naive":
        return naive_integrate(earth.t, earth.lin_acc)
    if method == "paper":
        if not (earth.rest[0] and earth.rest[-1]):
            where = "start" if not earth.rest[0] else "end"
            raise ValueError(
                f"method='paper': the recording does not {where} at rest, but the paper's polynomial correction "
                "assumes v = 0 at both ends (eq. 9-12); trim it to a still start and end, or use method='zupt'"
            )
        return paper_integrate(earth.t, earth.lin_acc, fs, **paper_params)
    if method == "zupt":
        return zupt_integrate(earth.t, earth.lin_acc, earth.rest)
    raise ValueError(f"method: must be one of {METHODS}, got {method!r}")


def imu_trajectory(
    recording,
    method: str = "paper",
    allow_saturated: bool = False,
    max_gap_periods: float = MAX_GAP_PERIODS,
    **params: float,
) -> Trajectory:
    """Earth-frame trajectory (z up, origin at the first sample) of an IMU ``recording``.

    Parameters
    ----------
    recording : anything with ``t`` (N,) s, ``acc`` (N, 3) m/s² incl. gravity, ``gyr`` (N, 3)
        rad/s, ``fs`` Hz, and optionally ``saturated`` (N,) bool and ``name``.
    method : "paper", "zupt" or "naive".
    allow_saturated : integrate saturated samples instead of raising.
    max_gap_periods : longest accepted sampling interval, in nominal sample periods.
    **params : the paper's ``f_min``, ``f_max`` (Hz), ``a_limit`` (m/s²), ``da_limit`` (m/s³),
        ``v_limit`` (m/s); anything else goes to ``sensors.orientation.earth_frame_imu``
        (AHRS and zero-velocity detector settings).

    Returns
    -------
    Trajectory with ``pos`` (N, 3) m and ``quat`` (N, 4) the estimated orientation.
    """
    if method not in METHODS:
        raise ValueError(f"method: must be one of {METHODS}, got {method!r}")
    paper_params = {k: params.pop(k) for k in PAPER_KEYS if k in params}
    if paper_params and method != "paper":
        raise ValueError(f"{sorted(paper_params)}: these parameters belong to method='paper', not {method!r}")
    t = np.asarray(recording.t, dtype=float)
    check_sample_times(t, float(recording.fs), max_gap_periods)
    check_unsaturated(getattr(recording, "saturated", None), t, allow_saturated)
    earth = earth_frame_imu(recording, **params)
    _, pos = integrate_earth_frame(earth, float(recording.fs), method, **paper_params)
    name = f"{getattr(recording, 'name', '')} imu {method}".strip()
    return Trajectory(t=t, pos=pos, quat=earth.quat, name=name)


class StreamingImuTracker:
    """Online ``method="zupt"``: one body-frame sample in, one earth-frame position out, fixed delay.

    ``update(t, acc, gyr)`` (s, (3,) m/s² incl. gravity, (3,) rad/s) returns ``(t_k, pos_k)``
    for the sample ``delay`` steps back (pos (3,) m, earth frame z up, relative to the first
    sample), or None for the first ``delay`` samples; ``flush()`` returns the rest at the end.

    Each decided sample goes through, in order:

    1. the zero-velocity decision (``preprocessing.zero_velocity.ZeroVelocityDetector``, which
       sets the delay: ``delay / fs`` s, 0.53 s with the defaults);
    2. the gyro bias: the running mean of the rate over the current rest, subtracted from then
       on (``gyro_bias`` before the first rest);
    3. the orientation: the imufusion AHRS (ENU) started from the first sample's tilt, with the
       accelerometer at rests (gain ``gain``), the gyroscope alone in motion, and a weak
       accelerometer pull (``motion_gain``) once a motion has lasted ``gyro_only_max`` s (the
       batch form knows a segment's length in advance and uses the pull from its start);
    4. gravity removal with g the running mean of |acc| at rests (the first sample's before);
    5. position by ``preprocessing.zupt.ZuptIntegrator`` (provisional in motion, drift-corrected
       at each rest).

    ``gyro_bias`` (3,) rad/s also enters the detector's gyro term: give an estimate when the
    gyroscope's bias is large (above ~0.02 rad/s, the test's σω), else no rest is ever found.
    """

    def __init__(self, fs: float, gyro_bias: np.ndarray | None = None, gain: float = 0.5, motion_gain: float = 0.2,
                 gyro_only_max: float = 5.0, acceleration_rejection: float = 10.0, rejection_timeout: float = 5.0,
                 gyroscope_range: float = 2000.0, **detector_params: float):
        self.fs = float(fs)
        bias = np.zeros(3) if gyro_bias is None else np.asarray(gyro_bias, dtype=float)
        self.detector = ZeroVelocityDetector(fs, gyro_bias=bias, **detector_params)
        self.delay = self.detector.delay
        self._settings = {
            "rest": ahrs_settings(fs, gain, acceleration_rejection, rejection_timeout, gyroscope_range),
            "pull": ahrs_settings(fs, motion_gain, acceleration_rejection, MOTION_REJECTION_TIMEOUT, gyroscope_range),
        }
        self._gyro_only_max = float(gyro_only_max)
        self._ahrs: imufusion.Ahrs | None = None
        self._mode = ""
        self._bias = bias.copy()
        self._rest_gyr = np.zeros(3)
        self._rest_norm = 0.0
        self._rest_count = 0
        self._gravity = 0.0
        self._motion_start: float | None = None
        self._pending: deque[tuple[float, np.ndarray, np.ndarray]] = deque()
        self._integrator = ZuptIntegrator()

    def _process(self, t: float, acc: np.ndarray, gyr: np.ndarray, rest: bool) -> tuple[float, np.ndarray]:
        if self._ahrs is None:
            self._ahrs = imufusion.Ahrs()
            self._ahrs.set_settings(self._settings["rest"])
            self._ahrs.set_quaternion(tilt_quaternion(acc))
            self._ahrs.skip_startup()
            self._mode = "rest"
            self._gravity = float(np.linalg.norm(acc))
        if rest:
            if self._motion_start is not None or self._rest_count == 0:
                self._rest_gyr, self._rest_norm, self._rest_count = np.zeros(3), 0.0, 0
            self._motion_start = None
            self._rest_gyr = self._rest_gyr + gyr
            self._rest_norm += float(np.linalg.norm(acc))
            self._rest_count += 1
            self._bias = self._rest_gyr / self._rest_count
            self._gravity = self._rest_norm / self._rest_count
            mode = "rest"
        else:
            if self._motion_start is None:
                self._motion_start = t
            mode = "pull" if t - self._motion_start > self._gyro_only_max else "gyro"
        if mode != self._mode and mode != "gyro":
            self._ahrs.set_settings(self._settings[mode])
        self._mode = mode
        feedback = acc / self._gravity if mode != "gyro" else np.zeros(3)
        self._ahrs.update_no_magnetometer(np.degrees(gyr - self._bias), feedback)
        quat = np.asarray(self._ahrs.get_quaternion(), dtype=float)
        lin_acc = rotate(quat / np.linalg.norm(quat), acc) - self._gravity * UP
        return t, self._integrator.step(t, lin_acc, rest)

    def update(self, t: float, acc: np.ndarray, gyr: np.ndarray) -> tuple[float, np.ndarray] | None:
        """Feed one sample; return ``(t, pos)`` for the sample ``delay`` steps back, or None."""
        acc = np.array(acc, dtype=float)
        gyr = np.array(gyr, dtype=float)
        if self._pending and t <= self._pending[-1][0]:
            raise ValueError(f"t: samples must arrive in increasing time; got {t} after {self._pending[-1][0]}")
        decision = self.detector.update(acc, gyr)  # validates the sample
        self._pending.append((float(t), acc, gyr))
        if decision is None:
            return None
        return self._process(*self._pending.popleft(), decision)

    def flush(self) -> list[tuple[float, np.ndarray]]:
        """``(t, pos)`` for every sample still pending at the end of the recording."""
        out = [self._process(t, a, w, d) for (t, a, w), d in zip(list(self._pending), self.detector.flush())]
        self._pending.clear()
        return out

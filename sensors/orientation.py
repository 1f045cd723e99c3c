"""Orientation and gravity removal: body-frame IMU readings -> earth-frame linear acceleration.

An adapter over the imufusion AHRS (x-io Technologies' Fusion, a complementary filter after
Madgwick's thesis, chapter 7), with the project's one frame convention:

- earth frame: imufusion's ENU convention, i.e. right-handed with **z up** (x east, y north
  when a magnetometer fixes heading; without one, the heading is that of the first rest);
- ``quat`` [w, x, y, z] maps body to earth (``preprocessing.rotations.rotate(quat, v_body)``);
- at rest the rotated specific force is ``[0, 0, +g]``; ``lin_acc = rotate(quat, acc) - [0, 0, g]``
  with g the local gravity magnitude measured at the rests.

What the adapter adds to the bare AHRS:

1. rests from ``preprocessing.zero_velocity.detect_zero_velocity`` (SHOE test);
2. the gyro bias measured at each rest (mean angular rate there), interpolated linearly between
   rest centres and held constant before the first and after the last; subtracted before the AHRS;
3. acceleration rejection during motion: with ``acc_feedback="rest"`` (default) the accelerometer
   corrects the tilt at rests (gain ``gain``); in a motion segment of up to ``gyro_only_max``
   seconds the AHRS integrates the gyroscope alone, so an arm's linear acceleration is never
   mistaken for gravity, and in a longer one it keeps a weak accelerometer pull (gain
   ``motion_gain``) against gyro drift, with imufusion's ``acceleration_rejection`` on top;
   ``acc_feedback="always"`` feeds every sample with gain ``gain``;
4. the initial orientation (no start-up ramp): the tilt of the first rest's mean specific force,
   carried back to the first sample through the gyroscope when the recording starts in motion
   (the rest's tilt belongs to the rest's time, not to sample 0). A recording with no rest at all
   gets the tilt of the mean specific force over its first ``init_window`` seconds, a gravity
   direction estimate whose error is about |mean linear acceleration| / g rad (good while the arm's
   linear acceleration is small compared with g), and the AHRS then keeps the weak accelerometer
   pull (``motion_gain``) with acceleration rejection throughout; ``EarthFrameImu.rest_found`` is
   False there, and no rest is invented (``rest`` stays all False).

What the adapter cannot see: a constant accelerometer bias b (sensor frame; consumer MEMS parts
have zero-g offsets of tens of mg). At the first rest the tilt absorbs its horizontal part and g
its vertical part, so ``lin_acc`` is zero there; but b turns with the sensor, so in the earth
frame it leaves an error that follows the sensor's orientation change since the rest (and the
later rests' tilt corrections only partly absorb it: the AHRS gain converges over seconds).
With ``bias_response=True`` the adapter returns that error's linear response,
``acc_bias_response`` (N, 3, 3): column k is d lin_acc / d b_k in *this* earth frame, found by
central differences (the whole pipeline rerun with the accelerometer offset by ±``BIAS_STEP``
on axis k, with the same rests), less the part that only re-tilts the frame: a bias also turns
the initial orientation by a small rotation phi_k per unit b_k, which rotates every linear
acceleration by ``phi_k x lin_acc``; that is a change of frame (absorbed by whatever rotation
is later fitted to the frame), not an error within it, so

    J_k(t) = (lin_acc(+step e_k) - lin_acc(-step e_k)) / (2 step) - phi_k x lin_acc(t).

Then ``lin_acc - acc_bias_response @ b`` is the linear acceleration without the error a bias b
leaves, in the same frame. An outside reference can estimate b (``sensors.calibration`` does,
against the Kinect).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import imufusion
import numpy as np

from limbtrack.preprocessing.rotations import from_rotation, rotate, to_rotation
from limbtrack.preprocessing.zero_velocity import (
    ZeroVelocityParams,
    detect_zero_velocity,
    estimate_rest_reference,
)
from limbtrack.preprocessing.zupt import rest_intervals

from .validation import frozen_copy

UP = np.array([0.0, 0.0, 1.0])
BIAS_STEP = 0.05
"""m/s², the accelerometer offset of the central differences behind ``acc_bias_response`` (the
response is linear to about 1 % up to 0.2 m/s²; the AHRS's rejection threshold is what bends it)."""


@dataclass(frozen=True, eq=False)
class EarthFrameImu:
    """An IMU recording turned into the earth frame (z up).

    t : (N,) s. quat : (N, 4) estimated sensor-to-earth [w, x, y, z].
    lin_acc : (N, 3) earth-frame linear acceleration, gravity removed, m/s².
    rest : (N,) bool zero-velocity mask. gravity : m/s², the g removed.
    gyro_bias : (N, 3) rad/s, the gyro bias subtracted before the AHRS.
    rest_found : False when the recording has no rest: the initial tilt then comes from the
        accelerometer over the first samples, g and the gyro bias are those of the quietest
        windows (``estimate_rest_reference``; 9.80665 m/s² and zero when there is none).
    acc_bias_response : (N, 3, 3) m/s² per m/s², d lin_acc / d b for a constant sensor-frame
        accelerometer bias b (column k: bias on axis k); None unless requested
        (``earth_frame_imu(..., bias_response=True)``).
    """

    t: np.ndarray
    quat: np.ndarray
    lin_acc: np.ndarray
    rest: np.ndarray
    gravity: float = 9.80665
    gyro_bias: np.ndarray | None = None
    rest_found: bool = True
    acc_bias_response: np.ndarray | None = None


def tilt_quaternion(specific_force: np.ndarray) -> np.ndarray:
    """The smallest rotation [w, x, y, z] taking the body-frame ``specific_force`` (3,) to +z (zero twist)."""
    u = np.asarray(specific_force, dtype=float)
    norm = np.linalg.norm(u)
    if not norm > 0:
        raise ValueError("specific_force: zero vector has no direction; the sensor must feel gravity at rest")
    u = u / norm
    axis = np.cross(u, UP)
    s, c = np.linalg.norm(axis), float(u @ UP)
    if s < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0]) if c > 0 else np.array([0.0, 1.0, 0.0, 0.0])
    half = np.arctan2(s, c) / 2.0
    return np.concatenate([[np.cos(half)], np.sin(half) * axis / s])


def rest_gyro_bias(t: np.ndarray, gyr: np.ndarray, rest: np.ndarray, default: np.ndarray) -> np.ndarray:
    """Gyro bias (N, 3) rad/s: each rest's mean rate, linear in time between rest centres.

    With no rest the constant ``default`` (3,) is used.
    """
    runs = rest_intervals(rest)
    if runs.shape[0] == 0:
        return np.tile(np.asarray(default, dtype=float), (t.size, 1))
    centres = np.array([t[a:b].mean() for a, b in runs])
    means = np.array([gyr[a:b].mean(axis=0) for a, b in runs])
    return np.stack([np.interp(t, centres, means[:, k]) for k in range(3)], axis=1)


def earth_frame_imu(
    recording,
    gain: float = 0.5,
    acceleration_rejection: float = 10.0,
    rejection_timeout: float = 5.0,
    gyroscope_range: float = 2000.0,
    acc_feedback: str = "rest",
    motion_gain: float = 0.2,
    gyro_only_max: float = 5.0,
    rest: np.ndarray | None = None,
    init_window: float = 0.1,
    bias_response: bool = False,
    **detector_params: float,
) -> EarthFrameImu:
    """Orientation, rests and earth-frame linear acceleration of ``recording`` (an ``ImuRecording``).

    Parameters
    ----------
    recording : anything with ``t`` (N,) s, ``acc`` (N, 3) m/s², ``gyr`` (N, 3) rad/s, ``fs`` Hz.
    gain : imufusion AHRS gain (dimensionless; higher trusts the accelerometer more).
    acceleration_rejection : degrees; imufusion ignores the accelerometer when its tilt
        disagrees with the estimate by more than this.
    rejection_timeout : s before imufusion recovers from a long rejection, at rests (in motion it
        does not: ``MOTION_REJECTION_TIMEOUT``).
    gyroscope_range : deg/s, the gyroscope's full scale (imufusion's over-range recovery).
    acc_feedback : "rest" (accelerometer used only at rests) or "always".
    motion_gain : with ``acc_feedback="rest"``, the AHRS gain in motion segments longer than
        ``gyro_only_max``: over a long motion an arm's mean linear acceleration is near zero, so a
        weak pull toward the measured gravity bounds the tilt drift of gyro-only integration.
    gyro_only_max : s; motion segments up to this long (and motion before the first or after the
        last rest of a recording shorter than this) are integrated from the gyroscope alone,
        which is best for a short move; 0 makes every motion use ``motion_gain``.
    rest : optional (N,) bool mask to use instead of detecting the rests.
    init_window : s; with no rest, the initial tilt is that of the mean specific force over the
        first ``init_window`` seconds (at least 2 samples). Longer is not better for an arm: the
        linear acceleration does not average out over a fraction of a move, and the sensor turns
        within the window (on the UTD-MHAD wrist trials 0.2 s lowers the IMU-Kinect agreement).
    bias_response : also compute ``acc_bias_response`` (module docstring; six more AHRS passes
        over the recording with the rests found here).
    **detector_params : fields of ``preprocessing.zero_velocity.ZeroVelocityParams``.
    """
    if acc_feedback not in ("rest", "always"):
        raise ValueError(f"acc_feedback: must be 'rest' or 'always', got {acc_feedback!r}")
    if not (np.isfinite(init_window) and init_window > 0):
        raise ValueError(f"init_window: must be a positive number of seconds, got {init_window}")
    # writable copies: the recording's arrays are read-only, which scipy's Rotation.apply rejects
    t = np.array(recording.t, dtype=float)
    acc = np.array(recording.acc, dtype=float)
    gyr = np.array(recording.gyr, dtype=float)
    fs = float(recording.fs)
    if t.size < 2:
        raise ValueError(f"recording: {t.size} sample(s) is too short for orientation tracking; need at least 2")
    params = ZeroVelocityParams(**detector_params)
    g_quiet, bias_quiet = estimate_rest_reference(acc, gyr, fs, params)
    if rest is None:
        rest = detect_zero_velocity(acc, gyr, fs, gyro_bias=bias_quiet, t=t, **detector_params)
    else:
        rest = np.asarray(rest, dtype=bool)
        if rest.shape != t.shape:
            raise ValueError(f"rest: expected shape {t.shape}, got {rest.shape}")
    gravity = float(np.median(np.linalg.norm(acc[rest], axis=1))) if rest.any() else g_quiet
    bias = rest_gyro_bias(t, gyr, rest, bias_quiet)

    runs = rest_intervals(rest)
    mode = _feedback_mode(t, rest, acc_feedback, gyro_only_max)
    rate = gyr - bias
    if runs.shape[0]:
        a, b = runs[0]
        q0 = _carry_back(tilt_quaternion(acc[a:b].mean(axis=0)), t[:a], rate[:a], fs, gyroscope_range)
    else:
        q0 = tilt_quaternion(acc[: max(2, int(round(init_window * fs)))].mean(axis=0))
    quat = _run_ahrs(t, acc, rate, mode, fs, q0, gravity, gain, acceleration_rejection, rejection_timeout,
                     gyroscope_range, motion_gain)
    lin_acc = rotate(quat, acc) - gravity * UP
    response = None
    if bias_response:
        settings = dict(gain=gain, acceleration_rejection=acceleration_rejection, rejection_timeout=rejection_timeout,
                        gyroscope_range=gyroscope_range, acc_feedback=acc_feedback, motion_gain=motion_gain,
                        gyro_only_max=gyro_only_max, rest=rest, init_window=init_window, **detector_params)
        response = np.empty((t.size, 3, 3))
        for k in range(3):
            offset = np.zeros(3)
            offset[k] = BIAS_STEP
            plus, minus = (earth_frame_imu(SimpleNamespace(t=t, acc=acc + sign * offset, gyr=gyr, fs=fs), **settings)
                           for sign in (1.0, -1.0))
            # the bias also turns the initial orientation (the frame itself) by phi; that part is a change
            # of frame, not an error in this one: d lin_acc = J db - [d phi]x lin_acc
            phi = (to_rotation(plus.quat[0]) * to_rotation(minus.quat[0]).inv()).as_rotvec() / (2.0 * BIAS_STEP)
            response[:, :, k] = (plus.lin_acc - minus.lin_acc) / (2.0 * BIAS_STEP) - np.cross(phi, lin_acc)
    return EarthFrameImu(
        t=frozen_copy(t),
        quat=frozen_copy(quat),
        lin_acc=frozen_copy(lin_acc),
        rest=frozen_copy(rest, dtype=bool),
        gravity=gravity,
        gyro_bias=frozen_copy(bias),
        rest_found=bool(runs.shape[0]),
        acc_bias_response=None if response is None else frozen_copy(response),
    )


def ahrs_settings(fs: float, gain: float, acceleration_rejection: float, rejection_timeout: float,
                  gyroscope_range: float) -> imufusion.AhrsSettings:
    """imufusion settings in the project's convention (ENU, z up); angles in degrees, timeout in s.

    imufusion (1.3) takes ``rejection_timeout`` in seconds, with ``sample_rate`` beside it: after
    that long with the accelerometer rejected it recovers (uses the accelerometer on every update
    until the error is back under the threshold). Given in samples (5 s x 285.7 Hz = 1429) the
    recovery never came: BROAD trial 21's AHRS stayed 27 deg off the accelerometer through its
    final 35 s rest (``tests/test_orientation_recovery.py``).
    """
    return imufusion.AhrsSettings(
        sample_rate=fs,
        convention=imufusion.CONVENTION_ENU,
        gain=gain,
        gyroscope_range=gyroscope_range,
        acceleration_rejection=acceleration_rejection,
        magnetic_rejection=0.0,
        rejection_timeout=float(rejection_timeout),
    )


GYRO_ONLY, FULL_GAIN, MOTION_GAIN = 0, 1, 2

MOTION_REJECTION_TIMEOUT = 1.0e6
"""s, imufusion's rejection timeout of the motion settings (``motion_gain``): no acceleration
recovery in motion. A moving wrist's accelerometer is no gravity reference, and a recovery pulls
the tilt toward it: BROAD trial 16's fast translations (97 m/s² peaks) went from 0.70 to 4.3 m/s²
RMS of acceleration error with imufusion's 5 s recovery in motion (``python
benchmarks/real_fusion.py``, its last table, before this constant). At rests the recovery stays
(``rejection_timeout``)."""


def _feedback_mode(t: np.ndarray, rest: np.ndarray, acc_feedback: str, gyro_only_max: float) -> np.ndarray:
    """Per sample: FULL_GAIN (accelerometer with ``gain``), GYRO_ONLY, or MOTION_GAIN, (N,) int.

    With no rest at all the whole recording is MOTION_GAIN: nothing else bounds the tilt error of
    an initial estimate taken in motion.
    """
    if acc_feedback == "always":
        return np.full(t.size, FULL_GAIN)
    if not np.any(rest):
        return np.full(t.size, MOTION_GAIN)
    mode = np.where(rest, FULL_GAIN, MOTION_GAIN)
    motion = rest_intervals(~np.asarray(rest, bool))
    for a, b in motion:
        if t[b - 1] - t[a] <= gyro_only_max:
            mode[a:b] = GYRO_ONLY
    return mode


def _carry_back(q_rest: np.ndarray, t: np.ndarray, rate: np.ndarray, fs: float, gyroscope_range: float) -> np.ndarray:
    """The orientation [w, x, y, z] at sample 0 that the gyroscope alone turns into ``q_rest`` at sample n.

    ``t`` (n,) s and ``rate`` (n, 3) rad/s (bias removed) are the samples before the first rest;
    the body-frame increments are integrated with imufusion's own gyroscope step (accelerometer
    off), so the forward AHRS started from the result reaches ``q_rest`` when the rest begins.
    The AHRS step is left-invariant (q -> q ⊗ Δq), hence q0 = q_rest ⊗ Δq⁻¹.
    """
    if t.size == 0:
        return np.asarray(q_rest, dtype=float)
    identity = np.array([1.0, 0.0, 0.0, 0.0])
    mode = np.full(t.size, GYRO_ONLY)
    # gain, rejection and timeout do not act without the accelerometer
    delta = _run_ahrs(t, np.zeros((t.size, 3)), rate, mode, fs, identity, 1.0, 0.5, 10.0, 5.0, gyroscope_range, 0.2)[-1]
    return from_rotation(to_rotation(q_rest) * to_rotation(delta).inv())


def _run_ahrs(t, acc, gyr, mode, fs, q0, gravity, gain, acceleration_rejection, rejection_timeout,
              gyroscope_range, motion_gain) -> np.ndarray:
    """imufusion AHRS over the samples; returns (N, 4) [w, x, y, z] body-to-earth (ENU, z up)."""
    settings = {
        FULL_GAIN: ahrs_settings(fs, gain, acceleration_rejection, rejection_timeout, gyroscope_range),
        MOTION_GAIN: ahrs_settings(fs, motion_gain, acceleration_rejection, MOTION_REJECTION_TIMEOUT, gyroscope_range),
    }
    ahrs = imufusion.Ahrs()
    ahrs.set_settings(settings[FULL_GAIN] if mode[0] != MOTION_GAIN else settings[MOTION_GAIN])
    ahrs.set_quaternion(np.asarray(q0, dtype=float))
    ahrs.skip_startup()
    dt = np.diff(t, prepend=t[0] - 1.0 / fs)
    jitter = bool(np.any(np.abs(dt * fs - 1.0) > 0.01))
    gyr_deg = np.degrees(gyr)
    acc_g = acc / gravity
    use_acc = mode != GYRO_ONLY
    changes = set((np.flatnonzero(np.diff(mode)) + 1).tolist())
    zero = np.zeros(3)
    quat = np.empty((t.size, 4))
    for i in range(t.size):
        if i in changes and use_acc[i]:
            ahrs.set_settings(settings[int(mode[i])])
        if jitter:
            ahrs.set_sample_period(float(dt[i]))
        ahrs.update_no_magnetometer(gyr_deg[i], acc_g[i] if use_acc[i] else zero)
        quat[i] = ahrs.get_quaternion()
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    return quat

"""Causal IMU fault detection from the IMU's own samples: saturation, shocks, vibration, gaps.

A fusion filter that integrates the accelerometer must stop trusting it where the reading is
not the arm's motion. Four kinds of fault are told from the IMU stream alone, sample by sample
(``ImuFaultDetector.push``; nothing after a sample is used to judge it):

- **saturation**: any accelerometer axis within ``clip_tolerance`` (relative) of ``acc_range``
  (m/s², the full-scale limit), any gyroscope axis near ``gyr_range`` (rad/s). A clipped sample
  under-reports the motion by an unknown amount (UTD-MHAD's MPU-9150 clips at ±8 g / ±1000 deg/s:
  its loader flags those samples in ``ImuRecording.saturated``; pass that mask to
  ``imu_fault_flags`` too).
- **shock** (a tap, a knock on the sensor): a second-order causal Butterworth high-pass above the
  band of arm motion (``motion_band_hz``, 30 Hz, capped at ``0.4 fs``) and a norm of its output
  above ``shock_acc`` (m/s²). Voluntary arm motion has almost no energy above ~15 Hz; a tap is
  broadband. Shipped BROAD data at 285.7 Hz, > 30 Hz band, norm of the high-passed
  acceleration: undisturbed trials 14, 16, 21 peak at 6.1, 6.1, 11.2 m/s²; the tapped trial 24
  reaches 166 m/s² (its 99.9th percentile is 53). Default 20 m/s².
- **vibration**: the same high-passed signal's RMS (an exponential average with time constant
  ``vibration_window_s``; shock samples and the ``RING_S`` after them left out) above ``vibration_rms``. BROAD, 0.25 s RMS in
  the movement phases: undisturbed trials' 99th percentiles 0.59, 0.99, 1.42 m/s²; the
  phone-vibration trial 27's median 3.6 m/s². Default 2.0 m/s². Vibration far above the motion
  band integrates to almost no displacement (it can bias the orientation filter's accelerometer
  correction and alias at low rates): it is reported, and distrusted only with
  ``distrust_vibration`` (see the parameter for the measurement behind the default).
- **gap**: an interval longer than ``gap_periods / fs`` (a lost sample or more), a clock that
  does not advance (a jump back, a repeated stamp), or a non-finite value. The sample after a
  gap is flagged (an integrator would stretch it over the gap) and the high-pass filter restarts.

Every distrusted fault also flags the following ``hold_s`` seconds (a tap rings, a gap's first samples
restart the filter). At rates ≤ 2·``motion_band_hz`` / 0.8 there is little band left above
the motion (UTD-MHAD's 50 Hz gives a 20 Hz cut-off, which fast throws reach): there the
shock and vibration tests lose their margin and mainly saturation and gaps are reliable.

``imu_fault_flags`` runs the detector over a whole recording and returns the trusted mask;
``imu_fault_reasons`` also says why each sample was distrusted (``FAULT_REASONS``).
"""

from __future__ import annotations

import math

import numpy as np

FAULT_REASONS = ("ok", "saturation", "shock", "vibration", "gap", "non-finite", "hold")
"""Codes of ``ImuFaultDetector.reason`` / ``imu_fault_reasons``: the first test that failed
(``"hold"``: a trusted-looking sample inside the hold after a fault)."""


class ImuFaultDetector:
    """Causal IMU fault detector; ``push`` one sample at a time, True = trusted.

    Parameters
    ----------
    fs : Hz, nominal sample rate.
    acc_range : m/s², accelerometer full scale per axis (None: no saturation test).
    gyr_range : rad/s, gyroscope full scale per axis (None: no saturation test).
    clip_tolerance : relative margin below the range counted as clipped (default 2e-3, i.e.
        within 0.2 % of full scale: an int16 sensor's last ~65 counts).
    motion_band_hz : Hz, upper edge of arm motion; the high-pass cut-off is
        ``min(motion_band_hz, 0.4 fs)``.
    shock_acc : m/s², high-passed acceleration norm above which a sample is a shock.
    vibration_rms : m/s², RMS of the high-passed acceleration above which it is vibration.
    vibration_window_s : s, time constant of the RMS average.
    gap_periods : an interval longer than this many nominal periods is a gap.
    hold_s : s, samples after a fault that stay distrusted.
    distrust_vibration : whether a vibrating sample is distrusted (``push`` False) or only reported
        (``reason`` "vibration", ``push`` True). Default False, measured: on BROAD trial 27 (a phone
        vibrating through 80 % of the movement) ``RobustFusion`` with those samples distrusted runs on
        the Kinect alone for most of the trial and is 3x worse than ``gated-kalman`` integrating them
        (``benchmarks/real_fusion.py``); vibration far above the motion band integrates to almost
        no displacement.

    Attributes
    ----------
    reason : the ``FAULT_REASONS`` entry of the last pushed sample.
    highpass_norm : m/s², norm of the last high-passed acceleration (NaN before the first sample).
    vibration_level : m/s², the current RMS of the high-passed acceleration.
    cutoff_hz : Hz, the high-pass cut-off used.
    """

    RING_S = 0.1
    """s after a shock during which the high-passed signal is kept out of the vibration RMS (a tap
    rings the sensor's mounting for tens of ms; the 30 Hz high-pass itself settles in ~3 periods)."""

    def __init__(self, fs: float, acc_range: float | None = None, gyr_range: float | None = None,
                 clip_tolerance: float = 2e-3, motion_band_hz: float = 30.0, shock_acc: float = 20.0,
                 vibration_rms: float = 2.0, vibration_window_s: float = 0.25, gap_periods: float = 1.5,
                 hold_s: float = 0.05, distrust_vibration: bool = False) -> None:
        if not (np.isfinite(fs) and fs > 0):
            raise ValueError(f"fs: sample rate must be a positive number of Hz, got {fs}")
        for name, val in (("acc_range", acc_range), ("gyr_range", gyr_range)):
            if val is not None and not (np.isfinite(val) and val > 0):
                raise ValueError(f"{name}: full scale must be > 0 (m/s² or rad/s) or None, got {val}")
        for name, val in (("clip_tolerance", clip_tolerance), ("motion_band_hz", motion_band_hz),
                          ("shock_acc", shock_acc), ("vibration_rms", vibration_rms),
                          ("vibration_window_s", vibration_window_s), ("gap_periods", gap_periods)):
            if not (np.isfinite(val) and val > 0):
                raise ValueError(f"{name}: must be finite and > 0, got {val}")
        if not (np.isfinite(hold_s) and hold_s >= 0):
            raise ValueError(f"hold_s: must be finite and >= 0 s, got {hold_s}")
        if gap_periods <= 1.0:
            raise ValueError(f"gap_periods: must exceed 1 (one nominal period is no gap), got {gap_periods}")
        self.fs = float(fs)
        self.acc_limit = None if acc_range is None else float(acc_range) * (1.0 - clip_tolerance)
        self.gyr_limit = None if gyr_range is None else float(gyr_range) * (1.0 - clip_tolerance)
        self.shock_acc, self.vibration_rms = float(shock_acc), float(vibration_rms)
        self.cutoff_hz = min(float(motion_band_hz), 0.4 * self.fs)
        from scipy.signal import butter  # here, not at module level: importing scipy.signal takes ~0.1 s

        b, a = butter(2, self.cutoff_hz / (0.5 * self.fs), btype="highpass")
        self._b, self._a = b.tolist(), a.tolist()
        self._alpha = 1.0 - math.exp(-1.0 / (vibration_window_s * self.fs))
        self.max_dt = float(gap_periods) / self.fs
        self.hold_samples = int(math.ceil(hold_s * self.fs))
        self.distrusted = frozenset(("saturation", "shock", "gap", "non-finite")) | (
            {"vibration"} if distrust_vibration else set())
        self.reason = "ok"
        self.highpass_norm = math.nan
        self.vibration_level = 0.0
        self._t_last = -math.inf
        self._z1 = self._z2 = None  # biquad state (direct form II transposed), [x, y, z] each
        self._hold = 0
        self.ring_samples = int(math.ceil(self.RING_S * self.fs))
        self._ringing = 0

    def _restart(self, acc: list[float]) -> None:
        """High-pass state in steady state for a constant input ``acc`` [x, y, z] m/s² (output 0)."""
        _, b1, b2 = self._b
        b12 = b1 + b2
        self._z2 = [b2 * a for a in acc]
        self._z1 = [b12 * a for a in acc]

    def _highpass(self, acc: list[float]) -> list[float]:
        """One biquad step (direct form II transposed) per axis: [x, y, z] m/s² in, high-passed out."""
        b0, b1, b2 = self._b
        _, a1, a2 = self._a
        z1, z2 = self._z1, self._z2
        y = [b0 * a + z for a, z in zip(acc, z1)]
        self._z1 = [b1 * a - a1 * v + z for a, v, z in zip(acc, y, z2)]
        self._z2 = [b2 * a - a2 * v for a, v in zip(acc, y)]
        return y

    def push(self, t: float, acc: np.ndarray, gyr: np.ndarray) -> bool:
        """Judge the sample at ``t`` (s) with ``acc`` (3,) m/s² and ``gyr`` (3,) rad/s; True = trusted.

        The caller's arrays are read, never kept or modified. The arithmetic runs per axis on
        Python floats, in the order of numpy's elementwise operations on (3,) arrays (each value
        bit-identical to them; the squared norm summed x, y, z in turn, as ``hp @ hp``).
        """
        a = np.asarray(acc, dtype=float).reshape(3).tolist()
        w = np.asarray(gyr, dtype=float).reshape(3).tolist()
        t = float(t)
        reason = "ok"
        if not (math.isfinite(t) and all(map(math.isfinite, a)) and all(map(math.isfinite, w))):
            reason = "non-finite"
            self.highpass_norm = math.nan
        else:
            dt = t - self._t_last
            if self._z1 is None or not (0.0 < dt <= self.max_dt):
                if self._z1 is not None:  # not the first sample: a gap, a repeat or a jump back
                    reason = "gap"
                self._restart(a)
            self._t_last = t
            h0, h1, h2 = self._highpass(a)
            norm = math.sqrt(h0 * h0 + h1 * h1 + h2 * h2)
            self.highpass_norm = norm
            shock = norm > self.shock_acc
            if shock:
                self._ringing = self.ring_samples
            elif self._ringing > 0:  # a tap's ringing is not vibration: kept out of the RMS
                self._ringing -= 1
            else:
                self.vibration_level = math.sqrt((1.0 - self._alpha) * self.vibration_level**2 + self._alpha * norm * norm)
            if reason == "ok":
                if (self.acc_limit is not None and max(map(abs, a)) >= self.acc_limit) or (
                        self.gyr_limit is not None and max(map(abs, w)) >= self.gyr_limit):
                    reason = "saturation"
                elif shock:
                    reason = "shock"
                elif self.vibration_level > self.vibration_rms:
                    reason = "vibration"
        if reason in self.distrusted:
            self._hold = self.hold_samples
        elif self._hold > 0:
            self._hold -= 1
            reason = "hold"
        self.reason = reason
        return reason not in self.distrusted and reason != "hold"


def imu_fault_reasons(t: np.ndarray, acc: np.ndarray, gyr: np.ndarray, fs: float | None = None,
                      saturated: np.ndarray | None = None, **params: float) -> np.ndarray:
    """(N,) int codes into ``FAULT_REASONS`` for every sample, from ``ImuFaultDetector``.

    Parameters
    ----------
    t : (N,) s. acc : (N, 3) m/s². gyr : (N, 3) rad/s.
    fs : Hz, nominal rate (default: the median interval's).
    saturated : (N,) bool, samples a loader already flagged as clipped (e.g.
        ``ImuRecording.saturated``); they count as saturation.
    params : the detector's keyword parameters (``acc_range``, ``shock_acc``, ...).
    """
    t = np.asarray(t, dtype=float)
    acc, gyr = np.asarray(acc, dtype=float), np.asarray(gyr, dtype=float)
    if t.ndim != 1 or acc.shape != (t.size, 3) or gyr.shape != (t.size, 3):
        raise ValueError(f"imu_fault_flags: expected t (N,), acc (N, 3), gyr (N, 3); got {t.shape}, {acc.shape}, {gyr.shape}")
    if saturated is not None:
        saturated = np.asarray(saturated, dtype=bool)
        if saturated.shape != t.shape:
            raise ValueError(f"saturated: expected ({t.size},) bool, got {saturated.shape}")
    if fs is None:
        if t.size < 2:
            raise ValueError("imu_fault_flags: need fs for fewer than 2 samples")
        fs = 1.0 / float(np.median(np.diff(t)))
    det = ImuFaultDetector(fs, **params)
    codes = np.zeros(t.size, dtype=np.int8)
    sat_code, hold_code = FAULT_REASONS.index("saturation"), FAULT_REASONS.index("hold")
    hold = 0
    for k in range(t.size):
        det.push(t[k], acc[k], gyr[k])
        code = FAULT_REASONS.index(det.reason)
        if saturated is not None and saturated[k] and code in (0, hold_code):
            code, hold = sat_code, det.hold_samples + 1
        elif code == 0 and hold > 0:
            code = hold_code
        hold = max(hold - 1, 0)
        codes[k] = code
    return codes


def imu_fault_flags(t: np.ndarray, acc: np.ndarray, gyr: np.ndarray, fs: float | None = None,
                    saturated: np.ndarray | None = None, **params: float) -> np.ndarray:
    """(N,) bool, True where the IMU sample is trusted (its reason is "ok", or "vibration" unless
    ``distrust_vibration``).

    Causal: the flag of sample k depends on samples 0..k only. Inputs as ``imu_fault_reasons``.
    """
    codes = imu_fault_reasons(t, acc, gyr, fs=fs, saturated=saturated, **params)
    trusted = [FAULT_REASONS.index("ok")] + ([] if params.get("distrust_vibration") else [FAULT_REASONS.index("vibration")])
    return np.isin(codes, trusted)


__all__ = ["FAULT_REASONS", "ImuFaultDetector", "imu_fault_flags", "imu_fault_reasons"]

"""Zero-velocity (rest) detection: the SHOE likelihood-ratio test with hysteresis and minimum durations.

The statistic is the stance hypothesis optimal estimator (SHOE) of Skog, Händel, Nilsson and
Rantakokko, "Zero-velocity detection: an algorithm evaluation", IEEE Trans. Biomed. Eng. 57(11),
2010: over a centred window of W samples,

    T(n) = 1/W · Σ_k [ ||a_k - g·ā/||ā|| ||² / σa²  +  ||ω_k - b_ω||² / σω² ],

with ā the window mean of the specific force, g the local gravity magnitude and b_ω the gyro
bias. A low T means the samples are explained by a still sensor.

SHOE alone cannot see a smooth translation without rotation (the paper's slide along a table):
the window-mean direction ā/||ā|| follows the tilted apparent gravity. So the test that decides
is the same likelihood ratio with g·ā/||ā|| replaced by a *reference* specific force u (body
frame): the mean specific force measured over the current rest, carried through motion by
integrating the gyroscope (du/dt = -ω × u, norm kept). Using the measured u rather than g makes
the test insensitive to an accelerometer bias, which changes the measured norm at rest with the
orientation (a ±40 mg part shifts it by up to 0.4 m/s²); where there is no reference yet, u is
the window mean ā, i.e. SHOE with g = ||ā|| (acceleration variance plus gyro energy). Then:

1. hysteresis: rest begins where T_ref < ``threshold`` and ends where T_ref >=
   ``threshold·exit_ratio``; if the carried reference has drifted (a long motion with a residual
   gyro bias, or a gyro scale error over a large turn), rest also begins after ``recover``
   seconds of uninterrupted SHOE T < ``threshold`` once the motion has lasted ``recover_after``
   seconds or turned the sensor by ``recover_rotation`` degrees, and the reference restarts from the
   window mean there; until the first rest there is no reference and the test is plain SHOE;
2. a motion run shorter than ``min_motion`` with rest on *both* sides becomes rest (flicker);
3. a rest run shorter than ``min_rest`` becomes motion;
4. each rest run loses ``margin`` seconds at both ends where it borders motion (the test reacts
   to a motion's gentle start and end a little late; integrating a few still samples costs
   nothing, zeroing moving ones costs drift).

Runs touching the start or end of the recording are never extended into rest: a recording that
starts or ends in motion keeps that motion, and one with no still stretch has no rest at all.

``detect_zero_velocity`` is the batch form; ``ZeroVelocityDetector`` makes the same decisions one
sample at a time with a fixed delay of ``delay`` samples (half the window, plus
``min_motion - 1``, ``min_rest - 1`` and ``margin`` samples). ``ZeroLagRestDetector`` is the
zero-delay form for live outputs: the same test over a trailing window, with causal run-length
rules (its docstring says what it gives up).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import math

import numpy as np

STANDARD_GRAVITY = 9.80665
"""m/s², g of ``shoe_statistic`` when none is given, and ``estimate_rest_reference``'s fallback."""


@dataclass(frozen=True)
class ZeroVelocityParams:
    """Detector settings (units in brackets); see the module docstring for their role.

    window : [s] length of the centred SHOE window (W = 2·round(window·fs/2) + 1 samples, >= 3).
    sigma_acc : [m/s²] accelerometer noise scale σa of the test.
    sigma_gyr : [rad/s] gyroscope noise scale σω of the test.
    threshold : [-] γ: rest begins where the test statistic is below γ.
    exit_ratio : [-] >= 1; rest ends where it reaches γ·exit_ratio.
    min_rest : [s] shorter rest runs become motion.
    min_motion : [s] shorter motion runs between two rests become rest.
    margin : [s] trimmed from each end of a rest run where it borders motion.
    recover : [s] of uninterrupted SHOE quiet that starts a rest without the carried reference,
    recover_after : [s] ... but only after a motion at least this long, or
    recover_rotation : [deg] ... after the sensor turned at least this much since the last rest
        (gyro scale errors make the carried reference stale after a large turn); without either,
        SHOE alone would take the middle of a smooth translation for a rest.
    """

    window: float = 0.1
    sigma_acc: float = 0.05
    sigma_gyr: float = 0.02
    threshold: float = 5.0
    exit_ratio: float = 1.2
    min_rest: float = 0.4
    min_motion: float = 0.05
    margin: float = 0.05
    recover: float = 0.5
    recover_after: float = 5.0
    recover_rotation: float = 10.0

    def __post_init__(self) -> None:
        for name in ("window", "sigma_acc", "sigma_gyr", "threshold"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name}: must be a positive number, got {value}")
        if not self.exit_ratio >= 1.0:
            raise ValueError(f"exit_ratio: must be >= 1 (rest must end above where it begins), got {self.exit_ratio}")
        for name in ("min_rest", "min_motion", "margin", "recover", "recover_after", "recover_rotation"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name}: must be >= 0, got {getattr(self, name)}")

    def half_window(self, fs: float) -> int:
        """h, the samples on each side of the window centre (W = 2h + 1)."""
        return max(1, int(round(self.window * fs / 2.0)))

    def run_lengths(self, fs: float) -> tuple[int, int, int]:
        """(min_motion, min_rest, margin) in samples."""
        return int(round(self.min_motion * fs)), int(round(self.min_rest * fs)), int(round(self.margin * fs))

    def delay(self, fs: float) -> int:
        """Samples between an input and its decision in the streaming form."""
        m1, m2, m3 = self.run_lengths(fs)
        return self.half_window(fs) + max(m1 - 1, 0) + max(m2 - 1, 0) + m3


def _check_inputs(acc: np.ndarray, gyr: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    acc = np.asarray(acc, dtype=float)
    gyr = np.asarray(gyr, dtype=float)
    if acc.ndim != 2 or acc.shape[1] != 3:
        raise ValueError(f"acc: expected shape (N, 3) m/s², got {acc.shape}")
    if gyr.shape != acc.shape:
        raise ValueError(f"gyr: expected shape {acc.shape} to match acc, got {gyr.shape}")
    if not (np.all(np.isfinite(acc)) and np.all(np.isfinite(gyr))):
        raise ValueError("acc, gyr: NaN or inf samples; drop or interpolate them first")
    if not (np.isfinite(fs) and fs > 0):
        raise ValueError(f"fs: sample rate must be a positive number of Hz, got {fs}")
    return acc, gyr


def _window_sums(values: np.ndarray, h: int) -> tuple[np.ndarray, np.ndarray]:
    """Sums of ``values`` (N, ...) over the centred windows [n-h, n+h] clipped to the recording,
    and the sample count of each window."""
    n = values.shape[0]
    csum = np.concatenate([np.zeros((1,) + values.shape[1:]), np.cumsum(values, axis=0)])
    idx = np.arange(n)
    lo = np.maximum(idx - h, 0)
    hi = np.minimum(idx + h + 1, n)
    return csum[hi] - csum[lo], (hi - lo).astype(float)


def window_sums(acc: np.ndarray, rate: np.ndarray, h: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Centred window sums (half width ``h`` samples) of acc (N, 3) m/s² and rate (N, 3) rad/s:
    S1 = Σa (N, 3), S2 = Σ||a||² (N,), G2 = Σ||ω||² (N,) and counts (N,)."""
    s1, count = _window_sums(acc, h)
    s2, _ = _window_sums(np.einsum("ij,ij->i", acc, acc), h)
    g2, _ = _window_sums(np.einsum("ij,ij->i", rate, rate), h)
    return s1, s2, g2, count


def shoe_statistic(
    acc: np.ndarray,
    gyr: np.ndarray,
    fs: float,
    gravity: float = STANDARD_GRAVITY,
    gyro_bias: np.ndarray | None = None,
    params: ZeroVelocityParams | None = None,
) -> np.ndarray:
    """The SHOE test statistic T(n) (N,), dimensionless, for ``acc`` (N, 3) m/s², ``gyr`` (N, 3) rad/s.

    Windows at the ends of the recording are clipped to the samples that exist.
    """
    params = params or ZeroVelocityParams()
    acc, gyr = _check_inputs(acc, gyr, fs)
    bias = np.zeros(3) if gyro_bias is None else np.asarray(gyro_bias, dtype=float)
    s1, s2, g2, count = window_sums(acc, gyr - bias, params.half_window(fs))
    acc_term = (s2 - 2.0 * gravity * np.linalg.norm(s1, axis=1) + count * gravity**2) / params.sigma_acc**2
    return (acc_term + g2 / params.sigma_gyr**2) / count


def estimate_rest_reference(
    acc: np.ndarray, gyr: np.ndarray, fs: float, params: ZeroVelocityParams | None = None
) -> tuple[float, np.ndarray]:
    """Gravity magnitude g (m/s²) and gyro bias b_ω (3,) rad/s from the quietest windows.

    Quiet means low window *variance* of the specific force and of the angular rate (which,
    unlike the SHOE statistic, does not depend on g or b_ω): variance statistic below
    ``params.threshold``. g is the median norm of those windows' mean specific force and b_ω the
    median of their mean angular rate. With fewer quiet samples than one window (no still
    stretch in the recording) the defaults g = 9.80665 and b_ω = 0 are returned.
    """
    params = params or ZeroVelocityParams()
    acc, gyr = _check_inputs(acc, gyr, fs)
    h = params.half_window(fs)
    s_acc, s2, _, count = window_sums(acc, gyr, h)
    s_gyr, _ = _window_sums(gyr, h)
    mean_acc = s_acc / count[:, None]
    mean_gyr = s_gyr / count[:, None]
    sq_gyr, _ = _window_sums(np.einsum("ij,ij->i", gyr, gyr), h)
    var_acc = s2 / count - np.einsum("ij,ij->i", mean_acc, mean_acc)
    var_gyr = sq_gyr / count - np.einsum("ij,ij->i", mean_gyr, mean_gyr)
    quiet = var_acc / params.sigma_acc**2 + var_gyr / params.sigma_gyr**2 < params.threshold
    if quiet.sum() < 2 * h + 1:
        return STANDARD_GRAVITY, np.zeros(3)
    return float(np.median(np.linalg.norm(mean_acc[quiet], axis=1))), np.median(mean_gyr[quiet], axis=0)


class HysteresisState:
    """The reference-carrying hysteresis of one stream (module docstring, step 1), one sample at a time.

    The arithmetic of ``zero_velocity_kernels.hysteresis_step`` (the batch form's compiled kernel)
    on Python floats, in the same order, so its decisions and state are bit-identical to it
    (``tests/test_replay_kernels.py``) without importing numba. State: ``rest`` (1.0 or 0.0),
    ``quiet_run`` and ``motion_run`` (samples), ``ref_count`` (rest samples in the reference),
    ``u`` (3,) m/s² reference specific force, ``ref_sum`` (3,) m/s² its running sum, ``rotation``
    (rad turned since the last rest).
    """

    __slots__ = ("rest", "quiet_run", "ref_count", "u0", "u1", "u2", "r0", "r1", "r2", "motion_run", "rotation")

    def __init__(self) -> None:
        self.rest = self.quiet_run = self.ref_count = self.motion_run = self.rotation = 0.0
        self.u0 = self.u1 = self.u2 = self.r0 = self.r1 = self.r2 = 0.0

    def step(self, s1, s2: float, g2: float, count: float, rate, dt: float, sig_a2: float, sig_g2: float,
             enter: float, leave: float, recover_len: float, recover_after: float, recover_rotation: float) -> bool:
        """One sample: window sums ``s1`` (3,) m/s², ``s2`` m²/s⁴, ``g2`` rad²/s², ``count``; the
        sample's bias-corrected rate (3,) rad/s; ``dt`` s since the previous sample; the settings
        of ``hysteresis_settings``. Returns rest. (The state is read into locals once and written
        back once; the arithmetic is the kernel's, operation for operation.)"""
        s10, s11, s12 = float(s1[0]), float(s1[1]), float(s1[2])
        rest, ref_count = self.rest, self.ref_count
        if ref_count == 0.0:  # no reference yet: the window's own mean (the test is then SHOE's)
            u0, u1, u2 = s10 / count, s11 / count, s12 / count
        elif rest == 0.0:  # in motion: carry the reference with the gyroscope, du/dt = -ω × u
            u0, u1, u2 = self.u0, self.u1, self.u2
            w0, w1, w2 = float(rate[0]), float(rate[1]), float(rate[2])
            size = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
            c0 = w1 * u2 - w2 * u1
            c1 = w2 * u0 - w0 * u2
            c2 = w0 * u1 - w1 * u0
            u0 -= dt * c0
            u1 -= dt * c1
            u2 -= dt * c2
            self.rotation += dt * math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
            norm = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
            u0 *= size / norm
            u1 *= size / norm
            u2 *= size / norm
        else:
            u0, u1, u2 = self.u0, self.u1, self.u2
        gyro_term = g2 / sig_g2
        norm_s1_sq = s10 * s10 + s11 * s11 + s12 * s12
        shoe = ((s2 - norm_s1_sq / count) / sig_a2 + gyro_term) / count
        uu = u0 * u0 + u1 * u1 + u2 * u2
        ref = ((s2 - 2.0 * (u0 * s10 + u1 * s11 + u2 * s12) + count * uu) / sig_a2 + gyro_term) / count
        quiet_run = self.quiet_run = self.quiet_run + 1.0 if shoe < enter else 0.0
        motion_run = self.motion_run = 0.0 if rest == 1.0 else self.motion_run + 1.0
        if rest == 1.0:
            if ref >= leave:
                rest = self.rest = 0.0
        elif ref < enter or (quiet_run >= recover_len
                             and (motion_run >= recover_after or self.rotation >= recover_rotation)):
            rest = self.rest = 1.0
            ref_count = 0.0
            self.rotation = 0.0
            self.r0 = self.r1 = self.r2 = 0.0
        if rest == 1.0:  # the reference is the mean specific force over this rest
            ref_count += 1.0
            r0, r1, r2 = self.r0 + s10 / count, self.r1 + s11 / count, self.r2 + s12 / count
            self.r0, self.r1, self.r2 = r0, r1, r2
            u0, u1, u2 = r0 / ref_count, r1 / ref_count, r2 / ref_count
        self.ref_count = ref_count
        self.u0, self.u1, self.u2 = u0, u1, u2
        return rest == 1.0

    def as_array(self) -> np.ndarray:
        """(11,) the state in the kernel's layout: [rest, quiet_run, ref_count, u (3), ref_sum (3),
        motion_run, rotation]."""
        return np.array([self.rest, self.quiet_run, self.ref_count, self.u0, self.u1, self.u2,
                         self.r0, self.r1, self.r2, self.motion_run, self.rotation])


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run-length encoding of a bool mask: (starts, stops, values)."""
    if mask.size == 0:
        return np.zeros(0, int), np.zeros(0, int), np.zeros(0, bool)
    change = np.flatnonzero(mask[1:] != mask[:-1]) + 1
    starts = np.concatenate([[0], change])
    stops = np.concatenate([change, [mask.size]])
    return starts, stops, mask[starts]


def _fill_short_motion(mask: np.ndarray, min_len: int) -> np.ndarray:
    """Motion runs shorter than ``min_len`` with rest on both sides become rest."""
    out = mask.copy()
    starts, stops, values = _runs(mask)
    for i in range(1, len(starts) - 1):
        if not values[i] and stops[i] - starts[i] < min_len:
            out[starts[i] : stops[i]] = True
    return out


def _drop_short_rest(mask: np.ndarray, min_len: int) -> np.ndarray:
    """Rest runs shorter than ``min_len`` become motion."""
    out = mask.copy()
    starts, stops, values = _runs(mask)
    for a, b, v in zip(starts, stops, values):
        if v and b - a < min_len:
            out[a:b] = False
    return out


def _erode_rest(mask: np.ndarray, margin: int) -> np.ndarray:
    """Each rest run loses ``margin`` samples at each end that borders motion."""
    out = mask.copy()
    if margin == 0:
        return out
    starts, stops, values = _runs(mask)
    for a, b, v in zip(starts, stops, values):
        if v:
            lo = a + margin if a > 0 else a
            hi = b - margin if b < mask.size else b
            out[a:b] = False
            if hi > lo:
                out[lo:hi] = True
    return out


def hysteresis_settings(fs: float, params: ZeroVelocityParams) -> tuple[float, ...]:
    """The hysteresis step's settings at ``fs`` Hz: (σa² (m/s²)², σω² (rad/s)², enter and leave
    thresholds, recover and recover_after in samples, recover_rotation in rad)."""
    return (params.sigma_acc**2, params.sigma_gyr**2, params.threshold, params.threshold * params.exit_ratio,
            float(int(round(params.recover * fs))), float(int(round(params.recover_after * fs))),
            float(np.radians(params.recover_rotation)))


def detect_zero_velocity(
    acc: np.ndarray,
    gyr: np.ndarray,
    fs: float,
    gyro_bias: np.ndarray | None = None,
    t: np.ndarray | None = None,
    **params: float,
) -> np.ndarray:
    """Rest mask (N,) bool for body-frame ``acc`` (N, 3) m/s² and ``gyr`` (N, 3) rad/s at ``fs`` Hz.

    ``gyro_bias`` ((3,) rad/s) defaults to ``estimate_rest_reference``'s;
    ``t`` (N,) s gives the sample instants for carrying the reference (default k/fs); the other
    keywords are the fields of ``ZeroVelocityParams``. Inputs are not modified.
    """
    settings = ZeroVelocityParams(**params)
    acc, gyr = _check_inputs(acc, gyr, fs)
    if gyro_bias is None:
        gyro_bias = estimate_rest_reference(acc, gyr, fs, settings)[1]
    rate = gyr - np.asarray(gyro_bias, dtype=float)
    dt = np.full(acc.shape[0], 1.0 / fs) if t is None else np.diff(np.asarray(t, dtype=float), prepend=np.nan)
    if t is not None and dt.shape != (acc.shape[0],):
        raise ValueError(f"t: expected shape ({acc.shape[0]},), got {np.shape(t)}")
    dt[0] = 1.0 / fs
    s1, s2, g2, count = window_sums(acc, rate, settings.half_window(fs))
    from .zero_velocity_kernels import hysteresis  # numba, imported by the batch form only

    rest = hysteresis(s1, s2, g2, count, np.ascontiguousarray(rate), dt, *hysteresis_settings(fs, settings))
    m1, m2, m3 = settings.run_lengths(fs)
    return _erode_rest(_drop_short_rest(_fill_short_motion(rest, m1), m2), m3)


def _init_settings(detector: "ZeroVelocityDetector | ZeroLagRestDetector", fs: float,
                   gyro_bias: np.ndarray | None, params: dict) -> None:
    """The settings both streaming detectors keep: ``fs`` (Hz, checked), ``params``
    (``ZeroVelocityParams``) and ``gyro_bias`` ((3,) rad/s, a copy; zeros by default)."""
    if not (np.isfinite(fs) and fs > 0):
        raise ValueError(f"fs: sample rate must be a positive number of Hz, got {fs}")
    detector.fs = float(fs)
    detector.params = ZeroVelocityParams(**params)
    detector.gyro_bias = np.zeros(3) if gyro_bias is None else np.asarray(gyro_bias, dtype=float).copy()


def _buffer_sample(detector: "ZeroVelocityDetector | ZeroLagRestDetector", acc: np.ndarray, gyr: np.ndarray) -> list[float]:
    """Check one sample ((3,) m/s², (3,) rad/s, finite) and write it into a streaming detector's
    ring of the last W samples (each at i and i + W, so the window is one contiguous slice);
    returns its bias-corrected angular rate [x, y, z] rad/s (each axis ``gyr - gyro_bias``'s value)."""
    acc = np.asarray(acc, dtype=float)
    gyr = np.asarray(gyr, dtype=float)
    if acc.shape != (3,) or gyr.shape != (3,):
        raise ValueError(f"acc, gyr: expected one sample of shape (3,) each, got {acc.shape} and {gyr.shape}")
    if not all(map(math.isfinite, acc.tolist() + gyr.tolist())):  # cheaper than np.isfinite + all for 6 values
        raise ValueError("acc, gyr: NaN or inf sample; drop or interpolate it first")
    w, slot = detector._w, detector._received % detector._w
    detector._acc_ring[slot] = detector._acc_ring[slot + w] = acc
    rate = np.subtract(gyr, detector.gyro_bias, out=detector._rate_ring[slot])  # written in place, then copied
    detector._rate_ring[slot + w] = rate
    detector._received += 1
    return rate.tolist()


class ZeroVelocityDetector:
    """Streaming zero-velocity detector: the decisions of ``detect_zero_velocity``, one sample at a time.

    ``update(acc, gyr)`` takes one sample ((3,) m/s², (3,) rad/s) and returns the decision for
    the sample ``delay`` steps earlier (True = rest), or None while the first ``delay`` samples
    are pending; ``flush()`` returns the decisions still pending at the end of the recording.
    With the same ``gyro_bias`` (and uniform sampling at ``fs``) the concatenated outputs equal
    the batch mask.

    Parameters
    ----------
    fs : Hz.
    gyro_bias : (3,) rad/s (default zeros).
    **params : the fields of ``ZeroVelocityParams``.

    Attributes
    ----------
    delay : int, samples between an input and its decision; ``delay / fs`` seconds.
    """

    def __init__(self, fs: float, gyro_bias: np.ndarray | None = None, **params: float):
        _init_settings(self, fs, gyro_bias, params)
        self._h = self.params.half_window(fs)
        self._m1, self._m2, self._m3 = self.params.run_lengths(fs)
        self._settings = hysteresis_settings(fs, self.params)
        self.delay = self.params.delay(fs)
        # the last W = 2h + 1 samples, each written twice (at i and i + W of a 2W ring) so that they
        # are always one contiguous slice, oldest first (no list or array built per sample)
        self._w = 2 * self._h + 1
        self._acc_ring = np.zeros((2 * self._w, 3))
        self._rate_ring = np.zeros((2 * self._w, 3))
        self._received = 0
        self._state = HysteresisState()
        # stage 1 (fill short motion)
        self._seen_rest = False
        self._motion_pending = 0
        self._motion_decided = False
        # stage 2 (drop short rest)
        self._rest_pending = 0
        self._rest_decided = False
        # stage 3 (erode rest ends): rest samples held back, and whether the rest follows motion
        self._held = 0
        self._rest_index = 0
        self._stage3_seen = 0
        self._follows_motion = False
        self._out: deque[bool] = deque()
        self._emitted = 0

    def _window(self) -> tuple[np.ndarray, np.ndarray]:
        """Views of the buffered samples (acc, rate), oldest first: the last min(received, W)."""
        size = min(self._received, self._w)
        end = (self._received - 1) % self._w + 1 + self._w
        return self._acc_ring[end - size:end], self._rate_ring[end - size:end]

    def _decide(self, lo: int, centre: int) -> None:
        """Hysteresis step for the window of buffered samples [lo, end) centred on buffer index ``centre``."""
        acc_window, rate_window = self._window()
        a = acc_window[lo:]
        w = rate_window[lo:]
        rest = self._state.step(np.add.reduce(a, 0), float(np.einsum("ij,ij->", a, a)), float(np.einsum("ij,ij->", w, w)),
                                float(a.shape[0]), rate_window[centre], 1.0 / self.fs, *self._settings)
        self._stage1(bool(rest))

    def _stage1(self, rest: bool) -> None:
        if rest:
            if self._motion_pending:
                for _ in range(self._motion_pending):
                    self._stage2(True)
                self._motion_pending = 0
            self._motion_decided = False
            self._seen_rest = True
            self._stage2(True)
        elif self._seen_rest and not self._motion_decided and self._m1 > 0:
            self._motion_pending += 1
            if self._motion_pending >= self._m1:
                for _ in range(self._motion_pending):
                    self._stage2(False)
                self._motion_pending = 0
                self._motion_decided = True
        else:
            self._stage2(False)

    def _stage2(self, rest: bool) -> None:
        if rest:
            if self._rest_decided:
                self._stage3(True)
                return
            self._rest_pending += 1
            if self._rest_pending >= self._m2:
                for _ in range(self._rest_pending):
                    self._stage3(True)
                self._rest_pending = 0
                self._rest_decided = True
        else:
            for _ in range(self._rest_pending):
                self._stage3(False)
            self._rest_pending = 0
            self._rest_decided = False
            self._stage3(False)

    def _stage3(self, rest: bool) -> None:
        if rest:
            if self._rest_index == 0:
                self._follows_motion = self._stage3_seen > 0
            self._rest_index += 1
            self._stage3_seen += 1
            if self._follows_motion and self._rest_index <= self._m3:  # a rest's first `margin` samples
                self._out.append(False)
                return
            self._held += 1
            if self._held > self._m3:  # more than `margin` rest samples held: the oldest stays rest
                self._held -= 1
                self._out.append(True)
        else:
            self._out.extend([False] * self._held)  # a rest's last `margin` samples before motion
            self._held = 0
            self._rest_index = 0
            self._stage3_seen += 1
            self._out.append(False)

    def update(self, acc: np.ndarray, gyr: np.ndarray) -> bool | None:
        """Feed one sample; return the decision for the sample ``delay`` steps back, or None."""
        _buffer_sample(self, acc, gyr)
        centre = self._received - 1 - self._h
        if centre >= 0:
            self._decide_centre(centre, self._received)
        return self._pop()

    def _decide_centre(self, centre: int, end: int) -> None:
        size = min(self._received, self._w)
        first = end - size  # sample index of the oldest buffered sample
        lo = max(0, centre - self._h) - first
        self._decide(lo, centre - first)

    def _pop(self) -> bool | None:
        if self._received - self._emitted > self.delay:
            self._emitted += 1
            return self._out.popleft()
        return None

    def flush(self) -> list[bool]:
        """Decisions for every sample not yet returned, in order; the detector is then spent."""
        n = self._received
        for centre in range(max(0, n - self._h), n):
            self._decide_centre(centre, n)
        # end of recording: pending motion is not bounded by rest; a pending short rest is dropped;
        # held rest samples at the very end border no motion and stay rest
        for _ in range(self._motion_pending):
            self._stage2(False)
        self._motion_pending = 0
        if not self._rest_decided and self._rest_pending:
            for _ in range(self._rest_pending):
                self._stage3(False)
            self._rest_pending = 0
        self._out.extend([True] * self._held)
        self._held = 0
        rest = list(self._out)
        self._out.clear()
        self._emitted = n
        return rest


class ZeroLagRestDetector:
    """Zero-delay streaming rest detector: each sample's decision from that sample and the ones before it.

    The live pipeline's detector, for outputs that must not wait: ``update(acc, gyr)`` returns
    the decision for the sample just given (``delay`` = 0). The statistic and the hysteresis are
    ``ZeroVelocityDetector``'s (the reference-carrying SHOE test, module docstring, step 1), over
    the *trailing* window of the last W samples instead of the centred one; the run-length rules
    become their causal forms:

    - a rest is declared only after ``min_rest`` of uninterrupted quiet (steps 3 and 4: the first
      ``min_rest`` s of every rest, which cover its ``margin``, stay motion);
    - motion is declared at the first non-quiet sample (no look-ahead can undo it); a motion run
      shorter than ``min_motion`` does not restart the ``min_rest`` count of the rest it
      interrupts (step 2's flicker rule, applied to the samples after the flicker only).

    Compared with the centred form it gives up the first ``min_rest`` s of every rest and the
    trimming of the rest's end (a motion's gentle start is zeroed for up to half a window); it
    never decides a sample from samples after it. ``flush()`` returns nothing (every decision is out).

    Parameters: as ``ZeroVelocityDetector`` (fs Hz, gyro_bias (3,) rad/s, ``ZeroVelocityParams`` fields).
    """

    delay = 0

    def __init__(self, fs: float, gyro_bias: np.ndarray | None = None, **params: float):
        _init_settings(self, fs, gyro_bias, params)
        self._w = 2 * self.params.half_window(fs) + 1
        self._m1, self._m2, _ = self.params.run_lengths(fs)
        self._settings = hysteresis_settings(fs, self.params)
        self._dt = 1.0 / self.fs
        # the last W samples, each written twice (at i and i + W of a 2W ring): one contiguous slice
        self._acc_ring = np.zeros((2 * self._w, 3))
        self._rate_ring = np.zeros((2 * self._w, 3))
        self._received = 0
        self._state = HysteresisState()
        self._quiet_run = 0  # samples of the current quiet run (flickers shorter than min_motion kept)
        self._gap = 0  # non-quiet samples since the last quiet one

    def update(self, acc: np.ndarray, gyr: np.ndarray) -> bool:
        """Feed one sample ((3,) m/s², (3,) rad/s, finite); return its decision (True = rest)."""
        rate = _buffer_sample(self, acc, gyr)
        size = min(self._received, self._w)
        end = (self._received - 1) % self._w + 1 + self._w
        a = self._acc_ring[end - size:end]
        w = self._rate_ring[end - size:end]
        # np.add.reduce: ndarray.sum's kernel without its Python wrapper
        # (the same sums)
        quiet = self._state.step(np.add.reduce(a, 0), float(np.einsum("ij,ij->", a, a)),
                                 float(np.einsum("ij,ij->", w, w)), float(size), rate, self._dt, *self._settings)
        if quiet:
            self._quiet_run = self._quiet_run + 1 if self._gap < max(self._m1, 1) else 1
            self._gap = 0
            return self._quiet_run >= max(self._m2, 1)
        self._gap += 1
        return False

    def flush(self) -> list[bool]:
        """No decision is ever pending: an empty list (the interface of ``ZeroVelocityDetector``)."""
        return []

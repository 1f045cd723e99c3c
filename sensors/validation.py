"""Checks run once when a data-model object is built.

Every check copies its input (the caller's array is never modified), returns a read-only float
array, and raises ``ValueError`` whose message names the field, the problem and the fix.

Gyro units (``check_rate_units``: peak, rest and tilt tests), measured on the shipped recordings
(``tests/test_gyro_units.py``, ``pytest -s`` prints the counts): in rad/s none of the 215
UTD-MHAD trials, 5 BROAD trials and the skip session is refused (the rest statistic at most
0.081 rad/s against the 0.5 limit); converted to deg/s all 221 are refused. The two tests that do
not need a fast motion catch UTD-MHAD 91 of 215 (rest 20: every trial with a still window; tilt
89), BROAD 3 of 5 (rest 2, tilt 2) and the skip session 0 of 1; a slow deg/s recording with
neither a still moment (offset above 0.5 deg/s) nor enough tilt passes.
"""

from __future__ import annotations

import numpy as np

STANDARD_GRAVITY = 9.80665
"""m/s², used to tell accelerations in g from accelerations in m/s²."""

MAX_PLAUSIBLE_RATE = 40.0
"""rad/s. No MEMS gyroscope measures beyond ±2000 deg/s (34.9 rad/s); larger values are deg/s."""

MAX_PLAUSIBLE_POSITION = 20.0
"""m. Kinect sees 0.5-4.5 m; a median coordinate beyond this is millimetres."""

MAX_PLAUSIBLE_INTERVAL = 0.5
"""s. A median sample interval beyond this (below 2 Hz) is no IMU or Kinect stream in seconds:
IMUs sample at 10 Hz and more, the Kinect at 30 Hz; such times are milliseconds or microseconds."""

DEG_PER_S_SCALE_LIMIT = 0.13
"""Tilt-consistency scale below which an angular rate is deg/s: the geometric mean of 1 (rad/s)
and pi/180 = 0.0175 (deg/s read as rad/s). On the shipped recordings in rad/s whose fit is
determined (``TILT_MIN_CORRELATION``: 2 BROAD trials, 11 UTD-MHAD trials, the simulated wrist-raise
and reach-return) the scale is 0.52-1.26 in magnitude, the same data in deg/s 0.009-0.022: a factor
of 4 or more from the limit either way. On the 215 UTD-MHAD trials of the larger shared set, 89
fits are determined, at 0.51-2.43."""

TILT_MIN_CORRELATION = 0.4
"""|r| from which the tilt-consistency fit is taken as determined. Fast motions (most UTD-MHAD
trials) give |r| of 0-0.4 because their linear acceleration hides the gravity direction; then only
the peak test (``MAX_PLAUSIBLE_RATE``) and the rest test (``REST_RATE_LIMIT``) apply."""

TILT_WINDOW = 0.1
"""s, the window over which the accelerometer direction and the rate are averaged."""

TILT_NEAR_GRAVITY = 1.5
"""m/s², windows whose mean specific force is within this of g are used (tilt dominates)."""

REST_WINDOW = 0.5
"""s, the window over which ``rest_tilt_rate`` takes the accelerometer's spread and the rate."""

REST_ACC_STD = 0.15
"""m/s², the spread (root of the summed per-axis variances over ``REST_WINDOW``) below which the
accelerometer is still: all 5 BROAD trials have such windows (their rests), 20 of the 215
UTD-MHAD trials (their gestures rarely pause). A looser bound admits moving windows where the
specific force keeps its direction while the sensor turns (a swing), where a rad/s rate
perpendicular to gravity is no longer only offset and noise."""

REST_NEAR_GRAVITY = 0.5
"""m/s², a still window's mean specific force is within this of g."""

REST_RATE_LIMIT = 0.5
"""rad/s. Where the accelerometer is still the sensor is not tilting, so the rate perpendicular to
gravity is the gyroscope's offset and noise: in rad/s below 0.35 (±20 deg/s, the widest
zero-rate offset of common MEMS gyroscopes) plus about 0.01 of noise. Above this limit the rate is
deg/s. On the shipped recordings in rad/s with a still window (the 5 BROAD trials, 20 of the 215
UTD-MHAD trials) ``rest_tilt_rate`` is at most 0.081 (UTD-MHAD; BROAD at most 0.009): a factor 6
below; the simulated presets on x-move (10 seeds each) reach 0.26 (mpu6050's offsets). Figures
from ``pytest -s tests/test_gyro_units.py``."""

MAX_ARM_REACH = 2.0
"""m. Farthest plausible displacement of a wrist from where a recording starts: an arm reaches
about 0.8 m from the shoulder, and a standing patient may lean or step; a track beyond this has
drifted (or its units are wrong)."""


def frozen_copy(values: np.ndarray, dtype: type = float) -> np.ndarray:
    """Return a read-only copy of ``values`` as ``dtype``; the caller's array stays writable."""
    out = np.array(values, dtype=dtype, copy=True)
    out.setflags(write=False)
    return out


def as_time(t: np.ndarray, field: str = "t") -> np.ndarray:
    """Validate a timestamp vector: 1-D, non-empty, finite, strictly increasing (seconds).

    Returns a read-only float64 copy of shape (N,).
    """
    t = frozen_copy(t)
    if t.ndim != 1:
        raise ValueError(f"{field}: expected a 1-D array of timestamps in seconds, got shape {t.shape}")
    if t.size == 0:
        raise ValueError(f"{field}: empty input; a recording needs at least one sample")
    if not np.all(np.isfinite(t)):
        bad = int(np.flatnonzero(~np.isfinite(t))[0])
        raise ValueError(f"{field}: timestamp {bad} is {float(t[bad])}; drop or interpolate non-finite times first")
    dt = np.diff(t)
    if np.any(dt == 0):
        bad = int(np.flatnonzero(dt == 0)[0])
        raise ValueError(
            f"{field}: duplicated timestamp {float(t[bad]):.9g} at samples {bad} and {bad + 1}; "
            "drop the duplicate rows (e.g. pandas drop_duplicates on the time column)"
        )
    if np.any(dt < 0):
        bad = int(np.flatnonzero(dt < 0)[0])
        raise ValueError(
            f"{field}: timestamps are not sorted (sample {bad + 1} at {float(t[bad + 1]):.9g} s comes before "
            f"sample {bad} at {float(t[bad]):.9g} s); sort the samples by time first"
        )
    return t


def as_array(
    values: np.ndarray,
    field: str,
    shape_tail: tuple[int, ...],
    n: int,
    allow_nan: bool = False,
) -> np.ndarray:
    """Validate a per-sample array of shape (n, *shape_tail) and return a read-only float copy."""
    arr = frozen_copy(values)
    expected = (n, *shape_tail)
    if arr.ndim != len(expected) or arr.shape[1:] != shape_tail:
        tail = ", ".join(str(s) for s in shape_tail)
        raise ValueError(f"{field}: expected shape (N, {tail}), got {arr.shape}")
    if arr.shape[0] != n:
        raise ValueError(
            f"{field}: has {arr.shape[0]} samples but t has {n}; every field needs one row per timestamp"
        )
    if not allow_nan and not np.all(np.isfinite(arr)):
        row = int(np.flatnonzero(~np.all(np.isfinite(arr.reshape(n, -1)), axis=1))[0])
        raise ValueError(
            f"{field}: sample {row} holds NaN or inf; drop or interpolate those samples before "
            "building the object (loaders report such gaps instead of passing them on)"
        )
    return arr


def check_acceleration_units(acc: np.ndarray, field: str = "acc") -> None:
    """Reject an acceleration that looks like it is in g rather than m/s².

    A specific force that includes gravity has a median norm near 9.81 m/s² for any human motion;
    a median norm between 0.5 and 2 is the same signal in g.
    """
    norm = float(np.median(np.linalg.norm(acc, axis=1)))
    if 0.5 <= norm <= 2.0:
        raise ValueError(
            f"{field}: median norm is {norm:.3f}, which is gravity in g, not m/s²; "
            f"multiply by {STANDARD_GRAVITY} (sensors.STANDARD_GRAVITY)"
        )


MAX_TRACK_INTERVAL = 5.0
"""s. A track read from a file (any sampling, e.g. a sparse reference) with a median interval
beyond this is in ms or µs: 100 Hz in ms is 10, 30 Hz 33."""


def check_time_units(t: np.ndarray, field: str = "t", max_interval: float = MAX_PLAUSIBLE_INTERVAL,
                     what: str = "IMU or Kinect") -> None:
    """Reject timestamps ``t`` (N,) whose median interval exceeds ``max_interval`` s.

    Such a stream would be sampled more slowly than any ``what`` is; the message gives the rates
    the times imply read as milliseconds and as microseconds, and the fix.
    """
    if t.size < 2:
        return
    dt = float(np.median(np.diff(t)))
    if dt > max_interval:
        raise ValueError(
            f"{field}: the median sample interval is {dt:.6g}, i.e. {1.0 / dt:.3g} Hz if these were seconds, "
            f"which no {what} samples at; read as milliseconds it is {1e3 / dt:.4g} Hz, as microseconds "
            f"{1e6 / dt:.4g} Hz. Convert the times to seconds (divide by 1000 for ms, by 1e6 for µs)"
        )


TILT_RATE = 50.0
"""Hz, the rate the smoothed signals are evaluated at by ``tilt_rate_scale`` (the window already
removes what a lower rate would alias; a 286 Hz BROAD trial costs a fifth)."""


def window_means(x: np.ndarray, width: int, step: int) -> np.ndarray:
    """Means of ``x`` (N, ...) over the windows of ``width`` samples starting at 0, step, 2 step, ..."""
    c = np.cumsum(np.concatenate([np.zeros((1, *x.shape[1:])), x]), axis=0)
    starts = np.arange(0, x.shape[0] - width + 1, step)
    return (c[starts + width] - c[starts]) / width


def tilt_rate_scale(acc: np.ndarray, gyr: np.ndarray, t: np.ndarray, window: float = TILT_WINDOW,
                    gravity: float = STANDARD_GRAVITY) -> tuple[float, float, int]:
    """How the gyroscope's rate compares with the turn of the accelerometer's gravity direction.

    The body-frame direction of gravity u turns as du/dt = u x ω (ω the body rate in rad/s).
    With acc (N, 3) m/s², gyr (N, 3) and t (N,) s, all averaged over windows of ``window`` s
    taken at ``TILT_RATE``, and only the windows whose mean specific force is within
    ``TILT_NEAR_GRAVITY`` of g (where u is gravity's direction), the least-squares scale k of
    du/dt ≈ k·(u x gyr) is about 1 for rates in rad/s and pi/180 for rates in deg/s. Returns
    (k, r, n): the scale, the correlation of the fit (the share of the direction change the rate
    explains) and the number of windows used; (nan, 0, n) when fewer than 10 windows qualify or
    the rate never tilts the sensor.
    """
    fs = 1.0 / float(np.median(np.diff(t)))
    width = max(1, int(round(window * fs)))
    step = max(1, int(fs // TILT_RATE))
    if acc.shape[0] < width + 2 * step:
        return float("nan"), 0.0, 0
    a = window_means(acc, width, step)
    g = window_means(gyr, width, step)
    tc = window_means(t, width, step)
    norm = np.sqrt((a * a).sum(axis=1))
    u = a / np.where(norm > 0, norm, 1.0)[:, None]
    du = (u[2:] - u[:-2]) / (tc[2:] - tc[:-2])[:, None]  # central differences at windows 1..M-2
    u, g = u[1:-1], g[1:-1]
    pred = np.stack([u[:, 1] * g[:, 2] - u[:, 2] * g[:, 1], u[:, 2] * g[:, 0] - u[:, 0] * g[:, 2],
                     u[:, 0] * g[:, 1] - u[:, 1] * g[:, 0]], axis=1)  # u x gyr
    usable = np.abs(norm[1:-1] - gravity) < TILT_NEAR_GRAVITY
    n = int(usable.sum())
    if n < 10:
        return float("nan"), 0.0, n
    x, y = pred[usable].ravel(), du[usable].ravel()
    sxx, syy, sxy = float(x @ x), float(y @ y), float(x @ y)
    if sxx == 0.0 or syy == 0.0:
        return float("nan"), 0.0, n
    return sxy / sxx, float(sxy / np.sqrt(sxx * syy)), n


def rest_tilt_rate(acc: np.ndarray, gyr: np.ndarray, t: np.ndarray, window: float = REST_WINDOW,
                   gravity: float = STANDARD_GRAVITY) -> tuple[float, float, int]:
    """The rate a still accelerometer leaves to the gyroscope: its offset and noise, in the gyro's units.

    With acc (N, 3) m/s², gyr (N, 3) and t (N,) s, over windows of ``window`` s (a quarter window
    apart), the still windows are those whose accelerometer spread is below ``REST_ACC_STD`` and
    whose mean specific force is within ``REST_NEAR_GRAVITY`` of ``gravity``. A sensor that turns
    about an axis perpendicular to gravity tilts, which a still accelerometer rules out; a turn about
    gravity does not tilt it, so only the rate's part perpendicular to the window's mean specific
    force u counts: the root mean square of ``gyr - (gyr . u) u`` over the window. Returns
    (rate, spread, n): the smallest such rate over the still windows, that window's accelerometer
    spread (m/s²) and the number of still windows; (nan, nan, 0) when no window is still.
    """
    fs = 1.0 / float(np.median(np.diff(t)))
    width = max(3, int(round(window * fs)))
    step = max(1, width // 4)
    if acc.shape[0] < width:
        return float("nan"), float("nan"), 0
    a = window_means(acc, width, step)
    spread = np.sqrt(np.maximum(window_means(acc * acc, width, step) - a * a, 0.0).sum(axis=1))
    norm = np.sqrt((a * a).sum(axis=1))
    still = (spread < REST_ACC_STD) & (np.abs(norm - gravity) < REST_NEAR_GRAVITY)
    if not still.any():
        return float("nan"), float("nan"), 0
    u = a[still] / norm[still, None]
    power = window_means((gyr * gyr).sum(axis=1, keepdims=True), width, step)[still, 0]
    outer = window_means((gyr[:, :, None] * gyr[:, None, :]).reshape(-1, 9), width, step)[still].reshape(-1, 3, 3)
    along = np.einsum("ni,nij,nj->n", u, outer, u)  # mean (gyr . u)² over each window
    rate = np.sqrt(np.maximum(power - along, 0.0))
    i = int(np.argmin(rate))
    return float(rate[i]), float(spread[still][i]), int(still.sum())


def check_rate_units(gyr: np.ndarray, field: str = "gyr", acc: np.ndarray | None = None,
                     t: np.ndarray | None = None) -> None:
    """Reject an angular rate ``gyr`` (N, 3) that looks like deg/s rather than rad/s.

    Three tests: a peak beyond any gyroscope's range (``MAX_PLAUSIBLE_RATE``); given the
    accelerometer ``acc`` (N, 3) m/s² and the times ``t`` (N,) s, the rate left where the
    accelerometer is still (``rest_tilt_rate`` above ``REST_RATE_LIMIT``: a gyroscope's offset and
    noise, 57 times larger in deg/s), which needs a still moment; and the rate's consistency with
    the turn of gravity's direction in the sensor (``tilt_rate_scale``), which needs the recording
    to tilt the sensor enough to tell (``TILT_MIN_CORRELATION``). Each catches deg/s at any speed
    where its condition holds.

    Detection on the shipped recordings (``tests/test_gyro_units.py``, counts printed with
    ``pytest -s``): in rad/s none of the 215 UTD-MHAD trials (``/work/shared/datasets/utd-mhad``),
    the 5 BROAD trials and the skip session is refused. Converted to deg/s, all 221 are refused;
    the peak test alone catches all 221 (every shipped motion peaks above 40 deg/s), the two tests
    that work at any speed catch UTD-MHAD 91 of 215 (rest 20, i.e. every trial with a still
    window; tilt 89), BROAD 3 of 5 (rest 2: its gyroscope's rest rate, at most 0.52 deg/s, is under
    the limit in the other 3; tilt 2) and the skip session 0 of 1 (no still window, no determined tilt
    fit). So a slow deg/s recording is caught when it holds a still moment with an offset above
    0.5 deg/s or tilts the sensor enough; one with neither passes.
    """
    peak = float(np.max(np.abs(gyr))) if gyr.size else 0.0
    if peak > MAX_PLAUSIBLE_RATE:
        raise ValueError(
            f"{field}: peak {peak:.1f} exceeds {MAX_PLAUSIBLE_RATE} rad/s, beyond any MEMS gyroscope's "
            "range; the data look like deg/s: multiply by pi/180 (numpy.deg2rad)"
        )
    if acc is None or t is None or len(t) < 20:
        return
    k, r, _ = tilt_rate_scale(acc, gyr, t)
    if abs(r) >= TILT_MIN_CORRELATION and abs(k) < DEG_PER_S_SCALE_LIMIT:
        raise ValueError(
            f"{field}: the rates are {1.0 / abs(k):.0f} times the turn of gravity's direction seen by the "
            f"accelerometer (fit r = {abs(r):.2f}; rad/s would give 1, deg/s 57): the data look like deg/s, "
            "multiply by pi/180 (numpy.deg2rad)"
        )
    rate, spread, _ = rest_tilt_rate(acc, gyr, t)
    if rate > REST_RATE_LIMIT:
        raise ValueError(
            f"{field}: where the accelerometer is still (spread {spread:.2f} m/s² over {REST_WINDOW:g} s, so the "
            f"sensor is not tilting) the rate perpendicular to gravity is {rate:.2f}, more than any gyroscope's "
            f"offset and noise at rest in rad/s ({REST_RATE_LIMIT:g}): the data look like deg/s, multiply by "
            "pi/180 (numpy.deg2rad)"
        )


def check_position_units(pos: np.ndarray, field: str) -> None:
    """Reject positions that look like millimetres rather than metres."""
    finite = pos[np.isfinite(pos)]
    if finite.size and float(np.median(np.abs(finite))) > MAX_PLAUSIBLE_POSITION:
        raise ValueError(
            f"{field}: median |coordinate| is {float(np.median(np.abs(finite))):.1f}, more than "
            f"{MAX_PLAUSIBLE_POSITION} m from the camera; the data look like millimetres: divide by 1000"
        )


def farthest_displacement(pos: np.ndarray) -> tuple[int, float]:
    """(index, distance m) of the sample of ``pos`` (K, 3) m farthest from the first one."""
    d = np.linalg.norm(np.asarray(pos, dtype=float) - np.asarray(pos, dtype=float)[0], axis=1)
    i = int(np.nanargmax(d))
    return i, float(d[i])


def check_numeric_fields(spec: object, label: str, skip: tuple[str, ...] = (), non_negative: bool = False) -> None:
    """Require every dataclass field of ``spec`` (but ``skip``) to be a finite real number.

    ``label`` prefixes the message (e.g. ``"hole parameter"``); with ``non_negative`` a value
    below zero is refused too. Raises ``ValueError`` naming the field and the value.
    """
    from dataclasses import fields

    for f in fields(spec):
        if f.name in skip:
            continue
        value = getattr(spec, f.name)
        shown = repr(value.item() if isinstance(value, np.generic) else value)  # 0.5, not np.float64(0.5)
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) or not np.isfinite(value):
            raise ValueError(f"{label} {f.name}: must be a finite number, got {shown}")
        if non_negative and value < 0:
            raise ValueError(f"{label} {f.name}: expected a finite non-negative value, got {shown}")

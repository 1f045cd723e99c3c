"""Time offset between two sensors' clocks by cross-correlating a signal both of them see.

Two streams sample one physical quantity on different clocks, e.g. the wrist's linear
acceleration magnitude from an IMU (gravity removed) and the second derivative of the Kinect's
wrist joint. If the second stream's clock reads ``t_b = t_a - offset`` for an event the first
stamps ``t_a`` (``offset`` is the time to *add* to the second stream's timestamps to put them on
the first stream's clock), then ``x_b(t - offset) = x_a(t)`` up to noise.

Method (all on one uniform grid of step ``dt``, grid points at whole multiples of ``dt`` on each
stream's own clock, so a shift of ``L`` grid steps is a time shift of ``L dt``):

1. each stream is linearly interpolated onto the grid (``resample_on_grid``); grid points more
   than ``max_gap`` from a finite sample are invalid;
2. both are low-pass filtered with the same zero-phase filter (``low_pass``), so neither is
   delayed relative to the other;
3. for every whole lag ``L`` in ``[-max_lag, max_lag]`` the Pearson correlation
   ``r(L) = corr(a[k], b[k - L])`` over the grid points both streams cover (normalised per lag,
   so a smaller overlap is not penalised);
4. the lag of the highest ``r`` is refined by the vertex of the parabola through
   ``r(L-1), r(L), r(L+1)`` (recomputed over one common set of grid points, so a change of
   overlap between the three lags cannot tilt the parabola): ``delta = (r(L-1) - r(L+1)) / (2 (r(L-1) - 2 r(L) + r(L+1)))``,
   ``offset = (L + delta) dt``.

Quality: ``peak`` (the correlation at the peak), ``margin`` (peak minus the highest correlation
outside the main lobe, i.e. how unambiguous the peak is: a periodic motion gives equal peaks), ``at_edge`` (the peak
sits at the end of the search range, so the true offset may lie outside it) and ``overlap``
(seconds of common data at the peak). ``TimeOffset.reliable`` applies thresholds to them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.signal import butter, sosfiltfilt

MIN_PEAK = 0.5
"""Default minimum peak correlation for a reliable offset."""
MIN_MARGIN = 0.1
"""Default minimum distance between the peak and the best correlation outside its main lobe."""


@dataclass(frozen=True)
class GridSignal:
    """A signal on a uniform grid.

    t : (K,) s, grid times ``k0 dt ... (k0 + K - 1) dt``. k0 : index of the first grid point.
    values : (K,) or (K, D). valid : (K,) bool, grid points backed by data (within ``max_gap``).
    dt : s, grid step.
    """

    t: np.ndarray
    values: np.ndarray
    valid: np.ndarray
    dt: float
    k0: int


@dataclass(frozen=True)
class TimeOffset:
    """The estimated offset and the figures that say how far to trust it.

    offset : s, add to the second stream's timestamps to put them on the first stream's clock.
    peak : Pearson r at the refined peak lag (the grid-lag value), in [-1, 1].
    margin : ``peak`` minus the highest ``r`` outside the main lobe (the run of lags around the
        peak where ``r`` stays above half of ``peak``); 1 + peak when no lag lies outside it.
    at_edge : the peak lag is the first or last searched lag.
    overlap : s of grid points both streams cover at the peak lag.
    lags : (L,) s, searched lags. correlation : (L,) r per lag (NaN where overlap too short).
    problems : reasons the estimate is not reliable (empty when it is).
    """

    offset: float
    peak: float
    margin: float
    at_edge: bool
    overlap: float
    lags: np.ndarray = field(repr=False)
    correlation: np.ndarray = field(repr=False)
    problems: tuple[str, ...] = ()

    @property
    def reliable(self) -> bool:
        """True when no quality check failed."""
        return not self.problems


def low_pass(values: np.ndarray, fs: float, cutoff: float, order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth low-pass along axis 0.

    values : (K,) or (K, D) uniformly sampled at ``fs`` Hz. cutoff : Hz, below ``fs / 2``.
    order : of the Butterworth design (the forward-backward pass doubles it; no delay).
    Returns a new array of the same shape. Short signals are padded as far as they allow.
    """
    x = np.asarray(values, dtype=float)
    if not 0 < cutoff < fs / 2:
        raise ValueError(f"low_pass: cutoff must lie in (0, fs/2) = (0, {fs / 2:g}) Hz, got {cutoff!r}")
    if not np.all(np.isfinite(x)):
        raise ValueError("low_pass: values hold NaN or inf; fill gaps (resample_on_grid) before filtering")
    sos = butter(order, cutoff, btype="low", fs=fs, output="sos")
    padlen = min(3 * (2 * len(sos) + 1), x.shape[0] - 1)
    return sosfiltfilt(sos, x, axis=0, padlen=padlen)


def resample_on_grid(t: np.ndarray, values: np.ndarray, dt: float, max_gap: float | None = None) -> GridSignal:
    """Linear interpolation of ``values`` (N,) or (N, D) at times ``t`` (N,) s onto the grid
    points ``k dt`` inside ``[t[0], t[-1]]``.

    Rows with any NaN are treated as missing: the interpolation bridges them, and grid points
    farther than ``max_gap`` s (default ``3 dt`` or twice the median sample interval, whichever is
    larger) from the nearest finite sample are marked invalid.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(values, dtype=float)
    if t.ndim != 1 or x.shape[0] != t.size:
        raise ValueError(f"resample_on_grid: t must be (N,) and values (N, ...), got {t.shape} and {x.shape}")
    if not dt > 0:
        raise ValueError(f"resample_on_grid: dt must be positive seconds, got {dt!r}")
    finite = np.all(np.isfinite(x.reshape(t.size, -1)), axis=1) & np.isfinite(t)
    if finite.sum() < 2:
        raise ValueError("resample_on_grid: fewer than two finite samples; nothing to resample")
    tf, xf = t[finite], x[finite]
    if np.any(np.diff(tf) <= 0):
        raise ValueError("resample_on_grid: timestamps must be strictly increasing")
    k0 = int(np.ceil(tf[0] / dt - 1e-9))
    k1 = int(np.floor(tf[-1] / dt + 1e-9))
    if k1 - k0 < 1:
        raise ValueError(f"resample_on_grid: the samples span less than one grid step ({dt:g} s)")
    grid = np.arange(k0, k1 + 1) * dt
    flat = xf.reshape(tf.size, -1)
    out = np.column_stack([np.interp(grid, tf, flat[:, i]) for i in range(flat.shape[1])])
    out = out.reshape((grid.size,) + x.shape[1:])
    if max_gap is None:
        max_gap = max(3 * dt, 2 * float(np.median(np.diff(t))))
    right = np.clip(np.searchsorted(tf, grid), 0, tf.size - 1)
    left = np.clip(right - 1, 0, tf.size - 1)
    nearest = np.minimum(np.abs(grid - tf[left]), np.abs(grid - tf[right]))
    return GridSignal(t=grid, values=out, valid=nearest <= max_gap, dt=float(dt), k0=k0)


def grid_acceleration(t: np.ndarray, positions: np.ndarray, dt: float, cutoff: float,
                      max_gap: float | None = None) -> GridSignal:
    """Second time derivative of positions (N, 3) m at times ``t`` (N,) s, on the grid ``k dt``:
    ``grid_derivative(..., order=2)``, (K, 3) m/s²."""
    return grid_derivative(t, positions, dt, cutoff, order=2, max_gap=max_gap)


def grid_velocity(t: np.ndarray, positions: np.ndarray, dt: float, cutoff: float,
                  max_gap: float | None = None) -> GridSignal:
    """First time derivative of positions (N, 3) m at times ``t`` (N,) s, on the grid ``k dt``:
    ``grid_derivative(..., order=1)``, (K, 3) m/s."""
    return grid_derivative(t, positions, dt, cutoff, order=1, max_gap=max_gap)


def grid_derivative(t: np.ndarray, positions: np.ndarray, dt: float, cutoff: float, order: int = 2,
                    max_gap: float | None = None) -> GridSignal:
    """``order``-th time derivative (1 or 2) of positions (N, 3) m at times ``t`` (N,) s, on the grid ``k dt``.

    The positions are resampled (``resample_on_grid``; NaN rows are missing), low-pass filtered
    at ``cutoff`` Hz (zero phase) and differentiated ``order`` times by central differences
    (``numpy.gradient``). Returns (K, 3) m/s (order 1) or m/s² (order 2). White position noise
    of standard deviation s at rate f_s leaves about ``s (2 pi)^order sqrt(2 fc^(2 order + 1) /
    ((2 order + 1) f_s))`` per axis after an ideal low-pass at fc (e.g. 4 mm at 30 Hz, fc = 1 Hz:
    3.7 mm/s and 18 mm/s²).

    A gap bridged by the linear interpolation (consecutive finite samples more than 1.5 median
    intervals apart) has a kink at each end, i.e. a step in the first derivative and an impulse
    in the second that the filter spreads over about one period of ``cutoff``. Grid points within
    ``1 / cutoff`` s of such a gap are therefore marked invalid, as are the first and last
    ``1 / cutoff`` s (the filter's start-up).
    """
    if order not in (1, 2):
        raise ValueError(f"grid_derivative: order must be 1 (velocity) or 2 (acceleration), got {order!r}")
    g = resample_on_grid(t, positions, dt, max_gap)
    if g.values.shape[0] < 8:
        raise ValueError(f"grid_derivative: {g.values.shape[0]} grid points are too few to differentiate")
    out = low_pass(g.values, 1.0 / dt, cutoff)
    for _ in range(order):
        out = np.gradient(out, dt, axis=0)
    t = np.asarray(t, dtype=float)
    finite = np.all(np.isfinite(np.asarray(positions, dtype=float)), axis=1)
    tf = t[finite]
    steps = np.diff(tf)
    valid = g.valid.copy()
    guard = 1.0 / cutoff
    for k in np.flatnonzero(steps > 1.5 * np.median(np.diff(t))):
        valid &= ~((g.t > tf[k] - guard) & (g.t < tf[k + 1] + guard))
    return GridSignal(t=g.t, values=out, valid=_without_ends(valid, dt, cutoff), dt=g.dt, k0=g.k0)


def pooled_pearson(xa: np.ndarray, xb: np.ndarray) -> float:
    """Pearson r of paired samples (K,) or (K, D), pooled over the components (each centred on its
    own mean): ``sum_d <a_d, b_d> / sqrt(sum_d |a_d|^2 sum_d |b_d|^2)``; NaN when one is constant."""
    xa = np.asarray(xa, dtype=float)
    xb = np.asarray(xb, dtype=float)
    xa, xb = (xa - xa.mean(axis=0)).ravel(), (xb - xb.mean(axis=0)).ravel()
    denom = np.sqrt((xa @ xa) * (xb @ xb))
    return float(xa @ xb / denom) if denom > 0 else float("nan")


Score = Callable[[np.ndarray, np.ndarray], float]
"""A similarity of paired samples ``(a (K, ...), b (K, ...)) -> float``, higher is better (at most 1)."""


def lagged_correlation(a: GridSignal, b: GridSignal, max_lag_steps: int,
                       min_overlap_steps: int, center_steps: int = 0,
                       score: Score = pooled_pearson) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``score(a[k], b[k - L])`` for whole lags ``L`` in ``center_steps ± max_lag_steps``.

    a, b : ``GridSignal`` on the same ``dt``, both (K,) or both (K, D). score : default
    ``pooled_pearson``. Returns ``(lags (L,) int, r (L,), n (L,))`` with ``n`` the number of
    common valid grid points; r is NaN where ``n < min_overlap_steps`` or a signal is constant
    over the overlap.
    """
    if a.values.shape[1:] != b.values.shape[1:] or a.values.ndim > 2:
        raise ValueError(f"lagged_correlation: signals must both be (K,) or both (K, D), got {a.values.shape} and {b.values.shape}")
    if abs(a.dt - b.dt) > 1e-12:
        raise ValueError(f"lagged_correlation: grids differ ({a.dt} s vs {b.dt} s)")
    lags = center_steps + np.arange(-max_lag_steps, max_lag_steps + 1)
    r = np.full(lags.size, np.nan)
    n = np.zeros(lags.size, dtype=int)
    for i, lag in enumerate(lags):
        # a at grid index k (absolute) pairs with b at absolute index k - lag
        lo = max(a.k0, b.k0 + lag)
        hi = min(a.k0 + a.values.shape[0], b.k0 + b.values.shape[0] + lag)
        if hi - lo < 2:
            continue
        sa = slice(lo - a.k0, hi - a.k0)
        sb = slice(lo - lag - b.k0, hi - lag - b.k0)
        both = a.valid[sa] & b.valid[sb]
        n[i] = int(both.sum())
        if n[i] < max(min_overlap_steps, 3):
            continue
        r[i] = score(a.values[sa][both], b.values[sb][both])
    return lags, r, n


def common_support_correlation(a: GridSignal, b: GridSignal, lags: np.ndarray,
                               score: Score = pooled_pearson) -> np.ndarray:
    """``score(a[k], b[k - L])`` for each whole lag in ``lags``, all over the same grid points k
    (those where ``a`` and every shifted ``b`` are valid). NaN if fewer than 3."""
    lags = np.asarray(lags, dtype=int)
    k = np.arange(a.k0, a.k0 + a.values.shape[0])
    ok = a.valid.copy()
    for lag in lags:
        j = k - lag - b.k0
        inside = (j >= 0) & (j < b.values.shape[0])
        ok &= inside
        ok[inside] &= b.valid[j[inside]]
    if ok.sum() < 3:
        return np.full(lags.size, np.nan)
    return np.array([score(a.values[ok], b.values[k[ok] - lag - b.k0]) for lag in lags])


def parabolic_vertex(y_minus: float, y_0: float, y_plus: float) -> float:
    """Offset in [-0.5, 0.5] steps of the vertex of the parabola through (-1, y_minus), (0, y_0), (1, y_plus).

    Returns 0 when the three points do not bend downward (no interior maximum).
    """
    curvature = y_minus - 2 * y_0 + y_plus
    if not curvature < 0:
        return 0.0
    return float(np.clip(0.5 * (y_minus - y_plus) / curvature, -0.5, 0.5))


def estimate_time_offset(
    t_a: np.ndarray,
    x_a: np.ndarray,
    t_b: np.ndarray,
    x_b: np.ndarray,
    max_lag: float = 1.0,
    dt: float = 0.01,
    cutoff: float | None = 1.5,
    min_overlap: float = 3.0,
    min_peak: float = MIN_PEAK,
    min_margin: float = MIN_MARGIN,
    center: float = 0.0,
    score: Score = pooled_pearson,
) -> TimeOffset:
    """The offset to add to stream b's timestamps to put them on stream a's clock.

    Parameters
    ----------
    t_a, x_a : (N,) s and (N,) or (N, D) values of the reference stream (NaN = missing).
    t_b, x_b : (M,) s and values of the other stream, the same quantity in any scale (vectors:
        in the same frame; r is pooled over the components).
    max_lag : s, the search range ``center ± max_lag``.
    dt : s, the common grid step (sub-step resolution comes from the parabolic refinement).
    cutoff : Hz, low-pass applied to both signals on the grid (None: none).
    min_overlap : s of common data required at a lag.
    min_peak, min_margin : reliability thresholds (see ``TimeOffset``).
    center : s, the middle of the searched lags (e.g. a coarse estimate to refine).
    score : similarity of the paired samples at a lag; default ``pooled_pearson`` (e.g.
        ``preprocessing.frame_alignment.rotation_invariant_score`` for vectors in two frames).

    Raises ``ValueError`` when the streams cannot overlap by ``min_overlap`` s at any searched lag.
    """
    if not max_lag > 0 or not dt > 0 or max_lag < dt:
        raise ValueError(f"estimate_time_offset: need max_lag >= dt > 0 (s), got max_lag={max_lag}, dt={dt}")
    a = _prepared(t_a, x_a, dt, cutoff, "stream a")
    b = _prepared(t_b, x_b, dt, cutoff, "stream b")
    span_gap = max(a.t[0] - b.t[-1], b.t[0] - a.t[-1])  # > 0 when the streams are disjoint
    overlap_best = min(a.t[-1], b.t[-1] + center + max_lag) - max(a.t[0], b.t[0] + center - max_lag)
    if overlap_best < min_overlap:
        raise ValueError(
            f"estimate_time_offset: the streams overlap by at most {max(overlap_best, 0):.2f} s at any lag within "
            f"±{max_lag:g} s (stream a spans [{a.t[0]:.2f}, {a.t[-1]:.2f}] s, stream b [{b.t[0]:.2f}, {b.t[-1]:.2f}] s"
            f"{', disjoint by %.2f s' % span_gap if span_gap > 0 else ''}); need {min_overlap:g} s. Put both on "
            "roughly the same clock first (e.g. a nominal wall-clock offset) or widen max_lag"
        )
    steps = int(round(max_lag / dt))
    lags, r, n = lagged_correlation(a, b, steps, int(np.ceil(min_overlap / dt)), int(round(center / dt)), score)
    if not np.any(np.isfinite(r)):
        raise ValueError(
            "estimate_time_offset: no lag gave a usable correlation (constant signals or too little valid data)"
        )
    i = int(np.nanargmax(r))
    neighbours_ok = 0 < i < lags.size - 1 and np.isfinite(r[i - 1]) and np.isfinite(r[i + 1])
    delta = 0.0
    if neighbours_ok:
        # the three correlations on one common set of samples, so the parabola sees only the shift
        trio = common_support_correlation(a, b, lags[i - 1 : i + 2], score)
        if np.all(np.isfinite(trio)):
            delta = parabolic_vertex(*trio)
    peak = float(r[i])
    margin = _peak_margin(r, i)
    at_edge = not neighbours_ok
    problems = []
    if peak < min_peak:
        problems.append(f"peak correlation {peak:.2f} < {min_peak:g}: the two signals barely agree")
    if margin < min_margin:
        problems.append(f"peak margin {margin:.2f} < {min_margin:g}: another lag fits almost as well (ambiguous)")
    if at_edge:
        problems.append(f"the best lag lies at the edge of the {center:g} ± {max_lag:g} s search: widen max_lag")
    return TimeOffset(
        offset=float((lags[i] + delta) * dt), peak=peak, margin=margin, at_edge=at_edge,
        overlap=float(n[i] * dt), lags=lags * dt, correlation=r, problems=tuple(problems),
    )


def filtered_on_grid(t: np.ndarray, values: np.ndarray, dt: float, cutoff: float | None,
                     max_gap: float | None = None) -> GridSignal:
    """``resample_on_grid`` followed by the zero-phase ``low_pass`` at ``cutoff`` Hz (None: no filter).

    The first and last ``1 / cutoff`` s are marked invalid: the filter's start-up transient
    depends on where each record happens to begin and end, so two streams of the same motion
    would disagree there.
    """
    g = resample_on_grid(t, values, dt, max_gap)
    if cutoff is None or g.values.shape[0] < 8:
        return g
    return GridSignal(t=g.t, values=low_pass(g.values, 1.0 / dt, cutoff), valid=_without_ends(g.valid, dt, cutoff),
                      dt=dt, k0=g.k0)


def _without_ends(valid: np.ndarray, dt: float, cutoff: float) -> np.ndarray:
    out = valid.copy()
    edge = min(int(np.ceil(1.0 / (cutoff * dt))), out.size // 4)
    if edge:
        out[:edge] = False
        out[-edge:] = False
    return out


def _prepared(t: np.ndarray, x: np.ndarray, dt: float, cutoff: float | None, what: str) -> GridSignal:
    x = np.asarray(x, dtype=float)
    if x.ndim not in (1, 2):
        raise ValueError(f"estimate_time_offset: {what} must be (N,) or (N, D), got shape {x.shape}")
    try:
        return filtered_on_grid(t, x, dt, cutoff)
    except ValueError as err:
        raise ValueError(f"estimate_time_offset: {what}: {err}") from None


def _peak_margin(r: np.ndarray, i: int) -> float:
    """Peak minus the highest correlation outside the main lobe around index ``i``."""
    peak = r[i]
    lobe = peak / 2 if peak > 0 else peak
    lo = i
    while lo > 0 and np.isfinite(r[lo - 1]) and r[lo - 1] > lobe:
        lo -= 1
    hi = i
    while hi < r.size - 1 and np.isfinite(r[hi + 1]) and r[hi + 1] > lobe:
        hi += 1
    outside = np.concatenate([r[:lo], r[hi + 1:]])
    outside = outside[np.isfinite(outside)]
    if outside.size == 0:
        return float(1 + peak)
    return float(peak - outside.max())


__all__ = [
    "GridSignal",
    "TimeOffset",
    "low_pass",
    "resample_on_grid",
    "grid_acceleration",
    "grid_velocity",
    "grid_derivative",
    "filtered_on_grid",
    "pooled_pearson",
    "Score",
    "lagged_correlation",
    "common_support_correlation",
    "parabolic_vertex",
    "estimate_time_offset",
]

"""A whole session assessed: movements, their metrics, the metrics' spread, and the skeleton's angles.

``assess_track(t, pos, sigma=None, ...)`` segments the track (``assessment.segmentation``),
computes the core-set metrics of every movement (``assessment.movement_metrics``), their spread
from the track's 1-sigma when given (``assessment.uncertainty``), and, with skeleton joints, the
angles and trunk displacement of each movement (``assessment.joint_angles``). ``uniform_track``
puts an irregularly sampled track (a Kinect stream with dropped frames) on a uniform grid first.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np
import pandas as pd

from limbtrack.preprocessing.time_offset import resample_on_grid

from .angle_spread import angle_spread, joint_noise_sigma
from .joint_angles import ANGLE_COLUMNS, movement_angles, skeleton_angles
from .movement_metrics import METRICS, metric_array, movement_metrics
from .segmentation import (DEFAULT_PARAMS, Movement, Segmentation, SegmentationParams, band_cutoff, descend_flank,
                           finite_runs, refiltered, segment_movements, smoothed_track)
from .uncertainty import DEFAULT_DRAWS, DEFAULT_ERROR_CORRELATION_S, metric_spread

MAX_BRIDGED_GAP_S = 0.1
"""s, ``uniform_track`` interpolates across shorter gaps between samples; longer ones stay gaps."""
PEAK_FLAG_COLUMN = "peak_without_kinect"
"""Column of ``assess_track`` with ``kinect_support``: the movement's peak speed lies within the
low-pass's reach of a sample the track estimated without a Kinect measurement (``peak_without_kinect``)."""


def peak_without_kinect(seg: Segmentation, kinect_support: np.ndarray, params: SegmentationParams = DEFAULT_PARAMS
                        ) -> np.ndarray:
    """(n,) bool per movement of ``seg``: whether a sample within ``1 / params.cutoff_hz`` s of its
    peak speed (one period of the low-pass, about the reach of the zero-phase filter's response on
    each side) has ``kinect_support`` (K,) False: the track rested on the IMU alone there (a Kinect
    occlusion bridged) or had just come back to the Kinect.

    Why: a causal fusion filter that bridges a Kinect occlusion on the IMU drifts, and when the
    Kinect returns its correction moves the track by that drift within a few frames: after the
    low-pass, a speed spike at the reacquisition, which can be the movement's largest speed (on the
    simulated Kinect occlusions of semi-real BROAD: ``benchmarks/assessment.py`` section 5,
    ``docs/assessment.md``).
    Such a peak speed says more about the bridge than about the arm. A smoothed (offline) track
    has no such step: it is flagged alike (the flag says where the track had no Kinect, not that it
    erred), so read the flag with the track's kind.
    """
    support = np.asarray(kinect_support, dtype=bool)
    if support.shape != seg.t.shape:
        raise ValueError(f"kinect_support: expected ({seg.t.size},) bool, one per track sample, got {support.shape}")
    reach = int(np.ceil(seg.fs / params.cutoff_hz))
    return np.array([not support[max(0, m.peak - reach): m.peak + reach + 1].all() for m in seg.movements], dtype=bool)


@dataclass(frozen=True)
class Assessment:
    """segmentation : the ``Segmentation`` of the track; movements : one row per movement
    (``movement, start_s, end_s``, ``METRICS``, ``<metric>_std`` with a sigma, the skeleton's
    columns with joints); notes : what was left out and why (a reason for an empty table)."""

    segmentation: Segmentation
    movements: pd.DataFrame
    notes: tuple[str, ...]


def uniform_track(t: np.ndarray, pos: np.ndarray, sigma: np.ndarray | None = None, fs: float | None = None,
                  max_gap_s: float = MAX_BRIDGED_GAP_S) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, str]:
    """(t, pos, sigma, note) of a track put on a uniform grid at ``fs`` Hz (default: the median
    sample rate) by linear interpolation; grid points farther than ``max_gap_s`` from a finite
    sample are NaN (gaps). The note says what was done (empty when nothing needed doing)."""
    t = np.asarray(t, dtype=float)
    pos = np.asarray(pos, dtype=float)
    if t.ndim != 1 or t.size < 2 or pos.shape != (t.size, 3):
        raise ValueError(f"track: expected t (K,) and pos (K, 3) with K >= 2, got {t.shape} and {pos.shape}")
    dt = np.diff(t)
    if not np.all(np.isfinite(t)) or np.any(dt <= 0):
        raise ValueError("t: times must be finite and strictly increasing; sort and de-duplicate the rows")
    step = 1.0 / fs if fs else float(np.median(dt))
    regular = np.max(np.abs(dt - step)) <= DEFAULT_PARAMS.sampling_tolerance * step
    if regular and np.all(np.isfinite(pos)):
        return t.copy(), pos.copy(), None if sigma is None else np.asarray(sigma, dtype=float).copy(), ""
    values = pos if sigma is None else np.concatenate([pos, np.asarray(sigma, dtype=float)], axis=1)
    grid = resample_on_grid(t - t[0], values, step, max_gap=max_gap_s)
    out = np.where(grid.valid[:, None], grid.values, np.nan)
    note = (f"resampled onto a uniform {1 / step:.4g} Hz grid (intervals from {dt.min():.3g} to {dt.max():.3g} s); "
            f"{int((~grid.valid).sum())} grid point(s) farther than {max_gap_s:g} s from a sample left as gaps")
    return grid.t + t[0], out[:, :3], None if sigma is None else out[:, 3:], note


def assess_track(t: np.ndarray, pos: np.ndarray, sigma: np.ndarray | None = None,
                 params: SegmentationParams = DEFAULT_PARAMS, skeleton: Mapping[str, np.ndarray] | None = None,
                 skeleton_t: np.ndarray | None = None, side: str = "right",
                 correlation_time_s: float = DEFAULT_ERROR_CORRELATION_S, n_draws: int = DEFAULT_DRAWS,
                 seed: int = 0, joint_sigma: float | Mapping[str, float] | None = None,
                 kinect_support: np.ndarray | None = None) -> Assessment:
    """Assess a uniformly sampled wrist track ``t`` (K,) s, ``pos`` (K, 3) m (NaN rows = gaps).

    sigma : (K, 3) m 1-sigma or (K, 3, 3) m² covariance per sample: adds ``<metric>_std``
        columns (``assessment.uncertainty``, correlation time ``correlation_time_s``).
    skeleton, skeleton_t : {joint name: (M, 3) m} at times (M,) s on the track's clock: adds the
        angle and trunk columns (``assessment.joint_angles.ANGLE_COLUMNS``) for the arm ``side``,
        each with its ``_std`` from the joints' noise (``assessment.angle_spread``): ``joint_sigma``
        m for every joint, {joint: m}, or None to estimate it from the skeleton's own jitter.
    kinect_support : (K,) bool, True where the track rests on a Kinect measurement (a fused track's
        source ``both`` or ``kinect``): adds the bool column ``peak_without_kinect``
        (``peak_without_kinect``) and a note counting the flagged movements.
    Raises ``ValueError`` for a track that cannot be assessed (see ``segment_movements``).
    """
    seg = segment_movements(t, pos, params)
    intervals, values = metric_array(seg)
    table = pd.DataFrame(values, columns=list(METRICS))
    table.insert(0, "end_s", intervals[:, 1])
    table.insert(0, "start_s", intervals[:, 0])
    table.insert(0, "movement", np.arange(1, len(table) + 1))
    table["n_velocity_peaks"] = table["n_velocity_peaks"].astype(int)
    notes = list(seg.notes)
    if kinect_support is not None:
        flagged = peak_without_kinect(seg, kinect_support, params)
        table[PEAK_FLAG_COLUMN] = flagged
        if flagged.any():
            notes.append(f"{int(flagged.sum())} of {len(table)} movement(s) have their peak speed within "
                         f"{1 / params.cutoff_hz:.2g} s of a sample without a Kinect measurement ({PEAK_FLAG_COLUMN}): "
                         "a causal track's correction when the Kinect returns can make that peak")
    if sigma is not None and len(table):
        spread = metric_spread(seg.t, np.asarray(pos, dtype=float), sigma, intervals, params, correlation_time_s,
                               n_draws, seed)
        for k, name in enumerate(METRICS):
            table[f"{name}_std"] = spread.std[:, k]
        table["found_in_draws"] = spread.found
        notes.append(f"spread: {spread.draws} draws of a Gauss-Markov error with the track's 1-sigma and a "
                     f"{correlation_time_s:g} s correlation time")
    if skeleton is not None:
        if skeleton_t is None:
            raise ValueError("skeleton_t: the skeleton's times are needed with its joints")
        angles = skeleton_angles(skeleton, side)
        rows = [movement_angles(skeleton_t, angles, a, b) for a, b in intervals]
        for name in ANGLE_COLUMNS:
            table[name] = [r[name] for r in rows]
        if len(table):
            sigmas = joint_noise_sigma(skeleton) if joint_sigma is None else joint_sigma
            spread = angle_spread(skeleton_t, skeleton, intervals, side, sigmas, n_draws, seed)
            for k, name in enumerate(ANGLE_COLUMNS):
                table[f"{name}_std"] = spread[:, k]
            used = sigmas if isinstance(sigmas, Mapping) else {n: float(sigmas) for n in skeleton}
            arm = [n for n in used if n.endswith(side.capitalize()) and n[:-len(side)] in ("Shoulder", "Elbow", "Wrist")]
            told = "estimated from the skeleton's second differences" if joint_sigma is None else "given"
            notes.append(f"angle spread: {n_draws} draws of white joint noise, 1-sigma ({told}) "
                         + ", ".join(f"{n} {1000 * used[n]:.1f} mm" if np.isfinite(used[n]) else
                                     f"{n} not estimated (fewer than 5 tracked frames)" for n in arm))
    return Assessment(segmentation=seg, movements=table, notes=tuple(notes))


def window_movement(speed: np.ndarray, a: int, b: int, params: SegmentationParams = DEFAULT_PARAMS) -> Movement:
    """The movement of a given window, onset ``a`` and offset ``b`` (indices into ``speed`` (n,)
    m/s): its peak is the window's largest speed and its smoothness support is continued down the
    flanks inside ``speed`` as in ``segment_movements``."""
    v = np.asarray(speed, dtype=float)
    peak = a + int(np.argmax(v[a: b + 1]))
    floor = min(params.fraction, params.tail_fraction) * v[peak]
    return Movement(start=a, end=b, peak=peak, tail_start=descend_flank(v, a, -1, floor, -1),
                    tail_end=descend_flank(v, b, v.size, floor, +1))

def assess_windows(t: np.ndarray, pos: np.ndarray, windows: np.ndarray, params: SegmentationParams = DEFAULT_PARAMS
                   ) -> pd.DataFrame:
    """The ``METRICS`` of a track inside given movement windows, without segmenting it.

    t (K,) s, pos (K, 3) m uniformly sampled; windows (n, 2) onset and offset times s (e.g. the
    truth's movements). Each window's peak is its largest speed and its smoothness support is
    continued down the flanks, and it is filtered again at its own cut-off, as in
    ``segment_movements``. A window reaching outside the track or into a gap gives a row of NaN. This separates a metric's own error from the segmentation's:
    a track whose noise hides the rests (so it finds no movement) can still be scored here.
    """
    fs, filtered, speed, notes = smoothed_track(t, pos, params)
    t = np.asarray(t, dtype=float)
    raw = np.asarray(pos, dtype=float)
    runs = finite_runs(np.isfinite(speed))
    rows = []
    for a_s, b_s in np.asarray(windows, dtype=float).reshape(-1, 2):
        a, b = int(np.searchsorted(t, a_s)), int(np.searchsorted(t, b_s, side="right")) - 1
        if a_s < t[0] or b_s > t[-1] or b - a < 4 or not np.all(np.isfinite(speed[a: b + 1])):
            rows.append({name: np.nan for name in METRICS})
            continue
        run = next(r for r in runs if r[0] <= a < r[1])
        lo, hi = max(run[0], a - (b - a)), min(run[1], b + 1 + (b - a))  # room for the flanks
        first = window_movement(speed[lo:hi], a - lo, b - lo, params)
        support = filtered[lo:hi][first.tail_start: first.tail_end + 1]
        cutoff = band_cutoff(np.gradient(support, 1.0 / fs, axis=0), fs, params)
        if cutoff < params.cutoff_hz:  # the window's own cut-off (segmentation step 5)
            p_reg, v_reg = refiltered(raw, fs, [(run, (lo, hi))], cutoff, params.filter_order)[0]
        else:
            p_reg, v_reg = filtered[lo:hi], speed[lo:hi]
        local = Segmentation(t=t[lo:hi], fs=fs, pos=p_reg, speed=v_reg, movements=(), notes=tuple(notes))
        rows.append(movement_metrics(local, window_movement(v_reg, a - lo, b - lo, params)))
    table = pd.DataFrame(rows, columns=list(METRICS))
    table.insert(0, "end_s", np.asarray(windows, dtype=float).reshape(-1, 2)[:, 1])
    table.insert(0, "start_s", np.asarray(windows, dtype=float).reshape(-1, 2)[:, 0])
    return table


__all__ = ["Assessment", "assess_track", "assess_windows", "window_movement", "uniform_track", "MAX_BRIDGED_GAP_S",
           "PEAK_FLAG_COLUMN", "peak_without_kinect"]

"""The spread of every movement metric from the track's own uncertainty.

Why not independent noise per sample: a filter's error is correlated in time. Between two Kinect
fixes a fused track follows the integrated IMU, so its error wanders smoothly over a fraction of
a second rather than flickering sample to sample. Independent draws with the same 1-sigma would
be almost wiped out by the 6 Hz low-pass and understate the spread of peak speed, path length or
SPARC, while the slow part of the real error (which moves a whole movement's speed profile) would
be missing.

The model: the error of each axis is a first-order Gauss-Markov process with the track's own
1-sigma at each sample, ``e[k] = σ[k] u[k]``, ``u[k] = φ u[k-1] + sqrt(1 - φ²) w[k]``,
``φ = exp(-Δt / τ)``, ``w`` standard normal, ``u[0]`` standard normal (stationary, unit variance;
Gelb, Applied Optimal Estimation, 1974, sec. 3.8). ``τ`` is the error's correlation time:
``DEFAULT_ERROR_CORRELATION_S`` = 0.25 s, measured on the shipped data as the 1/e time of the
normalised error (estimate minus truth, over the stated σ) of the Kalman fusion estimators on the
synthetic scenarios and on semi-real BROAD trials 14 and 16 (per axis 0.13-0.69 s, median about
0.24 s; ``benchmarks/assessment.py`` re-measures it). Draws of the whole track are assessed like
the track itself; each draw's movements are matched to the nominal ones by overlap, and a
metric's spread is the standard deviation over the draws in which its movement was found.

Limits: the axes are drawn independently (cross-axis covariance is ignored); the exponential
correlation is rougher at short lags than an IMU-integrated error, so jerk-based metrics (LDLJ,
velocity peaks) may get a somewhat larger spread than the filter's true one; the spread is only
as good as the estimator's stated σ (check its NEES in the harness); a track without σ (a raw
Kinect stream) gets no spread.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import lfilter

from .matching import match_by_overlap
from .movement_metrics import METRICS, metric_array
from .segmentation import DEFAULT_PARAMS, SegmentationParams, segment_movements

DEFAULT_ERROR_CORRELATION_S = 0.25
"""s, correlation time of a fused track's position error (see the module docstring)."""
DEFAULT_DRAWS = 40
"""Draws per spread: the standard deviation of a Gaussian metric from 40 draws is within about
11 % (one standard error, 1/sqrt(2 (n - 1))) of its true value."""


def position_sigma(sigma_or_cov: np.ndarray, k: int) -> np.ndarray:
    """(K, 3) m per-axis 1-sigma from a (K, 3) sigma or a (K, 3, 3) covariance (its diagonal)."""
    s = np.asarray(sigma_or_cov, dtype=float)
    if s.shape == (k, 3, 3):
        s = np.sqrt(np.clip(np.einsum("kii->ki", s), 0, None))
    if s.shape != (k, 3):
        raise ValueError(f"sigma: expected (K, 3) 1-sigma in m or (K, 3, 3) covariance in m² with K = {k}, got {s.shape}")
    if np.any(s[np.isfinite(s)] < 0):
        raise ValueError("sigma: a 1-sigma must not be negative")
    return s


def gauss_markov_errors(sigma: np.ndarray, fs: float, correlation_time_s: float, n_draws: int,
                        rng: np.random.Generator) -> np.ndarray:
    """(n_draws, K, 3) m, draws of the correlated error model of the module docstring.

    sigma : (K, 3) m, 1-sigma per sample and axis (NaN gives NaN). correlation_time_s : τ, s
    (0 gives independent samples). fs : Hz of the track.
    """
    sigma = np.asarray(sigma, dtype=float)
    if not correlation_time_s >= 0:
        raise ValueError(f"correlation_time_s: must be >= 0 s, got {correlation_time_s!r}")
    phi = float(np.exp(-1.0 / (fs * correlation_time_s))) if correlation_time_s > 0 else 0.0
    w = rng.standard_normal((n_draws,) + sigma.shape)
    w[:, 1:] *= np.sqrt(1.0 - phi**2)
    u = lfilter([1.0], [1.0, -phi], w, axis=1)
    return u * sigma[None]


def std_over_draws(values: np.ndarray) -> np.ndarray:
    """Sample standard deviation (ddof 1) over axis 0 of ``values`` (draws, ...), NaN entries left
    out; NaN where fewer than 2 draws hold a value."""
    finite = np.isfinite(values)
    counts = finite.sum(axis=0)
    filled = np.where(finite, values, 0.0)
    mean = filled.sum(axis=0) / np.maximum(counts, 1)
    square = np.where(finite, (values - mean[None]) ** 2, 0.0).sum(axis=0)
    return np.where(counts >= 2, np.sqrt(square / np.maximum(counts - 1, 1)), np.nan)


@dataclass(frozen=True)
class MetricSpread:
    """std : (n, len(METRICS)) standard deviation of each nominal movement's metrics over the draws
    (NaN where fewer than 2 draws found the movement or the metric is undefined);
    found : (n,) fraction of draws in which each movement was found; draws : how many;
    correlation_time_s : τ used."""

    std: np.ndarray
    found: np.ndarray
    draws: int
    correlation_time_s: float


def metric_spread(t: np.ndarray, pos: np.ndarray, sigma: np.ndarray, nominal: np.ndarray,
                  params: SegmentationParams = DEFAULT_PARAMS,
                  correlation_time_s: float = DEFAULT_ERROR_CORRELATION_S, n_draws: int = DEFAULT_DRAWS,
                  seed: int = 0) -> MetricSpread:
    """Spread of the metrics of the ``nominal`` movements (n, 2) onset/offset s of the track ``t``
    (K,) s, ``pos`` (K, 3) m with per-sample ``sigma`` (K, 3) m or covariance (K, 3, 3) m²."""
    t = np.asarray(t, dtype=float)
    pos = np.asarray(pos, dtype=float)
    sig = position_sigma(sigma, t.size)
    nominal = np.asarray(nominal, dtype=float).reshape(-1, 2)
    if n_draws < 2:
        raise ValueError(f"n_draws: need at least 2 draws for a spread, got {n_draws}")
    fs = 1.0 / float(np.median(np.diff(t)))
    errors = gauss_markov_errors(np.where(np.isfinite(sig), sig, 0.0), fs, correlation_time_s, n_draws,
                                 np.random.default_rng(seed))
    values = np.full((n_draws, nominal.shape[0], len(METRICS)), np.nan)
    for d in range(n_draws):
        seg = segment_movements(t, pos + errors[d], params)
        intervals, vals = metric_array(seg)
        for i, j in match_by_overlap(nominal, intervals):
            values[d, i] = vals[j]
    std = std_over_draws(values)
    found_n = np.isfinite(values[:, :, 0]).sum(axis=0)
    return MetricSpread(std=std, found=found_n / n_draws, draws=n_draws, correlation_time_s=correlation_time_s)


__all__ = ["DEFAULT_ERROR_CORRELATION_S", "DEFAULT_DRAWS", "position_sigma", "gauss_markov_errors", "std_over_draws",
           "MetricSpread", "metric_spread"]

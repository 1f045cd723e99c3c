"""Metrics as small plugins over one estimator's result on a case, against the case's one truth.

A metric plugin is a function ``(case, result) -> {metric name: value}`` registered in
``METRICS`` (``register_metric``); values that do not apply (no occlusion in the case, no
covariance, no rejection decisions) are left out rather than reported as NaN.
Positions are compared in the camera frame; errors are reported in millimetres.

The pairing of estimate and truth (``paired``): a dense truth (1 kHz simulation, optical
capture) is interpolated at the estimate's times; a sparse truth (held-out Kinect samples) is
met by interpolating the estimate at the truth's times. Only times inside both are scored.

Consistency (Bar-Shalom et al. 2001, sec. 5.4; ``estimators.consistency``): the NEES of the
position (3 dof) and the NIS of each measurement update (dof = rows used) are chi-square when
the filter is consistent. Per run the harness reports their means normalised by the dof
(expected 1) and the fraction of samples inside the two-sided 95 % chi-square interval (expected
0.95); ``nees_bounds`` gives the interval for an average over independent runs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
from scipy.stats import chi2

from limbtrack.estimators.consistency import chi2_bounds, nees
from limbtrack.sensors.kinect_sim import FROZEN, INFERRED_NOISY, JUMP

from .estimator_runs import EstimatorResult
from .harness_scenarios import Case

MM = 1000.0
"""mm per m."""
INJECTED_OUTLIERS = (FROZEN, JUMP, INFERRED_NOISY)
"""Kinect artefacts that deliver a wrong position (``lost`` delivers none): the positives of the
outlier-rejection score."""
PROBABILITY = 0.95
"""Two-sided probability of the chi-square acceptance intervals."""

Metric = Callable[[Case, EstimatorResult], dict[str, float]]
METRICS: dict[str, Metric] = {}
"""Metric plugins by name, in registration order."""


def register_metric(name: str) -> Callable[[Metric], Metric]:
    """Decorator adding a plugin to ``METRICS`` under ``name``."""
    def add(fn: Metric) -> Metric:
        METRICS[name] = fn
        return fn
    return add


@dataclass(frozen=True)
class Paired:
    """Estimate and truth at common times: ``t`` (K,) s, ``error`` (K, 3) m = estimate - truth,
    ``cov`` (K, 3, 3) m² or None."""

    t: np.ndarray
    error: np.ndarray
    cov: np.ndarray | None


def paired(case: Case, result: EstimatorResult) -> Paired:
    """Pair ``result``'s trajectory with ``case``'s truth (see the module docstring)."""
    traj = result.trajectory
    t_est, pos, cov = np.asarray(traj.t), np.asarray(traj.pos), traj.cov
    if case.dense_truth:
        truth = case.truth_at(t_est)
        ok = np.all(np.isfinite(truth), axis=1) & np.all(np.isfinite(pos), axis=1)
        return Paired(t_est[ok], pos[ok] - truth[ok], None if cov is None else np.asarray(cov)[ok])
    t = np.asarray(case.truth_t)
    ok = (t >= t_est[0]) & (t <= t_est[-1]) & np.all(np.isfinite(case.truth_pos), axis=1)
    t = t[ok]
    est = np.stack([np.interp(t, t_est, pos[:, a]) for a in range(3)], axis=1)
    c = None
    if cov is not None:
        near = np.clip(np.searchsorted(t_est, t), 0, t_est.size - 1)
        c = np.asarray(cov)[near]
    return Paired(t, est - case.truth_pos[ok], c)


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(values**2)))


@register_metric("rmse")
def rmse(case: Case, result: EstimatorResult) -> dict[str, float]:
    """3-D RMSE and per-axis RMSE (mm) over every scored sample."""
    p = paired(case, result)
    if p.t.size == 0:
        return {}
    out = {"rmse_mm": MM * _rms(np.linalg.norm(p.error, axis=1))}
    for a, axis in enumerate("xyz"):
        out[f"rmse_{axis}_mm"] = MM * _rms(p.error[:, a])
    return out


@register_metric("max_error")
def max_error(case: Case, result: EstimatorResult) -> dict[str, float]:
    """Largest 3-D error (mm)."""
    p = paired(case, result)
    return {"max_error_mm": MM * float(np.linalg.norm(p.error, axis=1).max())} if p.t.size else {}


@register_metric("occluded")
def occluded_error(case: Case, result: EstimatorResult) -> dict[str, float]:
    """3-D RMSE (mm) over the samples inside the case's occlusions (injected or held out)."""
    p = paired(case, result)
    inside = case.occluded(p.t)
    return {"occluded_rmse_mm": MM * _rms(np.linalg.norm(p.error[inside], axis=1))} if inside.any() else {}


@register_metric("final")
def final_error(case: Case, result: EstimatorResult) -> dict[str, float]:
    """3-D error (mm) at the last scored sample (the drift left at the end)."""
    p = paired(case, result)
    return {"final_error_mm": MM * float(np.linalg.norm(p.error[-1]))} if p.t.size else {}


def _chi2_fraction(values: np.ndarray, dof: np.ndarray) -> float:
    a = (1.0 - PROBABILITY) / 2.0
    return float(np.mean((values >= chi2.ppf(a, dof)) & (values <= chi2.ppf(1.0 - a, dof))))


@register_metric("nees")
def nees_metric(case: Case, result: EstimatorResult) -> dict[str, float]:
    """Position NEES / 3 (mean, expected 1) and the fraction inside the 95 % chi-square(3) interval."""
    p = paired(case, result)
    if p.cov is None or p.t.size == 0:
        return {}
    ok = np.all(np.isfinite(p.cov.reshape(len(p.cov), -1)), axis=1) & (np.linalg.det(p.cov) > 0)
    if not ok.any():
        return {}
    values = nees(np.zeros((int(ok.sum()), 3)), p.error[ok], p.cov[ok])
    return {"nees_mean": float(np.mean(values) / 3.0), "nees_in_95": _chi2_fraction(values, np.full(values.size, 3))}


@register_metric("nis")
def nis_metric(case: Case, result: EstimatorResult) -> dict[str, float]:
    """NIS / dof (mean, expected 1) and the fraction inside each update's 95 % chi-square(dof) interval."""
    if result.nis.size == 0:
        return {}
    return {"nis_mean": float(np.mean(result.nis / result.nis_dof)),
            "nis_in_95": _chi2_fraction(result.nis, result.nis_dof)}


@register_metric("rejection")
def rejection(case: Case, result: EstimatorResult) -> dict[str, float]:
    """Precision and recall of the rejected Kinect samples against the injected outliers
    (``INJECTED_OUTLIERS`` labels), over the samples the estimator judged."""
    if result.decided is None or result.rejected is None:
        return {}
    decided = result.decided
    truth = np.isin(case.artefact, INJECTED_OUTLIERS) & decided
    flagged = result.rejected & decided
    out = {}
    if truth.any():
        out["rejection_recall"] = float((flagged & truth).sum() / truth.sum())
    if flagged.any():
        out["rejection_precision"] = float((flagged & truth).sum() / flagged.sum())
    return out


@register_metric("cost")
def cost(case: Case, result: EstimatorResult) -> dict[str, float]:
    """Wall-clock cost per IMU sample (µs) and the Kinect arrival-to-output latency (mean, max; ms)."""
    out = {}
    if result.wall_s is not None and result.samples:
        out["cost_us_per_sample"] = 1e6 * result.wall_s / result.samples
    if result.latency.size:
        out["latency_mean_ms"] = MM * float(np.mean(result.latency))
        out["latency_max_ms"] = MM * float(np.max(result.latency))
    return out


def nees_bounds(n_runs: int, dof: int = 3) -> tuple[float, float]:
    """95 % interval of the dof-normalised mean NEES averaged over ``n_runs`` independent runs."""
    lo, hi = chi2_bounds(dof, n_runs, PROBABILITY)
    return lo / dof, hi / dof


def score(case: Case, result: EstimatorResult, metrics: Sequence[str] | None = None) -> dict[str, float]:
    """Every metric plugin (or the named ones) on one result: {metric: value}."""
    names = list(METRICS) if metrics is None else list(metrics)
    unknown = [n for n in names if n not in METRICS]
    if unknown:
        raise ValueError(f"metric: unknown name(s) {unknown}; valid ones are {', '.join(METRICS)}")
    out: dict[str, float] = {}
    for name in names:
        out.update(METRICS[name](case, result))
    return out


__all__ = ["METRICS", "Paired", "paired", "register_metric", "score", "nees_bounds", "INJECTED_OUTLIERS"]

# plugins kept in their own modules register themselves on import (after register_metric exists)
from . import assessment_scoring  # noqa: E402,F401  the "assessment" plugin: clinical movement-metric errors
from . import fault_metrics  # noqa: E402,F401  the "faults" plugin: recovery after sensor faults

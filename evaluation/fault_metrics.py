"""Fault metrics (the ``faults`` plugin of ``evaluation.metrics``), and the clear-view helpers the
semi-real diagnosis (``benchmarks/real_fusion.py``) shares.

For a case with fault windows (``Case.extras["faults"]``, the ``faults`` family of
``evaluation.fault_scenarios``):

- ``clear_view_ratio``: the RMSE over the clear view (outside every fault window and the
  ``RECOVERY_S`` after it) as a multiple of the Kinect's own clear-view error (its clean frames
  against the truth at their capture time, ``kinect_clear_error``);
- ``recover_s``: after each fault ends, the time until the error is back within
  ``RECOVERY_FACTOR`` x the Kinect's clear-view error for good (the last excursion above it within
  ``RECOVERY_HORIZON_S``; 0 when it never leaves); the worst over the case's faults;
- ``worst_window_ratio``: over every ``WINDOW_S`` window (0.25 s steps) in which the Kinect
  tracks the wrist in every frame, the largest RMSE of the estimate as a multiple of
  ``kinect-hold``'s over the same window (the issue's "never more than 1.1x kinect-hold").

Targets (issue 13): recover_s ≤ 0.5 s, worst_window_ratio ≤ 1.1.
"""

from __future__ import annotations

import numpy as np

from limbtrack.sensors.kinect_sim import CLEAN

from .estimator_runs import EstimatorResult
from .fusion_runner import kinect_only
from .harness_scenarios import Case
from .metrics import paired, register_metric

RECOVERY_S = 0.5
"""s after a fault ends that are not clear view (the recovery the issue allows)."""
RECOVERY_FACTOR = 2.0
"""Recovered: the error within this multiple of the Kinect's clear-view error."""
RECOVERY_HORIZON_S = 3.0
"""s after a fault's end searched for the last excursion."""
WINDOW_S = 2.0
"""s, the length of the tracked windows compared with kinect-hold."""


def clear_view(intervals, t: np.ndarray, after_s: float = RECOVERY_S) -> np.ndarray:
    """(K,) bool: times ``t`` outside every (start, end) interval and the ``after_s`` after it."""
    t = np.asarray(t, dtype=float)
    mask = np.ones(t.shape, dtype=bool)
    for a, b in intervals:
        mask &= ~((t >= a) & (t < b + after_s))
    return mask


def kinect_clear_error(case: Case, intervals=None) -> float:
    """m, RMSE of the Kinect's clean frames (``artefact`` CLEAN) at their capture time against
    the dense truth, in clear view of ``intervals`` (default the case's occlusions)."""
    inp = case.inputs
    t_cap = inp.t_kinect - inp.kinect_latency
    ok = (np.asarray(case.artefact) == CLEAN) & np.all(np.isfinite(inp.kinect_pos), axis=1)
    ok &= clear_view(case.occlusions if intervals is None else intervals, t_cap)
    truth = case.truth_at(t_cap[ok])
    good = np.all(np.isfinite(truth), axis=1)
    if not good.any():
        return float("nan")
    return float(np.sqrt(np.mean(np.sum((inp.kinect_pos[ok][good] - truth[good]) ** 2, axis=1))))


def _windows_tracked(case: Case, t0: float, t1: float) -> list[tuple[float, float]]:
    inp = case.inputs
    lost = inp.t_kinect[~(np.all(np.isfinite(inp.kinect_pos), axis=1) & (inp.kinect_state != 0))]
    out = []
    for a in np.arange(t0, t1 - WINDOW_S + 1e-9, 0.25):
        if not np.any((lost >= a) & (lost < a + WINDOW_S)):
            out.append((float(a), float(a + WINDOW_S)))
    return out


@register_metric("faults")
def fault_metrics(case: Case, result: EstimatorResult) -> dict[str, float]:
    """clear_view_ratio, recover_s, worst_window_ratio (module docstring); only for fault cases."""
    faults = case.extras.get("faults")
    if not faults or not case.dense_truth:
        return {}
    p = paired(case, result)
    if p.t.size == 0:
        return {}
    err = np.linalg.norm(p.error, axis=1)
    kin = kinect_clear_error(case, faults)
    out: dict[str, float] = {}
    cv = clear_view(faults, p.t)
    if cv.any() and np.isfinite(kin):
        out["clear_view_ratio"] = float(np.sqrt(np.mean(err[cv] ** 2)) / kin)
        worst = 0.0
        for _, end in faults:
            after = (p.t >= end) & (p.t < end + RECOVERY_HORIZON_S)
            above = p.t[after][err[after] > RECOVERY_FACTOR * kin]
            worst = max(worst, float(above[-1] - end) if above.size else 0.0)
        out["recover_s"] = worst
    hold = paired(case, EstimatorResult("kinect-hold", kinect_only(case.inputs, "hold")))
    e_hold = np.linalg.norm(hold.error, axis=1)
    ratios = []
    for a, b in _windows_tracked(case, float(p.t[0]), float(p.t[-1])):
        w, wh = (p.t >= a) & (p.t < b), (hold.t >= a) & (hold.t < b)
        if w.any() and wh.any():
            ratios.append(np.sqrt(np.mean(err[w] ** 2)) / np.sqrt(np.mean(e_hold[wh] ** 2)))
    if ratios:
        out["worst_window_ratio"] = float(np.max(ratios))
    return out


__all__ = ["clear_view", "kinect_clear_error", "fault_metrics", "RECOVERY_S", "RECOVERY_FACTOR", "WINDOW_S"]

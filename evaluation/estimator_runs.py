"""Run one estimator of the harness on a ``Case`` and keep what the metrics score.

Estimators (``HARNESS_ESTIMATORS``):

- the fusion estimators of ``evaluation.fusion_runner`` (``"confidence"``, the paper's method;
  ``"bayesian"``, ``"kalman"``, ``"gated-kalman"``, and the recommended ``"robust"``,
  ``estimators.RobustFusion``, run with the case's sensor noise levels ``Case.extras["robust_params"]``),
  replayed as streams; the paper's fusion and
  Bayesian fusion take the IMU-only position track as the IMU's reading, by default the ZUPT
  track (causal);
- ``"confidence-kinect-fallback"``: the paper's fusion under the other reading of its decision
  rule. When neither sensor supports the other the paper does not say which failed; ``"confidence"``
  keeps the reading nearest the previous fused value, this variant takes the Kinect alone (the
  paper's "when the IMU drifts, Kinect alone", ``ConfidenceFusion(fallback=1)``). Both are reported;
- ``"confidence-paper-imu"``: the paper's whole pipeline, its fusion fed the paper's drift-corrected
  IMU track (eq. 3-15). That correction needs the whole recording (it fits the velocity drift
  between the rests at both ends), so this variant is offline;
- ``"<estimator>-rts"`` for kalman, gated-kalman and robust (``evaluation.smoothers``): offline
  fixed-interval RTS smoothing with the control term, compared with ``kinect-interp``;
- single-sensor baselines: ``"imu-paper"`` (the paper's IMU drift correction, eq. 3-15),
  ``"imu-zupt"`` (zero-velocity updates), ``"kinect-hold"`` (last tracked Kinect position, causal)
  and ``"kinect-interp"`` (linear interpolation between tracked Kinect positions: offline, it
  sees the sample after a gap, which no live estimator can).

``run_estimator`` is a thin wrapper over ``fusion_runner``: it builds the estimator with
``make_estimator``, records each measurement update's normalised innovation (NIS) by wrapping
the estimator object's ``update``, and replays the streams with the runner's event loop for that
estimator family. It also labels every Kinect sample the estimator accepted or rejected, from
the estimators' decision logs.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any, Sequence

import numpy as np

from limbtrack.estimators import ConfidenceFusion, GatedKalman, RobustFusion
from limbtrack.sensors import Trajectory
from limbtrack.sensors.model import NOT_TRACKED
from limbtrack.tracking.estimator_drivers import RECOMMENDED_ESTIMATOR

from . import fusion_runner
from .fusion_runner import ESTIMATOR_NAMES, kinect_only, make_estimator
from .harness_scenarios import Case
from .smoothers import SMOOTHER_NAMES, base_estimator, smoothed_trajectory

BASELINE_NAMES = ("imu-paper", "imu-zupt", "kinect-hold", "kinect-interp")
HARNESS_ESTIMATORS = ("confidence", "confidence-kinect-fallback", "confidence-paper-imu", "bayesian", "kalman", "gated-kalman",
                      "robust") + SMOOTHER_NAMES + BASELINE_NAMES
"""Estimator names the harness runs, the paper's method first."""
PAPER_METHODS = ("confidence", "confidence-kinect-fallback", "confidence-paper-imu", "imu-paper")
"""The paper's own methods (fusion under both readings of its decision rule, its whole pipeline,
and IMU drift correction)."""
RECOMMENDED = RECOMMENDED_ESTIMATOR
"""The estimator the harness recommends (``tracking.RECOMMENDED_ESTIMATOR``, the default of
``limbtrack fuse``): the fault-tolerant ``estimators.RobustFusion``; the summary marks it."""
GATE_LOGGING = (GatedKalman, RobustFusion)
"""Estimator classes whose ``decisions_`` hold ``GateDecision`` records (accept/reject per Kinect frame)."""
PAPER_VARIANT_PARAMS = {"confidence-kinect-fallback": ("confidence", {"fallback": 1})}
"""Harness names that run a fusion estimator with fixed constructor parameters."""


@dataclass
class EstimatorResult:
    """What one estimator produced on one case.

    trajectory : estimate (camera frame, m) with ``cov`` (K, 3, 3) m² when the estimator has one,
        and ``source`` (what each sample rests on, as ``limbtrack fuse`` writes it) for the live replays.
    wall_s : s, wall-clock time of the whole run (None for precomputed baselines).
    samples : IMU samples processed (for the per-sample cost).
    latency : (M',) s arrival-to-output latency of each Kinect sample processed (fusion only).
    nis : (U,) normalised innovation squared of each measurement update; nis_dof : (U,) its dof.
    decided : (M,) bool, Kinect samples the estimator judged (accepted or rejected);
    rejected : (M,) bool, those it rejected: the gated filter's "reject"; for the paper's fusion, a
        Kinect reading left out on every axis (it contributed nothing).
    decision_t : (D,) s, times of the decisions (Kinect arrival times);
    sensor_used : (D, S) bool, whether each sensor's reading was used (on at least one axis),
        S = 2 (IMU, Kinect) for the paper's fusion, 1 (Kinect) for the gated Kalman filter.
    estimator : the estimator object after the run (its ``decisions_`` for figures).
    """

    name: str
    trajectory: Trajectory
    wall_s: float | None = None
    samples: int = 0
    latency: np.ndarray = field(default_factory=lambda: np.zeros(0))
    nis: np.ndarray = field(default_factory=lambda: np.zeros(0))
    nis_dof: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    decided: np.ndarray | None = None
    rejected: np.ndarray | None = None
    decision_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    sensor_used: np.ndarray = field(default_factory=lambda: np.zeros((0, 1), dtype=bool))
    estimator: Any = None


def check_estimators(names: Sequence[str] | str | None) -> tuple[str, ...]:
    """Validated estimator names (None gives ``HARNESS_ESTIMATORS``); unknown ones raise listing the valid."""
    if names is None:
        return HARNESS_ESTIMATORS
    if isinstance(names, str):
        names = [names]
    names = tuple(dict.fromkeys(names))
    unknown = [n for n in names if n not in HARNESS_ESTIMATORS]
    if unknown:
        raise ValueError(f"estimator: unknown name(s) {', '.join(map(repr, unknown))}; valid ones are {', '.join(HARNESS_ESTIMATORS)}")
    if not names:
        raise ValueError("estimator: no estimator given; pass at least one of " + ", ".join(HARNESS_ESTIMATORS))
    return names


class _NisRecorder:
    """Wraps an estimator object's ``update`` to keep each update's NIS ``yᵀ S⁻¹ y`` and its dof."""

    def __init__(self, est: Any) -> None:
        self.est, self.values, self.dof = est, [], []
        self._update = est.update
        est.update = self

    def __call__(self, z, *args, **kwargs):
        before = getattr(self.est, "decisions_", None)
        n_before = before.count if before is not None else 0
        self._update(z, *args, **kwargs)
        if z is None:
            return
        est = self.est
        if isinstance(est, GATE_LOGGING):
            rec = est.decisions_.last() if est.decisions_.count > n_before else None
            if rec is not None and rec.action in ("accept", "inflate", "reacquire", "reanchor", "soft"):
                self.values.append(rec.m2)
                self.dof.append(3)
            return
        if isinstance(est, ConfidenceFusion):
            dof = int(est.decisions_.last().used.sum())
        else:
            dof = int(np.isfinite(np.asarray(z, dtype=float)).sum())
        if dof > 0:
            m = float(est.mahalanobis)
            self.values.append(m * m)
            self.dof.append(dof)


def _judged_samples(case: Case, t0: float) -> np.ndarray:
    """(M,) bool, Kinect samples from ``t0`` on that carry a position (those an estimator can judge)."""
    inp = case.inputs
    return (inp.t_kinect >= t0) & (inp.kinect_state != NOT_TRACKED) & np.all(np.isfinite(inp.kinect_pos), axis=1)


def _decision_labels(case: Case, est: Any, t0: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(decided, rejected) over the M Kinect samples, and (decision_t, sensor_used) of every
    recorded decision, from the estimator's decision log."""
    judged = _judged_samples(case, t0)
    m = judged.size
    decided = np.zeros(m, dtype=bool)
    rejected = np.zeros(m, dtype=bool)
    t_kin = case.inputs.t_kinect
    if isinstance(est, GATE_LOGGING):
        actions = [r.action for r in est.decisions_.records if r.action not in ("zero-velocity", "skip-state")]
        idx = np.flatnonzero(judged)[: len(actions)]
        decided[idx] = True
        rejected[idx] = [a == "reject" for a in actions[: idx.size]]
        return decided, rejected, t_kin[idx], ~rejected[idx][:, None]
    if isinstance(est, ConfidenceFusion):
        records = est.decisions_.records
        processed = np.flatnonzero(t_kin >= t0)[: len(records)]
        used = np.array([r.used.any(axis=0) for r in records[: processed.size]], dtype=bool).reshape(-1, est.n_sensors)
        for j, u in zip(processed, used):
            if judged[j]:
                decided[j] = True
                rejected[j] = not bool(u[-1])  # the Kinect (last sensor) left out on every axis
        return decided, rejected, t_kin[processed], used
    return judged, rejected, np.zeros(0), np.zeros((0, 1), dtype=bool)


def _first_fix(case: Case) -> float:
    inp = case.inputs
    ok = (inp.kinect_state != NOT_TRACKED) & np.all(np.isfinite(inp.kinect_pos), axis=1)
    return float(inp.t_kinect[np.flatnonzero(ok)[0]])


def run_estimator(name: str, case: Case, **params: Any) -> EstimatorResult:
    """Run harness estimator ``name`` (one of ``HARNESS_ESTIMATORS``) on ``case``."""
    check_estimators([name])
    inputs = case.inputs
    t0 = _first_fix(case)
    after = inputs.t_imu >= t0
    if name in ("imu-paper", "imu-zupt"):
        track = case.imu_tracks[name.removeprefix("imu-")]
        if track is None:
            raise ValueError(f"{name}: the IMU method cannot run on {case.scenario} (it needs a rest at both ends)")
        return EstimatorResult(name, Trajectory(t=inputs.t_imu[after], pos=track[after], name=name))
    if name in SMOOTHER_NAMES:  # offline: fixed-interval RTS over the filter's run (evaluation.smoothers)
        if base_estimator(name) == RECOMMENDED:
            params = {**case.extras.get("robust_params", {}), **params}
        start = time.perf_counter()
        traj, est = smoothed_trajectory(name, inputs, **params)
        return EstimatorResult(name, traj, wall_s=time.perf_counter() - start, samples=int(traj.t.size), estimator=est)
    if name in ("kinect-hold", "kinect-interp"):
        traj = kinect_only(inputs, name.removeprefix("kinect-").replace("interp", "interpolate"))
        return EstimatorResult(name, Trajectory(t=traj.t, pos=traj.pos, name=name))
    if name == "confidence-paper-imu":
        if case.imu_tracks.get("paper") is None:
            raise ValueError(f"{name}: the paper's IMU method cannot run on {case.scenario} (it needs a rest at both ends)")
        inputs = replace(inputs, imu_pos=case.imu_tracks["paper"])
        name_run = "confidence"
    elif name in PAPER_VARIANT_PARAMS:
        name_run, fixed = PAPER_VARIANT_PARAMS[name]
        params = {**fixed, **params}
    else:
        name_run = name
    if name_run == RECOMMENDED:  # the case's sensor-specific noise levels (Case.extras["robust_params"])
        params = {**case.extras.get("robust_params", {}), **params}
    assert name_run in ESTIMATOR_NAMES
    est = make_estimator(name_run, inputs, **params)
    recorder = _NisRecorder(est)
    start = time.perf_counter()
    # the live pipeline (fusion_runner.replay); the paper's offline variant keeps its given IMU track
    run = fusion_runner.replay(est, inputs, imu_track="given" if name == "confidence-paper-imu" else "causal")
    wall = time.perf_counter() - start
    decided, rejected, decision_t, sensor_used = _decision_labels(case, est, t0)
    scored = run.imu_rate_trajectory  # every estimator scored on the IMU time grid (no extra rows at Kinect frames)
    traj = Trajectory(t=scored.t, pos=scored.pos, cov=_position_cov(scored.cov), source=scored.source, name=name)
    return EstimatorResult(name, traj, wall_s=wall, samples=int(scored.t.size), latency=np.asarray(run.latency),
                           nis=np.asarray(recorder.values, dtype=float), nis_dof=np.asarray(recorder.dof, dtype=int),
                           decided=decided, rejected=rejected, decision_t=decision_t, sensor_used=sensor_used,
                           estimator=est)


def run_all(case: Case, estimators: Sequence[str] | str | None = None) -> dict[str, EstimatorResult]:
    """Every named estimator (default all that can run) on ``case``: {name: result}; those that
    cannot run on it (``ValueError``) are left out."""
    out = {}
    for name in check_estimators(estimators):
        try:
            out[name] = run_estimator(name, case)
        except ValueError:
            continue
    return out


def _position_cov(cov: np.ndarray | None) -> np.ndarray | None:
    if cov is None:
        return None
    cov = np.asarray(cov, dtype=float)
    return cov[:, :3, :3] if cov.ndim == 3 and cov.shape[1] >= 3 else None


__all__ = ["HARNESS_ESTIMATORS", "BASELINE_NAMES", "PAPER_METHODS", "EstimatorResult", "check_estimators", "run_estimator", "run_all"]

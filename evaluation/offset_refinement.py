"""Offline refinement of the IMU-to-Kinect clock offset by the fusion's own innovations.

The calibration's offset (``sensors.calibration``) comes from low-passed accelerations or
windowed displacements; on fast movements a few milliseconds of error matter (BROAD trial 16,
accelerations to 97 m/s²: one 3.5 ms IMU sample of clock error takes ``robust``'s clear view
from 0.84x to 1.4-1.6x the Kinect's, ``python benchmarks/real_fusion.py --timing-grid``). The
filter itself says which clock fits: with the IMU late or early, its prediction of each Kinect
frame is off along the velocity, and the innovations grow.

``refine_offset`` replays the recording through the live pipeline (``fusion_runner.replay``)
with the IMU's times shifted by a few steps of ``step`` s and keeps the shift with the smallest
``innovation_score``: the mean over the Kinect frames the gate judged of ``min(m², γ)``, the
Gaussian innovation's −2 log-likelihood (up to ``log|S|``) capped at the gate, so that a frame
the gate rejects costs the same at every shift (a Huber-like robust loss; artefacts do not pick
the clock). It walks downhill from 0 one ``step`` at a time, at most ``max_steps`` each way, and
takes the vertex of the parabola through the best shift and its neighbours when a replay there
scores no worse than the best step (the score is V-shaped rather than parabolic a step or more
from its minimum, so the vertex is checked, not trusted).

It uses the whole recording: an offline calibration step, like the calibration it refines (the
live pipeline then runs causally with the refined offset).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from limbtrack.sensors.calibration_file import Calibration
from limbtrack.sensors.model import JointStream

from .fusion_runner import FusionInputs, imu_rate, recording_inputs, replay

JUDGED_ACTIONS = ("accept", "soft", "reject")
"""``GateDecision.action`` values of the frames whose innovation the gate judged."""
MAX_STEPS = 4
"""Steps of the walk each way from 0, of one IMU period each: 42 ms in the harness's 95 Hz BROAD cases
(14 ms at BROAD's own 285.7 Hz), 80 ms at UTD-MHAD's 50 Hz."""


@dataclass(frozen=True)
class OffsetRefinement:
    """The result of ``refine_offset``.

    shift : s, to add to the IMU's times (a later IMU clock > 0): the parabola's vertex, or the
        best step when the vertex scores worse than it.
    shifts : (K,) s, the shifts replayed (the walk's steps, then the vertex). scores : (K,) their
        ``innovation_score``.
    step : s, the walk's step. at_edge : True when the best replayed shift is ``max_steps``
        steps from 0 (the walk stopped there: the shift may be larger).
    """

    shift: float
    shifts: np.ndarray
    scores: np.ndarray
    step: float
    at_edge: bool

    @property
    def score_before(self) -> float:
        """The score at shift 0 (the calibration's offset)."""
        return float(self.scores[np.flatnonzero(self.shifts == 0.0)[0]])

    @property
    def score_at_shift(self) -> float:
        """The score at ``shift``."""
        return float(self.scores[np.flatnonzero(self.shifts == self.shift)[-1]])


def innovation_score(estimator: Any) -> float:
    """Mean over the Kinect frames the gate judged (``JUDGED_ACTIONS``) of ``min(m², γ)``, from the
    estimator's ``decisions_`` (``GateDecision`` records: ``m2``, ``threshold``). 3 for a right
    model's accepted frames (chi-square, 3 dof). Raises ``ValueError`` for an estimator that keeps
    no gate decisions or judged no frame."""
    log = getattr(estimator, "decisions_", None)
    if log is None:
        raise ValueError(f"refine_offset: {type(estimator).__name__} keeps no gate decisions (decisions_); "
                         "refine with a gated estimator: robust or gated-kalman")
    judged = [(r.m2, r.threshold) for r in log.records if r.action in JUDGED_ACTIONS and np.isfinite(r.m2)]
    if not judged:
        raise ValueError("refine_offset: the gate judged no Kinect frame; the recording has no tracked joint "
                         "after the first fix")
    m2, gate = np.array(judged).T
    return float(np.mean(np.minimum(m2, gate)))


def shifted(inputs: FusionInputs, shift: float) -> FusionInputs:
    """``inputs`` with the IMU's times later by ``shift`` s (the arrays are new; ``inputs`` is kept)."""
    return replace(inputs, t_imu=np.asarray(inputs.t_imu, dtype=float) + float(shift))


def refine_offset(estimator: str, inputs: FusionInputs, step: float | None = None, max_steps: int = MAX_STEPS,
                  **params: Any) -> OffsetRefinement:
    """The shift of the IMU's times that minimises ``estimator``'s ``innovation_score`` (module docstring).

    estimator : a ``tracking.ESTIMATORS`` name whose objects keep gate decisions (``robust``,
        ``gated-kalman``). inputs : both streams, the IMU already on the Kinect's clock by the
        calibration's offset. step : s, the walk's step (default one IMU period). max_steps :
        steps each way (>= 1). params : the estimator's keyword arguments (its noise profile).

    Each score is one replay of the whole recording: 4 replays when 0 is best (three steps and the
    vertex), up to ``max_steps + 3``.
    """
    step = 1.0 / imu_rate(inputs) if step is None else float(step)
    if not (np.isfinite(step) and step > 0):
        raise ValueError(f"refine_offset: step must be a positive number of seconds, got {step}")
    if int(max_steps) < 1:
        raise ValueError(f"refine_offset: max_steps must be >= 1, got {max_steps}")
    scores: dict[int, float] = {}

    def replayed(shift: float) -> float:
        return innovation_score(replay(estimator, shifted(inputs, shift), **params).estimator)

    def score(k: int) -> float:
        if k not in scores:
            scores[k] = replayed(k * step)
        return scores[k]

    best = 0
    for direction in (-1, 1):
        while abs(best + direction) <= max_steps and score(best + direction) < score(best):
            best += direction
        if best != 0:
            break
    for k in (best - 1, best + 1):  # the parabola's neighbours
        if abs(k) <= max_steps:
            score(k)
    shifts = [k * step for k in scores]
    values = [scores[k] for k in scores]
    shift = best * step
    if best - 1 in scores and best + 1 in scores:
        s0, s1, s2 = scores[best - 1], scores[best], scores[best + 1]
        curvature = s0 - 2.0 * s1 + s2
        if curvature > 0:
            vertex = shift + 0.5 * step * (s0 - s2) / curvature
            at_vertex = replayed(vertex)
            shifts.append(vertex)
            values.append(at_vertex)
            if at_vertex <= s1:  # the parabola is a model of the score: kept only where it holds
                shift = vertex
    return OffsetRefinement(shift=float(shift), shifts=np.array(shifts), scores=np.array(values), step=step,
                            at_edge=abs(best) == max_steps)


def refined_calibration(calibration: Calibration, imu: Any, joints: JointStream, joint: str = "WristRight",
                        estimator: str = "robust", kinect_latency: float = 0.0,
                        **params: Any) -> tuple[Calibration, OffsetRefinement]:
    """``calibration`` with its offset refined on a recording (``refine_offset`` over
    ``fusion_runner.recording_inputs``: the live pipeline's causal path on the raw readings), and
    the refinement. ``offset_refined_s`` adds up the shifts of every refinement applied.

    imu : ``ImuRecording`` (its own clock). joints : the Kinect stream. params : the estimator's
    keyword arguments (the recording's noise profile, ``estimators.robust_profiles``).
    """
    found = refine_offset(estimator, recording_inputs(imu, joints, calibration, joint=joint,
                                                      kinect_latency=kinect_latency), **params)
    before = calibration.offset_refined_s or 0.0
    return replace(calibration, offset=calibration.offset + found.shift, offset_refined_s=before + found.shift), found


__all__ = ["OffsetRefinement", "innovation_score", "refine_offset", "refined_calibration", "shifted",
           "JUDGED_ACTIONS", "MAX_STEPS"]

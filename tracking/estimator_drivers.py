"""How the live pipeline drives each family of estimator, and the registry that says which is which.

Two families:

- ``KalmanDriver`` (``KalmanBaseline``, ``GatedKalman`` and any estimator driven like them, e.g.
  the fault-tolerant ``robust``): each IMU step predicts with the mean of the last two linear
  accelerations over the interval as control input, a rest flag applies
  ``update_zero_velocity()`` where the estimator has it; each Kinect frame updates at once. With a
  capture-to-arrival latency the measurement is applied at its capture time: the filter rolls
  back to the stored state before it, updates, and replays the stored IMU steps (out-of-sequence
  measurement by reprocessing; a bounded history of ``latency / dt + 4`` steps). Estimators whose
  class sets ``accepts_imu_faults`` get ``imu_ok`` in ``predict``.
- ``AlignedDriver`` (the paper's ``ConfidenceFusion`` and ``BayesianFusion``): the IMU reading is
  the IMU-only position track, rate-aligned to each Kinect frame by eq. 17
  (``preprocessing.rate_alignment.StreamingAligner``); a Kinect frame is fused when the IMU step
  that brackets it arrives (a wait of up to one IMU period), one predict + update per frame.

``ESTIMATORS`` (an ``EstimatorRegistry``) maps the CLI names to an ``EstimatorKind`` (how to build
the estimator at the first Kinect fix, and its driver). Any class in ``limbtrack.estimators.ESTIMATORS``
that is not listed but has ``update_zero_velocity`` is registered with the Kalman driver (that is
how ``robust`` joins once it exists).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from limbtrack.estimators import ESTIMATORS as ESTIMATOR_CLASSES
from limbtrack.estimators import BayesianFusion, ConfidenceFusion, GatedKalman, KalmanBaseline
from limbtrack.preprocessing.rate_alignment import StreamingAligner

from .imu_stage import ImuStep

from limbtrack.sensors.model import NOT_TRACKED


@dataclass(frozen=True)
class KinectOutput:
    """The fused output for one Kinect frame: t (s, arrival), wait (s of stream time it waited
    for its IMU bracket, eq. 17), position (3,) m."""

    t: float
    wait: float
    position: np.ndarray


class KalmanDriver:
    """Event handling of a Kalman-family estimator (module docstring)."""

    def __init__(self, kf: Any, t0: float, kinect_latency: float = 0.0) -> None:
        self.estimator = kf
        self.kinect_latency = float(kinect_latency)
        self.t = float(t0)  # time of the filter's state
        self.zero_velocity = hasattr(kf, "update_zero_velocity")
        self.takes_state = self.zero_velocity
        self.takes_imu_ok = bool(getattr(type(kf), "accepts_imu_faults", False))
        self.u_last: np.ndarray | None = None
        keep = int(np.ceil(self.kinect_latency / max(float(kf.dt), 1e-6))) + 4
        self.history: deque[tuple[float, np.ndarray, np.ndarray, np.ndarray, bool, bool]] = deque(maxlen=keep)

    @property
    def position(self) -> np.ndarray:
        return self.estimator.position

    @property
    def position_cov(self) -> np.ndarray:
        return self.estimator.position_cov

    def _advance(self, t: float, u: np.ndarray, ok: bool = True) -> None:
        dt = t - self.t
        if dt > 0:
            if self.takes_imu_ok:
                self.estimator.predict(u=u, dt=dt, imu_ok=ok)
            else:
                self.estimator.predict(u=u, dt=dt)
            self.t = t

    def imu(self, step: ImuStep) -> None:
        """Predict to the step's time; a zero-velocity update at a rest."""
        a = step.lin_acc
        if self.u_last is None:
            u = a
        else:
            u = self.u_last + a  # a new array: halved in place (the values of 0.5 * (u_last + a))
            u *= 0.5
        dt = step.t - self.t  # ``_advance``, written out: one call fewer per IMU sample
        if dt > 0:
            if self.takes_imu_ok:
                self.estimator.predict(u=u, dt=dt, imu_ok=step.ok)
            else:
                self.estimator.predict(u=u, dt=dt)
            self.t = step.t
        if step.rest and self.zero_velocity:
            self.estimator.update_zero_velocity()
        self.u_last = a
        if self.kinect_latency > 0:  # the rollback history is only read for delayed Kinect frames
            self.history.append((self.t, u, self.estimator.x.copy(), self.estimator.P.copy(), step.rest, step.ok))

    def _update(self, z: np.ndarray, state: int) -> None:
        if self.takes_state:
            self.estimator.update(z, state=state)
        else:
            self.estimator.update(z)

    def kinect(self, t: float, z: np.ndarray, state: int, imu_ok: bool = True) -> list[KinectOutput]:
        """Apply one Kinect frame (arrival time t s, position (3,) m, Kinect state) at its capture time;
        ``imu_ok`` False: the prediction up to it has no IMU reading (estimators that take the flag
        then run their IMU-less model)."""
        valid = state != NOT_TRACKED and all(map(math.isfinite, np.asarray(z, dtype=float).ravel().tolist()))
        t_capture = t - self.kinect_latency
        replay: list[tuple[float, np.ndarray, bool, bool]] = []
        u_last = np.zeros(3) if self.u_last is None else self.u_last
        if self.kinect_latency > 0 and self.history and t_capture < self.t:
            entries = list(self.history)
            base = max((i for i, e in enumerate(entries) if e[0] <= t_capture), default=None)
            if base is not None:
                tb, _, xb, Pb, _, _ = entries[base]
                if hasattr(self.estimator, "time_"):  # an estimator with its own clock (RobustFusion) rolls back too
                    self.estimator.time_ -= self.t - tb
                self.estimator.x, self.estimator.P, self.t = xb.copy(), Pb.copy(), tb
                replay = [(e[0], e[1], e[4], e[5]) for e in entries[base + 1:]]
                self._advance(t_capture, replay[0][1] if replay else u_last, replay[0][3] if replay else True)
        else:
            self._advance(max(t_capture, self.t), u_last, imu_ok)
        if valid:
            self._update(z, state)
        if replay:
            kept = list(self.history)[: len(self.history) - len(replay)]
            self.history.clear()
            self.history.extend(kept)
            for t_step, u, rest, ok in replay:
                self._advance(t_step, u, ok)
                if rest and self.zero_velocity:
                    self.estimator.update_zero_velocity(record=False)
                self.history.append((self.t, u, self.estimator.x.copy(), self.estimator.P.copy(), rest, ok))
        return [KinectOutput(t, 0.0, self.estimator.position)]

    def position_at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(position (3,) m, covariance (3, 3) m²) at ``t`` s, extrapolated from the filter's state
        time at constant velocity without changing the state: the output of a frame fused while the
        IMU is silent, stamped at its arrival while the filter stands at its capture time
        (``kinect_latency`` earlier). ``t`` at or before the state's time gives the state's own."""
        est = self.estimator
        p, P = np.asarray(est.position, dtype=float), np.asarray(est.position_cov, dtype=float)
        h = t - self.t
        vel = getattr(est, "vel_index", None)
        if h <= 0 or vel is None:
            return p, P
        pos = est.pos_index
        x, full = np.asarray(est.x, dtype=float).ravel(), np.asarray(est.P, dtype=float)
        P_pv, P_vv = full[np.ix_(pos, vel)], full[np.ix_(vel, vel)]
        return p + h * x[vel], P + h * (P_pv + P_pv.T) + h * h * P_vv

    def kinect_without_imu(self, t: float, z: np.ndarray, state: int) -> list[KinectOutput]:
        """A Kinect frame while the IMU is silent: predict with zero acceleration, flagged as no IMU
        reading (RobustFusion then coasts on its IMU-less constant-velocity model with the arm's
        unknown acceleration, ``fault_accel_std``, instead of trusting a zero input), then update."""
        self.u_last = np.zeros(3)
        self.history.clear()
        return self.kinect(t, z, state, imu_ok=False)


class AlignedDriver:
    """Event handling of the paper's fusion (module docstring): eq. 17, then predict + update."""

    def __init__(self, est: Any, t0: float, kinect_latency: float = 0.0) -> None:
        self.estimator = est
        self.aligner = StreamingAligner()
        self.t = float(t0)
        self.anchor: np.ndarray | None = None  # added to the IMU track: its value at the first fix -> that fix
        self._last_track: np.ndarray | None = None
        self.first_fix: np.ndarray | None = None

    @property
    def position(self) -> np.ndarray:
        return self.estimator.x[:, 0].copy()

    @property
    def position_cov(self) -> np.ndarray:
        return self.estimator.P.copy()

    def anchor_track(self, track: np.ndarray | None, first_fix: np.ndarray) -> None:
        """Anchor the IMU-only track at the first Kinect fix: ``track_now -> first_fix``."""
        self.anchor = np.array(first_fix, dtype=float) - (np.zeros(3) if track is None else track)

    def _fuse(self, t: float, imu_reading: np.ndarray, z: np.ndarray) -> None:
        if t > self.t:
            self.estimator.predict(dt=t - self.t)
            self.t = t
        self.estimator.update(np.concatenate([imu_reading, z]))

    def imu(self, step: ImuStep) -> list[KinectOutput]:
        """Push the step's anchored IMU track; fuse the Kinect frames it brackets."""
        if self.anchor is None:
            self.anchor = np.zeros(3)
        out = []
        for s in self.aligner.push_fast(step.t, step.track + self.anchor):
            t_k, z = s.payload
            self._fuse(s.t, s.fast, z)
            out.append(KinectOutput(t_k, s.wait, self.position))
        return out

    def position_at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(position (3,) m, covariance (3, 3) m²): the fusion's own (eq. 17 fuses at the frames'
        times; it has no velocity to extrapolate with)."""
        return np.asarray(self.position, dtype=float), np.asarray(self.position_cov, dtype=float)

    def kinect(self, t: float, z: np.ndarray, state: int) -> list[KinectOutput]:
        """Queue one Kinect frame (position NaN where not tracked) for eq. 17."""
        z = np.asarray(z, dtype=float) if state != NOT_TRACKED else np.full(3, np.nan)
        out = []
        for s in self.aligner.push_slow(t, (t, z)):
            self._fuse(s.t, s.fast, s.payload[1])
            out.append(KinectOutput(t, s.wait, self.position))
        return out

    def kinect_without_imu(self, t: float, z: np.ndarray, state: int) -> list[KinectOutput]:
        """A Kinect frame while the IMU is silent: fused with the IMU reading missing (NaN)."""
        z = np.asarray(z, dtype=float) if state != NOT_TRACKED else np.full(3, np.nan)
        if np.isfinite(z).all():
            self._fuse(max(t, self.t), np.full(3, np.nan), z)
        return [KinectOutput(t, 0.0, self.position)]


@dataclass(frozen=True)
class EstimatorKind:
    """How to build an estimator at the first fix and which driver runs it.

    make : (dt s, x0 (3,) m, **params) -> estimator. driver : ``KalmanDriver`` or ``AlignedDriver``.
    """

    make: Callable[..., Any]
    driver: type


def _kalman_kind(cls: type) -> EstimatorKind:
    return EstimatorKind(make=lambda dt, x0, **p: cls(**{"dt": dt, "x0": x0, **p}), driver=KalmanDriver)


def _aligned_kind(cls: type) -> EstimatorKind:
    return EstimatorKind(make=lambda dt, x0, **p: cls(**{"n_sensors": 2, "x0": x0, **p}), driver=AlignedDriver)


class EstimatorRegistry:
    """Estimator name -> ``EstimatorKind``; ``kind_of(obj)`` finds the kind of a built estimator."""

    def __init__(self) -> None:
        self._kinds: dict[str, tuple[type, EstimatorKind]] = {}

    def register(self, name: str, cls: type, kind: EstimatorKind) -> None:
        """Add (or replace) estimator ``name`` of class ``cls``."""
        self._kinds[name] = (cls, kind)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self._kinds)

    def __contains__(self, name: object) -> bool:
        return name in self._kinds

    def kind(self, name: str) -> EstimatorKind:
        """The kind of estimator ``name``; ``ValueError`` listing the names for an unknown one."""
        if name not in self._kinds:
            raise ValueError(f"estimator: expected one of {', '.join(self._kinds)}, got {name!r}")
        return self._kinds[name][1]

    def cls(self, name: str) -> type:
        """The estimator class registered as ``name``."""
        self.kind(name)
        return self._kinds[name][0]

    def kind_of(self, estimator: Any) -> EstimatorKind:
        """The kind of a built estimator: the registered class nearest its own in the MRO."""
        for cls in type(estimator).__mro__:
            for registered, kind in self._kinds.values():
                if registered is cls:
                    return kind
        raise ValueError(f"estimator: {type(estimator).__name__} is not a registered estimator class "
                         f"({', '.join(self._kinds)})")


ESTIMATORS = EstimatorRegistry()
"""The live pipeline's estimators by CLI name."""

RECOMMENDED_ESTIMATOR = "robust"
"""The fault-tolerant ``estimators.RobustFusion``: ``limbtrack fuse`` / ``live``'s default and the
harness's recommended estimator."""
ESTIMATORS.register("bayesian", BayesianFusion, _aligned_kind(BayesianFusion))
ESTIMATORS.register("confidence", ConfidenceFusion, _aligned_kind(ConfidenceFusion))
ESTIMATORS.register("kalman", KalmanBaseline, _kalman_kind(KalmanBaseline))
ESTIMATORS.register("gated-kalman", GatedKalman, _kalman_kind(GatedKalman))
for _name, _cls in ESTIMATOR_CLASSES.items():
    if _name not in ESTIMATORS and hasattr(_cls, "update_zero_velocity"):
        ESTIMATORS.register(_name, _cls, _kalman_kind(_cls))

__all__ = ["AlignedDriver", "ESTIMATORS", "EstimatorKind", "EstimatorRegistry", "KalmanDriver", "KinectOutput",
           "RECOMMENDED_ESTIMATOR"]

"""Run a fusion estimator over an IMU stream and a Kinect joint stream, as samples arrive.

Inputs (``FusionInputs``), all in the Kinect camera frame:

- IMU at its own rate: linear acceleration (gravity removed, m/s²), a zero-velocity flag, and
  the IMU-only position track (m) the paper's fusion needs;
- Kinect at its own rate: one joint's positions (m, NaN when lost) and tracking states.

``camera_frame_inputs`` builds them from an earth-frame IMU (anything with ``t``, ``lin_acc``,
``rest``, e.g. ``sensors.orientation.EarthFrameImu``), a ``JointStream`` and the rotation from
the IMU's earth frame to the camera frame.

``run_fusion(name, inputs)`` replays both streams merged in time order (an event loop, as a live
system would see them) and returns the fused ``Trajectory`` sampled at the IMU times from the
first Kinect fix on (each output is the estimate after every sample that had arrived by then),
the estimator (with its decision record), and, for every Kinect sample, the latency from its
arrival to its fused output:

- ``"kalman"`` / ``"gated-kalman"``: each IMU sample predicts (control input = mean of the last
  two accelerations over the interval); each Kinect sample updates at once (zero wait). With
  ``kinect_latency > 0`` the measurement is applied at its capture time
  ``t - kinect_latency``: the filter rolls back to the stored state before it, updates, and
  replays the stored IMU steps (out-of-sequence measurement by reprocessing).
- ``"bayesian"`` / ``"confidence"``: rate alignment by eq. 17 (``StreamingAligner``); a Kinect
  sample is fused when the IMU sample that brackets it arrives (a wait of up to one IMU period).

``kinect_only`` (joint held, or interpolated offline) and ``imu_only`` give the single-sensor
baselines on the same time grid.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from filterpy.common import Saver

from limbtrack.estimators import BayesianFusion, ConfidenceFusion, GatedKalman, KalmanBaseline
from limbtrack.preprocessing.rate_alignment import StreamingAligner
from limbtrack.preprocessing.zupt import zupt_integrate
from limbtrack.sensors.model import NOT_TRACKED, JointStream, Trajectory

ESTIMATOR_NAMES = ("bayesian", "confidence", "kalman", "gated-kalman")


@dataclass(frozen=True, eq=False)
class FusionInputs:
    """Both streams, camera frame.

    t_imu : (N,) s. lin_acc : (N, 3) m/s². rest : (N,) bool zero-velocity flags.
    imu_pos : (N, 3) m, IMU-only position track (anchored at the first Kinect fix).
    t_kinect : (M,) s, arrival times. kinect_pos : (M, 3) m, NaN where not tracked.
    kinect_state : (M,) 0/1/2. kinect_latency : s, capture-to-arrival delay (0 if unknown).
    imu_ok : (N,) bool, False where an IMU fault detector distrusts the sample (None: all trusted);
        passed to estimators whose class sets ``accepts_imu_faults``.
    """

    t_imu: np.ndarray
    lin_acc: np.ndarray
    rest: np.ndarray
    imu_pos: np.ndarray
    t_kinect: np.ndarray
    kinect_pos: np.ndarray
    kinect_state: np.ndarray
    kinect_latency: float = 0.0
    imu_ok: np.ndarray | None = None


@dataclass
class FusionRun:
    """The result of ``run_fusion``.

    trajectory : fused positions at the IMU times from the first Kinect fix on (with ``cov``).
    estimator : the estimator object after the run (``decisions_`` where it records them).
    kinect_t : (M',) s, arrival times of the Kinect samples processed.
    wait : (M',) s, stream time each waited for its fused output (eq. 17 needs the next IMU sample).
    compute : (M',) s, wall-clock time to process it.
    kinect_output : (M', 3) m, the fused position output for each Kinect sample.
    saver : the ``filterpy.common.Saver`` of the run, when asked for.
    decision_t : (D,) s, the stream time of each record in ``estimator.decisions_`` (the IMU or
        Kinect sample that led to it), for plotting decisions against time.
    """

    trajectory: Trajectory
    estimator: Any
    kinect_t: np.ndarray
    wait: np.ndarray
    compute: np.ndarray
    kinect_output: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    saver: Saver | None = None
    decision_t: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def latency(self) -> np.ndarray:
        """(M',) s, arrival-to-output latency of each Kinect sample: wait + compute."""
        return self.wait + self.compute


def _valid_fixes(state: np.ndarray, pos: np.ndarray) -> np.ndarray:
    return (state != NOT_TRACKED) & np.all(np.isfinite(pos), axis=1)


def camera_frame_inputs(earth: Any, joints: JointStream, joint: str = "WristRight",
                        rotation: np.ndarray | None = None, kinect_latency: float = 0.0,
                        imu_pos: np.ndarray | None = None) -> FusionInputs:
    """Fusion inputs from an earth-frame IMU and a joint stream.

    Parameters
    ----------
    earth : object with ``t`` (N,) s, ``lin_acc`` (N, 3) m/s² (earth frame), ``rest`` (N,) bool.
    joints : ``JointStream`` in the camera frame.
    joint : the joint the IMU is worn at.
    rotation : (3, 3) rotation from the IMU's earth frame to the camera frame (identity if None).
    kinect_latency : s, capture-to-arrival delay of the joint stream.
    imu_pos : (N, 3) m, earth-frame IMU-only track; by default ZUPT integration
        (``preprocessing.zupt.zupt_integrate``) of ``lin_acc``, or plain double integration
        when the IMU never rests.

    Raises ``ValueError`` when the joint is never tracked, when the streams do not overlap in
    time, or on malformed arrays.
    """
    R = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    if R.shape != (3, 3) or not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise ValueError("rotation: expected a proper 3x3 rotation matrix (orthonormal, det +1)")
    t_imu = np.array(earth.t, dtype=float)
    lin_acc = np.array(earth.lin_acc, dtype=float)
    rest = np.array(earth.rest, dtype=bool)
    if t_imu.ndim != 1 or t_imu.size < 2:
        raise ValueError(f"IMU: need at least 2 samples, got {t_imu.size}; the IMU never reported")
    if lin_acc.shape != (t_imu.size, 3) or rest.shape != t_imu.shape:
        raise ValueError(f"IMU: lin_acc must be ({t_imu.size}, 3) and rest ({t_imu.size},), got {lin_acc.shape}, {rest.shape}")
    if not np.all(np.isfinite(lin_acc)):
        raise ValueError("IMU: lin_acc holds NaN or inf; drop or interpolate those samples")
    if np.any(np.diff(t_imu) <= 0):
        raise ValueError("IMU: time does not increase strictly; sort the samples and drop duplicates")
    j = joints.index(joint)
    kin_pos = np.array(joints.positions[:, j, :], dtype=float)
    state = np.array(joints.state[:, j], dtype=np.int8)
    fixes = _valid_fixes(state, kin_pos)
    if not fixes.any():
        raise ValueError(f"joints: the Kinect never tracks {joint!r} (every frame is state 0); nothing anchors the position")
    kin_pos[~fixes] = np.nan
    t_kin = np.array(joints.t, dtype=float)
    if t_kin[fixes][-1] < t_imu[0] or t_kin[fixes][0] > t_imu[-1]:
        raise ValueError(
            f"streams do not overlap in time: IMU {t_imu[0]:.3f}-{t_imu[-1]:.3f} s, Kinect fixes "
            f"{t_kin[fixes][0]:.3f}-{t_kin[fixes][-1]:.3f} s; the clocks must be shared (or offset first)"
        )
    if imu_pos is None:
        if rest.any():
            _, imu_pos = zupt_integrate(t_imu, lin_acc, rest)
        else:
            vel = np.concatenate([[np.zeros(3)], np.cumsum((lin_acc[1:] + lin_acc[:-1]) / 2 * np.diff(t_imu)[:, None], axis=0)])
            imu_pos = np.concatenate([[np.zeros(3)], np.cumsum((vel[1:] + vel[:-1]) / 2 * np.diff(t_imu)[:, None], axis=0)])
    imu_pos = np.asarray(imu_pos, dtype=float) @ R.T
    first = int(np.flatnonzero(fixes)[0])
    k0 = min(int(np.searchsorted(t_imu, t_kin[first] - kinect_latency)), t_imu.size - 1)
    imu_pos = imu_pos - imu_pos[k0] + kin_pos[first]
    return FusionInputs(t_imu=t_imu, lin_acc=lin_acc @ R.T, rest=rest, imu_pos=imu_pos, t_kinect=t_kin,
                        kinect_pos=kin_pos, kinect_state=state, kinect_latency=float(kinect_latency))


def make_estimator(name: str, inputs: FusionInputs, **params: Any) -> Any:
    """The estimator ``name`` initialised at the first Kinect fix, with ``params`` for its constructor."""
    fixes = _valid_fixes(inputs.kinect_state, inputs.kinect_pos)
    x0 = inputs.kinect_pos[np.flatnonzero(fixes)[0]]
    dt = float(np.median(np.diff(inputs.t_imu)))
    if name == "kalman":
        return KalmanBaseline(**{"dt": dt, "x0": x0, **params})
    if name == "gated-kalman":
        return GatedKalman(**{"dt": dt, "x0": x0, **params})
    if name == "bayesian":
        return BayesianFusion(**{"n_sensors": 2, "x0": x0, **params})
    if name == "confidence":
        return ConfidenceFusion(**{"n_sensors": 2, "x0": x0, **params})
    raise ValueError(f"estimator: expected one of {', '.join(ESTIMATOR_NAMES)}, got {name!r}")


def _events(inputs: FusionInputs, t_start: float):
    """(time, kind, index) merged in time order; kind 0 IMU, 1 Kinect (IMU first at equal times)."""
    ki = np.flatnonzero(inputs.t_kinect >= t_start)
    ii = np.flatnonzero(inputs.t_imu >= t_start)
    t = np.concatenate([inputs.t_imu[ii], inputs.t_kinect[ki]])
    kind = np.concatenate([np.zeros(ii.size, int), np.ones(ki.size, int)])
    idx = np.concatenate([ii, ki])
    order = np.lexsort((kind, t))
    return t[order], kind[order], idx[order]


def run_fusion(name: str, inputs: FusionInputs, saver: bool = False, **params: Any) -> FusionRun:
    """Run estimator ``name`` (one of ``ESTIMATOR_NAMES``) over ``inputs``; see the module docstring.

    ``saver=True`` records the estimator with ``filterpy.common.Saver`` after every IMU sample
    (``FusionRun.saver``); ``params`` go to the estimator's constructor.
    """
    if name not in ESTIMATOR_NAMES:
        raise ValueError(f"estimator: expected one of {', '.join(ESTIMATOR_NAMES)}, got {name!r}")
    est = make_estimator(name, inputs, **params)
    rec = Saver(est) if saver else None
    run = _run_kalman(est, inputs, rec) if name in ("kalman", "gated-kalman") else _run_aligned(est, inputs, rec)
    run.saver = rec
    return run


def _first_fix_time(inputs: FusionInputs) -> tuple[int, float]:
    j = int(np.flatnonzero(_valid_fixes(inputs.kinect_state, inputs.kinect_pos))[0])
    return j, float(inputs.t_kinect[j])


class _KalmanStream:
    """Event handling of a Kalman estimator, with rollback for delayed Kinect samples."""

    def __init__(self, kf: KalmanBaseline, inputs: FusionInputs, t0: float) -> None:
        self.kf, self.inputs = kf, inputs
        self.gated = isinstance(kf, GatedKalman)
        self.t = t0  # time of the filter's state
        self.u_last = np.zeros(3)
        keep = int(np.ceil(inputs.kinect_latency / max(kf.dt, 1e-6))) + 4
        self.history: deque[tuple[float, np.ndarray, np.ndarray, np.ndarray, bool]] = deque(maxlen=keep)

    def _advance(self, t: float, u: np.ndarray) -> None:
        dt = t - self.t
        if dt > 0:
            self.kf.predict(u=u, dt=dt)
            self.t = t

    def imu(self, k: int) -> None:
        a = self.inputs.lin_acc[k]
        u = 0.5 * (self.u_last + a) if k > 0 else a
        self._advance(self.inputs.t_imu[k], u)
        rest = bool(self.inputs.rest[k])
        if rest and self.gated:
            self.kf.update_zero_velocity()
        self.u_last = a
        self.history.append((self.t, u, self.kf.x.copy(), self.kf.P.copy(), rest))

    def kinect(self, j: int) -> None:
        z, st = self.inputs.kinect_pos[j], int(self.inputs.kinect_state[j])
        valid = st != NOT_TRACKED and np.all(np.isfinite(z))
        t_capture = self.inputs.t_kinect[j] - self.inputs.kinect_latency
        replay: list[tuple[float, np.ndarray, bool]] = []
        if self.inputs.kinect_latency > 0 and self.history and t_capture < self.t:
            # roll back to the last stored state at or before the capture time, keep the rest to replay
            entries = list(self.history)
            base = max((i for i, e in enumerate(entries) if e[0] <= t_capture), default=None)
            if base is not None:
                tb, _, xb, Pb, _ = entries[base]
                self.kf.x, self.kf.P, self.t = xb.copy(), Pb.copy(), tb
                replay = [(e[0], e[1], e[4]) for e in entries[base + 1:]]
                self._advance(t_capture, replay[0][1] if replay else self.u_last)
        else:
            self._advance(max(t_capture, self.t), self.u_last)
        if valid:
            if self.gated:
                self.kf.update(z, state=st)
            else:
                self.kf.update(z)
        if replay:
            kept = list(self.history)[: len(self.history) - len(replay)]
            self.history.clear()
            self.history.extend(kept)
            for t_step, u, rest in replay:
                self._advance(t_step, u)
                if rest and self.gated:
                    self.kf.update_zero_velocity(record=False)
                self.history.append((self.t, u, self.kf.x.copy(), self.kf.P.copy(), rest))


def _run_kalman(kf: KalmanBaseline, inputs: FusionInputs, saver: Saver | None) -> FusionRun:
    j0, t0 = _first_fix_time(inputs)
    stream = _KalmanStream(kf, inputs, t0 - inputs.kinect_latency)
    out_t, out_x, out_P = [], [], []
    k_t, k_wait, k_comp, k_out = [], [], [], []
    log = getattr(kf, "decisions_", None)
    dec_t: list[float] = []
    times, kinds, idx = _events(inputs, t0)
    for t, kind, i in zip(times, kinds, idx):
        if kind == 0:
            stream.imu(i)
            if saver is not None:
                saver.save()
            out_t.append(t)
            out_x.append(kf.position)
            out_P.append(kf.position_cov)
        else:
            start = time.perf_counter()
            stream.kinect(i)
            pos = kf.position
            k_comp.append(time.perf_counter() - start)
            k_t.append(t)
            k_wait.append(0.0)
            k_out.append(pos)
        if log is not None:
            dec_t.extend([t] * (log.count - len(dec_t)))
    traj = Trajectory(t=np.array(out_t), pos=np.array(out_x), cov=np.array(out_P), name=type(kf).__name__)
    return FusionRun(traj, kf, np.array(k_t), np.array(k_wait), np.array(k_comp), np.array(k_out).reshape(-1, 3),
                     decision_t=np.array(dec_t))


def _run_aligned(est: BayesianFusion, inputs: FusionInputs, saver: Saver | None) -> FusionRun:
    """Paper-style fusion: eq. 17 alignment, then one predict + update per Kinect sample."""
    j0, t0 = _first_fix_time(inputs)
    aligner = StreamingAligner()
    t_last = t0
    out_t, out_x, out_P = [], [], []
    k_t, k_wait, k_comp, k_out = [], [], [], []
    log = getattr(est, "decisions_", None)
    dec_t: list[float] = []
    times, kinds, idx = _events(inputs, t0)
    for t, kind, i in zip(times, kinds, idx):
        start = time.perf_counter()
        if kind == 0:
            released = aligner.push_fast(t, inputs.imu_pos[i])
        else:
            released = aligner.push_slow(t, i)
        for s in released:
            j = s.payload
            kin = inputs.kinect_pos[j] if inputs.kinect_state[j] != NOT_TRACKED else np.full(3, np.nan)
            if s.t > t_last:
                est.predict(dt=s.t - t_last)
                t_last = s.t
            est.update(np.concatenate([s.fast, kin]))
            k_comp.append(time.perf_counter() - start)
            k_t.append(s.t)
            k_wait.append(s.wait)
            k_out.append(est.x[:, 0].copy())
            if log is not None:
                dec_t.extend([s.t] * (log.count - len(dec_t)))
        if kind == 0:
            if saver is not None:
                saver.save()
            out_t.append(t)
            out_x.append(est.x[:, 0].copy())
            out_P.append(est.P.copy())
    traj = Trajectory(t=np.array(out_t), pos=np.array(out_x), cov=np.array(out_P), name=type(est).__name__)
    return FusionRun(traj, est, np.array(k_t), np.array(k_wait), np.array(k_comp), np.array(k_out).reshape(-1, 3),
                     decision_t=np.array(dec_t))


def kinect_only(inputs: FusionInputs, method: str = "hold", t: np.ndarray | None = None) -> Trajectory:
    """Kinect-alone baseline on the time grid ``t`` (default the IMU times after the first fix).

    ``method="hold"``: the last tracked position (causal). ``"interpolate"``: linear
    interpolation between tracked positions (offline; held before the first, after the last).
    Positions are used at their arrival times (no latency compensation, as a consumer sees them).
    """
    fixes = _valid_fixes(inputs.kinect_state, inputs.kinect_pos)
    tk, pk = inputs.t_kinect[fixes], inputs.kinect_pos[fixes]
    if t is None:
        t = inputs.t_imu[inputs.t_imu >= tk[0]]
    if method == "hold":
        k = np.clip(np.searchsorted(tk, t, side="right") - 1, 0, tk.size - 1)
        pos = pk[k]
    elif method == "interpolate":
        pos = np.stack([np.interp(t, tk, pk[:, a]) for a in range(3)], axis=1)
    else:
        raise ValueError(f"method: expected 'hold' or 'interpolate', got {method!r}")
    return Trajectory(t=t, pos=pos, name=f"kinect-{method}")


def imu_only(inputs: FusionInputs, t: np.ndarray | None = None) -> Trajectory:
    """IMU-alone baseline: the IMU-only track on the time grid ``t`` (default IMU times after the first fix)."""
    _, t0 = _first_fix_time(inputs)
    keep = inputs.t_imu >= t0 if t is None else slice(None)
    if t is None:
        return Trajectory(t=inputs.t_imu[keep], pos=inputs.imu_pos[keep], name="imu-only")
    pos = np.stack([np.interp(t, inputs.t_imu, inputs.imu_pos[:, a]) for a in range(3)], axis=1)
    return Trajectory(t=t, pos=pos, name="imu-only")





def run_offline(name: str, inputs: FusionInputs, smooth: bool = True, **params: Any) -> tuple[Trajectory, Any]:
    """Offline Kalman run on the IMU time grid with ``batch_filter``, then RTS smoothing.

    Each tracked Kinect sample is applied at the first IMU step at or after its capture time
    (``t - kinect_latency``). ``name`` is ``"kalman"`` or ``"gated-kalman"``. Returns the
    smoothed (or, with ``smooth=False``, filtered) trajectory and the estimator.
    """
    if name not in ("kalman", "gated-kalman"):
        raise ValueError(f"run_offline: RTS smoothing is for 'kalman' and 'gated-kalman', got {name!r}")
    kf = make_estimator(name, inputs, **params)
    _, t0 = _first_fix_time(inputs)
    k0 = int(np.searchsorted(inputs.t_imu, t0 - inputs.kinect_latency))
    t = inputs.t_imu[k0:]
    n = t.size
    zs: list[np.ndarray | None] = [None] * n
    states = np.full(n, 2, dtype=int)
    fixes = np.flatnonzero(_valid_fixes(inputs.kinect_state, inputs.kinect_pos))
    for j in fixes:
        k = int(np.searchsorted(t, inputs.t_kinect[j] - inputs.kinect_latency))
        if k < n:
            zs[k], states[k] = inputs.kinect_pos[j], int(inputs.kinect_state[j])
    a = inputs.lin_acc[k0:]
    us = 0.5 * (a + np.concatenate([a[:1], a[:-1]]))
    dts = np.diff(np.concatenate([[t[0] - kf.dt], t]))
    if name == "gated-kalman":
        means, covs, _, _ = kf.batch_filter(zs, us=us, dts=dts, states=states, rests=inputs.rest[k0:])
    else:
        means, covs, _, _ = kf.batch_filter(zs, us=us, dts=dts)
    if smooth:
        means, covs, _, _ = kf.rts_smoother(means, covs)
    pos_idx = kf.pos_index
    traj = Trajectory(t=t, pos=means[:, pos_idx, 0], cov=covs[:, pos_idx][:, :, pos_idx],
                      name=f"{name}{'-rts' if smooth else ''}")
    return traj, kf


@dataclass(frozen=True, eq=False)
class SimulatedCase:
    """A simulated scenario ready for fusion, with its truth.

    inputs : ``FusionInputs`` (camera frame). occlusions : intervals (s) where the Kinect loses the
    wrist (the scenario's own, or the ones injected). orientation : how the IMU was rotated
    into the earth frame (``"oracle"`` true orientation, ``"adapter"`` the AHRS adapter).
    truth_t, truth_pos : (T,), (T, 3) true wrist positions in the camera frame (1 kHz).
    """

    inputs: FusionInputs
    occlusions: tuple[tuple[float, float], ...]
    orientation: str
    truth_t: np.ndarray
    truth_pos: np.ndarray

    def truth_at(self, t: np.ndarray) -> np.ndarray:
        """(K, 3) m true camera-frame positions at ``t`` (K,) s (linear interpolation of the 1 kHz truth)."""
        return np.stack([np.interp(t, self.truth_t, self.truth_pos[:, a]) for a in range(3)], axis=1)


def simulated_case(name: str, seed: int, orientation: str = "oracle",
                   occlusions: tuple[tuple[float, float], ...] | None = None,
                   imu_preset: str = "bmi160", kinect_preset: str = "v2") -> SimulatedCase:
    """Scenario ``name`` with seed ``seed``, both sensors simulated, turned into fusion inputs.

    orientation : ``"oracle"`` rotates the accelerometer with the simulator's true orientation
        (``ImuTruth.quat``), isolating the fusion from orientation errors; ``"adapter"`` uses
        ``sensors.orientation.earth_frame_imu``, with its earth frame's heading (arbitrary
        without a magnetometer) aligned to the true earth frame at the first sample, which an
        IMU-camera calibration would provide.
    occlusions : Kinect occlusion intervals; default the scenario's own.
    Rests come from the zero-velocity detector either way (never from the truth).
    """
    from limbtrack.preprocessing.rotations import rotate, to_rotation
    from limbtrack.sensors.imu_sim import simulate_imu
    from limbtrack.sensors.kinect_sim import default_camera_pose, simulate_kinect
    from limbtrack.sensors.orientation import earth_frame_imu
    from limbtrack.sensors.validation import STANDARD_GRAVITY

    from .scenarios import make_scenario

    if orientation not in ("oracle", "adapter"):
        raise ValueError(f"orientation: expected 'oracle' or 'adapter', got {orientation!r}")
    scenario = make_scenario(name, seed)
    occ = tuple(scenario.occlusions if occlusions is None else occlusions)
    imu, imu_truth = simulate_imu(scenario.motion, imu_preset, seed=seed)
    joints, kinect_truth = simulate_kinect(scenario.motion, kinect_preset, occ, seed=seed)
    pose = default_camera_pose()
    earth = earth_frame_imu(imu)
    if orientation == "oracle":
        lin_acc = rotate(np.array(imu_truth.quat), np.array(imu.acc)) - np.array([0.0, 0.0, STANDARD_GRAVITY])
        align = np.eye(3)
    else:
        lin_acc = np.array(earth.lin_acc)
        align = (to_rotation(np.array(imu_truth.quat[0])) * to_rotation(np.array(earth.quat[0])).inv()).as_matrix()
        lin_acc = lin_acc @ align.T
    stream = _EarthStream(t=np.array(imu.t), lin_acc=lin_acc, rest=np.array(earth.rest))
    inputs = camera_frame_inputs(stream, joints, "WristRight", rotation=np.array(pose.rotation),
                                 kinect_latency=float(kinect_truth.latency))
    truth_pos = np.array(pose.to_camera(np.array(scenario.motion.pos)))
    return SimulatedCase(inputs, occ, orientation, np.array(scenario.motion.t), truth_pos)


@dataclass(frozen=True)
class _EarthStream:
    t: np.ndarray
    lin_acc: np.ndarray
    rest: np.ndarray


__all__ = ["ESTIMATOR_NAMES", "FusionInputs", "FusionRun", "SimulatedCase", "camera_frame_inputs", "make_estimator",
           "run_fusion", "run_offline", "kinect_only", "imu_only", "simulated_case"]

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

from limbtrack.preprocessing.imu_faults import imu_fault_flags
from limbtrack.preprocessing.zero_velocity import estimate_rest_reference
from limbtrack.preprocessing.zupt import zupt_integrate
from limbtrack.sensors.calibration_file import Calibration
from limbtrack.sensors.model import NOT_TRACKED, JointStream, Trajectory
from limbtrack.tracking import ESTIMATORS, FusedSample, LiveTracker
from limbtrack.tracking.live_tracker import GivenImuFlags

ESTIMATOR_NAMES = ESTIMATORS.names
"""The fusion estimators (``tracking.ESTIMATORS``), the paper's and the Kalman family."""


@dataclass(frozen=True, eq=False)
class FusionInputs:
    """Both streams, camera frame.

    t_imu : (N,) s. lin_acc : (N, 3) m/s². rest : (N,) bool zero-velocity flags.
    imu_pos : (N, 3) m, IMU-only position track (anchored at the first Kinect fix).
    t_kinect : (M,) s, arrival times. kinect_pos : (M, 3) m, NaN where not tracked.
    kinect_state : (M,) 0/1/2. kinect_latency : s, capture-to-arrival delay (0 if unknown).
    imu_ok : (N,) bool, False where an IMU fault detector distrusts the sample (None: all trusted);
        passed to estimators whose class sets ``accepts_imu_faults``.
    imu_acc, imu_gyr : (N, 3) m/s², rad/s, the raw body-frame readings at ``t_imu`` (None: not
        kept); with them the replay detects rests causally (``replay``).
    earth_to_camera : (3, 3) ``R_cam←earth``; with the raw readings the replay runs the pipeline's
        own causal orientation and rotates with it (``lin_acc``, ``rest`` and ``imu_pos`` are then
        the offline adapter's, for the offline methods only).
    gyro_bias : (3,) rad/s, the rest detector's gyro bias (a calibration constant). fs : Hz, nominal IMU rate.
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
    imu_acc: np.ndarray | None = None
    imu_gyr: np.ndarray | None = None
    earth_to_camera: np.ndarray | None = None
    gyro_bias: np.ndarray | None = None
    fs: float | None = None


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
    tracker : the ``tracking.LiveTracker`` of the replay (its ``stats``: counts, latencies).
    on_kinect : (K,) bool per ``trajectory`` row, True for the outputs Kinect frames released at
        their arrival between the IMU-rate outputs (``LiveTracker(kinect_outputs=True)``, the default).
    """

    trajectory: Trajectory
    estimator: Any
    kinect_t: np.ndarray
    wait: np.ndarray
    compute: np.ndarray
    kinect_output: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    saver: Saver | None = None
    decision_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    tracker: Any = None
    on_kinect: np.ndarray | None = None

    @property
    def imu_rate_trajectory(self) -> Trajectory:
        """The rows of ``trajectory`` at the IMU steps (and those of Kinect frames fused while the
        IMU was silent), without the outputs Kinect frames released at their arrival: the same time
        grid whether ``kinect_outputs`` is on or off, and the same values (``tests/test_tracking.py``).
        The harness scores these, so that no estimator is scored on extra rows just after its
        Kinect updates."""
        if self.on_kinect is None or not self.on_kinect.any():
            return self.trajectory
        keep = ~self.on_kinect
        tr = self.trajectory
        return Trajectory(t=tr.t[keep], pos=tr.pos[keep], cov=None if tr.cov is None else tr.cov[keep],
                          sigma=None if tr.sigma is None else tr.sigma[keep],
                          source=None if tr.source is None else tr.source[keep], name=tr.name)

    @property
    def latency(self) -> np.ndarray:
        """(M',) s, arrival-to-output latency of each Kinect sample: wait + compute."""
        return self.wait + self.compute


def _valid_fixes(state: np.ndarray, pos: np.ndarray) -> np.ndarray:
    return (state != NOT_TRACKED) & np.all(np.isfinite(pos), axis=1)


def _joint_fixes(joints: JointStream, joint: str, t_imu: np.ndarray,
                 overlap_fix: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The joint's stream: times (M,) s, positions (M, 3) m (NaN where not tracked, a new array),
    states (M,) and the valid-fix mask (M,). Raises ``ValueError`` when the joint is never tracked
    or its fixes do not overlap the IMU times ``t_imu``; ``overlap_fix`` ends that message."""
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
            f"{t_kin[fixes][0]:.3f}-{t_kin[fixes][-1]:.3f} s; {overlap_fix}"
        )
    return t_kin, kin_pos, state, fixes


def camera_frame_inputs(earth: Any, joints: JointStream, joint: str = "WristRight",
                        rotation: np.ndarray | None = None, kinect_latency: float = 0.0,
                        imu_pos: np.ndarray | None = None, recording: Any = None,
                        causal_orientation: bool = False, gyro_bias: np.ndarray | None = None) -> FusionInputs:
    """Fusion inputs from an earth-frame IMU and a joint stream.

    Parameters
    ----------
    earth : object with ``t`` (N,) s, ``lin_acc`` (N, 3) m/s² (earth frame), ``rest`` (N,) bool.
    joints : ``JointStream`` in the camera frame.
    joint : the joint the IMU is worn at.
    rotation : (3, 3) rotation from the IMU's earth frame to the camera frame (identity if None).
    kinect_latency : s, capture-to-arrival delay of the joint stream.
    imu_pos : (N, 3) m, earth-frame IMU-only track; by default the offline ZUPT integration
        (``preprocessing.zupt.zupt_integrate``, which looks ahead to the next rest) of ``lin_acc``,
        or plain double integration when the IMU never rests. The replay (``replay``) uses its
        own causal ZUPT track unless told to take this one (offline variants).
    recording : the raw ``ImuRecording`` behind ``earth`` (same samples): kept as ``imu_acc``,
        ``imu_gyr`` and ``fs`` so the replay detects rests causally.
    causal_orientation : with ``recording``, the replay runs the pipeline's own causal AHRS on
        the raw readings and ``rotation`` (``earth_to_camera``); otherwise it takes ``lin_acc``.
    gyro_bias : (3,) rad/s, the rest detector's gyro bias; default, with ``recording``, that of its
        quietest windows (``estimate_rest_reference``: a calibration constant measured offline).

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
    t_kin, kin_pos, state, fixes = _joint_fixes(joints, joint, t_imu, "the clocks must be shared (or offset first)")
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
    raw: dict[str, Any] = {}
    if recording is not None:
        acc, gyr = np.array(recording.acc, dtype=float), np.array(recording.gyr, dtype=float)
        if acc.shape != lin_acc.shape or gyr.shape != lin_acc.shape:
            raise ValueError(f"recording: expected the {t_imu.size} samples of the earth-frame IMU, got {acc.shape[0]}")
        if gyro_bias is None:
            gyro_bias = estimate_rest_reference(acc, gyr, float(recording.fs))[1]
        raw = dict(imu_acc=acc, imu_gyr=gyr, fs=float(recording.fs), earth_to_camera=R if causal_orientation else None)
    elif causal_orientation:
        raise ValueError("causal_orientation: needs the raw recording (recording=...)")
    return FusionInputs(t_imu=t_imu, lin_acc=lin_acc @ R.T, rest=rest, imu_pos=imu_pos, t_kinect=t_kin,
                        kinect_pos=kin_pos, kinect_state=state, kinect_latency=float(kinect_latency),
                        gyro_bias=None if gyro_bias is None else np.array(gyro_bias, dtype=float), **raw)


def recording_inputs(imu: Any, joints: JointStream, calibration: Calibration, joint: str = "WristRight",
                     kinect_latency: float = 0.0) -> FusionInputs:
    """Fusion inputs for the live pipeline's causal path from raw recordings and a calibration.

    imu : ``ImuRecording`` (body frame, its own clock); joints : ``JointStream`` (camera frame,
    Kinect clock). The IMU times are put on the Kinect clock with ``calibration.offset``; the raw
    readings, ``calibration.rotation`` (``earth_to_camera``), ``gyro_bias`` and the IMU's rate are
    what ``replay`` feeds ``LiveTracker.push_imu``. ``lin_acc``, ``rest`` and ``imu_pos`` (the
    offline adapter's fields) are not computed here: they are zero, and only offline methods read
    them (use ``camera_frame_inputs`` for those).
    """
    t_imu = np.array(imu.t, dtype=float) + calibration.offset
    n = t_imu.size
    if n < 2:
        raise ValueError(f"IMU: need at least 2 samples, got {n}; the IMU never reported")
    t_kin, kin_pos, state, fixes = _joint_fixes(
        joints, joint, t_imu, f"offset {calibration.offset:+.3f} s applied: the calibration's offset does not fit these recordings")
    zeros = np.zeros((n, 3))
    return FusionInputs(t_imu=t_imu, lin_acc=zeros, rest=np.zeros(n, dtype=bool), imu_pos=zeros, t_kinect=t_kin,
                        kinect_pos=kin_pos, kinect_state=state, kinect_latency=float(kinect_latency),
                        imu_acc=np.array(imu.acc, dtype=float), imu_gyr=np.array(imu.gyr, dtype=float),
                        earth_to_camera=np.array(calibration.rotation), gyro_bias=np.array(calibration.gyro_bias),
                        fs=float(imu.fs))


def imu_rate(inputs: FusionInputs) -> float:
    """Hz, the IMU's nominal rate: ``inputs.fs``, else 1 / the median sample interval."""
    if inputs.fs is not None:
        return float(inputs.fs)
    return float(1.0 / np.median(np.diff(inputs.t_imu)))


def make_estimator(name: str, inputs: FusionInputs, **params: Any) -> Any:
    """The estimator ``name`` (``tracking.ESTIMATORS``) initialised at the first Kinect fix, with
    ``dt = 1 / imu_rate(inputs)`` and ``params`` for its constructor: the object ``LiveTracker``
    would build at that fix."""
    kind = ESTIMATORS.kind(name)
    fixes = _valid_fixes(inputs.kinect_state, inputs.kinect_pos)
    x0 = inputs.kinect_pos[np.flatnonzero(fixes)[0]]
    return kind.make(1.0 / imu_rate(inputs), np.array(x0, dtype=float), **params)


def replay_calibration(inputs: FusionInputs) -> Calibration:
    """The calibration a replay of ``inputs`` runs with: ``inputs.earth_to_camera`` for the causal
    orientation path (raw readings), identity otherwise (``lin_acc`` already in the camera frame);
    the streams already share the Kinect's clock (offset 0); the detector's gyro bias ``inputs.gyro_bias``."""
    rotation = inputs.earth_to_camera if (inputs.earth_to_camera is not None and inputs.imu_acc is not None) else None
    return Calibration.given(rotation=rotation, gyro_bias=inputs.gyro_bias, fs=imu_rate(inputs))


def stream_replay(estimator: str | Any, inputs: FusionInputs, sink: Any, saver: Saver | None = None,
                  imu_track: str = "causal", before_push: Any = None, tracker_params: dict | None = None,
                  observe: Any = None, record: bool = False, **params: Any) -> LiveTracker:
    """Replay ``inputs`` through the live pipeline (``tracking.LiveTracker``): the one replay driver.

    Samples are pushed merged in time order (IMU first at equal times), then ``flush()``; the
    samples each push releases go to ``sink`` and are not kept here (``replay`` keeps them). What
    enters the pipeline's IMU stage depends on what ``inputs`` carries:

    - ``imu_acc``/``imu_gyr`` (raw body-frame readings) with ``earth_to_camera``: ``push_imu``,
      the pipeline's own causal AHRS, rests and ZUPT track (real recordings, ``limbtrack fuse``);
    - raw readings without ``earth_to_camera``: ``push_imu_linear`` with the camera-frame
      ``lin_acc`` as given (orientation known: simulated oracle-orientation cases), the raw
      readings driving the causal rest detector;
    - neither: ``push_imu_linear`` with the given ``rest`` flags (hand-built inputs).

    ``inputs.imu_ok`` (when given) replaces the pipeline's own IMU fault detector, sample by sample.

    estimator : a ``tracking.ESTIMATORS`` name (built at the first fix by ``make_estimator``) or
        an estimator object already built. sink : called with the ``FusedSample``s each push
        released. saver : a ``filterpy.common.Saver`` saved after every output. imu_track :
        ``"causal"`` (the pipeline's ZUPT track) or ``"given"`` (``inputs.imu_pos``, e.g. the paper's
        offline drift-corrected track: offline).
    before_push : called with each sample's time (s) before it is pushed (``limbtrack live`` paces
        the replay with it).
    tracker_params : more ``LiveTracker`` settings (reorder window, timeouts...). observe : called
        with the ``LiveTracker`` once it exists (e.g. to print its status while it runs).
    record : the tracker's ``record_kinect``: True keeps every Kinect frame's record and every
        decision's time (``kinect_records``, ``decision_times``); False (``limbtrack live``) keeps
        none and bounds the estimator's decision log as a live tracker does. The outputs are the same.

    Returns the tracker, flushed; ``ValueError`` when the pipeline released nothing.
    """
    if imu_track not in ("causal", "given"):
        raise ValueError(f"imu_track: expected 'causal' or 'given', got {imu_track!r}")
    est = make_estimator(estimator, inputs, **params) if isinstance(estimator, str) else estimator
    settings = dict(tracker_params or {})
    if inputs.imu_ok is not None:  # flags computed beforehand replace the pipeline's own fault detector
        settings.setdefault("fault_detector", GivenImuFlags(inputs.imu_ok))
    tracker = LiveTracker(replay_calibration(inputs), estimator=est, kinect_latency=inputs.kinect_latency,
                          record_kinect=record, anchor_track=imu_track == "causal", on_output=None if saver is None else (lambda _s: saver.save()),
                          **settings)
    if observe is not None:
        observe(tracker)
    raw = inputs.imu_acc is not None
    causal_orientation = raw and inputs.earth_to_camera is not None
    given = imu_track == "given"
    times, kinds, idx = _events(inputs, -np.inf)
    try:
        _push_events(tracker, inputs, times, kinds, idx, raw, causal_orientation, given, before_push, sink)
    except KeyboardInterrupt:  # Ctrl-C (limbtrack live): what was pushed is flushed to the sink, then stop
        released = tracker.flush()
        if released:
            sink(released)
        raise
    released = tracker.flush()
    if released:
        sink(released)
    if tracker.stats.outputs == 0:
        raise ValueError("replay: the pipeline released no fused sample (no IMU sample after the first Kinect fix)")
    return tracker


def replay(estimator: str | Any, inputs: FusionInputs, saver: Saver | None = None, imu_track: str = "causal",
           before_push: Any = None, sink: Any = None, tracker_params: dict | None = None, observe: Any = None,
           **params: Any) -> FusionRun:
    """``stream_replay`` with every output kept and every Kinect frame recorded: the fused trajectory,
    the estimator, the frames' latencies (``FusionRun``). ``sink`` (optional) also gets each push's
    samples; the other arguments are ``stream_replay``'s."""
    out: list[FusedSample] = []

    def keep(released: list[FusedSample]) -> None:
        out.extend(released)
        if sink is not None:
            sink(released)

    tracker = stream_replay(estimator, inputs, keep, saver=saver, imu_track=imu_track, before_push=before_push,
                            tracker_params=tracker_params, observe=observe, record=True, **params)
    est = tracker.estimator
    traj = fused_trajectory(out, name=type(est).__name__)
    rec = tracker.kinect_records
    return FusionRun(traj, est, np.array([r.t for r in rec]), np.array([r.wait for r in rec]),
                     np.array([r.compute for r in rec]), np.array([r.position for r in rec]).reshape(-1, 3),
                     decision_t=np.array(tracker.decision_times), tracker=tracker,
                     on_kinect=np.array([s.on_kinect for s in out], dtype=bool))


def _push_events(tracker, inputs, times, kinds, idx, raw, causal_orientation, given, before_push, sink) -> None:
    """Push every sample of ``inputs`` in event order, each push's released samples to ``sink``
    (``stream_replay``'s loop; the event arrays read as Python numbers once, not as numpy scalars
    per event)."""
    for t, kind, i in zip(times.tolist(), kinds.tolist(), idx.tolist()):
        if before_push is not None:
            before_push(float(t))
        track = inputs.imu_pos[i] if given and kind == 0 else None
        if kind == 1:
            released = tracker.push_kinect(t, inputs.kinect_pos[i], inputs.kinect_state[i])
        elif causal_orientation:
            released = tracker.push_imu(t, inputs.imu_acc[i], inputs.imu_gyr[i], track=track)
        elif raw:
            released = tracker.push_imu_linear(t, inputs.lin_acc[i], inputs.imu_acc[i], inputs.imu_gyr[i], track=track)
        else:
            released = tracker.push_imu_linear(t, inputs.lin_acc[i], rest=bool(inputs.rest[i]), track=track)
        if released:
            sink(released)


def fused_trajectory(samples: list[FusedSample], name: str = "") -> Trajectory:
    """The ``Trajectory`` (t, pos, cov, sigma, source) of a list of ``FusedSample``s."""
    return Trajectory(t=np.array([s.t for s in samples]), pos=np.array([s.position for s in samples]),
                      cov=np.array([s.cov for s in samples]), sigma=np.array([s.sigma for s in samples]),
                      source=np.array([s.source for s in samples], dtype=object), name=name)


def run_fusion(name: str, inputs: FusionInputs, saver: bool = False, **params: Any) -> FusionRun:
    """Run estimator ``name`` (one of ``ESTIMATOR_NAMES``) over ``inputs`` through the live pipeline
    (``replay``) for its accuracy: the outputs at the IMU steps only (``kinect_outputs=False``; the
    same rows and values as ``FusionRun.imu_rate_trajectory`` of a default replay, the time grid the
    harness scores, whatever the Kinect latency); ``saver=True`` records the estimator with
    ``filterpy.common.Saver`` after every output (``FusionRun.saver``); ``params`` go to the
    estimator's constructor."""
    ESTIMATORS.kind(name)
    est = make_estimator(name, inputs, **params)
    rec = Saver(est) if saver else None
    run = replay(est, inputs, saver=rec, tracker_params={"kinect_outputs": False})
    run.saver = rec
    return run


def _events(inputs: FusionInputs, t_start: float):
    """(time, kind, index) merged in time order from ``t_start``; kind 0 IMU, 1 Kinect (IMU first at equal times)."""
    ki = np.flatnonzero(inputs.t_kinect >= t_start)
    ii = np.flatnonzero(inputs.t_imu >= t_start)
    t = np.concatenate([inputs.t_imu[ii], inputs.t_kinect[ki]])
    kind = np.concatenate([np.zeros(ii.size, int), np.ones(ki.size, int)])
    idx = np.concatenate([ii, ki])
    order = np.lexsort((kind, t))
    return t[order], kind[order], idx[order]


def _first_fix_time(inputs: FusionInputs) -> tuple[int, float]:
    j = int(np.flatnonzero(_valid_fixes(inputs.kinect_state, inputs.kinect_pos))[0])
    return j, float(inputs.t_kinect[j])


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
    """IMU-alone baseline: ``inputs.imu_pos`` on the time grid ``t`` (default IMU times after the first
    fix); offline when that track is the default offline ZUPT one (``camera_frame_inputs``)."""
    _, t0 = _first_fix_time(inputs)
    keep = inputs.t_imu >= t0 if t is None else slice(None)
    if t is None:
        return Trajectory(t=inputs.t_imu[keep], pos=inputs.imu_pos[keep], name="imu-only")
    pos = np.stack([np.interp(t, inputs.t_imu, inputs.imu_pos[:, a]) for a in range(3)], axis=1)
    return Trajectory(t=t, pos=pos, name="imu-only")





def pipeline_imu_flags(inputs: FusionInputs) -> np.ndarray | None:
    """(N,) bool, the IMU samples the live pipeline's own fault detector trusts (``inputs.imu_ok``
    when given; else ``preprocessing.imu_faults.imu_fault_flags`` over the raw readings at the IMU's
    nominal rate, the detector ``tracking.LiveTracker`` runs by default, sample by sample); None
    without raw readings (nothing to judge them by)."""
    if inputs.imu_ok is not None:
        return np.asarray(inputs.imu_ok, dtype=bool)
    if inputs.imu_acc is None or inputs.imu_gyr is None:
        return None
    return imu_fault_flags(inputs.t_imu, inputs.imu_acc, inputs.imu_gyr, fs=imu_rate(inputs))


def capture_grid(t: np.ndarray, t_capture: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The IMU time grid ``t`` (n,) s with the Kinect capture times ``t_capture`` (m,) s inside it
    inserted as steps of their own, as the live pipeline applies a frame at its capture time.

    Returns (grid (n',) s, imu (n',) bool: True at the IMU's own steps, frame_step (m,) int: the
    grid step of each frame, -1 outside ``[t[0], t[-1]]``). A capture time equal to an IMU time
    is that step (no insertion); one before ``t[0]`` by less than nothing is outside too.
    """
    t = np.asarray(t, dtype=float)
    tc = np.asarray(t_capture, dtype=float)
    inside = (tc >= t[0]) & (tc <= t[-1])
    on_grid = np.zeros(tc.size, dtype=bool)
    k = np.searchsorted(t, tc).clip(0, t.size - 1)
    on_grid[inside] = t[k[inside]] == tc[inside]
    extra = np.unique(tc[inside & ~on_grid])
    grid = np.concatenate([t, extra])
    imu = np.concatenate([np.ones(t.size, dtype=bool), np.zeros(extra.size, dtype=bool)])
    order = np.argsort(grid, kind="stable")
    grid, imu = grid[order], imu[order]
    frame_step = np.full(tc.size, -1, dtype=int)
    frame_step[inside] = np.searchsorted(grid, tc[inside])
    return grid, imu, frame_step


def run_offline(name: str, inputs: FusionInputs, smooth: bool = True, **params: Any) -> tuple[Trajectory, Any]:
    """Offline Kalman run with ``batch_filter``, then RTS smoothing, on the IMU time grid.

    Each tracked Kinect sample is applied at its capture time (``t - kinect_latency``), a step of
    its own between two IMU steps (``capture_grid``) with the control of the IMU interval it lies
    in, as the causal replay applies it (``tracking.estimator_drivers.KalmanDriver``); the
    trajectory keeps the IMU steps. (Applying a frame at the next IMU step instead would stamp it
    up to one IMU period late: a lag of half a period on average, 5 ms at 95 Hz, 10 mm at 2 m/s.)
    ``name`` is a Kalman-family estimator with ``batch_filter`` and
    ``rts_smoother`` (``"kalman"``, ``"gated-kalman"``, ``"robust"``): those with
    ``update_zero_velocity`` get the Kinect states and the rest flags, those that accept IMU faults
    the flags of the pipeline's fault detector (``pipeline_imu_flags``: ``inputs.imu_ok``, else
    computed from the raw readings), as the causal replay gives them: without them a smoother
    integrates the shocks of a tapped IMU the causal filter leaves out. Returns the smoothed (or, with ``smooth=False``, filtered) trajectory and the estimator.
    """
    kf = make_estimator(name, inputs, **params)
    if not (hasattr(kf, "batch_filter") and hasattr(kf, "rts_smoother") and hasattr(kf, "pos_index")):
        raise ValueError(f"run_offline: RTS smoothing needs a Kalman-family estimator (batch_filter, rts_smoother), got {name!r}")
    _, t0 = _first_fix_time(inputs)
    k0 = int(np.searchsorted(inputs.t_imu, t0 - inputs.kinect_latency))
    t = inputs.t_imu[k0:]
    fixes = np.flatnonzero(_valid_fixes(inputs.kinect_state, inputs.kinect_pos))
    t_capture = np.asarray(inputs.t_kinect, dtype=float)[fixes] - inputs.kinect_latency
    t_capture = np.maximum(t_capture, t[0])  # the first fix's frame lands on the first step
    grid, imu_step, frame_step = capture_grid(t, t_capture)
    n = grid.size
    step_imu = np.cumsum(imu_step) - 1  # each step's IMU sample: its own, or the one before it
    interval = np.minimum(np.where(imu_step, step_imu, step_imu + 1), t.size - 1)  # the IMU interval a step closes
    zs: list[np.ndarray | None] = [None] * n
    states = np.full(n, 2, dtype=int)
    for j, k in zip(fixes, frame_step):
        if k >= 0:
            zs[k], states[k] = inputs.kinect_pos[j], int(inputs.kinect_state[j])
    a = inputs.lin_acc[k0:]
    us = (0.5 * (a + np.concatenate([a[:1], a[:-1]])))[interval]
    dts = np.diff(np.concatenate([[t[0] - kf.dt], grid]))
    extra: dict[str, Any] = {}
    if hasattr(kf, "update_zero_velocity"):
        extra.update(states=states, rests=np.asarray(inputs.rest[k0:], dtype=bool)[step_imu.clip(0)] & imu_step)
    if getattr(type(kf), "accepts_imu_faults", False):
        ok = inputs.imu_ok if inputs.imu_ok is not None else pipeline_imu_flags(inputs)
        if ok is not None:
            extra["imu_ok"] = np.asarray(ok, dtype=bool)[k0:][interval]
    means, covs, _, _ = kf.batch_filter(zs, us=us, dts=dts, **extra)
    if smooth:
        means, covs, _, _ = kf.rts_smoother(means, covs)
    pos_idx = kf.pos_index
    means, covs = means[imu_step], covs[imu_step]
    traj = Trajectory(t=t, pos=means[:, pos_idx, 0], cov=covs[:, pos_idx][:, :, pos_idx],
                      name=f"{name}{'-rts' if smooth else ''}")
    return traj, kf


def simulated_case(name: str, seed: int, orientation: str = "oracle",
                   occlusions: tuple[tuple[float, float], ...] | None = None,
                   imu_preset: str = "bmi160", kinect_preset: str = "v2") -> Any:
    """Scenario ``name`` at ``seed``, both sensors simulated: the harness's one builder of simulated
    cases (``evaluation.harness_scenarios.synthetic_case``, whose ``Case`` it returns: ``inputs``,
    ``occlusions``, ``truth_at``...), with the orientation ``"oracle"`` by default (the true
    orientation rotates the accelerometer, isolating the fusion from orientation errors;
    ``"adapter"`` and ``"causal"`` as there). Rests come from the zero-velocity detector either way."""
    from .harness_scenarios import synthetic_case

    return synthetic_case(name, imu_preset, seed, kinect=kinect_preset, orientation=orientation, occlusions=occlusions)


__all__ = ["ESTIMATOR_NAMES", "FusionInputs", "FusionRun", "camera_frame_inputs", "fused_trajectory", "pipeline_imu_flags",
           "imu_rate", "make_estimator", "recording_inputs", "replay", "replay_calibration", "run_fusion", "run_offline", "kinect_only",
           "stream_replay",
           "imu_only", "simulated_case", "capture_grid"]

"""The harness's scenarios: each builds, for one seed, a ``Case``: the fusion inputs in the camera
frame and one truth to score every estimator against.

Four families (``SCENARIO_GROUPS``; the fourth, **faults**, ``"faults-<fault>"``, is one sensor
fault injected into a simulated reach-and-return: ``evaluation.fault_scenarios``):

- **synthetic** (``"<scenario>-<imu preset>"``, e.g. ``"z-line-occlusion-bmi160"``): a ground-truth
  scenario from ``evaluation.scenarios`` (the paper's experiments and reach-and-return), an IMU
  simulated with a datasheet preset (``sensors.imu_sim``) and a Kinect v2 skeleton stream with the
  scenario's occlusions (``sensors.kinect_sim``). Truth: the 1 kHz motion in the camera frame.
- **semi-real** (``"broad-14"``, ``"broad-16"``, ``"broad-21"``, ``"broad-24"``, ``"broad-27"``): a real BROAD IMU (``sensors.load_broad_trial``,
  a window of ``window_s`` seconds starting 2 s before a movement onset, block-averaged to
  ~95 Hz) with its optical truth; a Kinect v2 stream is simulated from that truth at 30 Hz (noise, an occlusion in
  every ~5 s of movement, spontaneous artefacts) and expressed in the optical frame.
- **real** (``"utd-<trial>"``, e.g. ``"utd-a9_s1_t1"``): a UTD-MHAD wrist trial (real IMU, real
  Kinect v1 skeleton at ~19 fps, no truth). Seeded stretches of the Kinect stream are held out
  (made "not tracked") as artificial occlusions; the held-out Kinect samples are the truth.

The rotation from the IMU's earth frame (z up, heading of its first rest) to the camera frame
(``Case.alignment`` says which was used):

- ``"oracle-orientation"`` (synthetic cases; semi-real cases when no calibration is available):
  the chordal mean over all samples of ``R_true(q_k) R_est(q_k)ᵀ``, from the simulator's true
  orientation or BROAD's optical orientation (``synthetic_case(orientation="causal")`` runs the
  pipeline's own AHRS with it: ``"oracle-orientation, causal AHRS"``);
- ``"true-orientation"`` (``synthetic_case(orientation="oracle")``): no AHRS, the accelerometer
  rotated with the simulator's true orientation;
- ``"calibration"`` (semi-real and real cases): the IMU-to-Kinect calibration
  (``sensors.calibration.calibrate_imu_to_kinect``, Wahba's problem on the two accelerations),
  with its own quality flags appended to the label when it raises any;
  on a real case (UTD-MHAD, no rests) the windowed displacement fit
  (``sensors.calibration.calibrate_by_windows``), which gives the time offset too, always used,
  flagged or not (the flags go into the label; its stated uncertainty is ``robust``'s rotation
  prior). ``kinect_acceleration_rotation`` (the Kabsch rotation between the IMU's earth-frame
  linear acceleration and the Kinect wrist's second difference) stays for benchmarks that need a
  whole-trial reference.

The clocks are taken as shared on the synthetic and semi-real cases (both simulators share one
clock; BROAD has one clock); a UTD-MHAD trial's offset is its calibration's.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from limbtrack.preprocessing.rotations import rotate, to_rotation
from limbtrack.sensors import ImuRecording, JointStream, Motion
from limbtrack.sensors.imu_sim import simulate_imu
from limbtrack.sensors.imu_tracking import integrate_earth_frame
from limbtrack.sensors.kinect_sim import CLEAN, LOST, CameraPose, default_camera_pose, simulate_kinect
from limbtrack.sensors.loaders import BroadTrial, broad_trial_path, load_broad_trial, load_utd_mhad_trial, shipped_utd_mhad_trials
from limbtrack.sensors.loaders.utd_mhad import UTD_MAX_OFFSET, WRIST_ACTIONS, parse_stem
from limbtrack.estimators.robust_profiles import robust_profile
from limbtrack.sensors.calibration import MAX_ROTATION_ERROR_DEG, ImuKinectCalibration, calibrate_imu_to_kinect
from limbtrack.sensors.session_calibration import SessionGravity, apply_session_gravity
from limbtrack.sensors.model import NOT_TRACKED
from limbtrack.sensors.orientation import EarthFrameImu, earth_frame_imu
from limbtrack.sensors.validation import STANDARD_GRAVITY

from .fusion_runner import FusionInputs, camera_frame_inputs
from .offset_refinement import OffsetRefinement, refine_offset, shifted
from .scenarios import SCENARIO_NAMES, make_scenario

JOINT = "WristRight"
"""The joint that carries the IMU in every scenario."""


@dataclass(frozen=True, eq=False)
class Case:
    """One scenario at one seed, ready to run every estimator on.

    Attributes
    ----------
    scenario, seed, group : harness scenario name, seed, and its family (synthetic, semi-real, real).
    inputs : ``FusionInputs`` (camera frame); ``inputs.imu_pos`` is the ZUPT IMU-only track.
    imu_tracks : {"paper": (N, 3) or None, "zupt": (N, 3)} m, IMU-only tracks in the camera frame,
        anchored at the first Kinect fix (None when the method cannot run, e.g. no rest at an end).
    truth_t : (T,) s; truth_pos : (T, 3) m in the camera frame, NaN where unknown.
    dense_truth : True when the truth is sampled densely (synthetic 1 kHz, BROAD optical) and is
        interpolated to the estimate's times; False when it is a few samples (held-out Kinect)
        at which the estimates are interpolated.
    occlusions : (start, end) s intervals of the occlusions (injected or held out).
    artefact : (M,) uint8 per Kinect sample of the wrist, ``sensors.kinect_sim`` labels
        (0 clean, 1 lost, 2 frozen, 3 jump, 4 inferred-noisy); held-out samples are 1.
    alignment : how the IMU earth frame was rotated to the camera frame (see the module docstring).
    description : one line for the summary.
    extras : what a family adds: ``robust_params`` (``RobustFusion`` noise levels), ``calibration``
        (real cases: the ``ImuKinectCalibration`` of the kept samples, its offset and flags),
        ``kinect_truth_t``, ``rests``, ``faults`` (``evaluation.fault_scenarios``).
    """

    scenario: str
    seed: int
    group: str
    inputs: FusionInputs
    imu_tracks: dict[str, np.ndarray | None]
    truth_t: np.ndarray
    truth_pos: np.ndarray
    dense_truth: bool
    occlusions: tuple[tuple[float, float], ...]
    artefact: np.ndarray
    alignment: str
    description: str = ""
    extras: dict = field(default_factory=dict)

    def truth_at(self, t: np.ndarray) -> np.ndarray:
        """(K, 3) m, the dense truth linearly interpolated at ``t`` (K,) s; NaN outside it or in its gaps."""
        t = np.asarray(t, dtype=float)
        valid = np.all(np.isfinite(self.truth_pos), axis=1)
        filled = np.where(valid[:, None], self.truth_pos, 0.0)
        out = np.stack([np.interp(t, self.truth_t, filled[:, a]) for a in range(3)], axis=1)
        near_valid = np.interp(t, self.truth_t, valid.astype(float)) > 1.0 - 1e-9
        inside = (t >= self.truth_t[0]) & (t <= self.truth_t[-1])
        out[~(near_valid & inside)] = np.nan
        return out

    def occluded(self, t: np.ndarray) -> np.ndarray:
        """(K,) bool, which of the times ``t`` fall inside an occlusion interval."""
        t = np.asarray(t, dtype=float)
        mask = np.zeros(t.shape, dtype=bool)
        for a, b in self.occlusions:
            mask |= (t >= a) & (t < b)
        return mask


# --- frame alignment -------------------------------------------------------------------------


def chordal_mean_rotation(matrices: np.ndarray) -> np.ndarray:
    """The rotation (3, 3) nearest (Frobenius) to the mean of ``matrices`` (K, 3, 3)."""
    u, _, vt = np.linalg.svd(np.mean(matrices, axis=0))
    d = np.sign(np.linalg.det(u @ vt))
    return u @ np.diag([1.0, 1.0, d]) @ vt


def orientation_rotation(q_true: np.ndarray, q_est: np.ndarray) -> np.ndarray:
    """(3, 3) rotation from the estimated earth frame to the true reference frame.

    ``q_true``, ``q_est`` : (K, 4) [w, x, y, z] sensor-to-reference and sensor-to-estimated-earth
    orientations at the same samples (rows with NaN are skipped).
    """
    ok = np.all(np.isfinite(q_true), axis=1) & np.all(np.isfinite(q_est), axis=1)
    if not ok.any():
        raise ValueError("orientation_rotation: no sample has both orientations; cannot align the frames")
    rel = (to_rotation(np.array(q_true[ok])) * to_rotation(np.array(q_est[ok])).inv()).as_matrix()
    return chordal_mean_rotation(rel)


def kinect_acceleration_rotation(earth: EarthFrameImu, joints: JointStream, joint: str = JOINT) -> np.ndarray:
    """(3, 3) rotation from the IMU earth frame to the camera frame, by Kabsch on accelerations.

    The Kinect wrist's acceleration is its second central difference at the skeleton times
    (m/s²); the IMU's earth-frame linear acceleration is averaged over each skeleton interval to
    the same times. The rotation minimising ``Σ |a_cam - R a_earth|²`` is returned.
    """
    j = joints.index(joint)
    p = np.asarray(joints.positions[:, j, :], dtype=float)
    t = np.asarray(joints.t, dtype=float)
    ok = np.all(np.isfinite(p), axis=1) & (np.asarray(joints.state[:, j]) != NOT_TRACKED)
    idx = np.flatnonzero(ok[:-2] & ok[1:-1] & ok[2:]) + 1
    if idx.size < 5:
        raise ValueError(f"joints: {joint!r} is tracked in fewer than 5 consecutive triples; cannot align the IMU")
    h1, h2 = t[idx] - t[idx - 1], t[idx + 1] - t[idx]
    a_cam = 2.0 * ((p[idx + 1] - p[idx]) / h2[:, None] - (p[idx] - p[idx - 1]) / h1[:, None]) / (h1 + h2)[:, None]
    a_imu = np.empty_like(a_cam)
    for n, k in enumerate(idx):
        window = (earth.t >= 0.5 * (t[k - 1] + t[k])) & (earth.t <= 0.5 * (t[k] + t[k + 1]))
        if not window.any():
            window = np.argmin(np.abs(earth.t - t[k]))
        a_imu[n] = np.mean(np.atleast_2d(earth.lin_acc[window]), axis=0)
    u, _, vt = np.linalg.svd(a_cam.T @ a_imu)
    d = np.sign(np.linalg.det(u @ vt))
    return u @ np.diag([1.0, 1.0, d]) @ vt


def harness_calibration(earth: EarthFrameImu, joints: JointStream, max_offset: float = 0.2) -> ImuKinectCalibration | None:
    """``sensors.calibration.calibrate_imu_to_kinect`` of ``earth`` to ``joints`` (offset within
    ``±max_offset`` s and rotation), or None when it cannot estimate a rotation here."""
    try:
        cal = calibrate_imu_to_kinect(earth, joints, joint=JOINT, max_offset=max_offset)
    except ValueError:
        return None
    return cal if np.all(np.isfinite(cal.rotation)) else None


def calibration_label(cal: ImuKinectCalibration, imu_offset: float) -> str:
    """``Case.alignment`` of a calibrated case: the domain, the offset applied to the IMU's times
    (s) and the calibration's own quality problems when it flags any."""
    flagged = f"; flagged: {'; '.join(cal.problems)}" if cal.problems else ""
    return f"calibration ({cal.domain}, IMU offset {imu_offset * 1e3:+.1f} ms{flagged})"


def refined_clock(inputs: FusionInputs, params: dict, alignment: str) -> tuple[FusionInputs, OffsetRefinement, str]:
    """(``inputs`` on the clock refined by ``robust``'s innovations, the ``OffsetRefinement``, the
    ``Case.alignment`` text with the shift added): ``offset_refinement.refine_offset`` with the
    case's ``RobustFusion`` parameters ``params``."""
    found = refine_offset("robust", inputs, **params)
    return shifted(inputs, found.shift), found, f"{alignment}, refined by {1e3 * found.shift:+.1f} ms"


# --- shared construction -----------------------------------------------------------------------


def _imu_tracks(earth: EarthFrameImu, fs: float, joints: JointStream, rotation: np.ndarray,
                latency: float, recording: ImuRecording | None = None,
                causal_orientation: bool = False) -> tuple[FusionInputs, dict[str, np.ndarray | None]]:
    """The fusion inputs (offline ZUPT IMU track) and both offline IMU-only tracks anchored in the
    camera frame; ``recording`` (the raw IMU) lets the replay detect rests causally, and with
    ``causal_orientation`` run the live pipeline's own AHRS (fusion_runner.camera_frame_inputs)."""
    tracks: dict[str, np.ndarray | None] = {}
    inputs = None
    for method in ("zupt", "paper"):
        try:
            _, pos = integrate_earth_frame(earth, fs, method=method)
        except ValueError:
            if method == "zupt":  # no rest at all: plain double integration, as the runner does
                pos = None
            else:
                tracks[method] = None
                continue
        anchored = camera_frame_inputs(earth, joints, joint=JOINT, rotation=rotation, kinect_latency=latency,
                                       imu_pos=pos, recording=recording, causal_orientation=causal_orientation)
        tracks[method] = np.array(anchored.imu_pos)
        if method == "zupt":
            inputs = anchored
    return inputs, tracks


def _artefact_of(kinect_truth, joint: str = JOINT) -> np.ndarray:
    return np.array(kinect_truth.artefact[:, kinect_truth.joints.index(joint)], dtype=np.uint8)


# --- synthetic ---------------------------------------------------------------------------------

SYNTHETIC_FS = 100.0
"""Hz, IMU rate of the synthetic cases."""


SIMULATED_ORIENTATIONS = ("adapter", "oracle", "causal")
"""How a synthetic case's IMU reaches the camera frame (``synthetic_case(orientation=...)``)."""


def synthetic_case(scenario: str, preset: str, seed: int, imu_fs: float = SYNTHETIC_FS, kinect: str = "v2",
                   orientation: str = "adapter", occlusions: Sequence[tuple[float, float]] | None = None) -> Case:
    """Case for ground-truth scenario ``scenario`` with IMU preset ``preset`` at ``seed``: the one
    builder of simulated cases (the harness's, ``fusion_runner.simulated_case``'s and the fault cases').

    orientation : how the replay gets the camera-frame linear acceleration (``Case.alignment``):

        - ``"adapter"`` (the harness's): the offline AHRS adapter (``sensors.orientation.earth_frame_imu``),
          its earth frame rotated to the true one by the chordal mean over all samples of
          ``R_true R_estᵀ`` (``orientation_rotation``), pushed with ``push_imu_linear``;
        - ``"oracle"``: the accelerometer rotated with the simulator's true orientation
          (``ImuTruth.quat``), isolating the fusion from orientation errors (rotation = the camera pose's);
        - ``"causal"``: the live pipeline's own AHRS on the raw readings with the ``"adapter"``
          rotation (``FusionInputs.earth_to_camera``), as ``limbtrack fuse``/``live`` replay the
          same samples written to files (``tests/test_replay_cases.py``).

        Rests come from the zero-velocity detector on the raw readings in every mode (the replay's
        causal detector; the offline adapter's flags for the offline methods), never from the truth.
    occlusions : Kinect occlusion intervals (s); default the scenario's own.
    """
    if orientation not in SIMULATED_ORIENTATIONS:
        raise ValueError(f"orientation: expected one of {', '.join(SIMULATED_ORIENTATIONS)}, got {orientation!r}")
    sc = make_scenario(scenario, seed=seed)
    occ = tuple(sc.occlusions if occlusions is None else (tuple(map(float, o)) for o in occlusions))
    imu, imu_truth = simulate_imu(sc.motion, preset=preset, fs=imu_fs, seed=seed)
    joints, kin_truth = simulate_kinect(sc.motion, preset=kinect, occlusions=occ, seed=seed)
    earth = earth_frame_imu(imu)
    pose = default_camera_pose()
    if orientation == "oracle":
        lin_acc = rotate(np.asarray(imu_truth.quat), np.asarray(imu.acc)) - np.array([0.0, 0.0, STANDARD_GRAVITY])
        earth = replace(earth, lin_acc=lin_acc)
        rotation, how = np.asarray(pose.rotation), "true-orientation"
    else:
        rotation = np.asarray(pose.rotation) @ orientation_rotation(np.asarray(imu_truth.quat), np.asarray(earth.quat))
        how = "oracle-orientation" + (", causal AHRS" if orientation == "causal" else "")
    inputs, tracks = _imu_tracks(earth, imu.fs, joints, rotation, kin_truth.latency, recording=imu,
                                 causal_orientation=orientation == "causal")
    return Case(
        scenario=f"{scenario}-{preset}", seed=seed, group="synthetic", inputs=inputs, imu_tracks=tracks,
        truth_t=np.asarray(sc.motion.t), truth_pos=pose.to_camera(sc.motion.pos), dense_truth=True,
        occlusions=occ, artefact=_artefact_of(kin_truth), alignment=how,
        description=f"{sc.description}; IMU {preset} at {imu_fs:g} Hz, Kinect {kinect}",
        extras={"rests": tuple(sc.rests), "kinect_truth_t": np.asarray(kin_truth.t)},
    )


# --- semi-real (BROAD) -------------------------------------------------------------------------

BROAD_TRIALS = (14, 16, 21, 24, 27)
"""Shipped BROAD trial numbers: 14 slow and 16 fast translations, 21 fast combined rotation and
translation, 24 tapped IMU (shocks), 27 a phone vibrating on the IMU (``datasets/broad/SOURCE.md``)."""
BROAD_ROBUST_PARAMS = robust_profile("broad")
"""``RobustFusion`` noise level for BROAD's real IMU through the pipeline's causal AHRS: the
``"broad"`` profile of ``estimators.robust_profiles``."""
BROAD_DECIMATE = 3
"""Block-average factor for the 285.714 Hz BROAD IMU (to ~95 Hz, the rate of the synthetic IMUs)."""


@lru_cache(maxsize=4)
def _broad_trial(number: int) -> BroadTrial:
    return load_broad_trial(broad_trial_path(number))


def _block_mean(values: np.ndarray, k: int) -> np.ndarray:
    n = (values.shape[0] // k) * k
    return values[:n].reshape(n // k, k, *values.shape[1:]).mean(axis=1)


def _broad_window(trial, window_s: float, seed: int, lead_s: float = 2.0) -> slice:
    """Sample window of ``window_s`` s that starts ``lead_s`` s before a movement onset, inside
    the rest before it (seeded choice among the onsets that allow it)."""
    rests = np.round(trial.rest_intervals() * trial.fs).astype(int)
    n_win, lead = int(round(window_s * trial.fs)), int(round(lead_s * trial.fs))
    starts = [b - lead for a, b in rests if b - a >= lead and b - lead + n_win <= trial.t.size and b < trial.t.size]
    if not starts:
        raise ValueError(f"{trial.name}: no movement onset leaves a {window_s:g} s window; pass a shorter window_s")
    s = starts[np.random.default_rng([seed, 0xB0AD]).integers(len(starts))]
    return slice(s, s + n_win)


def _occlusions_in_moves(movement: np.ndarray, t: np.ndarray, rng: np.random.Generator, length: float,
                         every_s: float = 5.0) -> tuple[tuple[float, float], ...]:
    """Occlusions of ``length`` s at random places inside the movement phases: each phase is cut
    into chunks of about ``every_s`` s and every chunk longer than ``2 length`` gets one."""
    out = []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], movement.astype(int), [0]])))
    for a, b in zip(edges[::2], edges[1::2]):
        t0, t1 = float(t[a]), float(t[b - 1])
        chunks = max(1, int((t1 - t0) // every_s))
        for c0 in np.linspace(t0, t1, chunks + 1)[:-1]:
            c1 = c0 + (t1 - t0) / chunks
            if c1 - c0 > 2 * length:
                start = rng.uniform(c0 + 0.25 * length, c1 - 1.25 * length)
                out.append((float(start), float(start + length)))
    return tuple(out)


def broad_case(number: int, seed: int, window_s: float = 30.0, occlusion_s: float = 0.7,
               kinect: str = "v2", alignment: str = "calibration", optical_orientation: bool = False,
               refine: bool = True) -> Case:
    """Semi-real case on BROAD trial ``number``: real IMU, optical truth, simulated Kinect.

    alignment : ``"calibration"`` (the IMU-to-Kinect calibration on the simulated stream: its
        rotation, and its offset less the simulated Kinect's latency on the IMU's times; falling
        back to the optical orientation when it is unavailable) or ``"oracle-orientation"``
        (the optical orientation's rotation, the streams on the shared clock). Both run the live
        pipeline's own AHRS on the raw readings.
    optical_orientation : a diagnosis that sees the truth: the AHRS replaced by the optical
        orientation (the specific force rotated into the optical frame by it, gravity removed,
        block-averaged like the readings; the raw readings still drive the rest detector), on the
        ``alignment``'s clock.
    refine : with the calibration, its offset refined by ``robust``'s innovations
        (``offset_refinement.refine_offset``, an offline step; ``Case.extras["offset_refinement"]``
        holds the result): on the five shipped trials x 5 seeds it moves the offset by -24 to
        +11 ms (the largest on the slow trial 24, where the clock matters little), and brings a
        clock 7 ms off back within 2.5 ms (mean over the seeds; 1.1-1.3 ms on the fast trial 16:
        ``python benchmarks/real_fusion.py --timing-grid``).
    """
    if alignment not in ("calibration", "oracle-orientation"):
        raise ValueError(f"alignment: expected 'calibration' or 'oracle-orientation', got {alignment!r}")
    trial = _broad_trial(number)
    win = _broad_window(trial, window_s, seed)
    k = BROAD_DECIMATE
    t = _block_mean(trial.t[win], k) - trial.t[win][0]
    imu = ImuRecording(t=t, acc=_block_mean(np.asarray(trial.imu.acc)[win], k),
                       gyr=_block_mean(np.asarray(trial.imu.gyr)[win], k), fs=trial.fs / k, name=trial.name)
    t_full = trial.t[win] - trial.t[win][0]
    pos = np.array(trial.position[win])
    valid = np.array(trial.position_valid[win])
    filled = np.stack([np.interp(t_full, t_full[valid], pos[valid, a]) for a in range(3)], axis=1)
    quat = np.array(trial.quat[win])
    qvalid = np.array(trial.quat_valid[win])
    # the simulator's truth: optical positions (gaps interpolated) sampled at 285.7 Hz
    vel = np.gradient(filled, t_full, axis=0)
    motion = Motion(t=t_full, pos=filled, vel=vel, acc=np.gradient(vel, t_full, axis=0),
                    quat=np.tile([1.0, 0.0, 0.0, 0.0], (t_full.size, 1)), gyr=np.zeros((t_full.size, 3)),
                    joints={JOINT: filled}, name=trial.name)
    rng = np.random.default_rng([seed, 0x0CC1])
    occlusions = _occlusions_in_moves(np.array(trial.movement[win]), t_full, rng, occlusion_s)
    # a virtual Kinect 2.5 m in front of the mean position, looking along optical +y, horizontal
    centre = filled.mean(axis=0)
    pose = CameraPose(rotation=np.asarray(default_camera_pose().rotation), origin=centre + np.array([0.0, -2.5, 0.0]))
    joints_cam, kin_truth = simulate_kinect(motion, preset=kinect, occlusions=occlusions, seed=seed, pose=pose)
    joints = JointStream(t=joints_cam.t, positions=pose.to_earth(joints_cam.positions), joints=joints_cam.joints,
                         state=joints_cam.state, name=f"simulated Kinect {kinect}, optical frame")
    earth = earth_frame_imu(imu)
    cal = harness_calibration(earth, joints) if alignment == "calibration" else None
    if cal is not None:
        # the calibration's offset is the Kinect's latency (compensated by the filters, below) plus
        # what the IMU's own clock needs: BROAD's accelerometer lags the optical positions by about
        # one 3.5 ms sample (docs/fusion.md), 7 mm at the fast trials' 2 m/s
        imu_offset = cal.offset - kin_truth.latency
        rotation, how = np.asarray(cal.rotation), calibration_label(cal, imu_offset)
        earth = replace(earth, t=np.asarray(earth.t) + imu_offset)
        imu = replace(imu, t=np.asarray(imu.t) + imu_offset)
    else:
        q_opt = _block_mean(np.where(qvalid[:, None], quat, np.nan), k)
        rotation, how = orientation_rotation(q_opt, np.asarray(earth.quat)), "oracle-orientation"
    inputs, tracks = _imu_tracks(earth, imu.fs, joints, rotation, kin_truth.latency, recording=imu,
                                 causal_orientation=True)
    extras = {"kinect_truth_t": np.asarray(kin_truth.t), "robust_params": dict(BROAD_ROBUST_PARAMS)}
    if cal is not None and refine:
        inputs, extras["offset_refinement"], how = refined_clock(inputs, BROAD_ROBUST_PARAMS, how)
    if optical_orientation:
        q_full = np.stack([np.interp(t_full, t_full[qvalid], quat[qvalid, a]) for a in range(4)], axis=1)
        q_full /= np.linalg.norm(q_full, axis=1, keepdims=True)
        specific = np.asarray(trial.imu.acc)[win]
        lin = _block_mean(rotate(q_full, specific) - np.array([0.0, 0.0, STANDARD_GRAVITY]), k)
        inputs = replace(inputs, lin_acc=lin, earth_to_camera=None)
        how += ", optical orientation"
    truth = np.where(valid[:, None], pos, np.nan)
    return Case(
        scenario=f"broad-{number}", seed=seed, group="semi-real", inputs=inputs, imu_tracks=tracks,
        truth_t=t_full, truth_pos=truth, dense_truth=True, occlusions=occlusions,
        artefact=_artefact_of(kin_truth), alignment=how,
        description=(f"BROAD {trial.name}: real IMU ({imu.fs:.1f} Hz, {window_s:g} s window at {trial.t[win][0]:.1f} s), "
                     f"optical truth, simulated Kinect {kinect} in the optical frame"),
        extras=extras,
    )


# --- real (UTD-MHAD) ---------------------------------------------------------------------------

HOLDOUT_S = 0.4
"""s, length of each held-out Kinect stretch in the real cases."""


def holdout_stretches(t: np.ndarray, seed: int, n: int = 2, length: float = HOLDOUT_S,
                      margin: float = 0.3) -> tuple[tuple[float, float], ...]:
    """``n`` non-overlapping (start, end) s stretches of ``length`` s inside ``t``'s span, seeded.

    The first and last ``margin`` s are kept (the fusion needs a first fix; the bridge needs a
    reacquisition). Fewer stretches are returned when the span is too short for ``n``.
    """
    lo, hi = float(t[0]) + margin, float(t[-1]) - margin - length
    if hi <= lo:
        return ()
    rng = np.random.default_rng([seed, 0x4D4D])
    slots = int((hi - lo) // (length + margin)) + 1
    picks = np.sort(rng.choice(slots, size=min(n, slots), replace=False))
    step = (hi - lo) / max(slots - 1, 1)
    return tuple((lo + p * step, lo + p * step + length) for p in picks)



UTD_ROBUST_PARAMS = robust_profile("utd-mhad")
"""``RobustFusion`` noise levels for UTD-MHAD's sensors (``Case.extras["robust_params"]``): the
``"utd-mhad"`` profile of ``estimators.robust_profiles`` (its docstring gives the values and how
they were chosen); each case adds its calibration's stated rotation uncertainty as ``rotation_std0``."""


@lru_cache(maxsize=4)
def utd_subject_rotations(subject: int, root: str | None = None) -> dict[str, np.ndarray]:
    """``R_cam←earth`` (3, 3) of every right-wrist trial of UTD-MHAD subject ``subject`` in ``root``
    (default the shipped trials), each from its own calibration on its whole Kinect stream: one
    camera per subject, the session of ``sensors.session_calibration``."""
    out = {}
    for stem in shipped_utd_mhad_trials(root):
        action, who, _ = parse_stem(stem)
        if who != subject or action not in WRIST_ACTIONS:
            continue
        imu, joints = load_utd_mhad_trial(stem, root)
        out[stem] = calibrate_imu_to_kinect(earth_frame_imu(imu), joints, joint=JOINT, max_offset=UTD_MAX_OFFSET).rotation
    return out


def utd_case(stem: str, seed: int, n_holdouts: int = 2, root: str | Path | None = None,
             session_gravity: bool = False, refine: bool = True) -> Case:
    """Real case on UTD-MHAD trial ``stem``: held-out Kinect stretches are the truth. ``root``: a
    UTD-MHAD folder (``Inertial/``, ``Skeleton/``; default the shipped trials), e.g. the whole data set.
    ``session_gravity``: the calibration's tilt refined by the camera-frame gravity of the
    subject's other trials in ``root`` (``sensors.session_calibration.apply_session_gravity``;
    ``Case.extras["session"]`` holds its ``SessionUpdate``). ``refine``: the calibration's offset
    refined by ``robust``'s innovations on the kept frames (the held-out ones are not in the
    inputs), as ``broad_case`` does (``Case.extras["offset_refinement"]``; ``docs/fusion.md``
    gives what it changes on the shipped and unshipped trials)."""
    imu, joints = load_utd_mhad_trial(stem, root)
    earth = earth_frame_imu(imu)
    t = np.asarray(joints.t)
    stretches = holdout_stretches(t, seed, n=n_holdouts)
    held = np.zeros(t.size, dtype=bool)
    for a, b in stretches:
        held |= (t >= a) & (t < b)
    j = joints.index(JOINT)
    state = np.array(joints.state)
    state[held, j] = NOT_TRACKED
    positions = np.array(joints.positions)
    truth_pos = positions[held, j, :].copy()
    positions[held, j, :] = np.nan
    kept = JointStream(t=t, positions=positions, joints=joints.joints, state=state, name=f"{stem} with hold-outs")
    # the calibration on the kept samples only (the held-out ones are the truth): without rests
    # it is the windowed displacement fit, offset and rotation (sensors.calibration.calibrate_by_windows)
    cal = calibrate_imu_to_kinect(earth, kept, joint=JOINT, max_offset=UTD_MAX_OFFSET)  # sensors.loaders.utd_mhad
    extras = {}
    if session_gravity:
        others = utd_subject_rotations(parse_stem(stem)[1], None if root is None else str(root))
        session = SessionGravity.from_rotations([r for s, r in others.items() if s != stem])
        extras["session"] = apply_session_gravity(cal, session, max_rotation_error_deg=MAX_ROTATION_ERROR_DEG)
        cal = extras["session"].calibration
    how = calibration_label(cal, cal.offset)
    earth = replace(earth, t=np.asarray(earth.t) + cal.offset)  # IMU times on the Kinect's clock
    imu = replace(imu, t=np.asarray(imu.t) + cal.offset)
    inputs, tracks = _imu_tracks(earth, imu.fs, kept, cal.rotation, 0.0, recording=imu, causal_orientation=True)
    params = dict(UTD_ROBUST_PARAMS, rotation_std0=float(np.max(cal.frame.angle_std)))
    if refine:
        inputs, extras["offset_refinement"], how = refined_clock(inputs, params, how)
    artefact = np.where(held, LOST, CLEAN).astype(np.uint8)
    return Case(
        scenario=f"utd-{stem}", seed=seed, group="real", inputs=inputs, imu_tracks=tracks,
        truth_t=t[held], truth_pos=truth_pos, dense_truth=False, occlusions=stretches, artefact=artefact,
        alignment=how,
        description=f"UTD-MHAD {stem}: real IMU (50 Hz) and Kinect v1 (~19 fps), {len(stretches)} held-out stretch(es) of {HOLDOUT_S:g} s",
        extras={"robust_params": params, "calibration": cal, **extras},
    )


# --- the registry ------------------------------------------------------------------------------

from .fault_scenarios import FAULTS, fault_case  # noqa: E402  (it builds on synthetic_case above)

def _registry() -> dict[str, tuple[str, Callable[[int], Case]]]:
    reg: dict[str, tuple[str, Callable[[int], Case]]] = {}
    for name in SCENARIO_NAMES:
        for preset in ("mpu6050", "bmi160"):
            reg[f"{name}-{preset}"] = ("synthetic", lambda seed, n=name, p=preset: synthetic_case(n, p, seed))
    for number in BROAD_TRIALS:
        reg[f"broad-{number}"] = ("semi-real", lambda seed, n=number: broad_case(n, seed))
    for stem in shipped_utd_mhad_trials():
        reg[f"utd-{stem}"] = ("real", lambda seed, s=stem: utd_case(s, seed))
    for fault in FAULTS:
        reg[f"faults-{fault}"] = ("faults", lambda seed, f=fault: fault_case(f, seed))
    return reg


HARNESS_SCENARIOS = _registry()
"""Harness scenario name -> (group, builder(seed) -> Case)."""

SCENARIO_GROUPS = ("synthetic", "semi-real", "real", "faults")

UTD_DEFAULT_TRIALS = ("a9_s1_t1", "a10_s1_t1", "a16_s1_t1", "a18_s1_t1")
"""Real trials run by default: circles (CW, CCW), an arm curl and a push, unclipped."""

BROAD_DEFAULT_TRIALS = (14, 16, 24)
"""BROAD trials of the default run (slow, fast, tapped); 21 and 27 run with ``--scenario semi-real``
(each 30 s case costs as much as a whole synthetic scenario, and CI runs the default)."""

DEFAULT_SCENARIOS = tuple(n for n, (g, _) in HARNESS_SCENARIOS.items() if g == "synthetic") + tuple(
    f"broad-{n}" for n in BROAD_DEFAULT_TRIALS) + tuple(
    f"utd-{s}" for s in UTD_DEFAULT_TRIALS if f"utd-{s}" in HARNESS_SCENARIOS)
"""Scenarios of ``limbtrack compare`` without ``--scenario``."""


@lru_cache(maxsize=8)
def _utd_folder_scenarios(root: str) -> tuple[tuple[str, str], ...]:
    """(scenario name, trial stem) for every right-wrist trial in UTD-MHAD folder ``root``."""
    folder = Path(root)
    if not ((folder / "Inertial").is_dir() and (folder / "Skeleton").is_dir()):
        raise ValueError(f"UTD-MHAD folder {root}: no Inertial/ and Skeleton/ in it; give the folder the data "
                         "set unpacks to (it holds both)")
    stems = [s for s in shipped_utd_mhad_trials(folder) if parse_stem(s)[0] in WRIST_ACTIONS]
    if not stems:
        raise ValueError(f"UTD-MHAD folder {root}: no right-wrist trial in it (actions 1-21: Inertial/a<action>_s<subject>"
                         "_t<trial>_inertial.mat with its Skeleton/..._skeleton.mat)")
    return tuple((f"utd-{s}", s) for s in stems)


def scenario_registry(utd_root: str | Path | None = None) -> dict[str, tuple[str, Callable[[int], Case]]]:
    """``HARNESS_SCENARIOS``; with ``utd_root`` (a UTD-MHAD folder, e.g. the whole data set) its real
    group is every right-wrist trial of that folder instead of the shipped ones."""
    if utd_root is None:
        return HARNESS_SCENARIOS
    reg = {n: v for n, v in HARNESS_SCENARIOS.items() if v[0] != "real"}
    root = str(utd_root)
    for name, stem in _utd_folder_scenarios(root):
        reg[name] = ("real", lambda seed, s=stem: utd_case(s, seed, root=root))
    return reg


def resolve_scenarios(names: Sequence[str] | str | None = None, utd_root: str | Path | None = None) -> tuple[str, ...]:
    """Harness scenario names from names, group names ("synthetic", "semi-real", "real", "all")
    or base scenario names (``"x-move"`` = both IMU presets); None gives ``DEFAULT_SCENARIOS``, or
    with ``utd_root`` the real group of that folder (``scenario_registry``)."""
    registry = scenario_registry(utd_root)
    if names is None:
        if utd_root is not None:
            return tuple(n for n, (g, _) in registry.items() if g == "real")
        return DEFAULT_SCENARIOS
    if isinstance(names, str):
        names = [names]
    out: list[str] = []
    for name in names:
        if name == "all":
            picked = list(registry)
        elif name in SCENARIO_GROUPS:
            picked = [n for n, (g, _) in registry.items() if g == name]
        elif name in registry:
            picked = [name]
        elif name in SCENARIO_NAMES:
            picked = [f"{name}-{p}" for p in ("mpu6050", "bmi160")]
        else:
            raise ValueError(
                f"scenario: unknown name {name!r}; valid names are the groups {', '.join(SCENARIO_GROUPS + ('all',))}, "
                f"the base scenarios {', '.join(SCENARIO_NAMES)}, or one of: {', '.join(registry)}"
            )
        out += [p for p in picked if p not in out]
    if not out:
        raise ValueError("scenario: no scenario given; pass at least one name")
    return tuple(out)


def build_case(scenario: str, seed: int, utd_root: str | Path | None = None) -> Case:
    """The ``Case`` of harness scenario ``scenario`` at ``seed`` (``utd_root``: ``scenario_registry``)."""
    resolve_scenarios([scenario], utd_root)
    return scenario_registry(utd_root)[scenario][1](int(seed))


__all__ = ["Case", "HARNESS_SCENARIOS", "DEFAULT_SCENARIOS", "SCENARIO_GROUPS", "SIMULATED_ORIENTATIONS", "build_case",
           "resolve_scenarios", "scenario_registry", "synthetic_case", "broad_case", "utd_case", "holdout_stretches", "orientation_rotation",
           "kinect_acceleration_rotation", "chordal_mean_rotation"]

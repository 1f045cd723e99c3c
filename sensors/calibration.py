"""IMU-to-Kinect calibration in time and space, from the motion both sensors see.

The Kinect delivers a joint (the wrist) in the camera frame on its own clock; the IMU delivers
body-frame readings on another. ``calibrate_imu_to_kinect`` finds

- ``offset`` (s): the time to add to IMU timestamps to put them on the Kinect's clock
  (``t_kinect = t_imu + offset``); it absorbs the clocks' offset and the Kinect's latency;
- ``rotation`` (3, 3): ``R_cam←earth``, from the IMU's earth frame (z up, heading of its first
  rest, ``sensors.orientation.earth_frame_imu``) to the camera frame, so
  ``a_cam = rotation @ a_earth``.

Steps (array math in ``preprocessing.time_offset`` and ``preprocessing.frame_alignment``):

1. the IMU's earth-frame linear acceleration ``a_e(t)`` (gravity removed) and the joint's second
   derivative ``p''_c(t)`` (camera frame; tracked frames only), both on a grid of step ``dt``
   and low-passed with the same zero-phase filter at ``cutoff`` Hz;
2. the offset maximising a rotation-invariant correlation, refined to a fraction of ``dt`` by a
   parabola. With ``signal="vector"`` (default), at each lag the rotation best mapping ``a_e``
   onto ``p''_c`` is fitted and the pooled correlation of the three signed components is used
   (``preprocessing.frame_alignment.rotation_invariant_score``); with ``"magnitude"`` the
   correlation of ``|a_e|`` and ``|p''_c|``. The magnitude search is always run too
   (``magnitude_time``): it does not depend on the rotation, but a gravity residue from an
   orientation error biases ``|a_e|`` more than it biases the vector fit;
3. with the IMU shifted by the offset, the rotation solving Wahba's problem
   ``p''_c ≈ R a_e`` over the common samples (SVD). When the earth frame carries its
   accelerometer-bias response ``J(t)`` (``EarthFrameImu.acc_bias_response``; always when an
   ``ImuRecording`` is given), the rotation is fitted jointly with a constant sensor-frame
   accelerometer bias b, ``p''_c ≈ R (a_e - J b)``, with a zero-mean Gaussian prior of standard
   deviation ``acc_bias_std`` per axis on b (``preprocessing.frame_alignment.wahba_rotation``
   with regressors ``-J``). The bias turns with the sensor, so in the earth frame its error
   follows the arm's orientation, which changes with the same timing as the acceleration: left
   in, it tilts the fitted rotation by up to about 1.5 deg (on the synthetic reach-return with
   a ±40 mg part, ``benchmarks/calibration_error_sources.py``, it is what kept 2 of 5 seeds above
   2 deg, while the earth frame's heading and tilt stay within 0.15 and 0.25 deg of the first
   rest over 20 seeds). The stated rotation uncertainty is marginal over b.

   Domains (``domain``). The Kinect's joint noise grows with each derivative, so when the IMU
   recording has rests (at least one motion segment between two rests of ``earth.rest``) the
   rotation is also fitted on velocities: the IMU's earth-frame velocity from
   ``preprocessing.zupt.zupt_integrate`` (v = 0 at the rests, the linear drift removed per
   segment; a bias's effect passes through the same linear operator, so the regressors become
   ``ZUPT(-J)``) against the joint's first derivative (``preprocessing.time_offset.grid_velocity``),
   both low-passed at ``velocity_cutoff`` (2 Hz: at 1 Hz the ZUPT velocity's own errors,
   correlated over a whole segment, dominate the residual and the white-residual uncertainty
   understates the errors). The position fit (``"position"``, ``_position_pairs``) takes the
   joint's positions themselves, where the Kinect is least noisy: the IMU's ZUPT position (the
   same integration, once more; regressors ``ZUPT(-J)`` again) against the joint at the Kinect's
   tracked frames, per motion segment (after a rest up to the end of the next rest), each side
   centred on its own mean over the segment. Centring removes the frames' origins and any error
   of a segment's starting point, which is common to the whole segment: measured from the
   position at the starting rest instead, the stated uncertainty understated the errors
   (mean z2 16 over 20 seeds with the true linear acceleration and rests, 10 with the simulated
   IMU and the bias fit; 3 is honest). The ZUPT
   displacement's own error is slow and grows with the segment's length (orientation-dependent
   accelerometer and tilt errors integrated twice), so the effective sample count comes from
   the residual: its white part (from differences of consecutive frames) counts one sample per
   frame, the rest ``LOW_FREQUENCY_DOF_PER_SEGMENT`` per segment (``_position_fit``).
   ``"auto"`` keeps the fit with the smallest stated uncertainty (``angle_std_deg``) and says
   which in ``domain`` / ``domain_reason``; a recording without rests (UTD-MHAD's trials) or
   without a bias fit gets the acceleration fit. On the synthetic reach-return
   (``benchmarks/calibration.py``, 20 seeds): the earth frame's own rest detection misses the
   0.3 s holds between reach and return, so each segment is a whole reach and return (2.7 s);
   the position fit's stated std is then 3-7 deg (errors 3-9 deg, mean z2 11) and "auto" keeps the
   acceleration fit on every seed (15/20 within 2 deg). With rests that bound each reach and
   each return (the scenario's true rests), the position fit alone is within 2 deg on 17/20
   (stated std median 1.34 deg, mean z2 2.8) and "auto" picks it on 12/20 (16/20 within 2 deg
   against 15/20 before, stated std median 1.31 against 1.44 deg). Displacements point along
   the reach even more than velocities (Wahba condition about 0.02, so a position result also
   carries the condition problem), but with the Kinect noise undifferentiated the weak axis is
   still better determined. A reach's velocity points along the reach far more than its
   acceleration (Wahba condition 0.05 against 0.13), and the weakest axis, the reach direction,
   is the same for both; the two fits' errors about that axis are correlated (r = 0.63 over the
   20 seeds), so pooling them would gain little;
4. the quality of each (peak correlation, peak margin, Wahba condition, rotation uncertainty,
   and the 95 % bound of the rotation error angle, ``RotationFit.angle_bound_deg(ERROR_CONFIDENCE)``,
   which must not exceed ``max_rotation_error_deg``, default 2 deg: a 1.5 deg standard deviation
   cannot guarantee 2 deg, and a result that cannot is flagged, not reported as confident) and
   the agreement of the aligned vectors (``vector_r``: Pearson r of the components of
   ``R a_e`` against ``p''_c``, pooled; with the fitted bias removed from ``a_e`` when one was fitted).

A result that fails a quality check carries the reasons in ``problems``;
``require_reliable()`` turns them into a ``ValueError``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from limbtrack.preprocessing.frame_alignment import RotationFit, rotation_invariant_score, wahba_rotation
from limbtrack.preprocessing.time_offset import (
    GridSignal,
    TimeOffset,
    estimate_time_offset,
    filtered_on_grid,
    grid_acceleration,
    grid_velocity,
)
from limbtrack.preprocessing.zupt import rest_intervals, zupt_integrate

from .model import TRACKED, ImuRecording, JointStream
from .orientation import EarthFrameImu, earth_frame_imu

MIN_MOTION = 0.3
"""m/s², minimum RMS of the joint's acceleration magnitude for a calibration to be attempted."""
ACC_BIAS_STD = 0.2
"""m/s² (about 20 mg), default prior standard deviation per axis of the accelerometer bias fitted
with the rotation: consumer MEMS accelerometers state zero-g offsets of ±40 to ±80 mg, read as 3σ."""
MAX_ROTATION_ERROR_DEG = 2.0
"""deg, the rotation error the calibration must be able to guarantee (the accuracy target of
``benchmarks/calibration.py``) at
``ERROR_CONFIDENCE``; a larger bound makes the result unreliable."""
FUSION_MAX_ROTATION_ERROR_DEG = 5.0
"""deg, the error bound accepted when the calibration only feeds the fusion (``wrist_stream``,
``limbtrack fuse --calibrate auto``): a rotation error θ moves about θ·|a| of the arm's
acceleration into the wrong axes (5 deg of 1 m/s²: 0.09 m/s²) between Kinect fixes; the
reach-return fused with its calibration (bound 3-4 deg) stays within the 2 cm RMS of a
known-rotation run (tests/test_fuse_cli.py). ``MAX_ROTATION_ERROR_DEG`` remains the calibration's own target."""
ERROR_CONFIDENCE = 0.95
"""Probability behind the rotation error bound (``RotationFit.angle_bound``)."""
DOMAINS = ("auto", "acceleration", "velocity", "position", "window")
WINDOW_S = 1.0
"""s, length of the windows of the windowed displacement fit (``domain="window"``): long enough
that the arm's acceleration shape within a window outweighs the Kinect's jitter, short enough
that the double-integrated IMU's slow error (tilt residue, bias) stays small within one. Chosen
among 0.4, 0.7 and 1.0 s in a one-off comparison on the shipped UTD-MHAD right-wrist trials
(the error of the crude bridge with the fitted rotation; that script is not kept)."""
WINDOW_LAG_STEP = 0.02
"""s, step of the window fit's lag scan (refined by a parabola through the best three), under half
a Kinect frame interval. On the shipped UTD-MHAD trials the residual's minimum is shallow within a
frame interval and a finer grid follows its noise: with a 0.01 s step robust's median error over
the harness's held-out stretches was 0.79x kinect-hold against 0.71x with 0.02 s (before the causal
stage's gravity fix; the same scan range and seeds; a one-off comparison, not kept as a benchmark)."""
WINDOW_STRIDE_S = 0.1
"""s, spacing of the windows' starts: windows overlap, so a frame serves in about
``WINDOW_S / WINDOW_STRIDE_S`` of them (the fit's effective sample count is divided by that)."""
MIN_WINDOW_MOTION = 3.0
"""The window fit's motion check: the Kinect's windowed displacement RMS must exceed this many
times the joint's frame-to-frame jitter, or the result is flagged as too little motion."""
MAIN_LOBE_S = 0.1
"""s, half-width of the lag scan's main lobe for its ``margin``."""
LOW_FREQUENCY_DOF_PER_SEGMENT = 2.0
"""Independent values per motion segment of the position fit's slowly varying residual (the ZUPT
displacement's own error, which the linear velocity-drift removal pins to zero at both of the
segment's rests): the position fit's effective sample count (``_position_fit``). Measured: with it
the stated uncertainty matches the errors over 20 synthetic seeds (mean z2 2.8 with the true
rests); a segment's white Kinect noise keeps one sample per frame."""
VELOCITY_CUTOFF = 2.0
"""Hz, low-pass of the velocity fit. The ZUPT velocity's own errors (integrated bias and tilt
residues, correlated over a whole motion segment) are what a white-residual uncertainty cannot
describe; at 2 Hz the Kinect's differentiated noise dominates the velocity residual and the
stated uncertainty matches the errors over 20 synthetic seeds, at 1 Hz it understates them by a
factor of about 1.4 (``benchmarks/calibration.py``)."""


@dataclass(frozen=True, eq=False)
class ImuKinectCalibration:
    """Time offset and rotation between an IMU's earth frame and a Kinect camera frame.

    offset : s, ``t_kinect = t_imu + offset``.
    rotation : (3, 3) ``R_cam←earth`` (``a_cam = rotation @ a_earth``); NaN when not estimated.
    time : the ``TimeOffset`` of the search that gave ``offset`` (correlation curve, peak,
        margin); its quality decides whether the offset is trusted.
    frame : the ``RotationFit`` (condition, per-axis uncertainty), None when not estimated.
    vector_r : Pearson r of the aligned acceleration components (pooled over x, y, z).
    magnitude_r : Pearson r of the acceleration magnitudes at ``offset``.
    joint : the Kinect joint used.
    magnitude_time : the ``TimeOffset`` of the magnitude correlation (a rotation-free cross-check).
    problems : reasons the calibration is not reliable.
    acc_bias : (3,) m/s², the sensor-frame accelerometer bias fitted with the rotation (step 3);
        None when none was fitted. acc_bias_std : (3,) m/s², its posterior standard deviation
        (near the prior's on an axis the motion cannot reveal, e.g. the axis the sensor turns about).
    domain : ``"acceleration"``, ``"velocity"`` or ``"position"``, the signals the rotation was fitted on (step 3);
        domain_reason : why (e.g. no rests for the velocity fit, or which stated uncertainty won).
    fits : ``{domain: RotationFit}`` of every domain fitted (the chosen one is ``frame``).
    """

    offset: float
    rotation: np.ndarray
    time: TimeOffset
    frame: RotationFit | None
    vector_r: float
    magnitude_r: float
    joint: str
    magnitude_time: TimeOffset | None = None
    problems: tuple[str, ...] = ()
    acc_bias: np.ndarray | None = None
    acc_bias_std: np.ndarray | None = None
    domain: str = "acceleration"
    domain_reason: str = ""
    fits: dict[str, RotationFit] | None = None

    @property
    def reliable(self) -> bool:
        """True when neither the offset nor the rotation failed a quality check."""
        return not self.problems

    @property
    def offset_reliable(self) -> bool:
        """True when the offset passed its checks (peak, margin, search edge) and the motion was
        strong enough, whatever the rotation's quality: the offset alone may then be used."""
        return self.time.reliable and not any("too little motion" in p for p in self.problems)

    @property
    def rotation_reliable(self) -> bool:
        """True when the rotation was estimated and passed its checks (condition, uncertainty,
        error bound against ``max_rotation_error_deg``)."""
        return (self.frame is not None and self.frame.reliable and self.offset_reliable
                and not any(p.startswith(_BOUND_PROBLEM) for p in self.problems))

    def require_reliable(self) -> "ImuKinectCalibration":
        """Return self, or raise ``ValueError`` listing why the data cannot determine the calibration."""
        if self.problems:
            raise ValueError(
                "IMU-to-Kinect calibration is unreliable: " + "; ".join(self.problems)
                + ". Record a calibration movement (several seconds of varied wrist motion along more than "
                "one direction, in view of the Kinect) or give the offset and rotation yourself"
            )
        return self

    def to_kinect_clock(self, t_imu: np.ndarray) -> np.ndarray:
        """IMU timestamps (N,) s on the Kinect's clock."""
        return np.asarray(t_imu, dtype=float) + self.offset

    def to_camera(self, vectors_earth: np.ndarray) -> np.ndarray:
        """Earth-frame vectors (..., 3) rotated into the camera frame."""
        return np.asarray(vectors_earth, dtype=float) @ self.rotation.T


def tracked_positions(joints: JointStream, joint: str) -> np.ndarray:
    """(M, 3) m positions of ``joint``, NaN wherever its state is not tracked (2)."""
    try:
        j = joints.index(joint)
    except KeyError as err:
        raise ValueError(str(err.args[0])) from None
    pos = np.array(joints.positions[:, j], dtype=float)
    pos[joints.state[:, j] != TRACKED] = np.nan
    return pos


def calibrate_imu_to_kinect(
    imu: ImuRecording | EarthFrameImu,
    joints: JointStream,
    joint: str = "WristRight",
    initial_offset: float = 0.0,
    max_offset: float = 1.0,
    dt: float = 0.01,
    cutoff: float = 1.0,
    min_motion: float = MIN_MOTION,
    signal: str = "vector",
    acc_bias_std: float | None = ACC_BIAS_STD,
    domain: str = "auto",
    velocity_cutoff: float = VELOCITY_CUTOFF,
    **quality: float,
) -> ImuKinectCalibration:
    """Estimate the offset and the rotation from the IMU's earth frame to the camera frame.

    Parameters
    ----------
    imu : an ``ImuRecording`` (turned into the earth frame with
        ``earth_frame_imu(..., bias_response=True)``) or an ``EarthFrameImu`` already computed
        (its accelerometer bias is fitted only if it carries ``acc_bias_response``).
    joints : the Kinect stream (camera frame, Kinect clock); only tracked frames of ``joint`` are used.
    joint : the joint that carries the IMU.
    initial_offset : s, a nominal offset (e.g. a wall-clock difference) the search is centred on.
    max_offset : s, search ``initial_offset ± max_offset``.
    dt : s, common grid step. cutoff : Hz, low-pass on both accelerations.
    min_motion : m/s², minimum RMS joint acceleration; below it the result is flagged.
    signal : what the offset search correlates: ``"vector"`` (default; at each lag the rotation
        is fitted and the components of both accelerations are correlated, see step 2) or
        ``"magnitude"`` (``|a_e|`` against ``|p''_c|`` only).
    acc_bias_std : m/s², prior standard deviation per axis of the accelerometer bias fitted with
        the rotation (step 3); None fits the rotation alone.
    domain : what the rotation is fitted on (step 3): ``"acceleration"``, ``"velocity"`` or
        ``"position"`` (both need rests in the earth frame) or ``"auto"`` (default: all three
        when the recording has rests and the bias is fitted, the one with the smallest stated
        uncertainty kept; acceleration alone otherwise).
    velocity_cutoff : Hz, low-pass of both velocities in the velocity fit (``VELOCITY_CUTOFF``).
    **quality : thresholds passed on: ``min_peak``, ``min_margin`` (time),
        ``min_condition``, ``max_angle_std_deg`` (rotation), and ``max_rotation_error_deg``
        (default ``MAX_ROTATION_ERROR_DEG``: the rotation error bound at ``ERROR_CONFIDENCE``
        must not exceed it; ``FUSION_MAX_ROTATION_ERROR_DEG`` is what the fusion adapters accept).

    Raises ``ValueError`` when the streams cannot overlap, the joint is unknown / never tracked,
    or ``domain="velocity"`` / ``"position"`` is asked of a recording without rests.
    """
    time_q = {k: quality.pop(k) for k in ("min_peak", "min_margin") if k in quality}
    rot_q = {k: quality.pop(k) for k in ("min_condition", "max_angle_std_deg") if k in quality}
    max_error = float(quality.pop("max_rotation_error_deg", MAX_ROTATION_ERROR_DEG))
    if quality:
        raise ValueError(f"calibrate_imu_to_kinect: unknown quality threshold(s) {sorted(quality)}; "
                         "use min_peak, min_margin, min_condition, max_angle_std_deg, max_rotation_error_deg")
    if domain not in DOMAINS:
        raise ValueError(f"domain: must be one of {DOMAINS}, got {domain!r}")
    if acc_bias_std is not None and not (np.isfinite(acc_bias_std) and acc_bias_std > 0):
        raise ValueError(f"acc_bias_std: must be a positive number of m/s² or None (no bias fit), got {acc_bias_std}")
    earth = imu if isinstance(imu, EarthFrameImu) else earth_frame_imu(imu, bias_response=acc_bias_std is not None)
    if domain == "window" or (domain == "auto" and not _bounded_motion(earth.rest)):
        if domain == "window":
            return calibrate_by_windows(earth, joints, joint=joint, initial_offset=initial_offset, max_offset=max_offset,
                                        acc_bias_std=acc_bias_std, max_rotation_error_deg=max_error, **rot_q)
        try:  # without rests "auto" weighs the window fit against the acceleration fit
            window = calibrate_by_windows(earth, joints, joint=joint, initial_offset=initial_offset,
                                          max_offset=max_offset, acc_bias_std=acc_bias_std,
                                          max_rotation_error_deg=max_error, **rot_q)
        except ValueError:
            window = None  # the acceleration fit's own checks name the problem
        try:
            accel = calibrate_imu_to_kinect(earth, joints, joint=joint, initial_offset=initial_offset,
                                            max_offset=max_offset, dt=dt, cutoff=cutoff, min_motion=min_motion,
                                            signal=signal, acc_bias_std=acc_bias_std, domain="acceleration",
                                            max_rotation_error_deg=max_error, **time_q, **rot_q)
        except ValueError as err:
            if window is None:
                raise
            return replace(window, domain_reason=f"window: no motion between two rests, and the acceleration fit "
                                                 f"failed ({err})")
        return accel if window is None else _better_of(accel, window)
    pos = tracked_positions(joints, joint)
    if np.sum(np.all(np.isfinite(pos), axis=1)) < 8:
        raise ValueError(f"calibrate_imu_to_kinect: joint {joint!r} is tracked in fewer than 8 frames; nothing to align")
    kin = grid_acceleration(joints.t, pos, dt, cutoff)
    t_imu = np.asarray(earth.t, dtype=float) + initial_offset
    ime = filtered_on_grid(t_imu, np.asarray(earth.lin_acc, dtype=float), dt, cutoff)
    kin_mag = np.where(kin.valid, np.linalg.norm(kin.values, axis=1), np.nan)
    imu_mag = np.where(ime.valid, np.linalg.norm(ime.values, axis=1), np.nan)
    if kin.valid.sum() < 10:
        raise ValueError(
            f"calibrate_imu_to_kinect: {joint!r} leaves fewer than 10 usable samples after the filter's guards "
            f"(record of {joints.t[-1] - joints.t[0]:.1f} s); the recording is too short or too gappy to calibrate"
        )
    span = 0.5 * float(kin.t[kin.valid][-1] - kin.t[kin.valid][0])
    search = dict(max_lag=max_offset, dt=dt, cutoff=None, min_overlap=min(3.0, span), **time_q)
    motion = float(np.sqrt(np.nanmean(kin_mag**2)))
    try:
        fit_mag = estimate_time_offset(kin.t, kin_mag, ime.t, imu_mag, **search)
    except ValueError as err:
        if "usable correlation" not in str(err):
            raise
        raise ValueError(
            f"calibrate_imu_to_kinect: too little motion to calibrate (joint acceleration RMS {motion:.2f} m/s², "
            f"an IMU or joint signal without variation); record several seconds of varied movement"
        ) from None
    if signal == "vector":
        kin_vec = np.where(kin.valid[:, None], kin.values, np.nan)
        imu_vec = np.where(ime.valid[:, None], ime.values, np.nan)
        fit_t = estimate_time_offset(kin.t, kin_vec, ime.t, imu_vec, score=rotation_invariant_score, **search)
    elif signal == "magnitude":
        fit_t = fit_mag
    else:
        raise ValueError(f"signal: must be 'vector' or 'magnitude', got {signal!r}")
    offset = initial_offset + fit_t.offset
    problems = list(fit_t.problems)
    if motion < min_motion:
        problems.insert(0, f"joint acceleration RMS {motion:.2f} m/s² < {min_motion:g}: too little motion to calibrate")

    # pair the vectors at the Kinect grid points, the IMU interpolated at the shifted times
    fit_bias = acc_bias_std is not None and earth.acc_bias_response is not None
    response = None
    if fit_bias:  # the bias's regressors -J(t) go through the same grid, filter and pairing as a_e
        response = np.asarray(earth.acc_bias_response, dtype=float)
        if response.shape != (np.size(earth.t), 3, 3) or not np.all(np.isfinite(response)):
            raise ValueError(f"acc_bias_response: expected finite values of shape ({np.size(earth.t)}, 3, 3), got "
                             f"{response.shape}; compute it with earth_frame_imu(..., bias_response=True)")
    bounded = _bounded_motion(earth.rest)
    if domain in ("velocity", "position") and not bounded:
        raise ValueError(f"domain={domain!r}: the IMU recording has no motion between two rests, so nothing anchors "
                         "its velocity (zero-velocity updates need a still moment before and after a movement); "
                         "use domain='acceleration' or 'auto'")
    a_e, p_c, regressors = _domain_pairs(t_imu, earth.lin_acc, response, kin, fit_t.offset, dt, cutoff)
    if a_e.shape[0] < 10:
        problems.append("fewer than 10 common samples after the shift; rotation not estimated")
        return ImuKinectCalibration(offset=offset, rotation=np.full((3, 3), np.nan), time=fit_t, frame=None,
                                    vector_r=float("nan"), magnitude_r=float("nan"), joint=joint,
                                    magnitude_time=fit_mag, problems=tuple(problems))
    bias_std = acc_bias_std if fit_bias else None
    fits = {}
    if domain in ("auto", "acceleration"):
        fits["acceleration"] = _domain_fit(a_e, p_c, regressors, bias_std, dt, cutoff, rot_q)
    # "auto" weighs the velocity and position fits only with the bias fit: without it the ZUPT
    # integrals keep the bias's integrated error, correlated over each segment
    if (domain == "velocity" or (domain == "auto" and fit_bias)) and bounded:
        # velocity: ZUPT per motion segment (v = 0 at the rests, linear drift removed); a bias's
        # effect passes through the same linear operator, so its regressors are ZUPT(-J)
        vel = zupt_integrate(earth.t, earth.lin_acc, earth.rest)[0]
        vel_response = None if response is None else np.stack(
            [zupt_integrate(earth.t, response[:, :, k], earth.rest)[0] for k in range(3)], axis=2)
        kin_v = grid_velocity(joints.t, pos, dt, velocity_cutoff)
        v_e, v_c, v_reg = _domain_pairs(t_imu, vel, vel_response, kin_v, fit_t.offset, dt, velocity_cutoff)
        if v_e.shape[0] >= 10:
            fits["velocity"] = _domain_fit(v_e, v_c, v_reg, bias_std, dt, velocity_cutoff, rot_q)
    if (domain == "position" or (domain == "auto" and fit_bias)) and bounded:
        d_e, d_c, d_reg, segment = _position_pairs(earth, response, joints.t, pos, fit_t.offset)
        if d_e.shape[0] >= 10:
            fits["position"] = _position_fit(d_e, d_c, d_reg, segment, bias_std, rot_q)
    chosen, reason = _choose_domain(fits, domain, bounded, fit_bias)
    fit_r = fits[chosen]
    problems += fit_r.problems
    problems += rotation_bound_problems(fit_r, max_error, f"{chosen} fit")
    if fit_r.nuisance is not None:  # the agreement of the accelerations with the fitted bias removed
        a_e = a_e + np.einsum("nkp,p->nk", regressors, fit_r.nuisance)
    vector_r, mag_r = agreement(a_e @ fit_r.rotation.T, p_c)
    return ImuKinectCalibration(offset=offset, rotation=fit_r.rotation, time=fit_t, frame=fit_r,
                                vector_r=vector_r, magnitude_r=mag_r, joint=joint, magnitude_time=fit_mag,
                                problems=tuple(problems), acc_bias=fit_r.nuisance, acc_bias_std=fit_r.nuisance_std,
                                domain=chosen, domain_reason=reason, fits=fits)


_BOUND_PROBLEM = "rotation error bound"


def rotation_bound_problems(fit: RotationFit, max_error_deg: float, fit_name: str) -> list[str]:
    """The quality problem (a list of 0 or 1 string) of a rotation fit whose 95 % error bound
    (``fit.angle_bound_deg(ERROR_CONFIDENCE)``) exceeds ``max_error_deg``; ``fit_name`` says which fit."""
    bound = fit.angle_bound_deg(ERROR_CONFIDENCE)
    if bound <= max_error_deg:
        return []
    return [f"{_BOUND_PROBLEM} {bound:.1f} deg ({100 * ERROR_CONFIDENCE:g} %, {fit_name}) > "
            f"{max_error_deg:g} deg: the data cannot guarantee the rotation to {max_error_deg:g} deg"]


def without_bound_problem(problems: Sequence[str]) -> tuple[str, ...]:
    """``problems`` without the rotation error bound's (``rotation_bound_problems``): to re-judge a
    refined rotation."""
    return tuple(p for p in problems if not p.startswith(_BOUND_PROBLEM))


def _better_of(accel: ImuKinectCalibration, window: ImuKinectCalibration) -> ImuKinectCalibration:
    """Of the acceleration and the window calibration of one recording, the one whose rotation has
    the smaller stated uncertainty (``angle_std_deg``), its ``domain_reason`` naming both."""
    stds = {c.domain: (c.frame.angle_std_deg if c.frame is not None else np.inf) for c in (accel, window)}
    best = accel if stds["acceleration"] <= stds["window"] else window
    return replace(best, domain_reason=f"{best.domain}: no motion between two rests; stated uncertainty "
                                       f"window {stds['window']:.2f} deg against acceleration {stds['acceleration']:.2f} deg")


def _bounded_motion(rest: np.ndarray) -> bool:
    """True when at least one motion segment lies between two rests (what ZUPT velocity needs)."""
    return rest_intervals(np.asarray(rest, dtype=bool)).shape[0] >= 2


def _domain_pairs(t_imu: np.ndarray, values: np.ndarray, response: np.ndarray | None, kin: GridSignal,
                  offset: float, dt: float, cutoff: float) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """IMU vectors (K, 3), Kinect vectors (K, 3) and bias regressors (K, 3, 3) (None without a
    response) paired on the Kinect grid, the IMU (and its regressors -response) filtered alike."""
    if response is None:
        imu_grid = filtered_on_grid(t_imu, np.asarray(values, dtype=float), dt, cutoff)
        a, b = _paired(imu_grid, kin, offset)
        return a, b, None
    stacked = filtered_on_grid(t_imu, np.concatenate([values, -response.reshape(-1, 9)], axis=1), dt, cutoff)
    both, b = _paired(stacked, kin, offset)
    return both[:, :3], b, both[:, 3:].reshape(-1, 3, 3)


def _domain_fit(a: np.ndarray, b: np.ndarray, regressors: np.ndarray | None, bias_std: float | None,
                dt: float, cutoff: float, rot_q: dict) -> RotationFit:
    """Wahba fit of one domain (jointly with the bias when there are regressors)."""
    n_eff = max(a.shape[0] * dt * 2 * cutoff, 2.0)  # independent samples of a signal band-limited to cutoff
    if regressors is None:
        return wahba_rotation(a, b, effective_samples=n_eff, **rot_q)
    return wahba_rotation(a, b, effective_samples=n_eff, regressors=regressors, regressor_std=bias_std, **rot_q)


def _choose_domain(fits: dict, domain: str, bounded: bool, fit_bias: bool) -> tuple[str, str]:
    """(domain, reason): the requested one, or for "auto" the fit with the smallest stated uncertainty."""
    if domain != "auto":
        if domain not in fits:
            raise ValueError(f"domain={domain!r}: fewer than 10 {domain} pairs between the rests after the shift; "
                             "record longer movements between still moments, or use domain='auto'")
        return domain, f"{domain} requested"
    if set(fits) == {"acceleration"}:
        why = ("no motion between two rests in the IMU recording" if not bounded
               else "no accelerometer-bias fit" if not fit_bias else "too few velocity and position pairs")
        return "acceleration", f"acceleration: {why}, so no velocity or position fit"
    stds = {d: f.angle_std_deg for d, f in fits.items()}
    chosen = min(stds, key=stds.get)
    others = ", ".join(f"{d} {v:.2f}" for d, v in stds.items() if d != chosen)
    return chosen, f"{chosen}: stated uncertainty {stds[chosen]:.2f} deg against {others} deg"


def _position_pairs(earth: EarthFrameImu, response: np.ndarray | None, t_kinect: np.ndarray, pos: np.ndarray,
                    offset: float) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray]:
    """Displacement pairs of the position fit, per motion segment (step 3).

    The IMU's ZUPT position ``preprocessing.zupt.zupt_integrate`` (the bias's regressors through
    the same operator) is interpolated at the Kinect's tracked frames whose time minus ``offset``
    lies in a segment: after the last sample of a rest up to the last sample of the next rest. In
    each segment both sides are centred on their own means, so neither the frames' origins nor
    the segment's starting point enter. Returns IMU (K, 3) m (earth frame), Kinect (K, 3) m
    (camera frame), regressors (K, 3, 3) (None without a response) and the segment index (K,)."""
    t = np.asarray(earth.t, dtype=float)
    rest = np.asarray(earth.rest, dtype=bool)
    stacked = [zupt_integrate(t, earth.lin_acc, rest)[1]]
    if response is not None:  # -J's three columns through the same ZUPT operator
        stacked += [zupt_integrate(t, -response[:, :, k], rest)[1] for k in range(3)]
    imu_pos = np.concatenate(stacked, axis=1)  # (N, 3) or (N, 12): position, then -J's columns
    runs = rest_intervals(rest)
    tracked = np.all(np.isfinite(pos), axis=1)
    a_out, b_out, seg_out = [], [], []
    for i in range(runs.shape[0] - 1):
        start, stop = t[runs[i, 1] - 1], t[runs[i + 1, 1] - 1]
        sel = tracked & (t_kinect - offset > start) & (t_kinect - offset <= stop)
        if sel.sum() < 3:
            continue
        query = t_kinect[sel] - offset
        a = np.column_stack([np.interp(query, t, imu_pos[:, k]) for k in range(imu_pos.shape[1])])
        a_out.append(a - a.mean(axis=0))
        b_out.append(pos[sel] - pos[sel].mean(axis=0))
        seg_out.append(np.full(query.size, i))
    return _stacked_pairs(a_out, b_out, seg_out, response is not None)


def _stacked_pairs(a_out: list, b_out: list, seg_out: list, with_response: bool
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray]:
    """The per-segment pieces joined: IMU (K, 3), Kinect (K, 3), the bias regressors (K, 3, 3) from
    the IMU side's columns 3-11 (None without a response) and the segment index (K,)."""
    if not a_out:
        return np.zeros((0, 3)), np.zeros((0, 3)), None, np.zeros(0, dtype=int)
    a, b, segment = np.concatenate(a_out), np.concatenate(b_out), np.concatenate(seg_out)
    regressors = np.stack([a[:, 3 * (k + 1):3 * (k + 2)] for k in range(3)], axis=2) if with_response else None
    return a[:, :3], b, regressors, segment


def _double_integral(t: np.ndarray, values: np.ndarray) -> np.ndarray:
    """(N, C) trapezoidal double integral from the first sample of ``values`` (N, C) on ``t`` (N,) s."""
    dt = np.diff(t)[:, None]
    vel = np.concatenate([np.zeros((1, values.shape[1])), np.cumsum(0.5 * (values[1:] + values[:-1]) * dt, axis=0)])
    return np.concatenate([np.zeros((1, values.shape[1])), np.cumsum(0.5 * (vel[1:] + vel[:-1]) * dt, axis=0)])


def _window_pairs(earth: EarthFrameImu, response: np.ndarray | None, t_kinect: np.ndarray, pos: np.ndarray,
                  offset: float, window: float = WINDOW_S, stride: float = WINDOW_STRIDE_S,
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray]:
    """Pairs of the windowed displacement fit (``domain="window"``), which needs no rests.

    The IMU's earth-frame linear acceleration is integrated twice from the first sample (no
    zero-velocity anchor) and interpolated at the tracked Kinect frames shifted by ``offset``;
    the frames are cut into consecutive windows of ``window`` s, and in each window both sides
    lose their least-squares line in time (a position and a velocity per window: the integration's
    unknown start and its drift, which a rotation cannot explain). What is left is the shape the
    arm's acceleration gives the path within a window, in both frames. Returns IMU (K, 3) m (earth
    frame), Kinect (K, 3) m (camera frame), regressors (K, 3, 3) (-J through the same operator;
    None without a response) and the window index (K,)."""
    t = np.asarray(earth.t, dtype=float)
    stacked = [np.asarray(earth.lin_acc, dtype=float)]
    if response is not None:
        stacked += [-response[:, :, k] for k in range(3)]
    imu_pos = _double_integral(t, np.concatenate(stacked, axis=1))
    tracked = np.all(np.isfinite(pos), axis=1)
    query = np.asarray(t_kinect, dtype=float) - offset
    tracked &= (query >= t[0]) & (query <= t[-1])
    if tracked.sum() < 3:
        return _stacked_pairs([], [], [], False)
    tq, zq = query[tracked], pos[tracked]
    starts = np.arange(tq[0], tq[-1] - window + 0.5 * stride, stride) if tq[-1] - tq[0] > window else np.array([tq[0]])
    a_out, b_out, seg_out = [], [], []
    for w, start in enumerate(starts):
        sel = (tq >= start) & (tq < start + window)
        if sel.sum() < 4:
            continue
        tw = tq[sel]
        basis = np.column_stack([np.ones_like(tw), tw - tw.mean()])
        projector = np.eye(tw.size) - basis @ np.linalg.pinv(basis)
        a = np.column_stack([np.interp(tw, t, imu_pos[:, k]) for k in range(imu_pos.shape[1])])
        a_out.append(projector @ a)
        b_out.append(projector @ zq[sel])
        seg_out.append(np.full(tw.size, w))
    return _stacked_pairs(a_out, b_out, seg_out, response is not None)


def _window_motion(b: np.ndarray, window_id: np.ndarray, pos: np.ndarray) -> tuple[float, float]:
    """(motion, jitter) m: RMS of the Kinect's windowed displacement ``b`` (K, 3), and the white
    jitter of the tracked positions ``pos`` (M, 3), ``sqrt(mean |Δ²p|² / 6)`` (a white noise σ
    gives 6σ² per second difference; the arm's own acceleration adds a little)."""
    tracked = pos[np.all(np.isfinite(pos), axis=1)]
    second = np.diff(tracked, n=2, axis=0)
    jitter = float(np.sqrt(np.mean(np.sum(second**2, axis=1)) / 6.0)) if second.shape[0] else 0.0
    return float(np.sqrt(np.mean(np.sum(b**2, axis=1)))) if b.shape[0] else 0.0, jitter


def window_lag_scan(earth: EarthFrameImu, t_kinect: np.ndarray, pos: np.ndarray, initial_offset: float,
                    max_offset: float, step: float = WINDOW_LAG_STEP, window: float = WINDOW_S) -> TimeOffset:
    """The offset in ``initial_offset ± max_offset`` whose windowed displacement pairs
    (``_window_pairs``) leave the smallest Wahba residual, the rotation refitted at every lag.

    The residual of positions, not the correlation of accelerations: on a short trial the Kinect's
    second difference is mostly jitter (7-28 mm at 19 fps is 10-40 m/s² after differencing
    twice), its positions are not. The score per lag is the share of the Kinect's windowed
    displacement the rotated IMU explains, ``1 - Σ|b - R a|² / Σ|b|²`` (reported as
    ``TimeOffset.correlation``); the best lag is refined by a parabola through its neighbours.
    ``margin`` is the peak minus the best score more than ``MAIN_LOBE_S`` away from it.
    Returns a ``TimeOffset`` whose ``offset`` is absolute (``initial_offset`` included)."""
    lags = initial_offset + np.arange(-max_offset, max_offset + 0.5 * step, step)
    score = np.full(lags.size, np.nan)
    for i, lag in enumerate(lags):
        a, b, _, _ = _window_pairs(earth, None, t_kinect, pos, lag, window)
        if a.shape[0] >= 10 and float(np.sum(b**2)) > 0:
            u, _, vt = np.linalg.svd(b.T @ a)
            rot = u @ np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))]) @ vt
            score[i] = 1.0 - float(np.sum((b - a @ rot.T) ** 2)) / float(np.sum(b**2))
    if not np.any(np.isfinite(score)):
        raise ValueError("calibrate_by_windows: fewer than 10 tracked frames in windows of at least 4 frames at "
                         "every lag; the recording is too short or too gappy to calibrate")
    best = int(np.nanargmax(score))
    offset = float(lags[best])
    if 0 < best < lags.size - 1 and np.all(np.isfinite(score[best - 1:best + 2])):
        s0, s1, s2 = score[best - 1:best + 2]
        curvature = s0 - 2 * s1 + s2
        if curvature < 0:
            offset += 0.5 * step * (s0 - s2) / curvature
    far = np.abs(lags - lags[best]) > MAIN_LOBE_S
    margin = float(score[best] - np.nanmax(score[far])) if np.any(far & np.isfinite(score)) else 1.0 + float(score[best])
    at_edge = best in (0, lags.size - 1)
    problems = []
    if at_edge:
        problems.append(f"the best lag lies at the edge of the {initial_offset:g} ± {max_offset:g} s search: widen max_offset")
    t_imu = np.asarray(earth.t, dtype=float)
    inside = np.asarray(t_kinect, dtype=float)[np.all(np.isfinite(pos), axis=1)] - offset
    inside = inside[(inside >= t_imu[0]) & (inside <= t_imu[-1])]
    overlap = float(np.ptp(inside)) if inside.size else 0.0
    return TimeOffset(offset=offset, peak=float(score[best]), margin=margin, at_edge=at_edge, overlap=overlap,
                      lags=lags, correlation=score, problems=tuple(problems))


def calibrate_by_windows(
    imu: ImuRecording | EarthFrameImu,
    joints: JointStream,
    joint: str = "WristRight",
    initial_offset: float = 0.0,
    max_offset: float = 0.2,
    acc_bias_std: float | None = ACC_BIAS_STD,
    window: float = WINDOW_S,
    max_rotation_error_deg: float = MAX_ROTATION_ERROR_DEG,
    **rot_q: float,
) -> ImuKinectCalibration:
    """Offset and rotation from the windowed displacement fit (``domain="window"``), which needs
    no rests: what ``calibrate_imu_to_kinect`` does with ``domain="auto"`` on a recording without
    a motion between two rests (UTD-MHAD's 3-5 s trials).

    1. the offset from ``window_lag_scan`` (positions, not differentiated Kinect noise);
    2. at that offset, Wahba's problem on ``_window_pairs`` (each ``window`` s window of tracked
       frames loses its own position and velocity), jointly with the accelerometer bias when the
       earth frame carries its response, with the effective sample count of ``_position_fit``
       (windows in place of motion segments);
    3. the rotation error bound at ``ERROR_CONFIDENCE`` against ``max_rotation_error_deg``.

    Parameters as ``calibrate_imu_to_kinect``; ``window`` s (``WINDOW_S``); ``rot_q``:
    ``min_condition``, ``max_angle_std_deg``. With it on the shipped UTD-MHAD right-wrist trials
    (31 trials x 5 seeds of the harness's held-out stretches, ``python benchmarks/real_fusion.py``)
    ``robust``'s median error is 0.59x that of holding the last Kinect sample (1.07x with the
    Kabsch fit on the Kinect's second difference that the harness used before, at commit c723980,
    with the other changes of that session as well). Raises ``ValueError`` when the joint is tracked in too few frames.
    """
    earth = imu if isinstance(imu, EarthFrameImu) else earth_frame_imu(imu, bias_response=acc_bias_std is not None)
    if not (np.isfinite(window) and window > 0):
        raise ValueError(f"window: must be a positive number of seconds, got {window}")
    pos = tracked_positions(joints, joint)
    if np.sum(np.all(np.isfinite(pos), axis=1)) < 8:
        raise ValueError(f"calibrate_by_windows: joint {joint!r} is tracked in fewer than 8 frames; nothing to align")
    still = [name for name, values in (("the IMU's linear acceleration", np.asarray(earth.lin_acc)),
                                       (f"joint {joint!r}", pos[np.all(np.isfinite(pos), axis=1)]))
             if values.size == 0 or np.ptp(values, axis=0).max() == 0.0]
    if still:
        raise ValueError(f"calibrate_by_windows: {' and '.join(still)} never change(s): too little motion to "
                         "calibrate; record several seconds of varied movement")
    fit_t = window_lag_scan(earth, joints.t, pos, initial_offset, max_offset, window=window)
    response = None
    if acc_bias_std is not None and earth.acc_bias_response is not None:
        response = np.asarray(earth.acc_bias_response, dtype=float)
    w_e, w_c, w_reg, window_id = _window_pairs(earth, response, joints.t, pos, fit_t.offset, window)
    frames = int(np.sum(np.all(np.isfinite(pos), axis=1)))
    fit_r = _position_fit(w_e, w_c, w_reg, window_id, acc_bias_std if response is not None else None, rot_q,
                          multiplicity=max(w_e.shape[0] / max(frames, 1), 1.0))
    problems = list(fit_t.problems) + list(fit_r.problems)
    motion, jitter = _window_motion(w_c, window_id, pos)
    if motion < MIN_WINDOW_MOTION * jitter:
        problems.insert(0, f"windowed joint displacement RMS {1e3 * motion:.1f} mm < {MIN_WINDOW_MOTION:g} x its "
                           f"frame-to-frame jitter ({1e3 * jitter:.1f} mm): too little motion to calibrate")
    problems += rotation_bound_problems(fit_r, max_rotation_error_deg, "window fit")
    vector_r, mag_r = agreement(w_e @ fit_r.rotation.T, w_c)
    return ImuKinectCalibration(offset=fit_t.offset, rotation=fit_r.rotation, time=fit_t, frame=fit_r,
                                vector_r=vector_r, magnitude_r=mag_r, joint=joint, magnitude_time=None,
                                problems=tuple(problems), acc_bias=fit_r.nuisance, acc_bias_std=fit_r.nuisance_std,
                                domain="window", domain_reason="window: no motion between two rests, so the windowed "
                                "displacement fit (no zero-velocity anchor needed)" if not _bounded_motion(earth.rest)
                                else "window requested", fits={"window": fit_r})


def _position_fit(a: np.ndarray, b: np.ndarray, regressors: np.ndarray | None, segment: np.ndarray,
                  bias_std: float | None, rot_q: dict, multiplicity: float = 1.0) -> RotationFit:
    """Wahba fit of the displacement pairs with an effective sample count from the residual.

    The Kinect's white joint noise makes one independent residual per frame; the ZUPT
    displacement's own error is slow, correlated over a whole segment. A first fit's residual e
    (K, 3) is split into the white part, variance ``s_w² = mean(|Δe|²) / 2`` from differences of
    consecutive frames within a segment, and the rest ``s_l² = s² - s_w²`` (s² the residual's
    variance); the fit is repeated with ``effective_samples = s² / (s_w² / K + s_l² / M)``,
    M = ``LOW_FREQUENCY_DOF_PER_SEGMENT`` times the number of segments. A ZUPT error that
    dominates the residual (a movement whose rests the detector missed) thus widens the stated
    uncertainty instead of hiding in it. ``multiplicity``: how many pairs share one Kinect frame
    (overlapping windows, ``_window_pairs``); the effective count is divided by it."""
    def fit(n_eff: float) -> RotationFit:
        if regressors is None:
            return wahba_rotation(a, b, effective_samples=n_eff, **rot_q)
        return wahba_rotation(a, b, effective_samples=n_eff, regressors=regressors, regressor_std=bias_std, **rot_q)

    first = fit(max(a.shape[0] / multiplicity, 2.0))
    corrected = a if first.nuisance is None else a + np.einsum("nkp,p->nk", regressors, first.nuisance)
    resid = b - corrected @ first.rotation.T
    same = segment[1:] == segment[:-1]
    total = float(np.mean(resid**2))
    white = min(float(np.mean((resid[1:] - resid[:-1])[same] ** 2)) / 2.0, total) if same.any() else total
    low_dof = LOW_FREQUENCY_DOF_PER_SEGMENT * np.unique(segment).size
    if total <= 0:
        return first
    n_eff = total / (white / a.shape[0] + (total - white) / low_dof) / multiplicity
    return fit(max(n_eff, 2.0))


def aligned_accelerations(
    imu: ImuRecording | EarthFrameImu,
    joints: JointStream,
    offset: float,
    rotation: np.ndarray,
    joint: str = "WristRight",
    dt: float = 0.01,
    cutoff: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """The IMU acceleration rotated into the camera frame and the joint's acceleration, paired
    on the Kinect grid with the IMU shifted by ``offset`` s: ``(imu_cam (K, 3), joint (K, 3))`` m/s²."""
    earth = imu if isinstance(imu, EarthFrameImu) else earth_frame_imu(imu)
    kin = grid_acceleration(joints.t, tracked_positions(joints, joint), dt, cutoff)
    ime = filtered_on_grid(np.asarray(earth.t, dtype=float), np.asarray(earth.lin_acc, dtype=float), dt, cutoff)
    a_e, p_c = _paired(ime, kin, offset)
    return a_e @ np.asarray(rotation, dtype=float).T, p_c


def agreement(imu_cam: np.ndarray, joint_acc: np.ndarray) -> tuple[float, float]:
    """(pooled component r, magnitude r) between paired (K, 3) accelerations."""
    return (_pearson(imu_cam.ravel(), joint_acc.ravel()),
            _pearson(np.linalg.norm(imu_cam, axis=1), np.linalg.norm(joint_acc, axis=1)))


def _paired(imu_grid: GridSignal, kin_grid: GridSignal, offset: float) -> tuple[np.ndarray, np.ndarray]:
    """IMU vectors interpolated at Kinect grid times minus ``offset``, and the Kinect vectors there."""
    t_query = kin_grid.t - offset
    inside = (t_query >= imu_grid.t[0]) & (t_query <= imu_grid.t[-1]) & kin_grid.valid
    pos = (t_query[inside] - imu_grid.t[0]) / imu_grid.dt
    i0 = np.clip(np.floor(pos).astype(int), 0, imu_grid.t.size - 2)
    frac = (pos - i0)[:, None]
    a = imu_grid.values[i0] * (1 - frac) + imu_grid.values[i0 + 1] * frac
    ok = imu_grid.valid[i0] & imu_grid.valid[i0 + 1]
    return a[ok], kin_grid.values[inside][ok]


def _pearson(x: np.ndarray, y: np.ndarray) -> float:
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.size < 3:
        return float("nan")
    x, y = x - x.mean(), y - y.mean()
    d = np.sqrt((x @ x) * (y @ y))
    return float(x @ y / d) if d > 0 else float("nan")


__all__ = [
    "ImuKinectCalibration",
    "calibrate_imu_to_kinect",
    "calibrate_by_windows",
    "window_lag_scan",
    "WINDOW_S",
    "aligned_accelerations",
    "agreement",
    "tracked_positions",
    "MIN_MOTION",
    "ACC_BIAS_STD",
    "MAX_ROTATION_ERROR_DEG",
    "ERROR_CONFIDENCE",
    "FUSION_MAX_ROTATION_ERROR_DEG",
    "DOMAINS",
    "LOW_FREQUENCY_DOF_PER_SEGMENT",
]

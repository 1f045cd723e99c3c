"""Fault-tolerant IMU-Kinect fusion: a Kalman filter that learns the IMU-to-camera rotation error,
distrusts faulty IMU samples, rejects Kinect outliers and never locks out.

State (dim_x 12, camera frame): ``x = [p (3) m, v (3) m/s, b (3) m/s², θ (3) rad]``, with ``b``
the bias of the control acceleration and ``θ`` the small-angle error of the rotation that took
the IMU's earth-frame acceleration into the camera frame (true rotation ``exp([θ]×) R``).

**Model.** With ``u`` (3,) m/s² the camera-frame linear acceleration given to ``predict``, the true
acceleration is ``a = exp([θ]×) u - b ≈ u - [u]× θ - b`` (first order in θ), so over ``dt``::

    p⁺ = p + v dt + (u - b - [u]× θ) dt²/2
    v⁺ = v + (u - b - [u]× θ) dt
    b⁺ = b,   θ⁺ = θ

    F = [[I, dt I, -dt²/2 I, -dt²/2 [u]×],
         [0, I,    -dt I,    -dt [u]×   ],
         [0, 0,     I,        0         ],
         [0, 0,     0,        I         ]],   B = [dt²/2 I, dt I, 0, 0]ᵀ

a linear time-varying model (``F`` depends on the input), so the filter stays a linear Kalman
filter and its RTS smoother is exact. The rotation error is observable whenever the arm
accelerates: the Kinect positions then disagree with the integrated ``u`` along ``[u]× θ``. This
is the online refinement of the calibration the issue asks for; the prior ``rotation_std0`` is
the calibration's own uncertainty (a few degrees for a good fit, tens for a short real trial).

Process noise: the control's white error per sample through ``B``,
``Q_a = (σ_a² + σ_o² |u|²) B Bᵀ`` (sensor noise, and the AHRS's attitude jitter ``σ_o`` turning
the acceleration), bias and rotation random walks (``σ_b² dt``, ``σ_θ² dt``).

**IMU faults.** ``predict(u, dt, imu_ok=False)`` (a sample the IMU fault detector distrusts,
``preprocessing.imu_faults``) drops the IMU for that step: ``u`` is replaced by 0 and the model is
the Kinect-only constant-velocity model with white acceleration ``fault_accel_std`` per sample
(the arm's unknown acceleration), with no coupling to ``b`` and ``θ``.

**Kinect measurements.** ``update(z, state=...)``: state 0 skips, state 1 (inferred) inflates R by
``inferred_scale``, a position bit-identical to the previous one is a frozen joint (skipped).
The innovation's squared Mahalanobis distance ``m² = yᵀ S⁻¹ y`` is tested against the chi-square
gate ``γ`` (3 dof, ``gate_probability``): inside, the update is the plain Kalman update; outside,
the frame is rejected as an outlier (a jump, another person's joint).

**Never locks out (re-anchoring).** The rejected tracked frames (state 2 or unknown; an inferred
joint is the Kinect's guess and never re-anchors: during an occlusion it is smooth and wrong) are
kept in a run. When the run reaches
``reanchor_after`` frames and is consistent with itself (no step between consecutive frames
faster than ``max_speed``: the arm cannot jump), the Kinect, not the filter, is taken to be right:
the position is reset to the last frame, the velocity to the prediction's corrected by the
least-squares slope of the run's innovations ``z - p̂`` (``reanchor_on_innovations``; the slope of
the positions themselves with False, which is the run's mean velocity, behind an accelerating
wrist), and their covariances to the Kinect's (``R`` and ``R / Σ(t_i - t̄)²``), with the
cross-covariances to the bias and rotation cleared. A run broken by a jump restarts at the jump, and so does a run
whose innovations kink (``run_kink_test``): a frame farther from the straight line through the
run's last two innovations than the Kinect's noise explains (the gate's chi-square on that miss)
is of another source. The simulated Kinect's artefact at an occlusion's end (170-190 mm off, self-
consistent) followed by the true wrist is such a run, each part within ``max_speed`` of the other;
re-anchored across the step, the velocity was the step's, 1 m/s off (a trace of BROAD 24, seed
0, at ``accel_std`` 0.3; over 5 seeds, ``python benchmarks/real_fusion.py --broad-grid``, trial 24's
clear view is 1.35x the Kinect's without the test and 0.98x with it; at the profile's 0.7 no
shipped case changes). While the next ``soft_after_reanchor`` frames taken after a re-anchoring
(accepted or soft) last, a frame outside the gate is taken with ``R``
inflated by ``m²/γ`` (a soft gate) rather than rejected, moving position and velocity only (a
Schmidt "consider" update: a wrong wrist must not teach the bias or rotation error): the re-anchoring showed the model too
confident (harness broad-16 seeds 2 and 4: 690 and 964 mm without, 102 and 87 mm with 30 frames;
broad-21 seed 2: 414 -> 38 mm). The window is the frames right after the re-anchoring: counted
by frames outside the gate alone it stayed open for seconds, and on the same BROAD 24 trace an
artefact 4 s after a re-anchoring was taken softly and dragged the filter 0.45 m off. So a filter whose prediction left the gate is back on the Kinect at the ``reanchor_after``-th
consecutive self-consistent frame, never later: default 8, 0.27 s at 30 fps and 0.42 s at 19 fps,
inside the issue's 0.5 s recovery bound. Fewer re-anchor on the simulated Kinect v2's sustained
artefacts (harness broad-16, 2 seeds, mean RMSE: 6 frames 133 mm, 8 frames 11.3 mm against
gated-kalman's 11.4 mm; 4 frames broke broad-14 too, 42 mm against 6.6 mm).

**A run that starts with a Kinect jump** (its first frame farther from the last confirmed frame
the filter took than ``max_speed`` allows in the time between: the Kinect's own stream jumped, a
wrist swap or another person's joint, rather than the filter drifting off a continuous stream;
a taken frame is confirmed when it ends a streak of ``confirm_frames`` (3) taken frames without a
gap over ``run_gap`` or a jump, so one or two artefacts accepted after a loss are no reference)
re-anchors only
at ``reanchor_after_jump`` frames (default 60: 2 s at 30 fps, 3.2 s at 19 fps), the filter
bridging on the IMU meanwhile; when the true wrist comes back it lands inside the gate. The
bound stays finite, so a Kinect that really moved on is followed. On the harness's fault cases
(``limbtrack compare --scenario faults``, 2 seeds) this took the wrist swap from 1.37 s to 0.02 s
to recover within 2x the Kinect's clear-view error, another person's wrist from 0.67 s to 0.02 s
(worst 2 s window against kinect-hold 8.3x and 19x -> 0.32x), with no change on the BROAD,
UTD-MHAD or synthetic cases. The confirmation came later: on BROAD 16, seed 2, an artefact
frame accepted after an occlusion made the true wrist's return a "jump", and the filter bridged
for 2 s, 0.74 m off at worst (clear view 10.5x the Kinect's; 0.87x with the confirmation;
``tests/test_robust_fusion.py``). A count alone does not carry to a less confident model: at
``accel_std`` 3 m/s² the gate after an occlusion is wide, and on BROAD 24, seed 0, six frames of a
jump artefact 0.26 m off were accepted, the third confirmed them, and the true wrist's return
waited the 60 frames, the filter 0.75 m off 0.8 s later (a one-off trace). The first of them had been accepted
through a gate that reached farther than a jump (``max_speed`` times the time since the previous
frame, the jump test's own distance: ``_gate_blind_to_jumps``), so it was taken on the Kinect's
word alone, as a re-anchoring is; a streak that holds such a frame now confirms its reference only
at ``reanchor_after`` frames, the re-anchoring's own evidence (``wide_gate_test``). On the five
BROAD trials x 5 seeds x both alignments at ``accel_std`` 3 (``python benchmarks/real_fusion.py
--broad-grid``) the mean clear view went from 1.81 to 1.19x the Kinect's (trial 16 2.79 -> 1.21x,
trial 24 2.73 -> 1.17x, calibration alignment), as a plain count of 8 gives; at the ``"broad"``
profile nothing moves (0.875), where a plain count of 8 would have cost 0.881; the fault and
synthetic cases' figures and the UTD-MHAD accuracy figures did not move.

**Fading** (``adapt_frames``, ``fading_margin``, ``max_fading``; ``_fade``): when the averaged
normalised innovation of the accepted frames stays above ``fading_margin`` (2: the model is
clearly too confident), the predicted position and velocity covariance is scaled up so that the
innovation covariance matches what the frames show (a strong tracking filter's fading factor);
the increment is added to the step's ``Q``. Measured: a simulated circle whose control
acceleration carries 30x the stated white error is tracked 0.89x as far off with it (27 against 31 mm)
(``tests/test_robust_fusion.py``); on the harness's fault cases it takes the IMU clock jump's
clear-view error from 3.81x to 2.73x the Kinect's (still not recovered) and leaves the others as
they were; on BROAD, UTD-MHAD (0.585x against 0.587x kinect-hold without it, before the velocity decay below) and the synthetic
cases the figures move by at most 0.01.

**An unseen wrist slows down** (``unseen_velocity_tau``, off by default). While no Kinect frame has
been taken for ``kinect_timeout`` s (``source_`` ``"imu"`` or ``"none"``), the velocity decays
toward rest with time constant τ, an Ornstein-Uhlenbeck prior on the unseen wrist's velocity::

    v⁺ = e^(-dt/τ) v + (u - b - [u]× θ) dt,   p⁺ = p + τ (1 - e^(-dt/τ)) v + (u - b - [u]× θ) dt²/2

(the decay enters ``F``, so the covariance and the RTS smoother see it). It is for an IMU that
informs the velocity little (a large ``accel_std``), whose filter takes its velocity from the last
Kinect frames: human movements are bursts of 0.5-1 s that end at rest, and a Kinect v1's velocity
at the start of a loss carries its jitter and its frames' unknown timing, so holding that
velocity for the whole loss overshoots. With a trusted IMU the integrated acceleration already
stops the wrist, and the decay would take real motion off (the ``"default"`` and ``"broad"``
profiles leave it off). Measured in ``docs/fusion.md`` (``"utd-mhad"`` profile, τ 0.3 s).

**An unseen wrist's expected acceleration** (``unseen_control_gain`` c, 1 by default). In the same
condition the control enters the model as ``c u`` (F's rotation coupling and the attitude term of
Q with it). With the control the true acceleration plus an error of its own size, ``u = a + e``
(a and e independent, RMS σ_A and σ_e), the expected acceleration given the control is
``E[a | u] = σ_A² / (σ_A² + σ_e²) u``: regression toward zero, the attenuation of a regressor
measured with error. While the Kinect is taken the whole control is applied: every frame corrects
the prediction and teaches the bias and rotation states; in a loss nothing does, and a control as
wrong as it is right is worth about half of itself. For the ``"default"`` and ``"broad"`` profiles
(an IMU whose error is a small part of the arm's acceleration) c = 1; the ``"utd-mhad"`` profile
(``accel_std`` 10 m/s² against the arm's 10-20 m/s² peaks) takes 0.6, measured in
``docs/fusion.md``. The control actually applied is ``control_input_`` (3, 1), and
``batch_filter`` records ``B`` times it for the RTS smoother.

**Zero velocity.** ``update_zero_velocity()`` fuses ``v = 0`` with σ ``zupt_std`` at rests.

**What the sample rests on** (``source_``): ``"both"`` (IMU trusted, a Kinect frame accepted within
``kinect_timeout`` s), ``"imu"`` (IMU only: the Kinect is lost or rejected), ``"kinect"`` (the IMU
is distrusted), ``"none"`` (neither: a constant-velocity coast).

The class is a ``filterpy.kalman.KalmanFilter`` (x, P, F, Q, H, R, B, x_prior/x_post,
log_likelihood, likelihood, mahalanobis; works with ``filterpy.common.Saver``); ``position``,
``position_cov`` and ``pos_index`` expose the position. Every measurement decision is recorded in
``decisions_`` (``GateDecision`` records, actions from ``ACTIONS``).
"""

from __future__ import annotations

import math
import numpy as np
from filterpy.kalman import KalmanFilter
from scipy.stats import chi2

from ._checks import as_column, as_spd, check_dt
from .decision_log import DecisionLog, gate_decision_arrays
from .gated_kalman import GateDecision
from .small_linalg import inverse_3x3
from .smoothing import smooth_recorded_run

TRACKED, INFERRED, NOT_TRACKED = 2, 1, 0
_ZERO_U = np.zeros((3, 1))  # read only
_ROTATION_COUPLING = np.array([r * 12 + 9 + c for r0 in (0, 3) for r, c in
                               ((r0, 1), (r0, 2), (r0 + 1, 0), (r0 + 1, 2), (r0 + 2, 0), (r0 + 2, 1))])
"""Flat indices in F (12, 12) of the nonzero entries of ``[u]x`` in its position and velocity rows'
rotation-error columns, in the order ``transition`` writes them."""

ACTIONS = ("accept", "reject", "reanchor", "soft", "skip-state", "zero-velocity", "stale")
"""Codes of ``GateDecision.action`` for this filter."""

SOURCES = ("both", "imu", "kinect", "none")
"""Values of ``RobustFusion.source_``."""


class FrameRun:
    """The run of consecutive rejected Kinect frames (at most ``size``): times (s), positions (m).

    Not a sequence, so ``filterpy.common.Saver.to_array`` stores it as one object per step.
    """

    def __init__(self, size: int) -> None:
        self.size = int(size)
        self.times: list[float] = []
        self.positions: list[np.ndarray] = []
        self.innovations: list[np.ndarray] = []

    def __len__(self) -> int:
        return len(self.times)

    def clear(self) -> None:
        self.times, self.positions, self.innovations = [], [], []

    def append(self, t: float, z: np.ndarray, innovation: np.ndarray) -> None:
        """Add a frame at ``t`` s: its position ``z`` (3,) m and innovation ``z - p̂`` (3,) m
        against the filter's predicted position."""
        self.times = (self.times + [float(t)])[-self.size:]
        self.positions = (self.positions + [np.array(z, dtype=float)])[-self.size:]
        self.innovations = (self.innovations + [np.array(innovation, dtype=float)])[-self.size:]


def skew(a: np.ndarray) -> np.ndarray:
    """(3, 3) cross-product matrix ``[a]×`` of ``a`` (3,): ``[a]× w = a × w``."""
    x, y, z = float(a[0]), float(a[1]), float(a[2])
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


class RobustFusion(KalmanFilter):
    """IMU-driven Kalman filter with rotation-error and bias states, IMU fault handling, Kinect
    outlier rejection and bounded re-anchoring (see the module docstring).

    Parameters
    ----------
    dt : s, nominal IMU interval (``predict`` without ``dt`` uses it).
    x0 : (3,) m initial position, camera frame (velocity, bias and rotation error start at 0).
    accel_std : m/s², σ_a, white error of the control acceleration per sample (after the bias
        and rotation error are taken out: the AHRS's orientation noise times |a|, sensor noise).
    meas_std : m, σ_z of a Kinect position.
    bias_walk : m/s^2.5, σ_b, random-walk density of the acceleration bias.
    bias_std0 : m/s², initial σ of the bias.
    rotation_std0 : rad, initial σ of each rotation-error component (the calibration's
        uncertainty; 0.1 rad ≈ 5.7 deg).
    rotation_walk : rad/√s, σ_θ, random-walk density of the rotation error (the AHRS's heading
        drift without a magnetometer).
    orientation_std : rad, white part of the AHRS's attitude error: it adds ``orientation_std·|u|``
        to the control error of a step (a 1° jitter at 40 m/s² is 0.7 m/s²; the slow part of the
        attitude error is the rotation-error state).
    fault_accel_std : m/s², white acceleration per sample assumed where the IMU is distrusted.
    gate_probability : probability mass inside the chi-square gate (3 dof).
    reanchor_after : consecutive self-consistent rejected tracked frames that re-anchor the filter (>= 2).
    max_speed : m/s, fastest plausible wrist speed between consecutive Kinect frames (arm
        movements peak at 2-5 m/s; a faster step is a jump).
    inferred_scale : R multiplier for an inferred joint (state 1).
    zupt_std : m/s, σ of the zero-velocity pseudo-measurement.
    kinect_timeout : s, how long an accepted Kinect frame counts as current for ``source_``.
    soft_after_reanchor : frames taken after a re-anchoring (accepted or soft) during which a frame
        outside the gate is taken softly (R inflated to the gate) instead of rejected: the
        re-anchoring showed the model too confident.
    run_gap : s, longest gap between two frames of one run (0.12 s: two missed frames at 19 fps;
        a re-anchoring run is of consecutive frames).
    pos_std0, vel_std0 : m, m/s, initial σ of position and velocity.
    adapt_frames : frames of the innovation average behind the fading (0: no fading).
    max_fading : largest covariance scale of one frame's fading. fading_margin : the averaged
        normalised innovation (1 when the model is right) above which the filter fades.
    reanchor_after_jump : frames a run that began with a Kinect jump needs to re-anchor (>= ``reanchor_after``).
    reanchor_on_innovations : True: a re-anchoring's velocity is the prediction's corrected by the
        slope of the run's innovations (the IMU keeps the motion's shape); False: the slope of the
        run's positions.
    unseen_velocity_tau : s, time constant of the velocity's decay toward rest while no Kinect
        frame has been taken for ``kinect_timeout`` s (module docstring); None: no decay.
    confirm_frames : consecutive taken frames that make the last of them the jump test's reference
        (module docstring; 1: every taken frame).
    unseen_control_gain : in [0, 1], the share of the control acceleration the model applies while
        no Kinect frame has been taken for ``kinect_timeout`` s (module docstring); 1: all of it.
    run_kink_test : restart a run of rejected frames where its innovations step (``_kinks``;
        module docstring); False: only jumps beyond ``max_speed`` and gaps restart it.
    wide_gate_test : a streak of taken frames that holds a frame accepted through a gate wider
        than a jump (``_gate_blind_to_jumps``) confirms the jump test's reference only at
        ``reanchor_after`` frames (module docstring); False: at ``confirm_frames`` always.
    """

    accepts_imu_faults = True
    """``predict`` takes ``imu_ok`` (the IMU fault detector's flag)."""

    max_rotation_prior_deg = 20.0
    """deg, the widest calibration rotation uncertainty (1σ about its weakest axis, the prior
    ``rotation_std0``) the rotation-error state is measured to absorb: on the UTD-MHAD cases
    (``python benchmarks/real_fusion.py --seeds 5``, its table by the calibration's σ; shipped
    trials) robust's median was 0.52-0.76x kinect-hold up to 20 deg and 0.80-0.93x beyond it
    (7 cases) when the bound was set; with the cases' offset refinement it is 0.49-0.69x and
    0.80-0.84x; on the unshipped trials (``docs/fusion.md``) 0.52-0.55x up to 20 deg, then 0.78x,
    0.89x and 1.07x at 20-25, 25-30 and over 30 deg.
    ``limbtrack fuse`` / ``live --calibrate auto`` fuse a flagged calibration up to this σ
    (``evaluation.commands.fuse.resolve_calibration``)."""

    def __init__(self, dt: float = 0.01, x0: np.ndarray | None = None, accel_std: float = 0.1,
                 meas_std: float = 0.006, bias_walk: float = 0.04, bias_std0: float = 0.2,
                 rotation_std0: float = 0.05, rotation_walk: float = 0.002, orientation_std: float = 0.02,
                 fault_accel_std: float = 3.0,
                 gate_probability: float = 0.999, reanchor_after: int = 8, max_speed: float = 5.0,
                 inferred_scale: float = 9.0, zupt_std: float = 0.01, kinect_timeout: float = 0.15,
                 run_gap: float = 0.12, soft_after_reanchor: int = 30, pos_std0: float = 0.05, vel_std0: float = 0.1,
                 adapt_frames: int = 10, max_fading: float = 100.0, fading_margin: float = 2.0,
                 reanchor_after_jump: int = 60, reanchor_on_innovations: bool = True,
                 unseen_velocity_tau: float | None = None, confirm_frames: int = 3,
                 unseen_control_gain: float = 1.0, run_kink_test: bool = True, wide_gate_test: bool = True) -> None:
        super().__init__(dim_x=12, dim_z=3, dim_u=3)
        for name, val in (("accel_std", accel_std), ("meas_std", meas_std), ("bias_walk", bias_walk),
                          ("bias_std0", bias_std0), ("rotation_std0", rotation_std0),
                          ("rotation_walk", rotation_walk), ("orientation_std", orientation_std), ("fault_accel_std", fault_accel_std),
                          ("max_speed", max_speed), ("inferred_scale", inferred_scale), ("zupt_std", zupt_std),
                          ("kinect_timeout", kinect_timeout), ("run_gap", run_gap), ("pos_std0", pos_std0), ("vel_std0", vel_std0)):
            if not (np.isfinite(val) and val > 0):
                raise ValueError(f"{name}: must be finite and > 0, got {val}")
        if not 0.0 < gate_probability < 1.0:
            raise ValueError(f"gate_probability: must be in (0, 1), got {gate_probability}")
        if int(adapt_frames) < 0 or not (np.isfinite(max_fading) and max_fading >= 1.0) or not fading_margin >= 1.0:
            raise ValueError(f"adapt_frames must be >= 0 (0: no fading), max_fading >= 1 and fading_margin >= 1 "
                             f"(1: a right model's average), got {adapt_frames}, {max_fading}, {fading_margin}")
        if int(reanchor_after_jump) < int(reanchor_after):
            raise ValueError(f"reanchor_after_jump: must be >= reanchor_after ({reanchor_after}), got {reanchor_after_jump}")
        if unseen_velocity_tau is not None and not (np.isfinite(unseen_velocity_tau) and unseen_velocity_tau > 0):
            raise ValueError(f"unseen_velocity_tau: must be finite and > 0 s, or None for no decay, got {unseen_velocity_tau}")
        if not (np.isfinite(unseen_control_gain) and 0.0 <= unseen_control_gain <= 1.0):
            raise ValueError(f"unseen_control_gain: must be in [0, 1] (1: the whole control, 0: none while the "
                             f"wrist is unseen), got {unseen_control_gain}")
        if int(confirm_frames) < 1:
            raise ValueError(f"confirm_frames: must be >= 1 (1: every taken frame is a reference), got {confirm_frames}")
        if int(reanchor_after) < 2:
            raise ValueError(f"reanchor_after: must be >= 2 frames (a slope needs two), got {reanchor_after}")
        self.accel_std, self.meas_std = float(accel_std), float(meas_std)
        self.bias_walk, self.rotation_walk = float(bias_walk), float(rotation_walk)
        self.fault_accel_std, self.orientation_std = float(fault_accel_std), float(orientation_std)
        self.gate_probability = float(gate_probability)
        self.threshold = float(chi2.ppf(self.gate_probability, 3))
        self.reanchor_after, self.max_speed = int(reanchor_after), float(max_speed)
        self.inferred_scale, self.zupt_std = float(inferred_scale), float(zupt_std)
        self.kinect_timeout, self.run_gap = float(kinect_timeout), float(run_gap)
        self.vel_reset_var = float(vel_std0) ** 2
        self.soft_after_reanchor = int(soft_after_reanchor)
        self.adapt_frames, self.max_fading = int(adapt_frames), float(max_fading)
        self.fading_margin = float(fading_margin)
        self._innovation_nis: float | None = None
        self.fading_ = 1.0
        self.pos_index, self.vel_index = np.arange(0, 3), np.arange(3, 6)
        self.bias_index, self.rot_index = np.arange(6, 9), np.arange(9, 12)
        self.H = np.zeros((3, 12))
        self.H[:, 0:3] = np.eye(3)
        self.H_vel = np.zeros((3, 12))
        self.H_vel[:, 3:6] = np.eye(3)
        self.R = np.eye(3) * self.meas_std**2
        self.R_vel = np.eye(3) * self.zupt_std**2
        self.x = np.zeros((12, 1))
        if x0 is not None:
            self.x[0:3] = as_column(x0, 3, "x0")
        self.P = np.diag(np.repeat([pos_std0**2, vel_std0**2, bias_std0**2, rotation_std0**2], 3))
        self.x_prior, self.P_prior = self.x.copy(), self.P.copy()
        self.x_post, self.P_post = self.x.copy(), self.P.copy()
        self.dt = check_dt(dt)
        self._poly = np.stack([self._model_polynomial(False), self._model_polynomial(True)])
        self._model_dt, self._model_ok = math.nan, True
        self.F, self.B, self.Q = self.transition(np.zeros(3), self.dt, True)
        self.time_ = 0.0
        self.imu_ok_ = True
        self.source_ = "imu"
        self._t_kinect = -math.inf
        self._last_z = [math.nan] * 3
        self.reanchor_after_jump = int(reanchor_after_jump)
        self.reanchor_on_innovations = bool(reanchor_on_innovations)
        self.unseen_velocity_tau = None if unseen_velocity_tau is None else float(unseen_velocity_tau)
        self.confirm_frames = int(confirm_frames)
        self.unseen_control_gain = float(unseen_control_gain)
        self.run_kink_test = bool(run_kink_test)
        self.wide_gate_test = bool(wide_gate_test)
        self._unseen_model = self.unseen_velocity_tau is not None or self.unseen_control_gain != 1.0
        self.control_input_ = _ZERO_U
        self._run = FrameRun(self.reanchor_after_jump)
        self._run_jumped = False
        self._z_accepted: np.ndarray | None = None
        self._t_accepted = -math.inf
        self._z_confirmed = np.full(3, np.nan)  # an array from the start: filterpy's Saver stacks it
        self._t_confirmed = -math.inf
        self._taken_streak = 0
        self._streak_blind = False
        self._t_frame = -math.inf
        self._soft_left = 0
        self._steps = 0
        self.decisions_ = DecisionLog()

    # -- model -----------------------------------------------------------------------------
    def transition(self, u: np.ndarray, dt: float, imu_ok: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(F (12, 12), B (12, 3), Q (12, 12)) for one step of ``dt`` s with input ``u`` (3,) m/s².

        With ``imu_ok`` False the constant-velocity model (no input coupling, ``fault_accel_std``).
        The parts that depend on ``dt`` alone (F, B and Q without the input, and ``B Bᵀ``) come
        from one product with ``_model_polynomial`` and are reused while the interval stays the
        same (``F`` is a fresh array on every call; ``B`` and ``Q`` are shared between calls and
        never modified). The input enters F's rotation coupling, twelve entries written at once.
        """
        ok = bool(imu_ok)
        if dt != self._model_dt or ok != self._model_ok:
            m = np.array((1.0, dt, dt * dt, dt**3, dt**4)) @ self._poly[1 if ok else 0]
            self._F0, self._B0 = m[:144].reshape(12, 12), m[144:180].reshape(12, 3)
            self._Q0, self._bbt = m[180:324].reshape(12, 12), m[324:].reshape(12, 12)
            self._model_dt, self._model_ok = dt, ok
        F, Q = self._F0.copy(), self._Q0
        if ok:
            x, y, z = u.tolist()
            uu = x * x + y * y + z * z
            if uu > 0.0:  # the attitude error's white part turns |u| into a control error
                Q = Q + (self.orientation_std**2 * uu) * self._bbt
                p, v = 0.5 * dt * dt, dt  # F[0:3, 9:12] = -p [u]x, F[3:6, 9:12] = -v [u]x
                F.flat[_ROTATION_COUPLING] = (p * z, -p * y, -p * z, p * x, p * y, -p * x,
                                              v * z, -v * y, -v * z, v * x, v * y, -v * x)
        return F, self._B0, Q

    def _model_polynomial(self, imu_ok: bool) -> np.ndarray:
        """(5, 468): row k holds the coefficient of dt^k of [F without the rotation coupling, B, Q,
        B Bᵀ] flattened, so the input-free model of any interval is one (5,) @ (5, 468) product.

        F = I + dt·F1 + dt²·F2 (F1: p←v I, v←b -I; F2: p←b -I/2), B = dt·B1 + dt²·B2
        (B1: v←u I; B2: p←u I/2), B Bᵀ = dt⁴ B2B2ᵀ + dt³ (B2B1ᵀ + B1B2ᵀ) + dt² B1B1ᵀ,
        Q = σa² B Bᵀ + dt·W (W: σb² I on b, σθ² I on θ); without the IMU, no b coupling and
        σa = ``fault_accel_std``.
        """
        eye = np.eye(3)
        F1, F2 = np.zeros((12, 12)), np.zeros((12, 12))
        F1[0:3, 3:6] = eye
        if imu_ok:
            F1[3:6, 6:9], F2[0:3, 6:9] = -eye, -0.5 * eye
        B1, B2 = np.zeros((12, 3)), np.zeros((12, 3))
        B1[3:6], B2[0:3] = eye, 0.5 * eye
        sa2 = (self.accel_std if imu_ok else self.fault_accel_std) ** 2
        W = np.zeros((12, 12))
        W[6:9, 6:9], W[9:12, 9:12] = eye * self.bias_walk**2, eye * self.rotation_walk**2
        zF, zB = np.zeros((12, 12)), np.zeros((12, 3))
        bb2, bb3, bb4 = B1 @ B1.T, B2 @ B1.T + B1 @ B2.T, B2 @ B2.T
        coeffs = [(np.eye(12), zB, zF, zF), (F1, B1, W, zF), (F2, B2, sa2 * bb2, bb2),
                  (zF, zB, sa2 * bb3, bb3), (zF, zB, sa2 * bb4, bb4)]
        return np.array([np.concatenate([m.ravel() for m in c]) for c in coeffs])

    # -- filterpy contract -------------------------------------------------------------------
    def predict(self, u: np.ndarray | None = None, B: np.ndarray | None = None, F: np.ndarray | None = None,
                Q: np.ndarray | float | None = None, dt: float | None = None, imu_ok: bool = True) -> None:
        """Propagate by one IMU interval (``x = F x + B u``, ``P = F P Fᵀ + Q``).

        Parameters
        ----------
        u : (3,) m/s², camera-frame linear acceleration; None for zero.
        B, F, Q : override the model for this call (filterpy semantics).
        dt : s, this interval (default the nominal ``dt``).
        imu_ok : False where the IMU fault detector distrusts the sample: the step ignores ``u``.
        """
        dt = self.dt if dt is None else check_dt(dt)
        ok = bool(imu_ok)
        uc = as_column(u, 3, "u", copy=False) if (u is not None and ok) else _ZERO_U
        unseen = self._unseen_model and self.time_ + dt - self._t_kinect > self.kinect_timeout
        if unseen and self.unseen_control_gain != 1.0 and uc is not _ZERO_U:
            uc = uc * self.unseen_control_gain  # the expected acceleration of an unseen wrist (module docstring)
        F0, B0, Q0 = self.transition(uc[:, 0], dt, ok)
        if unseen and self.unseen_velocity_tau is not None:
            self._decay_velocity(F0, dt)
        self.F = F0 if F is None else np.asarray(F, dtype=float)
        self.B = B0 if B is None else np.asarray(B, dtype=float)
        if Q is None:
            self.Q = Q0
        elif np.isscalar(Q):
            self.Q = np.eye(self.dim_x) * float(Q)
        else:
            self.Q = np.asarray(Q, dtype=float)
        self.x = self.F @ self.x + self.B @ uc
        self.P = self.F @ self.P @ self.F.T + self.Q  # symmetric to rounding; the update symmetrises
        self.control_input_ = uc
        self.x_prior, self.P_prior = self.x.copy(), self.P.copy()
        self.time_ += dt
        self.imu_ok_ = ok
        self._steps += 1
        self._set_source()

    def _decay_velocity(self, F: np.ndarray, dt: float) -> None:
        """Write the unseen wrist's velocity decay over ``dt`` s into ``F`` (12, 12), a fresh array
        from ``transition``: ``v ← e^(-dt/τ) v``, ``p ← p + τ (1 - e^(-dt/τ)) v``."""
        tau = self.unseen_velocity_tau
        k = math.exp(-dt / tau)
        for i in range(3):
            F[3 + i, 3 + i] = k
            F[i, 3 + i] = tau * (1.0 - k)

    def _set_source(self) -> None:
        kinect = (self.time_ - self._t_kinect) <= self.kinect_timeout
        self.source_ = SOURCES[(0 if kinect else 1) if self.imu_ok_ else (2 if kinect else 3)]

    def _record(self, action: str, m2: float, r_scale: float, state: int) -> None:
        self.decisions_.append(GateDecision(self._steps, action, float(m2), self.threshold, float(r_scale), int(state)))

    def _kalman(self, y: np.ndarray, S: np.ndarray, R: np.ndarray, H: np.ndarray, z: np.ndarray,
                SI: np.ndarray | None = None, kinematics_only: bool = False) -> None:
        """``K = P Hᵀ S⁻¹``, ``x += K y``, Joseph-form ``P`` (exact for any gain). With
        ``kinematics_only`` the gain's bias and rotation rows are zeroed (a Schmidt "consider"
        update): the frame moves position and velocity only."""
        self._log_likelihood = self._likelihood = self._mahalanobis = None
        self.y, self.S = y, S
        self.SI = inverse_3x3(S) if SI is None else SI
        position_only = H is self.H
        self.K = (self.P[:, 0:3] if position_only else self.P @ H.T) @ self.SI
        if kinematics_only:
            self.K[6:12] = 0.0
        self.x = self.x + self.K @ y
        if position_only:  # (I - K H) P (I - K H)ᵀ with H = [I 0]: three (12, 3) x (3, 12) products
            A = self.P - self.K @ self.P[0:3, :]
            P = A - A[:, 0:3] @ self.K.T + self.K @ R @ self.K.T
        else:
            I_KH = self._I - self.K @ H
            P = I_KH @ self.P @ I_KH.T + self.K @ R @ self.K.T
        self.P = (P + P.T) * 0.5
        self.z = z
        self.x_post, self.P_post = self.x.copy(), self.P.copy()

    def update(self, z: np.ndarray | None, R: np.ndarray | float | None = None, H: np.ndarray | None = None,
               state: int | None = None) -> None:
        """Kinect position ``z`` (3,) m with tracking ``state`` (0/1/2); ``z=None`` or state 0 skips.

        ``R`` (3, 3) m² or scalar and ``H`` (3, 12) override ``self.R`` / ``self.H`` once.
        """
        if z is None:
            self.z = np.array([[None] * 3]).T  # filterpy's marker of a skipped update
            self.x_post, self.P_post = self.x.copy(), self.P.copy()
            return
        st = -1 if state is None else int(state)
        if st not in (-1, NOT_TRACKED, INFERRED, TRACKED):
            raise ValueError(f"state: expected 0 (not tracked), 1 (inferred) or 2 (tracked), got {state}")
        frame_gap, self._t_frame = self.time_ - self._t_frame, self.time_
        if st == NOT_TRACKED:
            self._record("skip-state", math.nan, math.inf, st)
            return
        zc = as_column(z, 3, "z")
        values = zc.ravel().tolist()
        repeated = values == self._last_z
        self._last_z = values
        if repeated:
            self._record("stale", math.nan, math.inf, st)
            return
        R0 = self.R if R is None else as_spd(R, 3, "R")
        Hm = self.H if H is None else np.asarray(H, dtype=float)
        if Hm.shape != (3, 12):
            raise ValueError(f"H: expected shape (3, 12), got {Hm.shape}")
        if st == INFERRED:
            R0 = R0 * self.inferred_scale
        if self.adapt_frames and self._innovation_nis is not None:
            self._fade(R0)
        if H is None:  # H picks the position: slices instead of products
            y = zc - self.x[0:3]
            S = self.P[0:3, 0:3] + R0
        else:
            y = zc - Hm @ self.x
            S = Hm @ self.P @ Hm.T + R0
        SI = inverse_3x3(S)
        m2 = float((y.T @ SI @ y).item())
        if m2 <= self.threshold:
            self._run.clear()
            if self._soft_left > 0:  # the soft window is the frames right after a re-anchoring
                self._soft_left -= 1
            if self.adapt_frames:
                self._learn_innovation(m2)
            blind = self._gate_blind_to_jumps(S, frame_gap)
            self._kalman(y, S, R0, Hm, zc, SI)
            self._accepted(m2, st, zc, blind)
            return
        if st == INFERRED:  # the Kinect's own guess: rejected, and never a reason to re-anchor
            self._record("reject", m2, math.inf, st)
            return
        if self._soft_left > 0:
            # just re-anchored: the model has just been shown too confident, so a frame outside
            # the gate is taken with R inflated to put it on the gate (soft), not rejected; it
            # moves position and velocity only (a wrong wrist must not teach the bias or rotation)
            self._soft_left -= 1
            scale = m2 / self.threshold
            R1 = R0 * scale
            S1 = (self.P[0:3, 0:3] if H is None else Hm @ self.P @ Hm.T) + R1
            self._run.clear()
            self._kalman(y, S1, R1, Hm, zc, kinematics_only=True)
            self._took(zc)
            self._record("soft", m2, scale, st)
            self._t_kinect = self.time_
            self._set_source()
            return
        self._extend_run(zc.ravel(), y.ravel(), R0)
        if len(self._run) == 1:  # a new run: did the Kinect itself jump away from its last accepted frame?
            self._run_jumped = self._kinect_jumped(zc.ravel())
        if len(self._run) >= (self.reanchor_after_jump if self._run_jumped else self.reanchor_after):
            self._took(zc)
            self._reanchor(R0)
            self._soft_left = self.soft_after_reanchor
            self._record("reanchor", m2, 1.0, st)
            self._t_kinect = self.time_
            self._set_source()
            return
        self._record("reject", m2, math.inf, st)

    def _learn_innovation(self, m2: float) -> None:
        """Exponential average (over ``adapt_frames`` frames) of the accepted frames' normalised
        innovation squared per degree of freedom, ``m² / 3`` (1 on average when the model is right)."""
        if self._innovation_nis is None:
            self._innovation_nis = m2 / 3.0
        else:
            beta = 1.0 / self.adapt_frames
            self._innovation_nis = (1.0 - beta) * self._innovation_nis + beta * m2 / 3.0

    def _fade(self, R: np.ndarray) -> None:
        """Innovation-based fading of the kinematic covariance (the fading factor of a strong
        tracking filter, Zhou & Frank 1996, restricted to position and velocity).

        With ``ν`` the averaged normalised innovation of the accepted frames (``_learn_innovation``;
        1 when the model is right), nothing happens while ``ν <= fading_margin``. Above it the
        Kinect keeps disagreeing with the prediction by more than the filter's covariance and the
        Kinect's noise explain: the arm's true acceleration error is larger than ``accel_std`` says
        (a poor AHRS, a wrong rotation). The predicted position covariance ``P_pp`` is then
        scaled so that the innovation covariance grows by ``ν``:
        ``λ = clip((ν tr S - tr R) / tr P_pp, 1, max_fading)``, ``S = P_pp + R``; position and
        velocity are scaled by λ and their cross-covariances with bias and rotation by √λ (the
        scaling ``D P D``, positive definite). The increment is added to this step's ``Q``, so the
        RTS smoother sees it as process noise. Each innovation is normalised by its own S, so the
        large but expected innovations of the first frames after an occlusion do not trigger it."""
        nis = self._innovation_nis
        if nis <= self.fading_margin:
            self.fading_ = 1.0
            return
        P = self.P
        tr_p, tr_r = float(np.trace(P[0:3, 0:3])), float(np.trace(R))
        lam = (nis * (tr_p + tr_r) - tr_r) / max(tr_p, 1e-12)
        lam = min(max(lam, 1.0), self.max_fading)
        self.fading_ = lam
        if lam > 1.0:
            d = math.sqrt(lam)
            P_new = P.copy()
            P_new[0:6, :] *= d
            P_new[:, 0:6] *= d
            self.Q = self.Q + (P_new - P)
            self.P = P_new
            self.P_prior = P_new.copy()

    def _gate_blind_to_jumps(self, S: np.ndarray, gap: float) -> bool:
        """True when the gate of innovation covariance ``S`` (3, 3) m² reaches farther, along its
        widest axis, than a Kinect jump: ``max_speed`` times ``gap``, the time (s) since the
        previous frame of any state, at most ``run_gap`` (the jump test's own distance between
        consecutive frames). A frame accepted through such a gate (the prediction uncertain after
        a loss) is taken on the Kinect's word alone, as a re-anchoring is."""
        if not self.wide_gate_test:
            return False
        jump2 = (self.max_speed * min(max(gap, 1e-3), self.run_gap)) ** 2
        if self.threshold * (S[0, 0] + S[1, 1] + S[2, 2]) <= jump2:  # λ_max <= tr S: narrow, no eigenvalues needed
            return False
        return self.threshold * float(np.linalg.eigvalsh(S)[-1]) > jump2

    def _took(self, z: np.ndarray, blind: bool = False) -> None:
        """Remember ``z`` (3,) or (3, 1) m as the last Kinect frame the filter took (accepted,
        soft or re-anchored on). It becomes the jump test's reference once confirmed: it ends a
        streak of ``confirm_frames`` taken frames, each within ``run_gap`` of the one before and
        no farther from it than ``max_speed`` allows. The first few frames taken after a loss may
        be artefacts that slipped through the gate (the simulated Kinect's jump artefacts come in
        runs at an occlusion's ends), and the true wrist's return must not count as a jump away
        from them."""
        z = z.ravel().copy()
        consecutive = self._z_accepted is not None and self._follows(self._t_accepted, self._z_accepted, z)
        self._taken_streak = self._taken_streak + 1 if consecutive else 1
        if not consecutive:
            self._streak_blind = False
        self._streak_blind = self._streak_blind or blind
        if self._taken_streak >= (self.reanchor_after if self._streak_blind else self.confirm_frames):
            self._z_confirmed, self._t_confirmed = z, self.time_
        self._z_accepted, self._t_accepted = z, self.time_

    def _accepted(self, m2: float, st: int, z: np.ndarray, blind: bool = False) -> None:
        self._took(z, blind)
        self._record("accept", m2, 1.0, st)
        self._t_kinect = self.time_
        self._set_source()

    def _kinect_jumped(self, z: np.ndarray) -> bool:
        """True when ``z`` (3,) m lies farther from the last confirmed frame the filter took
        (``_took``) than the arm can move in the time between (``max_speed``): the Kinect's own
        stream jumped (a wrist swap, another person's joint), rather than the filter drifting away
        from a continuous stream."""
        if self._t_confirmed == -math.inf:
            return False
        gap = max(self.time_ - self._t_confirmed, 1e-3)
        return float(np.linalg.norm(z - self._z_confirmed)) > self.max_speed * gap

    def _extend_run(self, z: np.ndarray, innovation: np.ndarray, R: np.ndarray) -> None:
        """Append a rejected frame (position ``z`` (3,) m, its innovation (3,) m, its noise ``R``
        (3, 3) m²) to the run; restart the run at a jump faster than ``max_speed``, after a gap
        longer than ``run_gap``, or at a kink in the innovations (``_kinks``): the run is of
        consecutive frames of one source."""
        if len(self._run) and (not self._follows(self._run.times[-1], self._run.positions[-1], z)
                               or self._kinks(innovation, R)):
            self._run.clear()
        self._run.append(self.time_, z, innovation)

    def _kinks(self, innovation: np.ndarray, R: np.ndarray) -> bool:
        """True when ``innovation`` (3,) m, now, leaves the straight line through the run's last two
        innovations by more than the Kinect's noise ``R`` (3, 3) m² explains (``run_kink_test``).

        Along a run of one source the innovation ``z - p̂`` is the filter's position error plus the
        Kinect's noise, and the error changes smoothly: an offset and a velocity error (the IMU
        keeps the motion's shape). Its linear extrapolation from frames ``t₁ < t₂`` to ``t₃``,
        ``y₂ + r (y₂ - y₁)`` with ``r = (t₃ - t₂)/(t₂ - t₁)``, misses ``y₃`` by noise of covariance
        ``(1 + (1 + r)² + r²) R`` (6R at an even frame rate); the test is the gate's chi-square
        threshold on that Mahalanobis distance. A run that switches source (the simulated Kinect's
        artefact at an occlusion's end, then the true wrist, each self-consistent and within
        ``max_speed`` of the other) steps there, and a re-anchoring's velocity, the slope of the
        innovations across the step, would be the step's, not the wrist's."""
        if not self.run_kink_test or len(self._run) < 2:
            return False
        t1, t2 = self._run.times[-2], self._run.times[-1]
        y1, y2 = self._run.innovations[-2], self._run.innovations[-1]
        r = (self.time_ - t2) / max(t2 - t1, 1e-6)
        miss = np.asarray(innovation, dtype=float) - (y2 + r * (y2 - y1))
        scale = 1.0 + (1.0 + r) ** 2 + r**2
        return float(miss @ inverse_3x3(R * scale) @ miss) > self.threshold

    def _follows(self, t_prev: float, z_prev: np.ndarray, z: np.ndarray) -> bool:
        """True when frame ``z`` (3,) m, now, continues frame ``z_prev`` (3,) m of time ``t_prev``
        s: no gap over ``run_gap`` and no step faster than ``max_speed``."""
        gap = max(self.time_ - t_prev, 1e-3)
        return gap <= self.run_gap and math.dist(z.tolist(), z_prev.tolist()) <= self.max_speed * gap

    def _reanchor(self, R: np.ndarray) -> None:
        """Reset position and velocity to the run of rejected frames (see the module docstring).

        Position: the run's last frame, covariance ``R``. Velocity: the predicted velocity plus the
        least-squares slope of the run's innovations (``reanchor_on_innovations``; the slope of the
        positions with False), covariance ``R / Σ(t_i - t̄)²`` (a slope's variance). Their cross-covariances with the bias
        and rotation error are cleared: those states keep their own estimate and variance.
        """
        t = np.array(self._run.times[-self.reanchor_after:])  # the slope of the run's last frames
        zs = np.array(self._run.positions[-self.reanchor_after:])
        ys = np.array(self._run.innovations[-self.reanchor_after:])
        tc = t - t.mean()
        spread = float(tc @ tc)
        self.x[0:3, 0] = zs[-1]
        self.P[0:6, :] = 0.0
        self.P[:, 0:6] = 0.0
        self.P[0:3, 0:3] = R
        if spread > 1e-9:
            if self.reanchor_on_innovations:  # the prediction's velocity, corrected by the innovations' slope
                self.x[3:6, 0] += (tc @ (ys - ys.mean(axis=0))) / spread
            else:
                self.x[3:6, 0] = (tc @ (zs - zs.mean(axis=0))) / spread
            self.P[3:6, 3:6] = R / spread
        else:
            self.P[3:6, 3:6] = np.eye(3) * self.vel_reset_var
        self.x_post, self.P_post = self.x.copy(), self.P.copy()
        self._run.clear()

    def update_zero_velocity(self, R: np.ndarray | float | None = None, record: bool = True) -> None:
        """Fuse the pseudo-measurement ``v = 0`` (3,) m/s with ``R_vel`` (or ``R``, m²/s²)."""
        R = self.R_vel if R is None else as_spd(R, 3, "R")
        H = self.H_vel
        y = -H @ self.x
        S = H @ self.P @ H.T + R
        self._kalman(y, S, R, H, np.zeros((3, 1)))
        if record:
            self._record("zero-velocity", float((y.T @ self.SI @ y).item()), 1.0, -1)

    # -- batch and smoothing ------------------------------------------------------------------
    def batch_filter(self, zs: list, us: np.ndarray | None = None, dts: np.ndarray | None = None,
                     Rs: list | None = None, saver: object | None = None, states: np.ndarray | None = None,
                     rests: np.ndarray | None = None, imu_ok: np.ndarray | None = None, **_filterpy_only: object):
        """predict(u, dt, imu_ok) then update(z, state) (then a zero-velocity update at rests) per step.

        zs : n entries (3,) m or None. us : (n, 3) m/s² or None. dts : (n,) s or None.
        Rs : n covariances or None. states : (n,) 0/1/2. rests, imu_ok : (n,) bool.
        Returns (means (n, 12, 1), covariances (n, 12, 12), means_prior, covariances_prior) and
        keeps ``Fs_``, ``Qs_``, ``controls_`` for ``rts_smoother``.
        """
        if _filterpy_only:
            raise ValueError(f"batch_filter: unsupported argument(s) {sorted(_filterpy_only)}")
        n = len(zs)
        for name, seq in (("us", us), ("dts", dts), ("Rs", Rs), ("states", states), ("rests", rests), ("imu_ok", imu_ok)):
            if seq is not None and len(seq) != n:
                raise ValueError(f"{name}: has {len(seq)} entries but zs has {n}; give one per step")
        means, covs = np.zeros((n, 12, 1)), np.zeros((n, 12, 12))
        means_p, covs_p = np.zeros((n, 12, 1)), np.zeros((n, 12, 12))
        Fs, Qs, controls = np.zeros((n, 12, 12)), np.zeros((n, 12, 12)), np.zeros((n, 12, 1))
        for k in range(n):
            ok = True if imu_ok is None else bool(imu_ok[k])
            u = None if us is None else us[k]
            self.predict(u=u, dt=None if dts is None else dts[k], imu_ok=ok)
            controls[k] = self.B @ self.control_input_  # the input the step applied (scaled while unseen)
            self.update(zs[k], R=None if Rs is None else Rs[k], state=None if states is None else states[k])
            Fs[k], Qs[k] = self.F, self.Q  # Q after the update: it holds the step's fading increment
            means_p[k], covs_p[k] = self.x_prior, self.P_prior
            if rests is not None and rests[k]:
                self.update_zero_velocity()
            means[k], covs[k] = self.x, self.P
            if saver is not None:
                saver.save()
        self.Fs_, self.Qs_, self.controls_ = Fs, Qs, controls
        return means, covs, means_p, covs_p

    def rts_smoother(self, Xs: np.ndarray, Ps: np.ndarray, Fs: np.ndarray | None = None, Qs: np.ndarray | None = None,
                     controls: np.ndarray | None = None, inv: object = None):
        """RTS smoothing (``estimators.smoothing.rts_smooth``, with the control term) of
        ``batch_filter``'s output; without ``Fs``/``Qs`` the last run's. Returns (x, P, gains, None).

        A re-anchoring is a reset, not a model step: the smoother treats it as a large update.
        """
        return smooth_recorded_run(self, Xs, Ps, Fs, Qs, controls)

    # -- read-outs ---------------------------------------------------------------------------
    @property
    def position(self) -> np.ndarray:
        """(3,) m, the current position estimate (camera frame)."""
        return self.x[0:3, 0].copy()

    @property
    def position_cov(self) -> np.ndarray:
        """(3, 3) m², the current position covariance."""
        return self.P[0:3, 0:3].copy()

    @property
    def rotation_error(self) -> np.ndarray:
        """(3,) rad, the estimated small-angle error θ of the IMU-to-camera rotation."""
        return self.x[9:12, 0].copy()

    def decision_arrays(self) -> dict[str, np.ndarray]:
        """``decisions_`` as arrays: step, action (index into ``ACTIONS``), m2, threshold, r_scale, state."""
        return gate_decision_arrays(self.decisions_, ACTIONS)


__all__ = ["RobustFusion", "FrameRun", "ACTIONS", "SOURCES", "skew"]

"""Sensor noise profiles of ``RobustFusion``: its noise parameters for the recordings of one data set.

A profile names the sensors, not a trial: the same values serve every recording made with them.
The harness builds its real and semi-real cases with them (``evaluation.harness_scenarios``),
and ``limbtrack fuse`` / ``limbtrack live`` pass the profile of the recording's ``--format``
(``evaluation.commands.recordings``). Values not in a profile are the class defaults, which
describe a BMI160-class IMU at 100 Hz and a Kinect v2 (6 mm joint noise): the simulated cases
and the ``csv`` format.

``"utd-mhad"`` (a 50 Hz wearable IMU, InvenSense MPU-9150, with a Kinect v1 skeleton at about
19 fps; no rests in a 3-5 s trial):

- ``meas_std`` 20 mm: Kinect v1 skeleton jitter; the wrist's second difference between frames,
  against the IMU's velocity change over the same frames, leaves 0.6-3 m/s per frame, i.e.
  7-28 mm of position noise per axis;
- ``accel_std`` 10 m/s²: the white part of the camera-frame acceleration's error is large (an
  AHRS without a single rest, ~20 m/s² peaks, a rotation known to several degrees), so the
  filter takes its velocity from the last Kinect frames and its acceleration from the IMU. On
  the 31 shipped right-wrist trials x 5 seeds (``python benchmarks/real_fusion.py --profile-grid``;
  the harness's held-out 0.4 s stretches, each
  trial calibrated by the windowed displacement fit, the live pipeline's causal AHRS, the
  profile's other values), robust's median RMSE against holding the last Kinect sample was 0.62x
  at 2, 0.57x at 4, 0.54x at 10, 0.56x at 20 and 0.57x at 40 m/s² (without the velocity decay
  below: 0.67x at 2, 0.59x at 4-20, 0.60x at 40); 10 lies inside the flat optimum;
- ``unseen_velocity_tau`` 0.3 s: with the IMU informing the velocity this little, a loss of the
  Kinect started at the last frames' velocity, which carries the Kinect v1's jitter and its frames'
  unknown timing (no timestamps, frames spread evenly over the trial), and held it for the whole
  loss. The velocity now decays toward rest once no frame has been taken for ``kinect_timeout``
  (``RobustFusion``'s docstring). Same grid, same trials: off 0.587x, below kinect-hold on 81 % of
  the trials; 0.2 s 0.547x, 0.3 s 0.541x, 0.4 s 0.542x, 0.8 s 0.580x, each 84 %. Chosen on the
  shipped trials only; on the 136 right-wrist trials the project does not ship, 3 seeds
  (``--utd-root ../shared/datasets/utd-mhad --not-shipped``), see ``docs/fusion.md``;
- ``unseen_control_gain`` 0.7: in the same condition the model applies 0.7 of the control, the
  expected acceleration given a control whose error is of the arm's own size (``RobustFusion``'s
  docstring). With τ 0.3 s, same grid, same trials: 1 (the whole control) 0.541x, 0.8 0.532x,
  0.7 0.529x, 0.6 0.534x, 0.5 0.538x, 0.3 0.552x, 0 (none: a decaying constant-velocity bridge)
  0.546x, each below kinect-hold on 84 % of the trials. That a bridge without the IMU is nearly as
  good as one with all of it says how little this IMU, through a rotation known to several
  degrees, tells about a 0.4 s loss. Chosen on the shipped trials only (their optimum, 0.7); the
  unshipped trials in ``docs/fusion.md``;
- ``bias_walk`` 0.5 m/s^2.5: the earth-frame bias turns with the wrist (a tilt residue of gravity);
- ``gate_probability`` 1 - 1e-6: the jitter is heavy-tailed (at 0.999 the gate rejected ~15 % of
  the frames);
- the rotation prior ``rotation_std0`` is not part of the profile: it is the calibration's own
  stated uncertainty per recording.

``"broad"`` (BROAD's 286 Hz IMU through the live pipeline's causal AHRS, with a Kinect v2
simulated from the optical truth; no magnetometer): ``accel_std`` 0.7 m/s², ``rotation_walk``
0.01 rad/√s (3 deg of drift over a 30 s window, against 0.6 deg at the class default: the AHRS's
heading is unobserved, and its tilt drifts about 0.3 deg/s through trial 21's long fast motion,
where the accelerometer is rejected). The class default ``accel_std`` 0.1 made the filter reject
most Kinect frames on the fast trial 21. ``python benchmarks/real_fusion.py --broad-grid``
crosses ``accel_std`` 0.5 / 0.7 / 1 with ``rotation_walk`` 0.002 / 0.005 / 0.01 on all five
shipped trials x 5 seeds, each under two alignments (the calibration's rotation and offset; the
optical rotation on the shared clock), and prints robust's clear-view RMSE as a multiple of the
Kinect's per trial and on average. At the class walk a lower ``accel_std`` falls off a cliff on
trial 21 under the second alignment (2.1x at 0.5, 1.9x at 0.7, 1.3x at 1: the gate starts rejecting
good frames); a walk of 0.005 or more removes the cliff (1.2-1.3x), and the mean over both
alignments is flat at 0.87-0.88 over 0.5-0.7 x 0.005-0.01 (0.94 at 1, 0.002). The rule
(``real_fusion.pick_broad_pair``): among the pairs within 0.01 of the best mean, the least
confident model, the largest ``accel_std`` (the widest gate) and then the largest walk, the safer
side on recordings it was not tuned on. The same run applies the rule to four trials and scores
the fifth: the pair it picks does within 0.05 of the profile's on each held-out trial, trial 21
included (picked on the four slower trials, the walk still comes out at 0.01, since they are
indifferent to it). Chosen on the shipped trials only.
"""

from __future__ import annotations

import math
from types import MappingProxyType

ROBUST_PROFILES = MappingProxyType({
    "default": MappingProxyType({}),
    "utd-mhad": MappingProxyType({"meas_std": 0.02, "accel_std": 10.0, "bias_walk": 0.5, "gate_probability": 0.999999,
                                 "unseen_velocity_tau": 0.3, "unseen_control_gain": 0.7}),
    "broad": MappingProxyType({"accel_std": 0.7, "rotation_walk": 0.01}),
})
"""Profile name -> ``RobustFusion`` keyword arguments (read only; module docstring)."""


def robust_profile(name: str) -> dict[str, float]:
    """A copy of profile ``name``'s ``RobustFusion`` keyword arguments; ``ValueError`` naming the
    known profiles for another name."""
    if name not in ROBUST_PROFILES:
        raise ValueError(f"robust profile: expected one of {', '.join(ROBUST_PROFILES)}, got {name!r}")
    return dict(ROBUST_PROFILES[name])


def estimator_profile(cls: type, profile: str, rotation_std_deg: float | None = None) -> dict[str, float]:
    """Keyword arguments for estimator class ``cls`` on recordings of ``profile``: the profile's
    ``RobustFusion`` noise levels and, given a calibration's stated rotation uncertainty
    ``rotation_std_deg`` (deg, its largest principal-axis σ), the rotation prior ``rotation_std0``
    (rad); nothing for the other estimators (their defaults)."""
    from .robust_fusion import RobustFusion

    if not (isinstance(cls, type) and issubclass(cls, RobustFusion)):
        return {}
    params = robust_profile(profile)
    if rotation_std_deg is not None and math.isfinite(rotation_std_deg) and rotation_std_deg > 0:
        params["rotation_std0"] = math.radians(float(rotation_std_deg))
    return params


__all__ = ["ROBUST_PROFILES", "robust_profile", "estimator_profile"]
